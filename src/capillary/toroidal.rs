//! Toroidal (Fisher) approximation of a pendular bridge (SPEC 3.3): a meridian circle of radius r1 tangent to
//! both spheres, neck radius r2 = h(r1) − r1, and Young–Laplace s = γ·(1/r1 − 1/r2) (the printed eq. 2 has "+").

use super::hemisphere::BridgeGeometry;
use super::triangle::{meniscus_height, triangle_angles};

/// Everything about the toroidal roots of one pair at one suction (SPEC 3.3), radii in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToroidalRoots {
    /// The interval (r1_lo, r1_hi) where h(r1) > 2·r1, i.e. s > 0 (the paper's A.7/A.8); r1_lo ≤ 0 for
    /// touching or overlapping spheres, where the real lower bound is 0.
    pub r1_lo: f64,
    pub r1_hi: f64,
    /// Largest suction with a root, γ·max κ (Pa); infinite for touching or overlapping spheres.
    pub s_max: f64,
    /// The larger (stable) root, if any.
    pub stable: Option<f64>,
    /// The smaller (unstable, thin-necked) root of separated spheres, if any.
    pub unstable: Option<f64>,
}

/// κ(r1) = 1/r1 − 1/(h(r1) − r1): Young–Laplace curvature, so that s = γ·κ at a root (SPEC 3.3).
pub fn toroidal_curvature(ra: f64, rb: f64, d: f64, r1: f64) -> f64 {
    1.0 / r1 - 1.0 / (meniscus_height(ra, rb, d, r1) - r1)
}

/// Bisection of `f` on [a, b] with f(a) > 0 ≥ f(b), to full precision (bracket width ≤ 4ε·|root|).
fn bisect(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> f64 {
    loop {
        let m = 0.5 * (a + b);
        if m <= a.min(b) || m >= a.max(b) || (b - a).abs() <= 4.0 * f64::EPSILON * m.abs() {
            return m;
        }
        if f(m) > 0.0 { a = m } else { b = m }
    }
}

/// Golden-section search for the maximum of a unimodal `f` on [a, b]; returns (argmax, max).
fn golden_max(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    // κ is smooth at its maximum, so a bracket of 1e-10 relative gives κ_max to ~1e-20 relative.
    while (b - a) > 1e-10 * b.abs() {
        if f1 >= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
    }
    if f1 >= f2 { (x1, f1) } else { (x2, f2) }
}

/// The roots of s = γ·κ(r1) for spheres `ra`, `rb` at centre distance `d` (SPEC 3.3). `None` when no
/// positive-suction toroidal bridge exists at any suction (3d² ≥ 4S² − D², far-separated spheres).
pub fn toroidal_roots(ra: f64, rb: f64, d: f64, suction: f64, gamma: f64) -> Option<ToroidalRoots> {
    let (s_sum, s_diff) = (ra + rb, ra - rb);
    let gap = d - ra - rb;
    let dd = (d - s_diff) * (d + s_diff); // d² − D² > 0 for non-nested spheres
    let q = 4.0 * s_sum * s_sum - 3.0 * d * d - s_diff * s_diff;
    if q <= 0.0 || dd <= 0.0 {
        return None;
    }
    // SPEC 3.3 / reference D4: roots of h(r1) = 2·r1, the lower one by Vieta to avoid cancellation.
    let denom = 2.0 * (3.0 * d * d + s_diff * s_diff);
    let r1_hi = (s_sum * dd + d * (dd * q).sqrt()) / denom;
    let r1_lo = gap * (s_sum + d) * dd / (2.0 * denom * r1_hi);
    let k = suction / gamma;
    let f = |r1: f64| toroidal_curvature(ra, rb, d, r1) - k;
    if gap <= 0.0 {
        // Touching or overlapping: κ falls from +∞ to 0 on (0, r1_hi), exactly one root.
        let b = r1_hi.min(1.0 / k);
        let mut a = 1e-3 * b;
        while f(a) <= 0.0 && a > 1e-12 * b {
            a *= 1e-3;
        }
        let stable = (f(a) > 0.0).then(|| bisect(a, b, f));
        return Some(ToroidalRoots {
            r1_lo,
            r1_hi,
            s_max: f64::INFINITY,
            stable,
            unstable: None,
        });
    }
    // Separated: κ = 0 at both ends, positive and unimodal between: two roots below γ·κ_max, none above.
    let (x_max, kappa_max) = golden_max(r1_lo, r1_hi, |r1| toroidal_curvature(ra, rb, d, r1));
    let (stable, unstable) = if kappa_max >= k {
        (Some(bisect(x_max, r1_hi, f)), Some(bisect(x_max, r1_lo, f)))
    } else {
        (None, None)
    };
    Some(ToroidalRoots {
        r1_lo,
        r1_hi,
        s_max: gamma * kappa_max,
        stable,
        unstable,
    })
}

/// The stable toroidal bridge (larger root) and its caps: the angles at A and B of the triangle
/// (R_A + r1, R_B + r1, d) (SPEC 3.3). `None` when no root exists (the bridge has ruptured).
pub fn toroidal_bridge(
    ra: f64,
    rb: f64,
    d: f64,
    suction: f64,
    gamma: f64,
) -> Option<BridgeGeometry> {
    let r1 = toroidal_roots(ra, rb, d, suction, gamma)?.stable?;
    let (theta_a, theta_b, h) = triangle_angles(ra, rb, d, r1);
    Some(BridgeGeometry {
        theta_a,
        theta_b,
        r1,
        r2: h - r1,
    })
}
