//! Surface samples for the liquid–solid interface area (model.md §4).
//!
//! Each sphere carries a Fibonacci lattice (model.md §3.4) of P points u; a point counts for the sphere's
//! surface when its surface position q = x + R·u lies in the box and in no other sphere (analytic test).
//! Its phase is the phase of the pore voxel nearest to p = x + (R + h/2)·u, just outside the solid; a
//! wetted fraction times 4πR² is the sphere's interface area. At Sr = 1 this is the area of the union of
//! sphere surfaces inside the box, up to lattice error.

use super::grid::Grid;
use super::voxel::SOLID;
use crate::geometry::{Aabb, pairs_within};
use glam::DVec3;
use rayon::prelude::*;

/// Largest Chebyshev search radius (voxels) for the nearest pore voxel; a point farther from every pore
/// voxel lies in a neck far below the resolution and is taken as wetted at every suction.
const MAX_SEARCH: i64 = 16;
/// Marker of such a point.
pub const ALWAYS_WET: u32 = u32::MAX;
/// Spheres per parallel task.
const SPHERES_PER_TASK: usize = 64;

/// Surface samples of all spheres, in compressed rows: sphere `s` owns entries `starts[s]..starts[s+1]`,
/// each a pore voxel nearest to some of its counted points and the number of those points.
#[derive(Debug, Clone, Default)]
pub struct Samples {
    pub starts: Vec<usize>,
    pub voxels: Vec<u32>,
    pub counts: Vec<u32>,
    /// Lattice size P of each sphere (area per point = 4πR²/P).
    pub lattice: Vec<u32>,
}

impl Samples {
    pub fn row(&self, s: usize) -> (&[u32], &[u32]) {
        let r = self.starts[s]..self.starts[s + 1];
        (&self.voxels[r.clone()], &self.counts[r])
    }

    /// Counted points of sphere `s`.
    pub fn points(&self, s: usize) -> u64 {
        self.row(s).1.iter().map(|&c| c as u64).sum()
    }

    /// All counted points.
    pub fn total(&self) -> u64 {
        self.counts.iter().map(|&c| c as u64).sum()
    }

    /// The same samples with every voxel index mapped by `f` (points of [`ALWAYS_WET`] kept).
    pub fn remapped(&self, f: impl Fn(u32) -> u32 + Sync) -> Self {
        Self {
            starts: self.starts.clone(),
            voxels: self
                .voxels
                .par_iter()
                .map(|&v| if v == ALWAYS_WET { v } else { f(v) })
                .collect(),
            counts: self.counts.clone(),
            lattice: self.lattice.clone(),
        }
    }

    /// Area per lattice point of sphere `s`.
    pub fn point_area(&self, s: usize, radius: f64) -> f64 {
        4.0 * std::f64::consts::PI * radius * radius / self.lattice[s] as f64
    }
}

/// Odd lattice size for a sphere of radius `r`: spacing about `spacing` (metres), at least 101 points.
pub fn lattice_size(r: f64, spacing: f64) -> u32 {
    let p = (4.0 * std::f64::consts::PI * r * r / (spacing * spacing)).ceil();
    let p = p.clamp(101.0, (u32::MAX / 4) as f64) as u32;
    p | 1
}

/// The unit vector of point `i` (0 ≤ i < P) of the P-point Fibonacci lattice (model.md §3.4, index i − N).
#[inline]
pub fn fibonacci_point(i: u32, p: u32) -> DVec3 {
    // model.md §3.4: lat = asin(2i/P), lon = 2π·i/Φ, i = −N … N.
    let n = (p / 2) as i64;
    let ii = i as i64 - n;
    let sin_lat = 2.0 * ii as f64 / p as f64;
    let cos_lat = (1.0 - sin_lat * sin_lat).max(0.0).sqrt();
    let inv_phi = 2.0 / (1.0 + 5f64.sqrt());
    let lon = 2.0 * std::f64::consts::PI * ((ii as f64 * inv_phi).rem_euclid(1.0));
    let (s, c) = lon.sin_cos();
    DVec3::new(c * cos_lat, s * cos_lat, sin_lat)
}

/// Sample every sphere surface on `map` (the level map; only SOLID vs pore matters here).
pub fn sample_surfaces(
    grid: &Grid,
    map: &[u8],
    bounds: &Aabb,
    centres: &[DVec3],
    radii: &[f64],
    spacing: f64,
) -> Samples {
    let n = centres.len();
    let pairs = pairs_within(centres, radii, 0.0);
    // Full neighbour rows (both directions) of overlapping spheres.
    let mut rows: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (i, j) in pairs.iter() {
        rows[i].push(j as u32);
        rows[j].push(i as u32);
    }
    let lattice: Vec<u32> = radii.iter().map(|&r| lattice_size(r, spacing)).collect();
    let chunks: Vec<(Vec<usize>, Vec<u32>, Vec<u32>)> = (0..n.div_ceil(SPHERES_PER_TASK))
        .into_par_iter()
        .map(|t| {
            let lo = t * SPHERES_PER_TASK;
            let hi = (lo + SPHERES_PER_TASK).min(n);
            let mut lens = Vec::with_capacity(hi - lo);
            let (mut vox, mut cnt) = (Vec::new(), Vec::new());
            let mut mine = Vec::new();
            for s in lo..hi {
                let before = vox.len();
                mine.clear();
                let (c, r) = (centres[s], radii[s]);
                for i in 0..lattice[s] {
                    let u = fibonacci_point(i, lattice[s]);
                    let q = c + r * u;
                    if !bounds.contains(q) {
                        continue;
                    }
                    let inside_other = rows[s].iter().any(|&o| {
                        let (co, ro) = (centres[o as usize], radii[o as usize]);
                        (q - co).length_squared() < ro * ro
                    });
                    if inside_other {
                        continue;
                    }
                    let p = c + (r + 0.5 * grid.h) * u;
                    mine.push(nearest_pore(grid, map, p));
                }
                // Run-length by voxel: the areas only need how many points each voxel stands for.
                mine.sort_unstable();
                for &v in &mine {
                    if vox.len() > before && *vox.last().unwrap() == v {
                        *cnt.last_mut().unwrap() += 1;
                    } else {
                        vox.push(v);
                        cnt.push(1u32);
                    }
                }
                lens.push(vox.len() - before);
            }
            (lens, vox, cnt)
        })
        .collect();
    let mut starts = Vec::with_capacity(n + 1);
    starts.push(0);
    let total = chunks.iter().map(|c| c.1.len()).sum();
    let mut voxels = Vec::with_capacity(total);
    let mut counts = Vec::with_capacity(total);
    for (lens, vox, cnt) in chunks {
        for c in lens {
            starts.push(starts.last().unwrap() + c);
        }
        voxels.extend_from_slice(&vox);
        counts.extend_from_slice(&cnt);
    }
    Samples {
        starts,
        voxels,
        counts,
        lattice,
    }
}

/// Index of the pore voxel whose centre is nearest to `p` (ties: lowest index), or [`ALWAYS_WET`].
pub fn nearest_pore(grid: &Grid, map: &[u8], p: DVec3) -> u32 {
    let mut c = [0i64; 3];
    for a in 0..3 {
        let t = ((p[a] - grid.origin[a]) / grid.h).floor();
        c[a] = t.clamp(0.0, (grid.dims[a] - 1) as f64) as i64;
    }
    let idx = |v: [i64; 3]| grid.index(v[0] as usize, v[1] as usize, v[2] as usize);
    let first = idx(c);
    if map[first] != SOLID {
        return first as u32;
    }
    let mut best: Option<(f64, usize)> = None;
    for w in 1..=MAX_SEARCH {
        for di in -w..=w {
            for dj in -w..=w {
                for dk in -w..=w {
                    if di.abs().max(dj.abs()).max(dk.abs()) != w {
                        continue;
                    }
                    let v = [c[0] + di, c[1] + dj, c[2] + dk];
                    if (0..3).any(|a| v[a] < 0 || v[a] >= grid.dims[a] as i64) {
                        continue;
                    }
                    let l = idx(v);
                    if map[l] == SOLID {
                        continue;
                    }
                    let centre = DVec3::new(
                        grid.centre(0, v[0] as usize),
                        grid.centre(1, v[1] as usize),
                        grid.centre(2, v[2] as usize),
                    );
                    let d2 = (centre - p).length_squared();
                    if best.is_none_or(|(bd, bl)| d2 < bd || (d2 == bd && l < bl)) {
                        best = Some((d2, l));
                    }
                }
            }
        }
        // Every voxel outside this shell is at least (w + ½)·h from p along some axis.
        let bound = (w as f64 + 0.5) * grid.h;
        if let Some((d2, l)) = best
            && d2 <= bound * bound
        {
            return l as u32;
        }
    }
    best.map_or(ALWAYS_WET, |(_, l)| l as u32)
}
