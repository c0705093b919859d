//! Per-contact and per-bridge CSV tables at snapshots (model.md §7). SI units; floats in shortest
//! round-trip form.

use crate::atomic::AtomicFile;
use crate::snapshot::Snapshot;
use std::io::{self, Write};
use std::path::Path;

pub const CONTACT_COLUMNS: &str =
    "i,j,branch_x,branch_y,branch_z,f_n,f_t,overlap,force_x,force_y,force_z";
pub const WALL_CONTACT_COLUMNS: &str =
    "particle,wall,point_x,point_y,point_z,force_x,force_y,force_z,overlap";
pub const BRIDGE_COLUMNS: &str = "i,j,gap,model,theta_i,theta_j,r1,r2,isolated";

/// contacts.csv: one row per inter-particle contact; f_t is |F_t| (N), force is the total force of i on j.
pub fn write_contacts_csv(path: &Path, snap: &Snapshot) -> io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    writeln!(f, "{CONTACT_COLUMNS}")?;
    for c in &snap.contacts {
        let (b, g) = (c.branch, c.force);
        writeln!(
            f,
            "{},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
            c.i,
            c.j,
            b.x,
            b.y,
            b.z,
            c.f_n,
            c.f_t.length(),
            c.overlap,
            g.x,
            g.y,
            g.z
        )?;
    }
    f.commit()
}

/// wall_contacts.csv: one row per particle–wall contact; wall = 2·axis + (0 lower, 1 upper).
pub fn write_wall_contacts_csv(path: &Path, snap: &Snapshot) -> io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    writeln!(f, "{WALL_CONTACT_COLUMNS}")?;
    for w in &snap.wall_contacts {
        let (p, g) = (w.point, w.force);
        writeln!(
            f,
            "{},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
            w.particle, w.wall, p.x, p.y, p.z, g.x, g.y, g.z, w.overlap
        )?;
    }
    f.commit()
}

/// bridges.csv: one row per liquid bridge of the last capillary update (header only when dry);
/// angles in rad, lengths in m.
pub fn write_bridges_csv(path: &Path, snap: &Snapshot) -> io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    writeln!(f, "{BRIDGE_COLUMNS}")?;
    if let Some(r) = &snap.capillary {
        for b in &r.bridges {
            writeln!(
                f,
                "{},{},{:?},{},{:?},{:?},{:?},{:?},{}",
                b.i,
                b.j,
                b.gap,
                b.model.name(),
                b.theta_i,
                b.theta_j,
                b.r1,
                b.r2,
                u8::from(b.isolated)
            )?;
        }
    }
    f.commit()
}
