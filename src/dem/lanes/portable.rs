//! The portable lanes: plain arrays of f64, for processors without the x86-64 builds (and, on x86-64,
//! the four-lane type parameter of the narrow build, which it never uses, and the tests).

use super::{Lanes, Real, V3};
use glam::DVec3;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// `N` f64 lanes as a plain array.
#[derive(Debug, Clone, Copy)]
pub struct Fx<const N: usize>([f64; N]);

/// Two lanes.
#[cfg(any(not(target_arch = "x86_64"), test))]
pub type F2 = Fx<2>;
/// Four lanes.
pub type F4 = Fx<4>;

impl<const N: usize> Fx<N> {
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Fx(std::array::from_fn(|l| f(self.0[l], o.0[l])))
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl F2 {
    /// Lanes `a` and `b`.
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
