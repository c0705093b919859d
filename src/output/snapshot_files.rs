//! All files of one snapshot in a run folder: `DIR/snapshots/<label>/` gets analysis.json, contacts.csv,
//! wall_contacts.csv, bridges.csv, particles.vtp, contacts.vtp, walls.vtp, bridges.vtp and optionally
//! caps.vtp; the .vtp files are added to the collections `DIR/particles.pvd`, `DIR/contacts.pvd`,
//! `DIR/walls.pvd`, `DIR/bridges.pvd` (and `DIR/caps.pvd`). A time frame (`output.vtk_every`) writes the
//! same .vtp files, without analysis or tables, into `DIR/frames/<step>/` and the same collections.

use crate::analysis::Analysis;
use crate::atomic::write_atomic;
use crate::capillary::CapillaryOptions;
use crate::output::tables::{write_bridges_csv, write_contacts_csv, write_wall_contacts_csv};
use crate::output::vtk::{
    CapMesh, FrameInfo, Liquid, PolyData, append_pvd, bridges_polydata, caps_polydata,
    contacts_polydata, model_legend, particles_polydata, read_pvd, walls_polydata, write_vtp,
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

/// What the VTK files of a frame need beyond its snapshot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VtkFrame {
    /// The moment, written into every file as field data.
    pub info: FrameInfo,
    /// The liquid, for the bridge forces of bridges.vtp.
    pub liquid: Liquid,
    /// Also write caps.vtp.
    pub caps: bool,
}

impl VtkFrame {
    /// The frame of `snap` outside a run: no stage, the default liquid (water, contact angle 0).
    pub fn of_snapshot(snap: &Snapshot, caps: bool) -> Self {
        let o = CapillaryOptions::default();
        Self {
            info: FrameInfo::of_snapshot(snap),
            liquid: Liquid {
                surface_tension: o.surface_tension,
                contact_angle: o.contact_angle,
            },
            caps,
        }
    }
}

/// A label names a folder: letters, digits, `.`, `-`, `_` and `+`, not starting with `.`.
pub fn valid_label(label: &str) -> bool {
    !label.is_empty()
        && !label.starts_with('.')
        && label
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_' | '+'))
}

/// Write every file of one snapshot (see the module docs) with the frame of `snap` outside a run
/// ([`VtkFrame::of_snapshot`]). The .pvd timestep is the snapshot's time.
pub fn write_snapshot(
    dir: &Path,
    label: &str,
    snap: &Snapshot,
    analysis: &Analysis,
    vtk_caps: bool,
) -> io::Result<SnapshotFiles> {
    write_snapshot_frame(
        dir,
        label,
        snap,
        analysis,
        &VtkFrame::of_snapshot(snap, vtk_caps),
    )
}

/// Write every file of one snapshot (see the module docs), its .vtp files carrying `vtk`'s moment.
pub fn write_snapshot_frame(
    dir: &Path,
    label: &str,
    snap: &Snapshot,
    analysis: &Analysis,
    vtk: &VtkFrame,
) -> io::Result<SnapshotFiles> {
    if !valid_label(label) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("snapshot label {label:?}: use letters, digits, '.', '-', '_' or '+'"),
        ));
    }
    let rel = format!("snapshots/{label}");
    let folder = dir.join(&rel);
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
    files.extend(write_vtk_set(dir, &rel, snap, vtk)?);
    Ok(SnapshotFiles { folder, files })
}

/// The folder of the time frame at `step`, relative to the run folder: zero-padded so that the frames
/// sort by step in a listing.
pub fn frame_folder(step: u64) -> String {
    format!("frames/{step:010}")
}

/// Write the time frame of `snap` (`output.vtk_every`): the .vtp files of a snapshot, without analysis or
/// tables, into `DIR/frames/<step>/` and the collections. Nothing is written (None) where a snapshot of the
/// same moment is already in the collections: the series keeps one dataset per time, the richer one.
pub fn write_frame(
    dir: &Path,
    snap: &Snapshot,
    vtk: &VtkFrame,
) -> io::Result<Option<SnapshotFiles>> {
    let taken = read_pvd(&dir.join("particles.pvd"))?
        .iter()
        .any(|e| e.timestep == snap.time && e.file.starts_with("snapshots/"));
    if taken {
        return Ok(None);
    }
    let rel = frame_folder(snap.step);
    let folder = dir.join(&rel);
    std::fs::create_dir_all(&folder)?;
    let files = write_vtk_set(dir, &rel, snap, vtk)?;
    Ok(Some(SnapshotFiles { folder, files }))
}

/// The .vtp files of one moment into `dir/rel/`, each added to its collection `dir/<name>.pvd`.
fn write_vtk_set(
    dir: &Path,
    rel: &str,
    snap: &Snapshot,
    vtk: &VtkFrame,
) -> io::Result<Vec<PathBuf>> {
    let field = || vtk.info.field_data();
    let with_legend = |mut pd: PolyData| {
        pd.field_data = field();
        pd.field_data.push(model_legend());
        pd
    };
    let mut sets = vec![
        ("particles", particles_polydata(snap)),
        ("contacts", contacts_polydata(snap)),
        ("walls", walls_polydata(snap)),
        ("bridges", with_legend(bridges_polydata(snap, vtk.liquid))),
    ];
    if vtk.caps {
        sets.push(("caps", with_legend(caps_polydata(snap, CapMesh::default()))));
    }
    let mut files = Vec::with_capacity(sets.len());
    for (name, mut pd) in sets {
        if pd.field_data.is_empty() {
            pd.field_data = field();
        }
        let file = format!("{rel}/{name}.vtp");
        let path = dir.join(&file);
        write_vtp(&path, &pd)?;
        append_pvd(&dir.join(format!("{name}.pvd")), snap.time, &file)?;
        files.push(path);
    }
    Ok(files)
}
