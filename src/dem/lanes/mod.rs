//! The number types the contact kernel computes in, one file per build: `f64` for one contact, `F2` for two
//! contacts side by side in the two f64 lanes of an SSE2 register (`sse2`, the baseline of every x86-64
//! processor), four in an AVX register (`avx`) where the processor reports AVX, and plain arrays of f64
//! (`portable`) elsewhere. Every lane operation is the correctly rounded IEEE operation of the scalar code
//! and nothing is fused (no FMA), so a contact gets bitwise the same result whichever width, lane, batch,
//! thread or machine computes it.
//!
//! The four-lane AVX type cannot be named outside `avx`: code reaches it only as the type parameter that
//! `run_widest` hands to a `LaneWork`, through the build's `#[target_feature]` entry, and only with the
//! proof (`proof::Avx`) that detection returns when the processor has AVX.

#[cfg(target_arch = "x86_64")]
mod avx;
mod portable;
#[cfg(target_arch = "x86_64")]
mod sse2;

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
    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// The correctly rounded square root of each lane.
    fn sqrt(self) -> Self;
    /// |x| of each lane.
    fn abs(self) -> Self;
    /// Lane by lane, `self > other`.
    fn gt(self, other: Self) -> Self::Mask;
    /// Lane by lane, `self <= other`.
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

/// Below this |φ| `sin_cos_small` takes the series.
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
    /// The x components.
    pub x: T,
    /// The y components.
    pub y: T,
    /// The z components.
    pub z: T,
}

impl<T: Real> V3<T> {
    /// `v` in every component.
    #[inline(always)]
    pub fn splat(v: T) -> Self {
        Self { x: v, y: v, z: v }
    }
    /// The dot product, lane by lane.
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// The cross product, lane by lane.
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        Self {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
    /// Every component times `s`.
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
    /// `a` where the mask is true, else `b`, lane by lane.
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
    /// Lane l from `x[l]`.
    fn gather(x: [f64; N]) -> Self;
    /// Lane l of each component from `v[l]`.
    fn gather3(v: [&DVec3; N]) -> V3<Self>;
    /// Lane l of each component into the l-th vector.
    fn scatter3(v: V3<Self>) -> [DVec3; N];
    /// Writes lane l of `a`, then of `b`, as six consecutive f64 at `dst[l]`, lane after lane.
    ///
    /// # Safety
    /// Each `dst[l]` is valid for writes of six f64 (eight-byte aligned), and no other reference reaches them.
    #[inline(always)]
    unsafe fn scatter6(a: V3<Self>, b: V3<Self>, dst: [*mut f64; N]) {
        let (a, b) = (Self::scatter3(a), Self::scatter3(b));
        for l in 0..N {
            // SAFETY: the caller's contract.
            unsafe {
                dst[l].cast::<DVec3>().write(a[l]);
                dst[l].add(3).cast::<DVec3>().write(b[l]);
            }
        }
    }
    /// At `dst[l]`, lane after lane (two lanes may share a place): the first three f64 minus lane l of
    /// `a`, the next three plus lane l of `b`.
    ///
    /// # Safety
    /// As `scatter6`, for reads and writes.
    #[inline(always)]
    unsafe fn sub_add6(a: V3<Self>, b: V3<Self>, dst: [*mut f64; N]) {
        let (a, b) = (Self::scatter3(a), Self::scatter3(b));
        for l in 0..N {
            // SAFETY: the caller's contract.
            unsafe {
                *dst[l].cast::<DVec3>() -= a[l];
                *dst[l].add(3).cast::<DVec3>() += b[l];
            }
        }
    }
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

#[cfg(not(target_arch = "x86_64"))]
pub use portable::F2;
#[cfg(target_arch = "x86_64")]
pub use sse2::F2;

/// Tests set this to run the two-lane kernel where the four-lane one could run.
#[cfg(test)]
pub(crate) static NARROW_ONLY: std::sync::atomic::AtomicBool =
    std::sync::atomic::AtomicBool::new(false);

/// The proof of AVX: the only place where it is made, and only after the processor reported AVX.
#[cfg(target_arch = "x86_64")]
mod proof {
    /// A value is the proof that this processor runs AVX.
    #[derive(Debug, Clone, Copy)]
    pub(crate) struct Avx {
        _detected: (),
    }

    /// The proof, if this processor runs AVX (and a test has not asked for the narrow lanes).
    #[inline]
    pub(crate) fn detect() -> Option<Avx> {
        #[cfg(test)]
        if super::NARROW_ONLY.load(std::sync::atomic::Ordering::Relaxed) {
            return None;
        }
        std::arch::is_x86_feature_detected!("avx").then_some(Avx { _detected: () })
    }
}

/// Contact work generic over the lanes of a build.
pub(crate) trait LaneWork {
    /// What the work returns.
    type Output;
    /// Does the work with `Q` as the four-lane type if `WIDE` (the build has one; else `Q` is not to be
    /// used), `F2` as the two-lane type and `f64`. Should be `#[inline(always)]`, so that it is compiled into
    /// the build's entry with the build's instruction set.
    fn run<Q: Lanes<4>, const WIDE: bool>(self) -> Self::Output;
}

/// Runs `work` with the widest lanes this processor has: the AVX build (through its `#[target_feature]`
/// entry) where the processor reports AVX, else the two-lane SSE2 build; elsewhere than x86-64 the
/// portable lanes.
#[inline]
pub(crate) fn run_widest<W: LaneWork>(work: W) -> W::Output {
    #[cfg(target_arch = "x86_64")]
    match proof::detect() {
        Some(avx) => avx::enter(avx, work),
        None => work.run::<portable::F4, false>(),
    }
    #[cfg(not(target_arch = "x86_64"))]
    work.run::<portable::F4, true>()
}

/// Whether the four-lane kernel runs here (x86-64 with AVX; the portable lanes run anywhere).
#[inline]
pub fn wide_lanes() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        proof::detect().is_some()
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
    fn same_bits_as_scalar<const N: usize, T: Lanes<N>>() {
        let lanes = |v: T| T::scatter3(V3::splat(v)).map(|d| d.x);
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
            let w: [DVec3; N] = std::array::from_fn(|l| DVec3::new(b[l], -a[l], a[l] - b[l]));
            let (va, vw) = (T::gather3(v.each_ref()), T::gather3(w.each_ref()));
            let mut six = [[0.0f64; 6]; N];
            // SAFETY: six f64 at each pointer.
            unsafe { T::scatter6(va, vw, six.each_mut().map(|s| s.as_mut_ptr())) };
            for l in 0..N {
                let (p, q) = (v[l].to_array(), w[l].to_array());
                assert_eq!(
                    six[l],
                    [p[0], p[1], p[2], q[0], q[1], q[2]],
                    "lane {l} of {N}"
                );
            }
            // Every lane on one place: each lane sees the earlier lanes' sums.
            let mut got = [1.5f64, -2.0, 0.0, 3.0, -0.0, 7.0];
            let mut want = [DVec3::new(1.5, -2.0, 0.0), DVec3::new(3.0, -0.0, 7.0)];
            let at = got.as_mut_ptr();
            // SAFETY: six f64 at the pointer, reached by no reference meanwhile.
            unsafe { T::sub_add6(va, vw, [at; N]) };
            for l in 0..N {
                want[0] -= v[l];
                want[1] += w[l];
            }
            let want = [want[0].to_array(), want[1].to_array()].concat();
            assert_eq!(
                got.map(f64::to_bits).to_vec(),
                want.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
        }
    }

    /// `same_bits_as_scalar` on the widest build's four lanes.
    struct WideBits;

    impl LaneWork for WideBits {
        type Output = bool;
        fn run<Q: Lanes<4>, const WIDE: bool>(self) -> bool {
            if WIDE {
                same_bits_as_scalar::<4, Q>();
            }
            WIDE
        }
    }

    #[test]
    fn lanes_give_the_scalar_bits() {
        same_bits_as_scalar::<2, F2>();
        assert_eq!(run_widest(WideBits), wide_lanes());
        same_bits_as_scalar::<2, portable::F2>();
        same_bits_as_scalar::<4, portable::F4>();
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
