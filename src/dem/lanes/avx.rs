//! The AVX build of the lanes: four contacts in one 256-bit register.

use super::proof::Avx;
use super::{LaneWork, Lanes, Real, SERIES_LIMIT, V3, series};
use glam::DVec3;
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Calls AVX intrinsics, which take no pointers here.
macro_rules! avx {
    ($e:expr) => {
        // SAFETY: an `F4` exists only in the work that `entry` runs, which only `enter` calls, with the
        // proof that the processor has AVX (`F4` is private to this file).
        unsafe { $e }
    };
}

/// Runs `work` with `F4` as its four-lane type, compiled with AVX; `proof` shows that the processor has it.
#[inline]
pub(super) fn enter<W: LaneWork>(proof: Avx, work: W) -> W::Output {
    let _ = proof;
    // SAFETY: an `Avx` value exists only where the processor reported AVX (`proof::detect`).
    unsafe { entry(work) }
}

/// The entry into the AVX build: `work` (inlined) is compiled with AVX.
#[target_feature(enable = "avx")]
fn entry<W: LaneWork>(work: W) -> W::Output {
    work.run::<F4, true>()
}

/// Four f64 lanes in one AVX register. The type is private: other code reaches it only as the type
/// parameter of `LaneWork::run` in `entry`.
#[derive(Debug, Clone, Copy)]
#[repr(transparent)]
struct F4(__m256d);

impl F4 {
    /// The four lanes.
    #[inline(always)]
    fn lanes(self) -> [f64; 4] {
        let mut a = [0.0; 4];
        // SAFETY: as `avx!`; the store writes the four f64 of `a`.
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }
}

impl Add for F4 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        F4(avx!(_mm256_add_pd(self.0, o.0)))
    }
}
impl Sub for F4 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        F4(avx!(_mm256_sub_pd(self.0, o.0)))
    }
}
impl Mul for F4 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        F4(avx!(_mm256_mul_pd(self.0, o.0)))
    }
}
impl Div for F4 {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        F4(avx!(_mm256_div_pd(self.0, o.0)))
    }
}
impl Neg for F4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        F4(avx!(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))))
    }
}

impl Real for F4 {
    type Mask = __m256d;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F4(avx!(_mm256_set1_pd(x)))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F4(avx!(_mm256_sqrt_pd(self.0)))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F4(avx!(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0)))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> __m256d {
        avx!(_mm256_cmp_pd::<_CMP_GT_OS>(self.0, o.0))
    }
    #[inline(always)]
    fn le(self, o: Self) -> __m256d {
        avx!(_mm256_cmp_pd::<_CMP_LE_OS>(self.0, o.0))
    }
    #[inline(always)]
    fn select(m: __m256d, a: Self, b: Self) -> Self {
        F4(avx!(_mm256_blendv_pd(b.0, a.0, m)))
    }
    #[inline(always)]
    fn sin_cos_small(self) -> (Self, Self) {
        let small = avx!(_mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OS>(
            self.abs().0,
            _mm256_set1_pd(SERIES_LIMIT)
        )));
        let r = series(self);
        if small != 0b1111 {
            return by_lanes(self);
        }
        r
    }
}

/// (sin, cos) lane by lane, when a lane is beyond the series (see the SSE2 twin).
#[cold]
#[inline(never)]
fn by_lanes(phi: F4) -> (F4, F4) {
    let sc = phi.lanes().map(f64::sin_cos_small);
    (
        F4::gather(sc.map(|(s, _)| s)),
        F4::gather(sc.map(|(_, c)| c)),
    )
}

impl Lanes<4> for F4 {
    #[inline(always)]
    fn gather(x: [f64; 4]) -> Self {
        F4(avx!(_mm256_setr_pd(x[0], x[1], x[2], x[3])))
    }
    #[inline(always)]
    fn gather3(v: [&DVec3; 4]) -> V3<Self> {
        // (x, y) of each vector in one load, transposed in registers: two fewer moves per component pair.
        let xy = v.map(|p| (p as *const DVec3).cast::<f64>());
        // SAFETY: as `avx!`; each load reads x and y of one `DVec3` (x, y, z in order, see `contacts`).
        let (x, y) = unsafe {
            let lo = _mm256_insertf128_pd::<1>(
                _mm256_castpd128_pd256(_mm_loadu_pd(xy[0])),
                _mm_loadu_pd(xy[2]),
            );
            let hi = _mm256_insertf128_pd::<1>(
                _mm256_castpd128_pd256(_mm_loadu_pd(xy[1])),
                _mm_loadu_pd(xy[3]),
            );
            (_mm256_unpacklo_pd(lo, hi), _mm256_unpackhi_pd(lo, hi))
        };
        V3 {
            x: F4(x),
            y: F4(y),
            z: F4::gather(v.map(|p| p.z)),
        }
    }
    #[inline(always)]
    fn scatter3(v: V3<Self>) -> [DVec3; 4] {
        let (x, y, z) = (v.x.lanes(), v.y.lanes(), v.z.lanes());
        std::array::from_fn(|l| DVec3::new(x[l], y[l], z[l]))
    }
    #[inline(always)]
    unsafe fn scatter6(a: V3<Self>, b: V3<Self>, dst: [*mut f64; 4]) {
        let (head, tail) = six(a, b);
        for l in 0..4 {
            // SAFETY: as `avx!`; `dst[l]` holds six f64 (the caller's contract).
            unsafe {
                _mm256_storeu_pd(dst[l], head[l]);
                _mm_storeu_pd(dst[l].add(4), tail[l]);
            }
        }
    }
    #[inline(always)]
    unsafe fn sub_add6(a: V3<Self>, b: V3<Self>, dst: [*mut f64; 4]) {
        let (head, tail) = six(a, b);
        for l in 0..4 {
            // SAFETY: as `avx!`; `dst[l]` holds six f64 (the caller's contract). Lane by lane, so that a lane
            // reads what an earlier lane wrote to the same place.
            unsafe {
                let s = _mm256_loadu_pd(dst[l]);
                // a.x, a.y, a.z subtracted, b.x added: the same IEEE operations as the scalar code.
                let s =
                    _mm256_blend_pd::<0b1000>(_mm256_sub_pd(s, head[l]), _mm256_add_pd(s, head[l]));
                _mm256_storeu_pd(dst[l], s);
                let t = _mm_add_pd(_mm_loadu_pd(dst[l].add(4)), tail[l]);
                _mm_storeu_pd(dst[l].add(4), t);
            }
        }
    }
}

/// Lane l of `a` and `b` as the six f64 a.x, a.y, a.z, b.x (`head[l]`), b.y, b.z (`tail[l]`): a 4 × 4
/// transpose and a 2 × 4 one in registers, instead of a trip through memory per component.
#[inline(always)]
fn six(a: V3<F4>, b: V3<F4>) -> ([__m256d; 4], [__m128d; 4]) {
    avx!({
        // [a.x0, a.y0, a.x2, a.y2], [a.x1, a.y1, a.x3, a.y3], [a.z0, b.x0, a.z2, b.x2], [a.z1, b.x1, …].
        let t0 = _mm256_unpacklo_pd(a.x.0, a.y.0);
        let t1 = _mm256_unpackhi_pd(a.x.0, a.y.0);
        let t2 = _mm256_unpacklo_pd(a.z.0, b.x.0);
        let t3 = _mm256_unpackhi_pd(a.z.0, b.x.0);
        let u0 = _mm256_unpacklo_pd(b.y.0, b.z.0);
        let u1 = _mm256_unpackhi_pd(b.y.0, b.z.0);
        (
            [
                _mm256_permute2f128_pd::<0x20>(t0, t2),
                _mm256_permute2f128_pd::<0x20>(t1, t3),
                _mm256_permute2f128_pd::<0x31>(t0, t2),
                _mm256_permute2f128_pd::<0x31>(t1, t3),
            ],
            [
                _mm256_castpd256_pd128(u0),
                _mm256_castpd256_pd128(u1),
                _mm256_extractf128_pd::<1>(u0),
                _mm256_extractf128_pd::<1>(u1),
            ],
        )
    })
}
