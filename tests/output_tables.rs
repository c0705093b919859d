//! Per-contact and per-bridge CSV tables and analysis.json of a snapshot: columns, one row per
//! record, values that read back exactly.

mod analysis_support;

use unsatdem::analysis::{Analysis, AnalysisOptions, analyse};
use unsatdem::output::snapshot_files::{valid_label, write_snapshot};

fn read(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (h, rows)
}

#[test]
fn snapshot_tables_hold_every_contact_and_bridge() {
    let dir = std::env::temp_dir().join(format!("unsatdem-tables-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let snap = analysis_support::wetted_lattice();
    let a = analyse(&snap, &AnalysisOptions::default());
    let files = write_snapshot(&dir, "eps_0.02", &snap, &a, false).unwrap();
    assert!(
        !files.folder.join("caps.vtp").exists(),
        "caps only on request"
    );
    assert!(!dir.join("caps.pvd").exists());

    let (h, rows) = read(&files.folder.join("contacts.csv"));
    assert_eq!(
        &h[..8],
        [
            "i", "j", "branch_x", "branch_y", "branch_z", "f_n", "f_t", "overlap"
        ]
    );
    assert_eq!(rows.len(), snap.contacts.len());
    for (row, c) in rows.iter().zip(&snap.contacts) {
        assert_eq!(row[0].parse::<u32>().unwrap(), c.i);
        assert_eq!(row[1].parse::<u32>().unwrap(), c.j);
        let v: Vec<f64> = row[2..].iter().map(|x| x.parse().unwrap()).collect();
        assert_eq!(
            v[..6],
            [
                c.branch.x,
                c.branch.y,
                c.branch.z,
                c.f_n,
                c.f_t.length(),
                c.overlap
            ]
        );
        assert_eq!(v[6..9], c.force.to_array());
    }

    let (h, rows) = read(&files.folder.join("bridges.csv"));
    assert_eq!(
        &h[..8],
        ["i", "j", "gap", "model", "theta_i", "theta_j", "r1", "r2"]
    );
    let bridges = &snap.capillary.as_ref().unwrap().bridges;
    assert_eq!(rows.len(), bridges.len());
    for (row, b) in rows.iter().zip(bridges) {
        assert_eq!(row[3], b.model.name());
        assert_eq!(row[2].parse::<f64>().unwrap(), b.gap);
        assert_eq!(row[4].parse::<f64>().unwrap(), b.theta_i);
        assert_eq!(row[5].parse::<f64>().unwrap(), b.theta_j);
    }
    assert_eq!(rows[0][3], "ruptured");

    let (h, rows) = read(&files.folder.join("wall_contacts.csv"));
    assert_eq!(h[0], "particle");
    assert_eq!(rows.len(), snap.wall_contacts.len());

    // analysis.json reads back as the same Analysis, bit for bit.
    let text = std::fs::read_to_string(files.folder.join("analysis.json")).unwrap();
    let back: Analysis = serde_json::from_str(&text).unwrap();
    assert_eq!(back, a);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn snapshot_labels_must_be_folder_names() {
    assert!(valid_label("eps_0.02") && valid_label("s-40kPa") && valid_label("step+100"));
    for bad in ["", "..", ".hidden", "a/b", "a b", "x\\y"] {
        assert!(!valid_label(bad), "{bad:?}");
    }
    let snap = analysis_support::wetted_lattice();
    let a = analyse(&snap, &AnalysisOptions::default());
    let err = write_snapshot(&std::env::temp_dir(), "../x", &snap, &a, false).unwrap_err();
    assert_eq!(err.kind(), std::io::ErrorKind::InvalidInput);
}
