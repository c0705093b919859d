//! The lock of a folder being written: an advisory exclusive lock (`flock`) on `DIR/.lock`, which holds
//! the writer's PID so that a refused second writer can name it.
//!
//! The kernel releases the lock when its process ends, however it ends (`kill -9` included): a `.lock`
//! file left by a dead process is not locked by anyone and the next writer simply takes it over. Stale
//! locks therefore need no detection by PID, which could be reused; the PID is only read back to say who
//! holds a live lock, or whose lock was taken over.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The lock file's name in a run or campaign folder.
pub const LOCK: &str = ".lock";

/// Why a folder could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another live process holds the lock.
    #[error(
        "{}: is being written by {} (lock {}); wait for it to finish or stop it",
        dir.display(),
        holder(*pid),
        dir.join(LOCK).display()
    )]
    Held {
        /// The folder.
        dir: PathBuf,
        /// The holder's PID as its lock file says, if readable.
        pid: Option<u32>,
    },
    /// The lock file could not be created or locked.
    #[error("locking {}: {error}", dir.join(LOCK).display())]
    Io {
        /// The folder.
        dir: PathBuf,
        /// What the system said.
        error: std::io::Error,
    },
}

fn holder(pid: Option<u32>) -> String {
    match pid {
        Some(p) => format!("process {p}"),
        None => "another process".into(),
    }
}

/// An exclusive lock on a folder, held until dropped; dropping it removes `DIR/.lock`.
#[derive(Debug)]
pub struct DirLock {
    file: File,
    path: PathBuf,
    /// The PID in a lock file that nobody held any more (its process ended without removing it).
    pub taken_over: Option<u32>,
}

fn read_pid(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.seek(SeekFrom::Start(0)).ok()?;
    file.read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

#[cfg(unix)]
fn same_inode(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_inode(_file: &File, path: &Path) -> bool {
    path.exists()
}

impl DirLock {
    /// Lock folder `dir` (which must exist) for this process, or say who holds it.
    pub fn acquire(dir: &Path) -> Result<Self, LockError> {
        let path = dir.join(LOCK);
        let io = |error| LockError::Io {
            dir: dir.to_path_buf(),
            error,
        };
        // A holder that ends removes the file while it still holds the lock; whoever locked the removed
        // file in between holds a lock on nothing and tries again on the new one.
        for _ in 0..64 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(io)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    return Err(LockError::Held {
                        dir: dir.to_path_buf(),
                        pid: read_pid(&mut file),
                    });
                }
                Err(TryLockError::Error(e)) => return Err(io(e)),
            }
            if !same_inode(&file, &path) {
                continue;
            }
            let taken_over = read_pid(&mut file).filter(|&p| p != std::process::id());
            file.set_len(0).map_err(io)?;
            file.seek(SeekFrom::Start(0)).map_err(io)?;
            writeln!(file, "{}", std::process::id()).map_err(io)?;
            file.sync_all().map_err(io)?;
            return Ok(Self {
                file,
                path,
                taken_over,
            });
        }
        Err(io(std::io::Error::other(
            "the lock file kept being replaced by other processes",
        )))
    }

    /// The locked folder.
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Removed while still locked (see `acquire`); closing the file then releases the lock.
        if same_inode(&self.file, &self.path) {
            let _ = std::fs::remove_file(&self.path);
        }
        let _ = self.file.unlock();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_and_the_first_one_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("unsatdem-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let first = DirLock::acquire(&dir).unwrap();
        assert_eq!(first.taken_over, None);
        match DirLock::acquire(&dir) {
            Err(LockError::Held { pid, .. }) => assert_eq!(pid, Some(std::process::id())),
            other => panic!("expected a held lock, got {other:?}"),
        }
        drop(first);
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        // A lock file nobody holds (its writer was killed) is taken over.
        std::fs::write(dir.join(LOCK), "4000000\n").unwrap();
        let again = DirLock::acquire(&dir).unwrap();
        assert_eq!(again.taken_over, Some(4_000_000));
        drop(again);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
