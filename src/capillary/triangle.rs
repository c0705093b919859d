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
