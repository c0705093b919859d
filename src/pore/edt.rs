//! Separable exact transforms on the voxel grid (model.md §4), built from the one-dimensional lower envelope of
//! [`super::envelope`], one pass per axis (Felzenszwalb & Huttenlocher; linear time):
//!
//! - [`edt_sq`]: squared Euclidean distance from every voxel centre to the nearest solid voxel centre
//!   (solid walls = a layer of solid voxels just outside the chosen box faces; open faces = no voxels
//!   outside);
//! - [`dilate_sq`]: squared distance to a set of seed voxels, only below a bound (a dilation);
//! - [`power_cover`]: whether each voxel lies strictly inside some ball B(v, √w_v) of a weighted set
//!   (the union of inscribed balls of the local-thickness map).
//!
//! All values are exact integers (squared distances between voxel centres, in voxel units). Every line is
//! transformed independently, so results are bitwise independent of the thread count.

use super::envelope::{Envelope, INF, all_inf, binary_line};
use super::grid::Grid;
use super::voxel::SOLID;
use rayon::prelude::*;

/// z-lines per parallel task.
const LINES_PER_TASK: usize = 64;
/// Neighbouring lines gathered together for the strided axes (16 × i32 = one cache line).
const BLOCK: usize = 16;

/// Largest voxel count per axis: keeps 3·n² and the envelope's cross products inside i32 / i64.
pub const MAX_DIM: usize = 16_384;

/// Squared EDT of the pore space of `map` (0 on solid voxels). `walls` = solid faces
/// [x−, x+, y−, y+, z−, z+].
pub fn edt_sq(map: &[u8], grid: &Grid, walls: [bool; 6]) -> Vec<i32> {
    let nz = grid.dims[2];
    let mut d = vec![0i32; map.len()];
    d.par_chunks_mut(nz * LINES_PER_TASK)
        .zip(map.par_chunks(nz * LINES_PER_TASK))
        .for_each(|(dc, mc)| {
            for (line, phases) in dc.chunks_mut(nz).zip(mc.chunks(nz)) {
                for (x, &p) in line.iter_mut().zip(phases) {
                    *x = if p == SOLID { 0 } else { 1 };
                }
                binary_line(line, [walls[4], walls[5]], INF);
            }
        });
    envelope_pass(&mut d, grid, 1, [walls[2], walls[3]], INF);
    envelope_pass(&mut d, grid, 0, [walls[0], walls[1]], INF);
    d
}

/// In place: `work` holds 0 at seed voxels (anything else elsewhere); on return it holds the squared
/// distance to the nearest seed where that is below `cap`, [`INF`] elsewhere. Open boundaries.
pub fn dilate_sq(work: &mut [i32], grid: &Grid, cap: i32) {
    let nz = grid.dims[2];
    work.par_chunks_mut(nz * LINES_PER_TASK).for_each(|c| {
        for line in c.chunks_mut(nz) {
            binary_line(line, [false, false], cap);
        }
    });
    envelope_pass(work, grid, 1, [false, false], cap);
    envelope_pass(work, grid, 0, [false, false], cap);
}

/// In place: `work` holds −w_v (w_v > 0, a squared radius) at ball centres and [`INF`] elsewhere; on return
/// a voxel u holds a negative value iff |u − v|² < w_v for some centre v, [`INF`] otherwise.
pub fn power_cover(work: &mut [i32], grid: &Grid) {
    envelope_pass(work, grid, 2, [false, false], 0);
    envelope_pass(work, grid, 1, [false, false], 0);
    envelope_pass(work, grid, 0, [false, false], 0);
}

/// One envelope pass along `axis` over the whole grid.
fn envelope_pass(data: &mut [i32], grid: &Grid, axis: usize, walls: [bool; 2], cap: i32) {
    let [nx, ny, nz] = grid.dims;
    let any_wall = walls[0] || walls[1];
    match axis {
        2 => data.par_chunks_mut(nz * LINES_PER_TASK).for_each_init(
            || (Envelope::default(), vec![0i32; nz]),
            |(env, buf), c| {
                for line in c.chunks_mut(nz) {
                    if !any_wall && all_inf(line) {
                        continue;
                    }
                    buf.copy_from_slice(line);
                    env.run(buf, line, walls, cap);
                }
            },
        ),
        1 => data.par_chunks_mut(ny * nz).for_each_init(
            || Strided::new(ny),
            |s, plane| {
                for k0 in (0..nz).step_by(BLOCK) {
                    let b = BLOCK.min(nz - k0);
                    for j in 0..ny {
                        for t in 0..b {
                            s.gather[t * ny + j] = plane[j * nz + k0 + t];
                        }
                    }
                    let ran = s.run(b, walls, cap);
                    for j in 0..ny {
                        for (t, _) in ran.iter().enumerate().take(b).filter(|r| *r.1) {
                            plane[j * nz + k0 + t] = s.out[t * ny + j];
                        }
                    }
                }
            },
        ),
        _ => {
            let blocks = nz.div_ceil(BLOCK);
            let slab = ny * nz;
            let ptr = SharedMut(data.as_mut_ptr());
            (0..ny * blocks).into_par_iter().for_each_init(
                || Strided::new(nx),
                |s, task| {
                    let (j, kb) = (task / blocks, task % blocks);
                    let k0 = kb * BLOCK;
                    let b = BLOCK.min(nz - k0);
                    let base = j * nz + k0;
                    for i in 0..nx {
                        for t in 0..b {
                            // SAFETY: this task alone touches the voxels (i, j, k0..k0+b) for all i.
                            s.gather[t * nx + i] = unsafe { ptr.read(i * slab + base + t) };
                        }
                    }
                    let ran = s.run(b, walls, cap);
                    for i in 0..nx {
                        for (t, _) in ran.iter().enumerate().take(b).filter(|r| *r.1) {
                            // SAFETY: as above, disjoint from every other task's voxels.
                            unsafe { ptr.write(i * slab + base + t, s.out[t * nx + i]) };
                        }
                    }
                },
            );
        }
    }
}

/// Buffers for a block of `BLOCK` strided lines of length `n`, stored line after line.
struct Strided {
    n: usize,
    env: Envelope,
    gather: Vec<i32>,
    out: Vec<i32>,
    ran: [bool; BLOCK],
}

impl Strided {
    fn new(n: usize) -> Self {
        Self {
            n,
            env: Envelope::default(),
            gather: vec![0; n * BLOCK],
            out: vec![0; n * BLOCK],
            ran: [false; BLOCK],
        }
    }

    fn run(&mut self, b: usize, walls: [bool; 2], cap: i32) -> [bool; BLOCK] {
        let n = self.n;
        let any_wall = walls[0] || walls[1];
        for t in 0..BLOCK {
            self.ran[t] = false;
            if t < b {
                let f = &self.gather[t * n..(t + 1) * n];
                if any_wall || !all_inf(f) {
                    let o = &mut self.out[t * n..(t + 1) * n];
                    self.ran[t] = self.env.run(f, o, walls, cap);
                }
            }
        }
        self.ran
    }
}

/// A raw pointer shared by tasks that touch disjoint elements.
#[derive(Clone, Copy)]
struct SharedMut(*mut i32);
// SAFETY: the pointer is only used for element accesses (of `i32`, which is `Send` and `Sync`) that the
// callers of `read` and `write` prove disjoint between tasks.
unsafe impl Send for SharedMut {}
// SAFETY: as for `Send`: shared between tasks, it reaches only elements that no two tasks access at once.
unsafe impl Sync for SharedMut {}

impl SharedMut {
    /// # Safety
    /// `i` in bounds and not written concurrently by another task.
    #[inline]
    unsafe fn read(self, i: usize) -> i32 {
        // SAFETY: in bounds and without a concurrent writer, by the caller's contract.
        unsafe { *self.0.add(i) }
    }
    /// # Safety
    /// `i` in bounds and not accessed concurrently by another task.
    #[inline]
    unsafe fn write(self, i: usize, v: i32) {
        // SAFETY: in bounds and without a concurrent access, by the caller's contract.
        unsafe { *self.0.add(i) = v }
    }
}
