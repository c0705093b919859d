//! The voxel grid laid over the sample box (model.md §4): `n_a = round(L_a/h)` voxels per axis, centred on the
//! box, voxel (i, j, k) with centre `origin + (i + ½, j + ½, k + ½)·h`. Storage is C order with z fastest:
//! index = (i·ny + j)·nz + k, so x-slabs are contiguous.

use crate::geometry::Aabb;
use glam::DVec3;

/// Geometry of a voxel grid. `origin` is the corner of voxel (0, 0, 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Voxels along x, y and z.
    pub dims: [usize; 3],
    /// Corner of voxel (0, 0, 0) (m).
    pub origin: DVec3,
    /// Voxel size (m).
    pub h: f64,
}

impl Grid {
    /// The grid of voxel size `h` over `bounds`. When `L/h` is an integer (to 1e-9) the grid fills the box
    /// exactly; otherwise it has `round(L/h)` voxels and overhangs or falls short of each face by the same
    /// amount, less than h/2.
    pub fn over(bounds: &Aabb, h: f64) -> Self {
        let size = bounds.size();
        let mut dims = [0usize; 3];
        let mut origin = bounds.lo;
        for a in 0..3 {
            let ratio = size[a] / h;
            let n = ratio.round().max(1.0);
            dims[a] = n as usize;
            if (ratio - n).abs() > 1e-9 * n.max(1.0) {
                origin[a] += 0.5 * (size[a] - n * h);
            }
        }
        Self { dims, origin, h }
    }

    /// Voxel count, or `None` if it overflows `usize`.
    pub fn checked_len(&self) -> Option<usize> {
        self.dims[0]
            .checked_mul(self.dims[1])?
            .checked_mul(self.dims[2])
    }

    /// Number of voxels.
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Whether the grid has no voxel.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Voxels per x-slab.
    pub fn slab(&self) -> usize {
        self.dims[1] * self.dims[2]
    }

    /// Storage index of voxel (i, j, k).
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (i * self.dims[1] + j) * self.dims[2] + k
    }

    /// Voxel (i, j, k) of a storage index.
    #[inline]
    pub fn coords(&self, idx: usize) -> [usize; 3] {
        let k = idx % self.dims[2];
        let rest = idx / self.dims[2];
        [rest / self.dims[1], rest % self.dims[1], k]
    }

    /// Centre coordinate of voxel `i` along axis `a`.
    #[inline]
    pub fn centre(&self, a: usize, i: usize) -> f64 {
        self.origin[a] + (i as f64 + 0.5) * self.h
    }

    /// Volume of one voxel.
    pub fn voxel_volume(&self) -> f64 {
        self.h * self.h * self.h
    }

    /// Index range of voxels along axis `a` whose centre may lie in `[lo, hi]` (conservative by one voxel,
    /// clamped to the grid; empty when the interval misses the grid).
    pub fn span(&self, a: usize, lo: f64, hi: f64) -> std::ops::Range<usize> {
        let n = self.dims[a] as f64;
        let t0 = ((lo - self.origin[a]) / self.h - 0.5).floor();
        let t1 = ((hi - self.origin[a]) / self.h - 0.5).ceil() + 1.0;
        let a0 = t0.clamp(0.0, n) as usize;
        let a1 = t1.clamp(0.0, n) as usize;
        a0..a1.max(a0)
    }
}
