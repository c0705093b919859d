//! Summary of the water-retention curve (model.md §4). The fit itself comes from the pore-morphology module;
//! this holds its numbers for the report and plots.

use serde::{Deserialize, Serialize};

/// van Genuchten fit Sr = [1 + (α·s)^n]^−m with the tangent-construction suctions (model.md §4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SwccSummary {
    /// α (1/Pa).
    pub alpha: f64,
    /// n (> 1).
    pub n: f64,
    /// m = 1 − 1/n.
    pub m: f64,
    /// Coefficient of determination of the fit.
    pub r2: f64,
    /// Air-entry value (Pa).
    pub air_entry: f64,
    /// Residual suction (Pa).
    pub residual_suction: f64,
}

impl SwccSummary {
    /// Sr at suction `suction` (Pa) on the fitted curve.
    pub fn sr(&self, suction: f64) -> f64 {
        crate::pore::vg_saturation(suction.max(0.0), self.alpha, self.n)
    }
}
