//! The two hot loops of lattice integration, for the baseline CPU and with AVX2 intrinsics. Both do the same
//! IEEE operations in the same order (no fused multiply–add; the point sums run in four interleaved lanes
//! either way), so they give bitwise the same results and the choice never shows in the output.

use super::lattice::Span;
use glam::DVec3;

// Per-point state while the caps of one particle are applied (64 bits, the lane width of the f64
// comparisons): bit 63 inside some cap, bit 62 reached by two or more caps, bit 61 reached by at least one,
// bit 60 reached by three or more; bits 30–59 the previous cap that reached it, bits 0–29 the last one.
pub(crate) const INSIDE: u64 = 1 << 63;
pub(crate) const MULTI: u64 = 1 << 62;
pub(crate) const REACHED: u64 = 1 << 61;
pub(crate) const MANY: u64 = 1 << 60;
pub(crate) const CAP_BITS: u32 = 30;
pub(crate) const CAP_MASK: u64 = (1 << CAP_BITS) - 1;

/// Lanes of the point sums: point o of a chunk goes to lane o mod 8, two AVX2 vectors or one AVX-512
/// vector (two independent accumulators per coordinate keep the additions from waiting on each other).
pub(crate) const LANES: usize = 8;
/// Points per chunk of the summation pass (a multiple of LANES).
pub(crate) const CHUNK: usize = 16;
const ONE: u64 = 0x3FF0_0000_0000_0000; // 1.0f64
const HALF: u64 = 0x3FE0_0000_0000_0000; // 0.5f64

/// Classification thresholds of one cap in cosines (SPEC 3.5): inside ⇔ u·n > `cos_in`, within reach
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

/// Lane sums of the weighted point sum Σ w·u (w = 1 inside, ½ on the line, SPEC 3.6) and the counts.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct PointSums {
    pub x: [f64; LANES],
    pub y: [f64; LANES],
    pub z: [f64; LANES],
    pub inside: [u64; LANES],
    pub reached: [u64; LANES],
}

/// The state after cap `k` with u·n = `dot` has been applied to state `w`.
#[inline(always)]
fn apply_one(w: u64, dot: f64, c: &CapTest, k: u64) -> u64 {
    let new = (w & (INSIDE | MULTI | MANY))
        | (((dot > c.cos_in) as u64) << 63)
        | ((w & REACHED) << 1)
        | ((w & MULTI) >> 2)
        | REACHED
        | ((w & CAP_MASK) << CAP_BITS)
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
    let reached = (w >> 61) & 1;
    let line = reached & (inside ^ 1);
    let wt = f64::from_bits((ONE & inside.wrapping_neg()) | (HALF & line.wrapping_neg()));
    s.x[l] += wt * x;
    s.y[l] += wt * y;
    s.z[l] += wt * z;
    s.inside[l] += inside;
    s.reached[l] += reached;
    line
}

/// The point sums over `state` (its length a multiple of CHUNK), clearing the state of every point that is
/// not on the line and writing the indices of the line points, ascending, to `lines` (room for every
/// point); returns how many.
/// A chunk whose points are all inside adds its precomputed point sum `chunk_sums[ci]` to lane 0 (both
/// builds do the same, so they stay bitwise equal).
pub(crate) fn sum_points(
    s: &mut PointSums,
    state: &mut [u64],
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    chunk_sums: &[[f64; 3]],
    lines: &mut [u32],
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
            let line = sum_one(s, *w, xs[j0 + o], ys[j0 + o], zs[j0 + o], o % LANES);
            *w &= line.wrapping_neg();
            // Written unconditionally and kept only for a line point: no branch to mispredict.
            lines[nl] = (j0 + o) as u32;
            nl += line as usize;
        }
    }
    nl
}

/// The same sums over a last, partial chunk (fewer than CHUNK points) starting at point `j0`, all in lane 0,
/// appending its line points to `lines[nl..]`; returns the new count.
pub(crate) fn sum_tail(
    s: &mut PointSums,
    state: &mut [u64],
    (xs, ys, zs): (&[f64], &[f64], &[f64]),
    j0: usize,
    lines: &mut [u32],
    mut nl: usize,
) -> usize {
    for (o, w) in state.iter_mut().enumerate() {
        let line = sum_one(s, *w, xs[o], ys[o], zs[o], 0);
        *w &= line.wrapping_neg();
        lines[nl] = (j0 + o) as u32;
        nl += line as usize;
    }
    nl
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
        let flags = _mm256_set1_epi64x((INSIDE | MULTI | MANY) as i64);
        let inside_bit = _mm256_set1_epi64x(INSIDE as i64);
        let reached = _mm256_set1_epi64x(REACHED as i64);
        let multi = _mm256_set1_epi64x(MULTI as i64);
        let cap = _mm256_set1_epi64x(CAP_MASK as i64);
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
                            _mm256_or_si256(
                                _mm256_and_si256(w, flags),
                                _mm256_and_si256(is_in, inside_bit),
                            ),
                            _mm256_or_si256(
                                _mm256_slli_epi64::<1>(_mm256_and_si256(w, reached)),
                                _mm256_srli_epi64::<2>(_mm256_and_si256(w, multi)),
                            ),
                        ),
                        _mm256_or_si256(
                            _mm256_slli_epi64::<{ CAP_BITS as i32 }>(_mm256_and_si256(w, cap)),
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
        lines: &mut [u32],
    ) -> usize {
        let len = state.len() / CHUNK * CHUNK;
        let (xs, ys, zs) = (&xs[..len], &ys[..len], &zs[..len]);
        assert!(lines.len() >= len && chunk_sums.len() >= len / CHUNK);
        let mut nl = 0usize;
        // SAFETY: every load and store below stays within the first `len` elements of each slice, and
        // `nl` ≤ the point index < lines.len().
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
                    // Bit 63 (inside) is the sign bit; bit 61 (reached) becomes it after a shift by 2.
                    let r = _mm256_slli_epi64::<2>(w);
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
                    // Line points (reached, not inside: sign of r and not of w) keep their state.
                    let line = _mm256_castsi256_pd(_mm256_andnot_si256(w, r));
                    let keep = _mm256_blendv_pd(zero, _mm256_castsi256_pd(w), line);
                    _mm256_storeu_si256(p, _mm256_castpd_si256(keep));
                    let m = _mm256_movemask_pd(line) as usize;
                    for b in 0..4 {
                        *lines.get_unchecked_mut(nl) = (o + b) as u32;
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
        let flags = _mm512_set1_epi64((INSIDE | MULTI | MANY) as i64);
        let inside_bit = _mm512_set1_epi64(INSIDE as i64);
        let reached = _mm512_set1_epi64(REACHED as i64);
        let multi = _mm512_set1_epi64(MULTI as i64);
        let cap = _mm512_set1_epi64(CAP_MASK as i64);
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
                    let new = _mm512_or_si512(
                        _mm512_or_si512(
                            _mm512_or_si512(
                                _mm512_and_si512(w, flags),
                                _mm512_maskz_mov_epi64(is_in, inside_bit),
                            ),
                            _mm512_or_si512(
                                _mm512_slli_epi64::<1>(_mm512_and_si512(w, reached)),
                                _mm512_srli_epi64::<2>(_mm512_and_si512(w, multi)),
                            ),
                        ),
                        _mm512_or_si512(
                            _mm512_slli_epi64::<{ CAP_BITS }>(_mm512_and_si512(w, cap)),
                            tag,
                        ),
                    );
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
        lines: &mut [u32],
    ) -> usize {
        let len = state.len() / CHUNK * CHUNK;
        let (xs, ys, zs) = (&xs[..len], &ys[..len], &zs[..len]);
        assert!(lines.len() >= len && chunk_sums.len() >= len / CHUNK);
        const { assert!(CHUNK == 16 && LANES == 8) };
        let mut nl = 0usize;
        let (mut n_in, mut n_re) = (0u64, 0u64);
        // SAFETY: every load and store below stays within the first `len` elements of each slice; the 16
        // indices stored at `lines[nl..]` fit, since nl ≤ the chunk's first point and the chunk ends by len.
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
            let offsets = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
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
                let mut line_bits = 0u16;
                for (h, w) in [w0, w1].into_iter().enumerate() {
                    let o = ci * CHUNK + 8 * h;
                    // Bit 61 (reached) becomes the sign bit after a shift by 2.
                    let m_in = _mm512_cmplt_epi64_mask(w, zi);
                    let m_re = _mm512_cmplt_epi64_mask(_mm512_slli_epi64::<2>(w), zi);
                    let wt =
                        _mm512_mask_blend_pd(m_in, _mm512_mask_blend_pd(m_re, zero, half), one);
                    ax = _mm512_add_pd(ax, _mm512_mul_pd(wt, _mm512_loadu_pd(xs.as_ptr().add(o))));
                    ay = _mm512_add_pd(ay, _mm512_mul_pd(wt, _mm512_loadu_pd(ys.as_ptr().add(o))));
                    az = _mm512_add_pd(az, _mm512_mul_pd(wt, _mm512_loadu_pd(zs.as_ptr().add(o))));
                    n_in += m_in.count_ones() as u64;
                    n_re += m_re.count_ones() as u64;
                    // Line points (reached, not inside) keep their state.
                    let line = m_re & !m_in;
                    _mm512_storeu_epi64(c.add(8 * h), _mm512_maskz_mov_epi64(line, w));
                    line_bits |= (line as u16) << (8 * h);
                }
                let idx = _mm512_add_epi32(_mm512_set1_epi32((ci * CHUNK) as i32), offsets);
                let packed = _mm512_maskz_compress_epi32(line_bits, idx);
                _mm512_storeu_epi32(lines.as_mut_ptr().add(nl) as *mut i32, packed);
                nl += line_bits.count_ones() as usize;
            }
            _mm512_storeu_pd(s.x.as_mut_ptr(), ax);
            _mm512_storeu_pd(s.y.as_mut_ptr(), ay);
            _mm512_storeu_pd(s.z.as_mut_ptr(), az);
        }
        s.inside[0] += n_in;
        s.reached[0] += n_re;
        nl
    }
}
