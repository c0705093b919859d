//! The `run`, `resume` and `check` commands: bitwise reproducibility across thread counts and restarts,
//! and refusal of bad scenarios before anything is written (SPEC 2.6, 7).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_unsatdem"))
}

fn tmp(name: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_run-{name}"));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

const SMALL: &str = r#"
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
[[stages]]
type = "consolidate"
pressure = "20 kPa"
ufr_tolerance = 0.02
"#;

fn ok(out: Output) -> Output {
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn files(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    (
        std::fs::read(dir.join("series.csv")).unwrap(),
        std::fs::read(dir.join("packing.csv")).unwrap(),
    )
}

#[test]
fn bitwise_identical_for_thread_counts_and_across_resume() {
    let root = tmp("determinism");
    let scenario = root.join("small.toml");
    std::fs::write(&scenario, SMALL).unwrap();
    let run = |threads: &str, out: &str, extra: &[&str]| {
        bin()
            .args(["--threads", threads, "run"])
            .arg(&scenario)
            .arg("--out")
            .arg(root.join(out))
            .args(extra)
            .output()
            .unwrap()
    };
    ok(run("1", "t1", &[]));
    ok(run("2", "t2", &[]));
    let one = files(&root.join("t1"));
    assert_eq!(one, files(&root.join("t2")), "1 and 2 threads differ");
    let rows = String::from_utf8_lossy(&one.0).lines().count();
    assert!(rows > 10, "series has {rows} lines");

    // Killed between checkpoints, then resumed (on another thread count).
    let killed = run("2", "killed", &["--abort-at-step", "7777"]);
    assert!(!killed.status.success());
    assert!(root.join("killed/checkpoint.bin").exists());
    ok(bin()
        .args(["--threads", "1", "resume"])
        .arg(root.join("killed"))
        .output()
        .unwrap());
    assert_eq!(one, files(&root.join("killed")), "resumed run differs");
}

#[test]
fn bad_scenarios_exit_2_name_the_field_and_write_nothing() {
    let root = tmp("refusals");
    let cases = [
        ("[sample]\nn = 0", "sample.n"),
        (
            "[sample]\npsd = [[\"-1 um\", 0], [\"30 um\", 100]]",
            "sample.psd[0].diameter",
        ),
        (
            "[sample]\npsd = [[\"40 um\", 0], [\"30 um\", 100]]",
            "sample.psd",
        ),
        (
            "[sample]\npsd = [[\"10 um\", 0], [\"20 um\", 70], [\"30 um\", 50], [\"40 um\", 100]]",
            "sample.psd[2].percent",
        ),
        ("[material]\nfriction = -0.5", "material.friction"),
        ("[dem]\ntimestep_factor = 0.51", "dem.timestep_factor"),
        ("[sample]\nunknown_field = 1", "unknown_field"),
        ("[material]\nfriction = \"high\"", "material.friction"),
    ];
    for (k, (text, field)) in cases.iter().enumerate() {
        let f = root.join(format!("bad{k}.toml"));
        std::fs::write(&f, text).unwrap();
        let out_dir = root.join(format!("out{k}"));
        let out = bin()
            .arg("run")
            .arg(&f)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "case {text:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(field),
            "case {text:?}: message {err:?} lacks {field:?}"
        );
        assert!(!out_dir.exists(), "case {text:?}: output folder created");
        let out = bin().arg("check").arg(&f).output().unwrap();
        assert_eq!(out.status.code(), Some(2));
    }
}

#[test]
fn check_prints_the_resolved_scenario() {
    let root = tmp("check");
    let f = root.join("s.toml");
    std::fs::write(
        &f,
        "[sample]\nn = 42\n[material]\nkn_over_r = \"150 MPa\"\n",
    )
    .unwrap();
    let out = ok(bin().arg("check").arg(&f).output().unwrap());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("n = 42"));
    assert!(text.contains("kn_over_r = 150000000.0"));
    assert!(text.contains("timestep_factor = 0.2"));
}
