//! The baseline build of the lattice kernels: one point at a time, in the lanes the vector builds use.

use super::{
    Baseline, CAP_MASK, CapAxes, CapTest, HALF, INSIDE, LANES, LATTICE_RUN, LatticeKernels,
    LineList, MULTI, ONE, PointSums, Points, REACHED, TangentSums, apply_one, sin_of,
};
use crate::capillary::LineCap;
use crate::capillary::lattice::Span;
use glam::DVec3;

impl LatticeKernels for Baseline {
    #[inline(always)]
    fn apply_cap(self, points: Points<'_>, spans: &[Span], c: &CapTest, k: u64) {
        apply_cap(points, spans, c, k);
    }

    #[inline(always)]
    fn sum_points(
        self,
        s: &mut PointSums,
        state: &mut [u64],
        coords: (&[f64], &[f64], &[f64]),
        run_sums: &[[f64; 3]],
        lines: &mut LineList,
    ) -> usize {
        sum_points(s, state, coords, run_sums, lines)
    }

    #[inline(always)]
    fn resolve_multi(
        self,
        lines: &mut LineList,
        nl: usize,
        _found: &mut [u32],
        _axes: &CapAxes,
        _rule: LineCap,
        choose: impl Fn(DVec3, u64) -> usize,
    ) {
        resolve_multi(lines, nl, choose);
    }

    #[inline(always)]
    fn tangent_sums(self, t: &mut TangentSums, lines: &LineList, nl: usize, axes: &CapAxes) {
        tangent_sums(t, lines, nl, axes);
    }
}

/// Apply cap `k` to the points of the runs `spans` (of the lattice's states and coordinates).
pub(super) fn apply_cap((state, xs, ys, zs): Points<'_>, spans: &[Span], c: &CapTest, k: u64) {
    let n = c.axis;
    for sp in spans {
        let state = &mut state[sp.clone()];
        let len = state.len();
        let (xs, ys, zs) = (
            &xs[sp.clone()][..len],
            &ys[sp.clone()][..len],
            &zs[sp.clone()][..len],
        );
        for j in 0..len {
            let dot = xs[j] * n.x + ys[j] * n.y + zs[j] * n.z;
            state[j] = apply_one(state[j], dot, c, k);
        }
    }
}

/// Adds one point to lane `l`; returns 1 for a line point (reached, not inside).
#[inline(always)]
fn sum_one(s: &mut PointSums, w: u64, x: f64, y: f64, z: f64, l: usize) -> u64 {
    let inside = w >> 63;
    let reached = (w >> REACHED.trailing_zeros()) & 1;
    let line = reached & (inside ^ 1);
    let wt = f64::from_bits((ONE & inside.wrapping_neg()) | (HALF & line.wrapping_neg()));
    s.x[l] += wt * x;
    s.y[l] += wt * y;
    s.z[l] += wt * z;
    s.inside[l] += inside;
    s.reached[l] += reached;
    line
}

/// `LatticeKernels::sum_points`, one point at a time (point o of a run in lane o mod LANES).
fn sum_points(
    s: &mut PointSums,
    state: &mut [u64],
    (xs, ys, zs): (&[f64], &[f64], &[f64]),
    run_sums: &[[f64; 3]],
    lines: &mut LineList,
) -> usize {
    let mut nl = 0;
    for (ci, ch) in state.chunks_exact_mut(LATTICE_RUN).enumerate() {
        if ch.iter().all(|&w| w == 0) {
            continue;
        }
        if ch.iter().all(|&w| w & INSIDE != 0) {
            let c = run_sums[ci];
            s.x[0] += c[0];
            s.y[0] += c[1];
            s.z[0] += c[2];
            s.inside[0] += LATTICE_RUN as u64;
            s.reached[0] += LATTICE_RUN as u64;
            ch.fill(0);
            continue;
        }
        let j0 = ci * LATTICE_RUN;
        for (o, w) in ch.iter_mut().enumerate() {
            let (x, y, z) = (xs[j0 + o], ys[j0 + o], zs[j0 + o]);
            let line = sum_one(s, *w, x, y, z, o % LANES);
            lines.put(nl, x, y, z, std::mem::take(w));
            nl += line as usize;
        }
    }
    nl
}

/// The point sums over a last, partial run (fewer than LATTICE_RUN points), all in lane 0, appending its
/// line points to `lines` after the first `nl`; returns the new count. Every build ends with it.
pub(crate) fn sum_tail(
    s: &mut PointSums,
    state: &mut [u64],
    (xs, ys, zs): (&[f64], &[f64], &[f64]),
    lines: &mut LineList,
    mut nl: usize,
) -> usize {
    for (o, w) in state.iter_mut().enumerate() {
        let line = sum_one(s, *w, xs[o], ys[o], zs[o], 0);
        lines.put(nl, xs[o], ys[o], zs[o], std::mem::take(w));
        nl += line as usize;
    }
    nl
}

/// The terms of one contact-line point u with the axis n of the cap it takes its tangent from
/// (model.md §3.6): τ = (n − (u·n)·u)/|u × n| and u × τ = (u × n)/|u × n|, each component as
/// `(τ, u × τ)`; zero where u lies on the axis.
#[inline(always)]
fn tangent_terms(u: [f64; 3], n: [f64; 3]) -> [(f64, f64); 3] {
    let [x, y, z] = u;
    let [nx, ny, nz] = n;
    let c = x * nx + y * ny + z * nz;
    let s = sin_of(c);
    let inv = if s > 0.0 { 1.0 / s } else { 0.0 };
    [
        ((nx - c * x) * inv, (y * nz - z * ny) * inv),
        ((ny - c * y) * inv, (z * nx - x * nz) * inv),
        ((nz - c * z) * inv, (x * ny - y * nx) * inv),
    ]
}

/// `LatticeKernels::resolve_multi`, one point at a time, every one by `choose`.
pub(super) fn resolve_multi(lines: &mut LineList, nl: usize, choose: impl Fn(DVec3, u64) -> usize) {
    for i in 0..nl {
        let w = lines.w[i];
        if w & MULTI != 0 {
            lines.w[i] = choose(DVec3::new(lines.x[i], lines.y[i], lines.z[i]), w) as u64;
        }
    }
}

/// `LatticeKernels::tangent_sums`, one point at a time (line point i in lane i mod LANES).
pub(super) fn tangent_sums(t: &mut TangentSums, lines: &LineList, nl: usize, axes: &CapAxes) {
    for i in 0..nl {
        let (x, y, z, w) = (lines.x[i], lines.y[i], lines.z[i], lines.w[i]);
        debug_assert!(w & MULTI == 0, "an unresolved line point");
        let k = (w & CAP_MASK) as usize;
        let terms = tangent_terms([x, y, z], [axes.x[k], axes.y[k], axes.z[k]]);
        for (d, (tau, ut)) in terms.into_iter().enumerate() {
            t.tau[d][i % LANES] += tau;
            t.u_tau[d][i % LANES] += ut;
        }
    }
}
