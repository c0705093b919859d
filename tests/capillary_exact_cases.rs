//! Exact mode: closed forms for single caps, the particle interface, and every degenerate case of
//! issue 4 (identical caps, tangent rims, nested caps, caps wider than 90° and near 180°, covered
//! spheres, covered but for small holes, many rims through one point).

mod capillary_exact_support;

use std::f64::consts::PI;

use capillary_exact_support::{rim_reference, ring_area};
use glam::{DQuat, DVec3};
use unsatdem::capillary::Cap;
use unsatdem::capillary::exact::{UnionIntegrals, integrate, interface};

const R: f64 = 1.1e-5;
const S: f64 = 50e3;
const GAMMA: f64 = 0.0728;

fn cap(axis: DVec3, theta: f64) -> Cap {
    Cap {
        axis: axis.normalize(),
        theta,
    }
}

fn close(a: f64, b: f64, rel: f64, scale: f64) -> bool {
    (a - b).abs() <= rel * scale
}

fn assert_finite(u: &UnionIntegrals) {
    assert!(u.vector_area.is_finite() && u.tension.is_finite());
    assert!(u.line_length.is_finite() && u.area.is_finite());
    assert!(u.area >= 0.0 && u.area <= 4.0 * PI * R * R);
    assert!(u.line_length >= 0.0);
}

/// The sum of the single-cap closed forms, for caps that do not overlap.
fn separate(caps: &[Cap]) -> UnionIntegrals {
    let mut u = UnionIntegrals::default();
    for c in caps {
        let s2 = c.theta.sin().powi(2);
        u.vector_area += PI * R * R * s2 * c.axis;
        u.tension += 2.0 * PI * R * s2 * c.axis;
        u.line_length += 2.0 * PI * R * c.theta.sin();
        u.area += 2.0 * PI * R * R * (1.0 - c.theta.cos());
    }
    u
}

fn assert_same(u: &UnionIntegrals, v: &UnionIntegrals, rel: f64, label: &str) {
    let (fa, fl, aa) = (PI * R * R, 2.0 * PI * R, 4.0 * PI * R * R);
    assert!(
        (u.vector_area - v.vector_area).length() <= rel * fa,
        "{label}: vector area {:?} vs {:?}",
        u.vector_area,
        v.vector_area
    );
    assert!(
        (u.tension - v.tension).length() <= rel * fl,
        "{label}: tension {:?} vs {:?}",
        u.tension,
        v.tension
    );
    assert!(
        close(u.line_length, v.line_length, rel, fl),
        "{label}: line {} vs {}",
        u.line_length,
        v.line_length
    );
    assert!(
        close(u.area, v.area, rel, aa),
        "{label}: area {} vs {}",
        u.area,
        v.area
    );
}

fn axes(n: usize) -> Vec<DVec3> {
    // Deterministic spread of axes (golden spiral), avoiding the coordinate axes.
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let phi = 2.399963229728653 * i as f64 + 0.3;
            let r = (1.0 - z * z).sqrt();
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// model.md §3.6: F = πR²s·sin²θ + 2πγR·sin²θ along the axis; area 2πR²(1 − cos θ), line 2πR sin θ.
#[test]
fn single_cap_closed_forms() {
    let thetas = [
        1e-3,
        0.01,
        0.2,
        0.5,
        1.0,
        PI / 2.0,
        2.0,
        2.8,
        3.1,
        PI - 1e-4,
    ];
    for (i, axis) in axes(40).into_iter().enumerate() {
        let theta = thetas[i % thetas.len()];
        let caps = [cap(axis, theta)];
        let u = integrate(&caps, R);
        let s = theta.sin();
        let f_exact = PI * R * R * S * s * s + 2.0 * PI * GAMMA * R * s * s;
        let p = interface(&caps, R, S, GAMMA);
        assert!(
            (p.force - f_exact * caps[0].axis).length() <= 1e-12 * f_exact,
            "θ = {theta}: force {:?}, exact {f_exact}",
            p.force
        );
        // 1 − cos θ written as 2 sin²(θ/2), exact in floating point also for small θ.
        let area = 4.0 * PI * R * R * (0.5 * theta).sin().powi(2);
        assert!(
            close(u.area, area, 1e-12, area),
            "θ = {theta}: area {} vs {area}",
            u.area
        );
        let line = 2.0 * PI * R * s;
        assert!(close(u.line_length, line, 1e-12, line), "θ = {theta}: line");
        assert!(!u.covered && !p.fully_wetted);
        assert_eq!(p.torque, DVec3::ZERO);
        assert_eq!((p.n_caps, p.n_inside, p.n_line), (1, 0, 0));
    }
}

#[test]
fn interface_parts_and_dry_particle() {
    let caps = [cap(DVec3::X, 0.7), cap(DVec3::new(1.0, 0.9, 0.0), 0.5)];
    let u = integrate(&caps, R);
    let p = interface(&caps, R, S, GAMMA);
    assert_eq!(p.pressure, S * u.vector_area);
    assert_eq!(p.tension, GAMMA * u.tension);
    assert_eq!(p.force, p.pressure + p.tension);
    assert_eq!(
        (p.area, p.line_length, p.n_caps),
        (u.area, u.line_length, 2)
    );
    // Pressure acts towards the liquid: along the mean cap direction.
    assert!(p.pressure.dot(DVec3::new(1.0, 0.4, 0.0)) > 0.0);
    let dry = interface(&[], R, S, GAMMA);
    assert_eq!(dry, Default::default());
    assert!(!dry.fully_wetted);
    assert_eq!(integrate(&[], R), UnionIntegrals::default());
}

#[test]
fn identical_caps_count_once() {
    for theta in [0.3, 1.2, 2.5] {
        let one = [cap(DVec3::new(0.3, -0.2, 0.9), theta)];
        let many = vec![one[0]; 5];
        assert_same(
            &integrate(&many, R),
            &integrate(&one, R),
            1e-14,
            "identical",
        );
        // Identical caps among others.
        let mut set = vec![one[0], cap(DVec3::new(0.9, 0.1, 0.2), 0.8)];
        let base = integrate(&set, R);
        set.push(one[0]);
        set.insert(0, set[1]);
        assert_same(&integrate(&set, R), &base, 1e-14, "identical among others");
    }
}

#[test]
fn nested_caps() {
    let big = cap(DVec3::new(0.1, 0.7, -0.3), 1.1);
    let inner = [
        cap(DVec3::new(0.1, 0.7, -0.3), 0.4),         // concentric
        cap(DVec3::new(0.3, 0.7, -0.1), 0.5),         // off-centre
        cap(DVec3::new(0.1, 0.7, -0.3), 1.1 - 1e-15), // concentric, almost equal
    ];
    let alone = integrate(&[big], R);
    for c in inner {
        assert_same(&integrate(&[c, big], R), &alone, 1e-13, "inner first");
        assert_same(&integrate(&[big, c], R), &alone, 1e-13, "inner last");
    }
    // Internally tangent: the small cap touches the big rim from inside.
    let n = big.axis;
    let t = n.any_orthonormal_vector();
    let axis = DQuat::from_axis_angle(n.cross(t).normalize(), 1.1 - 0.3) * n;
    let touching = cap(axis, 0.3);
    assert_same(
        &integrate(&[big, touching], R),
        &alone,
        1e-12,
        "internally tangent",
    );
}

#[test]
fn tangent_and_nearly_tangent_rims() {
    let (t1, t2) = (0.6, 0.9);
    let a = cap(DVec3::Z, t1);
    let rot = |angle: f64| DQuat::from_rotation_y(angle) * DVec3::Z;
    // Exactly tangent (up to the rounding of the axis): the union is the two caps side by side.
    let b = cap(rot(t1 + t2), t2);
    assert_same(&integrate(&[a, b], R), &separate(&[a, b]), 1e-12, "tangent");
    // Overlaps from 1e-14 to 1e-3 rad: continuous, and matching the midpoint reference.
    let mut prev_area = 0.0;
    for k in 3..=14 {
        let eps = 10f64.powi(-k);
        let b = cap(rot(t1 + t2 - eps), t2);
        let u = integrate(&[a, b], R);
        assert_finite(&u);
        // The lens has area ~ ε^1.5 R²: close to the tangent union.
        assert!(u.area <= separate(&[a, b]).area + 1e-15 * R * R);
        assert!(
            separate(&[a, b]).area - u.area <= 4.0 * eps.powf(1.5) * R * R,
            "ε = {eps}: lens area {}",
            separate(&[a, b]).area - u.area
        );
        if k <= 6 {
            let rim = rim_reference(&[a, b], R, 200_000);
            assert!((u.line_length - rim.line_length).abs() <= rim.err_length + 1e-10 * R);
            assert!(
                (u.vector_area - rim.vector_area).length() <= rim.err_vector_area + 1e-10 * R * R
            );
        }
        // Smaller overlap, larger area.
        assert!(u.area >= prev_area - 1e-15 * R * R, "ε = {eps}");
        prev_area = u.area;
    }
    // Nearly tangent from outside: gaps of 1e-14 .. 1e-6 rad give the separate values.
    for k in 6..=14 {
        let b = cap(rot(t1 + t2 + 10f64.powi(-k)), t2);
        assert_same(
            &integrate(&[a, b], R),
            &separate(&[a, b]),
            1e-12,
            "near tangent outside",
        );
    }
}

#[test]
fn wide_caps() {
    // Wider than 90°: overlapping caps of 120° and 69°, axes 140° apart, against the references.
    let caps = [
        cap(DVec3::new(1.0, 0.2, 0.0), 2.1),
        cap(DVec3::new(-1.0, 0.5, 0.3), 1.2),
    ];
    let u = integrate(&caps, R);
    assert!(!u.covered);
    let rim = rim_reference(&caps, R, 200_000);
    assert!((u.tension - rim.tension).length() <= rim.err_tension + 1e-10 * R);
    assert!((u.area - ring_area(&caps, R, 100_000)).abs() <= 1e-6 * 4.0 * PI * R * R);
    // 180° − ε: a sphere with one tiny hole, alone and with small caps elsewhere.
    for eps in [1e-3, 1e-6, 1e-8] {
        let wide = cap(DVec3::new(0.2, 0.3, -0.9), PI - eps);
        let alone = integrate(&[wide], R);
        assert_same(&alone, &separate(&[wide]), 1e-12, "180° − ε");
        let small = cap(DVec3::new(0.5, -0.5, 0.1), 0.2);
        assert_same(
            &integrate(&[small, wide], R),
            &alone,
            1e-12,
            "small cap inside the wide one",
        );
        // A cap over the hole closes it.
        let plug = cap(-wide.axis, 2.0 * eps);
        let u = integrate(&[wide, plug], R);
        assert!(u.covered, "ε = {eps}");
    }
}

fn covering_caps(theta: f64, rot: DQuat) -> Vec<Cap> {
    [
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::NEG_Z,
    ]
    .iter()
    .map(|&a| cap(rot * a, theta))
    .collect()
}

#[test]
fn fully_covered_sphere() {
    let rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.3, -1.1, 2.0);
    for theta in [70f64.to_radians(), 1.2, 2.0] {
        let caps = covering_caps(theta, rot);
        let u = integrate(&caps, R);
        assert!(u.covered);
        assert_eq!(u.vector_area, DVec3::ZERO);
        assert_eq!(u.tension, DVec3::ZERO);
        assert_eq!(u.line_length, 0.0);
        assert_eq!(u.area, 4.0 * PI * R * R);
        let p = interface(&caps, R, S, GAMMA);
        assert!(p.fully_wetted);
        assert_eq!(p.force, DVec3::ZERO);
    }
    // Two caps whose complements are disjoint.
    let u = integrate(&[cap(DVec3::X, 2.0), cap(DVec3::NEG_X, 1.2)], R);
    assert!(u.covered);
    // Exactly complementary caps, touching along the whole rim.
    let u = integrate(&[cap(DVec3::Y, 1.0), cap(DVec3::NEG_Y, PI - 1.0)], R);
    assert!(u.vector_area.length() <= 1e-15 * R * R);
    assert!(close(u.area, 4.0 * PI * R * R, 1e-14, R * R));
}

/// Six caps on the cube axes: below acos(1/√3) they leave eight curvilinear triangular holes at
/// the cube corners, at exactly acos(1/√3) three rims meet at each corner, above it they cover.
#[test]
fn covered_except_for_small_holes() {
    let corner = (1.0 / 3f64.sqrt()).acos();
    let rot = DQuat::from_euler(glam::EulerRot::XYZ, 0.7, 0.2, -0.4);
    for delta in [0.1, 1e-2, 1e-3, 1e-5] {
        let caps = covering_caps(corner - delta, rot);
        let u = integrate(&caps, R);
        assert_finite(&u);
        assert!(!u.covered);
        // By symmetry the holes' vector areas cancel.
        assert!(u.vector_area.length() <= 1e-13 * R * R, "δ = {delta}");
        assert!(u.tension.length() <= 1e-13 * R);
        let ring = ring_area(&caps, R, 100_000);
        assert!(
            (u.area - ring).abs() <= 1e-6 * 4.0 * PI * R * R,
            "δ = {delta}: {} vs {ring}",
            u.area
        );
        let hole = 4.0 * PI * R * R - u.area;
        assert!(hole > 0.0);
        if delta >= 1e-3 {
            let rim = rim_reference(&caps, R, 200_000);
            assert!((u.line_length - rim.line_length).abs() <= rim.err_length + 1e-10 * R);
        }
    }
    // Three rims through each corner: covered up to single points.
    let u = integrate(&covering_caps(corner, rot), R);
    assert_finite(&u);
    assert!(close(u.area, 4.0 * PI * R * R, 1e-12, R * R));
    assert!(u.vector_area.length() <= 1e-12 * R * R);
    assert!(u.line_length <= 1e-9 * R);
}

/// Caps whose rims all pass through one point p: with axes all around p the union covers a
/// punctured neighbourhood of p; with axes on one side p is a corner of the boundary.
#[test]
fn many_rims_through_one_point() {
    let p = DVec3::new(0.2, -0.4, 0.9).normalize();
    let t = p.any_orthonormal_vector();
    // A cap whose axis lies `dist` from p, with half-angle `dist`: its rim passes through p.
    let through_p = |dist: f64, azimuth: f64| {
        let tilt = DQuat::from_axis_angle(p, azimuth) * t;
        let axis = DQuat::from_axis_angle(p.cross(tilt).normalize(), dist) * p;
        cap(axis, dist)
    };
    for (n, spread) in [(8, 2.0 * PI), (12, 2.0 * PI), (6, 0.8 * PI), (5, 0.3 * PI)] {
        let caps: Vec<Cap> = (0..n)
            .map(|i| {
                let d = 0.3 + 0.5 * (i as f64 / n as f64);
                through_p(d, spread * i as f64 / n as f64)
            })
            .collect();
        for c in &caps {
            // Sanity of the construction: p lies on every rim to round-off.
            let a = p.cross(c.axis).length().atan2(p.dot(c.axis));
            assert!((a - c.theta).abs() < 1e-14);
        }
        let u = integrate(&caps, R);
        assert_finite(&u);
        let rim = rim_reference(&caps, R, 200_000);
        let label = format!("{n} rims through p, spread {spread}");
        assert!(
            (u.line_length - rim.line_length).abs() <= rim.err_length + 1e-10 * R,
            "{label}"
        );
        assert!(
            (u.tension - rim.tension).length() <= rim.err_tension + 1e-10 * R,
            "{label}"
        );
        assert!(
            (u.vector_area - rim.vector_area).length() <= rim.err_vector_area + 1e-10 * R * R,
            "{label}"
        );
        let ring = ring_area(&caps, R, 100_000);
        assert!(
            (u.area - ring).abs() <= 1e-6 * 4.0 * PI * R * R,
            "{label}: {} vs {ring}",
            u.area
        );
    }
}

/// A rim cut into more free arcs than the product shortcut handles (the angles are then summed arc
/// by arc), and rims left with a single tiny free arc or a single tiny covered interval.
#[test]
fn rims_with_many_arcs_and_tiny_arcs() {
    let big = cap(DVec3::new(0.3, 0.1, 0.9), 1.0);
    let n = big.axis;
    let t = n.any_orthonormal_vector();
    for count in [10, 16, 30] {
        let mut caps = vec![big];
        for i in 0..count {
            // Small caps centred on the big rim, spaced so that neighbours stay apart.
            let dir = DQuat::from_axis_angle(n, 2.0 * PI * i as f64 / count as f64) * t;
            let axis = DQuat::from_axis_angle(n.cross(dir).normalize(), 1.0) * n;
            caps.push(cap(axis, 0.4 * PI / count as f64));
        }
        let u = integrate(&caps, R);
        let rim = rim_reference(&caps, R, 100_000);
        let label = format!("{count} caps on one rim");
        assert!(
            (u.line_length - rim.line_length).abs() <= rim.err_length + 1e-10 * R,
            "{label}"
        );
        assert!(
            (u.tension - rim.tension).length() <= rim.err_tension + 1e-10 * R,
            "{label}"
        );
        let ring = ring_area(&caps, R, 100_000);
        assert!(
            (u.area - ring).abs() <= 1e-6 * 4.0 * PI * R * R,
            "{label}: {} vs {ring}",
            u.area
        );
    }
    // A cap sticking out of a larger one by ε: its rim keeps one free arc of angle ~ sqrt(ε).
    let rot = |angle: f64| DQuat::from_rotation_x(angle) * DVec3::Z;
    for eps in [1e-4, 1e-7, 1e-10] {
        let outer = cap(DVec3::Z, 1.0);
        let inner = cap(rot(0.5 + eps), 0.5);
        let u = integrate(&[outer, inner], R);
        let alone = integrate(&[outer], R);
        assert_finite(&u);
        // The sliver outside holds area ≲ ε^1.5·R² and changes the line by ≲ 4·sqrt(ε)·R.
        assert!(u.area >= alone.area - 1e-15 * R * R);
        assert!(
            u.area - alone.area <= 4.0 * eps.powf(1.5) * R * R + 1e-15 * R * R,
            "ε = {eps}"
        );
        assert!(
            (u.line_length - alone.line_length).abs() <= 4.0 * eps.sqrt() * R,
            "ε = {eps}"
        );
        let rim = rim_reference(&[outer, inner], R, 200_000);
        assert!(
            (u.line_length - rim.line_length).abs() <= rim.err_length + 1e-10 * R,
            "ε = {eps}"
        );
    }
}
