//! `unsatdem pm`: bad values are refused with exit code 2 before any work, naming the option, the value
//! and the reason; a good run writes the CSV (exact header), the JSON and the phase images.

use std::path::{Path, PathBuf};
use std::process::Command;

fn data(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/pore")
        .join(name)
        .display()
        .to_string()
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unsatdem-pm-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const BOX: &str = "0,0,0,104um,88um,92um";

fn pm(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_unsatdem"))
        .arg("pm")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn bad_values_are_refused_with_exit_code_2() {
    let dir = tmp("bad");
    let out = dir.join("swcc.csv");
    let out = out.to_str().unwrap();
    let packing = data("cluster22.csv");
    let base = |extra: &[(&str, &str)]| {
        let mut v: Vec<String> = vec![
            "--packing".into(),
            packing.clone(),
            "--box".into(),
            BOX.into(),
            "--voxel".into(),
            "2um".into(),
            "--suctions".into(),
            "10kPa,20kPa".into(),
            "--out".into(),
            out.into(),
        ];
        for (k, val) in extra {
            if let Some(i) = v.iter().position(|x| x == k) {
                v[i + 1] = val.to_string();
            } else {
                v.push(k.to_string());
                v.push(val.to_string());
            }
        }
        v
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (base(&[("--voxel", "-1um")]), "--voxel"),
        (base(&[("--voxel", "2 furlongs")]), "--voxel"),
        (base(&[("--suctions", "10kPa,-5kPa")]), "--suctions"),
        (base(&[("--suctions", "10 psi")]), "--suctions"),
        (base(&[("--box", "0,0,0,1,1")]), "--box"),
        (base(&[("--box", "0,0,0,1e-5,-1,1e-5")]), "--box"),
        (base(&[("--access", "faces=x-,w+")]), "--access"),
        (base(&[("--access", "some")]), "--access"),
        (base(&[("--walls", "glass")]), "--walls"),
        (base(&[("--opening", "sphere")]), "--opening"),
        (base(&[("--gamma", "-0.07")]), "--gamma"),
        (base(&[("--contact-angle", "95deg")]), "--contact-angle"),
        (base(&[("--contact-angle", "85deg")]), "--contact-angle"),
        (base(&[("--contact-angle", "-5deg")]), "--contact-angle"),
        (base(&[("--contact-angle", "NaN")]), "--contact-angle"),
        (base(&[("--contact-angle", "30 grad")]), "--contact-angle"),
        (base(&[("--vti", "30kPa")]), "--vti"),
        (base(&[("--max-memory", "1kB")]), "GB"),
        (base(&[("--packing", "/nonexistent/p.csv")]), "--packing"),
        // A folder that cannot be made: its parent is a file.
        (
            base(&[("--out", &format!("{packing}/dir/s.csv"))]),
            "not a directory",
        ),
    ];
    for (args, needle) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = pm(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!Path::new(out).exists(), "{args:?} wrote output");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn writes_table_summary_and_images() {
    let dir = tmp("ok");
    let out = dir.join("swcc.csv");
    let o = pm(&[
        "--packing",
        &data("cluster22.csv"),
        "--box",
        BOX,
        "--voxel",
        "2um",
        "--suctions",
        "0,5kPa,10kPa,20kPa,40kPa,60kPa,100kPa",
        "--walls",
        "open",
        "--fit",
        "--vti",
        "20kPa",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "suction_Pa,Sr,interface_area_m2,interface_area_faces_m2,seconds,extrapolated"
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 7);
    assert_eq!(rows[0][1], "1");
    // 100 kPa: r = 1.456 µm < 2h.
    assert_eq!(rows[6][5], "true");
    assert_eq!(rows[3][5], "false");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("swcc.json")).unwrap()).unwrap();
    assert_eq!(json["grid"], serde_json::json!([52, 44, 46]));
    assert!(json["fit"]["alpha"].as_f64().unwrap() > 0.0);
    assert_eq!(json["steps"].as_array().unwrap().len(), 7);
    let vti = std::fs::read(dir.join("swcc_phase_20000Pa.vti")).unwrap();
    let head = String::from_utf8_lossy(&vti[..vti.len().min(800)]).to_string();
    assert!(head.contains("<VTKFile type=\"ImageData\""));
    assert!(head.contains("WholeExtent=\"0 52 0 44 0 46\""));
    // Header, 8-byte block length, one byte per cell, closing tags.
    let marker = b"<AppendedData encoding=\"raw\">\n_";
    let start = vti.windows(marker.len()).position(|w| w == marker).unwrap() + marker.len();
    let n = u64::from_le_bytes(vti[start..start + 8].try_into().unwrap());
    assert_eq!(n, 52 * 44 * 46);
    let cells = &vti[start + 8..start + 8 + n as usize];
    assert!(cells.iter().all(|&c| c <= 2));
    assert!(cells.contains(&0) && cells.contains(&1) && cells.contains(&2));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--box` takes six lengths with units or bare metres as one comma list (the form `bench --box` takes
/// too), and `--out` creates its folder as `run --out` does.
#[test]
fn box_has_one_form_and_out_creates_its_folder() {
    let dir = tmp("forms");
    let _ = std::fs::remove_dir_all(dir.join("new"));
    let mut boxes = Vec::new();
    for (k, form) in [
        vec![BOX.to_string()],
        vec!["0,0,0,1.04e-4,8.8e-5,9.2e-5".to_string()],
        vec!["0m,0um,0,104um,88um,92um".to_string()],
    ]
    .into_iter()
    .enumerate()
    {
        let out = dir.join(format!("new/{k}/deeper/swcc.csv"));
        let mut args = vec![
            "--packing".to_string(),
            data("cluster22.csv"),
            "--box".into(),
        ];
        args.extend(form);
        args.extend(
            [
                "--voxel",
                "2um",
                "--suctions",
                "10kPa,20kPa",
                "--out",
                out.to_str().unwrap(),
            ]
            .map(String::from),
        );
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = pm(&args);
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(out.is_file());
        let json: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.with_extension("json")).unwrap()).unwrap();
        boxes.push(json["box_m"].clone());
    }
    // The same box in every form (to rounding: 104um and 1.04e-4 need not be the same double).
    for b in &boxes {
        let corners: Vec<f64> = [&b[0], &b[1]]
            .iter()
            .flat_map(|c| c.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()))
            .collect();
        for (got, want) in corners.iter().zip([0.0, 0.0, 0.0, 104e-6, 88e-6, 92e-6]) {
            assert!((got - want).abs() <= 1e-18, "{boxes:?}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
