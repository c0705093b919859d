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
        V3 {
            x: F4::gather(v.map(|p| p.x)),
            y: F4::gather(v.map(|p| p.y)),
            z: F4::gather(v.map(|p| p.z)),
        }
    }
    #[inline(always)]
    fn scatter3(v: V3<Self>) -> [DVec3; 4] {
        let (x, y, z) = (v.x.lanes(), v.y.lanes(), v.z.lanes());
        std::array::from_fn(|l| DVec3::new(x[l], y[l], z[l]))
    }
}
