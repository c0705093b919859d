//! Voxelisation (model.md §4): a voxel is solid iff its centre lies in a sphere, |c − x_s|² ≤ R_s².
//!
//! The result is the phase/level map used everywhere in the module: one byte per voxel, [`SOLID`] for
//! solid voxels, otherwise the index of the first suction step at which the voxel is gas, or [`LIQUID`]
//! if it holds liquid at every step computed so far.

use super::grid::Grid;
use glam::DVec3;
use rayon::prelude::*;

/// Level-map value of a solid voxel.
pub const SOLID: u8 = 255;
/// Level-map value of a pore voxel that is not (yet) gas.
pub const LIQUID: u8 = 254;

/// x-planes per parallel task: fixed, so the work split never depends on the thread count.
const PLANES_PER_TASK: usize = 4;

/// The level map of `spheres` on `grid`: [`SOLID`] inside spheres, [`LIQUID`] elsewhere.
pub fn voxelize(grid: &Grid, centres: &[DVec3], radii: &[f64]) -> Vec<u8> {
    let [nx, _, _] = grid.dims;
    let slab = grid.slab();
    let tasks = nx.div_ceil(PLANES_PER_TASK);
    // Spheres binned by the tasks whose x-planes they may touch.
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); tasks];
    for (s, (c, &r)) in centres.iter().zip(radii).enumerate() {
        let xs = grid.span(0, c.x - r, c.x + r);
        if xs.is_empty() || grid.span(1, c.y - r, c.y + r).is_empty() {
            continue;
        }
        if grid.span(2, c.z - r, c.z + r).is_empty() {
            continue;
        }
        let tasks = xs.start / PLANES_PER_TASK..=(xs.end - 1) / PLANES_PER_TASK;
        for bin in &mut bins[tasks] {
            bin.push(s as u32);
        }
    }
    let mut map = vec![LIQUID; grid.len()];
    map.par_chunks_mut(slab * PLANES_PER_TASK)
        .enumerate()
        .for_each(|(t, chunk)| {
            let i0 = t * PLANES_PER_TASK;
            let i1 = i0 + chunk.len() / slab;
            for &s in &bins[t] {
                let (c, r) = (centres[s as usize], radii[s as usize]);
                mark_sphere(grid, chunk, i0..i1, c, r);
            }
        });
    map
}

/// Mark the voxels of one sphere inside planes `planes` (the chunk starts at plane `planes.start`).
fn mark_sphere(grid: &Grid, chunk: &mut [u8], planes: std::ops::Range<usize>, c: DVec3, r: f64) {
    let r2 = r * r;
    let xs = grid.span(0, c.x - r, c.x + r);
    let i_lo = xs.start.max(planes.start);
    let i_hi = xs.end.min(planes.end);
    let ys = grid.span(1, c.y - r, c.y + r);
    let zs = grid.span(2, c.z - r, c.z + r);
    for i in i_lo..i_hi {
        let dx = grid.centre(0, i) - c.x;
        let dx2 = dx * dx;
        if dx2 > r2 {
            continue;
        }
        let base_i = (i - planes.start) * grid.slab();
        for j in ys.clone() {
            let dy = grid.centre(1, j) - c.y;
            let dxy2 = dx2 + dy * dy;
            if dxy2 > r2 {
                continue;
            }
            let half = (r2 - dxy2).sqrt();
            let ks = grid.span(2, c.z - half, c.z + half);
            let k_lo = ks.start.max(zs.start);
            let k_hi = ks.end.min(zs.end);
            let row = base_i + j * grid.dims[2];
            for k in k_lo..k_hi {
                let dz = grid.centre(2, k) - c.z;
                // model.md §4: solid iff the voxel centre lies in the sphere (boundary included).
                if dxy2 + dz * dz <= r2 {
                    chunk[row + k] = SOLID;
                }
            }
        }
    }
}
