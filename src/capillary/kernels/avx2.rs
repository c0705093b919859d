//! The AVX2 build of the lattice kernels: the cap pass and the point sums four points per vector; the
//! line points' cap choice and the tangent sums as the baseline's (compiled with AVX2 inside the build's
//! entry). Lane l of each vector is lane l (or l + 4) of the baseline's sums, so the results are bitwise
//! the baseline's.

use super::{
    Avx2, CAP_BITS, CapAxes, CapTest, INSIDE, LATTICE_RUN, LatticeKernels, LineList, MANY, MULTI,
    PREV, PointSums, Points, REACHED, REACHED_TO_SIGN, TangentSums, apply_one, scalar,
};
use crate::capillary::LineCap;
use crate::capillary::lattice::Span;
use glam::DVec3;
use std::arch::x86_64::*;

impl LatticeKernels for Avx2 {
    #[inline(always)]
    fn apply_cap(self, points: Points<'_>, spans: &[Span], c: &CapTest, k: u64) {
        // SAFETY: `self` proves that this CPU runs AVX2.
        unsafe { apply_cap(points, spans, c, k) }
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
        // SAFETY: `self` proves that this CPU runs AVX2.
        unsafe { sum_points(s, state, coords, run_sums, lines) }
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
        scalar::resolve_multi(lines, nl, choose);
    }

    #[inline(always)]
    fn tangent_sums(self, t: &mut TangentSums, lines: &LineList, nl: usize, axes: &CapAxes) {
        scalar::tangent_sums(t, lines, nl, axes);
    }
}

/// `LatticeKernels::apply_cap` with AVX2, four points at a time.
#[target_feature(enable = "avx2")]
fn apply_cap((state, xs, ys, zs): Points<'_>, spans: &[Span], c: &CapTest, k: u64) {
    let n = c.axis;
    let (nx, ny, nz) = (
        _mm256_set1_pd(n.x),
        _mm256_set1_pd(n.y),
        _mm256_set1_pd(n.z),
    );
    let (cin, cout) = (_mm256_set1_pd(c.cos_in), _mm256_set1_pd(c.cos_out));
    let inside_bit = _mm256_set1_epi64x(INSIDE as i64);
    let counts = _mm256_set1_epi64x((MULTI | MANY) as i64);
    let prev = _mm256_set1_epi64x(PREV as i64);
    let tag = _mm256_set1_epi64x((REACHED | k) as i64);
    for sp in spans {
        let state = &mut state[sp.clone()];
        let len = state.len();
        let (xs, ys, zs) = (
            &xs[sp.clone()][..len],
            &ys[sp.clone()][..len],
            &zs[sp.clone()][..len],
        );
        let quads = len / 4;
        for q in 0..quads {
            let o = 4 * q;
            // SAFETY: o + 4 ≤ len for every slice (all have length len).
            unsafe {
                let x = _mm256_loadu_pd(xs.as_ptr().add(o));
                let y = _mm256_loadu_pd(ys.as_ptr().add(o));
                let z = _mm256_loadu_pd(zs.as_ptr().add(o));
                let dot = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(x, nx), _mm256_mul_pd(y, ny)),
                    _mm256_mul_pd(z, nz),
                );
                let is_in = _mm256_castpd_si256(_mm256_cmp_pd::<_CMP_GT_OQ>(dot, cin));
                let reach = _mm256_castpd_si256(_mm256_cmp_pd::<_CMP_GE_OQ>(dot, cout));
                let p = state.as_mut_ptr().add(o) as *mut __m256i;
                let w = _mm256_loadu_si256(p);
                let new = _mm256_or_si256(
                    _mm256_or_si256(
                        _mm256_and_si256(_mm256_slli_epi64::<{ CAP_BITS as i32 }>(w), prev),
                        _mm256_and_si256(_mm256_slli_epi64::<1>(w), counts),
                    ),
                    _mm256_or_si256(_mm256_and_si256(_mm256_or_si256(w, is_in), inside_bit), tag),
                );
                _mm256_storeu_si256(p, _mm256_blendv_epi8(w, new, reach));
            }
        }
        for j in 4 * quads..len {
            let dot = xs[j] * n.x + ys[j] * n.y + zs[j] * n.z;
            state[j] = apply_one(state[j], dot, c, k);
        }
    }
}

/// The point sums in AVX2 registers: lanes 0–3 and 4–7 of each coordinate's sums (two accumulators, so
/// that the additions do not wait on each other), and the counts.
struct Accumulators {
    x: [__m256d; 2],
    y: [__m256d; 2],
    z: [__m256d; 2],
    inside: __m256i,
    reached: __m256i,
}

impl Accumulators {
    /// The sums of `s`, counts from zero.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn load(s: &PointSums) -> Self {
        let two = |a: &[f64; 8]| {
            // SAFETY: both loads read within the 8 entries of `a`.
            unsafe {
                [
                    _mm256_loadu_pd(a.as_ptr()),
                    _mm256_loadu_pd(a.as_ptr().add(4)),
                ]
            }
        };
        Self {
            x: two(&s.x),
            y: two(&s.y),
            z: two(&s.z),
            inside: _mm256_setzero_si256(),
            reached: _mm256_setzero_si256(),
        }
    }

    /// Writes the sums back to `s`; the counts, integers, need only add up, so they go to lane 0.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn store(self, s: &mut PointSums) {
        // SAFETY: each store writes 4 entries from 0 or 4 of an 8-entry array, or the 4 of `c`.
        unsafe {
            for h in 0..2 {
                _mm256_storeu_pd(s.x.as_mut_ptr().add(4 * h), self.x[h]);
                _mm256_storeu_pd(s.y.as_mut_ptr().add(4 * h), self.y[h]);
                _mm256_storeu_pd(s.z.as_mut_ptr().add(4 * h), self.z[h]);
            }
            let mut c = [0u64; 4];
            _mm256_storeu_si256(c.as_mut_ptr() as *mut __m256i, self.inside);
            s.inside[0] += c.iter().sum::<u64>();
            _mm256_storeu_si256(c.as_mut_ptr() as *mut __m256i, self.reached);
            s.reached[0] += c.iter().sum::<u64>();
        }
    }

    /// A run whose points are all inside: its precomputed sum `cs` to lane 0.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn add_inside_run(&mut self, cs: &[f64; 3]) {
        self.x[0] = _mm256_add_pd(self.x[0], _mm256_set_pd(0.0, 0.0, 0.0, cs[0]));
        self.y[0] = _mm256_add_pd(self.y[0], _mm256_set_pd(0.0, 0.0, 0.0, cs[1]));
        self.z[0] = _mm256_add_pd(self.z[0], _mm256_set_pd(0.0, 0.0, 0.0, cs[2]));
        let full = _mm256_set_epi64x(0, 0, 0, LATTICE_RUN as i64);
        self.inside = _mm256_add_epi64(self.inside, full);
        self.reached = _mm256_add_epi64(self.reached, full);
    }

    /// Four points with states `w` and coordinates `x`, `y`, `z` into accumulator `h`; returns the mask of
    /// the line points (reached, not inside).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn add_quad(&mut self, h: usize, w: __m256i, (x, y, z): (__m256d, __m256d, __m256d)) -> usize {
        let (zero, half, one) = (
            _mm256_setzero_pd(),
            _mm256_set1_pd(0.5),
            _mm256_set1_pd(1.0),
        );
        // Bit 63 (inside) is the sign bit; the reached bit becomes it after a shift.
        let r = _mm256_slli_epi64::<{ REACHED_TO_SIGN as i32 }>(w);
        let wt = _mm256_blendv_pd(
            _mm256_blendv_pd(zero, half, _mm256_castsi256_pd(r)),
            one,
            _mm256_castsi256_pd(w),
        );
        self.x[h] = _mm256_add_pd(self.x[h], _mm256_mul_pd(wt, x));
        self.y[h] = _mm256_add_pd(self.y[h], _mm256_mul_pd(wt, y));
        self.z[h] = _mm256_add_pd(self.z[h], _mm256_mul_pd(wt, z));
        self.inside = _mm256_add_epi64(self.inside, _mm256_srli_epi64::<63>(w));
        self.reached = _mm256_add_epi64(self.reached, _mm256_srli_epi64::<63>(r));
        // Line points: reached, not inside (sign of r and not of w).
        _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_andnot_si256(w, r))) as usize
    }
}

/// What a run of states holds.
enum Run {
    /// Every point dry: it adds nothing (x + 0·y leaves x's bits unchanged).
    Dry,
    /// Every point inside.
    Inside,
    /// Anything else.
    Mixed,
}

/// What the run of LATTICE_RUN states `run` holds.
#[target_feature(enable = "avx2")]
#[inline]
fn classify(run: &[u64; LATTICE_RUN]) -> Run {
    const { assert!(LATTICE_RUN == 16) };
    let c = run.as_ptr() as *const __m256i;
    // SAFETY: the four loads read the 16 states of `run`.
    let (w0, w1, w2, w3) = unsafe {
        (
            _mm256_loadu_si256(c),
            _mm256_loadu_si256(c.add(1)),
            _mm256_loadu_si256(c.add(2)),
            _mm256_loadu_si256(c.add(3)),
        )
    };
    let any = _mm256_or_si256(_mm256_or_si256(w0, w1), _mm256_or_si256(w2, w3));
    if _mm256_testz_si256(any, any) != 0 {
        return Run::Dry;
    }
    let all = _mm256_and_si256(_mm256_and_si256(w0, w1), _mm256_and_si256(w2, w3));
    if _mm256_movemask_pd(_mm256_castsi256_pd(all)) == 0xF {
        Run::Inside
    } else {
        Run::Mixed
    }
}

/// `LatticeKernels::sum_points` with AVX2: lane l of each vector is lane l of the baseline's sums.
#[target_feature(enable = "avx2")]
fn sum_points(
    s: &mut PointSums,
    state: &mut [u64],
    (xs, ys, zs): (&[f64], &[f64], &[f64]),
    run_sums: &[[f64; 3]],
    lines: &mut LineList,
) -> usize {
    let len = state.len() / LATTICE_RUN * LATTICE_RUN;
    let (xs, ys, zs) = (&xs[..len], &ys[..len], &zs[..len]);
    let (runs, _) = state[..len].as_chunks_mut::<LATTICE_RUN>();
    assert!(run_sums.len() >= runs.len());
    let mut acc = Accumulators::load(s);
    let mut nl = 0usize;
    for (ci, run) in runs.iter_mut().enumerate() {
        match classify(run) {
            Run::Dry => continue,
            Run::Inside => {
                // SAFETY: ci < runs.len() ≤ run_sums.len() (checked above).
                acc.add_inside_run(unsafe { run_sums.get_unchecked(ci) });
                *run = [0; LATTICE_RUN];
                continue;
            }
            Run::Mixed => {}
        }
        for q in 0..LATTICE_RUN / 4 {
            let o = ci * LATTICE_RUN + q * 4;
            let p = run[4 * q..].as_mut_ptr() as *mut __m256i;
            // SAFETY: points o .. o + 4 lie within the first `len` of every slice, and run[4q .. 4q + 4]
            // within the run.
            let (w, x, y, z) = unsafe {
                (
                    _mm256_loadu_si256(p),
                    _mm256_loadu_pd(xs.as_ptr().add(o)),
                    _mm256_loadu_pd(ys.as_ptr().add(o)),
                    _mm256_loadu_pd(zs.as_ptr().add(o)),
                )
            };
            let m = acc.add_quad(q % 2, w, (x, y, z));
            run[4 * q..4 * q + 4].fill(0);
            let mut ws = [0u64; 4];
            // SAFETY: the store writes the 4 entries of `ws`.
            unsafe { _mm256_storeu_si256(ws.as_mut_ptr() as *mut __m256i, w) };
            for (b, &wb) in ws.iter().enumerate() {
                lines.put(nl, xs[o + b], ys[o + b], zs[o + b], wb);
                nl += (m >> b) & 1;
            }
        }
    }
    acc.store(s);
    nl
}
