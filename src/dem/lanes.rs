//! The number types the contact kernel computes in: `f64` for one contact, `F2` for two contacts side by
//! side in the two f64 lanes of an SSE2 register (the baseline of every x86-64 processor), `F4` for four in
//! an AVX register (used only where the processor reports AVX; elsewhere plain arrays of f64). Every lane
//! operation is the correctly rounded IEEE operation of the scalar code and nothing is fused (no FMA), so a
//! contact gets bitwise the same result whichever width, lane, batch, thread or machine computes it.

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

/// Number types holding `N` contacts side by side, with their moves to and from memory.
pub trait Lanes<const N: usize>: Real {
    fn gather(x: [f64; N]) -> Self;
    fn gather3(v: [&DVec3; N]) -> V3<Self>;
    fn scatter3(v: V3<Self>) -> [DVec3; N];
}

impl Lanes<1> for f64 {
    #[inline(always)]
    fn gather(x: [f64; 1]) -> Self {
        x[0]
    }
    #[inline(always)]
    fn gather3(v: [&DVec3; 1]) -> V3<Self> {
        (*v[0]).into()
    }
    #[inline(always)]
    fn scatter3(v: V3<Self>) -> [DVec3; 1] {
        [v.into()]
    }
}

#[cfg(target_arch = "x86_64")]
mod sse2 {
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
        #[inline(always)]
        pub fn new(a: f64, b: f64) -> Self {
            F2(sse2!(_mm_set_pd(b, a)))
        }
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
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{Lanes, Real, SERIES_LIMIT, V3, series};
    use glam::DVec3;
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    /// Calls AVX intrinsics, which take no pointers here.
    macro_rules! avx {
        ($e:expr) => {
            // SAFETY: an `F4` exists only in code that runs after the processor reported AVX (the wide
            // pair pass, entered through `is_x86_feature_detected!("avx")`).
            unsafe { $e }
        };
    }

    /// Four f64 lanes in one AVX register. Only the wide pair pass, which checks for AVX first, makes them.
    #[derive(Debug, Clone, Copy)]
    #[repr(transparent)]
    pub struct F4(__m256d);

    impl F4 {
        #[inline(always)]
        pub fn lanes(self) -> [f64; 4] {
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
}

// Compiled on x86-64 too when testing, so that its lanes are checked against the scalar code everywhere.
#[cfg(any(not(target_arch = "x86_64"), test))]
mod portable {
    use super::{Lanes, Real, V3};
    use glam::DVec3;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    /// `N` f64 lanes as a plain array.
    #[derive(Debug, Clone, Copy)]
    pub struct Fx<const N: usize>([f64; N]);

    pub type F2 = Fx<2>;
    pub type F4 = Fx<4>;

    impl<const N: usize> Fx<N> {
        pub fn lanes(self) -> [f64; N] {
            self.0
        }
        fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
            Fx(std::array::from_fn(|l| f(self.0[l], o.0[l])))
        }
    }

    #[cfg(not(target_arch = "x86_64"))]
    impl F2 {
        pub fn new(a: f64, b: f64) -> Self {
            Fx([a, b])
        }
    }

    impl<const N: usize> Add for Fx<N> {
        type Output = Self;
        fn add(self, o: Self) -> Self {
            self.zip(o, |a, b| a + b)
        }
    }
    impl<const N: usize> Sub for Fx<N> {
        type Output = Self;
        fn sub(self, o: Self) -> Self {
            self.zip(o, |a, b| a - b)
        }
    }
    impl<const N: usize> Mul for Fx<N> {
        type Output = Self;
        fn mul(self, o: Self) -> Self {
            self.zip(o, |a, b| a * b)
        }
    }
    impl<const N: usize> Div for Fx<N> {
        type Output = Self;
        fn div(self, o: Self) -> Self {
            self.zip(o, |a, b| a / b)
        }
    }
    impl<const N: usize> Neg for Fx<N> {
        type Output = Self;
        fn neg(self) -> Self {
            Fx(self.0.map(|a| -a))
        }
    }

    impl<const N: usize> Real for Fx<N> {
        type Mask = [bool; N];
        fn splat(x: f64) -> Self {
            Fx([x; N])
        }
        fn sqrt(self) -> Self {
            Fx(self.0.map(f64::sqrt))
        }
        fn abs(self) -> Self {
            Fx(self.0.map(f64::abs))
        }
        fn gt(self, o: Self) -> [bool; N] {
            std::array::from_fn(|l| self.0[l] > o.0[l])
        }
        fn le(self, o: Self) -> [bool; N] {
            std::array::from_fn(|l| self.0[l] <= o.0[l])
        }
        fn select(m: [bool; N], a: Self, b: Self) -> Self {
            Fx(std::array::from_fn(|l| if m[l] { a.0[l] } else { b.0[l] }))
        }
        fn sin_cos_small(self) -> (Self, Self) {
            let sc = self.0.map(f64::sin_cos_small);
            (Fx(sc.map(|(s, _)| s)), Fx(sc.map(|(_, c)| c)))
        }
    }

    impl<const N: usize> Lanes<N> for Fx<N> {
        fn gather(x: [f64; N]) -> Self {
            Fx(x)
        }
        fn gather3(v: [&DVec3; N]) -> V3<Self> {
            V3 {
                x: Fx(v.map(|p| p.x)),
                y: Fx(v.map(|p| p.y)),
                z: Fx(v.map(|p| p.z)),
            }
        }
        fn scatter3(v: V3<Self>) -> [DVec3; N] {
            std::array::from_fn(|l| DVec3::new(v.x.0[l], v.y.0[l], v.z.0[l]))
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx::F4;
#[cfg(not(target_arch = "x86_64"))]
pub use portable::{F2, F4};
#[cfg(target_arch = "x86_64")]
pub use sse2::F2;

/// Tests set this to run the two-lane kernel where the four-lane one could run.
#[cfg(test)]
pub(crate) static NARROW_ONLY: std::sync::atomic::AtomicBool =
    std::sync::atomic::AtomicBool::new(false);

/// Whether the four-lane kernel may run here (x86-64 with AVX; the portable lanes run anywhere).
#[inline]
pub fn wide_lanes() -> bool {
    #[cfg(test)]
    if NARROW_ONLY.load(std::sync::atomic::Ordering::Relaxed) {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every operation of `T`, lane by lane, against the scalar one on the same values.
    fn same_bits_as_scalar<const N: usize, T: Lanes<N>>(lanes: impl Fn(T) -> [f64; N]) {
        let xs = [0.3, -1.7e-4, 2.5e-3, 1e-300, 7.0, -0.0, 3e-4];
        for shift in 0..xs.len() {
            let a: [f64; N] = std::array::from_fn(|l| xs[(l + shift) % xs.len()]);
            let b: [f64; N] = std::array::from_fn(|l| xs[(3 * l + 2 * shift + 1) % xs.len()]);
            let (p, q) = (T::gather(a), T::gather(b));
            let check = |v: T, f: &dyn Fn(f64, f64) -> f64| {
                let got = lanes(v);
                for l in 0..N {
                    assert_eq!(got[l].to_bits(), f(a[l], b[l]).to_bits(), "lane {l} of {N}");
                }
            };
            check(p + q, &|x, y| x + y);
            check(p - q, &|x, y| x - y);
            check(p * q, &|x, y| x * y);
            check(p / q, &|x, y| x / y);
            check(p.abs().sqrt(), &|x, _| x.abs().sqrt());
            check(-p, &|x, _| -x);
            check(T::select(p.gt(q), p, q), &|x, y| if x > y { x } else { y });
            check(T::select(p.le(q), p, q), &|x, y| if x <= y { x } else { y });
            check(p.sin_cos_small().0, &|x, _| x.sin_cos_small().0);
            check(p.sin_cos_small().1, &|x, _| x.sin_cos_small().1);
            let v: [DVec3; N] = std::array::from_fn(|l| DVec3::new(a[l], b[l], a[l] * b[l]));
            assert_eq!(T::scatter3(T::gather3(v.each_ref())), v);
        }
    }

    #[test]
    fn lanes_give_the_scalar_bits() {
        same_bits_as_scalar::<2, F2>(F2::lanes);
        if wide_lanes() {
            same_bits_as_scalar::<4, F4>(F4::lanes);
        }
        same_bits_as_scalar::<2, portable::F2>(portable::F2::lanes);
        same_bits_as_scalar::<4, portable::F4>(portable::F4::lanes);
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
