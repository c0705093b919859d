//! All files of one snapshot in a run folder: `DIR/snapshots/<label>/` gets analysis.json, contacts.csv,
//! wall_contacts.csv, bridges.csv, particles.vtp, contacts.vtp and optionally caps.vtp; the .vtp files
//! are added to the collections `DIR/particles.pvd`, `DIR/contacts.pvd` (and `DIR/caps.pvd`).

use crate::analysis::Analysis;
use crate::atomic::write_atomic;
use crate::output::tables::{write_bridges_csv, write_contacts_csv, write_wall_contacts_csv};
use crate::output::vtk::{
    CapMesh, append_pvd, write_caps_vtp, write_contacts_vtp, write_particles_vtp,
};
use crate::snapshot::Snapshot;
use std::io;
use std::path::{Path, PathBuf};

/// Where a snapshot's files went.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapshotFiles {
    /// The snapshot's folder.
    pub folder: PathBuf,
    /// The files written in it.
    pub files: Vec<PathBuf>,
}

/// A label names a folder: letters, digits, `.`, `-`, `_` and `+`, not starting with `.`.
pub fn valid_label(label: &str) -> bool {
    !label.is_empty()
        && !label.starts_with('.')
        && label
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_' | '+'))
}

/// Write every file of one snapshot (see the module docs). The .pvd timestep is the snapshot's time.
pub fn write_snapshot(
    dir: &Path,
    label: &str,
    snap: &Snapshot,
    analysis: &Analysis,
    vtk_caps: bool,
) -> io::Result<SnapshotFiles> {
    if !valid_label(label) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("snapshot label {label:?}: use letters, digits, '.', '-', '_' or '+'"),
        ));
    }
    let folder = dir.join("snapshots").join(label);
    std::fs::create_dir_all(&folder)?;
    let mut files = Vec::new();
    let mut put = |name: &str| {
        let p = folder.join(name);
        files.push(p.clone());
        p
    };
    let json = serde_json::to_vec_pretty(analysis).map_err(io::Error::other)?;
    write_atomic(&put("analysis.json"), &json)?;
    write_contacts_csv(&put("contacts.csv"), snap)?;
    write_wall_contacts_csv(&put("wall_contacts.csv"), snap)?;
    write_bridges_csv(&put("bridges.csv"), snap)?;
    write_particles_vtp(&put("particles.vtp"), snap)?;
    write_contacts_vtp(&put("contacts.vtp"), snap)?;
    let mut collections = vec![("particles", "particles.vtp"), ("contacts", "contacts.vtp")];
    if vtk_caps {
        write_caps_vtp(&put("caps.vtp"), snap, CapMesh::default())?;
        collections.push(("caps", "caps.vtp"));
    }
    for (name, file) in collections {
        let rel = format!("snapshots/{label}/{file}");
        append_pvd(&dir.join(format!("{name}.pvd")), snap.time, &rel)?;
    }
    Ok(SnapshotFiles { folder, files })
}
