//! The tabulated Young–Laplace bridge of one (suction, θ, radius range) (model.md §3.9): for every neck radius
//! y₀ of a grid uniform in ln y₀ one profile is traced, and every sphere radius R of a grid uniform in ln R is
//! met on it, giving the centre distance X, the filling angle δ and the side volume at each node. A bridge is
//! then solved on the interpolant: cubic Hermite in ln y₀ (slopes by fifth-order differences; C¹, so Newton
//! steps on D and D′ are sound) times cubic Lagrange in ln R. Lengths in the unit ℓ = the smallest radius.

use super::bridge::{rupture, side_volume};
use super::profile::{Node, contact, passed, side, trace};
use rayon::prelude::*;

/// Spacing of the ln y₀ grid: the measured interpolation error of X is below 1e-10·ℓ (model.md §3.9).
const DU: f64 = 0.01;
/// Spacing of the ln R grid.
const DV: f64 = 0.02;
/// Nodes closer to the end of a column's domain (the neck at which the sphere stops meeting the profile,
/// where X has a square-root fold) than this fraction of it are left out of the interpolant.
const FOLD_MARGIN: f64 = 0.85;
/// Widening of the radius range on both sides (relative).
const R_PAD: f64 = 1e-3;

/// Value and ln y₀-slope of X, δ and the side volume at one node; NaN where the sphere misses the profile.
type NodeData = [f64; 6];

/// The table of one (suction, θ, radius range).
#[derive(Debug, Clone)]
pub(super) struct Table {
    u0: f64,
    ny: usize,
    v0: f64,
    nr: usize,
    /// Per radius column, the last node index in the interpolant.
    imax: Vec<usize>,
    /// Column-major: node (i, j) at j·ny + i.
    data: Vec<NodeData>,
    /// The peak u* = ln y₀* of D for the pair of node radii (j_a, j_b) at j_a·nr + j_b (NaN where the table
    /// does not hold it): the start of each lookup's Newton search for the peak.
    peak: Vec<f64>,
}

/// The four radius columns and Lagrange weights of one radius, and the last row all four hold.
#[derive(Debug, Clone, Copy)]
pub(super) struct Column {
    j0: usize,
    w: [f64; 4],
    imax: usize,
    /// Position in the radius grid (fractional column index).
    p: f64,
}

/// Value, first and second ln y₀-derivatives of the interpolated quantity `q` (0: X, 1: δ, 2: volume).
#[inline]
fn hermite(d0: &NodeData, d1: &NodeData, q: usize, t: f64) -> (f64, f64, f64) {
    let (f0, g0, f1, g1) = (d0[2 * q], d0[2 * q + 1] * DU, d1[2 * q], d1[2 * q + 1] * DU);
    let t2 = t * t;
    let t3 = t2 * t;
    let v = (2.0 * t3 - 3.0 * t2 + 1.0) * f0
        + (t3 - 2.0 * t2 + t) * g0
        + (3.0 * t2 - 2.0 * t3) * f1
        + (t3 - t2) * g1;
    let dv = (6.0 * t2 - 6.0 * t) * (f0 - f1)
        + (3.0 * t2 - 4.0 * t + 1.0) * g0
        + (3.0 * t2 - 2.0 * t) * g1;
    let ddv = (12.0 * t - 6.0) * (f0 - f1) + (6.0 * t - 4.0) * g0 + (6.0 * t - 2.0) * g1;
    (v, dv / DU, ddv / (DU * DU))
}

/// Fifth-order slope of a uniformly sampled column at node `i`, from the five nodes nearest it in [0, n).
fn slope(f: &[f64], i: usize, h: f64) -> f64 {
    let n = f.len();
    let start = i.saturating_sub(2).min(n - 5);
    let p: [f64; 5] = std::array::from_fn(|m| f[start + m]);
    let c: [f64; 5] = match i - start {
        0 => [-25.0, 48.0, -36.0, 16.0, -3.0],
        1 => [-3.0, -10.0, 18.0, -6.0, 1.0],
        2 => [1.0, -8.0, 0.0, 8.0, -1.0],
        3 => [-1.0, 6.0, -18.0, 10.0, 3.0],
        _ => [3.0, -16.0, 36.0, -48.0, 25.0],
    };
    c.iter().zip(p.iter()).map(|(c, p)| c * p).sum::<f64>() / (12.0 * h)
}

impl Table {
    /// Build the table for reduced suction `k`, contact angle `theta`, radii in [1, `r_ratio`] (unit ℓ). The
    /// rows are traced in parallel and each is a pure function of its index: bitwise the same for any
    /// thread count.
    pub fn build(k: f64, theta: f64, r_ratio: f64) -> Self {
        let (r_lo, r_hi) = (1.0 / (1.0 + R_PAD), r_ratio * (1.0 + R_PAD));
        let mut nodes = Vec::new();
        // The smallest rupture neck of the extreme pairs, with a margin: every pair's peak lies inside.
        let y_lo = [(r_lo, r_lo), (r_lo, r_hi), (r_hi, r_hi)]
            .iter()
            .map(|&(a, b)| rupture(a, b, k, theta, &mut nodes).0)
            .fold(f64::INFINITY, f64::min)
            * 0.6;
        let u0 = y_lo.ln();
        let ny = ((r_hi.ln() - u0) / DU).ceil() as usize + 1;
        let v0 = r_lo.ln();
        let nr = (((r_hi.ln() - v0) / DV).ceil() as usize + 1).max(4);
        let radii: Vec<f64> = (0..nr).map(|j| (v0 + j as f64 * DV).exp()).collect();
        let r_top = radii[nr - 1];
        let rows: Vec<Vec<[f64; 3]>> = (0..ny)
            .into_par_iter()
            .with_min_len(4)
            .map_init(Vec::new, |nodes: &mut Vec<Node>, i| {
                let y0 = (u0 + i as f64 * DU).exp();
                let s_top = side(y0, r_top, theta);
                let ok = trace(
                    y0,
                    k,
                    |s| s[2] >= theta && (s_top <= 0.0 || passed(s, k, r_top, theta, s_top)),
                    nodes,
                );
                radii
                    .iter()
                    .map(
                        |&r| match ok.then(|| contact(nodes, k, r, theta)).flatten() {
                            Some(c) => [c.centre, c.delta, side_volume(&c, r)],
                            None => [f64::NAN; 3],
                        },
                    )
                    .collect()
            })
            .collect();
        let mut imax = vec![0usize; nr];
        let mut data = vec![[f64::NAN; 6]; nr * ny];
        for j in 0..nr {
            let last = (0..ny).take_while(|&i| rows[i][j][0].is_finite()).count();
            let y_end = (u0 + last as f64 * DU).exp();
            let keep = (0..last)
                .take_while(|&i| (u0 + i as f64 * DU).exp() <= FOLD_MARGIN * y_end)
                .count();
            imax[j] = keep.saturating_sub(1);
            if keep < 5 {
                imax[j] = 0;
                continue;
            }
            for q in 0..3 {
                let col: Vec<f64> = (0..keep).map(|i| rows[i][j][q]).collect();
                for i in 0..keep {
                    data[j * ny + i][2 * q] = col[i];
                    data[j * ny + i][2 * q + 1] = slope(&col, i, DU);
                }
            }
        }
        let mut table = Self {
            u0,
            ny,
            v0,
            nr,
            imax,
            data,
            peak: Vec::new(),
        };
        table.peak = (0..nr * nr)
            .into_par_iter()
            .with_min_len(16)
            .map(|m| {
                let (ja, jb) = (m / nr, m % nr);
                let at = |j: usize| table.column(radii[j].clamp(r_lo, r_hi * (1.0 - 1e-12)));
                match (at(ja), at(jb)) {
                    (Some(ca), Some(cb)) => table.peak_of(&ca, &cb, None).unwrap_or(f64::NAN),
                    _ => f64::NAN,
                }
            })
            .collect();
        table
    }

    /// The D of a pair of columns and its first two ln y₀-derivatives at u, D = X_A + X_B − a − b.
    #[inline]
    fn gap_at(&self, ca: &Column, cb: &Column, ab: f64, u: f64) -> (f64, f64, f64) {
        let (xa, da, dda) = self.eval(ca, 0, u);
        let (xb, db, ddb) = self.eval(cb, 0, u);
        (xa + xb - ab, da + db, dda + ddb)
    }

    /// The u of the peak of D for a pair of columns, from `guess` if given; `None` when the peak lies outside
    /// the rows both hold.
    fn peak_of(&self, ca: &Column, cb: &Column, guess: Option<f64>) -> Option<f64> {
        let (lo, hi) = self.u_range(ca, cb);
        let slope = |u: f64| {
            let (_, d1, d2) = self.gap_at(ca, cb, 0.0, u);
            (d1, d2)
        };
        if !(slope(lo).0 > 0.0 && slope(hi).0 < 0.0) {
            return None;
        }
        // The peak's value is insensitive to its place (quadratic), so 1e-9 in u is ample.
        Some(newton_bracketed(slope, lo, hi, guess, 1e-9))
    }

    /// The tabulated peak for radii at column positions (pa, pb), bilinear between node pairs.
    fn peak_guess(&self, pa: f64, pb: f64) -> Option<f64> {
        let n = self.nr;
        let (ia, ib) = (
            (pa.floor() as usize).min(n - 2),
            (pb.floor() as usize).min(n - 2),
        );
        let (ta, tb) = (pa - ia as f64, pb - ib as f64);
        let p = |a: usize, b: usize| self.peak[a * n + b];
        let g = (1.0 - ta) * ((1.0 - tb) * p(ia, ib) + tb * p(ia, ib + 1))
            + ta * ((1.0 - tb) * p(ia + 1, ib) + tb * p(ia + 1, ib + 1));
        g.is_finite().then_some(g)
    }

    /// The columns of radius `r` (unit ℓ), or `None` outside the table.
    pub fn column(&self, r: f64) -> Option<Column> {
        let p = (r.ln() - self.v0) / DV;
        if !(p >= 0.0 && p <= (self.nr - 1) as f64) {
            return None;
        }
        let j = (p.floor() as usize).clamp(1, self.nr - 3);
        let t = p - j as f64;
        let w = [
            -t * (t - 1.0) * (t - 2.0) / 6.0,
            (t + 1.0) * (t - 1.0) * (t - 2.0) / 2.0,
            -(t + 1.0) * t * (t - 2.0) / 2.0,
            (t + 1.0) * t * (t - 1.0) / 6.0,
        ];
        let j0 = j - 1;
        let imax = (j0..j0 + 4).map(|c| self.imax[c]).min().unwrap_or(0);
        (imax >= 4).then_some(Column { j0, w, imax, p })
    }

    /// Quantity `q` of a column and its first two ln y₀-derivatives at u = ln y₀ (inside the column's rows).
    #[inline]
    fn eval(&self, c: &Column, q: usize, u: f64) -> (f64, f64, f64) {
        let p = (u - self.u0) / DU;
        let i = (p.floor().max(0.0) as usize).min(c.imax - 1);
        let t = p - i as f64;
        let mut out = (0.0, 0.0, 0.0);
        for (m, w) in c.w.iter().enumerate() {
            let base = (c.j0 + m) * self.ny + i;
            let (v, d1, d2) = hermite(&self.data[base], &self.data[base + 1], q, t);
            out.0 += w * v;
            out.1 += w * d1;
            out.2 += w * d2;
        }
        out
    }

    /// The range of u = ln y₀ both columns hold.
    fn u_range(&self, ca: &Column, cb: &Column) -> (f64, f64) {
        (self.u0, self.u0 + ca.imax.min(cb.imax) as f64 * DU)
    }

    /// The stable bridge of spheres `a`, `b` (unit ℓ) at gap `gap` on the interpolant.
    pub fn solve(&self, a: f64, b: f64, gap: f64) -> Lookup {
        let (Some(ca), Some(cb)) = (self.column(a), self.column(b)) else {
            return Lookup::Outside;
        };
        let ab = a + b;
        let (_, hi) = self.u_range(&ca, &cb);
        let guess = self.peak_guess(ca.p, cb.p);
        let Some(u_star) = self.peak_of(&ca, &cb, guess) else {
            return Lookup::Outside;
        };
        let (d_max, _, d2) = self.gap_at(&ca, &cb, ab, u_star);
        if gap > d_max {
            return Lookup::Ruptured;
        }
        if self.gap_at(&ca, &cb, ab, hi).0 > gap {
            return Lookup::Outside;
        }
        // Start from the parabola through the peak, D ≈ D* + D''·(u − u*)²/2, exact near rupture.
        let start = u_star + (2.0 * (d_max - gap) / -d2).sqrt();
        let u = newton_bracketed(
            |u| {
                let (d, d1, _) = self.gap_at(&ca, &cb, ab, u);
                (d - gap, d1)
            },
            u_star,
            hi,
            start.is_finite().then_some(start),
            1e-13,
        );
        let delta = (self.eval(&ca, 1, u).0, self.eval(&cb, 1, u).0);
        let (va, vb) = (self.eval(&ca, 2, u).0, self.eval(&cb, 2, u).0);
        let (xa, xb) = (self.eval(&ca, 0, u).0, self.eval(&cb, 0, u).0);
        let lens = super::bridge::lens_volume(a, b, xa + xb);
        Lookup::Found(super::bridge::Solved {
            neck: u.exp(),
            delta,
            volume: va + vb + lens,
        })
    }
}

/// What the table says of one bridge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Lookup {
    /// The stable bridge.
    Found(super::bridge::Solved),
    /// Gap above the rupture gap.
    Ruptured,
    /// The bridge lies outside the table's domain: solve it directly.
    Outside,
}

/// The root of `f` (value, slope) on [lo, hi], where f > 0 at lo and f < 0 at hi, by Newton steps from
/// `start` (the midpoint if none) kept inside the bracket (bisection when a step leaves it), until a step is
/// below `tol` in u.
fn newton_bracketed(
    f: impl Fn(f64) -> (f64, f64),
    mut lo: f64,
    mut hi: f64,
    start: Option<f64>,
    tol: f64,
) -> f64 {
    let mut x = start
        .filter(|s| *s > lo && *s < hi)
        .unwrap_or(0.5 * (lo + hi));
    for _ in 0..100 {
        let (v, d) = f(x);
        if v == 0.0 {
            return x;
        }
        if v > 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let mut next = x - v / d;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - x).abs() <= tol || hi - lo <= tol {
            return next;
        }
        x = next;
    }
    x
}
