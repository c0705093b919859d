//! Agreement with the independent reference implementation (`tests/data/capillary/`, origins in its README):
//! identical point counts and bridge models, forces and torques to 1e-10 of their scales, angles and r1 to
//! 1e-12 relative. Every row of results_particles.csv and results_bridges.csv is compared.

mod capillary_common;

use capillary_common::{Row, configs, read_csv, rel};
use glam::DVec3;
use std::collections::BTreeMap;
use unsatdem::capillary::{
    CapillaryModel, CapillaryOptions, LineCap, NoToroidalRoot, fibonacci_lattice, hemisphere_caps,
    meniscus_radius, toroidal_roots, triangle_angles,
};

const GAMMA: f64 = 0.0728;

fn no_root(s: &str) -> NoToroidalRoot {
    match s {
        "drop" => NoToroidalRoot::Drop,
        "hemisphere" => NoToroidalRoot::Hemisphere,
        _ => panic!("no_toroidal_root {s}"),
    }
}

fn line_cap(s: &str) -> LineCap {
    match s {
        "max" => LineCap::Deepest,
        "nearest" => LineCap::Nearest,
        "first" => LineCap::First,
        _ => panic!("line_cap {s}"),
    }
}

fn opts(p: usize, ntr: &str, lc: &str) -> CapillaryOptions {
    CapillaryOptions {
        lattice: p,
        no_toroidal_root: no_root(ntr),
        line_cap: line_cap(lc),
        ..CapillaryOptions::default()
    }
}

#[test]
fn fibonacci_lattice_matches_reference() {
    let rows = read_csv("fibonacci_P1001.csv");
    let pts = fibonacci_lattice(1001);
    assert_eq!(rows.len(), 1001);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row.s("i").parse::<i64>().unwrap(), k as i64 - 500);
        let d = (pts[k] - row.v3("x", "y", "z")).abs().max_element();
        assert!(d <= 4.0 * f64::EPSILON, "point {k}: {d:e}");
    }
}

#[test]
fn every_particle_row_matches() {
    let cfg = configs();
    let rows = read_csv("results_particles.csv");
    let mut groups: BTreeMap<(String, String, usize, String, String), Vec<&Row>> = BTreeMap::new();
    for r in &rows {
        let key = (
            r.s("config").to_string(),
            r.s("suction").to_string(),
            r.u("P"),
            r.s("no_toroidal_root").to_string(),
            r.s("line_cap").to_string(),
        );
        groups.entry(key).or_default().push(r);
    }
    let mut models: BTreeMap<(usize, String, String), CapillaryModel> = BTreeMap::new();
    let (mut worst_f, mut worst_t, mut worst_a) = (0.0f64, 0.0f64, 0.0f64);
    let mut compared = 0;
    for ((config, suction, p, ntr, lc), group) in &groups {
        let model = models
            .entry((*p, ntr.clone(), lc.clone()))
            .or_insert_with(|| CapillaryModel::new(opts(*p, ntr, lc)).unwrap());
        let (centres, radii) = &cfg[config];
        let s: f64 = suction.parse().unwrap();
        let res = model.compute(centres, radii, s).unwrap();
        assert_eq!(
            group.len(),
            radii.len(),
            "{config} {suction}: one row per particle"
        );
        for row in group {
            let k = row.u("particle");
            let got = &res.particles[k];
            let what = format!("{config} s={suction} P={p} {ntr} {lc} particle {k}");
            assert_eq!(got.n_caps as usize, row.u("n_caps"), "{what}: n_caps");
            assert_eq!(got.n_inside as usize, row.u("n_inside"), "{what}: n_inside");
            assert_eq!(got.n_line as usize, row.u("n_line"), "{what}: n_line");
            let r = radii[k];
            let f_scale = s * std::f64::consts::PI * r * r + 2.0 * std::f64::consts::PI * GAMMA * r;
            for (name, v, cols) in [
                ("F", got.force, ["Fx", "Fy", "Fz"]),
                ("Fp", got.pressure, ["Fpx", "Fpy", "Fpz"]),
                ("Ft", got.tension, ["Ftx", "Fty", "Ftz"]),
            ] {
                let e = (v - row.v3(cols[0], cols[1], cols[2])).abs().max_element() / f_scale;
                worst_f = worst_f.max(e);
                assert!(e <= 1e-10, "{what}: {name} off by {e:e} of s·π·R² + 2πγR");
            }
            let l = (4.0 * std::f64::consts::PI * r * r / *p as f64).sqrt();
            let t_scale = GAMMA * r * l * got.n_line as f64;
            let et = (got.torque - row.v3("Tx", "Ty", "Tz")).abs().max_element();
            assert!(
                et <= 1e-10 * t_scale,
                "{what}: torque off by {et:e} (scale {t_scale:e})"
            );
            if t_scale > 0.0 {
                worst_t = worst_t.max(et / t_scale);
            }
            let ea = rel(got.area, row.f("area")).max(rel(got.line_length, row.f("line_length")));
            worst_a = worst_a.max(ea);
            assert!(
                ea <= 1e-12,
                "{what}: area or line length off by {ea:e} relative"
            );
            compared += 1;
        }
    }
    assert_eq!(compared, rows.len());
    println!(
        "{compared} particle rows: max |ΔF|/(sπR²+2πγR) = {worst_f:.2e}, max |ΔT|/(γRl·n_line) = {worst_t:.2e}, max rel Δarea/line = {worst_a:.2e}"
    );
}

#[test]
fn every_bridge_row_matches() {
    let cfg = configs();
    let rows = read_csv("results_bridges.csv");
    let mut groups: BTreeMap<(String, String, String), Vec<&Row>> = BTreeMap::new();
    for r in &rows {
        let key = (
            r.s("config").to_string(),
            r.s("suction").to_string(),
            r.s("no_toroidal_root").to_string(),
        );
        groups.entry(key).or_default().push(r);
    }
    let (mut worst_angle, mut worst_r) = (0.0f64, 0.0f64);
    let mut compared = 0;
    // Configs × suctions × policies with no bridge at all have no rows: check those give none too.
    for (config, (centres, radii)) in &cfg {
        for suction in ["10000.0", "20000.0", "50000.0", "100000.0", "200000.0"] {
            for ntr in ["hemisphere", "drop"] {
                let key = (config.clone(), suction.to_string(), ntr.to_string());
                let Some(group) = groups.get(&key) else {
                    let has_any = rows
                        .iter()
                        .any(|r| r.s("config") == config && r.s("suction") == suction);
                    if has_any {
                        panic!("{key:?}: rows for another policy but not this one");
                    }
                    continue;
                };
                let model = CapillaryModel::new(opts(1001, ntr, "max")).unwrap();
                let s: f64 = suction.parse().unwrap();
                let res = model.compute(centres, radii, s).unwrap();
                assert_eq!(res.bridges.len(), group.len(), "{key:?}: bridge count");
                for (b, row) in res.bridges.iter().zip(group) {
                    let what = format!("{key:?} bridge {}-{}", b.i, b.j);
                    assert_eq!(
                        (b.i as usize, b.j as usize),
                        (row.u("i"), row.u("j")),
                        "{what}"
                    );
                    assert_eq!(b.model.name(), row.s("model"), "{what}: model");
                    assert_eq!(b.isolated, row.b("isolated"), "{what}: isolated");
                    let d = row.f("d");
                    assert!((b.gap - row.f("gap")).abs() <= 1e-14 * d, "{what}: gap");
                    for (got, col) in [(b.theta_i, "theta_i"), (b.theta_j, "theta_j")] {
                        let e = rel(got, row.f(col));
                        worst_angle = worst_angle.max(e);
                        assert!(e <= 1e-12, "{what}: {col} off by {e:e} relative");
                    }
                    let e1 = rel(b.r1, row.f("r1"));
                    let e2 = (b.r2 - row.f("r2")).abs() / (b.r1 + b.r2.abs());
                    worst_r = worst_r.max(e1).max(e2);
                    assert!(e1 <= 1e-12 && e2 <= 1e-12, "{what}: r1 {e1:e}, r2 {e2:e}");
                    // The hemisphere angles (before recomputation) from the stage function.
                    let (ri, rj) = (radii[b.i as usize], radii[b.j as usize]);
                    let hemi = hemisphere_caps(ri, rj, d, meniscus_radius(s, 0.0728)).unwrap();
                    for (got, col) in [
                        (hemi.theta_a, "hemi_theta_i"),
                        (hemi.theta_b, "hemi_theta_j"),
                    ] {
                        let e = rel(got, row.f(col));
                        worst_angle = worst_angle.max(e);
                        assert!(e <= 1e-12, "{what}: {col} off by {e:e} relative");
                    }
                    compared += 1;
                }
            }
        }
    }
    assert_eq!(compared, rows.len());
    println!(
        "{compared} bridge rows: max rel angle error {worst_angle:.2e}, max rel r1/r2 error {worst_r:.2e}"
    );
}

#[test]
fn pair_geometry_matches() {
    let rows = read_csv("pair_geometry.csv");
    let mut worst = 0.0f64;
    for row in &rows {
        let (ra, rb, d, s) = (row.f("RA"), row.f("RB"), row.f("d"), row.f("suction"));
        let what = format!("RA={ra:e} RB={rb:e} gap={:e} s={s}", row.f("gap"));
        let r = meniscus_radius(s, GAMMA);
        let hemi = hemisphere_caps(ra, rb, d, r);
        assert_eq!(hemi.is_some(), row.b("hemi_bridge"), "{what}: bridge");
        if let Some(h) = hemi {
            for (got, col) in [(h.theta_a, "hemi_theta_A"), (h.theta_b, "hemi_theta_B")] {
                let e = rel(got, row.f(col));
                worst = worst.max(e);
                assert!(e <= 1e-12, "{what}: {col} {e:e}");
            }
        }
        let roots = toroidal_roots(ra, rb, d, s, GAMMA);
        let n_roots = roots.map_or(0, |t| {
            t.stable.is_some() as usize + t.unstable.is_some() as usize
        });
        assert_eq!(n_roots, row.u("tor_n_roots"), "{what}: root count");
        assert_eq!(n_roots > 0, row.b("tor_exists"), "{what}: exists");
        if let Some(t) = roots {
            let scale = t.r1_hi;
            assert!(
                (t.r1_lo - row.f("r1_lo")).abs() <= 1e-12 * scale,
                "{what}: r1_lo"
            );
            assert!(rel(t.r1_hi, row.f("r1_hi")) <= 1e-12, "{what}: r1_hi");
            let smax = row.f("tor_s_max");
            if smax.is_infinite() {
                assert!(t.s_max.is_infinite(), "{what}: s_max");
            } else {
                assert!(
                    rel(t.s_max, smax) <= 1e-12,
                    "{what}: s_max {} vs {smax}",
                    t.s_max
                );
            }
            if let Some(r1) = t.stable {
                let e = rel(r1, row.f("tor_r1"));
                worst = worst.max(e);
                assert!(e <= 1e-12, "{what}: r1 {e:e}");
                let (ta, tb, h) = triangle_angles(ra, rb, d, r1);
                assert!(rel(h - r1, row.f("tor_r2")) <= 1e-12, "{what}: r2");
                for (got, col) in [(ta, "tor_theta_A"), (tb, "tor_theta_B")] {
                    let e = rel(got, row.f(col));
                    worst = worst.max(e);
                    assert!(e <= 1e-12, "{what}: {col} {e:e}");
                }
                // The exact isolated-cap force of model.md §3.6 with the toroidal angle.
                let pi = std::f64::consts::PI;
                for (rr, th, p, t) in [
                    (ra, ta, "tor_FA_pressure", "tor_FA_tension"),
                    (rb, tb, "tor_FB_pressure", "tor_FB_tension"),
                ] {
                    let s2 = th.sin().powi(2);
                    assert!(rel(pi * rr * rr * s * s2, row.f(p)) <= 1e-12, "{what}: {p}");
                    assert!(
                        rel(2.0 * pi * GAMMA * rr * s2, row.f(t)) <= 1e-12,
                        "{what}: {t}"
                    );
                }
            }
            if let Some(r1u) = t.unstable {
                let e = rel(r1u, row.f("tor_r1_unstable"));
                assert!(e <= 1e-9, "{what}: unstable r1 {e:e}");
            }
        }
    }
    println!(
        "{} pair-geometry rows: max rel error {worst:.2e}",
        rows.len()
    );
}

#[test]
fn single_cap_rows_match() {
    let rows = read_csv("single_caps.csv");
    let mut lattices = BTreeMap::new();
    for row in &rows {
        let p = row.u("P");
        let lat = lattices
            .entry(p)
            .or_insert_with(|| unsatdem::capillary::Lattice::new(p));
        let cap = unsatdem::capillary::Cap {
            axis: row.v3("ax", "ay", "az").normalize(),
            theta: row.f("theta"),
        };
        let (r, s) = (row.f("R"), row.f("suction"));
        let got =
            unsatdem::capillary::lattice_interface(lat, &[cap], r, s, GAMMA, LineCap::Deepest);
        let what = format!("axis {} θ={} P={p}", row.s("axis_name"), cap.theta);
        assert_eq!(got.n_inside as usize, row.u("n_inside"), "{what}");
        assert_eq!(got.n_line as usize, row.u("n_line"), "{what}");
        let f_scale = s * std::f64::consts::PI * r * r + 2.0 * std::f64::consts::PI * GAMMA * r;
        for (v, c) in [
            (got.force, ["Fx", "Fy", "Fz"]),
            (got.pressure, ["Fpx", "Fpy", "Fpz"]),
            (got.tension, ["Ftx", "Fty", "Ftz"]),
        ] {
            let e = (v - row.v3(c[0], c[1], c[2])).abs().max_element() / f_scale;
            assert!(e <= 1e-10, "{what}: force off by {e:e}");
        }
        let l = (4.0 * std::f64::consts::PI * r * r / p as f64).sqrt();
        let et = (got.torque - row.v3("Tx", "Ty", "Tz")).abs().max_element();
        assert!(
            et <= 1e-10 * GAMMA * r * l * got.n_line as f64 + 1e-30,
            "{what}: torque"
        );
        assert!(rel(got.area, row.f("area")) <= 1e-12, "{what}: area");
        assert!(
            rel(got.line_length, row.f("line_length")) <= 1e-12,
            "{what}: line"
        );
        let _ = DVec3::ZERO;
    }
}
