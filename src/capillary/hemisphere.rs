//! Hemisphere approximation of a liquid bridge (model.md §3.1): a meniscus circle of radius r = 2γ/s tangent to
//! both spheres; the caps are the triangle angles at the two centres.

use super::triangle::{Wetting, centre_distance, contact_triangle, triangle_angles};

/// Cap geometry of one bridge: half-angles on A and on B (rad), meridian radius r1 (m) and neck radius
/// r2 = h(r1) − r1 (m; negative for hemisphere geometry whose meniscus centre lies below r1 over the axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BridgeGeometry {
    /// Cap half-angle on A (rad).
    pub theta_a: f64,
    /// Cap half-angle on B (rad).
    pub theta_b: f64,
    /// Meridian radius r1 (m).
    pub r1: f64,
    /// Neck radius r2 = h(r1) − r1 (m).
    pub r2: f64,
}

/// Meniscus radius r = 2γ/s of the hemisphere approximation (model.md §3.1, from s = γ(1/r + 1/r)).
pub fn meniscus_radius(suction: f64, gamma: f64) -> f64 {
    2.0 * gamma / suction
}

/// Whether spheres of radii `ra`, `rb` at centre distance `d` carry a bridge: gap d − R_A − R_B < 2r (model.md §3.1).
pub fn has_bridge(ra: f64, rb: f64, d: f64, r: f64) -> bool {
    d - ra - rb < 2.0 * r
}

/// Hemisphere caps of the pair (model.md §3.1): θ_A is the angle at A of the triangle (R_A + r, R_B + r, d) and
/// θ_B the angle at B (the printed eqs. A.2/A.3 swap them). `None` when the gap is not below 2r.
/// The caller guarantees d > |R_A − R_B| (no sphere inside the other).
pub fn hemisphere_caps(ra: f64, rb: f64, d: f64, r: f64) -> Option<BridgeGeometry> {
    if !has_bridge(ra, rb, d, r) {
        return None;
    }
    let (theta_a, theta_b, h) = triangle_angles(ra, rb, d, r);
    Some(BridgeGeometry {
        theta_a,
        theta_b,
        r1: r,
        r2: h - r,
    })
}

/// Hemisphere caps with contact angle `contact_angle` θ (rad, 0 ≤ θ < π/2; model.md §3.1): the meniscus circle
/// of radius r meets each sphere at θ, |AM|² = R_A² + r² + 2·R_A·r·cos θ, and each cap's half-angle is the
/// angle at its centre between the axis and the rim point P on the side of the axis. A bridge exists when the
/// triangle (|AM|, |BM|, d) exists and both rims lie off the axis (δ_A, δ_B > 0); at θ = 0 this is
/// `hemisphere_caps` exactly. The caller guarantees d > |R_A − R_B|.
pub fn hemisphere_caps_angle(
    ra: f64,
    rb: f64,
    d: f64,
    r: f64,
    contact_angle: f64,
) -> Option<BridgeGeometry> {
    hemisphere_caps_wetting(ra, rb, d, r, Wetting::new(contact_angle))
}

/// `hemisphere_caps_angle` with θ's cosine and sine given.
pub(crate) fn hemisphere_caps_wetting(
    ra: f64,
    rb: f64,
    d: f64,
    r: f64,
    w: Wetting,
) -> Option<BridgeGeometry> {
    if w.perfect() {
        return hemisphere_caps(ra, rb, d, r);
    }
    // model.md §3.1: the circle fits between the spheres iff d < |AM| + |BM|.
    if d >= centre_distance(ra, r, w) + centre_distance(rb, r, w) {
        return None;
    }
    let (theta_a, theta_b, h) = contact_triangle(ra, rb, d, r, w);
    (theta_a > 0.0 && theta_b > 0.0).then_some(BridgeGeometry {
        theta_a,
        theta_b,
        r1: r,
        r2: h - r,
    })
}
