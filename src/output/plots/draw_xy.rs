//! x–y charts: lines, filled and hollow markers, dashed lines, a legend, notes under the plot; optionally a
//! logarithmic x axis (drawn in log10 space, ticks labelled at 1-2-5 per decade, light lines at 1…9).

use super::chart::{Series, Style, XyChart};
use super::font::FAMILY;
use super::render::DrawResult;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Colours of successive series (colour-blind-safe "tab10" order).
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// A [lo, hi] range around finite values with a little padding; a unit range when empty or flat.
pub fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - d, hi + d);
    }
    let d = pad * (hi - lo);
    (lo - d, hi + d)
}

fn transformed(s: &Series, log_x: bool) -> Vec<(f64, f64)> {
    s.points
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log_x || p.0 > 0.0))
        .map(|&(x, y)| (if log_x { x.log10() } else { x }, y))
        .collect()
}

/// Tick values m·10^k, m ∈ {1, 2, 5}, in [lo, hi] (lo > 0): the labelled ticks of a logarithmic axis.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    per_decade(lo, hi, &[1.0, 2.0, 5.0])
}

/// Values m·10^k for the multipliers `ms` in [lo, hi] (a relative tolerance keeps the ends).
fn per_decade(lo: f64, hi: f64, ms: &[f64]) -> Vec<f64> {
    if !(lo > 0.0 && hi >= lo && hi.is_finite()) {
        return Vec::new();
    }
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let eps = 1e-9;
    (k0..=k1)
        .flat_map(|k| ms.iter().map(move |m| m * 10f64.powi(k)))
        .filter(|&v| v >= lo * (1.0 - eps) && v <= hi * (1.0 + eps))
        .collect()
}

/// A range over `values` padded by `pad` of its span and widened about its centre to at least `min_span`,
/// so that noise on a constant (a servo-held wall stress) is not drawn as a swing across the whole plot.
pub fn range_with_min_span(
    values: impl Iterator<Item = f64>,
    pad: f64,
    min_span: f64,
) -> (f64, f64) {
    let (lo, hi) = padded_range(values, pad);
    if hi - lo >= min_span {
        return (lo, hi);
    }
    let mid = 0.5 * (lo + hi);
    (mid - 0.5 * min_span, mid + 0.5 * min_span)
}

/// The label of a tick at `v` on a logarithmic axis: plain in [1e-3, 1e6), else e-notation.
fn log_label(v: f64) -> String {
    if (1e-3..1e6).contains(&v.abs()) {
        format!("{}", trim(v))
    } else {
        format!("{:e}", trim(v))
    }
}

/// The colour of the notes under a plot (warnings).
const NOTE: RGBColor = RGBColor(166, 96, 0);

pub fn draw<DB: DrawingBackend>(c: &XyChart, root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let data: Vec<Vec<(f64, f64)>> = c.series.iter().map(|s| transformed(s, c.log_x)).collect();
    let ((x0, x1), (y0, y1)) = axis_ranges(c, &data);
    let plot = if c.notes.is_empty() {
        root.clone()
    } else {
        let (_, h) = root.dim_in_pixel();
        let strip = 22 * c.notes.len() as u32 + 8;
        let (plot, below) = root.split_vertically(h.saturating_sub(strip));
        for (k, note) in c.notes.iter().enumerate() {
            let font = (FAMILY, 15).into_font().color(&NOTE);
            below.draw(&Text::new(note.clone(), (24, 2 + 22 * k as i32), font))?;
        }
        plot
    };
    let mut builder = ChartBuilder::on(&plot);
    builder
        .caption(&c.title, (FAMILY, 24))
        .margin(16)
        .x_label_area_size(55)
        .y_label_area_size(80);
    let ranges = ((x0, x1), (y0, y1));
    if c.log_x {
        let (lo, hi) = (10f64.powf(x0), 10f64.powf(x1));
        let bold: Vec<f64> = log_ticks(lo, hi).iter().map(|v| v.log10()).collect();
        let ms: Vec<f64> = (1..10).map(f64::from).collect();
        let light: Vec<f64> = per_decade(lo, hi, &ms).iter().map(|v| v.log10()).collect();
        let x = LogTicks {
            inner: (x0..x1).into(),
            bold,
            light,
        };
        let chart = builder.build_cartesian_2d(x, y0..y1)?;
        finish(chart, c, &data, ranges, &|v| log_label(10f64.powf(*v)))
    } else {
        let chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
        finish(chart, c, &data, ranges, &|v| format!("{}", trim(*v)))
    }
}

/// A log10-space x coordinate whose ticks are given: labelled ones at 1-2-5 per decade, light lines at
/// 1…9 (plotters' own ticks of a log10-space range fall at fractions of a decade).
struct LogTicks {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for LogTicks {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}

/// Ranges of a chart: ((x0, x1), (y0, y1)), x in log10 space on a logarithmic axis.
type Ranges = ((f64, f64), (f64, f64));

/// The mesh, the series and the legend of `c` on `chart`, x tick labels by `x_fmt`.
fn finish<'a, DB, X>(
    mut chart: ChartContext<'a, DB, Cartesian2d<X, RangedCoordf64>>,
    c: &XyChart,
    data: &[Vec<(f64, f64)>],
    ((x0, x1), (y0, y1)): Ranges,
    x_fmt: &dyn Fn(&f64) -> String,
) -> DrawResult
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .x_label_formatter(x_fmt)
        .y_label_formatter(&|v| format!("{}", trim(*v)))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    if draw_series(&mut chart, c, data)? {
        chart
            .configure_series_labels()
            .label_font((FAMILY, 15))
            .position(legend_corner(data, (x0, x1), (y0, y1)))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    Ok(())
}

/// The x and y ranges of the plot (x in log10 space on a logarithmic axis): the chart's own, else the
/// data's, padded; a logarithmic axis spans whole decades.
fn axis_ranges(c: &XyChart, data: &[Vec<(f64, f64)>]) -> ((f64, f64), (f64, f64)) {
    let all = || data.iter().flatten();
    let x = match (c.x_range, c.log_x) {
        (Some((a, b)), false) => (a, b),
        (Some((a, b)), true) => (a.max(f64::MIN_POSITIVE).log10(), b.log10()),
        (None, false) => padded_range(all().map(|p| p.0), 0.02),
        (None, true) => {
            let (a, b) = padded_range(all().map(|p| p.0), 0.0);
            (a.floor(), b.ceil().max(a.floor() + 1.0))
        }
    };
    let y = c
        .y_range
        .unwrap_or_else(|| padded_range(all().map(|p| p.1), 0.05));
    (x, y)
}

/// Draws every series of `c` (points `data`, already transformed); whether any has a legend label.
fn draw_series<DB: DrawingBackend, X: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, RangedCoordf64>>,
    c: &XyChart,
    data: &[Vec<(f64, f64)>],
) -> Result<bool, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let mut any_label = false;
    for (k, (s, pts)) in c.series.iter().zip(data).enumerate() {
        let colour = PALETTE[s.colour.unwrap_or(k) % PALETTE.len()];
        let style = colour.stroke_width(2);
        let line_key = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 22, y)], style);
        let labelled = !s.label.is_empty();
        any_label |= labelled;
        match s.style {
            Style::Line | Style::LinePoints => {
                let a = chart.draw_series(LineSeries::new(pts.iter().copied(), style))?;
                if labelled {
                    a.label(&s.label).legend(line_key);
                }
            }
            Style::Dashed => {
                let a =
                    chart.draw_series(DashedLineSeries::new(pts.iter().copied(), 8, 5, style))?;
                if labelled {
                    a.label(&s.label).legend(line_key);
                }
            }
            Style::Points => {
                let a =
                    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
                if labelled {
                    a.label(&s.label)
                        .legend(move |(x, y)| Circle::new((x + 11, y), 4, colour.filled()));
                }
            }
            Style::Hollow => {
                let ring = colour.stroke_width(2);
                let a = chart.draw_series(pts.iter().map(|&p| Circle::new(p, 6, ring)))?;
                if labelled {
                    a.label(&s.label)
                        .legend(move |(x, y)| Circle::new((x + 11, y), 6, ring));
                }
            }
            Style::ErrorBars | Style::Band | Style::Faint => {
                draw_spread(chart, s, pts, colour)?;
            }
        }
        if s.style == Style::LinePoints {
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
        }
    }
    Ok(any_label)
}

/// Error bars, a band or faint markers: how replicates spread about their mean (unlabelled in the
/// legend, which their mean's series carries).
fn draw_spread<DB: DrawingBackend, X: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, RangedCoordf64>>,
    s: &Series,
    pts: &[(f64, f64)],
    colour: RGBColor,
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    match s.style {
        Style::ErrorBars => {
            let style = colour.stroke_width(2);
            let bars: Vec<((f64, f64), (f64, f64))> =
                pts.chunks_exact(2).map(|w| (w[0], w[1])).collect();
            chart.draw_series(
                bars.iter()
                    .map(|&(a, b)| PathElement::new(vec![a, (a.0, b.1)], style)),
            )?;
            // Caps 10 px wide at both ends, drawn in pixel offsets from the end points.
            let cap = move |p: (f64, f64)| {
                EmptyElement::at(p) + PathElement::new(vec![(-5, 0), (5, 0)], style)
            };
            chart.draw_series(bars.iter().flat_map(|&(a, b)| [cap(a), cap((a.0, b.1))]))?;
        }
        Style::Band if pts.len() >= 3 => {
            let fill = colour.mix(0.2).filled();
            chart.draw_series(std::iter::once(Polygon::new(pts.to_vec(), fill)))?;
        }
        Style::Faint => {
            let fill = colour.mix(0.35).filled();
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, fill)))?;
        }
        _ => {}
    }
    Ok(())
}

/// The plot corner that the data crowd least (lines sampled along their segments), for the legend.
fn legend_corner(data: &[Vec<(f64, f64)>], xr: (f64, f64), yr: (f64, f64)) -> SeriesLabelPosition {
    use SeriesLabelPosition::*;
    let mut counts = [0usize; 4];
    let mut add = |x: f64, y: f64| {
        let u = (x - xr.0) / (xr.1 - xr.0);
        let v = (y - yr.0) / (yr.1 - yr.0);
        let (left, right, top, bottom) = (u < 0.5, u > 0.5, v > 0.55, v < 0.45);
        let k = match (left, right, top, bottom) {
            (true, _, true, _) => 0,
            (_, true, true, _) => 1,
            (_, true, _, true) => 2,
            (true, _, _, true) => 3,
            _ => return,
        };
        counts[k] += 1;
    };
    for pts in data {
        for w in pts.windows(2) {
            for i in 0..8 {
                let t = i as f64 / 8.0;
                add(
                    w[0].0 + t * (w[1].0 - w[0].0),
                    w[0].1 + t * (w[1].1 - w[0].1),
                );
            }
        }
        if let Some(p) = pts.last() {
            add(p.0, p.1);
        }
    }
    let best = (0..4).min_by_key(|&k| counts[k]).unwrap_or(0);
    [UpperLeft, UpperRight, LowerRight, LowerLeft][best].clone()
}

/// A tick value without float noise (e.g. 0.30000000000000004 → 0.3).
pub fn trim(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return 0.0;
    }
    let digits = 6 - v.abs().log10().floor() as i32;
    let k = 10f64.powi(digits.clamp(-300, 300));
    (v * k).round() / k
}
