//! VTK XML output read back by a real VTK reader (Python `vtk`): point and cell counts, array names
//! and value ranges of particles.vtp, contacts.vtp, caps.vtp and the .pvd collections.

mod analysis_support;

use std::path::{Path, PathBuf};
use std::process::Command;
use unsatdem::analysis::{AnalysisOptions, analyse};
use unsatdem::output::snapshot_files::write_snapshot;
use unsatdem::output::vtk::{
    BRIDGE_ARRAYS, CAP_ARRAYS, CONTACT_ARRAYS, CapMesh, FIELD_ARRAYS, Liquid, PARTICLE_ARRAYS,
    WALL_ARRAYS, cap_force, read_pvd,
};
use unsatdem::snapshot::Snapshot;

/// A Python interpreter that imports `vtk`, or None (the test then says it is skipped; under CI it
/// fails instead, since CI installs python3-vtk9).
fn vtk_python() -> Option<String> {
    let mut candidates = vec!["python3".to_string(), "/usr/bin/python3".to_string()];
    if let Ok(p) = std::env::var("UNSATDEM_VTK_PYTHON") {
        candidates.insert(0, p);
    }
    candidates.into_iter().find(|py| {
        Command::new(py)
            .args(["-c", "import vtk"])
            .output()
            .is_ok_and(|o| o.status.success())
    })
}

const READER: &str = r#"
import json, sys, os
import xml.etree.ElementTree as ET
import vtk

class Errors:
    def __init__(self):
        self.n = 0
    def __call__(self, obj, event):
        self.n += 1

def read(path):
    r = vtk.vtkXMLPolyDataReader()
    errors = Errors()
    r.AddObserver("ErrorEvent", errors)
    r.SetFileName(path)
    r.Update()
    d = r.GetOutput()
    def arrays(data):
        out = {}
        for k in range(data.GetNumberOfArrays()):
            a = data.GetArray(k)
            out[a.GetName()] = {
                "components": a.GetNumberOfComponents(),
                "tuples": a.GetNumberOfTuples(),
                "range": list(a.GetRange(-1 if a.GetNumberOfComponents() > 1 else 0)),
            }
        return out
    def field(data):
        out = {}
        for k in range(data.GetNumberOfArrays()):
            a = data.GetAbstractArray(k)
            vals = [a.GetValue(i) for i in range(a.GetNumberOfValues())]
            # JSON has no NaN: null stands for it.
            out[a.GetName()] = [None if isinstance(v, float) and v != v else v for v in vals]
        return out
    return {
        "errors": errors.n + r.GetErrorCode(),
        "field": field(d.GetFieldData()),
        "field_order": [d.GetFieldData().GetAbstractArray(k).GetName() for k in range(d.GetFieldData().GetNumberOfArrays())],
        "points": d.GetNumberOfPoints(),
        "bounds": list(d.GetBounds()),
        "verts": d.GetNumberOfVerts(),
        "lines": d.GetNumberOfLines(),
        "polys": d.GetNumberOfPolys(),
        "point_arrays": arrays(d.GetPointData()),
        "point_order": [d.GetPointData().GetArrayName(k) for k in range(d.GetPointData().GetNumberOfArrays())],
        "cell_order": [d.GetCellData().GetArrayName(k) for k in range(d.GetCellData().GetNumberOfArrays())],
        "cell_arrays": arrays(d.GetCellData()),
    }

out = {}
for path in sys.argv[1:]:
    if path.endswith(".pvd"):
        root = ET.parse(path).getroot()
        base = os.path.dirname(path)
        sets = root.find("Collection").findall("DataSet")
        datasets = []
        for s in sets:
            d = read(os.path.join(base, s.get("file")))
            datasets.append({"timestep": float(s.get("timestep")), "file": s.get("file"),
                             "points": d["points"], "errors": d["errors"], "field": d["field"],
                             "bounds": d["bounds"], "lines": d["lines"], "polys": d["polys"],
                             "cell_arrays": d["cell_arrays"]})
        out[path] = {"datasets": datasets}
    else:
        out[path] = read(path)
print(json.dumps(out))
"#;

fn read_back(py: &str, files: &[PathBuf]) -> serde_json::Value {
    let out = Command::new(py)
        .arg("-c")
        .arg(READER)
        .args(files)
        .output()
        .expect("run python");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "VTK reader failed: {stderr}");
    assert!(!stderr.contains("ERROR"), "VTK reported errors: {stderr}");
    serde_json::from_slice(&out.stdout).expect("reader JSON")
}

fn names(v: &serde_json::Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect()
}

fn range(v: &serde_json::Value, group: &str, name: &str) -> (f64, f64) {
    let r = &v[group][name]["range"];
    (r[0].as_f64().unwrap(), r[1].as_f64().unwrap())
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("unsatdem-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn vtk_files_read_back_in_vtk() {
    let Some(py) = vtk_python() else {
        let msg = "VTK read-back test SKIPPED: no Python with the `vtk` module \
                   (install python3-vtk9, or set UNSATDEM_VTK_PYTHON)";
        if std::env::var_os("CI").is_some() {
            panic!("{msg}; CI must not skip this test");
        }
        eprintln!("{msg}");
        return;
    };
    let dir = temp_dir("vtk");
    let mut snap = analysis_support::wetted_lattice();
    let a = analyse(&snap, &AnalysisOptions::default());
    write_snapshot(&dir, "s0", &snap, &a, true).unwrap();
    // A second, dry snapshot later in time: the collections must list both.
    snap.time *= 2.0;
    snap.capillary = None;
    write_snapshot(
        &dir,
        "s1",
        &snap,
        &analyse(&snap, &AnalysisOptions::default()),
        true,
    )
    .unwrap();
    // Rewriting a snapshot replaces its entry instead of duplicating it.
    write_snapshot(
        &dir,
        "s1",
        &snap,
        &analyse(&snap, &AnalysisOptions::default()),
        true,
    )
    .unwrap();

    let s0 = dir.join("snapshots/s0");
    let files = vec![
        s0.join("particles.vtp"),
        s0.join("contacts.vtp"),
        s0.join("caps.vtp"),
        dir.join("snapshots/s1/caps.vtp"),
        dir.join("particles.pvd"),
        dir.join("contacts.pvd"),
        dir.join("caps.pvd"),
        s0.join("walls.vtp"),
        s0.join("bridges.vtp"),
        dir.join("walls.pvd"),
        dir.join("bridges.pvd"),
    ];
    let got = read_back(&py, &files);
    let key = |p: &Path| p.to_str().unwrap().to_string();
    let snap = analysis_support::wetted_lattice();
    check_particles(&got[key(&files[0])], &snap);
    check_contacts(&got[key(&files[1])], &snap);
    check_caps(&got[key(&files[2])], &snap);
    let (n, nw) = (snap.positions.len(), snap.wall_contacts.len());
    // The dry snapshot writes an empty but valid caps file.
    assert_eq!(got[key(&files[3])]["points"], 0);
    assert_eq!(got[key(&files[3])]["errors"], 0);

    check_walls_bridges_fields(&got, &files, &snap);
    for (pvd, points) in [(4usize, n), (5, n + nw), (9, 8), (10, n)] {
        let sets = got[key(&files[pvd])]["datasets"]
            .as_array()
            .unwrap()
            .clone();
        assert_eq!(sets.len(), 2, "{}", files[pvd].display());
        assert_eq!(sets[0]["points"], points);
        assert!(sets[0]["timestep"].as_f64().unwrap() < sets[1]["timestep"].as_f64().unwrap());
    }
    let entries = read_pvd(&files[4]).unwrap();
    assert_eq!(entries[1].file, "snapshots/s1/particles.vtp");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// walls.vtp and bridges.vtp of the wetted lattice (files 7 and 8), and the field data of every file.
fn check_walls_bridges_fields(got: &serde_json::Value, files: &[PathBuf], snap: &Snapshot) {
    let at = |k: usize| &got[files[k].to_str().unwrap()];
    check_walls(at(7), snap);
    check_bridges(at(8), snap);
    // Outside a run every file says when it was taken, with no stage and no shear.
    for f in [0, 1, 2, 7, 8] {
        check_fields(&at(f)["field"], snap, (-1, "none"), None);
    }
    for f in [2, 8] {
        assert_eq!(
            at(f)["field"]["model_legend"],
            serde_json::json!([
                "hemisphere",
                "toroidal",
                "ruptured",
                "hemisphere_fallback",
                "young_laplace",
                "pendular_hemisphere"
            ]),
            "{}",
            files[f].display()
        );
    }
}

/// The field data of a frame: its moment, stage and axial strain (None: NaN, read back as null).
fn check_fields(
    field: &serde_json::Value,
    snap: &Snapshot,
    stage: (i64, &str),
    axial_strain: Option<f64>,
) {
    assert_eq!(field["step"][0], snap.step);
    assert_eq!(field["time"][0].as_f64(), Some(snap.time));
    assert_eq!(field["TimeValue"][0].as_f64(), Some(snap.time));
    assert_eq!(field["suction"][0].as_f64(), Some(snap.suction));
    assert_eq!(field["stage"][0], stage.0);
    assert_eq!(field["stage_kind"][0], stage.1);
    assert_eq!(field["axial_strain"][0].as_f64(), axial_strain);
    for name in FIELD_ARRAYS {
        assert_eq!(field[name].as_array().map(Vec::len), Some(1), "{name}");
    }
}

/// walls.vtp: the box of the snapshot as six outward quads with their stresses.
fn check_walls(w: &serde_json::Value, snap: &Snapshot) {
    assert_eq!(w["errors"], 0);
    assert_eq!(w["points"], 8);
    assert_eq!(w["polys"], 6);
    assert_eq!(names(&w["cell_order"]), WALL_ARRAYS);
    let b = &snap.bounds;
    let want = [b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z];
    let got: Vec<f64> = w["bounds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(got, want);
    let lo = snap
        .wall_stress
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let hi = snap.wall_stress.iter().copied().fold(0.0, f64::max);
    assert_eq!(range(w, "cell_arrays", "normal_stress"), (lo, hi));
    assert_eq!(range(w, "cell_arrays", "wall"), (1.0, 6.0));
    assert_eq!(w["cell_arrays"]["normal"]["components"], 3);
}

/// bridges.vtp: one line per bridge of the capillary result, the cap force of model.md §3.6.
fn check_bridges(b: &serde_json::Value, snap: &Snapshot) {
    let bridges = &snap.capillary.as_ref().unwrap().bridges;
    assert_eq!(b["errors"], 0);
    assert_eq!(b["points"], snap.positions.len());
    assert_eq!(b["lines"], bridges.len());
    assert_eq!(names(&b["cell_order"]), BRIDGE_ARRAYS);
    assert_eq!(range(b, "cell_arrays", "model"), (0.0, 2.0));
    assert_eq!(range(b, "cell_arrays", "isolated"), (0.0, 1.0));
    assert_eq!(b["cell_arrays"]["force"]["components"], 3);
    assert_eq!(b["cell_arrays"]["particles"]["components"], 2);
    let water = Liquid {
        surface_tension: 0.0728,
        contact_angle: 0.0,
    };
    let f_max = bridges
        .iter()
        .filter(|b| b.model != unsatdem::capillary::BridgeModel::Ruptured)
        .map(|b| cap_force(snap.radii[b.i as usize], b.theta_i, snap.suction, water))
        .fold(0.0, f64::max);
    let (lo, hi) = range(b, "cell_arrays", "force_magnitude");
    assert_eq!(lo, 0.0, "the ruptured bridge carries no force");
    assert!((hi - f_max).abs() <= 1e-15 * f_max, "{hi} vs {f_max}");
    // The closed form at θ = 0, written out here: (π·R²·s + 2π·γ·R)·sin²δ at the widest cap (equal radii).
    let delta = bridges
        .iter()
        .filter(|b| b.model != unsatdem::capillary::BridgeModel::Ruptured)
        .map(|b| b.theta_i)
        .fold(0.0, f64::max);
    let r = snap.radii[0];
    let pi = std::f64::consts::PI;
    let closed = (pi * r * r * snap.suction + 2.0 * pi * 0.0728 * r) * delta.sin().powi(2);
    assert!((hi - closed).abs() <= 1e-12 * closed, "{hi} vs {closed}");
}

/// particles.vtp of the wetted lattice, as the reader saw it: counts, arrays, bounds and value ranges.
fn check_particles(p: &serde_json::Value, snap: &Snapshot) {
    let n = snap.positions.len();
    assert_eq!(p["errors"], 0);
    assert_eq!(p["points"], n);
    assert_eq!(p["verts"], n);
    assert_eq!(names(&p["point_order"]), PARTICLE_ARRAYS);
    for name in PARTICLE_ARRAYS {
        assert_eq!(p["point_arrays"][name]["tuples"], n, "{name}");
    }
    assert_eq!(p["point_arrays"]["velocity"]["components"], 3);
    assert_eq!(p["point_arrays"]["capillary_force"]["components"], 3);
    assert_eq!(range(p, "point_arrays", "radius"), (20e-6, 20e-6));
    let b: Vec<f64> = p["bounds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for a in 0..3 {
        let lo = snap
            .positions
            .iter()
            .map(|x| x[a])
            .fold(f64::INFINITY, f64::min);
        let hi = snap
            .positions
            .iter()
            .map(|x| x[a])
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(
            (b[2 * a], b[2 * a + 1]),
            (lo, hi),
            "point bounds on axis {a}"
        );
    }
    // Contact counts of a 3×3×3 lattice: corners 3, centre 6.
    assert_eq!(range(p, "point_arrays", "contact_count"), (3.0, 6.0));
    let (_, wf_max) = range(p, "point_arrays", "wetted_fraction");
    assert!((wf_max - 0.6).abs() < 1e-12, "centre: 6 caps × 0.1");
    assert_eq!(range(p, "point_arrays", "fully_wetted"), (0.0, 1.0));
}

/// contacts.vtp of the wetted lattice: one line per contact and wall contact, forces and branch lengths.
fn check_contacts(c: &serde_json::Value, snap: &Snapshot) {
    let n = snap.positions.len();
    let (nc, nw) = (snap.contacts.len(), snap.wall_contacts.len());
    assert_eq!(c["errors"], 0);
    assert_eq!(c["points"], n + nw);
    assert_eq!(c["lines"], nc + nw);
    assert_eq!(names(&c["cell_order"]), CONTACT_ARRAYS);
    let f_max = snap
        .contacts
        .iter()
        .map(|c| c.f_n)
        .chain(snap.wall_contacts.iter().map(|w| w.force.length()))
        .fold(0.0_f64, f64::max);
    let (_, got_max) = range(c, "cell_arrays", "normal_force");
    assert!((got_max - f_max).abs() <= 1e-15 * f_max);
    assert_eq!(range(c, "cell_arrays", "branch_length").1, 39.9e-6);
}

/// caps.vtp of the wetted lattice: one cap mesh per wetted side of every bridge that is not ruptured.
fn check_caps(k: &serde_json::Value, snap: &Snapshot) {
    let mesh = CapMesh::default();
    let wetting = snap
        .capillary
        .as_ref()
        .unwrap()
        .bridges
        .iter()
        .filter(|b| b.model != unsatdem::capillary::BridgeModel::Ruptured)
        .count();
    assert_eq!(k["errors"], 0);
    assert_eq!(k["points"], 2 * wetting * mesh.points_per_cap());
    assert_eq!(k["polys"], 2 * wetting * mesh.triangles_per_cap());
    assert_eq!(names(&k["cell_order"]), CAP_ARRAYS);
    assert_eq!(range(k, "cell_arrays", "model"), (0.0, 1.0));
}

const PARAVIEW: &str = r#"
import json, sys
from paraview.simple import PVDReader
out = {}
for path in sys.argv[1:]:
    r = PVDReader(FileName=path)
    times = list(r.TimestepValues)
    r.UpdatePipeline(time=times[0])
    info = r.GetDataInformation()
    out[path] = {"times": times, "points": info.GetNumberOfPoints(),
                 "point_arrays": list(r.PointData.keys()), "cell_arrays": list(r.CellData.keys())}
print(json.dumps(out))
"#;

/// ParaView's own PVD reader, where ParaView's Python modules are installed (optional: the VTK
/// read-back above is the required check).
#[test]
fn collections_open_in_paraview_when_present() {
    let py = ["python3", "/usr/bin/python3"].into_iter().find(|py| {
        Command::new(py)
            .args(["-c", "import paraview.simple"])
            .output()
            .is_ok_and(|o| o.status.success())
    });
    let Some(py) = py else {
        eprintln!("ParaView check not run: no Python with paraview.simple (optional)");
        return;
    };
    let dir = temp_dir("paraview");
    let mut snap = analysis_support::wetted_lattice();
    for label in ["a", "b"] {
        let a = analyse(&snap, &AnalysisOptions::default());
        write_snapshot(&dir, label, &snap, &a, true).unwrap();
        snap.time *= 2.0;
    }
    let files: Vec<PathBuf> = ["particles", "contacts", "caps"]
        .iter()
        .map(|n| dir.join(format!("{n}.pvd")))
        .collect();
    let out = Command::new(py)
        .arg("-c")
        .arg(PARAVIEW)
        .args(&files)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let n = snap.positions.len();
    let p = &got[files[0].to_str().unwrap()];
    assert_eq!(p["times"].as_array().unwrap().len(), 2);
    assert_eq!(p["points"], n);
    let mut arrays = names(&p["point_arrays"]);
    arrays.sort();
    let mut want: Vec<String> = PARTICLE_ARRAYS.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(arrays, want);
    let c = &got[files[1].to_str().unwrap()];
    assert_eq!(c["points"], n + snap.wall_contacts.len());
    let mut carr = names(&c["cell_arrays"]);
    carr.sort();
    let mut cwant: Vec<String> = CONTACT_ARRAYS.iter().map(|s| s.to_string()).collect();
    cwant.sort();
    assert_eq!(carr, cwant);
    assert!(got[files[2].to_str().unwrap()]["points"].as_u64().unwrap() > 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A short wet shear whose frames span the preparation and the triaxial stage, with a checkpoint that a
/// kill falls between.
const FRAMES: &str = r#"
name = "vtk frames"
[sample]
n = 150
seed = 3
initial_porosity = 0.8
[capillary]
update_interval = 500
[pm]
enabled = false
[output]
series_every = 250
checkpoint_every = 1500
vtk_every = 400
[[stages]]
type = "prepare"
pressure = "10 kPa"
ufr_tolerance = 2e-2
[[stages]]
type = "triaxial"
sigma3 = "10 kPa"
suction = "40 kPa"
suction_path = "jump"
strain_per_step = 5e-6
target_axial_strain = 0.01
snapshots = [0.01]
ufr_tolerance = 2e-2
"#;

/// Every file under `dir` whose relative path passes `keep`, with its bytes, sorted by path.
fn tree(dir: &Path, keep: &dyn Fn(&str) -> bool) -> Vec<(String, Vec<u8>)> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.push(p.strip_prefix(root).unwrap().to_path_buf());
            }
        }
    }
    let mut paths = Vec::new();
    walk(dir, dir, &mut paths);
    let mut files: Vec<(String, Vec<u8>)> = paths
        .into_iter()
        .map(|p| p.to_string_lossy().into_owned())
        .filter(|p| keep(p))
        .map(|p| {
            let bytes = std::fs::read(dir.join(&p)).unwrap();
            (p, bytes)
        })
        .collect();
    files.sort();
    files
}

/// The run of [`FRAMES`] into `root/<out>`: whether it succeeded, and its stderr.
fn run_frames(root: &Path, out: &str, extra: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_unsatdem"))
        .arg("run")
        .arg(root.join("frames.toml"))
        .arg("--out")
        .arg(root.join(out))
        .args(extra)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn is_vtk(p: &str) -> bool {
    p.ends_with(".pvd") || p.ends_with(".vtp")
}

#[test]
fn time_frames_of_a_run_form_one_series_and_survive_a_kill() {
    let root = temp_dir("frames");
    std::fs::write(root.join("frames.toml"), FRAMES).unwrap();
    let (ok, err) = run_frames(&root, "whole", &[]);
    assert!(ok, "{err}");
    let whole = root.join("whole");
    let frames: Vec<u64> = std::fs::read_dir(whole.join("frames"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().parse().unwrap())
        .collect();
    assert!(frames.len() >= 4, "{frames:?}");
    assert!(frames.iter().all(|s| s % 400 == 0), "{frames:?}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(whole.join("summary.json")).unwrap()).unwrap();
    let prepared = summary["stages"][0]["end_step"].as_u64().unwrap();
    let end = summary["stages"][1]["end_step"].as_u64().unwrap();
    let resolved = std::fs::read_to_string(whole.join("scenario.toml")).unwrap();
    assert!(resolved.contains("vtk_every = 400"), "{resolved}");

    // Killed mid-shear between two checkpoints and two frames: the resumed folder has the same frames,
    // snapshots and collections, byte for byte.
    let kill = prepared + (end - prepared) / 2 + 123;
    let (ok, _) = run_frames(&root, "killed", &["--abort-at-step", &kill.to_string()]);
    assert!(!ok, "not killed at step {kill}");
    let resumed = Command::new(env!("CARGO_BIN_EXE_unsatdem"))
        .arg("resume")
        .arg(root.join("killed"))
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let (files, again) = (tree(&whole, &is_vtk), tree(&root.join("killed"), &is_vtk));
    assert_eq!(
        files.iter().map(|f| &f.0).collect::<Vec<_>>(),
        again.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for ((name, a), (_, b)) in files.iter().zip(&again) {
        assert!(a == b, "{name} differs after resume");
    }

    let Some(py) = vtk_python() else {
        eprintln!("VTK read-back of the frames SKIPPED: no Python with the `vtk` module");
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must not skip this test"
        );
        return;
    };
    let pvds: Vec<PathBuf> = SERIES
        .iter()
        .map(|n| whole.join(format!("{n}.pvd")))
        .collect();
    let got = read_back(&py, &pvds);
    let sets: Vec<Vec<serde_json::Value>> = pvds
        .iter()
        .map(|p| {
            got[p.to_str().unwrap()]["datasets"]
                .as_array()
                .unwrap()
                .clone()
        })
        .collect();
    // The frames and the snapshot at the end of the shear, one dataset per time, in time order.
    assert_eq!(sets[0].len(), frames.len() + 1);
    assert_eq!(
        sets[0].last().unwrap()["file"],
        "snapshots/triax-01.00pct/particles.vtp"
    );
    check_frame_series(&sets, prepared);
    std::fs::remove_dir_all(&root).unwrap();
}

/// The collections of a time-frame run.
const SERIES: [&str; 4] = ["particles", "contacts", "walls", "bridges"];

/// The datasets of the [`SERIES`] collections as the reader saw them: aligned in time, each naming its
/// moment in its field data; walls closing in along the loading axis; bridges with forces under suction.
fn check_frame_series(sets: &[Vec<serde_json::Value>], prepared: u64) {
    for w in sets[0].windows(2) {
        assert!(w[0]["timestep"].as_f64() < w[1]["timestep"].as_f64());
    }
    for (k, series) in sets.iter().enumerate() {
        assert_eq!(series.len(), sets[0].len(), "{}", SERIES[k]);
        for (d, p) in series.iter().zip(&sets[0]) {
            assert_eq!(d["errors"], 0, "{}", d["file"]);
            assert_eq!(d["timestep"], p["timestep"]);
            let f = &d["field"];
            assert_eq!(f["time"][0], p["timestep"], "{}", d["file"]);
            let step = f["step"][0].as_u64().unwrap();
            let stage = (f["stage"][0].as_i64(), f["stage_kind"][0].as_str().unwrap());
            if step <= prepared {
                assert_eq!(stage, (Some(0), "prepare"));
                assert_eq!(f["suction"][0].as_f64(), Some(0.0));
            } else {
                assert_eq!(stage, (Some(1), "triaxial"));
                assert_eq!(f["suction"][0].as_f64(), Some(40e3));
            }
            // NaN (null) outside the shear, including while the sample equilibrates at its suction.
            if let Some(eps) = f["axial_strain"][0].as_f64() {
                assert!(
                    step > prepared && (0.0..=0.01 + 1e-12).contains(&eps),
                    "{eps}"
                );
            }
            if d["file"].as_str().unwrap().starts_with("frames/") {
                assert_eq!(d["file"], format!("frames/{step:010}/{}.vtp", SERIES[k]));
            }
        }
    }
    // The walls close in as the shear goes: the last box is shorter along the loading axis (y, the
    // default) than the first of the shear.
    let shear: Vec<&serde_json::Value> = sets[2]
        .iter()
        .filter(|d| d["field"]["axial_strain"][0].is_number())
        .collect();
    assert!(shear.len() >= 2, "{} frames in the shear", shear.len());
    let height =
        |d: &serde_json::Value| d["bounds"][3].as_f64().unwrap() - d["bounds"][2].as_f64().unwrap();
    assert!(height(shear.last().unwrap()) < height(shear[0]));
    assert!(shear.iter().all(|d| d["polys"] == 6));
    // Under suction the frames carry the bridges of the last capillary update, with their forces.
    for d in sets[3].iter().filter(|d| d["field"]["stage"][0] == 1) {
        assert!(d["lines"].as_u64().unwrap() > 0, "{}", d["file"]);
        let hi = d["cell_arrays"]["force_magnitude"]["range"][1]
            .as_f64()
            .unwrap();
        assert!(hi > 0.0 && hi < 1e-3, "{hi}");
    }
}
