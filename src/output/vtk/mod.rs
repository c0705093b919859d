//! VTK XML output (model.md §7) for ParaView: particles, the contact network, the walls, the liquid bridges
//! and wetted caps as PolyData (.vtp, inline base64 binary), each with its moment as field data, and .pvd
//! collections that join snapshots and time frames into a time series.

mod bridges;
mod caps;
mod contacts;
mod frame;
mod particles;
mod pvd;
mod walls;
mod xml;

pub use bridges::{BRIDGE_ARRAYS, Liquid, bridges_polydata, cap_force, model_legend};
pub use caps::{CAP_ARRAYS, CapMesh, caps_polydata, model_code};
pub use contacts::{CONTACT_ARRAYS, contacts_polydata};
pub use frame::{FIELD_ARRAYS, FrameInfo};
pub use particles::{PARTICLE_ARRAYS, particles_polydata};
pub use pvd::{PvdEntry, append_pvd, pvd_xml, read_pvd, write_pvd};
pub use walls::{WALL_ARRAYS, walls_polydata};
pub use xml::{Array, Cells, PolyData, Values};

use crate::atomic::write_atomic;
use crate::snapshot::Snapshot;
use std::io;
use std::path::Path;

/// Write `pd` to `path` (.vtp), atomically.
pub fn write_vtp(path: &Path, pd: &PolyData) -> io::Result<()> {
    write_atomic(path, pd.to_xml().as_bytes())
}

/// Write the particles of `snap` to `path` (.vtp).
pub fn write_particles_vtp(path: &Path, snap: &Snapshot) -> io::Result<()> {
    write_atomic(path, particles_polydata(snap).to_xml().as_bytes())
}

/// Write the contact network of `snap` to `path` (.vtp).
pub fn write_contacts_vtp(path: &Path, snap: &Snapshot) -> io::Result<()> {
    write_atomic(path, contacts_polydata(snap).to_xml().as_bytes())
}

/// Write the wetted caps of `snap` to `path` (.vtp).
pub fn write_caps_vtp(path: &Path, snap: &Snapshot, mesh: CapMesh) -> io::Result<()> {
    write_atomic(path, caps_polydata(snap, mesh).to_xml().as_bytes())
}
