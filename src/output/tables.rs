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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capillary::{Bridge, BridgeModel, CapillaryResult};
    use crate::snapshot::{ContactRecord, WallContactRecord};
    use glam::DVec3;

    /// Numbers whose shortest forms differ between Rust's formats and ryu: tiny, huge, integral, negative.
    fn snapshot() -> Snapshot {
        Snapshot {
            contacts: vec![
                ContactRecord {
                    i: 0,
                    j: 7,
                    branch: DVec3::new(1e-5, -2.5e-4, 1.0 / 3.0),
                    overlap: 1e-7,
                    force: DVec3::new(1e20, 0.0, -0.0),
                    f_n: 1.0,
                    f_t: DVec3::new(3.0, 4.0, 0.0),
                },
                ContactRecord {
                    i: 12,
                    j: 4_000_000,
                    branch: DVec3::new(0.1, 123456789.0, 1e16),
                    overlap: 5e-324,
                    force: DVec3::new(-1.5, 2e-6, 1e17),
                    f_n: 0.0,
                    f_t: DVec3::ZERO,
                },
            ],
            wall_contacts: vec![WallContactRecord {
                particle: 3,
                wall: 5,
                point: DVec3::new(0.25, -1e-5, 1e21),
                force: DVec3::new(0.0, 1.0, -7e-9),
                overlap: 2.0 / 3.0,
            }],
            capillary: Some(CapillaryResult {
                particles: Vec::new(),
                bridges: vec![
                    Bridge {
                        i: 1,
                        j: 2,
                        gap: -1e-6,
                        isolated: true,
                        model: BridgeModel::HemisphereFallback,
                        theta_i: 0.5,
                        theta_j: 1.0,
                        r1: 1e-5,
                        r2: -3e-6,
                    },
                    Bridge {
                        i: 2,
                        j: 9,
                        gap: 0.0,
                        isolated: false,
                        model: BridgeModel::Toroidal,
                        theta_i: std::f64::consts::FRAC_PI_2,
                        theta_j: 1e-17,
                        r1: 12.0,
                        r2: 1e300,
                    },
                ],
            }),
            ..Snapshot::default()
        }
    }

    fn written(
        name: &str,
        write: fn(&Path, &Snapshot) -> io::Result<()>,
        snap: &Snapshot,
    ) -> String {
        let dir = std::env::temp_dir().join(format!("unsatdem-tables-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        write(&path, snap).unwrap();
        std::fs::read_to_string(&path).unwrap()
    }

    #[test]
    fn contacts_csv_bytes() {
        assert_eq!(
            written("contacts.csv", write_contacts_csv, &snapshot()),
            "i,j,branch_x,branch_y,branch_z,f_n,f_t,overlap,force_x,force_y,force_z\n\
             0,7,1e-5,-0.00025,0.3333333333333333,1.0,5.0,1e-7,1e20,0.0,-0.0\n\
             12,4000000,0.1,123456789.0,1e16,0.0,0.0,5e-324,-1.5,2e-6,1e17\n"
        );
    }

    #[test]
    fn wall_contacts_csv_bytes() {
        assert_eq!(
            written("wall_contacts.csv", write_wall_contacts_csv, &snapshot()),
            "particle,wall,point_x,point_y,point_z,force_x,force_y,force_z,overlap\n\
             3,5,0.25,-1e-5,1e21,0.0,1.0,-7e-9,0.6666666666666666\n"
        );
    }

    #[test]
    fn bridges_csv_bytes() {
        assert_eq!(
            written("bridges.csv", write_bridges_csv, &snapshot()),
            "i,j,gap,model,theta_i,theta_j,r1,r2,isolated\n\
             1,2,-1e-6,hemisphere_fallback,0.5,1.0,1e-5,-3e-6,1\n\
             2,9,0.0,toroidal,1.5707963267948966,1e-17,12.0,1e300,0\n"
        );
        let dry = Snapshot::default();
        assert_eq!(
            written("dry_bridges.csv", write_bridges_csv, &dry),
            "i,j,gap,model,theta_i,theta_j,r1,r2,isolated\n"
        );
        assert_eq!(
            written("no_contacts.csv", write_contacts_csv, &dry),
            "i,j,branch_x,branch_y,branch_z,f_n,f_t,overlap,force_x,force_y,force_z\n"
        );
    }
}
