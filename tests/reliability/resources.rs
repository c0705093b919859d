//! Reliability cases: resources. A run's peak memory is estimated from its scenario before anything is
//! allocated and refused above `--max-memory`; a thread count no machine can use is refused; and the
//! estimate is within 30 % of the peak resident memory measured on the demo and on a 10,000-grain run
//! (BENCHMARKS.md, "Memory of a run").

use super::support::{SMALL, bin, expect_code, listing, scratch, stderr, write};
use std::time::{Duration, Instant};
use unsatdem::lab::memory::{SampleSize, estimate};
use unsatdem::scenario::Scenario;

#[test]
fn a_billion_grains_are_refused_at_once_by_check_and_run() {
    let root = scratch("resources-billion");
    let text = SMALL.replace("n = 250", "n = 1000000000");
    let scenario = write(&root, "huge.toml", &text);
    let started = Instant::now();
    let check = bin().arg("check").arg(&scenario).output().unwrap();
    expect_code(&check, 2);
    let msg = stderr(&check);
    assert!(msg.contains("estimated peak memory"), "{msg}");
    assert!(msg.contains("for 1000000000 particles"), "{msg}");
    assert!(msg.contains("sample.n"), "{msg}");
    let out = root.join("out");
    let run = bin()
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    expect_code(&run, 2);
    assert!(stderr(&run).contains("exceeds --max-memory"));
    assert!(started.elapsed() < Duration::from_secs(10));
    assert!(!out.exists(), "nothing written: {:?}", listing(&root));
}

#[test]
fn a_lattice_of_a_billion_points_with_a_suction_is_refused() {
    let root = scratch("resources-lattice");
    let text = format!("{SMALL}\n[capillary]\nsuction = \"40 kPa\"\nlattice = 1000000001\n");
    let scenario = write(&root, "lattice.toml", &text);
    let check = bin()
        .arg("check")
        .arg(&scenario)
        .args(["--max-memory", "8GB"])
        .output()
        .unwrap();
    expect_code(&check, 2);
    let msg = stderr(&check);
    assert!(msg.contains("capillary.lattice"), "{msg}");
    assert!(msg.contains("exceeds --max-memory 8.000 GB"), "{msg}");
    // Without a suction the capillary model never runs, and the lattice costs nothing.
    let dry = write(
        &root,
        "dry.toml",
        &format!("{SMALL}\n[capillary]\nlattice = 1000000001\n"),
    );
    let check = bin()
        .arg("check")
        .arg(&dry)
        .args(["--max-memory", "8GB"])
        .output()
        .unwrap();
    expect_code(&check, 0);
}

#[test]
fn check_prints_the_estimate_and_max_memory_takes_units() {
    let root = scratch("resources-units");
    let scenario = write(&root, "small.toml", SMALL);
    let ok = bin()
        .arg("check")
        .arg(&scenario)
        .args(["--max-memory", "512MiB"])
        .output()
        .unwrap();
    expect_code(&ok, 0);
    let msg = stderr(&ok);
    assert!(msg.contains("estimated peak memory:"), "{msg}");
    assert!(msg.contains("for 250 particles"), "{msg}");
    let tight = bin()
        .arg("check")
        .arg(&scenario)
        .args(["--max-memory", "1MB"])
        .output()
        .unwrap();
    expect_code(&tight, 2);
    assert!(stderr(&tight).contains("exceeds --max-memory 0.001 GB"));
    let bad = bin()
        .arg("run")
        .arg(&scenario)
        .args(["--out", root.join("out").to_str().unwrap()])
        .args(["--max-memory", "8 parsecs"])
        .output()
        .unwrap();
    expect_code(&bad, 2);
    assert!(stderr(&bad).contains("--max-memory 8 parsecs: unknown unit"));
    assert!(!root.join("out").exists());
}

#[test]
fn a_hundred_thousand_threads_are_refused_at_once() {
    let root = scratch("resources-threads");
    let scenario = write(&root, "small.toml", SMALL);
    let started = Instant::now();
    let out = bin()
        .args(["--threads", "100000", "run"])
        .arg(&scenario)
        .arg("--out")
        .arg(root.join("out"))
        .output()
        .unwrap();
    expect_code(&out, 2);
    assert!(stderr(&out).contains("--threads 100000: more than 4 ×"));
    assert!(started.elapsed() < Duration::from_secs(10));
    assert!(!root.join("out").exists());
}

/// A run whose peak resident memory was measured (`/usr/bin/time -v`, BENCHMARKS.md).
struct Measured {
    what: &'static str,
    scenario: String,
    sample: SampleSize,
    /// "Maximum resident set size" (KiB).
    peak_kib: u64,
}

/// The demo's prepared sample as its summary.json records it (1500 spheres).
fn demo_prepared() -> SampleSize {
    let porosity = 0.3905124499246535;
    let volume = 9.089354309100893e-12;
    SampleSize {
        particles: 1500,
        r_min: 5.8506947059440465e-06,
        solid_volume: volume * (1.0 - porosity),
        box_volume: Some(volume),
    }
}

fn measured() -> Vec<Measured> {
    let demo = |name: &str| {
        std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(format!("scenarios/demo/{name}.toml")),
        )
        .unwrap()
    };
    let prepare = demo("prepare");
    let generated = SampleSize::generated(&Scenario::from_toml(&prepare, "prepare").unwrap());
    vec![
        Measured {
            what: "demo prepare",
            scenario: prepare,
            sample: generated,
            peak_kib: 10_124,
        },
        Measured {
            what: "demo desaturation",
            scenario: demo("desaturation"),
            sample: demo_prepared(),
            peak_kib: 109_668,
        },
        Measured {
            what: "demo triaxial",
            scenario: demo("triaxial"),
            sample: demo_prepared(),
            peak_kib: 115_512,
        },
        Measured {
            what: "10,000 grains, triaxial at s = 40 kPa",
            scenario: TEN_THOUSAND.into(),
            // tests/data/analysis/packing10k.csv in its cube of side 5.0189e-4 m.
            sample: SampleSize {
                particles: 10_000,
                r_min: 5.85045852e-06,
                solid_volume: 7.920683847949803e-11,
                box_volume: Some(5.018903882e-4f64.powi(3)),
            },
            peak_kib: TEN_THOUSAND_PEAK_KIB,
        },
    ]
}

/// The 10,000-grain run of BENCHMARKS.md (its packing with a `# box` line added).
const TEN_THOUSAND: &str = r#"
name = "memory: 10,000 grains, triaxial at s = 40 kPa"
[sample]
packing = "p10k.csv"
[capillary]
update_interval = 1000
[pm]
enabled = false
[output]
series_every = 500
checkpoint_every = 2000
[[stages]]
type = "triaxial"
sigma3 = "10 kPa"
suction = "40 kPa"
suction_path = "jump"
strain_per_step = 4e-7
target_axial_strain = 0.002
"#;
const TEN_THOUSAND_PEAK_KIB: u64 = 52_388;

#[test]
fn the_estimate_is_within_30_percent_of_the_measured_peaks() {
    for m in measured() {
        let s = Scenario::from_toml(&m.scenario, m.what).unwrap();
        let est = estimate(&s, &m.sample).total as f64;
        let peak = (m.peak_kib * 1024) as f64;
        let ratio = est / peak;
        assert!(
            (0.7..=1.3).contains(&ratio),
            "{}: estimate {:.1} MB against a measured peak of {:.1} MB (×{ratio:.2})",
            m.what,
            est / 1e6,
            peak / 1e6
        );
    }
}
