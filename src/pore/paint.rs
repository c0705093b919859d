//! Dilation of a seed set by a ball {d : |d|² ≤ max_d2} on bit-packed z-lines (64 voxels a word).
//!
//! The ball is a union of z-segments: rows (dx, dy, w) with |dz| ≤ w. Each source line is dilated along
//! z once for every half-width w (E_w = E_{w−1} | E_{w−1} << 1 | E_{w−1} >> 1), and a target line is the
//! OR of E_w of the source lines (i − dx, j − dy) over the rows. Exact, integer-free, and about
//! rows/64 word operations per voxel; every target line is computed on its own, so the result does not
//! depend on the thread count.

use super::bits::BitGrid;
use super::grid::Grid;
use rayon::prelude::*;

/// Target x-planes per parallel task (each task rebuilds the dilated source lines it reads).
const PLANES_PER_TASK: usize = 16;

/// The ball as rows (dx, dy, w), sorted by dx.
pub struct BallRows {
    rows: Vec<(i64, i64, usize)>,
    /// w of (dx, dy) at [(dx + reach)·(2·reach + 1) + dy + reach], where dx² + dy² ≤ max_d2.
    widths: Vec<usize>,
    max_d2: i64,
    /// Largest |dx|, |dy| or |dz| of the ball, ⌊√max_d2⌋ (voxels).
    pub reach: usize,
}

/// Largest w ≥ 0 with w² ≤ n (n ≥ 0).
fn isqrt(n: i64) -> i64 {
    let mut w = (n as f64).sqrt() as i64;
    while w * w > n {
        w -= 1;
    }
    while (w + 1) * (w + 1) <= n {
        w += 1;
    }
    w
}

impl BallRows {
    /// The rows of the ball of squared radius `max_d2` (voxels²).
    pub fn new(max_d2: i64) -> Self {
        let reach = isqrt(max_d2);
        let mut rows = Vec::new();
        for dx in -reach..=reach {
            for dy in -reach..=reach {
                let rem = max_d2 - dx * dx - dy * dy;
                if rem >= 0 {
                    rows.push((dx, dy, isqrt(rem) as usize));
                }
            }
        }
        let side = (2 * reach + 1) as usize;
        let mut widths = vec![0; side * side];
        for &(dx, dy, w) in &rows {
            widths[(dx + reach) as usize * side + (dy + reach) as usize] = w;
        }
        Self {
            rows,
            widths,
            max_d2,
            reach: reach as usize,
        }
    }

    /// Word operations of one dilation of `grid` (the OR of one source line per row and target line).
    pub fn cost(&self, grid: &Grid) -> f64 {
        (grid.dims[0] * grid.dims[1]) as f64
            * self.rows.len() as f64
            * grid.dims[2].div_ceil(64) as f64
    }

    /// Bytes of dilated source lines one task holds.
    pub fn window_bytes(&self, grid: &Grid) -> usize {
        let words = grid.dims[2].div_ceil(64);
        (PLANES_PER_TASK + 2 * self.reach) * grid.dims[1] * (self.reach + 1) * words * 8
    }
}

/// The dilation of `seeds` by the ball (not yet restricted to the pore).
pub fn dilate_bits(seeds: &BitGrid, grid: &Grid, ball: &BallRows) -> BitGrid {
    let [nx, ny, nz] = grid.dims;
    let words = seeds.words;
    let widths = ball.reach + 1;
    let mut out = BitGrid::empty(grid);
    // Padding bits past nz of the last word are cleared at the end of each line.
    let last_mask = if nz.is_multiple_of(64) {
        u64::MAX
    } else {
        (1u64 << (nz % 64)) - 1
    };
    out.data
        .par_chunks_mut(ny * words * PLANES_PER_TASK)
        .enumerate()
        .for_each(|(t, chunk)| {
            let i0 = t * PLANES_PER_TASK;
            let i1 = i0 + chunk.len() / (ny * words);
            let s0 = i0.saturating_sub(ball.reach);
            let s1 = (i1 + ball.reach).min(nx);
            // e[((p·ny + j)·widths + w)·words ..]: source plane s0 + p, line j, half-width w.
            let line_len = widths * words;
            let mut e = vec![0u64; (s1 - s0) * ny * line_len];
            // The non-empty source lines of every source plane, ascending.
            let mut nonempty: Vec<Vec<u32>> = vec![Vec::new(); s1 - s0];
            for (p, list) in nonempty.iter_mut().enumerate() {
                for j in 0..ny {
                    let src_line = (s0 + p) * ny + j;
                    let src = &seeds.data[src_line * words..(src_line + 1) * words];
                    if src.iter().all(|&x| x == 0) {
                        continue;
                    }
                    list.push(j as u32);
                    let base = (p * ny + j) * line_len;
                    let el = &mut e[base..base + line_len];
                    el[..words].copy_from_slice(src);
                    for w in 1..widths {
                        let (prev, cur) = el.split_at_mut(w * words);
                        let prev = &prev[(w - 1) * words..];
                        for q in 0..words {
                            let x = prev[q];
                            let lo = if q > 0 { prev[q - 1] >> 63 } else { 0 };
                            let hi = if q + 1 < words { prev[q + 1] << 63 } else { 0 };
                            cur[q] = x | (x << 1) | lo | (x >> 1) | hi;
                        }
                    }
                }
            }
            let reach = ball.reach as i64;
            let side = (2 * reach + 1) as usize;
            for i in i0..i1 {
                for j in 0..ny {
                    let o = ((i - i0) * ny + j) * words;
                    let acc = &mut chunk[o..o + words];
                    let si_lo = (i as i64 - reach).max(s0 as i64) as usize;
                    let si_hi = ((i as i64 + reach) as usize).min(s1 - 1);
                    for si in si_lo..=si_hi {
                        let dx = i as i64 - si as i64;
                        let ry = isqrt(ball.max_d2 - dx * dx);
                        let list = &nonempty[si - s0];
                        let lo = j as i64 - ry;
                        let first = list.partition_point(|&x| (x as i64) < lo);
                        for &sj in &list[first..] {
                            let dy = j as i64 - sj as i64;
                            if dy < -ry {
                                break;
                            }
                            // Half-width of the ball's z-segment at (dx, dy).
                            let w =
                                ball.widths[(dx + reach) as usize * side + (dy + reach) as usize];
                            let line = (si - s0) * ny + sj as usize;
                            let src = &e[line * line_len + w * words..][..words];
                            for (a, &x) in acc.iter_mut().zip(src) {
                                *a |= x;
                            }
                        }
                    }
                    acc[words - 1] &= last_mask;
                }
            }
        });
    out
}
