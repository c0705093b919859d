//! The `run`, `resume` and `check` commands: bitwise reproducibility across thread counts and restarts,
//! and refusal of bad scenarios before anything is written (model.md §2.6, 7).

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
        (
            "[[stages]]\ntype = \"desaturation\"\nsuctions = [\"-10 kPa\"]",
            "stages[0].suctions[0]",
        ),
        (
            "[[stages]]\ntype = \"triaxial\"\nsigma3 = \"0 kPa\"",
            "stages[0].sigma3",
        ),
        (
            "[[stages]]\ntype = \"triaxial\"\ntarget_axial_strain = 0",
            "stages[0].target_axial_strain",
        ),
        (
            "[[stages]]\ntype = \"triaxial\"\naxis = \"w\"",
            "stages[0].axis",
        ),
        (
            "[capillary]\nupdate_interval = 0",
            "capillary.update_interval",
        ),
        ("[capillary]\nsuction = -1", "capillary.suction"),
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

const UNSATURATED: &str = r#"
name = "unsaturated kill and resume"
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
checkpoint_every = 1000
vtk = false
[[stages]]
type = "prepare"
pressure = "10 kPa"
ufr_tolerance = 1e-2
[[stages]]
type = "desaturation"
net_stress = "10 kPa"
suctions = ["0 kPa", "30 kPa"]
snapshots = false
ufr_tolerance = 1e-2
[[stages]]
type = "triaxial"
sigma3 = "10 kPa"
suction = "30 kPa"
suction_path = "jump"
strain_per_step = 4e-6
target_axial_strain = 0.02
snapshots = [0.0, 0.02]
ufr_tolerance = 1e-2
"#;

fn stage_ends(dir: &Path) -> Vec<u64> {
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    s["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|st| st["end_step"].as_u64().unwrap())
        .collect()
}

#[test]
fn killed_mid_suction_step_and_mid_shear_resumes_bitwise() {
    let root = tmp("unsaturated");
    let scenario = root.join("u.toml");
    std::fs::write(&scenario, UNSATURATED).unwrap();
    let run = |out: &str, extra: &[&str]| {
        bin()
            .arg("run")
            .arg(&scenario)
            .arg("--out")
            .arg(root.join(out))
            .args(extra)
            .output()
            .unwrap()
    };
    ok(run("whole", &[]));
    let ends = stage_ends(&root.join("whole"));
    assert_eq!(ends.len(), 3);
    let read = |d: &str, f: &str| std::fs::read(root.join(d).join(f)).unwrap();
    // Killed during the desaturation (between capillary updates) and during shearing.
    for (name, at) in [
        ("desat", (ends[0] + ends[1]) / 2 + 333),
        ("shear", ends[2] - 777),
    ] {
        let killed = run(name, &["--abort-at-step", &at.to_string()]);
        assert!(!killed.status.success(), "{name}: not killed at step {at}");
        ok(bin().arg("resume").arg(root.join(name)).output().unwrap());
        for f in ["series.csv", "packing.csv", "desaturation.csv"] {
            assert!(
                read("whole", f) == read(name, f),
                "{name}: {f} differs after resume"
            );
        }
    }
}
