//! `unsatdem pm --path wetting|loop --trapping none|air`: bad values refused with exit code 2 before any
//! work, naming the flag; a loop writes both branches with a `path` column and a fit per branch.

use std::path::PathBuf;
use std::process::Command;

fn data(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/pore")
        .join(name)
        .display()
        .to_string()
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unsatdem-pmw-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn pm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_unsatdem"))
        .arg("pm")
        .args(args)
        .output()
        .unwrap()
}

const BOX: &str = "0,0,0,104um,88um,92um";

fn base(out: &str, suctions: &str, extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = [
        "--packing",
        &data("cluster22.csv"),
        "--box",
        BOX,
        "--walls",
        "open",
        "--voxel",
        "2um",
        "--suctions",
        suctions,
        "--out",
        out,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

#[test]
fn bad_path_and_trapping_are_refused_naming_the_flag() {
    let dir = tmp("bad");
    let out = dir.join("swcc.csv");
    let out = out.to_str().unwrap();
    let cases: &[(&str, &[&str], &str)] = &[
        ("10kPa,20kPa", &["--path", "imbibition"], "--path"),
        (
            "10kPa,20kPa",
            &["--path", "wetting", "--trapping", "water"],
            "--trapping",
        ),
        (
            "10kPa,20kPa",
            &["--trapping", "air", "--access", "faces=x-"],
            "--trapping",
        ),
        (
            "10kPa,20kPa",
            &["--path", "wetting", "--trapping", "air"],
            "--trapping",
        ),
        (
            "10kPa,20kPa",
            &[
                "--path",
                "wetting",
                "--trapping",
                "air",
                "--access",
                "faces=x-,x+",
            ],
            "trapping",
        ),
        ("10kPa", &["--path", "loop"], "--suctions"),
        ("10kPa,10kPa", &["--path", "loop"], "--suctions"),
        (
            "10kPa,20kPa",
            &["--path", "loop", "--vti", "10kPa"],
            "--vti",
        ),
    ];
    for (suctions, extra, flag) in cases {
        let args = base(out, suctions, extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = pm(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains(flag), "{extra:?} should name {flag}: {err}");
        assert!(!std::path::Path::new(out).exists(), "{extra:?}: no output");
    }
    // --path loop without --suctions: clap's usage error, exit code 2, naming the flag.
    let o = pm(&[
        "--packing",
        &data("cluster22.csv"),
        "--path",
        "loop",
        "--out",
        out,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--suctions"));
}

#[test]
fn loop_writes_both_branches_with_a_path_column_and_two_fits() {
    let dir = tmp("loop");
    let out = dir.join("loop.csv");
    let out_s = out.to_str().unwrap();
    let args = base(
        out_s,
        "2kPa,5kPa,10kPa,15kPa,20kPa,30kPa",
        &["--path", "loop", "--access", "faces=x-", "--fit"],
    );
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = pm(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = std::fs::read_to_string(&out).unwrap();
    let mut lines = table.lines();
    assert_eq!(
        lines.next().unwrap(),
        "suction_Pa,Sr,interface_area_m2,interface_area_faces_m2,seconds,extrapolated,path"
    );
    let rows: Vec<(f64, f64, String)> = lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[0].parse().unwrap(),
                c[1].parse().unwrap(),
                c[6].to_string(),
            )
        })
        .collect();
    let order: Vec<(f64, &str)> = rows.iter().map(|r| (r.0, r.2.as_str())).collect();
    let up = [2e3, 5e3, 10e3, 15e3, 20e3, 30e3];
    let expect: Vec<(f64, &str)> = up
        .iter()
        .map(|&s| (s, "drying"))
        .chain(up.iter().rev().map(|&s| (s, "wetting")))
        .collect();
    assert_eq!(order, expect);
    // Wetting lies below drying at every suction (hysteresis), and the branches meet at the reversal.
    for k in 0..6 {
        let (d, w) = (rows[k].1, rows[11 - k].1);
        assert!(w <= d, "{} Pa: wetting {w} ≤ drying {d}", up[k]);
    }
    assert_eq!(rows[5].1, rows[6].1);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.with_extension("json")).unwrap())
            .unwrap();
    assert_eq!(json["path"], "loop");
    assert_eq!(json["trapping"], "none");
    for branch in ["drying", "wetting"] {
        assert!(
            json["fit"][branch]["alpha"].as_f64().unwrap() > 0.0,
            "{branch} fit"
        );
    }
    assert_eq!(json["steps"].as_array().unwrap().len(), 12);
    assert_eq!(json["steps"][11]["path"], "wetting");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.matches("van Genuchten").count(), 2, "{stdout}");
}

#[test]
fn wetting_keeps_air_with_trapping() {
    let dir = tmp("trap");
    let sr = |trapping: &str| -> Vec<f64> {
        let out = dir.join(format!("w-{trapping}.csv"));
        let args = base(
            out.to_str().unwrap(),
            "1kPa,10kPa,20kPa",
            &[
                "--path",
                "wetting",
                "--access",
                "faces=x-",
                "--trapping",
                trapping,
            ],
        );
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = pm(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let t = std::fs::read_to_string(&out).unwrap();
        assert!(t.starts_with(
            "suction_Pa,Sr,interface_area_m2,interface_area_faces_m2,seconds,extrapolated,path\n"
        ));
        t.lines()
            .skip(1)
            .map(|l| {
                assert!(l.ends_with(",wetting"));
                l.split(',').nth(1).unwrap().parse().unwrap()
            })
            .collect()
    };
    let (free, trapped) = (sr("none"), sr("air"));
    for (f, t) in free.iter().zip(&trapped) {
        assert!(t <= f);
    }
}
