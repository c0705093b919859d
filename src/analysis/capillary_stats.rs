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
