//! One stiffness for every pair, with viscous damping proportional to the effective mass, as LAMMPS and
//! LIGGGHTS `hooke/stiffness` define it (model.md §2.2): F_n = k_n·δ − γ_n·m_eff·v_n,
//! F_t = −k_t·ξ − γ_t·m_eff·v_t.

use super::{Law, PairLaw, ParamError, WallLaw, non_negative, positive};
use crate::dem::lanes::Real;
use crate::units::{Rate, Stiffness};
use serde::{Deserialize, Serialize};

law_params! {
    /// The `global` law's keys of `[material]`.
    pub struct GlobalParams {
        /// K_n.
        kn: Stiffness = Stiffness(1725.0),
        /// K_t.
        kt: Stiffness = Stiffness(1150.0),
        /// γ_n.
        gamma_n: Rate = Rate(0.0),
        /// γ_t.
        gamma_t: Rate = Rate(0.0),
    }
}

/// One stiffness for every pair, with viscous damping proportional to the effective mass (model.md §2.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Global {
    /// K_n (N/m).
    pub kn: f64,
    /// K_t (N/m).
    pub kt: f64,
    /// Coulomb friction coefficient μ.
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

impl Law for Global {
    type Params = GlobalParams;

    fn from_params(params: &GlobalParams, friction: f64) -> Self {
        Global {
            kn: params.kn.0,
            kt: params.kt.0,
            friction,
            gamma_n: params.gamma_n.0,
            gamma_t: params.gamma_t.0,
        }
    }

    fn check(params: &GlobalParams, in_use: bool) -> Result<(), ParamError> {
        if in_use {
            positive("kn", params.kn.0)?;
            non_negative("kt", params.kt.0)?;
        }
        non_negative("gamma_n", params.gamma_n.0)?;
        non_negative("gamma_t", params.gamma_t.0)
    }

    fn set_friction(&mut self, mu: f64) {
        self.friction = mu;
    }

    fn kn_max(&self, _r_max: f64) -> f64 {
        self.kn
    }

    fn wall(&self) -> WallLaw {
        // model.md §2.3: with the `global` law, K_w = K_n.
        WallLaw {
            kn_over_r: 0.0,
            kn: self.kn,
        }
    }
}
