//! Strength envelopes (model.md §6): peak and residual states of triaxial tests and least-squares lines
//! q = M·p and q = M·p + c through them.

use serde::{Deserialize, Serialize};

/// One fitted line q = M·p + c.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LineFit {
    /// Slope M.
    pub m: f64,
    /// Intercept c (Pa); 0 for the line through the origin.
    pub c: f64,
    /// Coefficient of determination 1 − SS_res/SS_tot: about the mean q for the line with intercept, about
    /// q = 0 (SS_tot = Σq²) for the line through the origin; None when SS_tot = 0.
    pub r2: Option<f64>,
    /// Friction angle φ′ = asin(3M/(6 + M)) in degrees; None where 3M/(6 + M) ∉ [−1, 1].
    pub phi_deg: Option<f64>,
}

/// The two least-squares envelopes through a set of (p, q) points.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnvelopeFit {
    /// Number of points.
    pub n: usize,
    /// q = M·p; None without a point of p ≠ 0.
    pub through_origin: Option<LineFit>,
    /// q = M·p + c; None with fewer than two distinct p.
    pub with_intercept: Option<LineFit>,
}

/// The line q = M·p + c with its R² = 1 − SS_res/SS_tot, SS_tot the given total sum of squares.
fn line(points: &[(f64, f64)], m: f64, c: f64, ss_tot: f64) -> LineFit {
    let ss_res: f64 = points.iter().map(|p| (p.1 - m * p.0 - c).powi(2)).sum();
    // model.md §6: φ′ = asin(3M/(6 + M)) (triaxial compression).
    let sin_phi = 3.0 * m / (6.0 + m);
    LineFit {
        m,
        c,
        r2: (ss_tot > 0.0).then(|| 1.0 - ss_res / ss_tot),
        phi_deg: (sin_phi.abs() <= 1.0).then(|| sin_phi.asin().to_degrees()),
    }
}

/// Least-squares envelopes through (p, q) points (Pa).
pub fn fit(points: &[(f64, f64)]) -> EnvelopeFit {
    let n = points.len();
    let spp: f64 = points.iter().map(|p| p.0 * p.0).sum();
    let spq: f64 = points.iter().map(|p| p.0 * p.1).sum();
    // docs/analysis.md, "Over a set of tests": a regression through the origin has no mean to explain, so its
    // R² is the uncentred one, 1 − Σ(q − M·p)²/Σq² (the centred form can go negative for a good fit).
    let sqq: f64 = points.iter().map(|p| p.1 * p.1).sum();
    let through_origin = (spp > 0.0).then(|| line(points, spq / spp, 0.0, sqq));
    let with_intercept = if n >= 2 {
        let nf = n as f64;
        let mp = points.iter().map(|p| p.0).sum::<f64>() / nf;
        let mq = points.iter().map(|p| p.1).sum::<f64>() / nf;
        let sxx: f64 = points.iter().map(|p| (p.0 - mp).powi(2)).sum();
        let sxy: f64 = points.iter().map(|p| (p.0 - mp) * (p.1 - mq)).sum();
        let ss_tot: f64 = points.iter().map(|p| (p.1 - mq).powi(2)).sum();
        (sxx > 0.0).then(|| {
            let m = sxy / sxx;
            line(points, m, mq - m * mp, ss_tot)
        })
    } else {
        None
    };
    EnvelopeFit {
        n,
        through_origin,
        with_intercept,
    }
}

/// Peak and residual state of one triaxial test (model.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StrengthPoint {
    /// Maximum q over the test (Pa).
    pub peak_q: f64,
    /// Axial strain at the peak row.
    pub peak_axial_strain: f64,
    /// p at the peak row (Pa).
    pub p_peak: f64,
    /// Mean q over the rows within the last 2 % axial strain (Pa).
    pub residual_q: f64,
    /// Mean p over those rows (Pa).
    pub p_residual: f64,
    /// Number of those rows.
    pub residual_rows: usize,
}

/// Width of the residual window in axial strain (model.md §6: the last 2 %).
pub const RESIDUAL_WINDOW: f64 = 0.02;

/// Peak and residual from rows (axial strain, q, p), in test order. None when empty or non-finite.
pub fn peak_and_residual(rows: &[(f64, f64, f64)]) -> Option<StrengthPoint> {
    let rows: Vec<_> = rows
        .iter()
        .copied()
        .filter(|r| r.0.is_finite() && r.1.is_finite() && r.2.is_finite())
        .collect();
    let peak = rows
        .iter()
        .copied()
        .reduce(|a, b| if b.1 > a.1 { b } else { a })?;
    let end = rows.iter().map(|r| r.0).fold(f64::NEG_INFINITY, f64::max);
    // A row recorded exactly at the window's start belongs to it despite round-off in the strains.
    let start = end - RESIDUAL_WINDOW * (1.0 + 1e-9);
    let tail: Vec<_> = rows.iter().filter(|r| r.0 >= start).collect();
    let k = tail.len() as f64;
    Some(StrengthPoint {
        peak_q: peak.1,
        peak_axial_strain: peak.0,
        p_peak: peak.2,
        residual_q: tail.iter().map(|r| r.1).sum::<f64>() / k,
        p_residual: tail.iter().map(|r| r.2).sum::<f64>() / k,
        residual_rows: tail.len(),
    })
}
