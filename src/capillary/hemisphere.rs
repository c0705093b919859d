//! Hemisphere approximation of a liquid bridge (model.md §3.1): a meniscus circle of radius r = 2γ/s tangent to
//! both spheres; the caps are the triangle angles at the two centres.

use super::triangle::triangle_angles;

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
