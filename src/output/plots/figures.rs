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
        notes: Vec::new(),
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

/// Degree of saturation against suction (linear axis): one line through every point (s, Sr) in order,
/// the extrapolated ones (r < 2h, from the fit) marked by hollow rings.
pub fn sr_suction(points: &[(f64, f64)], extrapolated: &[(f64, f64)]) -> Chart {
    let kpa = |p: &[(f64, f64)]| p.iter().map(|&(s, sr)| (s * KPA, sr)).collect();
    let mut series = vec![Series::new(
        "Sr (pore morphology)",
        kpa(points),
        Style::LinePoints,
    )];
    if !extrapolated.is_empty() {
        series.push(Series::new(EXTRAPOLATED, kpa(extrapolated), Style::Hollow).with_colour(1));
    }
    let mut c = xy(
        "Degree of saturation",
        SUCTION,
        "degree of saturation Sr (–)",
        series,
    );
    c.y_range = Some((0.0, 1.05));
    Chart::Xy(c)
}

/// The legend of extrapolated Sr values.
const EXTRAPOLATED: &str = "extrapolated (r < 2h): Sr from the fit";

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

/// The fewest points a water-retention fit is drawn through without a warning (model.md §4; the desaturation
/// test refuses to fit below it: `lab::record::SWCC_FIT_MIN_POINTS`).
pub const SWCC_MIN_POINTS: usize = crate::lab::record::SWCC_FIT_MIN_POINTS;

/// Water-retention curve on a logarithmic suction axis: resolved points (filled), extrapolated points
/// (hollow) and the van Genuchten curve `fit` with the number of points it went through. Notes under the
/// plot say when there is no fit, when it rests on fewer than [`SWCC_MIN_POINTS`] points, and when an
/// extrapolated point is not on the curve drawn.
pub fn swcc(
    resolved: &[(f64, f64)],
    extrapolated: &[(f64, f64)],
    fit: Option<(&SwccSummary, usize)>,
) -> Chart {
    let n_resolved = resolved.iter().filter(|p| p.0 > 0.0).count();
    let mut series = vec![Series::new(
        format!("pore morphology, resolved (r ≥ 2h): {n_resolved} points"),
        resolved.iter().map(|&(s, sr)| (s * KPA, sr)).collect(),
        Style::Points,
    )];
    if !extrapolated.is_empty() {
        series.push(
            Series::new(
                EXTRAPOLATED,
                extrapolated.iter().map(|&(s, sr)| (s * KPA, sr)).collect(),
                Style::Hollow,
            )
            .with_colour(1),
        );
    }
    let mut notes = Vec::new();
    match fit {
        Some((f, points)) => {
            series.push(swcc_curve(resolved, extrapolated, f, points));
            if points < SWCC_MIN_POINTS {
                notes.push(format!(
                    "Warning: the fit goes through only {points} points (at least {SWCC_MIN_POINTS} needed): the curve is not determined by the data."
                ));
            }
            let off = extrapolated
                .iter()
                .filter(|&&(s, sr)| (f.sr(s) - sr).abs() > 1e-6)
                .count();
            if off > 0 {
                notes.push(format!(
                    "Warning: {off} extrapolated point(s) are not on the curve drawn (they come from another fit)."
                ));
            }
        }
        None => notes.push(if n_resolved < SWCC_MIN_POINTS {
            format!(
                "No van Genuchten fit: {n_resolved} resolved points with s > 0, at least {SWCC_MIN_POINTS} needed."
            )
        } else {
            "No van Genuchten fit could be made through the resolved points.".into()
        }),
    }
    let mut c = xy(
        "Soil-water characteristic curve",
        "matric suction s (kPa, log scale)",
        "degree of saturation Sr (–)",
        series,
    );
    c.log_x = true;
    c.y_range = Some((0.0, 1.05));
    c.notes = notes;
    Chart::Xy(c)
}

/// The van Genuchten curve of `f` (through `points` points) over the suctions of the points, log-spaced.
fn swcc_curve(
    resolved: &[(f64, f64)],
    extrapolated: &[(f64, f64)],
    f: &SwccSummary,
    points: usize,
) -> Series {
    let xs = || {
        resolved
            .iter()
            .chain(extrapolated)
            .map(|p| p.0)
            .filter(|s| *s > 0.0)
    };
    let lo = xs().fold(f64::INFINITY, f64::min);
    let hi = xs().fold(0.0_f64, f64::max);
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
    Series::new(
        format!(
            "van Genuchten fit of {points} points: α = {:.3} 1/kPa, n = {:.3}, R² = {:.4}",
            f.alpha / KPA,
            f.n,
            f.r2
        ),
        pts,
        Style::Line,
    )
    .with_colour(2)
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

/// One point of a desaturation test on the χ–Sr plane: Sr, χ and χᶜᵃᵖ (None where undefined, s = 0) and
/// whether Sr is extrapolated (r < 2h).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChiPoint {
    /// Degree of saturation.
    pub sr: f64,
    /// χ = (pᶜ − pₙₑₜ)/s.
    pub chi: Option<f64>,
    /// χᶜᵃᵖ = −pᶜᵃᵖ/s.
    pub chi_cap: Option<f64>,
    /// Sr comes from the fit.
    pub extrapolated: bool,
}

/// Largest |χ − χᶜᵃᵖ| under which the two are said to coincide (a note under the plot): about one marker
/// radius on the unit χ axis.
pub const CHI_COINCIDE: f64 = 0.01;

/// χ and χᶜᵃᵖ against Sr of a desaturation test with the line χ = Sr: χ filled, χᶜᵃᵖ hollow (so both show
/// where they coincide, and a note says so), points at an extrapolated Sr in a colour and legend of their own.
pub fn chi_chi_cap_sr(points: &[ChiPoint]) -> Chart {
    let pick = |extrapolated: bool, v: fn(&ChiPoint) -> Option<f64>| -> Vec<(f64, f64)> {
        points
            .iter()
            .filter(|p| p.extrapolated == extrapolated)
            .filter_map(|p| v(p).map(|y| (p.sr, y)))
            .collect()
    };
    let chi = |p: &ChiPoint| p.chi;
    let cap = |p: &ChiPoint| p.chi_cap;
    let mut series = Vec::new();
    let kinds = [
        (false, "χ = (pᶜ − pₙₑₜ)/s", "χᶜᵃᵖ = −pᶜᵃᵖ/s", 0, 1),
        (
            true,
            "χ at extrapolated Sr",
            "χᶜᵃᵖ at extrapolated Sr",
            3,
            4,
        ),
    ];
    for (extrapolated, l_chi, l_cap, c_chi, c_cap) in kinds {
        let (a, b) = (pick(extrapolated, chi), pick(extrapolated, cap));
        if !a.is_empty() {
            series.push(Series::new(l_chi, a, Style::Points).with_colour(c_chi));
        }
        if !b.is_empty() {
            series.push(Series::new(l_cap, b, Style::Hollow).with_colour(c_cap));
        }
    }
    series.push(Series::new("χ = Sr", vec![(0.0, 0.0), (1.0, 1.0)], Style::Dashed).with_colour(7));
    let diffs: Vec<f64> = points
        .iter()
        .filter_map(|p| Some((p.chi? - p.chi_cap?).abs()))
        .collect();
    let max_diff = diffs.iter().copied().fold(0.0_f64, f64::max);
    let mut c = xy(
        "Effective stress parameter",
        "degree of saturation Sr (–)",
        "effective stress parameter χ (–)",
        series,
    );
    c.x_range = Some((0.0, 1.0));
    if !diffs.is_empty() && max_diff < CHI_COINCIDE {
        c.notes.push(format!(
            "χ and χᶜᵃᵖ coincide at every point (largest difference {max_diff:.1e}): each hollow ring holds its dot."
        ));
    }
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

/// A replicate mean at one x: (x, mean, its 95 % interval (low, high) where there are two replicates or
/// more), SI units.
pub type MeanPoint = (f64, f64, Option<(f64, f64)>);

/// One replicated quantity against an x (SI units): the mean over the replicates at each x with its 95 %
/// interval, and each replicate's own value.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplicateSeries {
    /// Legend label.
    pub label: String,
    /// The means.
    pub means: Vec<MeanPoint>,
    /// (x, value) of every replicate.
    pub values: Vec<(f64, f64)>,
}

/// Replicate means with 95 % error bars against σ3 (kPa), each replicate faint behind its mean; `y_scale`
/// turns the SI values into the units of `y_label`.
pub fn replicate_means(
    title: &str,
    y_label: &str,
    groups: &[ReplicateSeries],
    y_scale: f64,
) -> Chart {
    let mut series = Vec::new();
    for (k, g) in groups.iter().enumerate() {
        let faint = g
            .values
            .iter()
            .map(|&(x, y)| (x * KPA, y * y_scale))
            .collect();
        series.push(Series::new("", faint, Style::Faint).with_colour(k));
    }
    for (k, g) in groups.iter().enumerate() {
        let bars = g
            .means
            .iter()
            .filter_map(|&(x, _, ci)| ci.map(|(lo, hi)| (x, lo, hi)))
            .flat_map(|(x, lo, hi)| [(x * KPA, lo * y_scale), (x * KPA, hi * y_scale)])
            .collect();
        series.push(Series::new("", bars, Style::ErrorBars).with_colour(k));
        let means = g
            .means
            .iter()
            .map(|&(x, m, _)| (x * KPA, m * y_scale))
            .collect();
        series.push(Series::new(g.label.clone(), means, Style::LinePoints).with_colour(k));
    }
    Chart::Xy(xy(title, "net confining stress σ3 (kPa)", y_label, series))
}

/// A replicate-mean curve: (x, mean, low, high) at each point of a common x grid (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct MeanBand {
    /// Legend label.
    pub label: String,
    /// (x, mean, low, high) in SI units.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// Replicate-mean curves against axial strain (%) with their bands; `y_scale` turns the SI values into the
/// units of `y_label`.
pub fn replicate_curves(title: &str, y_label: &str, curves: &[MeanBand], y_scale: f64) -> Chart {
    let mut series = Vec::new();
    for (k, c) in curves.iter().enumerate() {
        let upper = c.points.iter().map(|p| (p.0 * PERCENT, p.3 * y_scale));
        let lower = c
            .points
            .iter()
            .rev()
            .map(|p| (p.0 * PERCENT, p.2 * y_scale));
        series.push(Series::new("", upper.chain(lower).collect(), Style::Band).with_colour(k));
    }
    for (k, c) in curves.iter().enumerate() {
        let mean = c
            .points
            .iter()
            .map(|p| (p.0 * PERCENT, p.1 * y_scale))
            .collect();
        series.push(Series::new(c.label.clone(), mean, Style::Line).with_colour(k));
    }
    Chart::Xy(xy(title, AXIAL, y_label, series))
}
