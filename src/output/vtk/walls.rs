//! The six walls as one closed box surface (.vtp polys), faces facing out of the sample, with each wall's
//! normal stress: the walls move in servo-controlled and triaxial stages, so every frame has its own.

use super::xml::{Array, PolyData};
use crate::snapshot::Snapshot;
use glam::DVec3;

/// Cell-data array names of walls.vtp, in file order.
pub const WALL_ARRAYS: [&str; 4] = ["wall", "normal_stress", "area", "normal"];

/// Corners of each face (corner k = (k & 1, k >> 1 & 1, k >> 2 & 1) between lo and hi), wound so that the
/// right-hand normal points out of the box. Face f is wall f: 2·axis + (upper side).
const FACES: [[i64; 4]; 6] = [
    [0, 4, 6, 2],
    [1, 3, 7, 5],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 2, 3, 1],
    [4, 5, 7, 6],
];

/// walls.vtp of `snap`: 8 corners, 6 quads; `wall` = 1 + wall id as in contacts.vtp.
pub fn walls_polydata(snap: &Snapshot) -> PolyData {
    let (lo, hi) = (snap.bounds.lo, snap.bounds.hi);
    let mut pd = PolyData {
        points: (0..8)
            .map(|k| {
                DVec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect(),
        ..Default::default()
    };
    let size = hi - lo;
    let area = [size.y * size.z, size.x * size.z, size.x * size.y];
    let mut normal = Vec::with_capacity(6);
    for (w, face) in FACES.iter().enumerate() {
        pd.polys.push(face);
        let mut n = DVec3::ZERO;
        n[w / 2] = if w % 2 == 0 { -1.0 } else { 1.0 };
        normal.push(n);
    }
    pd.cell_data = vec![
        Array::scalars_u8("wall", (1..=6).collect()),
        Array::scalars_f64("normal_stress", snap.wall_stress.to_vec()),
        Array::scalars_f64("area", (0..6).map(|w| area[w / 2]).collect()),
        Array::vectors("normal", &normal),
    ];
    pd
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Aabb;

    #[test]
    fn faces_cover_their_wall_and_face_out() {
        let snap = Snapshot {
            bounds: Aabb::new(DVec3::new(-1.0, 0.0, 2.0), DVec3::new(1.0, 3.0, 7.0)),
            ..Default::default()
        };
        let pd = walls_polydata(&snap);
        let centre = 0.5 * (snap.bounds.lo + snap.bounds.hi);
        for (w, face) in FACES.iter().enumerate() {
            let p: Vec<DVec3> = face.iter().map(|&k| pd.points[k as usize]).collect();
            let (axis, upper) = (w / 2, w % 2 == 1);
            let plane = (if upper {
                snap.bounds.hi
            } else {
                snap.bounds.lo
            })[axis];
            assert!(p.iter().all(|q| q[axis] == plane), "wall {w} off its plane");
            // Right-hand normal of the quad (as VTK orders it) points away from the centre.
            let n = (p[1] - p[0]).cross(p[2] - p[1]);
            assert!(n.dot(p[0] - centre) > 0.0, "wall {w} faces in");
            assert_eq!(n.normalize()[axis], if upper { 1.0 } else { -1.0 });
        }
        assert!(pd.to_xml().contains("NumberOfPolys=\"6\""));
    }
}
