//! Shared helpers of the campaign tests: the binary, scratch folders, the tiny campaign and file
//! comparisons.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_unsatdem"))
}

/// The tiny test campaign (tests/data/campaign/tiny.toml).
pub const TINY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/campaign/tiny.toml");

/// Jobs of the tiny campaign, in plan order.
pub const TINY_JOBS: [&str; 4] = [
    "prepare-dense",
    "consolidate-dense-20kPa",
    "triaxial-dense-20kPa-s0kPa",
    "triaxial-dense-20kPa-s40kPa",
];

/// An empty scratch folder of this test binary.
pub fn tmp(name: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("campaign-{name}"));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn ok(o: Output) -> Output {
    assert!(
        o.status.success(),
        "failed ({:?}): {}",
        o.status,
        stderr(&o)
    );
    o
}

/// `unsatdem --threads 2 campaign FILE --out OUT [extra]`.
pub fn campaign(file: &str, out: &Path, extra: &[&str]) -> Output {
    bin()
        .args(["--threads", "2", "campaign", file, "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// Every file under `dir` (relative path → bytes).
pub fn tree(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.insert(
                    p.strip_prefix(root).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// Modification times of every file under `dir`.
pub fn mtimes(dir: &Path) -> BTreeMap<PathBuf, std::time::SystemTime> {
    tree(dir)
        .into_keys()
        .map(|k| {
            let t = std::fs::metadata(dir.join(&k)).unwrap().modified().unwrap();
            (k, t)
        })
        .collect()
}

/// series.csv and packing.csv of every job of two campaign folders are identical, byte for byte.
pub fn assert_same_results(a: &Path, b: &Path, jobs: &[&str]) {
    for job in jobs {
        for f in ["series.csv", "packing.csv"] {
            let (pa, pb) = (
                a.join("jobs").join(job).join(f),
                b.join("jobs").join(job).join(f),
            );
            let (x, y) = (std::fs::read(&pa).unwrap(), std::fs::read(&pb).unwrap());
            assert!(x == y, "{} and {} differ", pa.display(), pb.display());
        }
    }
}

/// campaign.csv as (header, rows of fields).
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(str::to_string).collect())
        .collect();
    (header, rows)
}

pub fn copy_dir(from: &Path, to: &Path) {
    for (rel, bytes) in tree(from) {
        let p = to.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, bytes).unwrap();
    }
}
