//! Stress tensors of model.md §6: average contact stress (Christoffersen, wall contacts included), capillary
//! stress, pair-mean wall stress, their balance and the effective stress parameters χ and χ_cap.

use super::Tensor3;
use crate::snapshot::Snapshot;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A stress tensor (Pa, compression positive) with its invariants.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StressSummary {
    /// The tensor (Pa).
    pub tensor: Tensor3,
    /// Mean stress tr/3 (Pa).
    pub mean: f64,
    /// Deviatoric part of the tensor (Pa).
    pub deviator: Tensor3,
    /// Von Mises deviator q = sqrt(3/2·s:s) (Pa).
    pub q: f64,
}

impl StressSummary {
    /// The tensor with its mean, deviator and q.
    pub fn of(tensor: Tensor3) -> Self {
        Self {
            tensor,
            mean: tensor.mean(),
            deviator: tensor.deviator(),
            q: tensor.von_mises(),
        }
    }
}

/// The stress carried by the held capillary forces (model.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CapillaryStress {
    /// σ^cap_ij = (1/V)·Σ_p F^cap_p,i·(x_p − x_0)_j (Pa, compression positive, tensile < 0).
    pub tensor: Tensor3,
    /// Symmetric part, the one that enters the balance.
    pub symmetric: StressSummary,
    /// Σ_p F^cap_p (N).
    pub net_force: DVec3,
    /// Component a of Σ_p F^cap_p over σ̄_a·A_a (σ̄_a the pair-mean wall stress, A_a the face area
    /// normal to a): the relative wall-pair imbalance that balances it. None where σ̄_a·A_a = 0.
    pub net_force_relative: [Option<f64>; 3],
    /// Σ_p (x_p − x_0) × F^cap_p (N·m).
    pub net_moment: DVec3,
}

/// The boundary stress from the walls (model.md §2.3, 6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WallStress {
    /// diag(pair means of the wall stresses) (Pa).
    pub tensor: Tensor3,
    /// p_net = tr/3 (Pa).
    pub mean: f64,
    /// Per axis (σ₊ − σ₋)/σ̄; None where σ̄ = 0.
    pub pair_imbalance: [Option<f64>; 3],
}

/// The stresses of one snapshot (Pa, compression positive) and their balance (model.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StressAnalysis {
    /// Average contact stress, inter-particle and wall contacts (model.md §6, paper eq. 16).
    pub contact: StressSummary,
    /// Inter-particle contacts only (falls short of the wall stress by ≈ 2·R̄/L).
    pub inter_particle: StressSummary,
    /// Stress of the held capillary forces.
    pub capillary: CapillaryStress,
    /// Boundary stress from the walls.
    pub wall: WallStress,
    /// σ_wall − σ^c − sym(σ^cap): zero for a state in equilibrium (Pa).
    pub balance_residual: Tensor3,
    /// max|balance_residual| / max|σ_wall|; None where the wall stress is zero.
    pub balance_relative: Option<f64>,
    /// χ = (p^c − p_net)/s (paper eq. 18); None at s = 0.
    pub chi: Option<f64>,
    /// χ_cap = −tr(σ^cap)/(3·s); None at s = 0.
    pub chi_cap: Option<f64>,
}

/// Christoffersen sums (model.md §6): returns (all contacts, inter-particle only), each Σ f ⊗ ℓ / V.
pub fn contact_stress(snap: &Snapshot) -> (Tensor3, Tensor3) {
    let v = snap.bounds.volume();
    let mut inter = Tensor3::ZERO;
    // ℓ = x_j − x_i and f = force of i on j: compression gives f·ℓ > 0.
    for c in &snap.contacts {
        inter.add_outer(c.force, c.branch);
    }
    let mut walls = Tensor3::ZERO;
    // ℓ from the particle centre to the contact point, f = force of the particle on the wall.
    for w in &snap.wall_contacts {
        let x = snap.positions[w.particle as usize];
        walls.add_outer(w.force, w.point - x);
    }
    let inv = if v > 0.0 { 1.0 / v } else { 0.0 };
    (inter.add(&walls).scale(inv), inter.scale(inv))
}

/// The same sum over the wall contacts alone with lever arms from the sample centre,
/// (1/V)·Σ_w f_w ⊗ (c_w − x_0): equals σ^c + σ^cap exactly at force equilibrium. Its diagonal is the
/// pair-mean wall stress; off-diagonal terms hold the moment of uneven wall pressures.
pub fn wall_contact_stress(snap: &Snapshot) -> Tensor3 {
    let v = snap.bounds.volume();
    let x0 = snap.bounds.centre();
    let mut t = Tensor3::ZERO;
    for w in &snap.wall_contacts {
        t.add_outer(w.force, w.point - x0);
    }
    if v > 0.0 {
        t.scale(1.0 / v)
    } else {
        Tensor3::ZERO
    }
}

/// σ^cap (model.md §6) from the held capillary forces, lever arms from the sample centre.
pub fn capillary_stress(snap: &Snapshot) -> CapillaryStress {
    let v = snap.bounds.volume();
    let x0 = snap.bounds.centre();
    let mut t = Tensor3::ZERO;
    let mut net = DVec3::ZERO;
    let mut moment = DVec3::ZERO;
    for (f, x) in snap.capillary_forces.iter().zip(&snap.positions) {
        let arm = *x - x0;
        t.add_outer(*f, arm);
        net += *f;
        moment += arm.cross(*f);
    }
    let t = if v > 0.0 {
        t.scale(1.0 / v)
    } else {
        Tensor3::ZERO
    };
    let means = pair_means(&snap.wall_stress);
    let areas = face_areas(snap);
    let net_arr = net.to_array();
    let rel = std::array::from_fn(|a| {
        let d = means[a] * areas[a];
        (d != 0.0).then(|| net_arr[a] / d)
    });
    CapillaryStress {
        tensor: t,
        symmetric: StressSummary::of(t.symmetric()),
        net_force: net,
        net_force_relative: rel,
        net_moment: moment,
    }
}

/// Pair means σ̄_a = (σ_a− + σ_a+)/2 of the wall stresses indexed by `WallId`.
pub fn pair_means(ws: &[f64; 6]) -> [f64; 3] {
    std::array::from_fn(|a| 0.5 * (ws[2 * a] + ws[2 * a + 1]))
}

fn face_areas(snap: &Snapshot) -> [f64; 3] {
    let s = snap.bounds.size();
    [s.y * s.z, s.x * s.z, s.x * s.y]
}

/// Pair-mean wall stress tensor and per-pair imbalance (model.md §2.3).
pub fn wall_stress(snap: &Snapshot) -> WallStress {
    let m = pair_means(&snap.wall_stress);
    let ws = &snap.wall_stress;
    let imb = std::array::from_fn(|a| (m[a] != 0.0).then(|| (ws[2 * a + 1] - ws[2 * a]) / m[a]));
    let tensor = Tensor3::diagonal(m);
    WallStress {
        tensor,
        mean: tensor.mean(),
        pair_imbalance: imb,
    }
}

/// The stresses of `snap` (model.md §6).
pub fn analyse_stress(snap: &Snapshot) -> StressAnalysis {
    let (all, inter) = contact_stress(snap);
    let cap = capillary_stress(snap);
    let wall = wall_stress(snap);
    let residual = wall.tensor.sub(&all).sub(&cap.symmetric.tensor);
    let scale = wall.tensor.max_abs();
    let suction = snap.suction;
    let contact = StressSummary::of(all);
    // model.md §6, paper eq. 18: χ from the contact stress; χ_cap from the capillary stress.
    let (chi, chi_cap) = if suction > 0.0 {
        (
            Some((contact.mean - wall.mean) / suction),
            Some(-cap.tensor.trace() / (3.0 * suction)),
        )
    } else {
        (None, None)
    };
    StressAnalysis {
        contact,
        inter_particle: StressSummary::of(inter),
        capillary: cap,
        wall,
        balance_residual: residual,
        balance_relative: (scale > 0.0).then(|| residual.max_abs() / scale),
        chi,
        chi_cap,
    }
}
