//! The drainage curve without access limitation from one local-thickness map (model.md §4, option
//! [`super::Opening::Thickness`]).
//!
//! The local thickness of a pore voxel u is the largest D(v) over the inscribed balls B(v, D(v)) that
//! contain u (D = distance to the nearest solid voxel centre, open balls |u − v|² < D(v)²). The gas at
//! radius r is the union of the balls with D(v) ≥ r, i.e. the voxels whose local thickness is ≥ r: in the
//! continuum this is the opening of the pore space by balls of radius r; on voxels it is monotone in r
//! by construction and contains the voxel opening (each r-ball centred at v lies in B(v, D(v))).
//! The map is stored quantised to the curve's radii: each voxel keeps the first step at which it is gas.
//! Step k adds the balls of the voxels with r_k ≤ D < r_{k−1} (larger ones are painted already), found
//! by one exact weighted (power) transform.

use super::edt::power_cover;
use super::envelope::INF;
use super::grid::Grid;
use super::voxel::LIQUID;
use rayon::prelude::*;
use std::time::Instant;

/// Elements per parallel task of the element-wise loops.
const VOXEL_BATCH: usize = 1 << 16;

/// Paint levels 0.. of `map` for squared radii `r2` (voxel units, strictly descending); returns the
/// seconds of each step. `d2` is the squared EDT, `work` a scratch array of the same length.
pub fn paint_levels(
    map: &mut [u8],
    d2: &[i32],
    work: &mut [i32],
    grid: &Grid,
    r2: &[f64],
) -> Vec<f64> {
    let mut seconds = Vec::with_capacity(r2.len());
    let d2_max = d2.par_iter().copied().max().unwrap_or(0) as f64;
    let mut upper = f64::INFINITY;
    for (k, &r2k) in r2.iter().enumerate() {
        let t = Instant::now();
        let level = k as u8;
        if r2k <= 1.0 {
            // Every pore voxel has D ≥ 1 ≥ r: all of the pore is gas.
            map.par_iter_mut().for_each(|m| {
                if *m == LIQUID {
                    *m = level;
                }
            });
        } else if r2k <= d2_max {
            // New ball centres r_k² ≤ D² < r_{k−1}², weight −D².
            let new: usize = work
                .par_chunks_mut(VOXEL_BATCH)
                .zip(d2.par_chunks(VOXEL_BATCH))
                .map(|(w, d)| {
                    let mut n = 0;
                    for (w, &d) in w.iter_mut().zip(d) {
                        let df = d as f64;
                        *w = if df >= r2k && df < upper {
                            n += 1;
                            -d
                        } else {
                            INF
                        };
                    }
                    n
                })
                .sum();
            if new > 0 {
                power_cover(work, grid);
                map.par_chunks_mut(VOXEL_BATCH)
                    .zip(work.par_chunks(VOXEL_BATCH))
                    .for_each(|(m, w)| {
                        for (m, &w) in m.iter_mut().zip(w) {
                            if w < 0 && *m == LIQUID {
                                *m = level;
                            }
                        }
                    });
            }
        }
        upper = upper.min(r2k);
        seconds.push(t.elapsed().as_secs_f64());
    }
    seconds
}
