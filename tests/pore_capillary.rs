//! PM wetted area against the capillary model's wetted area on the same packing (issue 5; the paper reports
//! R² = 0.99 on 22 particles): the 22-sphere cluster, open faces, h = 0.5 µm, 10–100 kPa.
//!
//! Where every bridge of the capillary model keeps the hemisphere geometry (model.md §3.1; here 10–30 kPa), an
//! isolated bridge wets each sphere up to the tangent points of the circle of radius r tangent to both
//! spheres — the same caps as the PM's liquid ring. There the PM area differs from the capillary one by
//! the PM's film error (the film meets the sphere tangentially and is thinner than h/2 within
//! s* = √(h/(1/R + 1/r)) of the rim, see `pore_analytic`): per particle |PM − cap| ≤ ε·cap with
//! ε = max over spheres of 2πρ_rim·s*/(2πR·x_t). Hence the identity-line R² over those points must be at
//! least 1 − ε²·Σ cap² / Σ (PM − mean PM)². Above 30 kPa the capillary model replaces isolated bridges by
//! the smaller toroidal ones or drops them (model.md §3.3), a different model of the same liquid: reported only.

use glam::DVec3;
use std::path::PathBuf;
use unsatdem::capillary::{BridgeModel, CapillaryModel, CapillaryOptions};
use unsatdem::geometry::{Aabb, read_packing};
use unsatdem::pore::{FaceBoundary, PmOptions, drainage_curve};

const GAMMA: f64 = 0.0728;

/// Film-error bound of a pendular cap (sphere R, meniscus r, voxel h): see `pore_analytic`.
fn film_bound(big_r: f64, r: f64, h: f64) -> f64 {
    let rho0 = ((big_r + r).powi(2) - big_r * big_r).sqrt();
    let xt = big_r * r / (big_r + r);
    let rim = big_r * rho0 / (big_r + r);
    let s_star = (h / (1.0 / big_r + 1.0 / r)).sqrt();
    rim * s_star / (big_r * xt)
}

/// (Pearson r² of the linear fit, identity-line R²) of `pm` against `cap`.
fn r2(cap: &[f64], pm: &[f64]) -> (f64, f64) {
    let n = cap.len() as f64;
    let (mx, my) = (cap.iter().sum::<f64>() / n, pm.iter().sum::<f64>() / n);
    let sxy: f64 = cap.iter().zip(pm).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = cap.iter().map(|x| (x - mx).powi(2)).sum();
    let syy: f64 = pm.iter().map(|y| (y - my).powi(2)).sum();
    let sse: f64 = cap.iter().zip(pm).map(|(x, y)| (y - x).powi(2)).sum();
    (sxy * sxy / (sxx * syy), 1.0 - sse / syy)
}

#[test]
fn pm_wetted_area_against_the_capillary_model() {
    let p = read_packing(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/pore/cluster22.csv"),
    )
    .unwrap();
    let b = Aabb::new(DVec3::ZERO, DVec3::new(104e-6, 88e-6, 92e-6));
    let h = 0.5e-6;
    let suctions: Vec<f64> = (1..=10).map(|i| i as f64 * 10e3).collect();
    let mut opts = PmOptions::new(h);
    opts.walls = FaceBoundary::Open;
    let pm = drainage_curve(&p, &b, &suctions, GAMMA, &opts).unwrap();
    let model = CapillaryModel::new(CapillaryOptions::default()).unwrap();
    let (mut all_cap, mut all_pm) = (Vec::new(), Vec::new());
    let (mut hemi_cap, mut hemi_pm) = (Vec::new(), Vec::new());
    let mut eps: f64 = 0.0;
    println!(
        "suction_kPa  PM_area_m2  cap_area_m2  ratio  r2_pearson  bridges  toroidal  ruptured"
    );
    for (k, &s) in suctions.iter().enumerate() {
        let c = model.compute(&p.centres, &p.radii, s).unwrap();
        let cap: Vec<f64> = c.particles.iter().map(|q| q.area).collect();
        let pmk = &pm.steps[k].particle_area;
        let (tc, tp) = (cap.iter().sum::<f64>(), pmk.iter().sum::<f64>());
        let count = |m: BridgeModel| c.bridges.iter().filter(|b| b.model == m).count();
        let (tor, rup) = (count(BridgeModel::Toroidal), count(BridgeModel::Ruptured));
        println!(
            "{:>11} {:>11.4e} {:>12.4e} {:>6.3} {:>11.4} {:>8} {:>9} {:>9}",
            s / 1e3,
            tp,
            tc,
            tp / tc,
            r2(&cap, pmk).0,
            c.bridges.len(),
            tor,
            rup
        );
        assert!(!pm.steps[k].extrapolated);
        all_cap.extend_from_slice(&cap);
        all_pm.extend_from_slice(pmk);
        if tor == 0 && rup == 0 {
            hemi_cap.extend_from_slice(&cap);
            hemi_pm.extend_from_slice(pmk);
            let r = 2.0 * GAMMA / s;
            for &big_r in &p.radii {
                eps = eps.max(film_bound(big_r, r, h));
            }
        }
    }
    let (pearson, identity) = r2(&all_cap, &all_pm);
    println!(
        "10–100 kPa, {} points: Pearson r² {pearson:.4}, identity R² {identity:.4}",
        all_cap.len()
    );
    assert!(!hemi_cap.is_empty(), "no suction in the hemisphere regime");
    let (hp, hi) = r2(&hemi_cap, &hemi_pm);
    let n = hemi_pm.len() as f64;
    let mean = hemi_pm.iter().sum::<f64>() / n;
    let spread: f64 = hemi_pm.iter().map(|y| (y - mean).powi(2)).sum();
    let floor = 1.0 - eps * eps * hemi_cap.iter().map(|x| x * x).sum::<f64>() / spread;
    println!(
        "hemisphere regime, {} points: Pearson r² {hp:.4}, identity R² {hi:.4} (bound {floor:.4}, ε = {eps:.3})",
        hemi_cap.len()
    );
    assert!(
        hi >= floor,
        "identity R² {hi} below the film-error bound {floor}"
    );
}
