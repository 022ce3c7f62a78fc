//! Result files written all or none: every command's files go through [`Staged`].

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Result files written together, the one way every command writes its results.
///
/// Each file goes to a temporary file beside its target and all are renamed into place by
/// [`Staged::commit`], after every one is complete and synced. Dropping a `Staged` without
/// committing removes its temporaries, so a failed run leaves no partial file and overwrites
/// none from an earlier run.
#[derive(Debug, Default)]
pub struct Staged {
    files: Vec<(tempfile::NamedTempFile, PathBuf)>,
}

impl Staged {
    /// Nothing staged yet.
    pub fn new() -> Staged {
        Staged::default()
    }

    /// A new temporary file that [`Staged::commit`] renames to `target`, whose folder must
    /// exist; a folder at `target` is refused now, before anything is written.
    pub fn create(&mut self, target: &Path) -> std::io::Result<std::fs::File> {
        if target.is_dir() {
            return Err(std::io::Error::other(format!(
                "{} is a directory",
                target.display()
            )));
        }
        let folder = match target.parent() {
            Some(parent) if !parent.as_os_str().is_empty() => parent,
            _ => Path::new("."),
        };
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let temporary = tempfile::Builder::new()
            .prefix(&format!(".{name}."))
            .suffix(".tmp")
            .tempfile_in(folder)?;
        let file = temporary.as_file().try_clone()?;
        self.files.push((temporary, target.to_path_buf()));
        Ok(file)
    }

    /// Stage `contents` for `target`.
    pub fn write(&mut self, target: &Path, contents: &[u8]) -> std::io::Result<()> {
        let mut file = self.create(target)?;
        file.write_all(contents)
    }

    /// Sync every staged file and rename each into place, in the order staged; returns the
    /// targets.
    pub fn commit(self) -> std::io::Result<Vec<PathBuf>> {
        for (temporary, _) in &self.files {
            temporary.as_file().sync_all()?;
        }
        let mut written = Vec::with_capacity(self.files.len());
        for (temporary, target) in self.files {
            temporary.persist(&target).map_err(|e| e.error)?;
            written.push(target);
        }
        Ok(written)
    }
}
