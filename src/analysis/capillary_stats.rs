//! Counts over the interfaces and bridges of the last capillary update (model.md §3, 5.3).

use crate::capillary::{BridgeModel, CapillaryResult};
use serde::{Deserialize, Serialize};

/// Bridge and interface counts of one capillary result.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CapillaryCounts {
    /// Bridges in all (gap < 2r), ruptured ones included.
    pub n_bridges: usize,
    /// Bridges with hemisphere caps (not pendular).
    pub n_hemisphere: usize,
    /// Pendular bridges with toroidal caps.
    pub n_toroidal: usize,
    /// Pendular bridges without a toroidal root, dropped.
    pub n_ruptured: usize,
    /// Pendular bridges without a toroidal root that kept hemisphere caps.
    pub n_hemisphere_fallback: usize,
    /// Pendular bridges recomputed with the exact Young–Laplace meniscus.
    pub n_young_laplace: usize,
    /// Pendular bridges that kept hemisphere caps under `pendular = "hemisphere"`.
    pub n_pendular_hemisphere: usize,
    /// Σ liquid volume of the bridges that carry one (m³): the pendular bridges of the toroidal and
    /// Young–Laplace models; 0 when none does (hemisphere and cluster caps have no volume).
    pub pendular_volume: f64,
    /// Particles with n_caps > 0 whose caps cover the sphere (model.md §3.6).
    pub n_fully_wetted: usize,
    /// Particles without caps.
    pub n_dry: usize,
    /// Σ wetted area (m²).
    pub wetted_area: f64,
    /// Mean caps per particle.
    pub mean_caps: f64,
}

/// Counts over the bridges and particle interfaces of `r`.
pub fn capillary_counts(r: &CapillaryResult) -> CapillaryCounts {
    let mut c = CapillaryCounts {
        n_bridges: r.bridges.len(),
        ..Default::default()
    };
    for b in &r.bridges {
        match b.model {
            BridgeModel::Hemisphere => c.n_hemisphere += 1,
            BridgeModel::Toroidal => c.n_toroidal += 1,
            BridgeModel::Ruptured => c.n_ruptured += 1,
            BridgeModel::HemisphereFallback => c.n_hemisphere_fallback += 1,
            BridgeModel::YoungLaplace => c.n_young_laplace += 1,
            BridgeModel::PendularHemisphere => c.n_pendular_hemisphere += 1,
        }
        if let Some(v) = b.volume {
            c.pendular_volume += v;
        }
    }
    let mut caps = 0u64;
    for p in &r.particles {
        c.n_fully_wetted += usize::from(p.fully_wetted && p.n_caps > 0);
        c.n_dry += usize::from(p.n_caps == 0);
        c.wetted_area += p.area;
        caps += u64::from(p.n_caps);
    }
    if !r.particles.is_empty() {
        c.mean_caps = caps as f64 / r.particles.len() as f64;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capillary::Bridge;

    fn bridge(model: BridgeModel, volume: Option<f64>) -> Bridge {
        Bridge {
            i: 0,
            j: 1,
            gap: 0.0,
            isolated: volume.is_some(),
            model,
            theta_i: 0.3,
            theta_j: 0.3,
            r1: 1e-6,
            r2: 2e-6,
            volume,
        }
    }

    #[test]
    fn the_pendular_volume_sums_the_bridges_that_carry_one() {
        let r = CapillaryResult {
            particles: Vec::new(),
            bridges: vec![
                bridge(BridgeModel::Toroidal, Some(1.5e-18)),
                bridge(BridgeModel::Hemisphere, None),
                bridge(BridgeModel::YoungLaplace, Some(0.25e-18)),
                bridge(BridgeModel::PendularHemisphere, None),
                bridge(BridgeModel::Ruptured, None),
            ],
        };
        let c = capillary_counts(&r);
        assert_eq!(c.pendular_volume, 1.5e-18 + 0.25e-18);
        assert_eq!(
            (
                c.n_toroidal,
                c.n_young_laplace,
                c.n_pendular_hemisphere,
                c.n_hemisphere,
                c.n_ruptured
            ),
            (1, 1, 1, 1, 1)
        );
        assert_eq!(
            capillary_counts(&CapillaryResult::default()).pendular_volume,
            0.0
        );
    }
}
