//! A geometry with a known answer: the pendular ring held by two touching equal spheres (radius R) at
//! meniscus radius r, in a box with open faces. The opening by balls of radius r leaves liquid exactly in
//! the region under the circle of radius r tangent to both spheres (centre on the mid-plane at
//! ρ0 = √((R + r)² − R²) from the axis), between the tangent points: a toroidal ring of volume
//! V = 2π [ (ρ0² + r²)·x_t − R·x_t² − 2ρ0·S(x_t) ], x_t = R·r/(R + r), S(x) = ½[x√(r² − x²) + r²·asin(x/r)],
//! which wets on each sphere a cap of height x_t (area 2πR·x_t); its meniscus has area
//! 4πr·[ρ0·asin(x_t/r) − x_t].
//!
//! Tolerances from the discretisation, not from the output:
//! - volume: voxel classification can only differ within about half a voxel of the liquid's boundary
//!   (meniscus and wetted caps), |ΔV| ≤ A_boundary·h/2;
//! - wetted area: the film meets the sphere tangentially (contact angle 0) and its thickness grows as
//!   δ(s) ≈ s²·(1/R + 1/r)/2 with the arc length s from the rim; a sample at R + h/2 reads gas where
//!   δ < h/2, i.e. within s* = √(h/(1/R + 1/r)) of the rim, so the area is low by at most
//!   2π·ρ_t·s* per cap (ρ_t = R·ρ0/(R + r), the rim radius): an O(√h) error.
//!
//! Both errors must shrink as h → 0 (checked over h = R/20, R/40, R/80).

use glam::DVec3;
use unsatdem::geometry::{Aabb, Packing};
use unsatdem::pore::{FaceBoundary, Opening, PmOptions, drainage_curve};

const GAMMA: f64 = 0.0728;
const PI: f64 = std::f64::consts::PI;

struct Ring {
    volume: f64,
    cap_area: f64,
    meniscus_area: f64,
    rim_radius: f64,
}

fn ring(big_r: f64, r: f64) -> Ring {
    let rho0 = ((big_r + r).powi(2) - big_r * big_r).sqrt();
    let xt = big_r * r / (big_r + r);
    let s = 0.5 * (xt * (r * r - xt * xt).sqrt() + r * r * (xt / r).asin());
    Ring {
        volume: 2.0 * PI * ((rho0 * rho0 + r * r) * xt - big_r * xt * xt - 2.0 * rho0 * s),
        cap_area: 2.0 * PI * big_r * xt,
        meniscus_area: 4.0 * PI * r * (rho0 * (xt / r).asin() - xt),
        rim_radius: big_r * rho0 / (big_r + r),
    }
}

#[test]
fn pendular_ring_converges_to_the_analytic_ring() {
    let (big_r, r) = (10e-6, 4e-6);
    let want = ring(big_r, r);
    let suction = 2.0 * GAMMA / r;
    let packing = Packing::new(
        vec![DVec3::new(-big_r, 0.0, 0.0), DVec3::new(big_r, 0.0, 0.0)],
        vec![big_r, big_r],
    );
    // Open faces far enough out that every ball of radius r touching a sphere has its centre in the box.
    let m = r + 2e-6;
    let b = Aabb::new(
        DVec3::new(-2.0 * big_r - m, -big_r - m, -big_r - m),
        DVec3::new(2.0 * big_r + m, big_r + m, big_r + m),
    );
    let boundary = want.meniscus_area + 2.0 * want.cap_area;
    for opening in [Opening::Balls, Opening::Thickness] {
        println!(
            "{opening:?}: analytic volume {:.4e} m³, wetted area {:.4e} m²",
            want.volume,
            2.0 * want.cap_area
        );
        let mut errors = Vec::new();
        for h in [big_r / 20.0, big_r / 40.0, big_r / 80.0] {
            let mut opts = PmOptions::new(h);
            opts.walls = FaceBoundary::Open;
            opts.opening = opening;
            let c = drainage_curve(&packing, &b, &[suction], GAMMA, &opts).unwrap();
            let s = &c.steps[0];
            assert!(!s.extrapolated);
            let v = s.liquid_voxels as f64 * h * h * h;
            let ev = v / want.volume - 1.0;
            let ea = s.interface_area / (2.0 * want.cap_area) - 1.0;
            let v_tol = boundary * h / 2.0 / want.volume;
            let s_star = (h / (1.0 / big_r + 1.0 / r)).sqrt();
            let a_tol = 2.0 * PI * want.rim_radius * s_star / want.cap_area;
            println!(
                "  h = {h:.3e}: volume {v:.4e} ({ev:+.3}, bound {v_tol:.3}), wetted area {:.4e} ({ea:+.3}, bound {a_tol:.3})",
                s.interface_area
            );
            assert!(ev.abs() <= v_tol, "volume error {ev} at h = {h}");
            assert!(ea.abs() <= a_tol, "area error {ea} at h = {h}");
            errors.push((ev.abs(), ea.abs()));
        }
        for w in errors.windows(2) {
            assert!(
                w[1].0 < w[0].0,
                "{opening:?}: volume error does not shrink: {errors:?}"
            );
            assert!(
                w[1].1 < w[0].1,
                "{opening:?}: area error does not shrink: {errors:?}"
            );
        }
    }
}
