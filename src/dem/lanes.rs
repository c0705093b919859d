//! The number types the contact kernel computes in: `f64` for one contact, `F2` for two contacts side by
//! side in the two f64 lanes of an SSE2 register (the baseline of every x86-64 processor; elsewhere a plain
//! pair of f64). Every lane operation is the correctly rounded IEEE operation of the scalar code and nothing
//! is fused, so a contact gets bitwise the same result whichever lane, batch or thread computes it.

use glam::DVec3;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A scalar or a pack of lanes with IEEE arithmetic.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Per-lane truth values of a comparison.
    type Mask: Copy;
    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    fn gt(self, other: Self) -> Self::Mask;
    fn le(self, other: Self) -> Self::Mask;
    /// `a` where the mask is true, else `b`.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// (sin φ, cos φ), by series below |φ| = 1e-3 (relative error under 1e-14 there), else by the library.
    fn sin_cos_small(self) -> (Self, Self);
}

/// (sin φ, cos φ) for |φ| < 1e-3 from their series up to φ³ and φ⁴: relative errors below φ⁴/120 and
/// φ⁶/720 (under 1e-14 and 1e-18).
#[inline(always)]
fn series<T: Real>(phi: T) -> (T, T) {
    let p2 = phi * phi;
    let one = T::splat(1.0);
    (
        phi * (one - p2 * T::splat(1.0 / 6.0)),
        one - T::splat(0.5) * p2 * (one - p2 * T::splat(1.0 / 12.0)),
    )
}

const SERIES_LIMIT: f64 = 1e-3;

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        if mask { a } else { b }
    }
    #[inline(always)]
    fn sin_cos_small(self) -> (Self, Self) {
        if self.abs() < SERIES_LIMIT {
            series(self)
        } else {
            self.sin_cos()
        }
    }
}

/// Three components of one number type: a vector of one contact, or of two contacts lane by lane.
#[derive(Debug, Clone, Copy)]
pub struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

impl<T: Real> V3<T> {
    #[inline(always)]
    pub fn splat(v: T) -> Self {
        Self { x: v, y: v, z: v }
    }
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        Self {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    #[inline(always)]
    pub fn select(mask: T::Mask, a: Self, b: Self) -> Self {
        Self {
            x: T::select(mask, a.x, b.x),
            y: T::select(mask, a.y, b.y),
            z: T::select(mask, a.z, b.z),
        }
    }
}

impl<T: Real> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl<T: Real> Neg for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

impl From<DVec3> for V3<f64> {
    #[inline(always)]
    fn from(v: DVec3) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<V3<f64>> for DVec3 {
    #[inline(always)]
    fn from(v: V3<f64>) -> Self {
        DVec3::new(v.x, v.y, v.z)
    }
}

#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::{Real, SERIES_LIMIT, V3, series};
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
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> Self {
            F2(sse2!(_mm_set_pd(b, a)))
        }
        #[inline(always)]
        pub fn lanes(self) -> (f64, f64) {
            sse2!((
                _mm_cvtsd_f64(self.0),
                _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)),
            ))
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
        let (a, b) = phi.lanes();
        let ((sa, ca), (sb, cb)) = (a.sin_cos_small(), b.sin_cos_small());
        (F2::new(sa, sb), F2::new(ca, cb))
    }

    /// Lane-wise vector of two `DVec3`.
    #[inline(always)]
    pub fn load2(a: &DVec3, b: &DVec3) -> V3<F2> {
        V3 {
            x: F2::new(a.x, b.x),
            y: F2::new(a.y, b.y),
            z: F2::new(a.z, b.z),
        }
    }

    /// The two `DVec3` of a lane-wise vector.
    #[inline(always)]
    pub fn split2(v: V3<F2>) -> (DVec3, DVec3) {
        let (x, y, z) = (v.x.lanes(), v.y.lanes(), v.z.lanes());
        (DVec3::new(x.0, y.0, z.0), DVec3::new(x.1, y.1, z.1))
    }
}

#[cfg(not(target_arch = "x86_64"))]
mod portable {
    use super::{Real, V3};
    use glam::DVec3;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    /// Two f64 lanes.
    #[derive(Debug, Clone, Copy)]
    pub struct F2([f64; 2]);

    impl F2 {
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> Self {
            F2([a, b])
        }
        #[inline(always)]
        pub fn lanes(self) -> (f64, f64) {
            (self.0[0], self.0[1])
        }
        #[inline(always)]
        fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
            F2([f(self.0[0], o.0[0]), f(self.0[1], o.0[1])])
        }
    }

    impl Add for F2 {
        type Output = Self;
        fn add(self, o: Self) -> Self {
            self.map2(o, |a, b| a + b)
        }
    }
    impl Sub for F2 {
        type Output = Self;
        fn sub(self, o: Self) -> Self {
            self.map2(o, |a, b| a - b)
        }
    }
    impl Mul for F2 {
        type Output = Self;
        fn mul(self, o: Self) -> Self {
            self.map2(o, |a, b| a * b)
        }
    }
    impl Div for F2 {
        type Output = Self;
        fn div(self, o: Self) -> Self {
            self.map2(o, |a, b| a / b)
        }
    }
    impl Neg for F2 {
        type Output = Self;
        fn neg(self) -> Self {
            F2([-self.0[0], -self.0[1]])
        }
    }

    impl Real for F2 {
        type Mask = [bool; 2];
        fn splat(x: f64) -> Self {
            F2([x, x])
        }
        fn sqrt(self) -> Self {
            F2([self.0[0].sqrt(), self.0[1].sqrt()])
        }
        fn abs(self) -> Self {
            F2([self.0[0].abs(), self.0[1].abs()])
        }
        fn gt(self, o: Self) -> [bool; 2] {
            [self.0[0] > o.0[0], self.0[1] > o.0[1]]
        }
        fn le(self, o: Self) -> [bool; 2] {
            [self.0[0] <= o.0[0], self.0[1] <= o.0[1]]
        }
        fn select(m: [bool; 2], a: Self, b: Self) -> Self {
            F2([
                if m[0] { a.0[0] } else { b.0[0] },
                if m[1] { a.0[1] } else { b.0[1] },
            ])
        }
        fn sin_cos_small(self) -> (Self, Self) {
            let (a, b) = (self.0[0].sin_cos_small(), self.0[1].sin_cos_small());
            (F2([a.0, b.0]), F2([a.1, b.1]))
        }
    }

    pub fn load2(a: &DVec3, b: &DVec3) -> V3<F2> {
        V3 {
            x: F2::new(a.x, b.x),
            y: F2::new(a.y, b.y),
            z: F2::new(a.z, b.z),
        }
    }

    pub fn split2(v: V3<F2>) -> (DVec3, DVec3) {
        let (x, y, z) = (v.x.lanes(), v.y.lanes(), v.z.lanes());
        (DVec3::new(x.0, y.0, z.0), DVec3::new(x.1, y.1, z.1))
    }
}

#[cfg(not(target_arch = "x86_64"))]
pub use portable::{F2, load2, split2};
#[cfg(target_arch = "x86_64")]
pub use sse2::{F2, load2, split2};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_give_the_scalar_bits() {
        let xs = [0.3, -1.7e-4, 2.5e-3, 1e-300, 7.0, -0.0];
        for &a in &xs {
            for &b in &xs {
                let (p, q) = (F2::new(a, b), F2::new(b, a));
                let check = |v: F2, s: (f64, f64)| {
                    let l = v.lanes();
                    assert_eq!(l.0.to_bits(), s.0.to_bits());
                    assert_eq!(l.1.to_bits(), s.1.to_bits());
                };
                check(p + q, (a + b, b + a));
                check(p - q, (a - b, b - a));
                check(p * q, (a * b, b * a));
                check(p / q, (a / b, b / a));
                check(p.abs().sqrt(), (a.abs().sqrt(), b.abs().sqrt()));
                check(-p, (-a, -b));
                check(F2::select(p.gt(q), p, q), (a.max(b), b.max(a)));
                let (s, c) = p.sin_cos_small();
                let ((sa, ca), (sb, cb)) = (a.sin_cos_small(), b.sin_cos_small());
                check(s, (sa, sb));
                check(c, (ca, cb));
            }
        }
    }

    #[test]
    fn twist_series_matches_the_library() {
        for phi in [1e-8, -3e-5, 9.9e-4] {
            let (s, c) = series(phi);
            // Truncation: the first dropped terms, φ⁵/120 and φ⁶/720, plus round-off.
            let p: f64 = phi;
            assert!((s - p.sin()).abs() <= p.abs().powi(5) / 120.0 + 2e-16 * p.abs());
            assert!((c - p.cos()).abs() <= p.powi(6) / 720.0 + 2.3e-16);
        }
    }
}
