//! Van Genuchten fit (model.md §4): Sr = [1 + (α·s)^n]^−m, m = 1 − 1/n, by Levenberg–Marquardt; air-entry value
//! and residual suction from the tangent to Sr(ln s) at its inflection.

use unsatdem::pore::{FitError, fit_van_genuchten, vg_saturation};

fn points(alpha: f64, n: f64) -> Vec<(f64, f64)> {
    (0..15)
        .map(|i| {
            let s = 5e3 * 40f64.powf(i as f64 / 14.0);
            (s, vg_saturation(s, alpha, n))
        })
        .collect()
}

#[test]
fn recovers_exact_curves() {
    for (alpha, n) in [(5e-5, 3.5), (2e-4, 1.6), (3e-5, 8.0)] {
        let f = fit_van_genuchten(&points(alpha, n)).unwrap();
        assert!((f.alpha / alpha - 1.0).abs() < 1e-6, "{alpha} {n}: {f:?}");
        assert!((f.n / n - 1.0).abs() < 1e-6, "{alpha} {n}: {f:?}");
        assert!((f.m - (1.0 - 1.0 / n)).abs() < 1e-12);
        assert!(f.r2 > 1.0 - 1e-12);
        assert_eq!(f.points, 15);
    }
}

#[test]
fn air_entry_and_residual_follow_the_inflection_tangent() {
    let (alpha, n) = (5e-5, 3.5);
    let f = fit_van_genuchten(&points(alpha, n)).unwrap();
    // Inflection of Sr(x), x = ln s, found numerically: the steepest point.
    let sr = |x: f64| vg_saturation(x.exp(), f.alpha, f.n);
    let slope = |x: f64| (sr(x + 1e-5) - sr(x - 1e-5)) / 2e-5;
    let (mut lo, mut hi) = (5e3f64.ln(), 5e5f64.ln());
    for _ in 0..200 {
        let (a, b) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if slope(a) < slope(b) { hi = b } else { lo = a }
    }
    let xi = 0.5 * (lo + hi);
    assert!((xi.exp() / f.inflection - 1.0).abs() < 1e-4);
    let (k, y) = (slope(xi), sr(xi));
    let ae = (xi + (1.0 - y) / k).exp();
    let res = (xi - y / k).exp();
    assert!(
        (ae / f.air_entry - 1.0).abs() < 1e-4,
        "{ae} vs {}",
        f.air_entry
    );
    assert!(
        (res / f.residual_suction - 1.0).abs() < 1e-4,
        "{res} vs {}",
        f.residual_suction
    );
    assert!(f.air_entry < f.inflection && f.inflection < f.residual_suction);
}

#[test]
fn degenerate_data_is_refused() {
    assert_eq!(
        fit_van_genuchten(&[(1e4, 1.0), (2e4, 0.5)]),
        Err(FitError::TooFewPoints(2))
    );
    // Points at s = 0 do not count.
    assert_eq!(
        fit_van_genuchten(&[(0.0, 1.0), (1e4, 1.0), (2e4, 0.5)]),
        Err(FitError::TooFewPoints(2))
    );
    assert_eq!(
        fit_van_genuchten(&[(1e4, 1.0), (2e4, 1.0), (3e4, 1.0)]),
        Err(FitError::NoVariation(1.0))
    );
    assert!(matches!(
        fit_van_genuchten(&[(1e4, f64::NAN), (2e4, 1.0), (3e4, 0.5)]),
        Err(FitError::NotFinite(..))
    ));
}
