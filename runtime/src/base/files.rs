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
///
/// The lock file lists the names of the temporaries staged under it. A writer killed
/// outright (`kill -KILL`, a power cut) leaves its lock file and its temporaries; the next
/// writer to take that lock removes the temporaries it lists, and nothing else: no file of
/// a live writer (whose lock it could not have taken) nor any file the list does not name.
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
        let lock = match self.locks.iter().position(|lock| lock.folder == folder) {
            Some(lock) => lock,
            None => {
                self.locks.push(OutputLock::acquire(folder)?);
                self.locks.len() - 1
            }
        };
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let prefix = format!(".{name}.");
        let mut builder = tempfile::Builder::new();
        builder
            .prefix(&prefix)
            .rand_bytes(RANDOM_CHARS)
            .suffix(".tmp");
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
        self.locks[lock].record(temporary.path());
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

/// Create the folder `dir` for result files, and the folders above it. A file where a
/// folder must be is named as such (the system says only "File exists" or "Not a
/// directory"), with the error kind the system gave.
pub fn create_folder(dir: &Path) -> std::io::Result<()> {
    let error = match std::fs::create_dir_all(dir) {
        Ok(()) => return Ok(()),
        Err(error) => error,
    };
    let file = dir
        .ancestors()
        .filter(|a| !a.as_os_str().is_empty())
        .find(|a| std::fs::metadata(a).is_ok_and(|m| !m.is_dir()));
    match file {
        Some(file) if file == dir => Err(std::io::Error::new(
            error.kind(),
            "a file is there, not a directory",
        )),
        Some(file) => Err(std::io::Error::new(
            error.kind(),
            format!("{} is a file, not a directory", file.display()),
        )),
        None => Err(error),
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
    /// Holds the lock; closing it releases the lock. It lists the temporaries staged under
    /// it, one name a line.
    file: std::fs::File,
    /// Whether the file system locked it (else the folder is written unlocked, and the
    /// list is neither read nor acted on).
    locked: bool,
}

/// The most of a lock file's list of temporaries read back (bytes): far more names than one
/// command stages.
const LOCK_LIST_BYTES: u64 = 1 << 16;

/// The random characters of a temporary's name (tempfile's default).
const RANDOM_CHARS: usize = 6;

/// Whether `name`, from a lock file's list, is a name [`Staged::create`] gives a temporary:
/// `.TARGET.RANDOM.tmp`, a plain name in the folder, `RANDOM` [`RANDOM_CHARS`] letters and
/// digits.
fn is_staged_name(name: &str) -> bool {
    let Some(inner) = name.strip_prefix('.').and_then(|n| n.strip_suffix(".tmp")) else {
        return false;
    };
    let Some((target, random)) = inner.rsplit_once('.') else {
        return false;
    };
    !target.is_empty()
        && random.len() == RANDOM_CHARS
        && random.chars().all(|c| c.is_ascii_alphanumeric())
        && !name.contains(['/', '\\', '\0'])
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
            let locked = match file.try_lock() {
                Ok(()) => true,
                Err(std::fs::TryLockError::WouldBlock) => {
                    return Err(std::io::Error::new(
                        std::io::ErrorKind::WouldBlock,
                        OutputBusy {
                            folder: folder.to_path_buf(),
                            lock: path,
                        },
                    ));
                }
                Err(std::fs::TryLockError::Error(_)) => false,
            };
            // The writer before may have removed the file between our open and our lock: the
            // lock then holds a file no one else will open, so try again with the one there.
            if still_at(&file, &path) {
                held.push(path.clone());
                let lock = OutputLock {
                    folder: folder.to_path_buf(),
                    path,
                    file,
                    locked,
                };
                lock.remove_stale();
                return Ok(lock);
            }
        }
    }

    /// Remove the temporaries a writer that died holding this lock listed in it, then empty
    /// the list. Only a lock really taken is read: then no live writer stages in the folder.
    fn remove_stale(&self) {
        use std::io::{Read as _, Seek as _};
        if !self.locked {
            return;
        }
        let mut list = String::new();
        let mut file = &self.file;
        let _ = file.take(LOCK_LIST_BYTES).read_to_string(&mut list);
        for name in list.lines().filter(|name| is_staged_name(name)) {
            let stale = self.folder.join(name);
            // a regular file only: never a folder, nor what a symlink points to
            if std::fs::symlink_metadata(&stale).is_ok_and(|m| m.file_type().is_file()) {
                let _ = std::fs::remove_file(&stale);
            }
        }
        let _ = self.file.set_len(0);
        let _ = file.rewind();
    }

    /// List the temporary at `path` in the lock file, so that a writer taking the lock after
    /// this one dies removes it.
    fn record(&self, path: &Path) {
        if let Some(name) = path.file_name().and_then(|n| n.to_str()) {
            let mut file = &self.file;
            let _ = file.write_all(format!("{name}\n").as_bytes());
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

    /// A writer killed outright leaves its lock file, listing its temporaries, and the
    /// temporaries: the next writer to take the lock removes those it lists and that are
    /// named as temporaries are, and nothing else.
    #[test]
    #[cfg(unix)]
    fn a_dead_writers_temporaries_are_removed_when_its_lock_is_taken() {
        let dir = tempfile::tempdir().unwrap();
        let at = |name: &str| dir.path().join(name);
        // while a writer stages, its lock lists its temporary
        let mut live = Staged::new();
        live.write(&at("table.csv"), b"partial").unwrap();
        let list = std::fs::read_to_string(at(LOCK_FILE)).unwrap();
        let staged: Vec<&str> = list.lines().collect();
        assert_eq!(staged.len(), 1, "{list}");
        assert!(staged[0].starts_with(".table.csv.") && at(staged[0]).is_file());
        drop(live);
        assert!(!at(LOCK_FILE).exists());

        // what `kill -KILL` leaves: the lock file, unlocked, and the files it lists
        let dead = ".sweep.csv.Ab12Cd.tmp";
        std::fs::write(at(dead), "half a table").unwrap();
        let unlisted = ".other.csv.Zz99Yy.tmp";
        std::fs::write(at(unlisted), "another's").unwrap();
        std::fs::write(at("notes.txt"), "the user's").unwrap();
        std::fs::create_dir(at(".dir.csv.asdfgh.tmp")).unwrap();
        std::os::unix::fs::symlink(at("notes.txt"), at(".link.csv.qwerty.tmp")).unwrap();
        let outside = tempfile::tempdir().unwrap();
        let far = outside.path().join(".far.csv.poiuyt.tmp");
        std::fs::write(&far, "elsewhere").unwrap();
        std::fs::write(
            at(LOCK_FILE),
            format!(
                "{dead}\nnotes.txt\n.dir.csv.asdfgh.tmp\n.link.csv.qwerty.tmp\n{}\n../{}/.far.csv.poiuyt.tmp\n",
                far.display(),
                outside.path().file_name().unwrap().to_string_lossy()
            ),
        )
        .unwrap();
        let mut next = Staged::new();
        next.write(&at("result.txt"), b"done").unwrap();
        assert!(!at(dead).exists(), "the dead writer's temporary is removed");
        next.commit().unwrap();
        let mut left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(
            left,
            [
                ".dir.csv.asdfgh.tmp",
                ".link.csv.qwerty.tmp",
                unlisted,
                "notes.txt",
                "result.txt"
            ]
        );
        assert!(far.exists());
        assert_eq!(
            std::fs::read_to_string(at("notes.txt")).unwrap(),
            "the user's"
        );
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
