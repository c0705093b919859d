//! Per-contact and per-bridge CSV tables at snapshots (model.md §7). SI units; floats in shortest
//! round-trip form (`Debug`'s).

use crate::atomic::AtomicFile;
use crate::snapshot::Snapshot;
use crate::table::{Shortest, TableWriter};
use serde::Serialize;
use std::io;
use std::path::Path;

/// A row of contacts.csv.
#[derive(Default, Serialize)]
struct ContactRow {
    i: u32,
    j: u32,
    branch_x: Shortest,
    branch_y: Shortest,
    branch_z: Shortest,
    f_n: Shortest,
    f_t: Shortest,
    overlap: Shortest,
    force_x: Shortest,
    force_y: Shortest,
    force_z: Shortest,
}

/// A row of wall_contacts.csv.
#[derive(Default, Serialize)]
struct WallContactRow {
    particle: u32,
    wall: u8,
    point_x: Shortest,
    point_y: Shortest,
    point_z: Shortest,
    force_x: Shortest,
    force_y: Shortest,
    force_z: Shortest,
    overlap: Shortest,
}

/// A row of bridges.csv.
#[derive(Default, Serialize)]
struct BridgeRow {
    i: u32,
    j: u32,
    gap: Shortest,
    model: &'static str,
    theta_i: Shortest,
    theta_j: Shortest,
    r1: Shortest,
    r2: Shortest,
    /// 1 when both hemisphere caps are isolated, else 0.
    isolated: u8,
    /// Liquid volume (m³); empty for hemisphere and cluster caps.
    volume: Option<Shortest>,
    /// The `capillary.pendular` option in force.
    pendular: &'static str,
}

/// contacts.csv: one row per inter-particle contact; f_t is |F_t| (N), force is the total force of i on j.
pub fn write_contacts_csv(path: &Path, snap: &Snapshot) -> io::Result<()> {
    let mut table = TableWriter::new(AtomicFile::create(path)?)?;
    for c in &snap.contacts {
        let (b, g) = (c.branch, c.force);
        table.row(&ContactRow {
            i: c.i,
            j: c.j,
            branch_x: Shortest(b.x),
            branch_y: Shortest(b.y),
            branch_z: Shortest(b.z),
            f_n: Shortest(c.f_n),
            f_t: Shortest(c.f_t.length()),
            overlap: Shortest(c.overlap),
            force_x: Shortest(g.x),
            force_y: Shortest(g.y),
            force_z: Shortest(g.z),
        })?;
    }
    table.finish()?.commit()
}

/// wall_contacts.csv: one row per particle–wall contact; wall = 2·axis + (0 lower, 1 upper).
pub fn write_wall_contacts_csv(path: &Path, snap: &Snapshot) -> io::Result<()> {
    let mut table = TableWriter::new(AtomicFile::create(path)?)?;
    for w in &snap.wall_contacts {
        let (p, g) = (w.point, w.force);
        table.row(&WallContactRow {
            particle: w.particle,
            wall: w.wall,
            point_x: Shortest(p.x),
            point_y: Shortest(p.y),
            point_z: Shortest(p.z),
            force_x: Shortest(g.x),
            force_y: Shortest(g.y),
            force_z: Shortest(g.z),
            overlap: Shortest(w.overlap),
        })?;
    }
    table.finish()?.commit()
}

/// bridges.csv: one row per liquid bridge of the last capillary update (header only when dry);
/// angles in rad, lengths in m, volumes in m³.
pub fn write_bridges_csv(path: &Path, snap: &Snapshot) -> io::Result<()> {
    let mut table = TableWriter::new(AtomicFile::create(path)?)?;
    let pendular = snap.pendular.name();
    for b in snap.capillary.iter().flat_map(|r| &r.bridges) {
        table.row(&BridgeRow {
            i: b.i,
            j: b.j,
            gap: Shortest(b.gap),
            model: b.model.name(),
            theta_i: Shortest(b.theta_i),
            theta_j: Shortest(b.theta_j),
            r1: Shortest(b.r1),
            r2: Shortest(b.r2),
            isolated: u8::from(b.isolated),
            volume: b.volume.map(Shortest),
            pendular,
        })?;
    }
    table.finish()?.commit()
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
                        volume: None,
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
                        volume: Some(2.5e-18),
                    },
                ],
            }),
            pendular: crate::capillary::Pendular::YoungLaplace,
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
            "i,j,gap,model,theta_i,theta_j,r1,r2,isolated,volume,pendular\n\
             1,2,-1e-6,hemisphere_fallback,0.5,1.0,1e-5,-3e-6,1,,young_laplace\n\
             2,9,0.0,toroidal,1.5707963267948966,1e-17,12.0,1e300,0,2.5e-18,young_laplace\n"
        );
        let dry = Snapshot::default();
        assert_eq!(
            written("dry_bridges.csv", write_bridges_csv, &dry),
            "i,j,gap,model,theta_i,theta_j,r1,r2,isolated,volume,pendular\n"
        );
        assert_eq!(
            written("no_contacts.csv", write_contacts_csv, &dry),
            "i,j,branch_x,branch_y,branch_z,f_n,f_t,overlap,force_x,force_y,force_z\n"
        );
    }
}
