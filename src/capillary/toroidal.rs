//! Toroidal (Fisher) approximation of a pendular bridge (model.md §3.3): a meridian circle of radius r1 tangent to
//! both spheres, neck radius r2 = h(r1) − r1, and Young–Laplace s = γ·(1/r1 − 1/r2) (the printed eq. 2 has "+").

use super::hemisphere::BridgeGeometry;
use super::triangle::{
    Wetting, centre_distance, contact_height, contact_triangle, kahan_area, meniscus_height,
};
use std::f64::consts::{FRAC_PI_2, PI};

/// Everything about the toroidal roots of one pair at one suction (model.md §3.3), radii in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToroidalRoots {
    /// The interval (r1_lo, r1_hi) where h(r1) > 2·r1, i.e. s > 0 (the paper's A.7/A.8); r1_lo ≤ 0 for
    /// touching or overlapping spheres, where the real lower bound is 0.
    pub r1_lo: f64,
    /// Upper end of that interval (m).
    pub r1_hi: f64,
    /// Largest suction with a root, γ·max κ (Pa); infinite for touching or overlapping spheres.
    pub s_max: f64,
    /// The larger (stable) root, if any.
    pub stable: Option<f64>,
    /// The smaller (unstable, thin-necked) root of separated spheres, if any.
    pub unstable: Option<f64>,
}

/// κ(r1) = 1/r1 − 1/(h(r1) − r1): Young–Laplace curvature, so that s = γ·κ at a root (model.md §3.3).
pub fn toroidal_curvature(ra: f64, rb: f64, d: f64, r1: f64) -> f64 {
    1.0 / r1 - 1.0 / (meniscus_height(ra, rb, d, r1) - r1)
}

/// κ(r1) with contact angle `contact_angle` θ (rad): h(r1) from the triangle (|AM|, |BM|, d) with
/// |AM|² = R_A² + r1² + 2R_A·r1·cos θ (model.md §3.3); at θ = 0 exactly `toroidal_curvature`.
pub fn toroidal_curvature_angle(ra: f64, rb: f64, d: f64, r1: f64, contact_angle: f64) -> f64 {
    curvature(ra, rb, d, r1, Wetting::new(contact_angle))
}

/// κ(r1) for `w`.
fn curvature(ra: f64, rb: f64, d: f64, r1: f64, w: Wetting) -> f64 {
    1.0 / r1 - 1.0 / (contact_height(ra, rb, d, r1, w) - r1)
}

/// κ(r1) (the operations of `toroidal_curvature`, with the area kept for the slope) and
/// dκ/dr1 = −1/r1² + (h′ − 1)/(h − r1)², with h = 2A/d and Heron's 16A² = P·Q1·Q2·Q3 over the
/// triangle (R_A + r1, R_B + r1, d), where Q1 = R_B − R_A + d and Q2 = R_A − R_B + d do not depend on r1 and
/// P, Q3 grow by 2 per unit r1, so A′ = Q1·Q2·(P + Q3)/(16A) (model.md §3.3).
fn curvature_and_slope(ra: f64, rb: f64, d: f64, r1: f64, w: Wetting) -> (f64, f64) {
    if !w.perfect() {
        return curvature_and_slope_wetting(ra, rb, d, r1, w);
    }
    let area = kahan_area(ra + r1, rb + r1, d);
    let h = 2.0 * area / d;
    let kappa = 1.0 / r1 - 1.0 / (h - r1);
    let (p, q3) = (ra + rb + 2.0 * r1 + d, ra + rb + 2.0 * r1 - d);
    let (q1, q2) = (rb - ra + d, ra - rb + d);
    let dh = 2.0 * (q1 * q2 * (p + q3) / (16.0 * area)) / d;
    let slope = -1.0 / (r1 * r1) + (dh - 1.0) / ((h - r1) * (h - r1));
    (kappa, slope)
}

/// `curvature_and_slope` with contact angle θ > 0 (model.md §3.3): the sides are |AM|² = a = R_A² + r1² +
/// 2R_A·r1·cos θ and |BM|² = b likewise, and Heron's 16A² = −(a − b)² + 2d²(a + b) − d⁴ with
/// a − b = (R_A − R_B)(R_A + R_B + 2r1·cos θ) gives
/// A′ = [d²·(2r1 + cos θ·(R_A + R_B)) − (R_A − R_B)²·cos θ·(R_A + R_B + 2r1·cos θ)]/(8A).
fn curvature_and_slope_wetting(ra: f64, rb: f64, d: f64, r1: f64, w: Wetting) -> (f64, f64) {
    let c = w.cos;
    let area = kahan_area(centre_distance(ra, r1, w), centre_distance(rb, r1, w), d);
    let h = 2.0 * area / d;
    let kappa = 1.0 / r1 - 1.0 / (h - r1);
    let (s_sum, s_diff) = (ra + rb, ra - rb);
    let da = (d * d * (2.0 * r1 + c * s_sum) - s_diff * s_diff * c * (s_sum + 2.0 * r1 * c))
        / (8.0 * area);
    let dh = 2.0 * da / d;
    let slope = -1.0 / (r1 * r1) + (dh - 1.0) / ((h - r1) * (h - r1));
    (kappa, slope)
}

/// Root of f = κ − k between `lo` (f > 0) and `hi` (f < 0), exactly one root between them, by Newton's
/// method from `x`, a step that would leave the bracket or not halve |f| being a bisection instead; to full
/// precision: it stops when a step or the bracket is at most 4ε·|root| (model.md §3.3).
fn newton_root(
    (ra, rb, d, w): (f64, f64, f64, Wetting),
    k: f64,
    (mut lo, mut hi): (f64, f64),
    mut x: f64,
) -> f64 {
    // The last two steps' lengths.
    let (mut dx, mut dx_before) = ((hi - lo).abs(), (hi - lo).abs());
    for _ in 0..200 {
        let (kappa, slope) = curvature_and_slope(ra, rb, d, x, w);
        let fx = kappa - k;
        if fx == 0.0 {
            return x;
        }
        if fx > 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let step = fx / slope;
        let next = x - step;
        let inside = (next - lo) * (next - hi) < 0.0;
        let limit = dx_before;
        dx_before = dx;
        if inside && step.is_finite() && (2.0 * step).abs() <= limit {
            dx = step.abs();
            x = next;
        } else {
            dx = 0.5 * (hi - lo).abs();
            x = 0.5 * (lo + hi);
        }
        let tol = 4.0 * f64::EPSILON * x.abs();
        if dx <= tol || (hi - lo).abs() <= tol {
            return x;
        }
    }
    x
}

/// Root of `f` bracketed by a and b (f(a), f(b) of opposite signs) by Brent's method, to full precision:
/// it stops when the bracket is at most 4ε·|root| wide (model.md §3.3).
fn brent(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, mut fa: f64, mut fb: f64) -> f64 {
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    for _ in 0..300 {
        if (fb > 0.0) == (fc > 0.0) {
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, b, c) = (b, c, b);
            (fa, fb, fc) = (fb, fc, fb);
        }
        let tol = 2.0 * f64::EPSILON * b.abs();
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            // Inverse quadratic interpolation (secant when only two points differ).
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let (qq, r) = (fa / fc, fb / fc);
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b);
    }
    b
}

/// Relative tolerance on the location of the maximum of κ: about 2√ε, the finest that function values
/// resolve (κ is smooth at its maximum, so κ there is then known to ~1e-15 relative).
const MAX_TOL: f64 = 3e-8;

/// The maximum of a smooth unimodal `g` on [a, b] by Brent's method for a minimum (of −g): parabolic
/// interpolation through the three best points, golden-section steps where a parabola is not trusted, until
/// the maximum is located to MAX_TOL relative. Stops early, returning the point, as soon as g exceeds
/// `stop`.
fn brent_max(mut a: f64, mut b: f64, stop: f64, g: impl Fn(f64) -> f64) -> (f64, f64) {
    // (3 − √5)/2: the golden-section fraction.
    const GOLD: f64 = 0.381_966_011_250_105_1;
    let mut x = a + GOLD * (b - a);
    let gx = g(x);
    if gx > stop {
        return (x, gx);
    }
    // Minimise f = −g: x the best point, w the second best, v the previous w.
    let (mut w, mut v) = (x, x);
    let (mut fx, mut fw, mut fv) = (-gx, -gx, -gx);
    // d: the last step; e: the step before it (a parabola must shrink the step to be accepted).
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..200 {
        let xm = 0.5 * (a + b);
        let tol1 = MAX_TOL * x.abs() + f64::MIN_POSITIVE;
        let tol2 = 2.0 * tol1;
        if (x - xm).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut parabolic = false;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let q0 = (x - v) * (fx - fw);
            let mut p = (x - v) * q0 - (x - w) * r;
            let mut q = 2.0 * (q0 - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                // Never evaluate within tol2 of an end of the bracket.
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(xm - x);
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x >= xm { a - x } else { b - x };
            d = GOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let gu = g(u);
        if gu > stop {
            return (u, gu);
        }
        let fu = -gu;
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, -fx)
}

/// The interval (r1_lo, r1_hi) where h(r1) > 2·r1 (reference D4: roots of h = 2·r1, the lower by Vieta to
/// avoid cancellation); `None` when it is empty (3d² ≥ 4S² − D²: no positive-suction bridge at any suction).
fn r1_bounds(ra: f64, rb: f64, d: f64, w: Wetting) -> Option<(f64, f64)> {
    if !w.perfect() {
        return r1_bounds_wetting(ra, rb, d, w.cos);
    }
    let (s_sum, s_diff) = (ra + rb, ra - rb);
    let dd = (d - s_diff) * (d + s_diff); // d² − D² > 0 for non-nested spheres
    let q = 4.0 * s_sum * s_sum - 3.0 * d * d - s_diff * s_diff;
    if q <= 0.0 || dd <= 0.0 {
        return None;
    }
    let denom = 2.0 * (3.0 * d * d + s_diff * s_diff);
    let r1_hi = (s_sum * dd + d * (dd * q).sqrt()) / denom;
    let r1_lo = (d - s_sum) * (s_sum + d) * dd / (2.0 * denom * r1_hi);
    Some((r1_lo, r1_hi))
}

/// `r1_bounds` with c = cos θ < 1 (model.md §3.3): h = 2·r1 is, with Heron's formula over the sides
/// |AM|² = R_A² + r1² + 2R_A·r1·c, |BM|² likewise, the quadratic
/// 4(3d² + c²D²)·r1² − 4c·S·(d² − D²)·r1 − (d² − D²)(S² − d²) = 0 (S = R_A + R_B, D = R_A − R_B), whose
/// discriminant is 16·d²·(d² − D²)·q with q = (3 + c²)S² − 3d² − c²D²; at c = 1 the roots of the tangent model.
fn r1_bounds_wetting(ra: f64, rb: f64, d: f64, c: f64) -> Option<(f64, f64)> {
    let (s_sum, s_diff) = (ra + rb, ra - rb);
    let dd = (d - s_diff) * (d + s_diff);
    let cd2 = c * c * s_diff * s_diff;
    let q = (3.0 + c * c) * s_sum * s_sum - 3.0 * d * d - cd2;
    if q <= 0.0 || dd <= 0.0 {
        return None;
    }
    let denom = 2.0 * (3.0 * d * d + cd2);
    let r1_hi = (c * s_sum * dd + d * (dd * q).sqrt()) / denom;
    let r1_lo = (d - s_sum) * (s_sum + d) * dd / (2.0 * denom * r1_hi);
    Some((r1_lo, r1_hi))
}

/// A point a with f(a) > 0 left of the stable root for touching or overlapping spheres, where κ falls from
/// +∞ to 0 on (0, r1_hi): κ − k changes sign once on (0, b].
fn touching_bracket(f: impl Fn(f64) -> f64, b: f64) -> Option<(f64, f64)> {
    let mut a = 1e-3 * b;
    let mut fa = f(a);
    while fa <= 0.0 && a > 1e-12 * b {
        a *= 1e-3;
        fa = f(a);
    }
    (fa > 0.0).then_some((a, fa))
}

/// The larger root of κ(r1) = k on (r1_lo, r1_hi), if any.
fn stable_root(
    (ra, rb, d, w): (f64, f64, f64, Wetting),
    k: f64,
    (r1_lo, r1_hi): (f64, f64),
) -> Option<f64> {
    let f = |r1: f64| curvature(ra, rb, d, r1, w) - k;
    if d - ra - rb <= 0.0 {
        // Touching or overlapping: κ falls from +∞ to 0, one root for every s > 0.
        let b = r1_hi.min(1.0 / k);
        let (a, _) = touching_bracket(f, b)?;
        return Some(newton_root((ra, rb, d, w), k, (a, b), b));
    }
    // Separated: κ = 0 at both ends, positive and unimodal between. Any point with κ > k starts a bracket
    // of the larger root (exactly one root lies between it and r1_hi, on the falling branch), so the
    // maximum search stops at the first such point; no such point means no root (ruptured).
    let (x, kx) = brent_max(r1_lo, r1_hi, k, |r1| curvature(ra, rb, d, r1, w));
    if kx < k {
        return None;
    }
    Some(newton_root((ra, rb, d, w), k, (x, r1_hi), x))
}

/// The roots of s = γ·κ(r1) for spheres `ra`, `rb` at centre distance `d` (model.md §3.3), with the rupture
/// suction. `None` when no positive-suction toroidal bridge exists at any suction.
pub fn toroidal_roots(ra: f64, rb: f64, d: f64, suction: f64, gamma: f64) -> Option<ToroidalRoots> {
    toroidal_roots_angle(ra, rb, d, suction, gamma, 0.0)
}

/// `toroidal_roots` with contact angle `contact_angle` θ (rad): the meridian circle meets both spheres at θ
/// (model.md §3.3); at θ = 0 exactly `toroidal_roots`.
pub fn toroidal_roots_angle(
    ra: f64,
    rb: f64,
    d: f64,
    suction: f64,
    gamma: f64,
    contact_angle: f64,
) -> Option<ToroidalRoots> {
    let w = Wetting::new(contact_angle);
    let bounds = r1_bounds(ra, rb, d, w)?;
    let (r1_lo, r1_hi) = bounds;
    let k = suction / gamma;
    let stable = stable_root((ra, rb, d, w), k, bounds);
    if d - ra - rb <= 0.0 {
        return Some(ToroidalRoots {
            r1_lo,
            r1_hi,
            s_max: f64::INFINITY,
            stable,
            unstable: None,
        });
    }
    let f = |r1: f64| curvature(ra, rb, d, r1, w) - k;
    let kappa = |r1: f64| curvature(ra, rb, d, r1, w);
    let (x_max, kappa_max) = brent_max(r1_lo, r1_hi, f64::INFINITY, kappa);
    let unstable = stable.and_then(|_| {
        let fm = kappa_max - k;
        (fm >= 0.0).then(|| brent(f, r1_lo, x_max, f(r1_lo), fm))
    });
    Some(ToroidalRoots {
        r1_lo,
        r1_hi,
        s_max: gamma * kappa_max,
        stable,
        unstable,
    })
}

/// The stable toroidal bridge (larger root) and its caps: the angles at A and B of the triangle
/// (R_A + r1, R_B + r1, d) (model.md §3.3). `None` when no root exists (the bridge has ruptured).
pub fn toroidal_bridge(
    ra: f64,
    rb: f64,
    d: f64,
    suction: f64,
    gamma: f64,
) -> Option<BridgeGeometry> {
    toroidal_bridge_wetting(ra, rb, d, suction, gamma, Wetting::new(0.0))
}

/// The stable toroidal bridge with contact angle `contact_angle` θ (rad; model.md §3.3): filling angles as for
/// the hemisphere caps with r1 for r (model.md §3.1). `None` when no root exists or a rim would lie on the far
/// side of the axis (ruptured). At θ = 0 exactly `toroidal_bridge`.
pub fn toroidal_bridge_angle(
    ra: f64,
    rb: f64,
    d: f64,
    suction: f64,
    gamma: f64,
    contact_angle: f64,
) -> Option<BridgeGeometry> {
    toroidal_bridge_wetting(ra, rb, d, suction, gamma, Wetting::new(contact_angle))
}

/// `toroidal_bridge_angle` with θ's cosine and sine given.
pub(crate) fn toroidal_bridge_wetting(
    ra: f64,
    rb: f64,
    d: f64,
    suction: f64,
    gamma: f64,
    w: Wetting,
) -> Option<BridgeGeometry> {
    let r1 = stable_root((ra, rb, d, w), suction / gamma, r1_bounds(ra, rb, d, w)?)?;
    let (theta_a, theta_b, h) = contact_triangle(ra, rb, d, r1, w);
    (w.perfect() || (theta_a > 0.0 && theta_b > 0.0)).then_some(BridgeGeometry {
        theta_a,
        theta_b,
        r1,
        r2: h - r1,
    })
}

/// The liquid volume of a toroidal bridge `geo` between spheres `ra`, `rb` at centre distance `d` with contact
/// angle `contact_angle` θ (rad; model.md §3.3, volume): the solid of revolution under the meniscus arc
/// between the two rims, less the parts of the spheres in that slab (their union: beyond the radical plane
/// x₀ the other sphere is the outer one). With A at x = 0, the arc is x = x_M + r1·sin φ, y = h − r1·cos φ for
/// φ from δ_A + θ − π/2 to π/2 − δ_B − θ, so that
/// V_rev = π·r1·[h²·sin φ − h·r1·(φ + sin φ·cos φ) + r1²·(sin φ − sin³φ/3)] between them.
pub fn toroidal_volume(ra: f64, rb: f64, d: f64, geo: &BridgeGeometry, contact_angle: f64) -> f64 {
    let (r1, h) = (geo.r1, geo.r2 + geo.r1);
    let phi_a = geo.theta_a + contact_angle - FRAC_PI_2;
    let phi_b = FRAC_PI_2 - geo.theta_b - contact_angle;
    let prim = |phi: f64| {
        let (sn, cs) = phi.sin_cos();
        h * h * sn - h * r1 * (phi + sn * cs) + r1 * r1 * (sn - sn * sn * sn / 3.0)
    };
    let revolution = PI * r1 * (prim(phi_b) - prim(phi_a));
    // The radical plane: where the two spheres' profiles cross (inside the gap for separated spheres).
    let x0 = (d * d + (ra - rb) * (ra + rb)) / (2.0 * d);
    revolution - sphere_slab(ra, geo.theta_a, x0) - sphere_slab(rb, geo.theta_b, d - x0)
}

/// Volume of a sphere of radius `r` between the plane of its rim (filling angle `delta`, at r·cos δ from
/// its centre) and the plane at distance `limit` (or its pole, if nearer): π∫(r² − x²)dx, written as
/// π(u − a)·[r² − (u² + u·a + a²)/3] with u − a = 2r·sin²(δ/2) at the pole (no cancellation for small caps).
fn sphere_slab(r: f64, delta: f64, limit: f64) -> f64 {
    let a = r * delta.cos();
    if limit >= r {
        let half = (0.5 * delta).sin();
        let height = 2.0 * r * half * half;
        return PI * height * height * (3.0 * r - height) / 3.0;
    }
    if limit <= a {
        return 0.0;
    }
    let u = limit;
    PI * (u - a) * (r * r - (u * u + u * a + a * a) / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The analytic slope against a central difference, whose truncation error is O(h²·κ‴) and rounding
    /// error O(ε·κ/h): with h = 1e-5·r1 both stay below the 1e-8 relative asked; for θ = 0, 30° and 75°, with
    /// the interval's bounds checked as roots of h(r1) = 2·r1.
    #[test]
    fn slope_matches_a_central_difference() {
        let cases = [
            (1e-5, 1e-5, 2.0e-5),
            (1e-5, 1e-5, 2.02e-5),
            (6e-6, 1.7e-5, 2.25e-5),
            (1.7e-5, 6e-6, 2.31e-5),
            (1.2e-5, 9e-6, 2.05e-5),
        ];
        for ((ra, rb, d), deg) in cases
            .into_iter()
            .flat_map(|c| [0.0f64, 30.0, 75.0].map(|deg| (c, deg)))
        {
            let theta = deg.to_radians();
            let w = Wetting::new(theta);
            let (lo, hi) = r1_bounds(ra, rb, d, w).expect("a positive-suction interval");
            for x in [lo, hi].into_iter().filter(|&x| x > 1e-3 * hi) {
                let h = contact_height(ra, rb, d, x, w);
                assert!((h - 2.0 * x).abs() <= 1e-9 * x, "θ {deg}: h {h:e} at {x:e}");
            }
            for t in [0.2, 0.4, 0.6, 0.8] {
                let r1 = lo.max(0.0) + t * (hi - lo.max(0.0));
                let (kappa, slope) = curvature_and_slope(ra, rb, d, r1, w);
                let k = toroidal_curvature_angle(ra, rb, d, r1, theta);
                assert!((kappa - k).abs() <= 1e-12 * kappa.abs());
                if deg == 0.0 {
                    assert_eq!(k, toroidal_curvature(ra, rb, d, r1));
                }
                let h = 1e-5 * r1;
                let fd = (toroidal_curvature_angle(ra, rb, d, r1 + h, theta)
                    - toroidal_curvature_angle(ra, rb, d, r1 - h, theta))
                    / (2.0 * h);
                let scale = slope.abs().max(kappa.abs() / r1);
                assert!(
                    (slope - fd).abs() <= 1e-8 * scale,
                    "θ {deg} ra {ra:e} rb {rb:e} d {d:e} r1 {r1:e}: {slope:e} against {fd:e}"
                );
            }
        }
    }
}
