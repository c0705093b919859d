//! Uniform cell grid (linked-cell method) and the half pair list it produces (model.md §2.5). The result of a
//! search depends only on the input, never on the thread count: each row is built on its own and sorted.

use glam::DVec3;
use rayon::prelude::*;

/// Particles binned into cubic cells of side `cell`; a query visits the 27 cells around a point.
#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    origin: DVec3,
    inv_cell: f64,
    dims: [usize; 3],
    starts: Vec<u32>,
    items: Vec<u32>,
}

/// Most cells per particle before the grid coarsens (a particle far away must not allocate a huge grid).
const MAX_CELLS_PER_POINT: usize = 8;

impl CellGrid {
    /// Bin `points` into cells of side at least `cell` (coarsened if the extent would need too many).
    pub fn build(points: &[DVec3], cell: f64) -> Self {
        assert!(cell > 0.0 && cell.is_finite(), "cell size must be positive");
        if points.is_empty() {
            return Self {
                inv_cell: 1.0 / cell,
                dims: [1, 1, 1],
                starts: vec![0, 0],
                ..Default::default()
            };
        }
        let (mut lo, mut hi) = (points[0], points[0]);
        for p in points {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let extent = hi - lo;
        let max_cells = (MAX_CELLS_PER_POINT * points.len()).max(27);
        let mut cell = cell;
        // Counted in f64, so that an extent of 1e300 cell sizes coarsens instead of wrapping around usize;
        // for every extent below 2^53 cells the counts are the exact integers of the usize formula.
        let dims = loop {
            let d = [extent.x, extent.y, extent.z].map(|e| (e / cell).floor() + 1.0);
            if d[0] * d[1] * d[2] <= max_cells as f64 {
                break d.map(|v| v as usize);
            }
            if !cell.is_finite() || !extent.is_finite() {
                // Points spread beyond f64's range of differences: one cell holds them all.
                cell = f64::INFINITY;
                break [1, 1, 1];
            }
            cell *= 1.5;
        };
        let mut grid = Self {
            origin: lo,
            inv_cell: 1.0 / cell,
            dims,
            starts: Vec::new(),
            items: Vec::new(),
        };
        let ncell = dims[0] * dims[1] * dims[2];
        let cell_of: Vec<u32> = points
            .iter()
            .map(|p| grid.linear(grid.cell_of(*p)) as u32)
            .collect();
        let mut counts = vec![0u32; ncell + 1];
        for &c in &cell_of {
            counts[c as usize + 1] += 1;
        }
        for k in 0..ncell {
            counts[k + 1] += counts[k];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; points.len()];
        for (i, &c) in cell_of.iter().enumerate() {
            items[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        grid.starts = counts;
        grid.items = items;
        grid
    }

    /// Edge length of a cell (m).
    pub fn cell_size(&self) -> f64 {
        1.0 / self.inv_cell
    }

    /// Number of cells along x, y and z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    fn cell_of(&self, p: DVec3) -> [usize; 3] {
        let q = (p - self.origin) * self.inv_cell;
        let clamp = |v: f64, n: usize| (v.max(0.0) as usize).min(n - 1);
        [
            clamp(q.x, self.dims[0]),
            clamp(q.y, self.dims[1]),
            clamp(q.z, self.dims[2]),
        ]
    }

    fn linear(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// The items of the 27 cells around `p`, cell by cell, as one run of `items` per row of cells in x (the
    /// cells of a row are contiguous).
    fn runs_near(&self, p: DVec3) -> impl Iterator<Item = &[u32]> + '_ {
        let c = self.cell_of(p);
        let range = |k: usize, n: usize| k.saturating_sub(1)..=(k + 1).min(n - 1);
        let xs = range(c[0], self.dims[0]);
        let (x0, x1) = (*xs.start(), *xs.end());
        let ys = range(c[1], self.dims[1]);
        range(c[2], self.dims[2]).flat_map(move |z| {
            ys.clone().map(move |y| {
                let (a, b) = (self.linear([x0, y, z]), self.linear([x1, y, z]));
                &self.items[self.starts[a] as usize..self.starts[b + 1] as usize]
            })
        })
    }

    /// How many binned points the 27 cells around `p` hold (the calls of `for_each_near`).
    pub fn count_near(&self, p: DVec3) -> usize {
        self.runs_near(p).map(<[u32]>::len).sum()
    }

    /// Calls `f(j)` for every binned point in the 27 cells around `p`, cell by cell.
    pub fn for_each_near(&self, p: DVec3, mut f: impl FnMut(u32)) {
        for run in self.runs_near(p) {
            for &j in run {
                f(j);
            }
        }
    }
}

/// Half pair list in compressed rows: row `i` holds the partners `j > i`, ascending.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PairList {
    /// Row starts: the partners of i are `partners[starts[i]..starts[i + 1]]`; one more than the rows.
    pub starts: Vec<u32>,
    /// Partner indices of all rows, concatenated.
    pub partners: Vec<u32>,
}

impl PairList {
    /// Number of rows (particles).
    pub fn rows(&self) -> usize {
        self.starts.len().saturating_sub(1)
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.partners.len()
    }

    /// Whether there is no pair.
    pub fn is_empty(&self) -> bool {
        self.partners.is_empty()
    }

    /// The partners of `i`, ascending.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.partners[self.starts[i] as usize..self.starts[i + 1] as usize]
    }

    /// All pairs `(i, j)`, i < j, in row order.
    pub fn iter(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.rows()).flat_map(move |i| self.row(i).iter().map(move |&j| (i, j as usize)))
    }

    /// Build from rows computed independently (kept in order).
    pub fn from_rows(rows: Vec<Vec<u32>>) -> Self {
        let mut starts = Vec::with_capacity(rows.len() + 1);
        starts.push(0u32);
        let total: usize = rows.iter().map(Vec::len).sum();
        let mut partners = Vec::with_capacity(total);
        for r in rows {
            partners.extend_from_slice(&r);
            starts.push(partners.len() as u32);
        }
        Self { starts, partners }
    }
}

/// Rows per parallel task: fixed, so the work split never depends on the thread count.
const ROWS_PER_TASK: usize = 512;

/// All pairs i < j whose centre distance is below `R_i + R_j + extra` (surface gap below `extra`).
pub fn pairs_within(centres: &[DVec3], radii: &[f64], extra: f64) -> PairList {
    assert_eq!(centres.len(), radii.len());
    let n = centres.len();
    if n == 0 {
        return PairList {
            starts: vec![0],
            partners: Vec::new(),
        };
    }
    let r_max = radii.iter().cloned().fold(0.0, f64::max);
    let cell = (2.0 * r_max + extra).max(f64::MIN_POSITIVE * 1e10);
    let grid = CellGrid::build(centres, cell);
    let chunks: Vec<(Vec<u32>, Vec<u32>)> = (0..n.div_ceil(ROWS_PER_TASK))
        .into_par_iter()
        .map(|t| {
            let lo = t * ROWS_PER_TASK;
            let hi = (lo + ROWS_PER_TASK).min(n);
            let mut counts = Vec::with_capacity(hi - lo);
            let mut partners = Vec::new();
            for i in lo..hi {
                let start = partners.len();
                let (xi, ri) = (centres[i], radii[i]);
                // Every candidate is written and only a partner advances the end: the tests j > i (half
                // of the candidates, in no order) and of the distance have no branch to mispredict.
                partners.resize(start + grid.count_near(xi), 0);
                let mut end = start;
                grid.for_each_near(xi, |j| {
                    let cut = ri + radii[j as usize] + extra;
                    let near = (centres[j as usize] - xi).length_squared() < cut * cut;
                    partners[end] = j;
                    end += (near & (j as usize > i)) as usize;
                });
                partners.truncate(end);
                partners[start..].sort_unstable();
                counts.push((partners.len() - start) as u32);
            }
            (counts, partners)
        })
        .collect();
    let mut starts = Vec::with_capacity(n + 1);
    starts.push(0u32);
    let mut partners = Vec::with_capacity(chunks.iter().map(|c| c.1.len()).sum());
    for (counts, p) in chunks {
        for c in counts {
            starts.push(starts.last().unwrap() + c);
        }
        partners.extend_from_slice(&p);
    }
    PairList { starts, partners }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn brute(c: &[DVec3], r: &[f64], extra: f64) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        for i in 0..c.len() {
            for j in i + 1..c.len() {
                let cut = r[i] + r[j] + extra;
                if (c[j] - c[i]).length_squared() < cut * cut {
                    v.push((i, j));
                }
            }
        }
        v
    }

    #[test]
    fn matches_brute_force_for_small_and_large_cutoffs() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 700;
        let c: Vec<DVec3> = (0..n)
            .map(|_| DVec3::new(rng.random(), rng.random(), rng.random()) * 1e-4)
            .collect();
        let r: Vec<f64> = (0..n).map(|_| rng.random_range(2e-6..6e-6)).collect();
        for extra in [0.0, 1e-6, 3e-5] {
            let got: Vec<_> = pairs_within(&c, &r, extra).iter().collect();
            assert_eq!(got, brute(&c, &r, extra), "extra = {extra}");
        }
    }

    #[test]
    fn far_outlier_does_not_blow_up_the_grid() {
        let c = vec![DVec3::ZERO, DVec3::new(1e-5, 0.0, 0.0), DVec3::splat(1e3)];
        let r = vec![6e-6, 6e-6, 6e-6];
        let g = CellGrid::build(&c, 2e-5);
        assert!(g.dims().iter().product::<usize>() <= 27);
        assert_eq!(
            pairs_within(&c, &r, 0.0).iter().collect::<Vec<_>>(),
            vec![(0, 1)]
        );
    }
}
