//! Result files: `channels.csv` and `summary.json` of a run, `compare.json` and `fit.json` with
//! their overlays, each set written all or none through [`Staged`]; and the summary table of
//! the terminal.

use super::overlay::overlay_svg;
use crate::base::{Staged, with_unit};
use crate::compare::Comparison;
use crate::criteria::Summary;
use crate::equations::ChannelInfo;
use crate::error::{CompareError, FitError};
use crate::fit::FitResult;
use crate::simulate::Simulation;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The readable summary: scenario, channel peaks with times and units (from `channels`),
/// criteria beside thresholds.
pub fn summary_table(summary: &Summary, channels: &[ChannelInfo]) -> String {
    let mut out = String::new();
    let s = &summary.scenario;
    let _ = writeln!(out, "model {}", summary.model);
    let mut scenario = Vec::new();
    if let (Some(dv), Some(t)) = (s.delta_v, s.pulse_duration) {
        scenario.push(format!(
            "half-sine pulse {:.4} km/h over {:.4} ms",
            dv * 3.6,
            t * 1e3
        ));
    }
    match (s.head_restraint, s.backset) {
        (true, Some(b)) => scenario.push(format!("head restraint at {:.4} cm backset", b * 100.0)),
        _ => scenario.push("no head restraint".to_string()),
    }
    scenario.push(format!("awareness {}", s.awareness));
    let _ = writeln!(out, "scenario: {}", scenario.join(", "));
    let _ = writeln!(
        out,
        "\n{:<24} {:>12} {:>9} {:>12} {:>9}  unit",
        "channel", "max", "t ms", "min", "t ms"
    );
    for (name, peak) in &summary.channels {
        let unit = channels
            .iter()
            .find(|c| c.name == *name)
            .map_or("", |c| c.unit.as_str());
        let _ = writeln!(
            out,
            "{name:<24} {:>12.5} {:>9.1} {:>12.5} {:>9.1}  {unit}",
            peak.max,
            peak.t_max * 1e3,
            peak.min,
            peak.t_min * 1e3
        );
    }
    let c = &summary.criteria;
    let opt = |v: Option<f64>| v.map_or("none".to_string(), |v| format!("{v:.2} ms"));
    let _ = writeln!(out, "\ncriteria");
    let _ = writeln!(out, "  NICmax                  {:>10.3} m^2/s^2", c.nic_max);
    let _ = writeln!(
        out,
        "  Nkm                     {:>10.3}  (NFA {:.3}, NEA {:.3}, NFP {:.3}, NEP {:.3})",
        c.nkm.max, c.nkm.nfa, c.nkm.nea, c.nkm.nfp, c.nkm.nep
    );
    let _ = writeln!(
        out,
        "  head restraint contact  {} to {}",
        opt(c.hrc_start_ms),
        opt(c.hrc_end_ms)
    );
    let _ = writeln!(
        out,
        "  rebound velocity        {:>10.3} m/s",
        c.rebound_velocity
    );
    let _ = writeln!(out, "  T1 acceleration max     {:>10.3} g", c.t1_acc_max_g);
    let _ = writeln!(
        out,
        "  head-to-T1 rotation min {:>10.3} deg",
        c.head_to_t1_rotation_min_deg
    );
    match &summary.s_shape {
        Some(s) => {
            let _ = writeln!(
                out,
                "  S-shape                 {:.1} to {:.1} ms, OC flexion up to {:.3} deg, lower neck down to {:.3} deg",
                s.start_ms, s.end_ms, s.max_oc_flexion_deg, s.min_lower_extension_deg
            );
        }
        None => {
            let _ = writeln!(out, "  S-shape                 none");
        }
    }
    let _ = writeln!(
        out,
        "  ramping                 {:.3} mm at {:.1} ms",
        summary.ramping.max_rise_m * 1e3,
        summary.ramping.t_ms
    );
    let _ = writeln!(out, "\nthresholds");
    for t in &summary.thresholds {
        let verdict = if t.exceeded { "EXCEEDED" } else { "below" };
        let unit = if t.unit == "1" { "" } else { t.unit };
        let _ = writeln!(
            out,
            "  {:<22} {:>10.3} of {}{}{unit}: {verdict}",
            t.name,
            t.measured,
            t.value,
            if unit.is_empty() { "" } else { " " }
        );
    }
    let v = &summary.solver;
    let _ = writeln!(
        out,
        "\nsolver {} rtol {:e} atol {:e}: {} steps, {} rhs, {} jacobians",
        v.method, v.rtol, v.atol, v.steps, v.rhs_evals, v.jacobian_evals
    );
    out
}

/// `channels.csv`: `t [s]` then the published channels with their units, one row per
/// sample.
pub fn channels_csv(simulation: &Simulation) -> String {
    let published: Vec<usize> = (0..simulation.channels.len())
        .filter(|&i| !simulation.channels[i].auxiliary)
        .collect();
    let capacity = simulation.t.len() * published.len() * 12;
    let mut out = csv::Writer::from_writer(Vec::with_capacity(capacity));
    let header = std::iter::once("t [s]".to_string()).chain(published.iter().map(|&i| {
        let channel = &simulation.channels[i];
        with_unit(&channel.name, &channel.unit)
    }));
    // Writing to a Vec cannot fail; the results are ignored for that reason.
    let _ = out.write_record(header);
    let mut field = String::new();
    for (k, t) in simulation.t.iter().enumerate() {
        let values = std::iter::once(*t).chain(published.iter().map(|&i| simulation.columns[i][k]));
        for v in values {
            field.clear();
            let _ = write!(field, "{v}");
            let _ = out.write_field(&field);
        }
        let _ = out.write_record(None::<&[u8]>);
    }
    let bytes = out.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

/// Write `channels.csv` and `summary.json` into `dir` (created if missing), both renamed into
/// place only when both are complete, so a failure leaves no partial file.
pub fn write_results(
    dir: &Path,
    simulation: &Simulation,
    summary: &Summary,
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let json = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)? + "\n";
    let mut staged = Staged::new();
    staged.write(
        &dir.join("channels.csv"),
        channels_csv(simulation).as_bytes(),
    )?;
    staged.write(&dir.join("summary.json"), json.as_bytes())?;
    staged.commit()?;
    Ok(())
}

/// Write `DIR/compare.json` and one overlay `DIR/compare_<channel>.svg` per channel, all
/// renamed into place only when every one is complete. Returns the paths.
pub fn write_comparison(dir: &Path, comparison: &Comparison) -> Result<Vec<PathBuf>, CompareError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| CompareError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut staged = Staged::new();
    let json_path = dir.join("compare.json");
    let json = serde_json::to_string_pretty(comparison).map_err(|e| CompareError::Io {
        path: json_path.clone(),
        source: std::io::Error::other(e),
    })? + "\n";
    staged
        .write(&json_path, json.as_bytes())
        .map_err(io(&json_path))?;
    for (name, compared) in &comparison.channels {
        let chart = format!("compare_{name}.svg");
        let svg = overlay_svg(name, compared).map_err(|e| CompareError::Draw {
            chart: chart.clone(),
            message: e.to_string(),
        })?;
        let path = dir.join(&chart);
        staged.write(&path, svg.as_bytes()).map_err(io(&path))?;
    }
    staged.commit().map_err(io(dir))
}

/// Write `DIR/fit.json`, `DIR/fitted.yaml` and `DIR/fit_<channel>_start.svg` and
/// `DIR/fit_<channel>_end.svg`, all or none (`base::Staged`); the fitted model is
/// re-read by the model checker first. Returns the files written.
pub fn write_fit(dir: &Path, result: &FitResult) -> Result<Vec<PathBuf>, FitError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| FitError::Io { path, source }
    };
    let yaml = result.model.to_yaml();
    whiplash_spec::parse(&yaml, "fitted.yaml").map_err(|e| FitError::Fitted(e.to_string()))?;
    let json = serde_json::to_string_pretty(result).map_err(|e| FitError::Io {
        path: dir.join("fit.json"),
        source: std::io::Error::other(e),
    })? + "\n";
    let mut svgs = Vec::new();
    for (when, comparison) in [
        ("start", &result.start_comparison),
        ("end", &result.end_comparison),
    ] {
        for (name, compared) in &comparison.channels {
            let svg = overlay_svg(name, compared).map_err(|e| FitError::Draw {
                chart: format!("fit_{name}_{when}.svg"),
                message: e.to_string(),
            })?;
            svgs.push((dir.join(format!("fit_{name}_{when}.svg")), svg));
        }
    }
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut staged = Staged::new();
    let json_path = dir.join("fit.json");
    staged
        .write(&json_path, json.as_bytes())
        .map_err(io(&json_path))?;
    let yaml_path = dir.join("fitted.yaml");
    staged
        .write(&yaml_path, yaml.as_bytes())
        .map_err(io(&yaml_path))?;
    for (path, svg) in &svgs {
        staged.write(path, svg.as_bytes()).map_err(io(path))?;
    }
    staged.commit().map_err(io(dir))
}

impl Drop for Staged {
    /// The temporaries removed, then the locks released.
    fn drop(&mut self) {
        let mut held = held();
        for (temporary, _) in self.files.drain(..) {
            let path = temporary.path().to_path_buf();
            drop(temporary);
            held.retain(|p| *p != path);
        }
        drop(held);
        self.locks.clear();
    }
}

/// The name of a folder's output lock: a file that a writer of results into the folder
/// creates, locks (an advisory lock, `flock` on Unix) while its files are staged and
/// renamed, and removes when done.
pub const LOCK_FILE: &str = ".whiplash.lock";

/// Another writer holds the output lock of a folder: the [`std::io::Error`] of
/// [`Staged::create`] then has this as its inner error (kind `WouldBlock`).
#[derive(Debug, thiserror::Error)]
#[error(
    "{} is being written by another whiplash run (it holds {}): wait for it to finish or write elsewhere",
    folder.display(),
    lock.display()
)]
pub struct OutputBusy {
    /// The folder.
    pub folder: PathBuf,
    /// Its lock file.
    pub lock: PathBuf,
}

/// A folder's output lock, held while the value lives; removed and released on drop.
#[derive(Debug)]
struct OutputLock {
    folder: PathBuf,
    path: PathBuf,
    /// Holds the lock; closing it releases the lock.
    _file: std::fs::File,
}

impl OutputLock {
    /// Take the lock of `folder`, or fail with [`OutputBusy`] if another writer holds it.
    ///
    /// Where the file system cannot lock files (some network mounts), the folder is written
    /// unlocked, as it would be without this lock.
    fn acquire(folder: &Path) -> std::io::Result<OutputLock> {
        let path = folder.join(LOCK_FILE);
        loop {
            // held while the file is made, so that an interrupt never misses it
            let mut held = held();
            let file = std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::WouldBlock,
                        OutputBusy {
                            folder: folder.to_path_buf(),
                            lock: path,
                        },
                    ));
                }
                Err(std::fs::TryLockError::Error(_)) => {}
            }
            // The writer before may have removed the file between our open and our lock: the
            // lock then holds a file no one else will open, so try again with the one there.
            if still_at(&file, &path) {
                held.push(path.clone());
                return Ok(OutputLock {
                    folder: folder.to_path_buf(),
                    path,
                    _file: file,
                });
            }
        }
    }
}

impl Drop for OutputLock {
    /// The lock file removed while it is still locked, so that the next writer locks a new
    /// one (see [`OutputLock::acquire`]), then the lock released by closing it.
    fn drop(&mut self) {
        let mut held = held();
        #[cfg(unix)]
        let _ = std::fs::remove_file(&self.path);
        held.retain(|p| *p != self.path);
    }
}

/// Whether `path` names the file `file` is open on.
#[cfg(unix)]
fn still_at(file: &std::fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(open), Ok(named)) => open.dev() == named.dev() && open.ino() == named.ino(),
        _ => false,
    }
}

/// Elsewhere the lock file is never removed, so the file open is the one at the path.
#[cfg(not(unix))]
fn still_at(_file: &std::fs::File, _path: &Path) -> bool {
    true
}

/// The temporaries and lock files this process holds, the lock files before the
/// temporaries staged after them, for [`abandon_staged`].
static HELD: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn held() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // a panic while the list was held leaves it usable: it is only pushed to and filtered
    HELD.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Remove every temporary file and lock file of every [`Staged`] of this process, for a
/// process about to end without dropping them (on SIGINT or SIGTERM); returns how many
/// temporaries were removed. A [`Staged::commit`] under way finishes its renames first, and
/// none starts after: the caller is to end the process.
pub fn abandon_staged() -> usize {
    let held = held();
    let removed = held
        .iter()
        .rev()
        .filter(|path| std::fs::remove_file(path).is_ok())
        .filter(|path| path.file_name() != Some(std::ffi::OsStr::new(LOCK_FILE)))
        .count();
    // never released, so nothing is staged or renamed before the process ends
    std::mem::forget(held);
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[cfg(unix)]
    fn staged_files_get_the_mode_of_a_created_file() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let sibling = dir.path().join("created.txt");
        std::fs::File::create(&sibling).unwrap();
        let mut staged = Staged::new();
        staged.write(&dir.path().join("result.txt"), b"x").unwrap();
        staged.commit().unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&dir.path().join("result.txt")), mode(&sibling));
    }

    #[test]
    fn a_second_writer_into_a_folder_is_refused_until_the_first_is_done() {
        let dir = tempfile::tempdir().unwrap();
        let (one, two) = (dir.path().join("one.txt"), dir.path().join("two.txt"));
        let mut first = Staged::new();
        first.write(&one, b"first").unwrap();
        assert!(dir.path().join(LOCK_FILE).exists());
        let mut second = Staged::new();
        let error = second.write(&two, b"second").unwrap_err();
        assert_eq!(error.kind(), std::io::ErrorKind::WouldBlock);
        let busy = error.get_ref().and_then(|e| e.downcast_ref::<OutputBusy>());
        assert_eq!(
            busy.map(|b| b.folder.as_path()),
            Some(dir.path()),
            "{error}"
        );
        assert!(
            error.to_string().contains("another whiplash run"),
            "{error}"
        );
        // a second file of the first writer is no second writer
        first.write(&two, b"first").unwrap();
        assert_eq!(first.commit().unwrap(), [one.clone(), two.clone()]);
        assert!(!dir.path().join(LOCK_FILE).exists(), "the lock is removed");
        let mut third = Staged::new();
        third.write(&one, b"third").unwrap();
        drop(third);
        assert_eq!(std::fs::read_to_string(&one).unwrap(), "first");
        assert_eq!(std::fs::read_to_string(&two).unwrap(), "first");
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(left.len(), 2, "no temporary and no lock left");
    }

    #[test]
    fn a_lock_held_by_another_process_refuses_a_writer() {
        // another process holds the lock file open and locked, as `OutputLock` does
        let dir = tempfile::tempdir().unwrap();
        let lock = std::fs::File::create(dir.path().join(LOCK_FILE)).unwrap();
        lock.try_lock().unwrap();
        let mut staged = Staged::new();
        let error = staged.write(&dir.path().join("a.txt"), b"a").unwrap_err();
        assert_eq!(error.kind(), std::io::ErrorKind::WouldBlock, "{error}");
        drop(lock);
        staged.write(&dir.path().join("a.txt"), b"a").unwrap();
        staged.commit().unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.path().join("a.txt")).unwrap(),
            "a"
        );
    }
}
