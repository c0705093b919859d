//! model.md §4 with a contact angle θ: a drying interface at suction s has radius r = 2γ·cos θ/s, so the
//! drainage curve at θ is the perfectly wetting curve at s/cos θ (the same opening radius up to the rounding of
//! one product). The voxel counts must then be identical, and the radii agree to a few ulps. As θ → 90° the
//! entry suction of every pore, 2γ·cos θ/r, goes to zero: no capillary pressure holds water, so a suction
//! that leaves the perfectly wetting packing saturated drains it.

use std::path::PathBuf;
use unsatdem::geometry::{Aabb, read_packing};
use unsatdem::pore::{FaceBoundary, PmOptions, drainage_curve};

const GAMMA: f64 = 0.0728;

fn cluster() -> (unsatdem::geometry::Packing, Aabb) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/pore/cluster22.csv");
    let packing = read_packing(&path).unwrap();
    let b = Aabb::new(glam::DVec3::ZERO, glam::DVec3::new(104e-6, 88e-6, 92e-6));
    (packing, b)
}

fn options(theta: f64) -> PmOptions {
    let mut o = PmOptions::new(2e-6);
    o.walls = FaceBoundary::Open;
    o.contact_angle = theta;
    o
}

#[test]
fn curve_at_theta_is_the_wetting_curve_at_s_over_cos_theta() {
    let (packing, b) = cluster();
    for deg in [30.0f64, 60.0, 80.0] {
        let theta = deg.to_radians();
        let suctions: Vec<f64> = [5e3, 8e3, 12e3, 18e3, 25e3, 35e3]
            .iter()
            .map(|s| s * theta.cos())
            .collect();
        let scaled: Vec<f64> = suctions.iter().map(|s| s / theta.cos()).collect();
        let at = drainage_curve(&packing, &b, &suctions, GAMMA, &options(theta)).unwrap();
        let wet = drainage_curve(&packing, &b, &scaled, GAMMA, &options(0.0)).unwrap();
        let mut drained = false;
        for (x, y) in at.steps.iter().zip(&wet.steps) {
            assert_eq!(
                x.liquid_voxels, y.liquid_voxels,
                "θ {deg}°, s {}",
                x.suction
            );
            assert_eq!(x.sr_voxel, y.sr_voxel);
            assert_eq!(x.extrapolated, y.extrapolated);
            assert!((x.radius - y.radius).abs() <= 4.0 * f64::EPSILON * y.radius);
            drained |= x.sr_voxel < 1.0;
        }
        assert!(drained, "θ {deg}°: nothing drained, the check is empty");
    }
}

#[test]
fn large_contact_angles_drain_at_low_suction() {
    let (packing, b) = cluster();
    let s = [3e3];
    let wet = drainage_curve(&packing, &b, &s, GAMMA, &options(0.0)).unwrap();
    let dry = drainage_curve(&packing, &b, &s, GAMMA, &options(80f64.to_radians())).unwrap();
    assert!(
        dry.steps[0].sr_voxel < wet.steps[0].sr_voxel,
        "{} vs {}",
        dry.steps[0].sr_voxel,
        wet.steps[0].sr_voxel
    );
    let bad = drainage_curve(
        &packing,
        &b,
        &s,
        GAMMA,
        &options(std::f64::consts::FRAC_PI_2),
    );
    assert!(bad.is_err(), "θ = 90° must be refused");
}
