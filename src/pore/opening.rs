//! One suction step of the morphological opening (SPEC 4, Hilpert & Miller): seeds = pore voxels with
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

/// The seeds 6-connected to a seed on an inlet face (breadth-first; the set reached does not depend on
/// the visiting order).
fn flood_from_inlets(seeds: &BitGrid, grid: &Grid, inlets: [bool; 6]) -> BitGrid {
    let [nx, ny, nz] = grid.dims;
    let mut kept = BitGrid::empty(grid);
    let mut queue: VecDeque<u32> = VecDeque::new();
    let visit = |kept: &mut BitGrid, q: &mut VecDeque<u32>, l: usize| {
        if seeds.get(grid, l) && !kept.get(grid, l) {
            kept.set(grid, l);
            q.push_back(l as u32);
        }
    };
    // Seeds on the inlet faces start the fill (a voxel on two faces is visited once).
    let faces: [(usize, usize); 6] = [
        (0, 0),
        (0, nx - 1),
        (1, 0),
        (1, ny - 1),
        (2, 0),
        (2, nz - 1),
    ];
    for (f, &(axis, layer)) in faces.iter().enumerate() {
        if !inlets[f] {
            continue;
        }
        let (na, nb) = match axis {
            0 => (ny, nz),
            1 => (nx, nz),
            _ => (nx, ny),
        };
        for a in 0..na {
            for b in 0..nb {
                let l = match axis {
                    0 => grid.index(layer, a, b),
                    1 => grid.index(a, layer, b),
                    _ => grid.index(a, b, layer),
                };
                visit(&mut kept, &mut queue, l);
            }
        }
    }
    let slab = grid.slab();
    while let Some(l) = queue.pop_front() {
        let l = l as usize;
        let [i, j, k] = grid.coords(l);
        if i > 0 {
            visit(&mut kept, &mut queue, l - slab);
        }
        if i + 1 < nx {
            visit(&mut kept, &mut queue, l + slab);
        }
        if j > 0 {
            visit(&mut kept, &mut queue, l - nz);
        }
        if j + 1 < ny {
            visit(&mut kept, &mut queue, l + nz);
        }
        if k > 0 {
            visit(&mut kept, &mut queue, l - 1);
        }
        if k + 1 < nz {
            visit(&mut kept, &mut queue, l + 1);
        }
    }
    kept
}
