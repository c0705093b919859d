//! The AVX-512F build of the lattice kernels: every pass eight points per vector, the last one masked.
//! Lane l of each vector is lane l of the baseline's sums, and every lane does the baseline's IEEE
//! operations, so the results are bitwise the baseline's.

use super::{
    Avx512, CAP_BITS, CAP_MASK, CapAxes, CapTest, INDEX_ROOM, INSIDE, LANES, LATTICE_RUN,
    LatticeKernels, LineList, MANY, MULTI, PREV, PointSums, Points, REACHED, REACHED_TO_SIGN,
    TABLE, TangentSums,
};
use crate::capillary::LineCap;
use crate::capillary::integrate::{MIN_SIN, SIN_GAP};
use crate::capillary::lattice::Span;
use glam::DVec3;
use std::arch::x86_64::*;

impl LatticeKernels for Avx512 {
    #[inline(always)]
    fn apply_cap(self, points: Points<'_>, spans: &[Span], c: &CapTest, k: u64) {
        // SAFETY: `self` proves that this CPU runs AVX-512F.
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
        // SAFETY: `self` proves that this CPU runs AVX-512F.
        unsafe { sum_points(s, state, coords, run_sums, lines) }
    }

    #[inline(always)]
    fn resolve_multi(
        self,
        lines: &mut LineList,
        nl: usize,
        found: &mut [u32],
        axes: &CapAxes,
        rule: LineCap,
        choose: impl Fn(DVec3, u64) -> usize,
    ) {
        // SAFETY: `self` proves that this CPU runs AVX-512F.
        unsafe { resolve_multi(lines, nl, found, axes, rule, choose) }
    }

    #[inline(always)]
    fn tangent_sums(self, t: &mut TangentSums, lines: &LineList, nl: usize, axes: &CapAxes) {
        // SAFETY: `self` proves that this CPU runs AVX-512F.
        unsafe { tangent_sums(t, lines, nl, axes) }
    }
}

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
#[target_feature(enable = "avx512f")]
fn apply_cap(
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
#[target_feature(enable = "avx512f")]
fn sum_points(
    s: &mut PointSums,
    state: &mut [u64],
    (xs, ys, zs): (&[f64], &[f64], &[f64]),
    run_sums: &[[f64; 3]],
    lines: &mut LineList,
) -> usize {
    let len = state.len() / LATTICE_RUN * LATTICE_RUN;
    let (xs, ys, zs) = (&xs[..len], &ys[..len], &zs[..len]);
    assert!(run_sums.len() >= len / LATTICE_RUN);
    let room = [lines.x.len(), lines.y.len(), lines.z.len(), lines.w.len()];
    assert!(room.iter().all(|&r| r >= len + LANES));
    const { assert!(LATTICE_RUN == 16 && LANES == 8) };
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
        for ci in 0..len / LATTICE_RUN {
            let c = state.as_mut_ptr().add(ci * LATTICE_RUN) as *mut i64;
            let (w0, w1) = (_mm512_loadu_epi64(c), _mm512_loadu_epi64(c.add(8)));
            let any = _mm512_or_si512(w0, w1);
            if _mm512_test_epi64_mask(any, any) == 0 {
                continue;
            }
            // Inside is the sign bit: every point of the chunk is inside when the AND is negative.
            if _mm512_cmplt_epi64_mask(_mm512_and_si512(w0, w1), zi) == 0xFF {
                let cs = run_sums.get_unchecked(ci);
                let lane0 = |v: f64| _mm512_set_pd(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, v);
                ax = _mm512_add_pd(ax, lane0(cs[0]));
                ay = _mm512_add_pd(ay, lane0(cs[1]));
                az = _mm512_add_pd(az, lane0(cs[2]));
                n_in += LATTICE_RUN as u64;
                n_re += LATTICE_RUN as u64;
                _mm512_storeu_epi64(c, zi);
                _mm512_storeu_epi64(c.add(8), zi);
                continue;
            }
            for (h, w) in [w0, w1].into_iter().enumerate() {
                let o = ci * LATTICE_RUN + 8 * h;
                // The reached bit becomes the sign bit after a shift.
                let m_in = _mm512_cmplt_epi64_mask(w, zi);
                let m_re = _mm512_cmplt_epi64_mask(_mm512_slli_epi64::<REACHED_TO_SIGN>(w), zi);
                let wt = _mm512_mask_blend_pd(m_in, _mm512_mask_blend_pd(m_re, zero, half), one);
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
#[target_feature(enable = "avx512f")]
fn tangent_sums(t: &mut TangentSums, lines: &LineList, nl: usize, axes: &CapAxes) {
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
        let load = |p: &[f64], o: usize, m: __mmask8| _mm512_maskz_loadu_pd(m, p.as_ptr().add(o));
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

/// The positions in `lines` of the first `nl` line points that several caps reach, ascending, compressed
/// into `found` (room for nl + INDEX_ROOM, checked by the caller); returns how many.
#[target_feature(enable = "avx512f")]
#[inline]
fn find_multi(lines: &LineList, nl: usize, found: &mut [u32]) -> usize {
    assert!(lines.w.len() >= nl && found.len() >= nl + INDEX_ROOM);
    let mut nm = 0usize;
    let multi_bit = _mm512_set1_epi64(MULTI as i64);
    let offsets = _mm512_set_epi32(15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
    for o in (0..nl).step_by(8) {
        // SAFETY: the load reads lanes < nl of `lines.w`; the 16 indices stored at found[nm..] fit, since
        // nm ≤ o < nl (checked above).
        unsafe {
            let w = _mm512_maskz_loadu_epi64(live(nl, o), lines.w.as_ptr().add(o) as *const i64);
            let multi = _mm512_test_epi64_mask(w, multi_bit);
            let idx = _mm512_add_epi32(_mm512_set1_epi32(o as i32), offsets);
            let packed = _mm512_maskz_compress_epi32(multi as u16, idx);
            _mm512_storeu_epi32(found.as_mut_ptr().add(nm) as *mut i32, packed);
            nm += multi.count_ones() as usize;
        }
    }
    nm
}

/// The caps' tables (`CapAxes`) for vector lookups.
struct CapTables<'a> {
    x: CapTable<'a>,
    y: CapTable<'a>,
    z: CapTable<'a>,
    cos_theta: CapTable<'a>,
    sin_theta: CapTable<'a>,
}

impl<'a> CapTables<'a> {
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn new(axes: &'a CapAxes) -> Self {
        Self {
            x: CapTable::new(&axes.x),
            y: CapTable::new(&axes.y),
            z: CapTable::new(&axes.z),
            cos_theta: CapTable::new(&axes.cos_theta),
            sin_theta: CapTable::new(&axes.sin_theta),
        }
    }
}

/// The fast path of `integrate::choose_of_two` for eight line points u = (x, y, z) that caps `a` and `b`
/// reach, lane by lane with the same operations: the cap that `rule` picks, and the lanes of `two` where
/// the fast path decides.
///
/// # Safety
/// Every index in `a` and `b` must be below the tables' length (a cap index always is).
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn pick_of_two(
    t: &CapTables,
    (x, y, z): (__m512d, __m512d, __m512d),
    (a, b): (__m512i, __m512i),
    two: __mmask8,
    rule: LineCap,
) -> (__m512i, __mmask8) {
    let (zero, one) = (_mm512_setzero_pd(), _mm512_set1_pd(1.0));
    let (sin_gap, min_sin) = (_mm512_set1_pd(SIN_GAP), _mm512_set1_pd(MIN_SIN));
    let mul = _mm512_mul_pd;
    // SAFETY: the caller keeps the indices below the tables' length.
    let (na, nb) = unsafe {
        (
            (t.x.get(a), t.y.get(a), t.z.get(a)),
            (t.x.get(b), t.y.get(b), t.z.get(b)),
        )
    };
    let dot = |(nx, ny, nz): (__m512d, __m512d, __m512d)| {
        _mm512_add_pd(_mm512_add_pd(mul(x, nx), mul(y, ny)), mul(z, nz))
    };
    let (ca, cb) = (dot(na), dot(nb));
    let sin_of = |c: __m512d| _mm512_sqrt_pd(mul(_mm512_sub_pd(one, c), _mm512_add_pd(one, c)));
    let (sa, sb) = (sin_of(ca), sin_of(cb));
    // SAFETY: as above.
    let e = |k: __m512i, c: __m512d, s: __m512d| unsafe {
        _mm512_sub_pd(mul(s, t.cos_theta.get(k)), mul(c, t.sin_theta.get(k)))
    };
    let (ea, eb) = (e(a, ca, sa), e(b, cb, sb));
    let gap = match rule {
        LineCap::Deepest => _mm512_sub_pd(ea, eb),
        LineCap::Nearest | LineCap::First => _mm512_sub_pd(_mm512_abs_pd(ea), _mm512_abs_pd(eb)),
    };
    let fast = _mm512_mask_cmp_pd_mask::<_CMP_GT_OQ>(two, _mm512_abs_pd(gap), sin_gap)
        & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(sa, min_sin)
        & _mm512_cmp_pd_mask::<_CMP_GT_OQ>(sb, min_sin);
    let pick_b = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(gap, zero);
    (_mm512_mask_blend_epi64(pick_b, a, b), fast)
}

/// `LatticeKernels::resolve_multi` with the points to decide found eight at a time, and those that exactly
/// two caps reach decided eight at a time by the fast path of `integrate::choose_of_two` (the same
/// operations, lane by lane); the others, and those it cannot decide, call `choose`.
#[target_feature(enable = "avx512f")]
fn resolve_multi(
    lines: &mut LineList,
    nl: usize,
    found: &mut [u32],
    axes: &CapAxes,
    rule: LineCap,
    choose: impl Fn(DVec3, u64) -> usize,
) {
    let room = [lines.x.len(), lines.y.len(), lines.z.len(), lines.w.len()];
    assert!(room.iter().all(|&r| r >= nl) && found.len() >= nl + INDEX_ROOM);
    let nm = find_multi(lines, nl, found);
    let tables = CapTables::new(axes);
    let zero = _mm512_setzero_pd();
    let cap_mask = _mm512_set1_epi64(CAP_MASK as i64);
    let many_bit = _mm512_set1_epi64(MANY as i64);
    for o in (0..nm).step_by(8) {
        let m = live(nm, o);
        // SAFETY: the gathers read, in the lanes of `m`, line points found[o..o + 8] < nl; the 8 indices
        // loaded from found[o..] lie within its nl + INDEX_ROOM entries, since o < nm ≤ nl.
        let (x, y, z, w) = unsafe {
            let idx = _mm256_loadu_si256(found.as_ptr().add(o) as *const __m256i);
            let gather = |v: &[f64]| _mm512_mask_i32gather_pd::<8>(zero, m, idx, v.as_ptr());
            let w = _mm512_mask_i32gather_epi64::<8>(
                _mm512_setzero_si512(),
                m,
                idx,
                lines.w.as_ptr() as *const i64,
            );
            (gather(&lines.x), gather(&lines.y), gather(&lines.z), w)
        };
        let a = _mm512_and_si512(_mm512_srli_epi64::<CAP_BITS>(w), cap_mask);
        let b = _mm512_and_si512(w, cap_mask);
        let two = m & _mm512_testn_epi64_mask(w, many_bit);
        let (k, decided) = if rule == LineCap::First {
            (a, two)
        } else {
            // SAFETY: cap indices (from line states, zero in masked-off lanes) are below the tables' length.
            unsafe { pick_of_two(&tables, (x, y, z), (a, b), two, rule) }
        };
        let mut ks = [0u64; 8];
        // SAFETY: the store writes the 8 entries of `ks`.
        unsafe { _mm512_storeu_epi64(ks.as_mut_ptr() as *mut i64, k) };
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
