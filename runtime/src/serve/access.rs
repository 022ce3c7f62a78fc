//! The files a request may name: a request's `model`, `pulse` and `t1_motion` come from the
//! network, so each may name only a compiled model (the model), the server's own model, or
//! a file under a directory the server was started with (`whiplash serve --data DIR`).
//!
//! A path is resolved canonically (symlinks and `..` followed) before it is checked, and a
//! relative one is taken under each data directory in turn. A path refused gets one message
//! however it fails, so that an answer does not tell which paths exist outside the data
//! directories; the errors of reading a file allowed are answered without the file's text.

use super::ServeError;
use super::api::Answer;
use crate::command::CommandError;
use crate::equations::registry;
use crate::error::RequestError;
use crate::request::{T1Spelling, pulse_file};
use std::path::{Path, PathBuf};
use whiplash_spec::SpecError;

/// The directories a request's files may be under, and the server's own model.
#[derive(Clone, Debug, Default)]
pub struct Access {
    /// The data directories, canonical.
    roots: Vec<PathBuf>,
    /// The server's model as named, which a request may name again.
    own_model: String,
}

impl Access {
    /// Requests may name files under `roots` (each canonicalised here, so a directory that
    /// does not exist is an error) and the model `own_model`.
    pub fn new(roots: &[PathBuf], own_model: &str) -> Result<Access, ServeError> {
        let roots = roots
            .iter()
            .map(|root| {
                let error = |source| ServeError::Data {
                    dir: root.clone(),
                    source,
                };
                let canonical = root.canonicalize().map_err(error)?;
                if canonical.is_dir() {
                    Ok(canonical)
                } else {
                    Err(error(std::io::Error::new(
                        std::io::ErrorKind::InvalidInput,
                        "not a directory",
                    )))
                }
            })
            .collect::<Result<_, _>>()?;
        Ok(Access {
            roots,
            own_model: own_model.to_string(),
        })
    }

    /// The canonical path of the regular file `file` under a data directory, or the 400 of
    /// `key` that says only that it is not one.
    fn file(&self, key: &str, file: &str) -> Result<PathBuf, Answer> {
        let refused = || {
            let what = if key == "model" {
                let compiled: Vec<&str> = registry::MODELS.iter().map(|m| m.name).collect();
                format!(
                    "neither a compiled model ({}) nor a file",
                    compiled.join(", ")
                )
            } else {
                "not a file".to_string()
            };
            let none = if self.roots.is_empty() {
                " (the server was started without --data)"
            } else {
                ""
            };
            Answer::error(
                400,
                &format!("{key}: `{file}` is {what} under the server's data directories{none}"),
            )
        };
        let path = Path::new(file);
        let candidates: Vec<PathBuf> = if path.is_absolute() {
            vec![path.to_path_buf()]
        } else {
            self.roots.iter().map(|root| root.join(path)).collect()
        };
        // a path that cannot be resolved is refused like one outside: the same message
        let canonical = candidates
            .iter()
            .filter_map(|c| c.canonicalize().ok())
            .find(|c| self.roots.iter().any(|root| c.starts_with(root)))
            .ok_or_else(refused)?;
        if !canonical.is_file() {
            return Err(Answer::error(
                400,
                &format!("{key}: `{file}` is not a regular file"),
            ));
        }
        Ok(canonical)
    }

    /// `model`, `pulse` and `t1_motion` of a request checked, each file among them replaced
    /// by its canonical path (so the command opens what was checked), or the 400 that refuses
    /// the first not allowed.
    pub fn check(
        &self,
        model: &mut Option<String>,
        pulse: &mut Option<String>,
        t1_motion: &mut Option<String>,
    ) -> Result<(), Answer> {
        if let Some(name) = model.as_deref() {
            // a compiled model's name is a file when one of that name is there to be read
            let compiled = registry::find(name).is_some() && !Path::new(name).exists();
            if name != self.own_model && !compiled {
                *model = Some(text(&self.file("model", name)?)?);
            }
        }
        if let Some(spec) = pulse.as_deref() {
            let (file, _) = pulse_file(spec);
            let rest = &spec[file.len()..];
            *pulse = Some(format!("{}{rest}", text(&self.file("pulse", file)?)?));
        }
        if let Some(spec) = t1_motion.as_deref() {
            let file = T1Spelling::parse(spec).file;
            let rest = &spec[file.len()..];
            *t1_motion = Some(format!("{}{rest}", text(&self.file("t1_motion", file)?)?));
        }
        Ok(())
    }
}

/// A canonical path as a request's text.
fn text(path: &Path) -> Result<String, Answer> {
    path.to_str()
        .map(str::to_string)
        .ok_or_else(|| Answer::error(400, "a data file's path is not UTF-8"))
}

/// The 400 of an error met reading a file a request named, without the file's text: a
/// model's diagnostics counted and placed, a measured file said unreadable; `None` for an
/// error that is not of reading a file, answered with the command's message.
pub fn file_error(error: &CommandError) -> Option<Answer> {
    let request = match error {
        CommandError::Request(request) => request,
        CommandError::Context { source, .. } => return file_error(source),
        _ => return None,
    };
    let message = match request {
        RequestError::Load { name, source } => match source {
            SpecError::Invalid(diagnostics) => {
                let count = diagnostics.0.len();
                let first = diagnostics.0.first().map_or(String::new(), |d| {
                    format!(", the first at line {}, column {}", d.line, d.column)
                });
                let problems = if count == 1 { "problem" } else { "problems" };
                format!(
                    "model: `{}` is not a valid model: {count} {problems}{first} (`whiplash \
                     check` lists them; the server quotes no file)",
                    shown(name)
                )
            }
            SpecError::Read { source, .. } => {
                format!("model: cannot read `{}`: {source}", shown(name))
            }
            SpecError::TooLarge { .. } => format!("model: `{}`: {source}", shown(name)),
        },
        RequestError::PulseFile { spec, .. } => format!(
            "pulse: `{}` cannot be read as a measured pulse (the command line says why; the \
             server quotes no file)",
            shown(spec)
        ),
        // the curve's name is its file's and its column's, a header of the file
        RequestError::Pulse { spec, source, .. } => {
            format!(
                "pulse: `{}`: {}",
                shown(spec),
                crate::command::chain(source)
            )
        }
        RequestError::T1Motion { spec, .. } => format!(
            "t1_motion: `{}` cannot be read as a T1 motion (the command line says why; the \
             server quotes no file)",
            shown(spec)
        ),
        _ => return None,
    };
    Some(Answer::error(400, &message))
}

/// A file as an answer names it: its name, without the directories the server holds it in.
fn shown(path: &str) -> &str {
    path.rsplit(['/', '\\']).next().unwrap_or(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_names_only_compiled_models_and_files_under_the_data() {
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("data");
        std::fs::create_dir_all(data.join("sub")).unwrap();
        std::fs::write(data.join("sub/sled.csv"), "t [s],a [g]\n0,0\n").unwrap();
        std::fs::write(dir.path().join("outside.csv"), "secret\n").unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink(dir.path().join("outside.csv"), data.join("link.csv")).unwrap();
        let access = Access::new(std::slice::from_ref(&data), "four-segment").unwrap();
        let canonical = data.canonicalize().unwrap().join("sub/sled.csv");
        let check = |model: Option<&str>, pulse: Option<&str>| {
            let (mut m, mut p, mut t) = (model.map(String::from), pulse.map(String::from), None);
            access
                .check(&mut m, &mut p, &mut t)
                .map(|()| (m, p))
                .map_err(|a| {
                    let json: serde_json::Value = serde_json::from_slice(&a.body).unwrap();
                    (a.status, json["error"].as_str().unwrap().to_string())
                })
        };
        assert_eq!(
            check(Some("four-segment"), None),
            Ok((Some("four-segment".into()), None))
        );
        // a relative path is under a data directory, and becomes its canonical path
        let expected = format!("{}:a", canonical.display());
        assert_eq!(
            check(None, Some("sub/../sub/sled.csv:a")),
            Ok((None, Some(expected)))
        );
        // outside, through `..`, a symlink, a file that does not exist, or a directory's name
        // all read alike, however they fail
        let outside = dir.path().join("outside.csv");
        let missing = dir.path().join("missing.csv");
        for (spec, shown) in [
            ("../outside.csv", "../outside.csv"),
            ("sub/../../outside.csv", "sub/../../outside.csv"),
            (outside.to_str().unwrap(), outside.to_str().unwrap()),
            (missing.to_str().unwrap(), missing.to_str().unwrap()),
            ("/etc/passwd", "/etc/passwd"),
            #[cfg(unix)]
            ("link.csv", "link.csv"),
        ] {
            assert_eq!(
                check(None, Some(spec)),
                Err((
                    400,
                    format!("pulse: `{shown}` is not a file under the server's data directories")
                )),
                "{spec}"
            );
        }
        assert_eq!(
            check(None, Some("sub")).unwrap_err(),
            (400, "pulse: `sub` is not a regular file".into())
        );
        let (status, message) = check(Some("/etc/passwd"), None).unwrap_err();
        assert_eq!(status, 400);
        assert!(
            message.starts_with("model: `/etc/passwd` is neither a compiled model (")
                && message.ends_with(") nor a file under the server's data directories"),
            "{message}"
        );
    }
}
