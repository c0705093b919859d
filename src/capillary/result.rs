use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The wetted interface of one particle and the capillary force on it (model.md §3.6). SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ParticleInterface {
    /// Total capillary force F_c = F_s + F_γ (N).
    pub force: DVec3,
    /// Pressure part F_s (N).
    pub pressure: DVec3,
    /// Surface-tension part F_γ (N).
    pub tension: DVec3,
    /// Lattice torque about the centre (N·m): a diagnostic; zero in exact mode.
    pub torque: DVec3,
    /// Wetted area (m²).
    pub area: f64,
    /// Contact-line length (m).
    pub line_length: f64,
    /// Number of wetted caps on the particle.
    pub n_caps: u32,
    /// Lattice points inside the wetted interface (0 in exact mode).
    pub n_inside: u32,
    /// Lattice points on the contact line (0 in exact mode).
    pub n_line: u32,
    /// n_caps > 0 and the caps cover the whole sphere.
    pub fully_wetted: bool,
}

/// How a bridge's caps were computed (model.md §3.2–3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BridgeModel {
    /// Hemisphere caps (not pendular).
    Hemisphere,
    /// Pendular, recomputed with the toroidal approximation.
    Toroidal,
    /// Pendular without a toroidal root, dropped (no caps).
    Ruptured,
    /// Pendular without a toroidal root, hemisphere caps kept.
    HemisphereFallback,
    /// Pendular, recomputed with the exact Young–Laplace meniscus.
    YoungLaplace,
    /// Pendular, hemisphere caps kept because `pendular = "hemisphere"`.
    PendularHemisphere,
}

impl BridgeModel {
    /// The model's name as written in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            BridgeModel::Hemisphere => "hemisphere",
            BridgeModel::Toroidal => "toroidal",
            BridgeModel::Ruptured => "ruptured",
            BridgeModel::HemisphereFallback => "hemisphere_fallback",
            BridgeModel::YoungLaplace => "young_laplace",
            BridgeModel::PendularHemisphere => "pendular_hemisphere",
        }
    }
}

/// One liquid bridge between particles `i < j` (model.md §3.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bridge {
    /// Index of the first particle (the smaller index).
    pub i: u32,
    /// Index of the second particle.
    pub j: u32,
    /// Surface gap d − R_i − R_j (m), negative for overlapping particles.
    pub gap: f64,
    /// Both hemisphere caps isolated (model.md §3.2).
    pub isolated: bool,
    /// How the bridge's caps were computed.
    pub model: BridgeModel,
    /// Cap half-angle on i (rad): the toroidal one for a toroidal bridge, otherwise the hemisphere one
    /// (a ruptured bridge keeps it for the record but wets nothing).
    pub theta_i: f64,
    /// Cap half-angle on j (rad), as `theta_i`.
    pub theta_j: f64,
    /// Meridian radius (m): the toroidal r1, or r = 2γ/s for hemisphere geometry.
    pub r1: f64,
    /// Neck radius (m): h(r1) − r1 of the meridian circle (may be negative for hemisphere geometry).
    pub r2: f64,
    /// Liquid volume of a pendular bridge (m³); `None` for hemisphere and cluster caps.
    pub volume: Option<f64>,
}

/// Everything one capillary update produces.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CapillaryResult {
    /// One entry per particle, in input order.
    pub particles: Vec<ParticleInterface>,
    /// Bridges sorted by (i, j).
    pub bridges: Vec<Bridge>,
}
