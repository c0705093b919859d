//! The toroidal and hemisphere bridge models against exact Young–Laplace pendular bridges between equal
//! spheres (R = 10 µm, 20/50/100 kPa; `tests/data/capillary/capillary_LY_suction.csv`). This prints the
//! comparison table of docs/capillary.md (`cargo test --release --test capillary_young_laplace -- --nocapture`)
//! and checks the facts the reference states: the toroidal force at contact a few per cent below the exact
//! one, the hemisphere force about twice, and the toroidal bridge rupturing at a smaller gap.
//!
//! Then the Young–Laplace solver of model.md §3.9 (`young_laplace_bridge`, its table and the pendular
//! dispatch) against those tables (copied into `tests/data/young-laplace/`), against an independent RK4
//! integration of the profile written here, against the energy route F = ∂Ω/∂D, the catenoid at s = 0 and
//! the contact limit 2πγR·cos θ, and its table against direct solves.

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

/// The rows of a CSV of `tests/data/young-laplace/` as (column → value) maps.
fn yl_rows(name: &str) -> Vec<std::collections::BTreeMap<String, f64>> {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/young-laplace")
        .join(name);
    let mut r = csv::Reader::from_path(path).expect("reference file present");
    let headers: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            headers
                .iter()
                .cloned()
                .zip(rec.iter().map(|v| v.parse().unwrap_or(f64::NAN)))
                .collect()
        })
        .collect()
}

/// An independent Young–Laplace profile (shares no code with the solver): y(x) from the neck by fixed-step
/// classical RK4 on y'' = (1 + y'²)·(k·√(1 + y'²) + 1/y) (k = s/γ), the axisymmetric form of
/// s = γ·(1/r₁ − 1/r₂). Returns, for a sphere of radius `r` met ahead of the neck at contact angle `theta`,
/// (X: neck to centre, δ, slab volume ∫πy²dx, meniscus area ∫2πy√(1+y'²)dx), all SI.
fn rk4_side(y0: f64, k: f64, r: f64, theta: f64) -> (f64, f64, f64, f64) {
    // State: y, y', V, A.
    let f = |s: [f64; 4]| {
        let q = (1.0 + s[1] * s[1]).sqrt();
        [
            s[1],
            q * q * (k * q + 1.0 / s[0]),
            PI * s[0] * s[0],
            2.0 * PI * s[0] * q,
        ]
    };
    let step = |s: [f64; 4], h: f64| {
        let add = |a: [f64; 4], b: [f64; 4], c: f64| {
            std::array::from_fn::<f64, 4, _>(|i| a[i] + c * b[i])
        };
        let k1 = f(s);
        let k2 = f(add(s, k1, h / 2.0));
        let k3 = f(add(s, k2, h / 2.0));
        let k4 = f(add(s, k3, h));
        std::array::from_fn::<f64, 4, _>(|i| {
            s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        })
    };
    // Contact residual: y − R·cos(ψ + θ), ψ = atan y'.
    let g = |s: [f64; 4]| s[0] - r * (s[1].atan() + theta).cos();
    let h = 2e-4 * y0.min(r);
    let (mut x, mut s) = (0.0, [y0, 0.0, 0.0, 0.0]);
    loop {
        let n = step(s, h);
        if g(n) >= 0.0 {
            // Bisection on the length of a partial step.
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..80 {
                let m = 0.5 * (lo + hi);
                if g(step(s, m)) < 0.0 { lo = m } else { hi = m }
            }
            let t = 0.5 * (lo + hi);
            let c = step(s, t);
            let a = c[1].atan() + theta;
            return (
                x + t + r * a.sin(),
                std::f64::consts::FRAC_PI_2 - a,
                c[2],
                c[3],
            );
        }
        s = n;
        x += h;
    }
}

/// The neck radius (m) of the stable bridge of equal spheres R whose filling angle is `delta`, by bisection on
/// the solver's own bridges (δ grows with the neck on the stable branch).
fn neck_with_delta(suction: f64, delta: f64) -> f64 {
    use unsatdem::capillary::{young_laplace_at_neck, young_laplace_rupture};
    let (_, y_r) = young_laplace_rupture(R, R, suction, GAMMA, 0.0);
    let (mut lo, mut hi) = (y_r, 0.999 * R);
    for _ in 0..60 {
        let m = 0.5 * (lo + hi);
        let (b, _) = young_laplace_at_neck(R, R, m, suction, GAMMA, 0.0).unwrap();
        if b.delta_a < delta { lo = m } else { hi = m }
    }
    0.5 * (lo + hi)
}

/// θ = 0 against the YADE tables, every row.
///
/// The tables are not converged to 1e-6, and this is the evidence. (1) Each row's force is exactly the
/// contact-line force of its own filling angle, F = sin²δ·(2πγR + πR²s) (to 2e-16), so a row's error sits in
/// the gap it pairs with δ. (2) At a row's δ, the solver's gap and an independent RK4 integration (below)
/// agree to 1e-10·R, but the table's D* differs from both by up to 4.3e-6·R, with signs alternating between
/// neighbouring rows (e.g. 50 kPa: +4.4e-8, −5.3e-7, +7.5e-8, +1.6e-7, −9.9e-7): the table generator's own
/// tolerance, not a smooth model difference. (3) Its volumes are systematically low, by 3e-5 to 1.7e-4 (and
/// 1 % on the 100 kPa rupture row), while ours match the RK4 quadrature to 1e-10. So the checks are: the
/// force at each row's δ to 1e-12 (the converged quantity), the gap at each row's δ within 5e-6·R (the
/// scatter bound, with margin), the volume within 2e-4 below the rupture rows, and the rupture gaps of the
/// summary within 5e-6·R, ours the lower (the table's last solved gap lies within its scatter above the
/// peak). The rupture rows are compared by their gap only: at the peak dD/dδ = 0, so the table's gap scatter
/// leaves its δ there undetermined to about √(4e-6) ≈ 2e-3 (the 50 kPa row's δ lies on our unstable branch).
#[test]
fn young_laplace_against_yade_tables() {
    use unsatdem::capillary::{young_laplace_at_neck, young_laplace_rupture};
    let rows = yl_rows("capillary_LY_suction.csv");
    let summary = yl_rows("capillary_LY_summary.csv");
    for srow in &summary {
        let s = srow["suction_Pa"];
        let rupture = srow["rupture_separation_m"];
        let (d_star, _) = young_laplace_rupture(R, R, s, GAMMA, 0.0);
        assert!(
            d_star <= rupture && rupture - d_star <= 5e-6 * R,
            "{s} Pa: rupture {d_star:e} vs {rupture:e}"
        );
        for row in rows.iter().filter(|r| r["suction_Pa"] == s) {
            if row["separation_m"] == rupture {
                continue;
            }
            let delta = row["delta1_deg"].to_radians();
            let y0 = neck_with_delta(s, delta);
            let (b, gap) = young_laplace_at_neck(R, R, y0, s, GAMMA, 0.0).unwrap();
            let f_line = delta.sin().powi(2) * (2.0 * PI * GAMMA * R + PI * R * R * s);
            assert!(
                (b.force / f_line - 1.0).abs() <= 1e-12,
                "{s} Pa: neck vs line force"
            );
            assert!(
                (b.force / row["force_N"] - 1.0).abs() <= 1e-12,
                "{s} Pa, D* {}: force {:e} vs {:e}",
                row["Dstar_solved"],
                b.force,
                row["force_N"]
            );
            assert!(
                (gap - row["Dstar_solved"] * R).abs() <= 5e-6 * R,
                "{s} Pa, D* {}: gap {:e}",
                row["Dstar_solved"],
                gap / R
            );
            assert!(
                (b.volume / row["volume_m3"] - 1.0).abs() <= 2e-4,
                "{s} Pa, D* {}: volume {:e} vs {:e}",
                row["Dstar_solved"],
                b.volume,
                row["volume_m3"]
            );
        }
    }
}

/// The solver's bridges against the independent RK4 integration (shares no code), θ ∈ {0, 30°, 50°},
/// R_B/R_A ∈ {1, 3}, gaps from contact to near rupture: gap, filling angles and volume. RK4 with h = 2e-4·y₀
/// has a global error near 1e-12; the solver asks 1e-9, and these checks hold it to 1e-9 (gap relative to R_A,
/// angles in rad, volume relative).
#[test]
fn young_laplace_matches_an_independent_integration() {
    use unsatdem::capillary::{young_laplace_bridge, young_laplace_rupture};
    let s = 50e3;
    for theta_deg in [0.0f64, 30.0, 50.0] {
        let theta = theta_deg.to_radians();
        for ratio in [1.0, 3.0] {
            let (ra, rb) = (R, ratio * R);
            let (d_star, _) = young_laplace_rupture(ra, rb, s, GAMMA, theta);
            for t in [0.0, 0.3, 0.6, 0.9] {
                let gap = t * d_star;
                let b = young_laplace_bridge(ra, rb, gap, s, GAMMA, theta).expect("a bridge");
                assert!(
                    b.neck < ra * theta.cos(),
                    "the neck lies between the contacts"
                );
                let (xa, da, va, _) = rk4_side(b.neck, s / GAMMA, ra, theta);
                let (xb, db, vb, _) = rk4_side(b.neck, s / GAMMA, rb, theta);
                let cap = |r: f64, d: f64| {
                    let h = r * (1.0 - d.cos());
                    PI * h * h * (3.0 * r - h) / 3.0
                };
                let v = va + vb - cap(ra, da) - cap(rb, db);
                let ctx = format!("θ {theta_deg}°, R_B/R_A {ratio}, gap {gap:e}");
                assert!((xa + xb - ra - rb - gap).abs() <= 1e-9 * ra, "{ctx}: gap");
                assert!(
                    (da - b.delta_a).abs() <= 1e-9 && (db - b.delta_b).abs() <= 1e-9,
                    "{ctx}: δ"
                );
                assert!(
                    (v / b.volume - 1.0).abs() <= 1e-9,
                    "{ctx}: volume {v:e} vs {:e}",
                    b.volume
                );
            }
        }
    }
}

/// The energy route at constant suction: Ω = γ·A_lv − γ·cos θ·A_sl + s·V (areas and volume by the RK4
/// quadrature above, none from the solver) is stationary over profiles at fixed gap, so the work to separate
/// the spheres is dΩ = F·dD with F the attraction: F = ∂Ω/∂D (the force along the separation, −∂Ω/∂D, is
/// −F). Central differences with h = 2.5e-4·R_A, Richardson-extrapolated with h/2 (truncation O(h⁴): near
/// rupture F'' grows like (D* − D)^−2, and plain differences would err by (h/(D* − D))²/24), checked against
/// the neck force 2πγy₀ + πy₀²s to 1e-5.
#[test]
fn young_laplace_force_is_the_energy_derivative() {
    use unsatdem::capillary::{young_laplace_bridge, young_laplace_rupture};
    let s = 50e3;
    let k = s / GAMMA;
    for theta_deg in [0.0f64, 30.0, 50.0] {
        let theta = theta_deg.to_radians();
        for ratio in [1.0, 3.0] {
            let (ra, rb) = (R, ratio * R);
            let (d_star, _) = young_laplace_rupture(ra, rb, s, GAMMA, theta);
            let omega = |gap: f64| {
                let b = young_laplace_bridge(ra, rb, gap, s, GAMMA, theta).unwrap();
                let (xa, da, va, aa) = rk4_side(b.neck, k, ra, theta);
                let (xb, db, vb, ab) = rk4_side(b.neck, k, rb, theta);
                let cap = |r: f64, d: f64| {
                    let h = r * (1.0 - d.cos());
                    (PI * h * h * (3.0 * r - h) / 3.0, 2.0 * PI * r * h)
                };
                let ((ca, sa), (cb, sb)) = (cap(ra, da), cap(rb, db));
                let v = va + vb - ca - cb;
                let om = GAMMA * (aa + ab) - GAMMA * theta.cos() * (sa + sb) + s * v;
                (om, xa + xb - ra - rb, b.force)
            };
            for t in [0.0, 0.4, 0.8] {
                let gap = t * d_star + 2e-3 * ra;
                let diff = |h: f64| {
                    let (o_p, g_p, _) = omega(gap + h);
                    let (o_m, g_m, _) = omega(gap - h);
                    (o_p - o_m) / (g_p - g_m)
                };
                let h = 2.5e-4 * ra;
                let fd = (4.0 * diff(0.5 * h) - diff(h)) / 3.0;
                let (_, _, f) = omega(gap);
                assert!(
                    (fd / f - 1.0).abs() <= 1e-5,
                    "θ {theta_deg}°, R_B/R_A {ratio}, gap {gap:e}: ∂Ω/∂D {fd:e} vs F {f:e}"
                );
            }
        }
    }
}

/// s = 0: the profile is the catenoid y = y₀·cosh(x/y₀) (ψ = atan sinh(x/y₀)), F = 2πγ·y₀ exactly. For equal
/// spheres the contact y = R·cos(ψ + θ) is solved here by bisection on x, giving the gap and δ in closed form;
/// the solver's bridge at that gap must have the same neck, δ and force to 1e-9.
#[test]
fn young_laplace_catenoid_at_zero_suction() {
    use unsatdem::capillary::young_laplace_bridge;
    for theta_deg in [0.0f64, 40.0] {
        let theta = theta_deg.to_radians();
        for y0 in [0.2 * R, 0.4 * R] {
            let g = |x: f64| y0 * (x / y0).cosh() - R * ((x / y0).sinh().atan() + theta).cos();
            let (mut lo, mut hi) = (0.0, R);
            for _ in 0..200 {
                let m = 0.5 * (lo + hi);
                if g(m) < 0.0 { lo = m } else { hi = m }
            }
            let x = 0.5 * (lo + hi);
            let a = (x / y0).sinh().atan() + theta;
            let gap = 2.0 * (x + R * a.sin()) - 2.0 * R;
            let delta = std::f64::consts::FRAC_PI_2 - a;
            let Some(b) = young_laplace_bridge(R, R, gap, 0.0, GAMMA, theta) else {
                // The thin-necked catenoid may be the unstable one: the stable bridge has the larger neck.
                panic!("θ {theta_deg}°, y₀ {y0:e}: no bridge at gap {gap:e}");
            };
            if (b.neck / y0 - 1.0).abs() > 1e-6 {
                // The unstable branch: the solver must return the larger neck.
                assert!(
                    b.neck > y0,
                    "θ {theta_deg}°: stable neck {:e} below {y0:e}",
                    b.neck
                );
                continue;
            }
            assert!((b.neck / y0 - 1.0).abs() <= 1e-9, "θ {theta_deg}°: neck");
            assert!((b.delta_a - delta).abs() <= 1e-9, "θ {theta_deg}°: δ");
            assert!(
                (b.force / (2.0 * PI * GAMMA * y0) - 1.0).abs() <= 1e-9,
                "θ {theta_deg}°: F"
            );
        }
    }
}

/// The contact limit: equal spheres at contact, s → ∞ (u* = sR/γ → ∞), F → 2πγR·cos θ. The meniscus
/// shrinks like √(1/u*) of R, and so does the relative gap to the limit: checked at u* = 1e4 and 1e6 that
/// |F/(2πγR cos θ) − 1| ≤ 3/√u*, and that it falls by at least 5× between them (10× for a √ law).
#[test]
fn young_laplace_contact_limit() {
    use unsatdem::capillary::young_laplace_bridge;
    for theta_deg in [0.0f64, 30.0] {
        let theta = theta_deg.to_radians();
        let limit = 2.0 * PI * GAMMA * R * theta.cos();
        let err = |u: f64| {
            let b = young_laplace_bridge(R, R, 0.0, u * GAMMA / R, GAMMA, theta).unwrap();
            (b.force / limit - 1.0).abs()
        };
        let (e4, e6) = (err(1e4), err(1e6));
        println!("θ {theta_deg}°: contact-limit error {e4:.3e} at u* = 1e4, {e6:.3e} at 1e6");
        assert!(e4 <= 3.0 / 1e2 && e6 <= 3.0 / 1e3 && e6 * 5.0 <= e4);
    }
}

/// Near contact the toroidal model agrees with the exact one within its documented error (docs/capillary.md
/// §4: the toroidal force a few per cent below the exact one; bounded at 10 % as above): gaps up to 2 % of R,
/// equal spheres and R_B/R_A = 3, 20–100 kPa, θ = 0 (the toroidal model of today).
#[test]
fn toroidal_agrees_with_young_laplace_near_contact() {
    use unsatdem::capillary::young_laplace_bridge;
    for s in [20e3, 50e3, 100e3] {
        for ratio in [1.0, 3.0] {
            let (ra, rb) = (R, ratio * R);
            for gap in [0.0, 0.01 * R, 0.02 * R] {
                let yl = young_laplace_bridge(ra, rb, gap, s, GAMMA, 0.0).unwrap();
                let t = toroidal_bridge(ra, rb, ra + rb + gap, s, GAMMA).unwrap();
                // The toroidal force as the lattice and exact integrations give it on an isolated cap.
                let f_t = (PI * ra * ra * s + 2.0 * PI * GAMMA * ra) * t.theta_a.sin().powi(2);
                let ratio_f = f_t / yl.force;
                assert!(
                    ratio_f > 0.9 && ratio_f < 1.0,
                    "{s} Pa, R_B/R_A {ratio}, gap {gap:e}: toroidal/YL {ratio_f}"
                );
            }
        }
    }
}

/// The table against direct solves over the reference packing's radius range (5.85–17.25 µm), pairs of
/// radii across it, gaps from −1 % of R_A to 0.995 of the rupture gap, 20/50/100 kPa, θ = 0, 30°, 60°: the
/// bound stated in model.md §3.9 and docs/capillary.md §4.
#[test]
fn young_laplace_table_within_its_bound() {
    use unsatdem::capillary::{YoungLaplaceTable, young_laplace_bridge, young_laplace_rupture};
    let (r_min, r_max) = (5.85045852e-06, 1.7246908575e-05);
    let mut worst = [0.0f64; 3];
    for (s, theta_deg) in [(50e3, 0.0f64), (50e3, 30.0), (20e3, 0.0), (100e3, 60.0)] {
        let theta = theta_deg.to_radians();
        let table = YoungLaplaceTable::new(s, GAMMA, theta, r_min, r_max);
        for ia in 0..5 {
            for ib in ia..5 {
                let at = |i: usize| r_min * (r_max / r_min).powf(i as f64 / 4.0 * 0.999 + 3e-4);
                let (ra, rb) = (at(ia), at(ib));
                let (d_star, _) = young_laplace_rupture(ra, rb, s, GAMMA, theta);
                for ig in 0..8 {
                    let lo = -0.01 * ra;
                    let gap = lo + (ig as f64 / 7.0) * (0.995 * d_star - lo);
                    assert!(
                        table.holds(ra, rb, gap),
                        "{s} Pa θ {theta_deg}: outside the table"
                    );
                    let t = table.bridge(ra, rb, gap).expect("a bridge in the table");
                    let d = young_laplace_bridge(ra, rb, gap, s, GAMMA, theta).expect("a bridge");
                    let e = [
                        (t.force / d.force - 1.0).abs(),
                        (t.delta_a - d.delta_a)
                            .abs()
                            .max((t.delta_b - d.delta_b).abs()),
                        (t.volume / d.volume - 1.0).abs(),
                    ];
                    for (w, e) in worst.iter_mut().zip(e) {
                        *w = w.max(e);
                    }
                }
                // Beyond the rupture gap both say ruptured.
                assert!(table.bridge(ra, rb, 1.01 * d_star).is_none());
            }
        }
    }
    println!(
        "table vs direct: force {:.2e}, δ {:.2e} rad, volume {:.2e}",
        worst[0], worst[1], worst[2]
    );
    assert!(
        worst[0] <= 1e-5 && worst[1] <= 1e-6 && worst[2] <= 2e-5,
        "{worst:?}"
    );
}

/// The pendular dispatch: with `pendular = "young_laplace"` an isolated pair gets the Young–Laplace caps
/// (model `young_laplace`, the volume, r1/r2 the meridian and neck radii) and, in exact integration, the
/// force of an isolated cap of half-angle δ, (πR²s + 2πγR)·sin²δ, which is the neck force (model.md §3.9)
/// to the table's bound; past the rupture gap it is ruptured; `pendular = "hemisphere"` keeps the hemisphere
/// caps without a volume.
#[test]
fn pendular_dispatch_of_an_isolated_pair() {
    use unsatdem::capillary::{
        BridgeModel, Integration, Pendular, young_laplace_bridge, young_laplace_rupture,
    };
    let s = 50e3;
    let opts = |pendular| CapillaryOptions {
        pendular,
        integration: Integration::Exact,
        ..CapillaryOptions::default()
    };
    let yl = CapillaryModel::new(opts(Pendular::YoungLaplace)).unwrap();
    let pair = |gap: f64| [DVec3::ZERO, DVec3::new(2.0 * R + gap, 0.0, 0.0)];
    let gap = 0.05 * R;
    let out = yl.compute(&pair(gap), &[R, R], s).unwrap();
    let b = out.bridges[0];
    let direct = young_laplace_bridge(R, R, gap, s, GAMMA, 0.0).unwrap();
    assert_eq!(b.model, BridgeModel::YoungLaplace);
    assert!((b.volume.unwrap() / direct.volume - 1.0).abs() <= 2e-5);
    assert!(
        (b.theta_i - direct.delta_a).abs() <= 1e-6 && (b.theta_j - direct.delta_b).abs() <= 1e-6
    );
    assert!(
        (b.r2 / direct.neck - 1.0).abs() <= 1e-5 && (b.r1 / direct.meridian - 1.0).abs() <= 1e-5
    );
    let f = out.particles[0].force.x;
    assert!(
        (f / direct.force - 1.0).abs() <= 1e-5,
        "{f:e} vs {:e}",
        direct.force
    );
    let (d_star, _) = young_laplace_rupture(R, R, s, GAMMA, 0.0);
    let out = yl.compute(&pair(1.01 * d_star), &[R, R], s).unwrap();
    assert_eq!(out.bridges[0].model, BridgeModel::Ruptured);
    assert_eq!(out.particles[0].n_caps, 0);
    let hemi = CapillaryModel::new(opts(Pendular::Hemisphere)).unwrap();
    let out = hemi.compute(&pair(gap), &[R, R], s).unwrap();
    assert_eq!(out.bridges[0].model, BridgeModel::PendularHemisphere);
    assert_eq!(out.bridges[0].volume, None);
}

/// The Young–Laplace model is deterministic: the same result, bit for bit, on 1 and 2 threads (its table is
/// built in parallel), on the 404-sphere packing at 50 kPa.
#[test]
fn young_laplace_model_is_the_same_for_any_thread_count() {
    use unsatdem::capillary::{BridgeModel, Pendular};
    let pk = unsatdem::geometry::read_packing(
        &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/capillary/packing400.csv"),
    )
    .unwrap();
    let run = |threads: usize| {
        let model = CapillaryModel::new(CapillaryOptions {
            pendular: Pendular::YoungLaplace,
            ..CapillaryOptions::default()
        })
        .unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| model.compute(&pk.centres, &pk.radii, 50e3).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert!(
        a.bridges
            .iter()
            .any(|b| b.model == BridgeModel::YoungLaplace)
    );
    assert_eq!(a, b);
}

/// Prints the table of docs/capillary.md §4 (toroidal against Young–Laplace: force and filling angles at
/// contact, rupture gap; 20/50/100 kPa, R_A = 10 µm, R_B/R_A = 1 and 3, θ = 0).
#[test]
fn print_toroidal_error_against_young_laplace() {
    use unsatdem::capillary::{young_laplace_bridge, young_laplace_rupture};
    println!(
        "| R_B/R_A | s (kPa) | F YL (µN) | F toroidal | δ_A YL (°) | δ_A toroidal | δ_B YL (°) | δ_B toroidal | rupture YL (µm) | rupture toroidal |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for ratio in [1.0, 3.0] {
        for s in [20e3, 50e3, 100e3] {
            let (ra, rb) = (R, ratio * R);
            let yl = young_laplace_bridge(ra, rb, 0.0, s, GAMMA, 0.0).unwrap();
            let t = toroidal_bridge(ra, rb, ra + rb, s, GAMMA).unwrap();
            let f_t = (PI * ra * ra * s + 2.0 * PI * GAMMA * ra) * t.theta_a.sin().powi(2);
            let (d_yl, _) = young_laplace_rupture(ra, rb, s, GAMMA, 0.0);
            let (mut lo, mut hi) = (0.0, d_yl);
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if toroidal_bridge(ra, rb, ra + rb + m, s, GAMMA).is_some() {
                    lo = m
                } else {
                    hi = m
                }
            }
            let pct = |a: f64, b: f64| format!("{:+.2} %", 100.0 * (a / b - 1.0));
            println!(
                "| {ratio} | {:.0} | {:.4} | {} | {:.3} | {} | {:.3} | {} | {:.4} | {} |",
                s / 1e3,
                yl.force * 1e6,
                pct(f_t, yl.force),
                yl.delta_a.to_degrees(),
                pct(t.theta_a, yl.delta_a),
                yl.delta_b.to_degrees(),
                pct(t.theta_b, yl.delta_b),
                d_yl * 1e6,
                pct(lo, d_yl)
            );
        }
    }
}
