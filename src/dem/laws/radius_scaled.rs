//! The paper's law (model.md §2.2): linear springs scaled by the pair radius, K_n = k_r·R*,
//! R* = 2·R_A·R_B/(R_A + R_B), K_s = (K_s/K_n)·K_n, with an optional viscous normal damping.

use super::{Law, PairLaw, ParamError, WallLaw, non_negative, positive};
use crate::dem::lanes::Real;
use crate::units::Pressure;
use serde::{Deserialize, Serialize};

law_params! {
    /// The `radius_scaled` law's keys of `[material]`.
    pub struct RadiusScaledParams {
        /// k_r = K_n/R.
        kn_over_r: Pressure = Pressure(1.5e8),
        /// K_s/K_n.
        ks_over_kn: f64 = 2.0 / 3.0,
        /// Optional viscous normal damping ratio ζ (0 = none).
        normal_damping_ratio: f64 = 0.0,
    }
}

/// Linear springs scaled by the pair radius, K_n = k_r·R*, R* = 2·R_A·R_B/(R_A + R_B) (model.md §2.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RadiusScaled {
    /// k_r = K_n/R (Pa).
    pub kn_over_r: f64,
    /// K_s/K_n.
    pub ks_over_kn: f64,
    /// Coulomb friction coefficient μ.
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

impl Law for RadiusScaled {
    type Params = RadiusScaledParams;

    fn from_params(params: &RadiusScaledParams, friction: f64) -> Self {
        RadiusScaled {
            kn_over_r: params.kn_over_r.0,
            ks_over_kn: params.ks_over_kn,
            friction,
            normal_damping_ratio: params.normal_damping_ratio,
        }
    }

    fn check(params: &RadiusScaledParams, in_use: bool) -> Result<(), ParamError> {
        if in_use {
            positive("kn_over_r", params.kn_over_r.0)?;
        }
        non_negative("ks_over_kn", params.ks_over_kn)?;
        non_negative("normal_damping_ratio", params.normal_damping_ratio)
    }

    fn set_friction(&mut self, mu: f64) {
        self.friction = mu;
    }

    fn kn_max(&self, r_max: f64) -> f64 {
        // R* ≤ R_max, reached by two spheres of radius R_max.
        self.kn_over_r * r_max
    }

    fn wall(&self) -> WallLaw {
        // model.md §2.3: K_w = k_r·2R, the limit R_B → ∞ of k_r·R*.
        WallLaw {
            kn_over_r: self.kn_over_r,
            kn: 0.0,
        }
    }
}
