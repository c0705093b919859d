//! A 3×3 tensor stored row-major (`t[i][j]`), written to JSON as nested arrays.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A 3×3 tensor, row-major: `.0[i][j]` is the ij component.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Tensor3(pub [[f64; 3]; 3]);

impl Tensor3 {
    /// The zero tensor.
    pub const ZERO: Tensor3 = Tensor3([[0.0; 3]; 3]);

    /// The identity I.
    pub fn identity() -> Self {
        Self::diagonal([1.0; 3])
    }

    /// The diagonal tensor with diagonal `d`.
    pub fn diagonal(d: [f64; 3]) -> Self {
        let mut t = Self::ZERO;
        for (k, v) in d.into_iter().enumerate() {
            t.0[k][k] = v;
        }
        t
    }

    /// The dyad a ⊗ b: (a ⊗ b)_ij = a_i·b_j.
    pub fn outer(a: DVec3, b: DVec3) -> Self {
        let (a, b) = (a.to_array(), b.to_array());
        Self(std::array::from_fn(|i| {
            std::array::from_fn(|j| a[i] * b[j])
        }))
    }

    /// self += a ⊗ b.
    #[inline]
    pub fn add_outer(&mut self, a: DVec3, b: DVec3) {
        let (a, b) = (a.to_array(), b.to_array());
        for (row, ai) in self.0.iter_mut().zip(a) {
            for (v, bj) in row.iter_mut().zip(b) {
                *v += ai * bj;
            }
        }
    }

    /// Component ij.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.0[i][j]
    }

    /// Trace t_11 + t_22 + t_33.
    pub fn trace(&self) -> f64 {
        self.0[0][0] + self.0[1][1] + self.0[2][2]
    }

    /// Mean (isotropic) part tr/3.
    pub fn mean(&self) -> f64 {
        self.trace() / 3.0
    }

    /// The transpose.
    pub fn transpose(&self) -> Self {
        let mut t = Self::ZERO;
        for i in 0..3 {
            for j in 0..3 {
                t.0[i][j] = self.0[j][i];
            }
        }
        t
    }

    /// Every component times `k`.
    pub fn scale(&self, k: f64) -> Self {
        self.map(|v| v * k)
    }

    /// `f` applied to every component.
    pub fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        let mut t = *self;
        for row in &mut t.0 {
            for v in row {
                *v = f(*v);
            }
        }
        t
    }

    /// Component-wise sum.
    pub fn add(&self, o: &Self) -> Self {
        let mut t = *self;
        for i in 0..3 {
            for j in 0..3 {
                t.0[i][j] += o.0[i][j];
            }
        }
        t
    }

    /// Component-wise difference self − o.
    pub fn sub(&self, o: &Self) -> Self {
        self.add(&o.scale(-1.0))
    }

    /// Symmetric part (t + tᵀ)/2.
    pub fn symmetric(&self) -> Self {
        self.add(&self.transpose()).scale(0.5)
    }

    /// Antisymmetric part (t − tᵀ)/2.
    pub fn antisymmetric(&self) -> Self {
        self.sub(&self.transpose()).scale(0.5)
    }

    /// Deviatoric part: self − (tr/3)·I.
    pub fn deviator(&self) -> Self {
        self.sub(&Self::identity().scale(self.mean()))
    }

    /// Double contraction a:b.
    pub fn ddot(&self, o: &Self) -> f64 {
        let mut s = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                s += self.0[i][j] * o.0[i][j];
            }
        }
        s
    }

    /// Frobenius norm √(t:t).
    pub fn frobenius(&self) -> f64 {
        self.ddot(self).sqrt()
    }

    /// Von Mises equivalent deviator q = sqrt(3/2 · s:s) of the symmetric part (= σ1 − σ3 for an
    /// axisymmetric state).
    pub fn von_mises(&self) -> f64 {
        let s = self.symmetric().deviator();
        (1.5 * s.ddot(&s)).sqrt()
    }

    /// The diagonal components.
    pub fn diag(&self) -> [f64; 3] {
        [self.0[0][0], self.0[1][1], self.0[2][2]]
    }

    /// Largest |component|.
    pub fn max_abs(&self) -> f64 {
        self.0.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()))
    }
}
