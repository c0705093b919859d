//! Counts of one suction step read off the level map: liquid voxels, liquid–solid voxel faces and wetted
//! surface samples per sphere. A pore voxel with level ℓ is gas at step k iff ℓ ≤ k. All counts are
//! integers, so their sums do not depend on the work split.

use super::area::{ALWAYS_WET, Samples};
use super::grid::Grid;
use super::voxel::SOLID;
use rayon::prelude::*;

/// Voxels per parallel task of the surface sums (their order of summation is fixed by it).
const VOXEL_BATCH: usize = 1 << 16;

/// The pore voxels that share a face with a solid voxel (both inside the grid), with that face count.
pub struct SurfaceIndex {
    voxels: Vec<u32>,
    faces: Vec<u8>,
    pub pore: u64,
    pub faces_total: u64,
}

impl SurfaceIndex {
    pub fn build(map: &[u8], grid: &Grid) -> Self {
        let [nx, ny, nz] = grid.dims;
        let slab = grid.slab();
        let parts: Vec<(Vec<u32>, Vec<u8>, u64)> = (0..nx)
            .into_par_iter()
            .map(|i| {
                let (mut v, mut f, mut pore) = (Vec::new(), Vec::new(), 0u64);
                for j in 0..ny {
                    let row = (i * ny + j) * nz;
                    for k in 0..nz {
                        let l = row + k;
                        if map[l] == SOLID {
                            continue;
                        }
                        pore += 1;
                        let s = |c: bool, m: usize| (c && map[m] == SOLID) as u8;
                        let n = s(k > 0, l.wrapping_sub(1))
                            + s(k + 1 < nz, l + 1)
                            + s(j > 0, l.wrapping_sub(nz))
                            + s(j + 1 < ny, l + nz)
                            + s(i > 0, l.wrapping_sub(slab))
                            + s(i + 1 < nx, l + slab);
                        if n > 0 {
                            v.push(l as u32);
                            f.push(n);
                        }
                    }
                }
                (v, f, pore)
            })
            .collect();
        let mut out = Self {
            voxels: Vec::new(),
            faces: Vec::new(),
            pore: 0,
            faces_total: 0,
        };
        for (v, f, p) in parts {
            out.faces_total += f.iter().map(|&x| x as u64).sum::<u64>();
            out.voxels.extend_from_slice(&v);
            out.faces.extend_from_slice(&f);
            out.pore += p;
        }
        out
    }
}

impl SurfaceIndex {
    /// The same index with every voxel index mapped by `f`.
    pub fn remapped(&self, f: impl Fn(u32) -> u32 + Sync) -> Self {
        Self {
            voxels: self.voxels.par_iter().map(|&v| f(v)).collect(),
            faces: self.faces.clone(),
            pore: self.pore,
            faces_total: self.faces_total,
        }
    }
}

/// Counts of step k.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepCounts {
    pub liquid: u64,
    pub faces: u64,
    /// Wetted samples per sphere.
    pub wet: Vec<u32>,
}

/// Counts of one step: `liquid` liquid voxels in all, `is_liquid(v)` for a pore voxel v.
pub fn step_counts(
    liquid: u64,
    is_liquid: impl Fn(usize) -> bool + Sync,
    surface: &SurfaceIndex,
    samples: &Samples,
) -> StepCounts {
    let faces = surface
        .voxels
        .par_chunks(VOXEL_BATCH)
        .zip(surface.faces.par_chunks(VOXEL_BATCH))
        .map(|(v, f)| {
            v.iter()
                .zip(f)
                .map(|(&v, &f)| if is_liquid(v as usize) { f as u64 } else { 0 })
                .sum::<u64>()
        })
        .sum();
    let wet = (0..samples.lattice.len())
        .into_par_iter()
        .map(|s| {
            let (vox, cnt) = samples.row(s);
            vox.iter()
                .zip(cnt)
                .map(|(&v, &c)| {
                    if v == ALWAYS_WET || is_liquid(v as usize) {
                        c
                    } else {
                        0
                    }
                })
                .sum()
        })
        .collect();
    StepCounts { liquid, faces, wet }
}

/// Liquid voxels of step `k` of a level map.
pub fn liquid_in_levels(map: &[u8], k: u8) -> u64 {
    map.par_chunks(VOXEL_BATCH)
        .map(|c| c.iter().map(|&l| (l != SOLID && l > k) as u64).sum::<u64>())
        .sum()
}
