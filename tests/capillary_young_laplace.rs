//! The toroidal and hemisphere bridge models against exact Young–Laplace pendular bridges between equal
//! spheres (R = 10 µm, 20/50/100 kPa; `tests/data/capillary/capillary_LY_suction.csv`). This prints the
//! comparison table of docs/capillary.md (`cargo test --release --test capillary_young_laplace -- --nocapture`)
//! and checks the facts the reference states: the toroidal force at contact a few per cent below the exact
//! one, the hemisphere force about twice, and the toroidal bridge rupturing at a smaller gap.

mod capillary_common;

use capillary_common::{Row, read_csv};
use glam::DVec3;
use std::f64::consts::PI;
use unsatdem::capillary::{
    CapillaryModel, CapillaryOptions, hemisphere_caps, meniscus_radius, toroidal_bridge,
};

const GAMMA: f64 = 0.0728;
const R: f64 = 1e-5;

/// The exact force of an isolated cap of half-angle θ (model.md §3.6).
fn cap_force(theta: f64, suction: f64) -> f64 {
    (PI * R * R * suction + 2.0 * PI * GAMMA * R) * theta.sin().powi(2)
}

/// Forces at contact of one suction's rows: exact, toroidal (None when ruptured) and hemisphere (N).
type ContactForces = (f64, Option<f64>, f64);

/// Prints the comparison rows of suction `suction` (Pa); the forces at contact, if a row is at contact,
/// and the largest gap with a toroidal bridge (m).
fn print_rows(rows: &[Row], suction: f64, model: &CapillaryModel) -> (Option<ContactForces>, f64) {
    let mut contact = None;
    let mut last_toroidal_gap = 0.0;
    for row in rows.iter().filter(|r| r.f("suction_Pa") == suction) {
        let (gap, f_exact, delta) = (row.f("separation_m"), row.f("force_N"), row.f("delta1_deg"));
        let d = 2.0 * R + gap;
        let hemi = hemisphere_caps(R, R, d, meniscus_radius(suction, GAMMA)).unwrap();
        let f_hemi = cap_force(hemi.theta_a, suction);
        let tor = toroidal_bridge(R, R, d, suction, GAMMA);
        let lattice = model
            .compute(&[DVec3::ZERO, DVec3::new(d, 0.0, 0.0)], &[R, R], suction)
            .unwrap();
        let f_lat = lattice.particles[0].force.x;
        let pct = |f: f64| format!("{:+.1} %", 100.0 * (f / f_exact - 1.0));
        let (t_theta, t_f, t_err, l_f, l_err) = match tor {
            Some(t) => {
                last_toroidal_gap = gap;
                let f = cap_force(t.theta_a, suction);
                (
                    format!("{:.2}", t.theta_a.to_degrees()),
                    format!("{:.3}", f * 1e6),
                    pct(f),
                    format!("{:.3}", f_lat * 1e6),
                    pct(f_lat),
                )
            }
            None => (
                "ruptured".into(),
                "0".into(),
                "-100 %".into(),
                format!("{:.3}", f_lat * 1e6),
                pct(f_lat),
            ),
        };
        println!(
            "| {:.0} | {:.3} | {:.3} | {:.2} | {t_theta} | {t_f} | {t_err} | {l_f} | {l_err} | {:.2} | {:.3} | {} |",
            suction / 1e3,
            gap * 1e6,
            f_exact * 1e6,
            delta,
            hemi.theta_a.to_degrees(),
            f_hemi * 1e6,
            pct(f_hemi)
        );
        if gap == 0.0 {
            contact = Some((f_exact, tor.map(|t| cap_force(t.theta_a, suction)), f_hemi));
        }
    }
    (contact, last_toroidal_gap)
}

#[test]
fn bridge_models_against_exact_young_laplace() {
    let rows = read_csv("capillary_LY_suction.csv");
    let summary = read_csv("capillary_LY_summary.csv");
    let model = CapillaryModel::new(CapillaryOptions::default()).unwrap();
    println!(
        "| s (kPa) | gap (µm) | F exact (µN) | δ exact (°) | θ toroidal (°) | F toroidal (µN) | error | F lattice (µN) | error | θ hemisphere (°) | F hemisphere (µN) | error |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for srow in &summary {
        let suction = srow.f("suction_Pa");
        let (contact, last_toroidal_gap) = print_rows(&rows, suction, &model);
        let (f_exact, f_tor, f_hemi) = contact.expect("a row at contact");
        let f_tor = f_tor.expect("a toroidal bridge exists at contact for every suction");
        assert!(
            f_tor < f_exact && f_tor > 0.9 * f_exact,
            "toroidal at contact, {suction} Pa: {f_tor:e} vs {f_exact:e}"
        );
        assert!(
            f_hemi > 1.5 * f_exact && f_hemi < 2.5 * f_exact,
            "hemisphere at contact, {suction} Pa"
        );
        let rupture = srow.f("rupture_separation_m");
        // The toroidal rupture gap, by bisection on the existence of the stable root.
        let (mut lo, mut hi) = (last_toroidal_gap, rupture);
        assert!(toroidal_bridge(R, R, 2.0 * R + hi, suction, GAMMA).is_none());
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if toroidal_bridge(R, R, 2.0 * R + mid, suction, GAMMA).is_some() {
                lo = mid
            } else {
                hi = mid
            }
        }
        assert!(
            lo < rupture,
            "toroidal rupture before the exact one at {suction} Pa"
        );
        println!(
            "| {:.0} | rupture gap: exact {:.3} µm, toroidal {:.3} µm | | | | | | | | | | |",
            suction / 1e3,
            rupture * 1e6,
            lo * 1e6
        );
    }
}
