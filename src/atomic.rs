//! Atomic output: every file is written to a temporary sibling and renamed into place, so a killed run
//! leaves either the old file or the new one, never half of one.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary sibling `.NAME.PID.tmp` that `path` is written to before it is renamed into place.
fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Whether a file name is one of `AtomicFile`'s temporaries (`.NAME.PID.tmp`).
pub fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && name.ends_with(".tmp") && name.len() > 5
}

/// Testing aid: `UNSATDEM_TEST_FULL_DISK=NAME` makes every write of a file named NAME fail as on a full
/// disk (its temporary file is created, then written through /dev/full, which answers ENOSPC), so that the
/// tests can check what a full disk leaves behind without filling one.
const FULL_DISK_HOOK: &str = "UNSATDEM_TEST_FULL_DISK";

fn full_disk_hook(path: &Path) -> bool {
    match (std::env::var_os(FULL_DISK_HOOK), path.file_name()) {
        (Some(hook), Some(name)) => hook == name,
        _ => false,
    }
}

/// Free bytes for an unprivileged writer on the file system that holds `path`, if the system says.
pub fn free_space(path: &Path) -> Option<u64> {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = std::ffi::CString::new(path.as_os_str().as_bytes()).ok()?;
        let mut st = std::mem::MaybeUninit::<libc::statvfs>::uninit();
        // SAFETY: `c` is a NUL-terminated path and `st` is a writable statvfs that the call fills.
        let rc = unsafe { libc::statvfs(c.as_ptr(), st.as_mut_ptr()) };
        if rc != 0 {
            return None;
        }
        // SAFETY: statvfs returned 0, so it filled `st`.
        let st = unsafe { st.assume_init() };
        // The field types differ between targets (u32 on some 32-bit ones).
        #[allow(clippy::unnecessary_cast)]
        Some((st.f_bavail as u64).saturating_mul(st.f_frsize as u64))
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    {
        let _ = path;
        None
    }
}

/// `error` of writing `path`; when the disk is full, with the path and the free space in the message.
fn explain(path: &Path, error: io::Error) -> io::Error {
    let full = error.kind() == io::ErrorKind::StorageFull || error.raw_os_error() == Some(28);
    if !full {
        // The callers name the file in their own messages.
        return error;
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let free = match free_space(dir) {
        Some(b) => format!("{:.1} MiB free", b as f64 / (1u64 << 20) as f64),
        None => "free space unknown".into(),
    };
    io::Error::new(
        error.kind(),
        format!(
            "writing {}: {error} ({free} on the file system of {}); the previous version of the file, \
             if any, is intact",
            path.display(),
            dir.display()
        ),
    )
}

/// Write `bytes` to `path` atomically (temp file, fsync, rename). On any error the temporary file is
/// removed and the file at `path`, if any, is left as it was.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes).map_err(|e| explain(path, e))?;
    f.commit()
}

/// A file that appears at its path only when `commit` is called; dropped uncommitted, or if `commit`
/// fails, it vanishes.
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Opens a buffered temporary sibling of `path` to write into.
    pub fn create(path: &Path) -> io::Result<Self> {
        let temp = temp_path(path);
        let mut file = File::create(&temp).map_err(|e| explain(path, e))?;
        if full_disk_hook(path) {
            match File::options().write(true).open("/dev/full") {
                Ok(full) => file = full,
                Err(e) => {
                    let _ = std::fs::remove_file(&temp);
                    return Err(e);
                }
            }
        }
        Ok(Self {
            target: path.to_path_buf(),
            temp,
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
        })
    }

    /// Flushes and fsyncs the temporary file and renames it to its path; on an error the temporary file
    /// is removed.
    pub fn commit(mut self) -> io::Result<()> {
        let w = self.writer.take().expect("writer present until commit");
        let done = w
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|file| file.sync_all())
            .and_then(|()| std::fs::rename(&self.temp, &self.target));
        if let Err(e) = done {
            let _ = std::fs::remove_file(&self.temp);
            return Err(explain(&self.target, e));
        }
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.as_mut().expect("not committed").write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.writer.as_mut().expect("not committed").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Remove every temporary file (`.NAME.PID.tmp`) under `dir`, at any depth: those a killed writer left.
/// Only for a folder this process holds the lock of (output::lock), where no other writer can be
/// writing one. Returns how many were removed.
pub fn remove_temporaries(dir: &Path) -> io::Result<usize> {
    let mut removed = 0;
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        let kind = e.file_type()?;
        if kind.is_dir() {
            removed += remove_temporaries(&e.path())?;
        } else if kind.is_file() && is_temporary(&e.file_name().to_string_lossy()) {
            std::fs::remove_file(e.path())?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// Files under `dir`, at any depth (0 if it cannot be read).
pub fn count_files(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .flatten()
        .map(|e| match e.file_type() {
            Ok(t) if t.is_dir() => count_files(&e.path()),
            _ => 1,
        })
        .sum()
}

/// `path` made absolute and free of links, for comparing two paths that may not exist yet: the longest
/// existing ancestor is canonicalised and the rest appended.
pub fn canonical(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let abs = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    let mut rest = Vec::new();
    let mut head = abs.as_path();
    loop {
        if let Ok(p) = head.canonicalize() {
            let mut out = p;
            for part in rest.iter().rev() {
                out.push(part);
            }
            return out;
        }
        match (head.parent(), head.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                head = parent;
            }
            _ => return abs,
        }
    }
}

/// Refuse a command's output files before it writes anything: an output that is an existing folder, one
/// that is one of the command's inputs, or two outputs that are the same file (paths compared after
/// `canonical`). Each path comes with the option that named it, for the message.
pub fn check_outputs(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<(), String> {
    let ins: Vec<(&str, &Path, PathBuf)> =
        inputs.iter().map(|&(o, p)| (o, p, canonical(p))).collect();
    let mut seen: Vec<(&str, &Path, PathBuf)> = Vec::new();
    for &(opt, path) in outputs {
        if path.is_dir() {
            return Err(format!(
                "{opt} {}: is a folder; name a file to write",
                path.display()
            ));
        }
        let c = canonical(path);
        if let Some((iopt, ipath, _)) = ins.iter().find(|(_, _, ic)| *ic == c) {
            return Err(format!(
                "{opt} {}: is this command's input {iopt} {}; writing it would destroy the input \
                 (choose another output file)",
                path.display(),
                ipath.display()
            ));
        }
        if let Some((oopt, opath, _)) = seen.iter().find(|(_, _, oc)| *oc == c) {
            return Err(format!(
                "{opt} {}: is also {oopt} {}; two outputs cannot share a file",
                path.display(),
                opath.display()
            ));
        }
        seen.push((opt, path, c));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uncommitted_file_leaves_nothing() {
        let dir = std::env::temp_dir().join(format!("unsatdem-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        {
            let mut f = AtomicFile::create(&p).unwrap();
            f.write_all(b"half").unwrap();
        }
        assert!(!p.exists());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        write_atomic(&p, b"whole").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"whole");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_rename_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("unsatdem-atomic-dir-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("target")).unwrap();
        std::fs::write(dir.join("target/inside"), b"x").unwrap();
        assert!(write_atomic(&dir.join("target"), b"data").is_err());
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, vec!["target".to_string()]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn paths_compare_after_canonicalisation() {
        let dir = std::env::temp_dir().join(format!("unsatdem-atomic-same-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("a")).unwrap();
        std::fs::write(dir.join("a/p.csv"), b"x").unwrap();
        let input = dir.join("a/p.csv");
        let same = dir.join("a/../a/./p.csv");
        let new = dir.join("a/../a/new.csv");
        assert!(check_outputs(&[("--packing", &input)], &[("--out", &same)]).is_err());
        assert!(check_outputs(&[("--packing", &input)], &[("--out", &new)]).is_ok());
        let e = check_outputs(&[], &[("--out", &new), ("--json", &dir.join("a/new.csv"))]);
        assert!(e.unwrap_err().contains("--json"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
