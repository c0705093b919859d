//! Memory needed by a drainage curve, estimated before any allocation, and the voxel size that would fit.

use super::area::lattice_size;
use super::grid::Grid;
use crate::geometry::Aabb;
use serde::Serialize;

/// What a curve will allocate (bytes), an upper bound dominated by 9.5 bytes per voxel: the level map
/// (u8), the squared distance map (i32), a scratch array (i32, only for the local-thickness map and the
/// separable dilation) and four voxel bit sets; plus the surface samples and the surface index.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MemoryEstimate {
    /// Voxels along x, y and z.
    pub dims: [usize; 3],
    /// Number of voxels.
    pub voxels: u64,
    /// Number of surface samples (upper bound).
    pub surface_samples: u64,
    /// Estimated memory (bytes).
    pub bytes: u64,
}

impl MemoryEstimate {
    /// Voxel size (m) at which the estimate would be about `limit` bytes, rounded up to two significant
    /// digits (the voxel arrays scale as h⁻³).
    pub fn suggested_voxel(&self, h: f64, limit: u64) -> f64 {
        let ratio = (self.bytes as f64 / limit.max(1) as f64).max(1.0);
        let h1 = h * ratio.cbrt() * 1.02;
        let e = h1.log10().floor() - 1.0;
        let step = 10f64.powf(e);
        (h1 / step).ceil() * step
    }
}

/// Estimate for `radii` in `bounds` at voxel `h`, sample spacing `spacing` (m) and `steps` suction steps.
pub fn estimate(
    bounds: &Aabb,
    radii: &[f64],
    h: f64,
    spacing: f64,
    steps: usize,
) -> MemoryEstimate {
    let grid = Grid::over(bounds, h);
    let voxels = grid.dims.iter().map(|&d| d as u64).product::<u64>();
    let samples: u64 = radii.iter().map(|&r| lattice_size(r, spacing) as u64).sum();
    let [nx, ny, nz] = grid.dims.map(|d| d as u64);
    let largest_face = (nx * ny).max(ny * nz).max(nx * nz);
    let bytes = voxels * 9
        + voxels / 2
        // Samples (voxel, count, remapped voxel) and the surface index (at most a quarter of the voxels).
        + samples * 12
        + voxels / 4 * 9
        // Breadth-first frontier of the access fill, sphere rows, per-step per-sphere areas.
        + largest_face * 6 * 4
        + radii.len() as u64 * (32 + 12 * steps as u64);
    MemoryEstimate {
        dims: grid.dims,
        voxels,
        surface_samples: samples,
        bytes,
    }
}
