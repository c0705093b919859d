//! The meniscus triangle of model.md §3.1 / 3.3: sphere centres A and B at distance d, meniscus-circle centre M with
//! |AM| = R_A + ρ and |BM| = R_B + ρ (ρ = r for the hemisphere, r1 for the toroidal bridge).

/// Area of a triangle with sides `a`, `b`, `c` by Kahan's stable form of Heron's formula (0 if degenerate).
pub fn kahan_area(a: f64, b: f64, c: f64) -> f64 {
    let (mut x, mut y, mut z) = (a, b, c);
    if x < y {
        std::mem::swap(&mut x, &mut y);
    }
    if y < z {
        std::mem::swap(&mut y, &mut z);
    }
    if x < y {
        std::mem::swap(&mut x, &mut y);
    }
    // x >= y >= z; the bracketing is what makes it stable (Kahan, "Miscalculating area and angles").
    let p = (x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z));
    0.25 * p.max(0.0).sqrt()
}

/// Height of M over the side AB: h = 2·area/d (model.md §3.3, the neck radius is h − ρ).
pub fn meniscus_height(ra: f64, rb: f64, d: f64, rho: f64) -> f64 {
    2.0 * kahan_area(ra + rho, rb + rho, d) / d
}

/// The angles at A and at B of the triangle (R_A + ρ, R_B + ρ, d) and its height h over AB, with
/// θ = atan2(h/|AM|, cos θ) (model.md §3.1: no acos, which loses ~1e-12 on small caps).
pub fn triangle_angles(ra: f64, rb: f64, d: f64, rho: f64) -> (f64, f64, f64) {
    let (am, bm) = (ra + rho, rb + rho);
    let h = meniscus_height(ra, rb, d, rho);
    // model.md §3.1: cos θ_A = (|AM|² + d² − |BM|²)/(2·d·|AM|); (|AM|−|BM|)(|AM|+|BM|) = (R_A−R_B)(R_A+R_B+2ρ).
    let diff = (ra - rb) * (ra + rb + 2.0 * rho);
    let cos_a = (d * d + diff) / (2.0 * d * am);
    let cos_b = (d * d - diff) / (2.0 * d * bm);
    let theta_a = (h / am).atan2(cos_a);
    let theta_b = (h / bm).atan2(cos_b);
    (theta_a, theta_b, h)
}

/// A contact angle θ with its cosine and sine, computed once per update (model.md §3.1 with θ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wetting {
    /// θ (rad), 0 ≤ θ < π/2.
    pub theta: f64,
    /// cos θ.
    pub cos: f64,
    /// sin θ.
    pub sin: f64,
}

impl Wetting {
    /// The contact angle `theta` (rad).
    pub fn new(theta: f64) -> Self {
        let (sin, cos) = theta.sin_cos();
        Self { theta, cos, sin }
    }

    /// Perfect wetting, θ = 0: every function then does the operations of the tangent model.
    pub fn perfect(self) -> bool {
        self.theta == 0.0
    }
}

/// |AM| for a circle of radius ρ meeting a sphere of radius R at contact angle θ:
/// |AM|² = R² + ρ² + 2·R·ρ·cos θ (model.md §3.1; R + ρ at θ = 0).
pub fn centre_distance(r: f64, rho: f64, w: Wetting) -> f64 {
    if w.perfect() {
        r + rho
    } else {
        (r * r + rho * rho + 2.0 * r * rho * w.cos).sqrt()
    }
}

/// Height h of M over AB for the circle of radius ρ meeting both spheres at θ (model.md §3.1, 3.3);
/// `meniscus_height` at θ = 0.
pub fn contact_height(ra: f64, rb: f64, d: f64, rho: f64, w: Wetting) -> f64 {
    if w.perfect() {
        return meniscus_height(ra, rb, d, rho);
    }
    let (am, bm) = (centre_distance(ra, rho, w), centre_distance(rb, rho, w));
    2.0 * kahan_area(am, bm, d) / d
}

/// The filling (cap half-)angles δ_A, δ_B and the height h of M over AB for a circle of radius ρ meeting
/// both spheres at contact angle θ (model.md §3.1): δ_A = ∠BAM − ∠MAP, with tan ∠MAP = ρ·sin θ/(R_A + ρ·cos θ).
/// At θ = 0 exactly `triangle_angles`. Angles ≤ 0 mean that the circle meets a sphere on the far side of the
/// axis: no bridge.
pub fn contact_triangle(ra: f64, rb: f64, d: f64, rho: f64, w: Wetting) -> (f64, f64, f64) {
    if w.perfect() {
        return triangle_angles(ra, rb, d, rho);
    }
    let h = contact_height(ra, rb, d, rho, w);
    // model.md §3.1: |AM|² − |BM|² = (R_A − R_B)(R_A + R_B + 2ρ·cos θ), and x_M = (d² + that)/(2d) is the
    // abscissa of M from A along AB (d − x_M from B).
    let diff = (ra - rb) * (ra + rb + 2.0 * rho * w.cos);
    let xa = (d * d + diff) / (2.0 * d);
    let xb = (d * d - diff) / (2.0 * d);
    let (ps, pa, pb) = (rho * w.sin, ra + rho * w.cos, rb + rho * w.cos);
    // δ = α − β with (cos α, sin α) ∝ (x_M, h) and (cos β, sin β) ∝ (R + ρ·cos θ, ρ·sin θ): one atan2 of
    // the rotated vector, no arccos.
    let delta_a = (h * pa - xa * ps).atan2(xa * pa + h * ps);
    let delta_b = (h * pb - xb * ps).atan2(xb * pb + h * ps);
    (delta_a, delta_b, h)
}
