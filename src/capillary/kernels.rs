//! The hot loops of lattice integration (the cap pass, the point sums, the line points' cap choice and the
//! tangent sums), for the baseline CPU and with AVX2 or AVX-512F intrinsics. Every build does the same IEEE
//! operations in the same lanes and order (no fused multiply–add), so they give bitwise the same results and
//! the choice never shows in the output.

use super::LineCap;
use super::integrate::{MIN_SIN, SIN_GAP};
use super::lattice::Span;
use glam::DVec3;

// Per-point state while the caps of one particle are applied (64 bits, the lane width of the f64
// comparisons): bit 63 inside some cap; bits 60, 61, 62 reached by at least one, two, three caps (a count
// in unary, so that one shift counts a cap); bits 30–59 the previous cap that reached it, bits 0–29 the last
// one. Applying a cap is then two shifts and a few masks:
// new = (w << 30 & PREV) | (w << 1 & (MULTI | MANY)) | (w & INSIDE) | [inside]·INSIDE | REACHED | k.
pub(crate) const INSIDE: u64 = 1 << 63;
pub(crate) const MANY: u64 = 1 << 62;
pub(crate) const MULTI: u64 = 1 << 61;
pub(crate) const REACHED: u64 = 1 << 60;
pub(crate) const CAP_BITS: u32 = 30;
pub(crate) const CAP_MASK: u64 = (1 << CAP_BITS) - 1;
const PREV: u64 = CAP_MASK << CAP_BITS;
/// Shift that moves the reached bit to the sign bit.
const REACHED_TO_SIGN: u32 = 3;

/// Lanes of the point sums and the tangent sums: point o of a chunk (line point i) goes to lane o mod 8
/// (i mod 8), one AVX-512 vector or two AVX2 vectors (whose two accumulators per coordinate keep the
/// additions from waiting on each other).
pub(crate) const LANES: usize = 8;
/// Entries of the caps' tables (`CapAxes`) that a vector lookup reaches: two AVX-512 registers.
pub(crate) const TABLE: usize = 16;
/// Room past the last entry that a compressed store of 32-bit indices needs (one AVX-512 vector of them).
pub(crate) const INDEX_ROOM: usize = 16;
/// Points per chunk of the summation pass (a multiple of LANES).
pub(crate) const CHUNK: usize = 16;
const ONE: u64 = 0x3FF0_0000_0000_0000; // 1.0f64
const HALF: u64 = 0x3FE0_0000_0000_0000; // 0.5f64

/// Classification thresholds of one cap in cosines (model.md §3.5): inside ⇔ u·n > `cos_in`, within reach
/// (inside or on the line) ⇔ u·n ≥ `cos_out`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CapTest {
    pub axis: DVec3,
    pub theta: f64,
    pub sin_theta: f64,
    pub cos_theta: f64,
    pub cos_in: f64,
    pub cos_out: f64,
}

/// Lane sums of the weighted point sum Σ w·u (w = 1 inside, ½ on the line, model.md §3.6) and the counts.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PointSums {
    pub x: [f64; LANES],
    pub y: [f64; LANES],
    pub z: [f64; LANES],
    pub inside: [u64; LANES],
    pub reached: [u64; LANES],
}

/// The contact-line points that the point sums find, in ascending lattice order: their coordinates and
/// states. Each list has room for every lattice point and one vector more (compressed stores write a whole
/// vector).
#[derive(Debug, Clone)]
pub(crate) struct LineList {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
    pub w: Vec<u64>,
}

impl LineList {
    pub fn new(points: usize) -> Self {
        let n = points + LANES;
        Self {
            x: vec![0.0; n],
            y: vec![0.0; n],
            z: vec![0.0; n],
            w: vec![0; n],
        }
    }

    /// Writes point `nl` unconditionally (kept only if the caller then counts it: no branch to mispredict).
    #[inline(always)]
    fn put(&mut self, nl: usize, x: f64, y: f64, z: f64, w: u64) {
        self.x[nl] = x;
        self.y[nl] = y;
        self.z[nl] = z;
        self.w[nl] = w;
    }
}

/// Lane sums of the tangent pass (model.md §3.6): Σ τ and Σ u × τ over the contact-line points, line point i in
/// lane i mod LANES.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct TangentSums {
    pub tau: [[f64; LANES]; 3],
    pub u_tau: [[f64; LANES]; 3],
}

/// The caps' axes by coordinate, and cos θ and sin θ, padded with zeros to at least TABLE entries (for
/// vector table lookups).
#[derive(Debug, Clone, Default)]
pub(crate) struct CapAxes {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
    pub cos_theta: Vec<f64>,
    pub sin_theta: Vec<f64>,
}

impl CapAxes {
    pub fn fill(&mut self, caps: &[CapTest]) {
        let n = caps.len().max(TABLE);
        let fill = |v: &mut Vec<f64>, f: fn(&CapTest) -> f64| {
            v.clear();
            v.extend(caps.iter().map(f));
            v.resize(n, 0.0);
        };
        fill(&mut self.x, |c| c.axis.x);
        fill(&mut self.y, |c| c.axis.y);
        fill(&mut self.z, |c| c.axis.z);
        fill(&mut self.cos_theta, |c| c.cos_theta);
        fill(&mut self.sin_theta, |c| c.sin_theta);
    }
}

/// The state after cap `k` with u·n = `dot` has been applied to state `w`.
#[inline(always)]
fn apply_one(w: u64, dot: f64, c: &CapTest, k: u64) -> u64 {
    let new = ((w << CAP_BITS) & PREV)
        | ((w << 1) & (MULTI | MANY))
        | (w & INSIDE)
        | (((dot > c.cos_in) as u64) << 63)
        | REACHED
        | k;
    if dot >= c.cos_out { new } else { w }
}

/// Apply cap `k` to the points of the runs `spans` (of the lattice's states and coordinates).
pub(crate) fn apply_cap(
    (state, xs, ys, zs): (&mut [u64], &[f64], &[f64], &[f64]),
    spans: &[Span],
    c: &CapTest,
    k: u64,
) {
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

/// The point sums over `state` (its length a multiple of CHUNK), clearing every state and listing the line
/// points, ascending, in `lines`; returns how many.
/// A chunk whose points are all inside adds its precomputed point sum `chunk_sums[ci]` to lane 0 (both
/// builds do the same, so they stay bitwise equal).
pub(crate) fn sum_points(
    s: &mut PointSums,
    state: &mut [u64],
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    chunk_sums: &[[f64; 3]],
    lines: &mut LineList,
) -> usize {
    let mut nl = 0;
    for (ci, ch) in state.chunks_exact_mut(CHUNK).enumerate() {
        if ch.iter().all(|&w| w == 0) {
            continue;
        }
        if ch.iter().all(|&w| w & INSIDE != 0) {
            let c = chunk_sums[ci];
            s.x[0] += c[0];
            s.y[0] += c[1];
            s.z[0] += c[2];
            s.inside[0] += CHUNK as u64;
            s.reached[0] += CHUNK as u64;
            ch.fill(0);
            continue;
        }
        let j0 = ci * CHUNK;
        for (o, w) in ch.iter_mut().enumerate() {
            let (x, y, z) = (xs[j0 + o], ys[j0 + o], zs[j0 + o]);
            let line = sum_one(s, *w, x, y, z, o % LANES);
            lines.put(nl, x, y, z, std::mem::take(w));
            nl += line as usize;
        }
    }
    nl
}

/// The same sums over a last, partial chunk (fewer than CHUNK points), all in lane 0, appending its line
/// points to `lines` after the first `nl`; returns the new count.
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

/// sin α from c = cos α (α ∈ [0, π]).
#[inline(always)]
pub(crate) fn sin_of(c: f64) -> f64 {
    ((1.0 - c) * (1.0 + c)).sqrt()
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

/// Decides the cap of each of the first `nl` line points that several caps reach: its state becomes the
/// index `choose(u, state)` returns (model.md §3.5), so that every state's last-cap bits name the cap.
pub(crate) fn resolve_multi(lines: &mut LineList, nl: usize, choose: impl Fn(DVec3, u64) -> usize) {
    for i in 0..nl {
        let w = lines.w[i];
        if w & MULTI != 0 {
            lines.w[i] = choose(DVec3::new(lines.x[i], lines.y[i], lines.z[i]), w) as u64;
        }
    }
}

/// The tangent sums over the first `nl` line points, each with the cap its last-cap bits name (after
/// `resolve_multi`).
pub(crate) fn tangent_sums(t: &mut TangentSums, lines: &LineList, nl: usize, axes: &CapAxes) {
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

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2 {
    use super::*;
    use std::arch::x86_64::*;

    /// `apply_cap` with AVX2, four points at a time.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(crate) unsafe fn apply_cap(
        (state, xs, ys, zs): (&mut [u64], &[f64], &[f64], &[f64]),
        spans: &[Span],
        c: &CapTest,
        k: u64,
    ) {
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
                        _mm256_or_si256(
                            _mm256_and_si256(_mm256_or_si256(w, is_in), inside_bit),
                            tag,
                        ),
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

    /// `sum_points` with AVX2: lane l of each vector is lane l of the scalar sums.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[target_feature(enable = "avx2")]
    pub(crate) unsafe fn sum_points(
        s: &mut PointSums,
        state: &mut [u64],
        xs: &[f64],
        ys: &[f64],
        zs: &[f64],
        chunk_sums: &[[f64; 3]],
        lines: &mut LineList,
    ) -> usize {
        let len = state.len() / CHUNK * CHUNK;
        let (xs, ys, zs) = (&xs[..len], &ys[..len], &zs[..len]);
        assert!(chunk_sums.len() >= len / CHUNK);
        let mut nl = 0usize;
        // SAFETY: every load and store below stays within the first `len` elements of each slice.
        unsafe {
            // Lanes 0–3 and 4–7 of each sum.
            let mut ax = [
                _mm256_loadu_pd(s.x.as_ptr()),
                _mm256_loadu_pd(s.x.as_ptr().add(4)),
            ];
            let mut ay = [
                _mm256_loadu_pd(s.y.as_ptr()),
                _mm256_loadu_pd(s.y.as_ptr().add(4)),
            ];
            let mut az = [
                _mm256_loadu_pd(s.z.as_ptr()),
                _mm256_loadu_pd(s.z.as_ptr().add(4)),
            ];
            let mut n_in = _mm256_setzero_si256();
            let mut n_re = _mm256_setzero_si256();
            let (zero, half, one) = (
                _mm256_setzero_pd(),
                _mm256_set1_pd(0.5),
                _mm256_set1_pd(1.0),
            );
            for ci in 0..len / CHUNK {
                // A chunk of dry points adds nothing (x + 0·y leaves x's bits unchanged): skip it. A chunk
                // of inside points adds its precomputed sum to lane 0.
                let c = state.as_mut_ptr().add(ci * CHUNK) as *mut __m256i;
                let (w0, w1) = (_mm256_loadu_si256(c), _mm256_loadu_si256(c.add(1)));
                let (w2, w3) = (_mm256_loadu_si256(c.add(2)), _mm256_loadu_si256(c.add(3)));
                let any = _mm256_or_si256(_mm256_or_si256(w0, w1), _mm256_or_si256(w2, w3));
                if _mm256_testz_si256(any, any) != 0 {
                    continue;
                }
                let all = _mm256_and_si256(_mm256_and_si256(w0, w1), _mm256_and_si256(w2, w3));
                if _mm256_movemask_pd(_mm256_castsi256_pd(all)) == 0xF {
                    let cs = chunk_sums.get_unchecked(ci);
                    ax[0] = _mm256_add_pd(ax[0], _mm256_set_pd(0.0, 0.0, 0.0, cs[0]));
                    ay[0] = _mm256_add_pd(ay[0], _mm256_set_pd(0.0, 0.0, 0.0, cs[1]));
                    az[0] = _mm256_add_pd(az[0], _mm256_set_pd(0.0, 0.0, 0.0, cs[2]));
                    let full = _mm256_set_epi64x(0, 0, 0, CHUNK as i64);
                    n_in = _mm256_add_epi64(n_in, full);
                    n_re = _mm256_add_epi64(n_re, full);
                    let z = _mm256_setzero_si256();
                    for q in 0..4 {
                        _mm256_storeu_si256(c.add(q), z);
                    }
                    continue;
                }
                for q in 0..CHUNK / 4 {
                    let o = ci * CHUNK + q * 4;
                    let h = q % 2;
                    let p = state.as_mut_ptr().add(o) as *mut __m256i;
                    let w = _mm256_loadu_si256(p);
                    // Bit 63 (inside) is the sign bit; the reached bit becomes it after a shift.
                    let r = _mm256_slli_epi64::<{ REACHED_TO_SIGN as i32 }>(w);
                    let wt = _mm256_blendv_pd(
                        _mm256_blendv_pd(zero, half, _mm256_castsi256_pd(r)),
                        one,
                        _mm256_castsi256_pd(w),
                    );
                    let (x, y, z) = (
                        _mm256_loadu_pd(xs.as_ptr().add(o)),
                        _mm256_loadu_pd(ys.as_ptr().add(o)),
                        _mm256_loadu_pd(zs.as_ptr().add(o)),
                    );
                    ax[h] = _mm256_add_pd(ax[h], _mm256_mul_pd(wt, x));
                    ay[h] = _mm256_add_pd(ay[h], _mm256_mul_pd(wt, y));
                    az[h] = _mm256_add_pd(az[h], _mm256_mul_pd(wt, z));
                    n_in = _mm256_add_epi64(n_in, _mm256_srli_epi64::<63>(w));
                    n_re = _mm256_add_epi64(n_re, _mm256_srli_epi64::<63>(r));
                    // Line points: reached, not inside (sign of r and not of w).
                    let line = _mm256_castsi256_pd(_mm256_andnot_si256(w, r));
                    _mm256_storeu_si256(p, _mm256_setzero_si256());
                    let m = _mm256_movemask_pd(line) as usize;
                    let mut ws = [0u64; 4];
                    _mm256_storeu_si256(ws.as_mut_ptr() as *mut __m256i, w);
                    for (b, &wb) in ws.iter().enumerate() {
                        lines.put(nl, xs[o + b], ys[o + b], zs[o + b], wb);
                        nl += (m >> b) & 1;
                    }
                }
            }
            for h in 0..2 {
                _mm256_storeu_pd(s.x.as_mut_ptr().add(4 * h), ax[h]);
                _mm256_storeu_pd(s.y.as_mut_ptr().add(4 * h), ay[h]);
                _mm256_storeu_pd(s.z.as_mut_ptr().add(4 * h), az[h]);
            }
            // The counts are integers: their lanes only need to add up.
            let mut c = [0u64; 4];
            _mm256_storeu_si256(c.as_mut_ptr() as *mut __m256i, n_in);
            s.inside[0] += c.iter().sum::<u64>();
            _mm256_storeu_si256(c.as_mut_ptr() as *mut __m256i, n_re);
            s.reached[0] += c.iter().sum::<u64>();
        }
        nl
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512 {
    use super::*;
    use std::arch::x86_64::*;

    /// The lanes o .. min(o + 8, n) of a vector starting at item o of n.
    #[inline(always)]
    fn live(n: usize, o: usize) -> __mmask8 {
        (((1u32 << (n - o).min(8)) - 1) & 0xFF) as u8
    }

    /// One of the caps' tables (`CapAxes`), looked up eight cap indices at a time: a permute of two
    /// registers when every cap is among the first TABLE entries, else a gather.
    #[derive(Clone, Copy)]
    struct CapTable<'a> {
        lo: __m512d,
        hi: __m512d,
        all: &'a [f64],
    }

    impl<'a> CapTable<'a> {
        #[target_feature(enable = "avx512f")]
        fn new(all: &'a [f64]) -> Self {
            assert!(all.len() >= TABLE, "cap table shorter than {TABLE}");
            // SAFETY: both loads read within the first TABLE = 16 entries (checked above).
            unsafe {
                Self {
                    lo: _mm512_loadu_pd(all.as_ptr()),
                    hi: _mm512_loadu_pd(all.as_ptr().add(8)),
                    all,
                }
            }
        }

        /// The entries at indices `k`.
        ///
        /// # Safety
        /// Every index must be below the table's length (a cap index always is).
        #[target_feature(enable = "avx512f")]
        unsafe fn get(&self, k: __m512i) -> __m512d {
            if self.all.len() <= TABLE {
                _mm512_permutex2var_pd(self.lo, k, self.hi)
            } else {
                // SAFETY: the caller keeps every index below the table's length.
                unsafe { _mm512_i64gather_pd::<8>(k, self.all.as_ptr()) }
            }
        }
    }

    /// `apply_cap` with AVX-512, eight points at a time; a point is written only where the cap reaches it.
    /// Every lane does the IEEE operations of `apply_one`, so the result is the same.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub(crate) unsafe fn apply_cap(
        (state, xs, ys, zs): (&mut [u64], &[f64], &[f64], &[f64]),
        spans: &[Span],
        c: &CapTest,
        k: u64,
    ) {
        let n = c.axis;
        let (nx, ny, nz) = (
            _mm512_set1_pd(n.x),
            _mm512_set1_pd(n.y),
            _mm512_set1_pd(n.z),
        );
        let (cin, cout) = (_mm512_set1_pd(c.cos_in), _mm512_set1_pd(c.cos_out));
        let inside_bit = _mm512_set1_epi64(INSIDE as i64);
        let counts = _mm512_set1_epi64((MULTI | MANY) as i64);
        let prev = _mm512_set1_epi64(PREV as i64);
        let tag = _mm512_set1_epi64((REACHED | k) as i64);
        for sp in spans {
            let state = &mut state[sp.clone()];
            let len = state.len();
            let (xs, ys, zs) = (
                &xs[sp.clone()][..len],
                &ys[sp.clone()][..len],
                &zs[sp.clone()][..len],
            );
            // Whole vectors, then one masked to the points left (a masked-off lane is neither read nor written).
            let mut step = |o: usize, m: __mmask8| {
                // SAFETY: the lanes of `m` are points o .. o + 8 or fewer, < len for every slice (all have length
                // len); the target features are those of the enclosing function.
                unsafe {
                    let x = _mm512_maskz_loadu_pd(m, xs.as_ptr().add(o));
                    let y = _mm512_maskz_loadu_pd(m, ys.as_ptr().add(o));
                    let z = _mm512_maskz_loadu_pd(m, zs.as_ptr().add(o));
                    let dot = _mm512_add_pd(
                        _mm512_add_pd(_mm512_mul_pd(x, nx), _mm512_mul_pd(y, ny)),
                        _mm512_mul_pd(z, nz),
                    );
                    let is_in = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(dot, cin);
                    let reach = _mm512_mask_cmp_pd_mask::<_CMP_GE_OQ>(m, dot, cout);
                    let p = state.as_mut_ptr().add(o) as *mut i64;
                    let w = _mm512_maskz_loadu_epi64(m, p);
                    let kept = _mm512_or_si512(
                        _mm512_or_si512(
                            _mm512_and_si512(_mm512_slli_epi64::<{ CAP_BITS }>(w), prev),
                            _mm512_and_si512(_mm512_slli_epi64::<1>(w), counts),
                        ),
                        _mm512_or_si512(_mm512_and_si512(w, inside_bit), tag),
                    );
                    let new = _mm512_mask_or_epi64(kept, is_in, kept, inside_bit);
                    _mm512_mask_storeu_epi64(p, reach, new);
                }
            };
            for q in 0..len / 8 {
                step(8 * q, 0xFF);
            }
            let left = len % 8;
            if left > 0 {
                step(len - left, ((1u32 << left) - 1) as u8);
            }
        }
    }

    /// `sum_points` with AVX-512: lane l of the vector is lane l of the scalar sums.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub(crate) unsafe fn sum_points(
        s: &mut PointSums,
        state: &mut [u64],
        xs: &[f64],
        ys: &[f64],
        zs: &[f64],
        chunk_sums: &[[f64; 3]],
        lines: &mut LineList,
    ) -> usize {
        let len = state.len() / CHUNK * CHUNK;
        let (xs, ys, zs) = (&xs[..len], &ys[..len], &zs[..len]);
        assert!(chunk_sums.len() >= len / CHUNK);
        let room = [lines.x.len(), lines.y.len(), lines.z.len(), lines.w.len()];
        assert!(room.iter().all(|&r| r >= len + LANES));
        const { assert!(CHUNK == 16 && LANES == 8) };
        let mut nl = 0usize;
        let (mut n_in, mut n_re) = (0u64, 0u64);
        // SAFETY: every load and store below stays within the first `len` elements of each slice; the 8
        // entries stored at `lines.*[nl..]` fit, since nl ≤ the vector's first point < len.
        unsafe {
            let mut ax = _mm512_loadu_pd(s.x.as_ptr());
            let mut ay = _mm512_loadu_pd(s.y.as_ptr());
            let mut az = _mm512_loadu_pd(s.z.as_ptr());
            let (zero, half, one) = (
                _mm512_setzero_pd(),
                _mm512_set1_pd(0.5),
                _mm512_set1_pd(1.0),
            );
            let zi = _mm512_setzero_si512();
            for ci in 0..len / CHUNK {
                let c = state.as_mut_ptr().add(ci * CHUNK) as *mut i64;
                let (w0, w1) = (_mm512_loadu_epi64(c), _mm512_loadu_epi64(c.add(8)));
                let any = _mm512_or_si512(w0, w1);
                if _mm512_test_epi64_mask(any, any) == 0 {
                    continue;
                }
                // Inside is the sign bit: every point of the chunk is inside when the AND is negative.
                if _mm512_cmplt_epi64_mask(_mm512_and_si512(w0, w1), zi) == 0xFF {
                    let cs = chunk_sums.get_unchecked(ci);
                    let lane0 = |v: f64| _mm512_set_pd(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, v);
                    ax = _mm512_add_pd(ax, lane0(cs[0]));
                    ay = _mm512_add_pd(ay, lane0(cs[1]));
                    az = _mm512_add_pd(az, lane0(cs[2]));
                    n_in += CHUNK as u64;
                    n_re += CHUNK as u64;
                    _mm512_storeu_epi64(c, zi);
                    _mm512_storeu_epi64(c.add(8), zi);
                    continue;
                }
                for (h, w) in [w0, w1].into_iter().enumerate() {
                    let o = ci * CHUNK + 8 * h;
                    // The reached bit becomes the sign bit after a shift.
                    let m_in = _mm512_cmplt_epi64_mask(w, zi);
                    let m_re = _mm512_cmplt_epi64_mask(_mm512_slli_epi64::<REACHED_TO_SIGN>(w), zi);
                    let wt =
                        _mm512_mask_blend_pd(m_in, _mm512_mask_blend_pd(m_re, zero, half), one);
                    let x = _mm512_loadu_pd(xs.as_ptr().add(o));
                    let y = _mm512_loadu_pd(ys.as_ptr().add(o));
                    let z = _mm512_loadu_pd(zs.as_ptr().add(o));
                    ax = _mm512_add_pd(ax, _mm512_mul_pd(wt, x));
                    ay = _mm512_add_pd(ay, _mm512_mul_pd(wt, y));
                    az = _mm512_add_pd(az, _mm512_mul_pd(wt, z));
                    n_in += m_in.count_ones() as u64;
                    n_re += m_re.count_ones() as u64;
                    _mm512_storeu_epi64(c.add(8 * h), zi);
                    // Line points (reached, not inside), compressed into place.
                    let line = m_re & !m_in;
                    let put = |v: &mut Vec<f64>, a: __m512d| {
                        _mm512_storeu_pd(v.as_mut_ptr().add(nl), _mm512_maskz_compress_pd(line, a))
                    };
                    put(&mut lines.x, x);
                    put(&mut lines.y, y);
                    put(&mut lines.z, z);
                    let ws = _mm512_maskz_compress_epi64(line, w);
                    _mm512_storeu_epi64(lines.w.as_mut_ptr().add(nl) as *mut i64, ws);
                    nl += line.count_ones() as usize;
                }
            }
            _mm512_storeu_pd(s.x.as_mut_ptr(), ax);
            _mm512_storeu_pd(s.y.as_mut_ptr(), ay);
            _mm512_storeu_pd(s.z.as_mut_ptr(), az);
        }
        s.inside[0] += n_in;
        s.reached[0] += n_re;
        nl
    }

    /// `tangent_sums` with AVX-512, eight line points at a time (lane l of the vector is lane l of the
    /// baseline); the caps' axes come from a vector table lookup of up to 16 caps, else a gather.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub(crate) unsafe fn tangent_sums(
        t: &mut TangentSums,
        lines: &LineList,
        nl: usize,
        axes: &CapAxes,
    ) {
        let room = [lines.x.len(), lines.y.len(), lines.z.len(), lines.w.len()];
        assert!(room.iter().all(|&r| r >= nl));
        let (tx, ty, tz) = (
            CapTable::new(&axes.x),
            CapTable::new(&axes.y),
            CapTable::new(&axes.z),
        );
        // SAFETY: the loads read lanes < nl of the lists (checked above); the table lookups take cap
        // indices (from line states), below the number of caps and so the tables' length.
        unsafe {
            let load =
                |p: &[f64], o: usize, m: __mmask8| _mm512_maskz_loadu_pd(m, p.as_ptr().add(o));
            let mut tau = [0, 1, 2].map(|d| _mm512_loadu_pd(t.tau[d].as_ptr()));
            let mut ut = [0, 1, 2].map(|d| _mm512_loadu_pd(t.u_tau[d].as_ptr()));
            let (zero, one) = (_mm512_setzero_pd(), _mm512_set1_pd(1.0));
            let cap_mask = _mm512_set1_epi64(CAP_MASK as i64);
            for o in (0..nl).step_by(8) {
                let m = live(nl, o);
                let (x, y, z) = (
                    load(&lines.x, o, m),
                    load(&lines.y, o, m),
                    load(&lines.z, o, m),
                );
                let w = _mm512_maskz_loadu_epi64(m, lines.w.as_ptr().add(o) as *const i64);
                let k = _mm512_and_si512(w, cap_mask);
                let (nx, ny, nz) = (tx.get(k), ty.get(k), tz.get(k));
                let mul = _mm512_mul_pd;
                let sub = _mm512_sub_pd;
                let c = _mm512_add_pd(_mm512_add_pd(mul(x, nx), mul(y, ny)), mul(z, nz));
                let s = _mm512_sqrt_pd(mul(sub(one, c), _mm512_add_pd(one, c)));
                let pos = _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(m, s, zero);
                let inv = _mm512_maskz_div_pd(pos, one, s);
                let terms = [
                    (sub(nx, mul(c, x)), sub(mul(y, nz), mul(z, ny))),
                    (sub(ny, mul(c, y)), sub(mul(z, nx), mul(x, nz))),
                    (sub(nz, mul(c, z)), sub(mul(x, ny), mul(y, nx))),
                ];
                for (d, (a, b)) in terms.into_iter().enumerate() {
                    tau[d] = _mm512_add_pd(tau[d], mul(a, inv));
                    ut[d] = _mm512_add_pd(ut[d], mul(b, inv));
                }
            }
            for d in 0..3 {
                _mm512_storeu_pd(t.tau[d].as_mut_ptr(), tau[d]);
                _mm512_storeu_pd(t.u_tau[d].as_mut_ptr(), ut[d]);
            }
        }
    }

    /// `resolve_multi` with the points to decide found eight at a time, and those that exactly two caps
    /// reach decided eight at a time by the fast path of `integrate::choose_of_two` (the same operations,
    /// lane by lane); the others, and those it cannot decide, call `choose`.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub(crate) unsafe fn resolve_multi(
        lines: &mut LineList,
        nl: usize,
        found: &mut [u32],
        axes: &CapAxes,
        rule: LineCap,
        choose: impl Fn(DVec3, u64) -> usize,
    ) {
        let room = [lines.x.len(), lines.y.len(), lines.z.len(), lines.w.len()];
        assert!(room.iter().all(|&r| r >= nl) && found.len() >= nl + INDEX_ROOM);
        let mut nm = 0usize;
        // SAFETY: the loads read lanes < nl of `lines.w`; the 16 indices stored at found[nm..] fit, since
        // nm ≤ o < nl (checked above).
        unsafe {
            let multi_bit = _mm512_set1_epi64(MULTI as i64);
            let offsets = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
            for o in (0..nl).step_by(8) {
                let w =
                    _mm512_maskz_loadu_epi64(live(nl, o), lines.w.as_ptr().add(o) as *const i64);
                let multi = _mm512_test_epi64_mask(w, multi_bit);
                let idx = _mm512_add_epi32(_mm512_set1_epi32(o as i32), offsets);
                let packed = _mm512_maskz_compress_epi32(multi as u16, idx);
                _mm512_storeu_epi32(found.as_mut_ptr().add(nm) as *mut i32, packed);
                nm += multi.count_ones() as usize;
            }
        }
        let [tx, ty, tz, cos_t, sin_t] =
            [&axes.x, &axes.y, &axes.z, &axes.cos_theta, &axes.sin_theta].map(|v| CapTable::new(v));
        // SAFETY: the gathers read, in the lanes of `m`, line points found[o..o + 8] < nl; the 8 indices
        // loaded from found[o..] lie within its nl + INDEX_ROOM entries, since o < nm ≤ nl; the table
        // lookups take cap indices (from line states, zero in masked-off lanes), below the tables' length.
        unsafe {
            let (zero, one) = (_mm512_setzero_pd(), _mm512_set1_pd(1.0));
            let (sin_gap, min_sin) = (_mm512_set1_pd(SIN_GAP), _mm512_set1_pd(MIN_SIN));
            let cap_mask = _mm512_set1_epi64(CAP_MASK as i64);
            let many_bit = _mm512_set1_epi64(MANY as i64);
            for o in (0..nm).step_by(8) {
                let m = live(nm, o);
                let idx = _mm256_loadu_si256(found.as_ptr().add(o) as *const __m256i);
                let gather = |v: &[f64]| _mm512_mask_i32gather_pd::<8>(zero, m, idx, v.as_ptr());
                let (x, y, z) = (gather(&lines.x), gather(&lines.y), gather(&lines.z));
                let w = _mm512_mask_i32gather_epi64::<8>(
                    _mm512_setzero_si512(),
                    m,
                    idx,
                    lines.w.as_ptr() as *const i64,
                );
                let a = _mm512_and_si512(_mm512_srli_epi64::<CAP_BITS>(w), cap_mask);
                let b = _mm512_and_si512(w, cap_mask);
                let two = m & _mm512_testn_epi64_mask(w, many_bit);
                let (k, decided) = if rule == LineCap::First {
                    (a, two)
                } else {
                    let mul = _mm512_mul_pd;
                    let dot = |k: __m512i| {
                        let (nx, ny, nz) = (tx.get(k), ty.get(k), tz.get(k));
                        _mm512_add_pd(_mm512_add_pd(mul(x, nx), mul(y, ny)), mul(z, nz))
                    };
                    let (ca, cb) = (dot(a), dot(b));
                    let sin_of = |c: __m512d| {
                        _mm512_sqrt_pd(mul(_mm512_sub_pd(one, c), _mm512_add_pd(one, c)))
                    };
                    let (sa, sb) = (sin_of(ca), sin_of(cb));
                    let e = |k: __m512i, c: __m512d, s: __m512d| {
                        _mm512_sub_pd(mul(s, cos_t.get(k)), mul(c, sin_t.get(k)))
                    };
                    let (ea, eb) = (e(a, ca, sa), e(b, cb, sb));
                    let gap = match rule {
                        LineCap::Deepest => _mm512_sub_pd(ea, eb),
                        LineCap::Nearest | LineCap::First => {
                            _mm512_sub_pd(_mm512_abs_pd(ea), _mm512_abs_pd(eb))
                        }
                    };
                    let fast =
                        _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(two, _mm512_abs_pd(gap), sin_gap)
                            & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(sa, min_sin)
                            & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(sb, min_sin);
                    let pick_b = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(gap, zero);
                    (_mm512_mask_blend_epi64(pick_b, a, b), fast)
                };
                let mut ks = [0u64; 8];
                _mm512_storeu_epi64(ks.as_mut_ptr() as *mut i64, k);
                for (l, &kl) in ks.iter().enumerate().take((nm - o).min(8)) {
                    let i = found[o + l] as usize;
                    lines.w[i] = if decided >> l & 1 != 0 {
                        kl
                    } else {
                        choose(DVec3::new(lines.x[i], lines.y[i], lines.z[i]), lines.w[i]) as u64
                    };
                }
            }
        }
    }
}
