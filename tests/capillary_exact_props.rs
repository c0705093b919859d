//! Property tests of the exact mode over random cap sets (issue 4): bounds on the area, agreement
//! with a Fibonacci point count (model.md §3.4) within lattice error, invariance under a rotation of the
//! whole configuration and under reordering, monotonicity, covered spheres with zero force, and
//! degenerate sets (shared directions, coincident rims, common points) against the references.

mod capillary_exact_support;

use std::f64::consts::PI;
use std::sync::OnceLock;

use capillary_exact_support::{fibonacci, point_count_area, rim_reference, ring_area};
use glam::{DQuat, DVec3};
use proptest::prelude::*;
use unsatdem::capillary::Cap;
use unsatdem::capillary::exact::{UnionIntegrals, integrate, interface};

const P: usize = 20_001;

fn lattice() -> &'static [DVec3] {
    static L: OnceLock<Vec<DVec3>> = OnceLock::new();
    L.get_or_init(|| fibonacci(P))
}

fn unit() -> impl Strategy<Value = DVec3> {
    (-1.0f64..1.0, 0.0f64..(2.0 * PI)).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

fn caps(max: usize) -> impl Strategy<Value = Vec<Cap>> {
    prop::collection::vec(
        (unit(), 0.02f64..3.0).prop_map(|(axis, theta)| Cap { axis, theta }),
        1..=max,
    )
}

fn rotation() -> impl Strategy<Value = DQuat> {
    (unit(), 0.0f64..(2.0 * PI)).prop_map(|(a, angle)| DQuat::from_axis_angle(a, angle))
}

/// Caps built from a few shared directions and angles, so that rims coincide, touch, nest and pass
/// through common points (cube axes, corners and edge midpoints; angles that reach them).
fn degenerate_caps() -> impl Strategy<Value = Vec<Cap>> {
    let dirs: Vec<DVec3> = {
        let mut d = Vec::new();
        for x in -1..=1 {
            for y in -1..=1 {
                for z in -1..=1 {
                    if (x, y, z) != (0, 0, 0) {
                        d.push(DVec3::new(x as f64, y as f64, z as f64).normalize());
                    }
                }
            }
        }
        d
    };
    let corner = (1.0 / 3f64.sqrt()).acos();
    let edge = (2f64.sqrt() / 3f64.sqrt()).acos();
    let thetas = vec![
        PI / 4.0,
        PI / 2.0,
        PI / 3.0,
        corner,
        edge,
        PI / 2.0 - corner,
        PI - corner,
        1e-6,
        PI - 1e-6,
        0.3,
    ];
    prop::collection::vec(
        (prop::sample::select(dirs), prop::sample::select(thetas))
            .prop_map(|(axis, theta)| Cap { axis, theta }),
        1..=9,
    )
}

/// Two caps with the same rim circle (equal, or complementary): the midpoint reference cannot tell
/// whether such a rim is wetted on both sides, so those sets are checked by area only.
fn coincident_rims(caps: &[Cap]) -> bool {
    caps.iter().enumerate().any(|(i, a)| {
        caps[i + 1..].iter().any(|b| {
            let alpha = a.axis.cross(b.axis).length().atan2(a.axis.dot(b.axis));
            (alpha < 1e-9 && (a.theta - b.theta).abs() < 1e-9)
                || (alpha > PI - 1e-9 && (a.theta + b.theta - PI).abs() < 1e-9)
        })
    })
}

fn finite(u: &UnionIntegrals, r: f64) -> bool {
    u.vector_area.is_finite()
        && u.tension.is_finite()
        && u.line_length.is_finite()
        && u.area.is_finite()
        && u.area >= 0.0
        && u.area <= 4.0 * PI * r * r
        && u.line_length >= 0.0
}

/// A point count misclassifies only the points whose cells the contact line cuts: a band about one
/// lattice spacing l wide, so |ΔA| ≤ L·l (L the line length; l² the area per point).
fn point_count_tolerance(u: &UnionIntegrals, r: f64) -> f64 {
    let l = (4.0 * PI / P as f64).sqrt() * r;
    u.line_length * l + 1e-12 * 4.0 * PI * r * r
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn area_bounds_and_point_count(caps in caps(14), r in 5e-6f64..2e-5) {
        let u = integrate(&caps, r);
        prop_assert!(finite(&u, r));
        let areas: Vec<f64> = caps
            .iter()
            .map(|c| 4.0 * PI * r * r * (0.5 * c.theta).sin().powi(2))
            .collect();
        let largest = areas.iter().cloned().fold(0.0, f64::max);
        let sum: f64 = areas.iter().sum();
        let eps = 1e-12 * 4.0 * PI * r * r;
        prop_assert!(u.area >= largest - eps && u.area <= sum + eps);
        let count = point_count_area(&caps, r, lattice());
        prop_assert!(
            (u.area - count).abs() <= point_count_tolerance(&u, r),
            "area {} vs point count {count} (line {})", u.area, u.line_length
        );
        if u.covered {
            prop_assert_eq!(u.vector_area, DVec3::ZERO);
            prop_assert_eq!(u.line_length, 0.0);
        }
    }

    #[test]
    fn rotation_and_order_invariance(caps in caps(14), rot in rotation(), r in 5e-6f64..2e-5) {
        let u = integrate(&caps, r);
        let turned: Vec<Cap> = caps.iter().map(|c| Cap { axis: rot * c.axis, theta: c.theta }).collect();
        let v = integrate(&turned, r);
        let mut reversed = caps.clone();
        reversed.reverse();
        let w = integrate(&reversed, r);
        let (fa, fl, aa) = (PI * r * r, 2.0 * PI * r, 4.0 * PI * r * r);
        let tol = 1e-11;
        prop_assert!((rot * u.vector_area - v.vector_area).length() <= tol * fa);
        prop_assert!((rot * u.tension - v.tension).length() <= tol * fl);
        prop_assert!((u.line_length - v.line_length).abs() <= tol * fl);
        prop_assert!((u.area - v.area).abs() <= tol * aa);
        prop_assert!((u.vector_area - w.vector_area).length() <= tol * fa);
        prop_assert!((u.line_length - w.line_length).abs() <= tol * fl);
        prop_assert!((u.area - w.area).abs() <= tol * aa);
        prop_assert_eq!(u.covered, v.covered);
        // Point reflection u → −u (the partner particle of equal spheres sees its caps this way):
        // vector results change sign, scalars stay (model.md §8: opposite to 1e-12 in exact mode).
        let mirrored: Vec<Cap> = caps.iter().map(|c| Cap { axis: -c.axis, theta: c.theta }).collect();
        let m = integrate(&mirrored, r);
        prop_assert!((u.vector_area + m.vector_area).length() <= 1e-12 * fa);
        prop_assert!((u.tension + m.tension).length() <= 1e-12 * fl);
        prop_assert!((u.area - m.area).abs() <= 1e-12 * aa);
        prop_assert!((u.line_length - m.line_length).abs() <= 1e-12 * fl);
    }

    #[test]
    fn adding_a_cap_never_shrinks_the_union(caps in caps(10), extra in (unit(), 0.02f64..3.0), r in 5e-6f64..2e-5) {
        let u = integrate(&caps, r);
        let mut more = caps.clone();
        more.push(Cap { axis: extra.0, theta: extra.1 });
        let v = integrate(&more, r);
        prop_assert!(v.area >= u.area - 1e-12 * 4.0 * PI * r * r);
        // A copy of a cap, or a cap inside one, changes nothing.
        let mut inner = caps.clone();
        inner.push(Cap { axis: caps[0].axis, theta: 0.5 * caps[0].theta });
        inner.push(caps[caps.len() - 1]);
        let w = integrate(&inner, r);
        prop_assert!((w.vector_area - u.vector_area).length() <= 1e-12 * PI * r * r);
        prop_assert!((w.area - u.area).abs() <= 1e-12 * 4.0 * PI * r * r);
        prop_assert!((w.line_length - u.line_length).abs() <= 1e-12 * 2.0 * PI * r);
    }

    #[test]
    fn covered_sphere_has_zero_force(rot in rotation(), theta in 0.9600f64..2.5, extra in caps(6)) {
        // Six caps on rotated cube axes wider than acos(1/√3) = 0.9553 cover the sphere.
        let mut caps: Vec<Cap> = [DVec3::X, DVec3::NEG_X, DVec3::Y, DVec3::NEG_Y, DVec3::Z, DVec3::NEG_Z]
            .iter()
            .map(|&a| Cap { axis: rot * a, theta })
            .collect();
        caps.extend(extra);
        let p = interface(&caps, 1e-5, 50e3, 0.0728);
        prop_assert!(p.fully_wetted);
        prop_assert_eq!(p.force, DVec3::ZERO);
        prop_assert_eq!(p.line_length, 0.0);
        prop_assert!((p.area - 4.0 * PI * 1e-10).abs() <= 1e-15 * p.area);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn degenerate_sets_against_references(caps in degenerate_caps(), rot in rotation()) {
        let r = 1e-5;
        let caps: Vec<Cap> = caps.iter().map(|c| Cap { axis: rot * c.axis, theta: c.theta }).collect();
        let u = integrate(&caps, r);
        prop_assert!(finite(&u, r));
        // Ring integral with 2e4 rings: error ~ K·M^-1.5 ≈ 1e-5 of 4πR² at worst.
        let ring = ring_area(&caps, r, 20_000);
        prop_assert!((u.area - ring).abs() <= 2e-5 * 4.0 * PI * r * r, "area {} vs ring {ring}", u.area);
        if coincident_rims(&caps) {
            return Ok(());
        }
        let rim = rim_reference(&caps, r, 20_000);
        prop_assert!((u.line_length - rim.line_length).abs() <= rim.err_length + 1e-10 * r,
            "line {} vs {}", u.line_length, rim.line_length);
        prop_assert!((u.tension - rim.tension).length() <= rim.err_tension + 1e-10 * r);
        prop_assert!((u.vector_area - rim.vector_area).length() <= rim.err_vector_area + 1e-10 * r * r);
    }
}
