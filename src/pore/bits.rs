//! Voxel sets packed 64 to a word along z: line l = i·ny + j holds words l·W .. (l+1)·W, W = ⌈nz/64⌉,
//! voxel k of the line at bit k % 64 of word k / 64. Padding bits past nz are always zero.

use super::grid::Grid;
use rayon::prelude::*;

/// Lines per parallel task.
const LINES_PER_TASK: usize = 256;

/// Bits b of `c[b]` kept (at most 64 values); full words through fixed-size blocks of 8 that the
/// compiler turns into vector compares.
#[inline]
fn pack<T>(c: &[T], keep: &impl Fn(&T) -> bool) -> u64 {
    let mut x = 0u64;
    if c.len() == 64 {
        for (g, block) in c.chunks_exact(8).enumerate() {
            let mut byte = 0u64;
            for (b, v) in block.iter().enumerate() {
                byte |= (keep(v) as u64) << b;
            }
            x |= byte << (8 * g);
        }
    } else {
        for (b, v) in c.iter().enumerate() {
            x |= (keep(v) as u64) << b;
        }
    }
    x
}

/// A set of voxels of a grid, 64 to a word along z (see the module doc for the layout).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BitGrid {
    /// Words per z-line, ⌈nz/64⌉.
    pub words: usize,
    /// The words, line by line.
    pub data: Vec<u64>,
}

impl BitGrid {
    /// The empty set on `grid`.
    pub fn empty(grid: &Grid) -> Self {
        let words = grid.dims[2].div_ceil(64);
        Self {
            words,
            data: vec![0; grid.dims[0] * grid.dims[1] * words],
        }
    }

    /// The set {v : keep(values[v])} of a per-voxel array in grid order.
    pub fn from_fn<T: Sync>(grid: &Grid, values: &[T], keep: impl Fn(&T) -> bool + Sync) -> Self {
        let nz = grid.dims[2];
        let mut out = Self::empty(grid);
        let w = out.words;
        out.data
            .par_chunks_mut(w * LINES_PER_TASK)
            .enumerate()
            .for_each(|(t, chunk)| {
                for (n, line) in chunk.chunks_mut(w).enumerate() {
                    let l = t * LINES_PER_TASK + n;
                    let vals = &values[l * nz..(l + 1) * nz];
                    for (word, c) in line.iter_mut().zip(vals.chunks(64)) {
                        *word = pack(c, &keep);
                    }
                }
            });
        out
    }

    /// Bit position of voxel `v` (for [`Self::test`]); positions fit u32 when the grid does.
    pub fn position(&self, grid: &Grid, v: u32) -> u32 {
        let nz = grid.dims[2] as u32;
        (v / nz) * (self.words as u32 * 64) + v % nz
    }

    /// Whether the voxel at bit position `p` is in the set.
    #[inline]
    pub fn test(&self, p: u32) -> bool {
        self.data[(p >> 6) as usize] >> (p & 63) & 1 == 1
    }

    /// |self ∖ other|.
    pub fn count_minus(&self, other: &BitGrid) -> u64 {
        self.data
            .par_iter()
            .zip(&other.data)
            .map(|(a, b)| (a & !b).count_ones() as u64)
            .sum()
    }

    /// self ∩= other.
    pub fn and_assign(&mut self, other: &BitGrid) {
        self.data
            .par_iter_mut()
            .zip(&other.data)
            .for_each(|(a, b)| *a &= b);
    }

    /// self ∪= other.
    pub fn or_assign(&mut self, other: &BitGrid) {
        self.data
            .par_iter_mut()
            .zip(&other.data)
            .for_each(|(a, b)| *a |= b);
    }

    /// self ∖= other.
    pub fn and_not_assign(&mut self, other: &BitGrid) {
        self.data
            .par_iter_mut()
            .zip(&other.data)
            .for_each(|(a, b)| *a &= !b);
    }

    /// |self|.
    pub fn count(&self) -> u64 {
        self.data.par_iter().map(|a| a.count_ones() as u64).sum()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.data.iter().all(|&a| a == 0)
    }
}
