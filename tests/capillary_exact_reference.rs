//! Exact mode against independent numerical references (issue 4): a midpoint rule along every rim
//! (≥ 1e5 points per rim, points outside every other cap) for vector area, tension and line length,
//! and a ring integral plus a dense point count for the area. Two and three overlapping caps and the
//! caps of the 22-sphere reference cluster at 20, 50 and 100 kPa.

mod capillary_exact_support;

use std::f64::consts::PI;

use capillary_exact_support::{
    LATTICE, cluster22, fibonacci, point_count_area, rim_reference, ring_area,
};
use glam::DVec3;
use unsatdem::capillary::Cap;
use unsatdem::capillary::exact::integrate;

const RIM_POINTS: usize = 200_000;
const RINGS: usize = 100_000;

fn cap(x: f64, y: f64, z: f64, theta_deg: f64) -> Cap {
    Cap {
        axis: DVec3::new(x, y, z).normalize(),
        theta: theta_deg.to_radians(),
    }
}

/// Compares every integral with the references; returns the largest error relative to its scale.
fn check(caps: &[Cap], radius: f64, label: &str) -> f64 {
    let exact = integrate(caps, radius);
    let rim = rim_reference(caps, radius, RIM_POINTS);
    let r2 = radius * radius;
    // Round-off floor: the midpoint sums add 2e5 terms (≈ N·ε ≈ 2e-11 relative).
    let floor = 1e-10;
    let dva = (exact.vector_area - rim.vector_area).length();
    let dtn = (exact.tension - rim.tension).length();
    let dl = (exact.line_length - rim.line_length).abs();
    assert!(
        dva <= rim.err_vector_area + floor * PI * r2,
        "{label}: vector area {:?} vs {:?} (bound {:e})",
        exact.vector_area,
        rim.vector_area,
        rim.err_vector_area
    );
    assert!(
        dtn <= rim.err_tension + floor * 2.0 * PI * radius,
        "{label}: tension {:?} vs {:?} (bound {:e})",
        exact.tension,
        rim.tension,
        rim.err_tension
    );
    assert!(
        dl <= rim.err_length + floor * 2.0 * PI * radius,
        "{label}: line {} vs {} (bound {:e})",
        exact.line_length,
        rim.line_length,
        rim.err_length
    );
    // Ring integral: midpoint rule in z over 1e5 equal-area rings, error ~ M^-1.5 ≈ 3e-8 of 4πR².
    let ring = ring_area(caps, radius, RINGS);
    let da = (exact.area - ring).abs();
    assert!(
        da <= 1e-6 * 4.0 * PI * r2,
        "{label}: area {} vs ring {ring}",
        exact.area
    );
    let scale_a = 4.0 * PI * r2;
    (dva / (PI * r2))
        .max(dtn / (2.0 * PI * radius))
        .max(dl / (2.0 * PI * radius))
        .max(da / scale_a)
}

#[test]
fn two_overlapping_caps() {
    let r = 1.3e-5;
    let worst = [
        vec![cap(1.0, 0.0, 0.0, 40.0), cap(0.5, 0.8, 0.1, 30.0)],
        vec![cap(0.0, 0.0, 1.0, 60.0), cap(0.3, 0.0, 1.0, 50.0)],
        vec![cap(0.2, -1.0, 0.3, 110.0), cap(0.0, 1.0, 0.0, 95.0)],
        vec![cap(1.0, 1.0, 1.0, 10.0), cap(1.0, 1.2, 0.9, 9.0)],
    ]
    .iter()
    .enumerate()
    .map(|(i, caps)| check(caps, r, &format!("pair {i}")))
    .fold(0.0, f64::max);
    println!("two caps: worst relative difference {worst:e}");
}

#[test]
fn three_overlapping_caps() {
    let r = 8e-6;
    let sets = [
        vec![
            cap(1.0, 0.0, 0.0, 45.0),
            cap(0.0, 1.0, 0.0, 45.0),
            cap(0.6, 0.6, 0.5, 35.0),
        ],
        // Three wide caps that leave a small uncovered triangle-like hole and a band.
        vec![
            cap(1.0, 0.0, 0.0, 100.0),
            cap(-0.5, 0.866, 0.0, 100.0),
            cap(-0.5, -0.866, 0.0, 100.0),
        ],
        // A chain: the middle cap overlaps both ends, the ends are disjoint.
        vec![
            cap(1.0, 0.0, 0.0, 25.0),
            cap(1.0, 1.0, 0.0, 25.0),
            cap(0.0, 1.0, 0.0, 25.0),
        ],
    ];
    for (i, caps) in sets.iter().enumerate() {
        check(caps, r, &format!("triple {i}"));
    }
}

#[test]
fn cluster22_caps() {
    let lattice = fibonacci(1_000_001);
    for suction in [20e3, 50e3, 100e3] {
        let mut worst = 0.0f64;
        for p in cluster22(suction) {
            if p.caps.is_empty() {
                assert_eq!(integrate(&p.caps, p.radius), Default::default());
                continue;
            }
            let label = format!("cluster22 s={suction} particle {}", p.index);
            worst = worst.max(check(&p.caps, p.radius, &label));
            // Dense point count (P = 1e6 + 1): its error lies in the band of half-width l/2 about the
            // contact line, |ΔA| ≤ L·l/2 with l the lattice spacing.
            let exact = integrate(&p.caps, p.radius);
            let l = (4.0 * PI / lattice.len() as f64).sqrt() * p.radius;
            let count = point_count_area(&p.caps, p.radius, &lattice);
            assert!(
                (exact.area - count).abs() <= 0.5 * exact.line_length * l + 1e-12 * exact.area,
                "{label}: area {} vs point count {count}",
                exact.area
            );
        }
        println!("cluster22 at {suction} Pa: worst relative difference {worst:e}");
    }
}

/// The reference's own lattice values agree only to lattice accuracy: area within the band of
/// half-width l/2 about the line, line length within 16 % (the README's largest single-cap perimeter
/// error at P = 4001 is 15.8 %, and 28 % at P = 1001); and the rms force difference falls from
/// P = 1001 to P = 4001.
#[test]
fn cluster22_against_reference_lattice() {
    const GAMMA: f64 = 0.0728;
    for suction in [20e3, 50e3, 100e3] {
        let particles = cluster22(suction);
        let mut rms = Vec::new();
        for p in [1001.0, 4001.0] {
            let (mut sum, mut n) = (0.0, 0);
            for line in LATTICE.lines().skip(1) {
                let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
                if f[0] != suction || f[1] != p {
                    continue;
                }
                let part = &particles[f[2] as usize];
                assert_eq!(part.caps.len(), f[8] as usize);
                if part.caps.is_empty() {
                    continue;
                }
                let exact = integrate(&part.caps, part.radius);
                let l = (4.0 * PI / p).sqrt() * part.radius;
                let label = format!("s={suction} P={p} particle {}", part.index);
                // On a covered sphere the lattice still finds "line" points wherever no cap reaches
                // l/2 deep (a few, near the junctions of thinly overlapping caps): no band to bound.
                let band_check = !exact.covered;
                assert!(
                    !band_check || (exact.area - f[6]).abs() <= 0.5 * exact.line_length * l,
                    "{label}: area {} vs lattice {}",
                    exact.area,
                    f[6]
                );
                let line_tol = if p > 2000.0 { 0.16 } else { 0.28 };
                assert!(
                    !band_check || (exact.line_length - f[7]).abs() <= line_tol * exact.line_length,
                    "{label}: line {} vs lattice {}",
                    exact.line_length,
                    f[7]
                );
                let force = suction * exact.vector_area + GAMMA * exact.tension;
                let scale = suction * PI * part.radius.powi(2) + 2.0 * PI * GAMMA * part.radius;
                sum += ((DVec3::new(f[3], f[4], f[5]) - force).length() / scale).powi(2);
                n += 1;
            }
            rms.push((sum / n as f64).sqrt());
        }
        println!(
            "cluster22 at {suction} Pa: rms lattice − exact force / scale: P=1001 {:.2e}, P=4001 {:.2e}",
            rms[0], rms[1]
        );
        // model.md §8: the lattice approaches the exact mode as P grows.
        assert!(rms[1] < rms[0], "s={suction}: rms {rms:?}");
    }
}
