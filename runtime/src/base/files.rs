//! Result files written all or none: every command's files go through [`Staged`], which
//! also holds the output folder's lock and removes its files on an interrupt.

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// Result files written together, the one way every command writes its results.
///
/// Each file goes to a temporary file beside its target and all are renamed into place by
/// [`Staged::commit`], after every one is complete and synced. Dropping a `Staged` without
/// committing removes its temporaries, so a failed run leaves no partial file and overwrites
/// none from an earlier run.
///
/// The temporaries get the permissions [`std::fs::File::create`] would give (`0666` less the
/// umask on Unix), not the owner-only ones of a temporary file, so a report can be read by
/// whoever could read it written directly.
///
/// The first file staged in a folder takes that folder's [output lock](LOCK_FILE), held
/// until the `Staged` is committed or dropped: a second writer into the same folder, in this
/// process or another, fails at once with [`OutputBusy`] instead of renaming its files among
/// the first one's.
#[derive(Debug, Default)]
pub struct Staged {
    files: Vec<(tempfile::NamedTempFile, PathBuf)>,
    locks: Vec<OutputLock>,
}

impl Staged {
    /// Nothing staged yet.
    pub fn new() -> Staged {
        Staged::default()
    }

    /// A new temporary file that [`Staged::commit`] renames to `target`, whose folder must
    /// exist; a folder at `target` is refused now, before anything is written, and so is a
    /// folder another writer holds the lock of ([`OutputBusy`]).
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
        if !self.locks.iter().any(|lock| lock.folder == folder) {
            self.locks.push(OutputLock::acquire(folder)?);
        }
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            // as `File::create`: the mode is 0666 and the umask takes its bits away
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        // registered before the file exists, so that an interrupt never misses it
        let mut held = held();
        let temporary = builder.tempfile_in(folder)?;
        held.push(temporary.path().to_path_buf());
        drop(held);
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
    /// targets. An interrupt ([`abandon_staged`]) waits for the renames to finish, so it
    /// never leaves some of the files renamed and the others not.
    pub fn commit(mut self) -> std::io::Result<Vec<PathBuf>> {
        for (temporary, _) in &self.files {
            temporary.as_file().sync_all()?;
        }
        let mut held = held();
        let mut written = Vec::with_capacity(self.files.len());
        let mut files = std::mem::take(&mut self.files).into_iter();
        for (temporary, target) in files.by_ref() {
            let path = temporary.path().to_path_buf();
            let renamed = temporary.persist(&target);
            held.retain(|p| *p != path);
            match renamed {
                Ok(_) => written.push(target),
                Err(error) => {
                    // this temporary goes with `error`, the ones not renamed with `self`
                    self.files.extend(files);
                    drop(held);
                    return Err(error.error);
                }
            }
        }
        drop(held);
        Ok(written)
    }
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
