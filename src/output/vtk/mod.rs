//! VTK XML output (model.md §7) for ParaView: particles, the contact network and wetted caps as PolyData
//! (.vtp, inline base64 binary), and .pvd collections that join snapshots into a time series.

mod caps;
mod contacts;
mod particles;
mod pvd;
mod xml;

pub use caps::{CAP_ARRAYS, CapMesh, caps_polydata, model_code};
pub use contacts::{CONTACT_ARRAYS, contacts_polydata};
pub use particles::{PARTICLE_ARRAYS, particles_polydata};
pub use pvd::{PvdEntry, append_pvd, pvd_xml, read_pvd, write_pvd};
pub use xml::{Array, Cells, PolyData, Values};

use crate::atomic::write_atomic;
use crate::snapshot::Snapshot;
use std::io;
use std::path::Path;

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
