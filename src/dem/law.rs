//! Contact force laws (model.md §2.2). A law gives the stiffnesses, damping and friction of a pair; the kernel in
//! `pair_force.rs` is generic over it, so a new law plugs in here without touching the step loop.

use super::lanes::Real;
use serde::{Deserialize, Serialize};

/// What the contact kernel asks of a force law for one pair (or one pair per lane: see `Real`).
pub trait PairLaw: Sync {
    /// Normal and tangential spring stiffness (N/m) for radii `ra`, `rb`.
    fn stiffness<T: Real>(&self, ra: T, rb: T) -> (T, T);
    /// Viscous normal and tangential damping coefficients (N·s/m) for effective mass `m_eff` and `kn`.
    fn damping<T: Real>(&self, m_eff: T, kn: T) -> (T, T);
    /// Coulomb friction coefficient μ.
    fn friction(&self) -> f64;
    /// Whether `damping` can be non-zero (lets the kernel skip the relative-velocity work).
    fn is_viscous(&self) -> bool;
}

/// Linear springs scaled by the pair radius, K_n = k_r·R*, R* = 2·R_A·R_B/(R_A + R_B) (model.md §2.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RadiusScaled {
    /// k_r = K_n/R (Pa).
    pub kn_over_r: f64,
    /// K_s/K_n.
    pub ks_over_kn: f64,
    pub friction: f64,
    /// Optional viscous normal damping ratio ζ (0 = none): c_n = 2ζ·sqrt(m*·K_n).
    pub normal_damping_ratio: f64,
}

impl PairLaw for RadiusScaled {
    #[inline(always)]
    fn stiffness<T: Real>(&self, ra: T, rb: T) -> (T, T) {
        // model.md §2.2: K_n = k_r·R*, R* = 2·R_A·R_B/(R_A + R_B); K_s = (K_s/K_n)·K_n.
        let kn = T::splat(self.kn_over_r * 2.0) * ra * rb / (ra + rb);
        (kn, T::splat(self.ks_over_kn) * kn)
    }
    #[inline(always)]
    fn damping<T: Real>(&self, m_eff: T, kn: T) -> (T, T) {
        // model.md §2.2 option: c_n = 2ζ·sqrt(m*·K_n).
        (
            T::splat(2.0 * self.normal_damping_ratio) * (m_eff * kn).sqrt(),
            T::splat(0.0),
        )
    }
    #[inline(always)]
    fn friction(&self) -> f64 {
        self.friction
    }
    #[inline(always)]
    fn is_viscous(&self) -> bool {
        self.normal_damping_ratio > 0.0
    }
}

/// One stiffness for every pair, with viscous damping proportional to the effective mass, as LAMMPS and
/// LIGGGHTS `hooke/stiffness` define it: F_n = k_n·δ − γ_n·m_eff·v_n, F_t = −k_t·ξ − γ_t·m_eff·v_t.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Global {
    pub kn: f64,
    pub kt: f64,
    pub friction: f64,
    /// γ_n (1/s).
    pub gamma_n: f64,
    /// γ_t (1/s).
    pub gamma_t: f64,
}

impl PairLaw for Global {
    #[inline(always)]
    fn stiffness<T: Real>(&self, _ra: T, _rb: T) -> (T, T) {
        (T::splat(self.kn), T::splat(self.kt))
    }
    #[inline(always)]
    fn damping<T: Real>(&self, m_eff: T, _kn: T) -> (T, T) {
        (
            T::splat(self.gamma_n) * m_eff,
            T::splat(self.gamma_t) * m_eff,
        )
    }
    #[inline(always)]
    fn friction(&self) -> f64 {
        self.friction
    }
    #[inline(always)]
    fn is_viscous(&self) -> bool {
        self.gamma_n > 0.0 || self.gamma_t > 0.0
    }
}

/// The laws the world knows; the step dispatches once per step to the kernel monomorphised for the law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactLaw {
    RadiusScaled(RadiusScaled),
    Global(Global),
}

impl ContactLaw {
    pub fn friction(&self) -> f64 {
        match self {
            ContactLaw::RadiusScaled(l) => l.friction,
            ContactLaw::Global(l) => l.friction,
        }
    }

    pub fn set_friction(&mut self, mu: f64) {
        match self {
            ContactLaw::RadiusScaled(l) => l.friction = mu,
            ContactLaw::Global(l) => l.friction = mu,
        }
    }

    /// Largest normal stiffness over pairs with radii in [r_min, r_max].
    pub fn kn_max(&self, r_max: f64) -> f64 {
        match self {
            ContactLaw::RadiusScaled(l) => l.kn_over_r * r_max,
            ContactLaw::Global(l) => l.kn,
        }
    }
}
