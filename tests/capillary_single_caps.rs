//! Single isolated caps against the exact force F = π·R²·s·sin²θ + 2π·γ·R·sin²θ along the cap axis (model.md §3.6),
//! at P = 4001 over 300 random axes for each θ in 30°…150° (model.md §8: rms ≤ 1.5 %, max ≤ 5 %). The error is
//! the signed relative error of the axial component, as in the accuracy table of the reference implementation.

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use unsatdem::capillary::{Cap, Lattice, LatticeScratch, LineCap, lattice_interface_in};

#[test]
fn single_caps_match_the_exact_force_within_lattice_error() {
    let (r, s, gamma) = (1e-5, 5e4, 0.0728);
    let lat = Lattice::new(4001);
    let mut scratch = LatticeScratch::new(&lat);
    let mut rng = ChaCha8Rng::seed_from_u64(20200523);
    println!("θ (deg) | mean | rms | max |err|  (axial force, P = 4001, 300 axes)");
    for deg in [30.0f64, 45.0, 60.0, 90.0, 120.0, 150.0] {
        let theta = deg.to_radians();
        let exact = (PI * r * r * s + 2.0 * PI * gamma * r) * theta.sin().powi(2);
        let (mut sum, mut sum2, mut max) = (0.0, 0.0, 0.0f64);
        let n = 300;
        for _ in 0..n {
            let z: f64 = rng.random_range(-1.0..1.0);
            let phi: f64 = rng.random_range(0.0..2.0 * PI);
            let rho = (1.0 - z * z).sqrt();
            let axis = DVec3::new(rho * phi.cos(), rho * phi.sin(), z);
            let pi = lattice_interface_in(
                &mut scratch,
                &lat,
                &[Cap { axis, theta }],
                r,
                s,
                gamma,
                LineCap::Deepest,
            );
            let e = pi.force.dot(axis) / exact - 1.0;
            sum += e;
            sum2 += e * e;
            max = max.max(e.abs());
            assert_eq!(pi.n_caps, 1);
            assert!(!pi.fully_wetted);
        }
        let (mean, rms) = (sum / n as f64, (sum2 / n as f64).sqrt());
        println!("{deg:>5.0} | {mean:+.1e} | {rms:.1e} | {max:.1e}");
        assert!(rms <= 0.015, "θ = {deg}°: rms {rms}");
        assert!(max <= 0.05, "θ = {deg}°: max {max}");
    }
}
