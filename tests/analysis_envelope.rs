//! Strength envelopes (model.md §6): exact recovery on collinear points, φ′, peak and residual states.

use unsatdem::analysis::{fit_envelope, peak_and_residual};

#[test]
fn collinear_points_give_exact_m_and_c() {
    let (m, c) = (1.2, 8e3);
    let pts: Vec<(f64, f64)> = [12e3, 40e3, 75e3, 150e3, 310e3]
        .iter()
        .map(|&p| (p, m * p + c))
        .collect();
    let f = fit_envelope(&pts);
    let l = f.with_intercept.unwrap();
    assert!((l.m - m).abs() < 1e-12 * m);
    assert!((l.c - c).abs() < 1e-9 * c);
    assert!((l.r2.unwrap() - 1.0).abs() < 1e-12);
    // model.md §6: φ′ = asin(3M/(6 + M)).
    let phi = (3.0 * m / (6.0 + m)).asin().to_degrees();
    assert!((l.phi_deg.unwrap() - phi).abs() < 1e-9);
    // Through the origin the same points give a slope above M (the intercept is absorbed) and R² < 1.
    let o = f.through_origin.unwrap();
    assert!(o.m > m && o.c == 0.0 && o.r2.unwrap() < 1.0);

    let origin: Vec<(f64, f64)> = pts.iter().map(|&(p, _)| (p, m * p)).collect();
    let g = fit_envelope(&origin);
    assert!((g.through_origin.unwrap().m - m).abs() < 1e-12 * m);
    assert!(g.with_intercept.unwrap().c.abs() < 1e-9);
}

#[test]
fn degenerate_point_sets_give_no_line() {
    let one = fit_envelope(&[(10e3, 12e3)]);
    assert!(one.with_intercept.is_none());
    assert!((one.through_origin.unwrap().m - 1.2).abs() < 1e-12);
    let same_p = fit_envelope(&[(10e3, 12e3), (10e3, 13e3)]);
    assert!(same_p.with_intercept.is_none());
    assert!(fit_envelope(&[]).through_origin.is_none());
    // M = 3 is the largest slope with a friction angle (3M/(6 + M) = 1 → 90°).
    let steep = fit_envelope(&[(1.0, 4.0), (2.0, 8.0)]);
    assert!(steep.through_origin.unwrap().phi_deg.is_none());
}

#[test]
fn peak_and_residual_of_a_test() {
    // q rises to 50 kPa at 3 %, softens to 40 kPa from 10 % on; rows every 0.5 % to 20 %.
    let rows: Vec<(f64, f64, f64)> = (0..=40)
        .map(|k| {
            let e = k as f64 * 0.005;
            let q = if e <= 0.03 {
                50e3 * e / 0.03
            } else {
                (50e3 - 10e3 * (e - 0.03) / 0.07).max(40e3)
            };
            (e, q, 20e3 + q / 3.0)
        })
        .collect();
    let s = peak_and_residual(&rows).unwrap();
    assert!((s.peak_q - 50e3).abs() < 1e-6);
    assert!((s.peak_axial_strain - 0.03).abs() < 1e-12);
    assert!((s.p_peak - (20e3 + 50e3 / 3.0)).abs() < 1e-6);
    // Last 2 %: the rows at 18, 18.5, 19, 19.5 and 20 %.
    assert_eq!(s.residual_rows, 5);
    assert!((s.residual_q - 40e3).abs() < 1e-6);
    assert!(peak_and_residual(&[]).is_none());
}

#[test]
fn r2_through_the_origin_is_uncentred_and_with_intercept_centred() {
    // Points (p, q) = (1, 1), (2, 3), (3, 2), worked by hand:
    // through the origin: M = Σpq/Σp² = 13/14; residuals q − M·p = 1/14, 16/14, −11/14, so
    //   SS_res = (1 + 256 + 121)/196 = 27/14 and Σq² = 14: R² = 1 − (27/14)/14 = 169/196
    //   (the centred form would give 1 − (27/14)/2 = 1/28);
    // with intercept: p̄ = q̄ = 2, Sxx = 2, Sxy = 1, so M = 1/2 and c = 1; residuals −1/2, 1, −1/2, so
    //   SS_res = 3/2 and Σ(q − q̄)² = 2: R² = 1 − (3/2)/2 = 1/4.
    let f = fit_envelope(&[(1.0, 1.0), (2.0, 3.0), (3.0, 2.0)]);
    let o = f.through_origin.unwrap();
    assert!((o.m - 13.0 / 14.0).abs() < 1e-15);
    assert!((o.r2.unwrap() - 169.0 / 196.0).abs() < 1e-15);
    let l = f.with_intercept.unwrap();
    assert!((l.m - 0.5).abs() < 1e-15 && (l.c - 1.0).abs() < 1e-15);
    assert!((l.r2.unwrap() - 0.25).abs() < 1e-15);
}
