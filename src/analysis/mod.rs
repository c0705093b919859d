//! Micro-mechanical analysis (model.md §6). Reads a [`crate::snapshot::Snapshot`], never mutates state.
//!
//! [`analyse`] gathers every per-snapshot quantity into one serialisable [`Analysis`]; the pieces are
//! public for callers that need only one of them. Strength envelopes ([`envelope`]) work over a set of
//! tests rather than a snapshot.

mod anisotropy;
mod capillary_stats;
mod coordination;
pub mod envelope;
mod fabric;
mod histogram;
mod replicates;
pub mod stress;
mod swcc;
mod tensor;

pub use anisotropy::{AngularDistribution, angles};
pub use capillary_stats::{CapillaryCounts, capillary_counts};
pub use coordination::{Coordination, contact_counts, coordination};
pub use envelope::{EnvelopeFit, LineFit, StrengthPoint, fit as fit_envelope, peak_and_residual};
pub use fabric::{Fabric, fabric};
pub use histogram::Histogram;
pub use replicates::{Interval, t_975};
pub use stress::{CapillaryStress, StressAnalysis, StressSummary, WallStress, analyse_stress};
pub use swcc::SwccSummary;
pub use tensor::Tensor3;

use crate::snapshot::Snapshot;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Settings of [`analyse`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AnalysisOptions {
    /// Bin width of the force histograms (N); model.md §6: 1 µN.
    pub force_bin_width: f64,
    /// θ bins of the rose diagrams over [0°, 180°].
    pub theta_bins: usize,
    /// Axis θ is measured from; None: the snapshot's loading axis.
    pub loading_axis: Option<usize>,
}

impl Default for AnalysisOptions {
    fn default() -> Self {
        Self {
            force_bin_width: 1e-6,
            theta_bins: 18,
            loading_axis: None,
        }
    }
}

/// Angular distributions (model.md §6), θ from the loading axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Anisotropy {
    /// Inter-particle contact normals (δ > 0), number-weighted.
    pub contact_normals: AngularDistribution,
    /// Directions of the inter-particle contact force vectors, number-weighted.
    pub contact_forces: AngularDistribution,
    /// The same, weighted by |f|.
    pub contact_forces_weighted: AngularDistribution,
    /// Directions of the held capillary forces, number-weighted, over particles with a non-zero force
    /// that are not fully wetted (a fully wetted particle's force is lattice noise, model.md §3.6).
    pub capillary_forces: AngularDistribution,
}

/// Everything [`analyse`] reports for one snapshot. Stresses in Pa (compression positive), forces in N.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// Time step of the snapshot.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Matric suction (Pa).
    pub suction: f64,
    /// Volume inside the walls (m³).
    pub volume: f64,
    /// Axis from which angular distributions measure θ (0 = x, 1 = y, 2 = z).
    pub loading_axis: usize,
    /// Stress tensors and their invariants (model.md §6).
    pub stress: StressAnalysis,
    /// Coordination numbers.
    pub coordination: Coordination,
    /// Fabric tensors.
    pub fabric: Fabric,
    /// |f| of inter-particle contacts (δ > 0).
    pub contact_force_histogram: Histogram,
    /// |F_cap| of wetted particles (n_caps > 0; without interface data, particles with F_cap ≠ 0).
    pub capillary_force_histogram: Histogram,
    /// Angular distributions and their anisotropy coefficients.
    pub anisotropy: Anisotropy,
    /// Bridge and interface counts when the snapshot carries a capillary result.
    pub capillary: Option<CapillaryCounts>,
}

/// Analyse one snapshot (model.md §6).
pub fn analyse(snap: &Snapshot, opts: &AnalysisOptions) -> Analysis {
    let axis = opts.loading_axis.unwrap_or(snap.loading_axis) % 3;
    let active: Vec<_> = snap.contacts.iter().filter(|c| c.overlap > 0.0).collect();
    let normals: Vec<DVec3> = active.iter().map(|c| c.branch).collect();
    let forces: Vec<DVec3> = active.iter().map(|c| c.force).collect();
    let magnitudes: Vec<f64> = forces.iter().map(|f| f.length()).collect();

    let wetted = |p: usize| match &snap.capillary {
        Some(r) => r.particles.get(p).is_some_and(|i| i.n_caps > 0),
        None => snap.capillary_forces[p] != DVec3::ZERO,
    };
    let fully_wetted = |p: usize| {
        snap.capillary
            .as_ref()
            .and_then(|r| r.particles.get(p))
            .is_some_and(|i| i.fully_wetted)
    };
    let n = snap.capillary_forces.len();
    let cap_magnitudes: Vec<f64> = (0..n)
        .filter(|&p| wetted(p))
        .map(|p| snap.capillary_forces[p].length())
        .collect();
    let cap_dirs: Vec<DVec3> = (0..n)
        .filter(|&p| !fully_wetted(p))
        .map(|p| snap.capillary_forces[p])
        .collect();

    let bins = opts.theta_bins;
    let ad = |d: &[DVec3], w: Option<&[f64]>| AngularDistribution::estimate(d, w, axis, bins);
    Analysis {
        step: snap.step,
        time: snap.time,
        suction: snap.suction,
        volume: snap.bounds.volume(),
        loading_axis: axis,
        stress: analyse_stress(snap),
        coordination: coordination(snap),
        fabric: fabric(snap, axis),
        contact_force_histogram: Histogram::of(&magnitudes, opts.force_bin_width),
        capillary_force_histogram: Histogram::of(&cap_magnitudes, opts.force_bin_width),
        anisotropy: Anisotropy {
            contact_normals: ad(&normals, None),
            contact_forces: ad(&forces, None),
            contact_forces_weighted: ad(&forces, Some(&magnitudes)),
            capillary_forces: ad(&cap_dirs, None),
        },
        capillary: snap.capillary.as_ref().map(capillary_counts),
    }
}
