//! Watching a run: progress lines outside a terminal, `resume` saying where it resumes, the report at the end,
//! `--version`, and the live tables (`series.csv`, `desaturation.csv` appended row by row; a kill between
//! checkpoints and a resume leave them bitwise those of an uninterrupted run).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_unsatdem"))
}

fn tmp(name: &str) -> PathBuf {
    let p = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("cli_progress-{name}"));
    let _ = std::fs::remove_dir_all(&p);
    std::fs::create_dir_all(&p).unwrap();
    p
}

fn ok(out: Output) -> Output {
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn text(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Two stages of 250 grains: about 100,000 steps, several seconds, so that a 1 s progress period prints
/// lines.
const TWO_STAGES: &str = r#"
name = "progress"
[sample]
n = 250
seed = 3
initial_porosity = 0.8
[output]
series_every = 200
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

/// A desaturation of four suction steps after a preparation; checkpoints only at stage ends.
const DESATURATION: &str = r#"
name = "live desaturation"
[sample]
n = 200
seed = 5
initial_porosity = 0.8
[capillary]
update = "adaptive"
update_interval = 1500
[pm]
voxel = "2 um"
[output]
series_every = 250
checkpoint_every = 1000000
vtk = false
[[stages]]
type = "prepare"
pressure = "10 kPa"
ufr_tolerance = 1e-2
[[stages]]
type = "desaturation"
net_stress = "10 kPa"
suctions = ["0 kPa", "10 kPa", "20 kPa", "30 kPa"]
snapshots = false
ufr_tolerance = 1e-2
"#;

/// The byte lengths a checkpoint covers, by file name: read from its header (magic, program version, the
/// table of covered lengths), as docs/outputs.md describes it.
fn covered(dir: &Path) -> Vec<(String, u64)> {
    let b = std::fs::read(dir.join("checkpoint.bin")).unwrap();
    assert_eq!(&b[..8], b"UNSATCK2", "checkpoint format");
    let u32_at = |at: usize| u32::from_le_bytes(b[at..at + 4].try_into().unwrap()) as usize;
    let mut at = 12 + u32_at(8);
    let n = u32_at(at);
    at += 4;
    (0..n)
        .map(|_| {
            let len = u32_at(at);
            let name = String::from_utf8(b[at + 4..at + 4 + len].to_vec()).unwrap();
            at += 4 + len;
            let bytes = u64::from_le_bytes(b[at..at + 8].try_into().unwrap());
            at += 8;
            (name, bytes)
        })
        .collect()
}

fn covered_len(dir: &Path, name: &str) -> u64 {
    covered(dir)
        .into_iter()
        .find(|c| c.0 == name)
        .unwrap_or_else(|| panic!("the checkpoint covers no {name}"))
        .1
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
}

#[test]
fn version_prints_the_version_and_the_commit() {
    let out = bin().arg("--version").output().unwrap();
    assert!(out.status.success());
    let line = String::from_utf8_lossy(&out.stdout).trim().to_string();
    let prefix = format!("unsatdem {} (", env!("CARGO_PKG_VERSION"));
    let commit = line
        .strip_prefix(&prefix)
        .and_then(|r| r.strip_suffix(')'))
        .unwrap_or_else(|| panic!("{line:?} is not `{prefix}COMMIT)`"));
    assert!(
        commit == "unknown" || (commit.len() >= 7 && commit.chars().all(|c| c.is_ascii_hexdigit())),
        "commit {commit:?}"
    );
}

#[test]
fn a_redirected_run_prints_progress_lines_and_its_report() {
    let root = tmp("lines");
    let scenario = root.join("p.toml");
    std::fs::write(&scenario, TWO_STAGES).unwrap();
    let out = root.join("run");
    let started = Instant::now();
    let run = ok(bin()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .args(["--progress-every", "0.25s"])
        .stderr(Stdio::piped())
        .output()
        .unwrap());
    let seconds = started.elapsed().as_secs_f64();
    let err = text(&run);
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("stage ") && !l.contains(" done at step "))
        .collect();
    // One line every 0.25 s, give or take the first and the last (a quarter second, so that even a run
    // of a second on a fast machine prints several).
    assert!(
        lines.len() as f64 >= (seconds / 0.25 - 3.0).floor(),
        "{} progress lines in {seconds:.1} s:\n{err}",
        lines.len()
    );
    assert!(
        lines.len() >= 2,
        "the run took {seconds:.1} s; lines:\n{err}"
    );
    assert!(
        lines[0].starts_with("stage 1/2 prepare · "),
        "first line: {}",
        lines[0]
    );
    for l in &lines {
        assert!(l.contains(" kPa"), "no kPa in {l}");
        assert!(
            l.chars().count() <= 100,
            "{} columns: {l}",
            l.chars().count()
        );
        // A stage that has not begun yet (between two checks) says so.
        assert!(
            l.contains("waiting for equilibrium") || l.contains(" · starting"),
            "{l}"
        );
        assert!(!l.contains(" Pa") && !l.contains("e+"), "{l}");
    }
    assert!(
        err.contains("stage 1/2 prepare done at step ")
            && err.contains("stage 2/2 consolidate done at step "),
        "{err}"
    );
    let report = out.join("report.html");
    assert!(
        err.contains(&format!("report: {}", report.display())),
        "{err}"
    );
    assert!(std::fs::metadata(&report).unwrap().len() > 1000);
}

#[test]
fn a_zero_progress_period_is_refused_and_no_report_writes_none() {
    let root = tmp("options");
    let scenario = root.join("p.toml");
    std::fs::write(&scenario, TWO_STAGES).unwrap();
    // --no-report; a zero period is refused before anything runs.
    let quiet = root.join("quiet");
    let refused = bin()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&quiet)
        .args(["--progress-every", "0"])
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(2), "{}", text(&refused));
    assert!(
        text(&refused).contains("--progress-every"),
        "{}",
        text(&refused)
    );
    assert!(!quiet.exists(), "a refused run wrote {}", quiet.display());
    for bad in ["10 parsecs", "-1s"] {
        let r = bin()
            .args(["resume", "nowhere", "--progress-every", bad])
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(2), "{bad}: {}", text(&r));
    }
    ok(bin()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&quiet)
        .args(["--no-report", "--progress-every", "2min"])
        .output()
        .unwrap());
    assert!(!quiet.join("report.html").exists());
    assert!(quiet.join("series.csv").exists());
}

#[test]
fn killed_between_checkpoints_the_series_is_live_and_resumes_bitwise() {
    let root = tmp("series");
    let scenario = root.join("p.toml");
    std::fs::write(&scenario, TWO_STAGES).unwrap();
    let run = |out: &Path, extra: &[&str]| {
        bin()
            .arg("run")
            .arg(&scenario)
            .arg("--out")
            .arg(out)
            .arg("--no-report")
            .args(extra)
            .output()
            .unwrap()
    };
    let whole = root.join("whole");
    ok(run(&whole, &[]));
    let series = read(&whole, "series.csv");

    // --abort-at-step exits as if killed, right after step 10,100: 1,100 steps past the checkpoint of step
    // 9,000, 100 steps past the row of step 10,000.
    let killed = root.join("killed");
    let out = run(&killed, &["--abort-at-step", "10100"]);
    assert_eq!(out.status.code(), Some(137), "{}", text(&out));
    let covers = covered_len(&killed, "series.csv") as usize;
    let before = read(&killed, "series.csv");
    // Rows up to step 10,000 are in the file: more than the checkpoint covers, and the same bytes.
    assert!(
        before.len() > covers && covers > 0,
        "{} bytes, the checkpoint covers {covers}",
        before.len()
    );
    assert_eq!(before[..], series[..before.len()], "rows before the resume");
    let last = String::from_utf8_lossy(&before);
    let last_step: u64 = last
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(last_step, 10000, "the last row written before the kill");
    let resumed = ok(bin()
        .arg("resume")
        .arg(&killed)
        .arg("--no-report")
        .output()
        .unwrap());
    assert!(
        text(&resumed).contains(&format!(
            "resuming {} from step 9000: stage 1/2 prepare (compression)",
            killed.display()
        )),
        "{}",
        text(&resumed)
    );
    assert!(
        read(&killed, "series.csv") == series,
        "series.csv differs after resume"
    );
    assert!(read(&killed, "packing.csv") == read(&whole, "packing.csv"));

    kill_nine_and_resume(&scenario, &root.join("sigkill"), &series);
}

/// A real kill -9 of a run once its first checkpoint is written and rows have been appended after it; then
/// its series after resume must be `series`.
fn kill_nine_and_resume(scenario: &Path, child_dir: &Path, series: &[u8]) {
    // A real kill -9 once the first checkpoint is written and rows have been appended after it.
    let mut child = bin()
        .arg("run")
        .arg(scenario)
        .arg("--out")
        .arg(child_dir)
        .arg("--no-report")
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let ck = child_dir.join("checkpoint.bin");
        let live = std::fs::metadata(child_dir.join("series.csv")).map_or(0, |m| m.len());
        if ck.exists() && std::fs::read(&ck).is_ok_and(|b| b.len() > 100) {
            let covers = covered_len(child_dir, "series.csv");
            if live > covers + 200 {
                break;
            }
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(Instant::now() < deadline, "no checkpoint within 2 minutes");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(!status.success(), "killed: {status}");
    let before = read(child_dir, "series.csv");
    assert!(before.len() as u64 >= covered_len(child_dir, "series.csv"));
    // Whatever was written up to the kill is the uninterrupted run's, but maybe for a last partial line.
    let complete = before.len() - before.iter().rev().take_while(|&&b| b != b'\n').count();
    assert_eq!(before[..complete], series[..complete]);
    ok(bin()
        .arg("resume")
        .arg(child_dir)
        .arg("--no-report")
        .output()
        .unwrap());
    assert!(
        read(child_dir, "series.csv") == series,
        "series.csv differs after kill -9 and resume"
    );
}

#[test]
fn killed_mid_desaturation_its_rows_are_live_and_resume_bitwise() {
    let root = tmp("desaturation");
    let scenario = root.join("d.toml");
    std::fs::write(&scenario, DESATURATION).unwrap();
    let run = |out: &Path, extra: &[&str]| {
        bin()
            .arg("run")
            .arg(&scenario)
            .arg("--out")
            .arg(out)
            .arg("--no-report")
            .args(extra)
            .output()
            .unwrap()
    };
    let whole = root.join("whole");
    ok(run(&whole, &[]));
    let desat = String::from_utf8(read(&whole, "desaturation.csv")).unwrap();
    let column = desat
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "step")
        .expect("a step column");
    let steps: Vec<u64> = desat
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(column).unwrap().parse().unwrap())
        .collect();
    assert_eq!(steps.len(), 4, "{desat}");
    // Killed after the third suction step was recorded, long after the last checkpoint (the preparation's end).
    let killed = root.join("killed");
    let at = steps[2] + 100;
    let out = run(&killed, &["--abort-at-step", &at.to_string()]);
    assert_eq!(out.status.code(), Some(137), "{}", text(&out));
    assert_eq!(covered_len(&killed, "desaturation.csv"), 0);
    let before = String::from_utf8(read(&killed, "desaturation.csv")).unwrap();
    assert_eq!(
        before.lines().count(),
        4,
        "header and three rows:\n{before}"
    );
    assert!(desat.starts_with(&before));
    assert!(read(&killed, "series.csv").len() as u64 > covered_len(&killed, "series.csv"));
    let resumed = ok(bin()
        .arg("resume")
        .arg(&killed)
        .arg("--no-report")
        .output()
        .unwrap());
    assert!(
        text(&resumed).contains("stage 2/2 desaturation (beginning)"),
        "{}",
        text(&resumed)
    );
    for f in ["desaturation.csv", "series.csv", "packing.csv"] {
        assert!(
            read(&killed, f) == read(&whole, f),
            "{f} differs after resume"
        );
    }
}
