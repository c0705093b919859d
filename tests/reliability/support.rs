//! What the reliability cases share: the binary, scratch folders, small scenarios and the listing of the
//! files a command left behind.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The program under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_unsatdem"))
}

/// A fresh, empty scratch folder for one case.
pub fn scratch(case: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("reliability-{case}"));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

/// A small scenario that prepares 250 grains in a few seconds.
pub const SMALL: &str = r#"
name = "small"
[sample]
n = 250
seed = 11
initial_porosity = 0.8
[output]
series_every = 500
checkpoint_every = 3000
[[stages]]
type = "prepare"
pressure = "10 kPa"
ufr_tolerance = 0.02
"#;

/// Write `text` to `dir/name` and return the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The exit code, with the program's stderr in the message when it is not `code`.
pub fn expect_code(out: &Output, code: i32) {
    assert_eq!(
        out.status.code(),
        Some(code),
        "expected exit code {code}; stderr:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The program's stderr as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Every file under `dir`, relative, sorted (to check what a command left behind).
pub fn listing(dir: &Path) -> Vec<String> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.push(p.strip_prefix(root).unwrap().display().to_string());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// The temporary files (`.NAME.PID.tmp`) under `dir`.
pub fn temporaries(dir: &Path) -> Vec<String> {
    listing(dir)
        .into_iter()
        .filter(|f| f.ends_with(".tmp"))
        .collect()
}
