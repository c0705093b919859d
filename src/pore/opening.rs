//! One suction step of the morphological opening (model.md §4, Hilpert & Miller): seeds = pore voxels with
//! D ≥ r; with access limitation keep only the seed clusters 6-connected to a pore voxel on an inlet
//! face; gas = pore voxels closer than r to a kept seed (|u − v|² < r², exact); liquid = pore − gas.
//! Each step is computed from scratch, so its result does not depend on the other suctions of a curve.
//! Squared distances are integers, so D ≥ r ⟺ D² ≥ ⌈r²⌉ and |u − v|² < r² ⟺ |u − v|² ≤ ⌈r²⌉ − 1.

use super::bits::BitGrid;
use super::edt::dilate_sq;
use super::envelope::INF;
use super::grid::Grid;
use super::paint::{BallRows, dilate_bits};
use std::collections::VecDeque;

/// Cost of the separable dilation per voxel, in word operations of the bit-packed one.
const SEPARABLE_COST: f64 = 40.0;
/// Largest window of dilated lines per task of the bit-packed dilation.
const WINDOW_BYTES: usize = 64 << 20;

/// The gas of one step. `inlets` = [x−, x+, y−, y+, z−, z+] or `None` for no access limitation; `r2` the
/// squared radius in voxel units; `work` scratch for the separable fallback (sized on first use).
pub fn opening_gas(
    d2: &[i32],
    pore: &BitGrid,
    grid: &Grid,
    r2: f64,
    inlets: Option<[bool; 6]>,
    work: &mut Vec<i32>,
) -> BitGrid {
    let c = r2.ceil();
    if !c.is_finite() || c > INF as f64 {
        return BitGrid::empty(grid);
    }
    let cap = (c as i64).max(1);
    let mut seeds = BitGrid::from_fn(grid, d2, |&d| d as i64 >= cap);
    if let Some(f) = inlets {
        seeds = flood_from_inlets(&seeds, grid, f);
    }
    if cap <= 1 || seeds.data.iter().all(|&x| x == 0) {
        // r ≤ 1 voxel: only the kept seeds themselves (distance 0) are gas.
        return seeds;
    }
    let ball = BallRows::new(cap - 1);
    let bits = ball.cost(grid) < SEPARABLE_COST * grid.len() as f64
        && ball.window_bytes(grid) <= WINDOW_BYTES;
    let mut gas = if bits {
        dilate_bits(&seeds, grid, &ball)
    } else {
        work.resize(grid.len(), 0);
        let nz = grid.dims[2];
        for (l, line) in work.chunks_mut(nz).enumerate() {
            let w = &seeds.data[l * seeds.words..(l + 1) * seeds.words];
            for (k, x) in line.iter_mut().enumerate() {
                *x = if w[k / 64] >> (k % 64) & 1 == 1 {
                    0
                } else {
                    INF
                };
            }
        }
        dilate_sq(work, grid, cap as i32);
        BitGrid::from_fn(grid, work, |&x| x != INF)
    };
    gas.and_assign(pore);
    gas
}

/// Bits of `s` connected to `x` (x ⊆ s) through runs of `s` towards higher bits (occluded fill).
#[inline]
fn fill_up(mut x: u64, mut s: u64) -> u64 {
    for shift in [1, 2, 4, 8, 16, 32] {
        x |= s & (x << shift);
        s &= s << shift;
    }
    x
}

/// As [`fill_up`], towards lower bits.
#[inline]
fn fill_down(mut x: u64, mut s: u64) -> u64 {
    for shift in [1, 2, 4, 8, 16, 32] {
        x |= s & (x >> shift);
        s &= s >> shift;
    }
    x
}

/// The seeds 6-connected to a seed on an inlet face. A breadth-first fill over words: each queue entry
/// is a word of a line with the bits that reached it, spread along the line's runs 64 voxels at a time.
/// The set reached does not depend on the visiting order.
pub(super) fn flood_from_inlets(seeds: &BitGrid, grid: &Grid, inlets: [bool; 6]) -> BitGrid {
    let [nx, ny, nz] = grid.dims;
    let w = seeds.words;
    let mut kept = BitGrid::empty(grid);
    let mut queue: VecDeque<(u32, u32, u64)> = VecDeque::new();
    let all = |line: usize, q: &mut VecDeque<(u32, u32, u64)>| {
        for k in 0..w {
            q.push_back((line as u32, k as u32, u64::MAX));
        }
    };
    // Inlet seeds: whole lines on the x and y faces, the first or last voxel of every line on z faces.
    for j in 0..ny {
        if inlets[0] {
            all(j, &mut queue);
        }
        if inlets[1] {
            all((nx - 1) * ny + j, &mut queue);
        }
    }
    for i in 0..nx {
        if inlets[2] {
            all(i * ny, &mut queue);
        }
        if inlets[3] {
            all(i * ny + ny - 1, &mut queue);
        }
    }
    for l in 0..nx * ny {
        if inlets[4] {
            queue.push_back((l as u32, 0, 1));
        }
        if inlets[5] {
            queue.push_back((l as u32, (w - 1) as u32, 1 << ((nz - 1) % 64)));
        }
    }
    while let Some((line, q, reach)) = queue.pop_front() {
        let (line, q) = (line as usize, q as usize);
        let wi = line * w + q;
        let s = seeds.data[wi];
        let x = reach & s;
        if x & !kept.data[wi] == 0 {
            continue;
        }
        let new = (fill_up(x, s) | fill_down(x, s)) & !kept.data[wi];
        kept.data[wi] |= new;
        if q > 0 && new & 1 == 1 {
            queue.push_back((line as u32, (q - 1) as u32, 1 << 63));
        }
        if q + 1 < w && new >> 63 == 1 {
            queue.push_back((line as u32, (q + 1) as u32, 1));
        }
        let (i, j) = (line / ny, line % ny);
        let mut spread = |l: usize| queue.push_back((l as u32, q as u32, new));
        if i > 0 {
            spread(line - ny);
        }
        if i + 1 < nx {
            spread(line + ny);
        }
        if j > 0 {
            spread(line - 1);
        }
        if j + 1 < ny {
            spread(line + 1);
        }
    }
    kept
}
