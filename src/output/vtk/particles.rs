//! Particles as a .vtp point set: one point (and vertex cell) per sphere with its state as point data.

use super::xml::{Array, PolyData};
use crate::analysis::contact_counts;
use crate::snapshot::Snapshot;
use glam::DVec3;
use std::f64::consts::PI;

/// Point-data array names of particles.vtp, in file order.
pub const PARTICLE_ARRAYS: [&str; 11] = [
    "id",
    "radius",
    "velocity",
    "angular_velocity",
    "displacement",
    "capillary_force",
    "contact_count",
    "wall_contact_count",
    "wetted_fraction",
    "n_caps",
    "fully_wetted",
];

/// A per-particle vector field, or zeros where the snapshot does not carry it.
fn field(v: &[DVec3], n: usize) -> Vec<DVec3> {
    if v.len() == n {
        v.to_vec()
    } else {
        vec![DVec3::ZERO; n]
    }
}

/// particles.vtp of `snap`: one vertex per particle with its arrays (`PARTICLE_ARRAYS`).
pub fn particles_polydata(snap: &Snapshot) -> PolyData {
    let n = snap.positions.len();
    let mut pd = PolyData {
        points: snap.positions.clone(),
        ..Default::default()
    };
    for k in 0..n as i64 {
        pd.verts.push(&[k]);
    }
    let (inter, wall) = contact_counts(snap);
    let interfaces = snap.capillary.as_ref().map(|r| &r.particles);
    let iface = |p: usize| interfaces.and_then(|v| v.get(p));
    // Wetted fraction = wetted area / 4πR² (model.md §7).
    let wetted: Vec<f64> = (0..n)
        .map(|p| iface(p).map_or(0.0, |i| i.area / (4.0 * PI * snap.radii[p].powi(2))))
        .collect();
    pd.point_data = vec![
        Array::scalars_i64("id", (0..n as i64).collect()),
        Array::scalars_f64("radius", snap.radii.clone()),
        Array::vectors("velocity", &field(&snap.velocities, n)),
        Array::vectors("angular_velocity", &field(&snap.angular_velocities, n)),
        Array::vectors("displacement", &field(&snap.displacements, n)),
        Array::vectors("capillary_force", &field(&snap.capillary_forces, n)),
        Array::scalars_i32("contact_count", inter.iter().map(|&c| c as i32).collect()),
        Array::scalars_i32(
            "wall_contact_count",
            wall.iter().map(|&c| c as i32).collect(),
        ),
        Array::scalars_f64("wetted_fraction", wetted),
        Array::scalars_i32(
            "n_caps",
            (0..n)
                .map(|p| iface(p).map_or(0, |i| i.n_caps as i32))
                .collect(),
        ),
        Array::scalars_u8(
            "fully_wetted",
            (0..n)
                .map(|p| u8::from(iface(p).is_some_and(|i| i.fully_wetted)))
                .collect(),
        ),
    ];
    pd
}
