//! Per-cap constants and the relation between two caps on one sphere, from half-angle sines only
//! (no acos anywhere, so nearly tangent, nearly concentric and nearly antipodal caps stay accurate).

use glam::DVec3;

use crate::capillary::Cap;

/// Slack on the half-angle sines below which two rims count as tangent (≈ 2e-12 rad of angular gap).
/// A lens, crescent or band thinner than that holds less than ~1e-17·R² of area, so deciding it
/// either way changes nothing measurable, while it keeps every square root below positive.
pub(super) const TOL: f64 = 1e-12;

/// Caps narrower than this (rad) wet less than 1e-18 of πR² and are ignored; caps wider than π minus
/// this leave a hole of that size and count as covering the sphere.
pub(super) const THETA_MIN: f64 = 1e-9;

/// One cap with the constants its rim needs: axis n, cos/sin of θ and θ/2, and a right-handed
/// frame (e1, e2, n) in which rim points are c·n + s·(x·e1 + y·e2).
#[derive(Debug, Clone, Copy)]
pub(super) struct CapGeom {
    pub n: DVec3,
    pub theta: f64,
    pub c: f64,
    pub s: f64,
    pub ch: f64,
    pub sh: f64,
    pub e1: DVec3,
    pub e2: DVec3,
}

impl CapGeom {
    pub fn new(cap: &Cap) -> Self {
        let n = cap.axis.normalize();
        let (sh, ch) = (0.5 * cap.theta).sin_cos();
        // Double-angle forms: accurate to an ulp at every θ.
        let (s, c) = (2.0 * sh * ch, (ch - sh) * (ch + sh));
        let e1 = n.any_orthonormal_vector();
        let e2 = n.cross(e1);
        Self {
            n,
            theta: cap.theta,
            c,
            s,
            ch,
            sh,
            e1,
            e2,
        }
    }

    /// Unit direction, in the rim's frame, of another cap's axis v at angle α from n (the component
    /// along n drops out and leaves length sin α); `inv_sin` = 1/sin α.
    pub fn planar_dir(&self, v: DVec3, inv_sin: f64) -> [f64; 2] {
        let (x, y) = (v.dot(self.e1), v.dot(self.e2));
        // For nearly parallel axes the projection carries relative round-off ~1e-16/α: normalise it
        // by its own length there, so that rim points stay unit vectors.
        let h = if inv_sin < 1e4 {
            inv_sin
        } else {
            1.0 / (x * x + y * y).sqrt()
        };
        [x * h, y * h]
    }
}

/// The four sines of the spherical triangle (n_a, n_b, P) with sides θ_a, θ_b, α, where P is a rim
/// intersection: with σ = (θ_a + θ_b + α)/2, s0 = sin σ, s1 = sin(σ − θ_a), s2 = sin(σ − θ_b),
/// s3 = sin(σ − α). Their signs classify the pair: s3 ≤ 0 disjoint, s2 ≤ 0 a inside b, s1 ≤ 0
/// b inside a, s0 ≤ 0 the two caps cover the sphere; all positive means the rims cross twice.
#[derive(Debug, Clone, Copy)]
pub(super) struct PairSines {
    pub s0: f64,
    pub s1: f64,
    pub s2: f64,
    pub s3: f64,
    /// sin α = 2·sin(α/2)·cos(α/2).
    pub sin_alpha: f64,
}

impl PairSines {
    /// Returns None when the caps are certainly disjoint (cheap cosine test with a wide margin).
    pub fn of(a: &CapGeom, b: &CapGeom) -> Option<Self> {
        let g = a.n.dot(b.n);
        // cos α < cos(θa + θb) − 1e-9 with θa + θb < 3 < π: α exceeds θa + θb by far more than TOL.
        if a.theta + b.theta < 3.0 && g < a.c * b.c - a.s * b.s - 1e-9 {
            return None;
        }
        // Half-angle of α from chord lengths: exact for unit vectors at every angle.
        let sg = 0.5 * (a.n - b.n).length();
        let cg = 0.5 * (a.n + b.n).length();
        let sum_s = a.sh * b.ch + a.ch * b.sh; // sin((θa + θb)/2)
        let sum_c = a.ch * b.ch - a.sh * b.sh; // cos((θa + θb)/2)
        let dif_s = a.sh * b.ch - a.ch * b.sh; // sin((θa − θb)/2)
        let dif_c = a.ch * b.ch + a.sh * b.sh; // cos((θa − θb)/2)
        Some(Self {
            s0: sum_s * cg + sum_c * sg,
            s1: dif_c * sg - dif_s * cg,
            s2: dif_s * cg + dif_c * sg,
            s3: sum_s * cg - sum_c * sg,
            sin_alpha: 2.0 * sg * cg,
        })
    }

    pub fn covers_sphere(&self) -> bool {
        self.s0 <= TOL
    }

    /// Cap a lies inside cap b (up to TOL).
    pub fn a_inside_b(&self) -> bool {
        self.s2 <= TOL
    }

    pub fn b_inside_a(&self) -> bool {
        self.s1 <= TOL
    }

    pub fn disjoint(&self) -> bool {
        self.s3 <= TOL
    }

    /// cos and sin of the half-widths ψ_a, ψ_b of the arc of rim a inside cap b and of rim b inside
    /// cap a (the angles at n_a and n_b of the triangle), by the half-angle formula
    /// tan(ψ_a/2) = sqrt(s1·s3 / (s0·s2)); and 1/sin α. Only for crossing pairs (all four sines
    /// > TOL). The three reciprocals share one division.
    pub fn half_widths(&self) -> ([f64; 2], [f64; 2], f64) {
        let q = (self.s0 * self.s1 * self.s2 * self.s3).sqrt();
        let (da, na) = (self.s0 * self.s2, self.s1 * self.s3);
        let (db, nb) = (self.s0 * self.s1, self.s2 * self.s3);
        let (ta, tb) = (da + na, db + nb);
        let inv = 1.0 / (ta * tb * self.sin_alpha);
        let (ia, ib) = (inv * tb * self.sin_alpha, inv * ta * self.sin_alpha);
        (
            [(da - na) * ia, 2.0 * q * ia],
            [(db - nb) * ib, 2.0 * q * ib],
            inv * ta * tb,
        )
    }
}
