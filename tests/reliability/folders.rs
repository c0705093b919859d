//! Reliability cases: output folders. A folder is written by one process at a time (its lock), `--force`
//! replaces an earlier run's files and nothing else, a folder of other files is never written over, no
//! command writes over its own inputs, and no temporary file outlives an error or an interrupted writer.

use super::support::{SMALL, bin, expect_code, listing, scratch, stderr, temporaries, write};
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

/// A preparation of 1500 grains that checkpoints early and runs for a minute: a writer to collide with.
const SLOW: &str = r#"
name = "slow"
[sample]
n = 1500
seed = 1
initial_porosity = 0.85
[output]
series_every = 200
checkpoint_every = 200
[[stages]]
type = "prepare"
pressure = "10 kPa"
friction_prep = 0.001
"#;

/// Start `run SLOW --out dir` and wait until it holds the lock and has written a checkpoint.
fn slow_writer(root: &Path, dir: &Path) -> Child {
    let scenario = write(root, "slow.toml", SLOW);
    let mut child = bin()
        .args(["--threads", "1", "run"])
        .arg(&scenario)
        .arg("--out")
        .arg(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !(dir.join(".lock").is_file() && dir.join("checkpoint.bin").is_file()) {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the writer wrote no checkpoint in 2 minutes"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the writer ended early: {status}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child
}

#[test]
fn a_second_writer_is_refused_with_the_holders_pid_and_a_killed_holders_lock_is_taken_over() {
    let root = scratch("folders-lock");
    let dir = root.join("out");
    let mut child = slow_writer(&root, &dir);
    let pid = child.id();
    let lock = std::fs::read_to_string(dir.join(".lock")).unwrap();
    assert_eq!(lock.trim(), pid.to_string());
    let small = write(&root, "small.toml", SMALL);

    let run = bin()
        .arg("run")
        .arg(&small)
        .arg("--out")
        .arg(&dir)
        .arg("--force")
        .output()
        .unwrap();
    expect_code(&run, 2);
    assert!(
        stderr(&run).contains(&format!("is being written by process {pid}")),
        "{}",
        stderr(&run)
    );
    let resume = bin().arg("resume").arg(&dir).output().unwrap();
    expect_code(&resume, 2);
    assert!(stderr(&resume).contains(&format!("process {pid}")));
    // The refused writers left the folder to its holder: still its lock, its files.
    assert_eq!(
        std::fs::read_to_string(dir.join(".lock")).unwrap().trim(),
        pid.to_string()
    );

    // kill -9: the kernel releases the lock; the file with the dead PID stays and is taken over.
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(dir.join(".lock").is_file());
    let again = bin()
        .arg("run")
        .arg(&small)
        .arg("--out")
        .arg(&dir)
        .arg("--force")
        .output()
        .unwrap();
    expect_code(&again, 0);
    let msg = stderr(&again);
    assert!(
        msg.contains(&format!("took over the lock of process {pid}")),
        "{msg}"
    );
    assert!(msg.contains("--force: removed the earlier run's"), "{msg}");
    let files = listing(&dir);
    assert!(!files.iter().any(|f| f == ".lock"), "{files:?}");
    assert!(temporaries(&dir).is_empty(), "{files:?}");
    let scenario = std::fs::read_to_string(dir.join("scenario.toml")).unwrap();
    assert!(scenario.contains("name = \"small\""));
}

#[test]
fn force_removes_every_file_of_the_earlier_run_and_keeps_the_users() {
    let root = scratch("folders-force");
    let dir = root.join("out");
    let small = write(&root, "small.toml", SMALL);
    let first = bin()
        .arg("run")
        .arg(&small)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    expect_code(&first, 0);
    let fresh = listing(&dir);
    // What an earlier, longer run would have left: a snapshot, a desaturation table, a temporary.
    std::fs::create_dir_all(dir.join("snapshots/old")).unwrap();
    write(&dir, "snapshots/old/analysis.json", "{}");
    write(&dir, "desaturation.csv", "suction\n1\n");
    write(&dir, ".series.csv.999999.tmp", "half");
    write(&dir, "notes.txt", "my notes");

    let refused = bin()
        .arg("run")
        .arg(&small)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    expect_code(&refused, 2);
    assert!(stderr(&refused).contains("holds an earlier run"));
    assert!(dir.join("desaturation.csv").is_file());

    let forced = bin()
        .arg("run")
        .arg(&small)
        .arg("--out")
        .arg(&dir)
        .arg("--force")
        .output()
        .unwrap();
    expect_code(&forced, 0);
    let msg = stderr(&forced);
    assert!(
        msg.contains("kept 1 file(s) it did not write: notes.txt"),
        "{msg}"
    );
    let mut want = fresh.clone();
    want.push("notes.txt".into());
    want.sort();
    assert_eq!(listing(&dir), want);
    assert_eq!(
        std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
        "my notes"
    );
}

#[test]
fn a_run_that_died_before_its_first_checkpoint_is_still_a_run_folder() {
    let root = scratch("folders-early");
    let dir = root.join("out");
    let small = write(&root, "small.toml", SMALL);
    expect_code(
        &bin()
            .arg("run")
            .arg(&small)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap(),
        0,
    );
    // Only the resolved scenario and a table: recognised by the scenario that reads back to itself.
    for f in listing(&dir) {
        if f != "scenario.toml" && f != "series.csv" {
            let p = dir.join(&f);
            let _ = std::fs::remove_file(&p);
        }
    }
    let _ = std::fs::remove_dir_all(dir.join("snapshots"));
    let plain = bin()
        .arg("run")
        .arg(&small)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    expect_code(&plain, 2);
    assert!(
        stderr(&plain).contains("holds an earlier run"),
        "{}",
        stderr(&plain)
    );
    let forced = bin()
        .arg("run")
        .arg(&small)
        .arg("--out")
        .arg(&dir)
        .arg("--force")
        .output()
        .unwrap();
    expect_code(&forced, 0);
}

#[test]
fn a_folder_of_other_files_is_never_written_over() {
    let root = scratch("folders-foreign");
    let dir = root.join("mine");
    std::fs::create_dir_all(&dir).unwrap();
    write(&dir, "series.csv", "my own series\n");
    write(&dir, "data.txt", "x");
    let before = listing(&dir);
    let small = write(&root, "small.toml", SMALL);
    for force in [false, true] {
        let mut cmd = bin();
        cmd.arg("run").arg(&small).arg("--out").arg(&dir);
        if force {
            cmd.arg("--force");
        }
        let out = cmd.output().unwrap();
        expect_code(&out, 2);
        let msg = stderr(&out);
        assert!(
            msg.contains("is not empty and holds no run of unsatdem (data.txt, series.csv)"),
            "{msg}"
        );
        if force {
            assert!(msg.contains("never files it did not write"), "{msg}");
        }
        assert_eq!(listing(&dir), before);
        assert_eq!(
            std::fs::read_to_string(dir.join("series.csv")).unwrap(),
            "my own series\n"
        );
    }
    // --out naming a file.
    let file = write(&root, "a-file", "x");
    let out = bin()
        .arg("run")
        .arg(&small)
        .arg("--out")
        .arg(&file)
        .output()
        .unwrap();
    expect_code(&out, 2);
    assert!(stderr(&out).contains("is a file, not a folder"));
}

#[test]
fn no_command_writes_over_its_own_inputs() {
    let root = scratch("folders-inputs");
    // run: a folder's own scenario.toml run again into it.
    let dir = root.join("out");
    let small = write(&root, "small.toml", SMALL);
    expect_code(
        &bin()
            .arg("run")
            .arg(&small)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap(),
        0,
    );
    let own = dir.join("scenario.toml");
    let before = std::fs::read(&own).unwrap();
    let out = bin()
        .arg("run")
        .arg(root.join("out/../out/scenario.toml"))
        .arg("--out")
        .arg(&dir)
        .arg("--force")
        .output()
        .unwrap();
    expect_code(&out, 2);
    assert!(stderr(&out).contains("overwrite its own scenario file"));
    assert_eq!(std::fs::read(&own).unwrap(), before);

    // run: sample.from is the output folder.
    let branch = write(
        &root,
        "branch.toml",
        "name = \"b\"\n[sample]\nfrom = \"out\"\n[[stages]]\ntype = \"consolidate\"\npressure = \"20 kPa\"\n",
    );
    let out = bin()
        .arg("run")
        .arg(&branch)
        .arg("--out")
        .arg(&dir)
        .arg("--force")
        .output()
        .unwrap();
    expect_code(&out, 2);
    assert!(
        stderr(&out).contains("sample.from = \"out\""),
        "{}",
        stderr(&out)
    );
    assert_eq!(std::fs::read(&own).unwrap(), before);
}

#[test]
fn capillary_and_pm_never_write_over_their_inputs() {
    let root = scratch("folders-inputs-tools");
    // capillary --packing p.csv --out ./p.csv
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/capillary/packing400.csv");
    let p = root.join("p.csv");
    std::fs::copy(&data, &p).unwrap();
    let original = std::fs::read(&p).unwrap();
    let out = bin()
        .current_dir(&root)
        .args([
            "capillary",
            "--packing",
            "p.csv",
            "--suction",
            "40kPa",
            "--out",
            "./p.csv",
        ])
        .output()
        .unwrap();
    expect_code(&out, 2);
    assert!(stderr(&out).contains("is this command's input --packing"));
    assert_eq!(std::fs::read(&p).unwrap(), original);

    // pm --out s.csv --json s.csv (on the packing with its box recorded)
    let boxed = format!(
        "# box 0,0,0,1.72e-4,1.72e-4,1.72e-4\n{}",
        String::from_utf8(original.clone()).unwrap()
    );
    write(&root, "q.csv", &boxed);
    let out = bin()
        .current_dir(&root)
        .args([
            "pm",
            "--packing",
            "q.csv",
            "--suctions",
            "10kPa",
            "--out",
            "s.csv",
            "--json",
            "s.csv",
        ])
        .output()
        .unwrap();
    expect_code(&out, 2);
    assert!(
        stderr(&out).contains("two outputs cannot share a file"),
        "{}",
        stderr(&out)
    );
    assert!(!root.join("s.csv").exists());

    // capillary --out DIR: refused, no temporary left in DIR.
    let folder = root.join("folder");
    std::fs::create_dir_all(&folder).unwrap();
    let out = bin()
        .current_dir(&root)
        .args([
            "capillary",
            "--packing",
            "p.csv",
            "--suction",
            "40kPa",
            "--out",
            "folder",
        ])
        .output()
        .unwrap();
    expect_code(&out, 2);
    assert!(listing(&folder).is_empty());
    assert_eq!(listing(&root), ["p.csv", "q.csv"]);
}

#[test]
fn resume_removes_the_temporaries_of_a_killed_writer() {
    let root = scratch("folders-orphans");
    let dir = root.join("out");
    let small = write(&root, "small.toml", SMALL);
    let killed = bin()
        .arg("run")
        .arg(&small)
        .arg("--out")
        .arg(&dir)
        .args(["--abort-at-step", "3500"])
        .output()
        .unwrap();
    expect_code(&killed, 137);
    // What writers killed in the middle of a write leave (any PID).
    write(&dir, ".checkpoint.bin.999999.tmp", "half a checkpoint");
    write(&dir, ".series.csv.1.tmp", "half a table");
    let resumed = bin().arg("resume").arg(&dir).output().unwrap();
    expect_code(&resumed, 0);
    assert!(
        stderr(&resumed).contains("removed 2 temporary file(s)"),
        "{}",
        stderr(&resumed)
    );
    assert!(temporaries(&dir).is_empty(), "{:?}", listing(&dir));
    assert!(!dir.join(".lock").exists());
}

#[test]
fn a_full_disk_leaves_the_previous_checkpoint_and_no_temporary() {
    let root = scratch("folders-full");
    let dir = root.join("out");
    let small = write(&root, "small.toml", SMALL);
    let killed = bin()
        .arg("run")
        .arg(&small)
        .arg("--out")
        .arg(&dir)
        .args(["--abort-at-step", "3500"])
        .output()
        .unwrap();
    expect_code(&killed, 137);
    let checkpoint = std::fs::read(dir.join("checkpoint.bin")).unwrap();
    let before = listing(&dir);
    // Every write of checkpoint.bin now fails as on a full disk (ENOSPC through /dev/full).
    let full = bin()
        .arg("resume")
        .arg(&dir)
        .env("UNSATDEM_TEST_FULL_DISK", "checkpoint.bin")
        .output()
        .unwrap();
    expect_code(&full, 1);
    let msg = stderr(&full);
    assert!(msg.contains("checkpoint.bin"), "{msg}");
    assert!(msg.contains("MiB free on the file system of"), "{msg}");
    assert!(msg.contains("intact"), "{msg}");
    assert_eq!(
        std::fs::read(dir.join("checkpoint.bin")).unwrap(),
        checkpoint
    );
    assert!(temporaries(&dir).is_empty(), "{:?}", listing(&dir));
    assert!(!dir.join(".lock").exists());
    // The tables the failed sitting appended are those of its steps; the files are the same ones.
    let after: Vec<String> = listing(&dir);
    assert_eq!(after, before);
    // And the run still resumes to its end once the disk has room again.
    expect_code(&bin().arg("resume").arg(&dir).output().unwrap(), 0);
}
