//! Moment estimators of the angular distribution (model.md §6) on orientations drawn from E(θ, β) with
//! known coefficients (fixed seed), and the 1 µN force histograms.

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use unsatdem::analysis::{AngularDistribution, Histogram, angles};

struct Coeffs {
    a20: f64,
    a22: f64,
    b22: f64,
}

/// 4π·E(θ, β) of model.md §6.
fn e4pi(c: &Coeffs, theta: f64, beta: f64) -> f64 {
    1.0 + c.a20 / 4.0 * (3.0 * (2.0 * theta).cos() + 1.0)
        + 3.0 * theta.sin().powi(2) * (c.a22 * (2.0 * beta).cos() + c.b22 * (2.0 * beta).sin())
}

fn uniform_unit(rng: &mut ChaCha8Rng) -> DVec3 {
    let z: f64 = rng.random_range(-1.0..1.0);
    let phi: f64 = rng.random_range(0.0..2.0 * PI);
    let s = (1.0 - z * z).sqrt();
    DVec3::new(s * phi.cos(), s * phi.sin(), z)
}

/// `n` orientations from E by rejection, θ measured from `axis`.
fn sample(c: &Coeffs, n: usize, axis: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let bound = 1.0 + c.a20.abs() + 3.0 * (c.a22.abs() + c.b22.abs());
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let u = uniform_unit(&mut rng);
        let (t, b) = angles(u, axis);
        if rng.random::<f64>() * bound < e4pi(c, t, b) {
            // Axial data: the sign of an orientation carries no information.
            out.push(if rng.random_bool(0.5) { u } else { -u });
        }
    }
    out
}

#[test]
fn estimators_recover_known_coefficients() {
    let c = Coeffs {
        a20: 0.4,
        a22: 0.15,
        b22: -0.1,
    };
    for (axis, seed) in [(1usize, 7u64), (2, 8)] {
        let dirs = sample(&c, 100_000, axis, seed);
        let ad = AngularDistribution::estimate(&dirs, None, axis, 18);
        assert_eq!(ad.n, 100_000);
        // Issue 7: within 0.03 from 10^5 orientations.
        assert!((ad.a20 - c.a20).abs() < 0.03, "a20 {}", ad.a20);
        assert!((ad.a22 - c.a22).abs() < 0.03, "a22 {}", ad.a22);
        assert!((ad.b22 - c.b22).abs() < 0.03, "b22 {}", ad.b22);
        // The coefficients should also lie within 4 standard errors.
        assert!((ad.a20 - c.a20).abs() < 4.0 * ad.se_a20);
        assert!((ad.a22 - c.a22).abs() < 4.0 * ad.se_a22);
        // θ bins against the β-average of E: 10° bins hold ≥ 1700 samples, so ≲ 8 % noise.
        for (k, d) in ad.theta_density.iter().enumerate() {
            let t = (k as f64 + 0.5) * PI / 18.0;
            let want = ad.density_theta(t);
            assert!((d - want).abs() < 0.1 * want, "bin {k}: {d} vs {want}");
        }
    }
}

#[test]
fn isotropic_orientations_give_small_coefficients() {
    let iso = Coeffs {
        a20: 0.0,
        a22: 0.0,
        b22: 0.0,
    };
    let dirs = sample(&iso, 100_000, 1, 11);
    let ad = AngularDistribution::estimate(&dirs, None, 1, 18);
    assert!(ad.a20.abs() < 0.03 && ad.a22.abs() < 0.03 && ad.b22.abs() < 0.03);
    // model.md §6: standard error of a20 ≈ sqrt(5/N) for an isotropic set.
    let se = (5.0 / 1e5_f64).sqrt();
    assert!((ad.se_a20 / se - 1.0).abs() < 0.05, "se {}", ad.se_a20);
    for d in &ad.theta_density {
        assert!((d * 4.0 * PI - 1.0).abs() < 0.1);
    }
}

#[test]
fn magnitude_weights_act_as_densities() {
    // Isotropic orientations weighted by 4π·E(θ, β) have the moments of E.
    let c = Coeffs {
        a20: -0.3,
        a22: 0.1,
        b22: 0.2,
    };
    let dirs = sample(
        &Coeffs {
            a20: 0.0,
            a22: 0.0,
            b22: 0.0,
        },
        100_000,
        0,
        3,
    );
    let w: Vec<f64> = dirs
        .iter()
        .map(|u| {
            let (t, b) = angles(*u, 0);
            e4pi(&c, t, b)
        })
        .collect();
    let ad = AngularDistribution::estimate(&dirs, Some(&w), 0, 18);
    assert!((ad.a20 - c.a20).abs() < 0.03, "a20 {}", ad.a20);
    assert!((ad.a22 - c.a22).abs() < 0.03, "a22 {}", ad.a22);
    assert!((ad.b22 - c.b22).abs() < 0.03, "b22 {}", ad.b22);
    assert!(ad.n_effective < 1e5 && ad.n_effective > 5e4);
}

#[test]
fn orientations_along_the_axis_give_a20_five() {
    let dirs = vec![DVec3::Y, -DVec3::Y, 2.0 * DVec3::Y, DVec3::ZERO];
    let ad = AngularDistribution::estimate(&dirs, None, 1, 18);
    assert_eq!(ad.n, 3, "zero vectors are skipped");
    // P2(±1) = 1, so a20 = 5; sin θ = 0 gives a22 = b22 = 0.
    assert!((ad.a20 - 5.0).abs() < 1e-12 && ad.a22.abs() < 1e-12);
}

#[test]
fn histogram_uses_one_micronewton_bins() {
    let v = [0.0, 0.4e-6, 0.99e-6, 1.0e-6, 2.5e-6, 7.2e-6];
    let h = Histogram::of(&v, 1e-6);
    assert_eq!(h.counts, vec![3, 1, 1, 0, 0, 0, 0, 1]);
    assert_eq!(h.n, 6);
    assert_eq!(h.overflow, 0);
    let mean = v.iter().sum::<f64>() / 6.0;
    assert!((h.mean - mean).abs() < 1e-20);
    assert_eq!(h.max, 7.2e-6);
    let empty = Histogram::of(&[], 1e-6);
    assert!(empty.counts.is_empty() && empty.mean == 0.0);
}
