//! The paper's kinds of figures (model.md §7) built from plain data in SI units (Pa, fractions, N); display
//! units are kPa, %, µN. Strains are positive in compression.

use super::chart::{BarsChart, Chart, RoseChart, Series, Style, XyChart};
use crate::analysis::{AngularDistribution, EnvelopeFit, Histogram, SwccSummary};
use std::f64::consts::PI;

/// One labelled curve of (x, y) points in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// The points (x, y) in SI units.
    pub points: Vec<(f64, f64)>,
}

impl Curve {
    /// A curve `label` through `points`.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
        }
    }
}

const KPA: f64 = 1e-3;
const PERCENT: f64 = 100.0;
const MICRO_N: f64 = 1e6;

fn scaled(curves: &[Curve], sx: f64, sy: f64, style: Style) -> Vec<Series> {
    curves
        .iter()
        .map(|c| {
            let pts = c.points.iter().map(|&(x, y)| (x * sx, y * sy)).collect();
            Series::new(c.label.clone(), pts, style)
        })
        .collect()
}

fn xy(title: &str, x: &str, y: &str, series: Vec<Series>) -> XyChart {
    XyChart {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        series,
        log_x: false,
        x_range: None,
        y_range: None,
    }
}

const AXIAL: &str = "axial strain εa (%)";
const SUCTION: &str = "matric suction s (kPa)";
const EV: &str = "volumetric strain εv (%, compression +)";

/// Deviator stress q = σ1 − σ3 against axial strain; points (εa, q).
pub fn deviator_stress(tests: &[Curve]) -> Chart {
    let s = scaled(tests, PERCENT, KPA, Style::Line);
    Chart::Xy(xy("Deviator stress", AXIAL, "deviator stress q (kPa)", s))
}

/// Volumetric strain against axial strain; points (εa, εv).
pub fn volumetric_strain_axial(tests: &[Curve]) -> Chart {
    let s = scaled(tests, PERCENT, PERCENT, Style::Line);
    Chart::Xy(xy("Volumetric strain", AXIAL, EV, s))
}

/// Void ratio against axial strain; points (εa, e).
pub fn void_ratio_axial(tests: &[Curve]) -> Chart {
    let s = scaled(tests, PERCENT, 1.0, Style::Line);
    Chart::Xy(xy("Void ratio", AXIAL, "void ratio e (–)", s))
}

/// Volumetric strain against suction; points (s, εv).
pub fn volumetric_strain_suction(curves: &[Curve]) -> Chart {
    let s = scaled(curves, KPA, PERCENT, Style::LinePoints);
    Chart::Xy(xy("Volumetric strain during drying", SUCTION, EV, s))
}

/// Void ratio against suction; points (s, e).
pub fn void_ratio_suction(curves: &[Curve]) -> Chart {
    let s = scaled(curves, KPA, 1.0, Style::LinePoints);
    Chart::Xy(xy(
        "Void ratio during drying",
        SUCTION,
        "void ratio e (–)",
        s,
    ))
}

/// Degree of saturation against suction (linear axis); points (s, Sr).
pub fn sr_suction(curves: &[Curve]) -> Chart {
    let s = scaled(curves, KPA, 1.0, Style::LinePoints);
    let mut c = xy(
        "Degree of saturation",
        SUCTION,
        "degree of saturation Sr (–)",
        s,
    );
    c.y_range = Some((0.0, 1.05));
    Chart::Xy(c)
}

/// Coordination number against suction; one curve per quantity or test, points (s, Z).
pub fn coordination_suction(curves: &[Curve]) -> Chart {
    let s = scaled(curves, KPA, 1.0, Style::LinePoints);
    Chart::Xy(xy(
        "Coordination number",
        SUCTION,
        "coordination number (–)",
        s,
    ))
}

/// Any quantity against suction (e.g. mean capillary force, bridge counts): points (s, y·y_scale).
pub fn against_suction(title: &str, y_label: &str, curves: &[Curve], y_scale: f64) -> Chart {
    Chart::Xy(xy(
        title,
        SUCTION,
        y_label,
        scaled(curves, KPA, y_scale, Style::LinePoints),
    ))
}

/// Water-retention curve on a logarithmic suction axis: resolved and extrapolated points (s, Sr) and the
/// van Genuchten fit when given.
pub fn swcc(
    resolved: &[(f64, f64)],
    extrapolated: &[(f64, f64)],
    fit: Option<&SwccSummary>,
) -> Chart {
    let mut series = vec![Series::new(
        "pore-morphology Sr",
        resolved.iter().map(|&(s, sr)| (s * KPA, sr)).collect(),
        Style::Points,
    )];
    if !extrapolated.is_empty() {
        series.push(Series::new(
            "beyond voxel resolution (from the fit)",
            extrapolated.iter().map(|&(s, sr)| (s * KPA, sr)).collect(),
            Style::Points,
        ));
    }
    let xs: Vec<f64> = resolved
        .iter()
        .chain(extrapolated)
        .map(|p| p.0)
        .filter(|s| *s > 0.0)
        .collect();
    if let Some(f) = fit {
        let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().copied().fold(0.0_f64, f64::max);
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            (0.01 / f.alpha, 100.0 / f.alpha)
        };
        let k = 200;
        let pts = (0..=k)
            .map(|i| {
                let s = lo * (hi / lo).powf(i as f64 / k as f64);
                (s * KPA, f.sr(s))
            })
            .collect();
        series.push(Series::new(
            format!(
                "van Genuchten α = {:.3e} 1/kPa, n = {:.3}, R² = {:.4}",
                f.alpha / KPA,
                f.n,
                f.r2
            ),
            pts,
            Style::Line,
        ));
    }
    let mut c = xy(
        "Soil-water characteristic curve",
        "matric suction s (kPa, log scale)",
        "degree of saturation Sr (–)",
        series,
    );
    c.log_x = true;
    c.y_range = Some((0.0, 1.05));
    Chart::Xy(c)
}

/// χ against Sr with the line χ = Sr; points (Sr, χ).
pub fn chi_sr(curves: &[Curve]) -> Chart {
    let mut series = scaled(curves, 1.0, 1.0, Style::Points);
    series.push(Series::new("χ = Sr", vec![(0.0, 0.0), (1.0, 1.0)], Style::Dashed).with_colour(7));
    let mut c = xy(
        "Effective stress parameter",
        "degree of saturation Sr (–)",
        "effective stress parameter χ (–)",
        series,
    );
    c.x_range = Some((0.0, 1.0));
    Chart::Xy(c)
}

/// Histogram of force magnitudes (counts per bin) with its mean; `what` names the forces
/// (e.g. "contact", "capillary").
pub fn force_histogram(h: &Histogram, what: &str) -> Chart {
    let bins = h
        .counts
        .iter()
        .enumerate()
        .map(|(k, &n)| (h.edge(k) * MICRO_N, h.edge(k + 1) * MICRO_N, n as f64))
        .collect();
    let peak = h.counts.iter().copied().max().unwrap_or(0) as f64;
    let mean = h.mean * MICRO_N;
    Chart::Bars(BarsChart {
        title: format!("{} force magnitudes", capitalised(what)),
        x_label: format!("|f| (µN), bins of {} µN", h.bin_width * MICRO_N),
        y_label: "count".into(),
        label: format!("{} {what} forces", h.n),
        bins,
        series: vec![Series::new(
            format!("mean {:.3} µN", mean),
            vec![(mean, 0.0), (mean, peak)],
            Style::Dashed,
        )],
    })
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

/// Rose diagram of an angular distribution: measured θ bins and the fitted E(θ) (β-averaged).
pub fn rose(ad: &AngularDistribution, what: &str) -> Chart {
    let n = ad.theta_density.len().max(1);
    let bins = ad
        .theta_density
        .iter()
        .enumerate()
        .map(|(k, &d)| (k as f64 * PI / n as f64, (k + 1) as f64 * PI / n as f64, d))
        .collect();
    let curve = (0..=180)
        .map(|i| {
            let t = PI * i as f64 / 180.0;
            (t, ad.density_theta(t).max(0.0))
        })
        .collect();
    Chart::Rose(RoseChart {
        title: format!(
            "{}: a20 = {:.3} ± {:.3}, a22 = {:.3}, b22 = {:.3}",
            capitalised(what),
            ad.a20 + 0.0,
            ad.se_a20,
            ad.a22 + 0.0,
            ad.b22 + 0.0
        ),
        radius_label: "E(θ) (1/sr)".into(),
        bins_label: format!("measured, {} orientations", ad.n),
        bins,
        curve_label: "fitted E(θ)".into(),
        curve,
        reference: Some(("isotropic 1/(4π)".into(), 1.0 / (4.0 * PI))),
    })
}

/// One set of strength points (p, q) in Pa with its fit.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeGroup {
    /// Legend label of the group.
    pub label: String,
    /// Strength points (p, q) (Pa).
    pub points: Vec<(f64, f64)>,
    /// The envelopes fitted through the points.
    pub fit: EnvelopeFit,
}

/// Strength envelopes: points and the fitted lines q = M·p (and q = M·p + c) per group.
pub fn strength_envelope(title: &str, groups: &[EnvelopeGroup]) -> Chart {
    let mut series = Vec::new();
    for (k, g) in groups.iter().enumerate() {
        series.push(
            Series::new(
                g.label.clone(),
                g.points.iter().map(|&(p, q)| (p * KPA, q * KPA)).collect(),
                Style::Points,
            )
            .with_colour(k),
        );
        let p_max = g.points.iter().map(|p| p.0).fold(0.0_f64, f64::max);
        for (line, dashed) in [(g.fit.through_origin, false), (g.fit.with_intercept, true)] {
            let Some(l) = line else { continue };
            let phi = l
                .phi_deg
                .map_or(String::new(), |p| format!(", φ′ = {p:.1}°"));
            let label = if dashed {
                let sign = if l.c < 0.0 { '−' } else { '+' };
                let c = (l.c * KPA).abs();
                format!("{}: q = {:.3}·p {sign} {c:.1} kPa{phi}", g.label, l.m)
            } else {
                format!("{}: q = {:.3}·p{phi}", g.label, l.m)
            };
            let pts = vec![(0.0, l.c * KPA), (p_max * KPA, (l.m * p_max + l.c) * KPA)];
            let style = if dashed { Style::Dashed } else { Style::Line };
            series.push(Series::new(label, pts, style).with_colour(k));
        }
    }
    Chart::Xy(xy(
        title,
        "mean contact stress p (kPa)",
        "deviator stress q (kPa)",
        series,
    ))
}

/// One curve of [`force_gap`]: the points (gap, force) in m and N, the palette colour and the style.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceGapCurve {
    /// The curve and its legend label.
    pub curve: Curve,
    /// Palette index (e.g. one per bridge model).
    pub colour: usize,
    /// How it is drawn (e.g. solid for θ = 0, dashed for θ > 0).
    pub style: Style,
}

/// Capillary force of a sphere pair against the gap (negative: overlap); points (gap, F) in µm and µN.
pub fn force_gap(title: &str, curves: &[ForceGapCurve]) -> Chart {
    let series = curves
        .iter()
        .map(|c| {
            let pts = c.curve.points.iter().map(|&(g, f)| (g * 1e6, f * MICRO_N));
            Series::new(c.curve.label.clone(), pts.collect(), c.style).with_colour(c.colour)
        })
        .collect();
    Chart::Xy(xy(
        title,
        "gap D (µm, negative: overlap)",
        "capillary force (µN, attraction +)",
        series,
    ))
}
