//! Liquid bridges as .vtp lines between the two centres, with their model, geometry and force. The bridges
//! are those of the last capillary update, the ones behind the forces the DEM holds (model.md §3.7).

use super::caps::model_code;
use super::xml::{Array, PolyData};
use crate::capillary::BridgeModel;
use crate::snapshot::Snapshot;
use std::f64::consts::PI;

/// Cell-data array names of bridges.vtp, in file order.
pub const BRIDGE_ARRAYS: [&str; 10] = [
    "model",
    "force",
    "force_magnitude",
    "force_on_j",
    "gap",
    "theta_i",
    "theta_j",
    "isolated",
    "volume",
    "particles",
];

/// Every model in the order of its code (`model_code`): entry k of `model_legend` names code k.
const MODELS: [BridgeModel; 6] = [
    BridgeModel::Hemisphere,
    BridgeModel::Toroidal,
    BridgeModel::Ruptured,
    BridgeModel::HemisphereFallback,
    BridgeModel::YoungLaplace,
    BridgeModel::PendularHemisphere,
];

/// The liquid's properties a bridge force needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Liquid {
    /// Surface tension γ (N/m).
    pub surface_tension: f64,
    /// Contact angle θ_c (rad).
    pub contact_angle: f64,
}

/// The force of one cap of half-angle δ on a sphere of radius R, along the cap axis, attraction positive
/// (model.md §3.6: F = π·R²·s·sin²δ + 2π·γ·R·sin δ·sin(δ + θ_c); for a Young–Laplace bridge it is the
/// first integral of model.md §3.9 at the contact).
pub fn cap_force(radius: f64, delta: f64, suction: f64, liquid: Liquid) -> f64 {
    let sin = delta.sin();
    PI * radius * radius * suction * sin * sin
        + 2.0 * PI * liquid.surface_tension * radius * sin * (delta + liquid.contact_angle).sin()
}

/// bridges.vtp of `snap` (no cells without a capillary result). Points are the particle centres; one line
/// per bridge, ruptured ones included with zero force (`model` = 2). `force` is the cap force on i, towards
/// j; it is the bridge's whole force where the bridge is pendular (`isolated` = 1), and a nominal value
/// where its caps merge with others into a cluster, whose force the model gives per particle only.
pub fn bridges_polydata(snap: &Snapshot, liquid: Liquid) -> PolyData {
    let mut pd = PolyData {
        points: snap.positions.clone(),
        ..Default::default()
    };
    let bridges = snap.capillary.as_ref().map_or(&[][..], |r| &r.bridges[..]);
    let n = bridges.len();
    let (mut model, mut force, mut magnitude, mut on_j) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let (mut gap, mut theta_i, mut theta_j, mut isolated, mut volume, mut ids) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(2 * n),
    );
    for b in bridges {
        let (i, j) = (b.i as usize, b.j as usize);
        pd.lines.push(&[i as i64, j as i64]);
        let axis = (snap.positions[j] - snap.positions[i]).normalize_or_zero();
        let (fi, fj) = if b.model == BridgeModel::Ruptured {
            (0.0, 0.0)
        } else {
            (
                cap_force(snap.radii[i], b.theta_i, snap.suction, liquid),
                cap_force(snap.radii[j], b.theta_j, snap.suction, liquid),
            )
        };
        model.push(model_code(b.model));
        force.push(fi * axis);
        magnitude.push(fi);
        on_j.push(fj);
        gap.push(b.gap);
        theta_i.push(b.theta_i);
        theta_j.push(b.theta_j);
        isolated.push(u8::from(b.isolated));
        volume.push(b.volume.unwrap_or(f64::NAN));
        ids.extend([b.i as i64, b.j as i64]);
    }
    pd.cell_data = vec![
        Array::scalars_i32("model", model),
        Array::vectors("force", &force),
        Array::scalars_f64("force_magnitude", magnitude),
        Array::scalars_f64("force_on_j", on_j),
        Array::scalars_f64("gap", gap),
        Array::scalars_f64("theta_i", theta_i),
        Array::scalars_f64("theta_j", theta_j),
        Array::scalars_u8("isolated", isolated),
        Array::scalars_f64("volume", volume),
        Array {
            name: "particles".into(),
            components: 2,
            values: super::xml::Values::I64(ids),
        },
    ];
    pd
}

/// The names of the bridge models by code, for the `model_legend` field data of bridges.vtp and caps.vtp.
pub fn model_legend() -> Array {
    Array::strings(
        "model_legend",
        MODELS.iter().map(|m| m.name().to_string()).collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_legend_names_every_code() {
        for (k, m) in MODELS.iter().enumerate() {
            assert_eq!(model_code(*m), k as i32, "{}", m.name());
        }
    }

    #[test]
    fn cap_force_is_the_closed_form_of_one_cap() {
        let water = Liquid {
            surface_tension: 0.0728,
            contact_angle: 0.0,
        };
        let (r, d, s) = (10e-6, 0.3_f64, 50e3);
        // At θ = 0: (π·R²·s + 2π·γ·R)·sin²δ.
        let want = (PI * r * r * s + 2.0 * PI * 0.0728 * r) * d.sin().powi(2);
        assert!((cap_force(r, d, s, water) - want).abs() <= 1e-15 * want);
        let wet = Liquid {
            contact_angle: 0.5,
            ..water
        };
        assert!(cap_force(r, d, s, wet) > cap_force(r, d, s, water));
        assert_eq!(cap_force(r, 0.0, s, water), 0.0);
    }
}
