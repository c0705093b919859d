//! What a finished stage reports (`summary.json`'s `stages`, model.md §5.2–5.4).

use crate::scenario::StageKind;
use serde::{Deserialize, Serialize};

/// What a finished stage reports (model.md §5.2–5.4). Every field is always serialised: the struct is part of
/// the binary checkpoint, whose format has no field names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageSummary {
    /// The stage's kind.
    pub kind: StageKind,
    /// Steps the stage took.
    pub steps: u64,
    /// Step at the end of the stage.
    pub end_step: u64,
    /// Simulated time at the end of the stage (s).
    pub time: f64,
    /// Pair-mean wall stresses (Pa).
    pub sigma: [f64; 3],
    /// (σ₊ − σ₋)/σ̄ per pair.
    pub imbalance: [f64; 3],
    /// Unbalanced force ratio at the end.
    pub ufr: f64,
    /// Void ratio of the box.
    pub void_ratio: f64,
    /// Porosity of the box.
    pub porosity: f64,
    /// Void ratio of the box 2·D_max inside every wall (None if the sample is too small).
    pub void_ratio_interior: Option<f64>,
    /// Porosity of that inner box.
    pub porosity_interior: Option<f64>,
    /// Coordination number Z (model.md §6).
    pub z: f64,
    /// Coordination number with wall contacts, Z_w.
    pub z_w: f64,
    /// Mechanical coordination number Z_m (rattlers left out).
    pub z_m: Option<f64>,
    /// Fraction of rattlers.
    pub rattler_fraction: Option<f64>,
    /// Suction at the end (Pa).
    pub suction: f64,
    /// Lower corner of the box (m).
    pub box_lo: [f64; 3],
    /// Upper corner of the box (m).
    pub box_hi: [f64; 3],
    /// Triaxial: void ratio at the start of shear.
    pub void_ratio_start_of_shear: Option<f64>,
    /// Triaxial: the suctions the sample went through before shearing (Pa).
    pub suction_path: Vec<f64>,
    /// Triaxial: peak deviator stress (Pa).
    pub peak_q: Option<f64>,
    /// Triaxial: axial strain at the peak.
    pub peak_axial_strain: Option<f64>,
    /// Triaxial: residual deviator stress (Pa).
    pub residual_q: Option<f64>,
    /// Mean contact stress p^c at the peak (model.md §6).
    pub p_peak: Option<f64>,
    /// Mean contact stress p^c over the residual window.
    pub p_residual: Option<f64>,
    /// χ at the start of shear.
    pub chi_start: Option<f64>,
    /// Mean χ over the residual window.
    pub chi_residual: Option<f64>,
    /// Sr at the start of shear.
    pub sr_start: Option<f64>,
    /// Sr at the end of the test.
    pub sr_residual: Option<f64>,
    /// Mean Z over the residual window.
    pub z_residual: Option<f64>,
    /// Capillary updates so far in the run.
    pub capillary_updates: u64,
    /// (μ_prep, void ratio) of the trials of a `target_void_ratio` bisection.
    pub friction_prep_trials: Vec<(f64, f64)>,
    /// Wall-clock seconds of the stage (a timing, not reproducible).
    pub seconds: f64,
    /// Wall-clock seconds of the shearing phase.
    pub shear_seconds: Option<f64>,
    /// Steps of the shearing phase.
    pub shear_steps: Option<u64>,
    /// Triaxial: q at the last row of the shear (Pa).
    pub final_q: Option<f64>,
    /// Triaxial: volumetric strain at the last row of the shear.
    pub final_volumetric_strain: Option<f64>,
    /// Triaxial: coordination number Z at the peak row.
    pub z_peak: Option<f64>,
    /// Triaxial: χ at the peak row.
    pub chi_peak: Option<f64>,
}
