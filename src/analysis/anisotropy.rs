//! Angular distribution of orientations by the moment estimators of model.md §6:
//! E(θ, β) = 1/(4π)·[1 + (a20/4)·(3·cos 2θ + 1) + 3·sin²θ·(a22·cos 2β + b22·sin 2β)],
//! θ from the loading axis, axial data (n and −n counted alike).

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A set of orientations summarised by its anisotropy coefficients and θ density (docs/analysis.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AngularDistribution {
    /// Number of orientations used.
    pub n: usize,
    /// Effective sample size (Σw)²/Σw² (= n when number-weighted).
    pub n_effective: f64,
    /// Axial anisotropy coefficient a20 = 5·⟨P2(cos θ)⟩ (docs/analysis.md).
    pub a20: f64,
    /// Coefficient a22 = 5/4·⟨sin²θ·cos 2β⟩.
    pub a22: f64,
    /// Coefficient b22 = 5/4·⟨sin²θ·sin 2β⟩.
    pub b22: f64,
    /// Standard error of a20 (from the weighted sample variance).
    pub se_a20: f64,
    /// Standard error of a22.
    pub se_a22: f64,
    /// Standard error of b22.
    pub se_b22: f64,
    /// Weighted density per unit solid angle in equal θ bins over [0°, 180°] (n and −n both counted),
    /// normalised so that an isotropic set gives 1/(4π) in every bin.
    pub theta_density: Vec<f64>,
}

/// Spherical angles of `u` about `axis`: θ from the axis, β around it from the next axis (cyclic).
pub fn angles(u: DVec3, axis: usize) -> (f64, f64) {
    let a = u.to_array();
    let (z, x, y) = (a[axis % 3], a[(axis + 1) % 3], a[(axis + 2) % 3]);
    (f64::atan2((x * x + y * y).sqrt(), z), f64::atan2(y, x))
}

impl AngularDistribution {
    /// Estimate from orientations `dirs` (need not be unit; zero vectors are skipped) with weights
    /// (`None`: number-weighted). `theta_bins` ≥ 1 bins for the rose diagram.
    pub fn estimate(
        dirs: &[DVec3],
        weights: Option<&[f64]>,
        axis: usize,
        theta_bins: usize,
    ) -> Self {
        let bins = theta_bins.max(1);
        let mut hist = vec![0.0; bins];
        // Weighted sums of the three moment functions and of their squares.
        let (mut sw, mut sw2) = (0.0, 0.0);
        let mut s1 = [0.0; 3];
        let mut s2 = [0.0; 3];
        let mut n = 0usize;
        for (k, d) in dirs.iter().enumerate() {
            let w = weights.map_or(1.0, |w| w[k]);
            let len = d.length();
            if len == 0.0 || w <= 0.0 || !len.is_finite() {
                continue;
            }
            let (theta, beta) = angles(*d / len, axis);
            let c = theta.cos();
            let s2t = theta.sin().powi(2);
            // model.md §6: a20 = 5⟨P2(cos θ)⟩, a22 = 5/4⟨sin²θ cos 2β⟩, b22 = 5/4⟨sin²θ sin 2β⟩.
            let g = [
                5.0 * 0.5 * (3.0 * c * c - 1.0),
                1.25 * s2t * (2.0 * beta).cos(),
                1.25 * s2t * (2.0 * beta).sin(),
            ];
            for m in 0..3 {
                s1[m] += w * g[m];
                s2[m] += w * g[m] * g[m];
            }
            sw += w;
            sw2 += w * w;
            n += 1;
            // Axial data: n at θ and −n at π − θ, half the weight each.
            for t in [theta, PI - theta] {
                let b = ((t / PI * bins as f64) as usize).min(bins - 1);
                hist[b] += 0.5 * w;
            }
        }
        let mean: [f64; 3] = std::array::from_fn(|m| if sw > 0.0 { s1[m] / sw } else { 0.0 });
        let n_eff = if sw2 > 0.0 { sw * sw / sw2 } else { 0.0 };
        let se: [f64; 3] = std::array::from_fn(|m| {
            if n_eff > 1.0 {
                let var = (s2[m] / sw - mean[m] * mean[m]).max(0.0) * n_eff / (n_eff - 1.0);
                (var / n_eff).sqrt()
            } else {
                0.0
            }
        });
        let theta_density = (0..bins)
            .map(|b| {
                let (t0, t1) = (
                    b as f64 * PI / bins as f64,
                    (b + 1) as f64 * PI / bins as f64,
                );
                let omega = 2.0 * PI * (t0.cos() - t1.cos());
                if sw > 0.0 {
                    hist[b] / (sw * omega)
                } else {
                    0.0
                }
            })
            .collect();
        Self {
            n,
            n_effective: n_eff,
            a20: mean[0],
            a22: mean[1],
            b22: mean[2],
            se_a20: se[0],
            se_a22: se[1],
            se_b22: se[2],
            theta_density,
        }
    }

    /// E(θ, β) of model.md §6 with the estimated coefficients.
    pub fn density(&self, theta: f64, beta: f64) -> f64 {
        let s2 = theta.sin().powi(2);
        (1.0 + self.a20 / 4.0 * (3.0 * (2.0 * theta).cos() + 1.0)
            + 3.0 * s2 * (self.a22 * (2.0 * beta).cos() + self.b22 * (2.0 * beta).sin()))
            / (4.0 * PI)
    }

    /// E averaged over β: what `theta_density` estimates bin by bin.
    pub fn density_theta(&self, theta: f64) -> f64 {
        (1.0 + self.a20 / 4.0 * (3.0 * (2.0 * theta).cos() + 1.0)) / (4.0 * PI)
    }
}
