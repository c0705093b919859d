//! Wetted caps as triangulated surfaces (.vtp polys): for every bridge that wets (not ruptured), one
//! spherical cap on each of its particles, axis towards the partner, half-angle θ (model.md §3.1).

use super::xml::{Array, PolyData};
use crate::capillary::BridgeModel;
use crate::snapshot::Snapshot;
use glam::DVec3;

/// Cell-data array names of caps.vtp, in file order.
pub const CAP_ARRAYS: [&str; 4] = ["particle", "partner", "theta", "model"];

/// Resolution of one cap: `segments` around the axis, `rings` from the pole to the rim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CapMesh {
    /// Points around the axis per ring.
    pub segments: usize,
    /// Rings from the pole to the rim.
    pub rings: usize,
}

impl Default for CapMesh {
    fn default() -> Self {
        Self {
            segments: 16,
            rings: 4,
        }
    }
}

impl CapMesh {
    /// Points of one cap mesh: the pole and every ring.
    pub fn points_per_cap(&self) -> usize {
        1 + self.rings * self.segments
    }
    /// Triangles of one cap mesh.
    pub fn triangles_per_cap(&self) -> usize {
        self.segments * (2 * self.rings - 1)
    }
}

/// Model codes of the `model` array.
pub fn model_code(m: BridgeModel) -> i32 {
    match m {
        BridgeModel::Hemisphere => 0,
        BridgeModel::Toroidal => 1,
        BridgeModel::Ruptured => 2,
        BridgeModel::HemisphereFallback => 3,
        BridgeModel::YoungLaplace => 4,
        BridgeModel::PendularHemisphere => 5,
    }
}

fn add_cap(pd: &mut PolyData, centre: DVec3, radius: f64, axis: DVec3, theta: f64, mesh: CapMesh) {
    let (ns, nr) = (mesh.segments.max(3), mesh.rings.max(1));
    // e1 × e2 = axis, so the triangles below face outwards.
    let e1 = axis.any_orthonormal_vector();
    let e2 = axis.cross(e1);
    let base = pd.points.len() as i64;
    pd.points.push(centre + radius * axis);
    for k in 1..=nr {
        let phi = theta * k as f64 / nr as f64;
        for s in 0..ns {
            let psi = std::f64::consts::TAU * s as f64 / ns as f64;
            let dir = phi.cos() * axis + phi.sin() * (psi.cos() * e1 + psi.sin() * e2);
            pd.points.push(centre + radius * dir);
        }
    }
    let ring = |k: usize, s: usize| base + 1 + ((k - 1) * ns + s % ns) as i64;
    for s in 0..ns {
        pd.polys.push(&[base, ring(1, s), ring(1, s + 1)]);
    }
    for k in 1..nr {
        for s in 0..ns {
            pd.polys
                .push(&[ring(k, s), ring(k + 1, s), ring(k + 1, s + 1)]);
            pd.polys
                .push(&[ring(k, s), ring(k + 1, s + 1), ring(k, s + 1)]);
        }
    }
}

/// Caps of the snapshot's capillary result (empty without one).
pub fn caps_polydata(snap: &Snapshot, mesh: CapMesh) -> PolyData {
    let mut pd = PolyData::default();
    let (mut particle, mut partner, mut theta, mut model) = (vec![], vec![], vec![], vec![]);
    let Some(result) = &snap.capillary else {
        pd.cell_data = cap_arrays(particle, partner, theta, model);
        return pd;
    };
    let tris = mesh.triangles_per_cap();
    for b in result
        .bridges
        .iter()
        .filter(|b| b.model != BridgeModel::Ruptured)
    {
        let (i, j) = (b.i as usize, b.j as usize);
        let axis = (snap.positions[j] - snap.positions[i]).normalize_or_zero();
        if axis == DVec3::ZERO {
            continue;
        }
        for (p, q, ax, th) in [(i, j, axis, b.theta_i), (j, i, -axis, b.theta_j)] {
            add_cap(&mut pd, snap.positions[p], snap.radii[p], ax, th, mesh);
            for _ in 0..tris {
                particle.push(p as i64);
                partner.push(q as i64);
                theta.push(th);
                model.push(model_code(b.model));
            }
        }
    }
    pd.cell_data = cap_arrays(particle, partner, theta, model);
    pd
}

fn cap_arrays(
    particle: Vec<i64>,
    partner: Vec<i64>,
    theta: Vec<f64>,
    model: Vec<i32>,
) -> Vec<Array> {
    vec![
        Array::scalars_i64("particle", particle),
        Array::scalars_i64("partner", partner),
        Array::scalars_f64("theta", theta),
        Array::scalars_i32("model", model),
    ]
}
