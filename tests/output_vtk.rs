//! VTK XML output read back by a real VTK reader (Python `vtk`): point and cell counts, array names
//! and value ranges of particles.vtp, contacts.vtp, caps.vtp and the .pvd collections.

mod analysis_support;

use std::path::{Path, PathBuf};
use std::process::Command;
use unsatdem::analysis::{AnalysisOptions, analyse};
use unsatdem::output::snapshot_files::write_snapshot;
use unsatdem::output::vtk::{CAP_ARRAYS, CONTACT_ARRAYS, CapMesh, PARTICLE_ARRAYS, read_pvd};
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
    return {
        "errors": errors.n + r.GetErrorCode(),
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
        out[path] = {"datasets": [{"timestep": float(s.get("timestep")), "file": s.get("file"),
                     "points": read(os.path.join(base, s.get("file")))["points"]} for s in sets]}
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

    for (pvd, points) in [(4usize, n), (5, n + nw)] {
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
