//! `unsatdem bridge`: the force–gap table of one sphere pair (columns, rows, the closed form of one isolated
//! cap) and refusals of bad input with exit code 2.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const GAMMA: f64 = 0.0728;

fn scratch_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unsatdem-bridge-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_unsatdem"))
        .arg("bridge")
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The table as (header, rows of fields).
fn table(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

const HEADER: &str = "gap,contact_angle,pendular,model,force_a,force_b,theta_a,theta_b,volume";

/// model.md §3.6 (θ = 0) and its contact-angle form: the axial force on a sphere of radius R wetted by one cap
/// of filling angle δ, F = π·R²·s·sin²δ + 2π·γ·R·sin δ·sin(δ + θ). Written here from the formula, sharing
/// nothing with the library.
fn one_cap_force(r: f64, s: f64, delta: f64, theta: f64) -> f64 {
    PI * r * r * s * delta.sin().powi(2)
        + 2.0 * PI * GAMMA * r * delta.sin() * (delta + theta).sin()
}

/// Where the toroidal root exists, the pair's force with exact integration is the closed form of one isolated
/// cap on each sphere with that row's filling angle: an independent check of the plumbing from the command
/// line through `CapillaryModel::compute` to the table. Tolerance 1e-12 relative: the exact integration is in
/// closed form and meets the single-cap closed form to that bound (docs/capillary_exact.md §7).
#[test]
fn toroidal_rows_equal_the_closed_form_of_one_cap() {
    let dir = scratch_dir("closed");
    let out = dir.join("curves.csv");
    let s = 50e3;
    let o = run(&[
        "--radii",
        "10um,30um",
        "--suction",
        "50kPa",
        "--contact-angle",
        "0,40deg",
        "--gaps",
        "-0.5um:1.5um:9",
        "--pendular",
        "toroidal",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = table(&out);
    assert_eq!(h, HEADER);
    assert_eq!(rows.len(), 2 * 9);
    let mut checked = [0, 0];
    for row in &rows {
        assert_eq!(row[2], "toroidal");
        let theta: f64 = row[1].parse().unwrap();
        let k = usize::from(theta > 0.0);
        assert!(
            (theta - [0.0, 40f64.to_radians()][k]).abs() <= 1e-15,
            "{theta}"
        );
        if row[3] != "toroidal" {
            // Past the toroidal rupture gap the bridge is dropped: no force, no caps.
            assert_eq!(row[3], "ruptured", "{row:?}");
            assert_eq!(row[4].parse::<f64>().unwrap(), 0.0);
            assert_eq!((row[6].as_str(), row[7].as_str()), ("", ""));
            continue;
        }
        let f: Vec<f64> = (4..=7).map(|k| row[k].parse().unwrap()).collect();
        let (fa, fb, da, db) = (f[0], f[1], f[2], f[3]);
        let (wa, wb) = (
            one_cap_force(10e-6, s, da, theta),
            one_cap_force(30e-6, s, db, theta),
        );
        assert!(
            (fa - wa).abs() <= 1e-12 * wa,
            "A: {fa} against {wa} ({row:?})"
        );
        assert!(
            (fb - wb).abs() <= 1e-12 * wb,
            "B: {fb} against {wb} ({row:?})"
        );
        let volume: f64 = row[8].parse().expect("a toroidal bridge has a volume");
        assert!(volume > 0.0 && volume.is_finite(), "{row:?}");
        checked[k] += 1;
    }
    assert!(checked.iter().all(|&c| c >= 5), "toroidal rows {checked:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--pendular all` gives every model in table order for every contact angle, the hemisphere bridge past
/// 2r = 4γ/s has no bridge (`none`, zero force, empty angles), and `--plot` writes a PNG.
#[test]
fn all_models_and_angles_are_tabulated_and_plotted() {
    let dir = scratch_dir("all");
    let (out, png) = (dir.join("curves.csv"), dir.join("curves.png"));
    // 2r = 4γ/s = 5.824 µm at 50 kPa: the last gap has no bridge at all.
    let o = run(&[
        "--radii",
        "10um,10um",
        "--suction",
        "50kPa",
        "--contact-angle",
        "0,0.5rad",
        "--gaps",
        "0um:6um:4",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = table(&out);
    assert_eq!(h, HEADER);
    assert_eq!(rows.len(), 2 * 3 * 4);
    let order: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r[1].as_str(), r[2].as_str()))
        .collect();
    for (k, block) in order.chunks(4).enumerate() {
        let want_angle = if k < 3 { "0e0" } else { "5e-1" };
        let want_model = ["hemisphere", "toroidal", "young_laplace"][k % 3];
        assert!(
            block.iter().all(|&b| b == (want_angle, want_model)),
            "{block:?}"
        );
    }
    for row in rows.iter().filter(|r| r[0] == "6e-6") {
        assert_eq!(row[3], "none", "{row:?}");
        assert_eq!((row[4].as_str(), row[5].as_str()), ("0e0", "0e0"));
        assert_eq!((&row[6][..], &row[7][..], &row[8][..]), ("", "", ""));
    }
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_refused_with_exit_code_2_naming_the_flag() {
    let dir = scratch_dir("bad");
    let out = dir.join("curves.csv");
    let o_ = out.to_str().unwrap();
    let good = [
        ("--radii", "10um,30um"),
        ("--suction", "50kPa"),
        ("--gaps", "0:1um:5"),
        ("--contact-angle", "0"),
        ("--pendular", "all"),
    ];
    let bad: [(&str, &str); 20] = [
        ("--radii", "10um"),
        ("--radii", "10um,30um,5um"),
        ("--radii", "10um,-3um"),
        ("--radii", "10um,0"),
        ("--radii", "10 parsec,1um"),
        ("--suction", "0"),
        ("--suction", "-5kPa"),
        ("--suction", "NaN"),
        ("--contact-angle", "90deg"),
        ("--contact-angle", "85deg"),
        ("--contact-angle", "-1deg"),
        ("--contact-angle", "NaN"),
        ("--contact-angle", "0,30grad"),
        ("--gaps", "1um:0um:5"),
        ("--gaps", "0:1um"),
        ("--gaps", "0:1um:0"),
        ("--gaps", "-20um:1um:5"),
        ("--gaps", "0:inf:5"),
        ("--pendular", "fisher"),
        ("--pendular", "toroidal,"),
    ];
    for (flag, value) in bad {
        let mut args: Vec<&str> = Vec::new();
        for (f, v) in good {
            args.extend([f, if f == flag { value } else { v }]);
        }
        args.extend(["--out", o_]);
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {err}");
        assert!(err.contains(flag), "{flag} {value}: {err}");
    }
    let o = run(&[
        "--radii",
        "10um,30um",
        "--suction",
        "50kPa",
        "--gaps",
        "0:1um:5",
        "--integration",
        "arcs",
        "--out",
        o_,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists(), "nothing is written on refusal");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--out` and `--plot` create their folders, as `run --out` does.
#[test]
fn outputs_create_their_folders() {
    let dir = scratch_dir("folders");
    let _ = std::fs::remove_dir_all(dir.join("new"));
    let (out, plot) = (dir.join("new/a/curves.csv"), dir.join("new/b/c/curves.png"));
    let o = run(&[
        "--radii",
        "10um,10um",
        "--suction",
        "50kPa",
        "--gaps",
        "0:1um:3",
        "--out",
        out.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.is_file() && plot.is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}
