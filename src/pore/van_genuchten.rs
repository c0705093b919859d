//! The van Genuchten retention curve Sr = [1 + (α·s)^n]^−m, m = 1 − 1/n (model.md §4), fitted by least
//! squares (Levenberg–Marquardt) in the parameters ln α and ln(n − 1), which keep α > 0 and n > 1.
//! Air-entry value and residual suction come from the tangent to Sr(ln s) at its inflection.

use serde::{Deserialize, Serialize};

/// A fitted curve. Suctions in Pa, α in 1/Pa.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VgFit {
    /// α (1/Pa).
    pub alpha: f64,
    /// n (> 1).
    pub n: f64,
    /// m = 1 − 1/n.
    pub m: f64,
    /// Coefficient of determination over the fitted points.
    pub r2: f64,
    /// Where the inflection tangent meets Sr = 1.
    pub air_entry: f64,
    /// Where the inflection tangent meets Sr = 0.
    pub residual_suction: f64,
    /// Inflection of Sr(ln s): s_i = α⁻¹·m^(−1/n).
    pub inflection: f64,
    /// Number of points fitted.
    pub points: usize,
}

/// Why a van Genuchten fit was not made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer than three points with s > 0 (the number given).
    #[error("van Genuchten fit needs at least 3 points with s > 0, got {0}")]
    TooFewPoints(usize),
    /// Every point has the same Sr (that value).
    #[error("van Genuchten fit needs points with different Sr (all equal {0})")]
    NoVariation(f64),
    /// A point (s, Sr) that is not finite.
    #[error("van Genuchten fit: non-finite point ({0}, {1})")]
    NotFinite(f64, f64),
}

/// Sr(s) of the van Genuchten curve (model.md §4), m = 1 − 1/n.
pub fn vg_saturation(suction: f64, alpha: f64, n: f64) -> f64 {
    if suction <= 0.0 {
        return 1.0;
    }
    let m = 1.0 - 1.0 / n;
    (-m * softplus(n * (alpha * suction).ln())).exp()
}

/// ln(1 + e^x) without overflow.
fn softplus(x: f64) -> f64 {
    if x > 0.0 {
        x + (-x).exp().ln_1p()
    } else {
        x.exp().ln_1p()
    }
}

fn sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

/// Model value and its derivatives with respect to (ln α, ln(n − 1)) at ln s.
fn model(ln_s: f64, a: f64, b: f64) -> (f64, f64, f64) {
    let n = 1.0 + b.exp();
    let m = 1.0 - 1.0 / n;
    let ln_as = a + ln_s;
    let l = n * ln_as; // ln y, y = (α s)^n
    let sp = softplus(l);
    let sig = sigmoid(l); // y / (1 + y)
    let sr = (-m * sp).exp();
    let d_a = -m * n * sr * sig;
    let d_n = sr * (-sp / (n * n) - m * sig * ln_as);
    (sr, d_a, d_n * (n - 1.0))
}

fn sse(pts: &[(f64, f64)], a: f64, b: f64) -> f64 {
    pts.iter()
        .map(|&(x, y)| {
            let e = model(x, a, b).0 - y;
            e * e
        })
        .sum()
}

/// Least-squares van Genuchten fit of `(suction Pa, Sr)` points (points with s ≤ 0 are ignored).
pub fn fit_van_genuchten(points: &[(f64, f64)]) -> Result<VgFit, FitError> {
    for &(suction, sr) in points {
        if !suction.is_finite() || !sr.is_finite() {
            return Err(FitError::NotFinite(suction, sr));
        }
    }
    // Work in ln s.
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.0 > 0.0)
        .map(|&(s, sr)| (s.ln(), sr))
        .collect();
    if pts.len() < 3 {
        return Err(FitError::TooFewPoints(pts.len()));
    }
    let mean = pts.iter().map(|p| p.1).sum::<f64>() / pts.len() as f64;
    let sst: f64 = pts.iter().map(|p| (p.1 - mean).powi(2)).sum();
    if sst == 0.0 {
        return Err(FitError::NoVariation(mean));
    }
    let (a, b) = lm(&pts, initial_guess(&pts));
    let n = 1.0 + b.exp();
    let alpha = a.exp();
    let m = 1.0 - 1.0 / n;
    let r2 = 1.0 - sse(&pts, a, b) / sst;
    // model.md §4: inflection of Sr(ln s) at (α s_i)^n = 1/m; tangent there to Sr = 1 and Sr = 0.
    let inflection = m.powf(-1.0 / n) / alpha;
    let sr_i = (1.0 + 1.0 / m).powf(-m);
    let slope = -n * (1.0 + 1.0 / m).powf(-m - 1.0);
    let x_i = inflection.ln();
    Ok(VgFit {
        alpha,
        n,
        m,
        r2,
        air_entry: (x_i + (1.0 - sr_i) / slope).exp(),
        residual_suction: (x_i - sr_i / slope).exp(),
        inflection,
        points: pts.len(),
    })
}

/// Best point of a fixed grid over ln α (around the data's suctions) and n.
fn initial_guess(pts: &[(f64, f64)]) -> (f64, f64) {
    let lo = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min) - 3.0;
    let hi = pts.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max) + 3.0;
    let mut best = (f64::INFINITY, 0.0, 0.0);
    const NA: usize = 80;
    for ia in 0..=NA {
        // α = 1/s for s across the data range.
        let a = -(lo + (hi - lo) * ia as f64 / NA as f64);
        for n in [
            1.1, 1.3, 1.6, 2.0, 2.5, 3.0, 4.0, 5.0, 6.5, 8.0, 10.0, 13.0, 17.0, 22.0, 30.0,
        ] {
            let b = (n - 1.0f64).ln();
            let e = sse(pts, a, b);
            if e < best.0 {
                best = (e, a, b);
            }
        }
    }
    (best.1, best.2)
}

/// Levenberg–Marquardt on the two log-parameters.
fn lm(pts: &[(f64, f64)], start: (f64, f64)) -> (f64, f64) {
    let (mut a, mut b) = start;
    let mut cost = sse(pts, a, b);
    let mut lambda = 1e-3;
    for _ in 0..500 {
        let (mut jaa, mut jab, mut jbb, mut ga, mut gb) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(x, y) in pts {
            let (f, da, db) = model(x, a, b);
            let e = f - y;
            jaa += da * da;
            jab += da * db;
            jbb += db * db;
            ga += da * e;
            gb += db * e;
        }
        let mut improved = false;
        while lambda < 1e15 {
            let (aa, bb) = (jaa * (1.0 + lambda) + 1e-300, jbb * (1.0 + lambda) + 1e-300);
            let det = aa * bb - jab * jab;
            if det <= 0.0 || !det.is_finite() {
                lambda *= 10.0;
                continue;
            }
            let step_a = -(bb * ga - jab * gb) / det;
            let step_b = -(aa * gb - jab * ga) / det;
            let trial = sse(pts, a + step_a, b + step_b);
            if trial.is_finite() && trial < cost {
                let rel = (cost - trial) / cost.max(1e-300);
                a += step_a;
                b += step_b;
                cost = trial;
                lambda = (lambda * 0.1).max(1e-12);
                improved = true;
                if rel < 1e-14 || (step_a.abs() < 1e-12 && step_b.abs() < 1e-12) {
                    return (a, b);
                }
                break;
            }
            lambda *= 10.0;
        }
        if !improved {
            break;
        }
    }
    (a, b)
}
