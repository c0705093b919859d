//! The SSE2 build of the lanes: two contacts in one 128-bit register, on every x86-64 processor.

use super::{Lanes, Real, SERIES_LIMIT, V3, series};
use glam::DVec3;
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Calls SSE2 intrinsics, which take no pointers here.
macro_rules! sse2 {
    ($e:expr) => {
        // SAFETY: SSE2 is part of the x86-64 baseline, so every x86-64 processor has it.
        unsafe { $e }
    };
}

/// Two f64 lanes in one SSE2 register.
#[derive(Debug, Clone, Copy)]
#[repr(transparent)]
pub struct F2(__m128d);

impl F2 {
    /// Lanes `a` and `b`.
    #[inline(always)]
    pub fn new(a: f64, b: f64) -> Self {
        F2(sse2!(_mm_set_pd(b, a)))
    }
    /// The two lanes.
    #[inline(always)]
    pub fn lanes(self) -> [f64; 2] {
        sse2!([
            _mm_cvtsd_f64(self.0),
            _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)),
        ])
    }
}

impl Add for F2 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        F2(sse2!(_mm_add_pd(self.0, o.0)))
    }
}
impl Sub for F2 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        F2(sse2!(_mm_sub_pd(self.0, o.0)))
    }
}
impl Mul for F2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        F2(sse2!(_mm_mul_pd(self.0, o.0)))
    }
}
impl Div for F2 {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        F2(sse2!(_mm_div_pd(self.0, o.0)))
    }
}
impl Neg for F2 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        F2(sse2!(_mm_xor_pd(self.0, _mm_set1_pd(-0.0))))
    }
}

impl Real for F2 {
    type Mask = __m128d;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F2(sse2!(_mm_set1_pd(x)))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F2(sse2!(_mm_sqrt_pd(self.0)))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F2(sse2!(_mm_andnot_pd(_mm_set1_pd(-0.0), self.0)))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> __m128d {
        sse2!(_mm_cmpgt_pd(self.0, o.0))
    }
    #[inline(always)]
    fn le(self, o: Self) -> __m128d {
        sse2!(_mm_cmple_pd(self.0, o.0))
    }
    #[inline(always)]
    fn select(m: __m128d, a: Self, b: Self) -> Self {
        F2(sse2!(_mm_or_pd(_mm_and_pd(m, a.0), _mm_andnot_pd(m, b.0))))
    }
    #[inline(always)]
    fn sin_cos_small(self) -> (Self, Self) {
        let small = sse2!(_mm_movemask_pd(_mm_cmplt_pd(
            self.abs().0,
            _mm_set1_pd(SERIES_LIMIT)
        )));
        let r = series(self);
        if small != 0b11 {
            return by_lanes(self);
        }
        r
    }
}

/// (sin, cos) lane by lane, when a lane is beyond the series: rare, and kept out of line so that the
/// common path keeps its registers.
#[cold]
#[inline(never)]
fn by_lanes(phi: F2) -> (F2, F2) {
    let [a, b] = phi.lanes();
    let ((sa, ca), (sb, cb)) = (a.sin_cos_small(), b.sin_cos_small());
    (F2::new(sa, sb), F2::new(ca, cb))
}

impl Lanes<2> for F2 {
    #[inline(always)]
    fn gather(x: [f64; 2]) -> Self {
        F2::new(x[0], x[1])
    }
    #[inline(always)]
    fn gather3(v: [&DVec3; 2]) -> V3<Self> {
        V3 {
            x: F2::new(v[0].x, v[1].x),
            y: F2::new(v[0].y, v[1].y),
            z: F2::new(v[0].z, v[1].z),
        }
    }
    #[inline(always)]
    fn scatter3(v: V3<Self>) -> [DVec3; 2] {
        let (x, y, z) = (v.x.lanes(), v.y.lanes(), v.z.lanes());
        [DVec3::new(x[0], y[0], z[0]), DVec3::new(x[1], y[1], z[1])]
    }
}
