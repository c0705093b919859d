use serde::{Deserialize, Serialize};

/// Largest contact angle accepted (rad): 80°; the cap and bridge models degenerate towards 90°.
pub const MAX_CONTACT_ANGLE: f64 = 80.0 * std::f64::consts::PI / 180.0;

/// How the per-particle integrals over the wetted interface are evaluated (model.md §3.6 / 3.8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integration {
    /// Fibonacci-lattice point sums (the paper's method).
    #[default]
    Lattice,
    /// Closed-form arc integrals over the boundary of the union of caps.
    Exact,
}

/// What to do with an isolated bridge that has no toroidal root (model.md §3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NoToroidalRoot {
    /// The bridge has ruptured: no caps (model `ruptured`).
    #[default]
    Drop,
    /// Keep the hemisphere caps (model `hemisphere_fallback`).
    Hemisphere,
}

/// Which cap's tangent a contact-line point takes when it lies in the rim band of several caps (model.md §3.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LineCap {
    /// The cap the point lies deepest in (largest θ_k − α_k); the reference data calls it `max`.
    #[default]
    Deepest,
    /// The cap whose rim is nearest (smallest |θ_k − α_k|).
    Nearest,
    /// The lowest cap index.
    First,
}

/// Whether the lattice's capillary torque is applied to the particles (model.md §3.6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TorqueMode {
    /// The exact torque is zero; the lattice torque is only reported.
    #[default]
    None,
    /// Apply the lattice torque (the paper lets F_γ drive rotation).
    Lattice,
}

/// How an isolated (pendular) bridge's caps are recomputed (model.md §3.2–3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pendular {
    /// The toroidal (Fisher) approximation (model.md §3.3; the paper's choice).
    #[default]
    Toroidal,
    /// The exact axisymmetric Young–Laplace meniscus.
    YoungLaplace,
    /// Keep the hemisphere caps (no recomputation).
    Hemisphere,
}

impl Pendular {
    /// The model's name as written in tables, JSON and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Pendular::Toroidal => "toroidal",
            Pendular::YoungLaplace => "young_laplace",
            Pendular::Hemisphere => "hemisphere",
        }
    }
}

/// Options of the capillary model (model.md §3.7 table, section `[capillary]`), SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CapillaryOptions {
    /// γ in N/m.
    pub surface_tension: f64,
    /// Number of lattice points P = 2N + 1 (odd, ≥ 101).
    pub lattice: usize,
    /// Exact arc integration or the surface lattice (model.md §3.4–3.5).
    pub integration: Integration,
    /// What becomes of a pendular bridge without a toroidal root.
    pub no_toroidal_root: NoToroidalRoot,
    /// Which cap's tangent a contact-line point in the rim band of several caps takes.
    pub line_cap: LineCap,
    /// Whether the lattice torque is applied to the particles or only reported.
    pub torque: TorqueMode,
    /// Contact angle θ of the liquid on the grains (rad), 0 ≤ θ ≤ 80°.
    pub contact_angle: f64,
    /// How isolated bridges are recomputed.
    pub pendular: Pendular,
}

impl Default for CapillaryOptions {
    fn default() -> Self {
        Self {
            surface_tension: 0.0728,
            lattice: 4001,
            integration: Integration::Lattice,
            no_toroidal_root: NoToroidalRoot::Drop,
            line_cap: LineCap::Deepest,
            torque: TorqueMode::None,
            contact_angle: 0.0,
            pendular: Pendular::Toroidal,
        }
    }
}
