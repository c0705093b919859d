//! `unsatdem capillary`: output tables (columns, round-trip precision, agreement with the library) and
//! refusals of bad input with exit code 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use unsatdem::capillary::{
    BridgeModel, CapillaryModel, CapillaryOptions, CapillaryResult, NoToroidalRoot,
};
use unsatdem::geometry::{Packing, read_packing};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/capillary")
        .join(name)
}

fn scratch_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "unsatdem-capillary-cli-{tag}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_unsatdem"))
        .arg("capillary")
        .args(args)
        .output()
        .expect("the binary runs")
}

fn rows(path: &Path) -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    (
        header,
        lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect(),
    )
}

/// The per-particle table holds the library's result, every f64 round-tripping.
fn check_forces(out: &Path, p: &Packing, res: &CapillaryResult) {
    let (h, f) = rows(out);
    assert_eq!(
        h,
        "particle,Fx,Fy,Fz,Fpx,Fpy,Fpz,Ftx,Fty,Ftz,Tx,Ty,Tz,area,line_length,n_caps,n_inside,n_line"
    );
    assert_eq!(f.len(), p.len());
    for (k, (row, pi)) in f.iter().zip(&res.particles).enumerate() {
        let v: Vec<f64> = row[1..15].iter().map(|x| x.parse().unwrap()).collect();
        assert_eq!(row[0].parse::<usize>().unwrap(), k);
        let want = [
            pi.force.x,
            pi.force.y,
            pi.force.z,
            pi.pressure.x,
            pi.pressure.y,
            pi.pressure.z,
            pi.tension.x,
            pi.tension.y,
            pi.tension.z,
            pi.torque.x,
            pi.torque.y,
            pi.torque.z,
            pi.area,
            pi.line_length,
        ];
        assert_eq!(v, want, "particle {k}: f64 must round-trip");
        assert_eq!(
            row[15..].to_vec(),
            vec![
                pi.n_caps.to_string(),
                pi.n_inside.to_string(),
                pi.n_line.to_string()
            ]
        );
    }
}

/// The per-bridge table holds the library's bridges, in their order.
fn check_bridges(br: &Path, res: &CapillaryResult) {
    let (h, b) = rows(br);
    assert_eq!(
        h,
        "i,j,gap,isolated,model,theta_i,theta_j,r1,r2,volume,pendular"
    );
    assert_eq!(b.len(), res.bridges.len());
    assert!(b.iter().any(|r| r[4] == "hemisphere_fallback"));
    for (row, br) in b.iter().zip(&res.bridges) {
        assert_eq!(
            (
                row[0].parse::<u32>().unwrap(),
                row[1].parse::<u32>().unwrap()
            ),
            (br.i, br.j)
        );
        assert_eq!(row[3], br.isolated.to_string());
        assert_eq!(row[4], br.model.name());
        let v: Vec<f64> = [2, 5, 6, 7, 8]
            .iter()
            .map(|&c| row[c].parse().unwrap())
            .collect();
        assert_eq!(v, vec![br.gap, br.theta_i, br.theta_j, br.r1, br.r2]);
        assert_eq!(row[9].parse::<f64>().ok(), br.volume, "volume: {row:?}");
        assert_eq!(row[10], "toroidal");
    }
}

#[test]
fn tables_round_trip_the_library_result() {
    let dir = scratch_dir("ok");
    let (out, br) = (dir.join("forces.csv"), dir.join("bridges.csv"));
    let packing = data("packing400.csv");
    let o = run(&[
        "--packing",
        packing.to_str().unwrap(),
        "--suction",
        "100 kPa",
        "--no-toroidal-root",
        "hemisphere",
        "--line-cap",
        "nearest",
        "--out",
        out.to_str().unwrap(),
        "--bridges",
        br.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = read_packing(&packing).unwrap();
    let opts = CapillaryOptions {
        no_toroidal_root: NoToroidalRoot::Hemisphere,
        line_cap: unsatdem::capillary::LineCap::Nearest,
        ..Default::default()
    };
    let res = CapillaryModel::new(opts)
        .unwrap()
        .compute(&p.centres, &p.radii, 1e5)
        .unwrap();

    check_forces(&out, &p, &res);
    check_bridges(&br, &res);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("bridges") && stdout.contains("net capillary force"),
        "{stdout}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_is_refused_with_exit_code_2_and_writes_nothing() {
    let dir = scratch_dir("bad");
    let out = dir.join("forces.csv");
    let o_ = out.to_str().unwrap();
    let good = data("packing400.csv");
    let g = good.to_str().unwrap();
    let bad_packings = [
        ("x,y,z,radius\n0,0,0,1e-5\n3e-5,0,0,NaN\n", "line 3"),
        (
            "x,y,z,radius\n0,0,0,1e-5\n# comment\n3e-5,0,0,-1e-5\n",
            "line 4",
        ),
        ("x,y,radius\n0,0,1e-5\n", "`z`"),
        (
            "x,y,z,radius\n0,0,0,1e-5\n1e-6,0,0,2e-6\n",
            "line 2 and line 3",
        ),
    ];
    for (k, (text, needle)) in bad_packings.iter().enumerate() {
        let p = dir.join(format!("bad{k}.csv"));
        std::fs::write(&p, text).unwrap();
        let o = run(&[
            "--packing",
            p.to_str().unwrap(),
            "--suction",
            "50kPa",
            "--out",
            o_,
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(needle), "{needle}: {err}");
    }
    let refusals: [&[&str]; 15] = [
        &["--suction", "50kPa", "--integration", "arcs"],
        &["--suction", "-5kPa"],
        &["--suction", "5 bar"],
        &["--suction", "NaN"],
        &["--suction", "50kPa", "--lattice", "4000"],
        &["--suction", "50kPa", "--gamma", "0"],
        &["--suction", "50kPa", "--line-cap", "max"],
        &["--suction", "50kPa", "--no-toroidal-root", "keep"],
        &["--suction", "50kPa", "--torque", "full"],
        &["--suction", "50kPa", "--contact-angle", "90deg"],
        &["--suction", "50kPa", "--contact-angle", "80.5deg"],
        &["--suction", "50kPa", "--contact-angle", "-5deg"],
        &["--suction", "50kPa", "--contact-angle", "NaN"],
        &["--suction", "50kPa", "--contact-angle", "30grad"],
        &["--suction", "50kPa", "--pendular", "fisher"],
    ];
    for args in refusals {
        let mut a = vec!["--packing", g, "--out", o_];
        a.extend_from_slice(args);
        let o = run(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        // The contact angle and the pendular model (issue 18) are refused naming their flag.
        let flag = args[args.len() - 2];
        if flag == "--contact-angle" || flag == "--pendular" {
            assert!(err.contains(flag), "{args:?}: {err}");
        }
    }
    assert!(!out.exists(), "nothing is written on refusal");
    assert_eq!(
        std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| e
                .as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "tmp"))
            .count(),
        0
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn exact_integration_writes_the_library_result_without_lattice_counts() {
    let dir = scratch_dir("exact");
    let out = dir.join("forces.csv");
    let packing = data("packing400.csv");
    let o = run(&[
        "--packing",
        packing.to_str().unwrap(),
        "--suction",
        "50 kPa",
        "--integration",
        "exact",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, table) = rows(&out);
    let p = read_packing(&packing).unwrap();
    let lib = CapillaryModel::new(CapillaryOptions {
        integration: unsatdem::capillary::Integration::Exact,
        ..Default::default()
    })
    .unwrap()
    .compute(&p.centres, &p.radii, 5e4)
    .unwrap();
    assert_eq!(table.len(), p.len());
    for (row, iface) in table.iter().zip(&lib.particles) {
        // Columns 1..=3 are the force; 13 and 14 the area and line length; 16 and 17 the point counts.
        let f: Vec<f64> = (1..=3).map(|k| row[k].parse().unwrap()).collect();
        assert_eq!(f, iface.force.to_array().to_vec());
        assert_eq!((row[16].as_str(), row[17].as_str()), ("0", "0"));
        assert_eq!(
            (row[10].as_str(), row[11].as_str(), row[12].as_str()),
            ("0e0", "0e0", "0e0")
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Explicit defaults (θ = 0 in any unit, `--pendular toroidal`) write the same bytes as no flags; `--json`
/// holds the library's counts and the mean |F| of the wetted particles.
#[test]
fn default_angle_and_model_spelt_out_change_nothing_and_the_json_summarises() {
    let dir = scratch_dir("defaults");
    let packing = data("packing400.csv");
    let p_ = packing.to_str().unwrap();
    let mut written = Vec::new();
    for (k, extra) in [
        &[][..],
        &["--contact-angle", "0deg", "--pendular", "toroidal"][..],
        &["--contact-angle", "0"][..],
    ]
    .iter()
    .enumerate()
    {
        let (out, br, js) = (
            dir.join(format!("f{k}.csv")),
            dir.join(format!("b{k}.csv")),
            dir.join(format!("s{k}.json")),
        );
        let mut a = vec!["--packing", p_, "--suction", "50kPa"];
        a.extend_from_slice(extra);
        a.extend([
            "--out",
            out.to_str().unwrap(),
            "--bridges",
            br.to_str().unwrap(),
            "--json",
            js.to_str().unwrap(),
        ]);
        let o = run(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        written.push([out, br, js].map(|f| std::fs::read(f).unwrap()));
    }
    assert!(written.windows(2).all(|w| w[0] == w[1]));
    let p = read_packing(&packing).unwrap();
    let lib = CapillaryModel::new(CapillaryOptions::default())
        .unwrap()
        .compute(&p.centres, &p.radii, 5e4)
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&written[0][2]).unwrap();
    assert_eq!(v["pendular"], "toroidal");
    assert_eq!(v["contact_angle"].as_f64(), Some(0.0));
    let count = |m: BridgeModel| lib.bridges.iter().filter(|b| b.model == m).count() as u64;
    assert_eq!(
        v["counts"]["n_bridges"].as_u64(),
        Some(lib.bridges.len() as u64)
    );
    assert_eq!(
        v["counts"]["n_toroidal"].as_u64(),
        Some(count(BridgeModel::Toroidal))
    );
    let volume: f64 = lib.bridges.iter().filter_map(|b| b.volume).sum();
    assert_eq!(v["counts"]["pendular_volume"].as_f64(), Some(volume));
    let wetted: Vec<f64> = lib
        .particles
        .iter()
        .filter(|i| i.n_caps > 0)
        .map(|i| i.force.length())
        .collect();
    let mean = wetted.iter().sum::<f64>() / wetted.len() as f64;
    let got = v["capillary_force_mean"].as_f64().unwrap();
    assert!((got - mean).abs() <= 1e-12 * mean, "{got} against {mean}");
    assert!(v["capillary_force_anisotropy"]["a20"].as_f64().is_some());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `bench --capillary --json` prints the array of objects issue 3 names, one per suction × thread count,
/// with a whole suction in pascals as an integer. Only the shape is checked, never the time.
#[test]
fn capillary_bench_prints_the_json_it_promises() {
    let packing = data("packing400.csv");
    let o = Command::new(env!("CARGO_BIN_EXE_unsatdem"))
        .args(["bench", "--capillary", "--packing"])
        .arg(&packing)
        .args([
            "--suctions",
            "50kPa,12.5kPa",
            "--threads",
            "1",
            "--lattice",
            "1001",
            "--json",
        ])
        .output()
        .expect("the binary runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    let cases = v.as_array().expect("an array");
    assert_eq!(cases.len(), 2);
    let n = read_packing(&packing).unwrap().radii.len() as u64;
    for (c, suction) in cases.iter().zip([50_000u64, 12_500]) {
        assert_eq!(c["suction_pa"].as_u64(), Some(suction), "{c}");
        assert_eq!(c["threads"].as_u64(), Some(1));
        assert_eq!(c["lattice"].as_u64(), Some(1001));
        assert_eq!(c["particles"].as_u64(), Some(n));
        let t = c["seconds_per_update"].as_f64().expect("a number");
        assert!(t.is_finite() && t > 0.0);
    }
}

/// Every output file creates its folder (as `run --out` does); a folder that cannot be made is refused with
/// exit code 2 naming the option, and nothing is written.
#[test]
fn outputs_create_their_folders() {
    let dir = scratch_dir("folders");
    let _ = std::fs::remove_dir_all(dir.join("a"));
    let g = data("packing400.csv");
    let (out, bridges, json) = (
        dir.join("a/forces.csv"),
        dir.join("a/b/bridges.csv"),
        dir.join("a/c/d/summary.json"),
    );
    let o = run(&[
        "--packing",
        g.to_str().unwrap(),
        "--suction",
        "50kPa",
        "--lattice",
        "101",
        "--out",
        out.to_str().unwrap(),
        "--bridges",
        bridges.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.is_file() && bridges.is_file() && json.is_file());

    // Under a file: refused before any work.
    let blocked = out.join("x/forces.csv");
    let o = run(&[
        "--packing",
        g.to_str().unwrap(),
        "--suction",
        "50kPa",
        "--out",
        blocked.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--out") && err.contains("not a directory"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `bench --box` takes the box as `pm --box` does: six lengths with units or bare metres, one comma list;
/// anything else is refused with exit code 2 naming `--box`.
#[test]
fn bench_box_has_the_form_of_pm_box() {
    let packing = data("packing400.csv");
    let bench = |form: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_unsatdem"))
            .args(["bench", "--packing"])
            .arg(&packing)
            .arg("--box")
            .args(form)
            .args(["--steps", "3", "--settle", "0", "--threads", "1", "--json"])
            .output()
            .expect("the binary runs")
    };
    for form in [
        &["-20um,-20um,-20um,192um,192um,192um"][..],
        &["-2e-5,-2e-5,-2e-5,1.92e-4,1.92e-4,1.92e-4"],
    ] {
        let o = bench(form);
        assert!(
            o.status.success(),
            "{form:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
        assert_eq!(v[0]["particles"], 404, "{form:?}");
    }
    for form in [
        &["0,0,0,1um,1um"][..],
        &["0,0,0,192um,-1um,192um"],
        &["0,0,0,192 furlongs,192um,192um"],
    ] {
        let o = bench(form);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{form:?}: {err}");
        assert!(err.contains("--box"), "{form:?}: {err}");
    }
}
