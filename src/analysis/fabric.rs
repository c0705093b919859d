//! Fabric tensor of the contact normals (model.md §6).

use super::Tensor3;
use crate::snapshot::Snapshot;
use serde::{Deserialize, Serialize};

/// The fabric tensor of the contact normals (model.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fabric {
    /// Number of inter-particle contacts (δ > 0) averaged.
    pub n: usize,
    /// ⟨n ⊗ n⟩ (trace 1; zero without contacts).
    pub tensor: Tensor3,
    /// tensor − I/3.
    pub deviator: Tensor3,
    /// F_aa − (F_bb + F_cc)/2 with a the loading axis: > 0 when normals gather along the load.
    pub axial_minus_lateral: f64,
}

/// The fabric of `snap`, with the axial-minus-lateral measure about `loading_axis`.
pub fn fabric(snap: &Snapshot, loading_axis: usize) -> Fabric {
    let mut t = Tensor3::ZERO;
    let mut n = 0usize;
    for c in snap.contacts.iter().filter(|c| c.overlap > 0.0) {
        let u = c.branch.normalize_or_zero();
        t.add_outer(u, u);
        n += 1;
    }
    let tensor = if n > 0 { t.scale(1.0 / n as f64) } else { t };
    let deviator = if n > 0 {
        tensor.deviator()
    } else {
        Tensor3::ZERO
    };
    let d = tensor.diag();
    let a = loading_axis % 3;
    Fabric {
        n,
        tensor,
        deviator,
        axial_minus_lateral: d[a] - 0.5 * (d[(a + 1) % 3] + d[(a + 2) % 3]),
    }
}
