//! x–y charts: lines, markers, dashed lines, a legend; optionally a logarithmic x axis (drawn in
//! log10 space with decade labels).

use super::chart::{Series, Style, XyChart};
use super::font::FAMILY;
use super::render::DrawResult;
use plotters::coord::Shift;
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

fn decade_label(v: f64) -> String {
    if (v - v.round()).abs() > 1e-6 {
        return String::new();
    }
    let x = 10f64.powi(v.round() as i32);
    if (1e-3..1e6).contains(&x) {
        format!("{x}")
    } else {
        format!("1e{}", v.round() as i32)
    }
}

pub fn draw<DB: DrawingBackend>(c: &XyChart, root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let data: Vec<Vec<(f64, f64)>> = c.series.iter().map(|s| transformed(s, c.log_x)).collect();
    let ((x0, x1), (y0, y1)) = axis_ranges(c, &data);
    let mut chart = ChartBuilder::on(root)
        .caption(&c.title, (FAMILY, 24))
        .margin(16)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let log_x = c.log_x;
    let n_decades = ((x1 - x0).round() as usize).max(1);
    let x_fmt = move |v: &f64| {
        if log_x {
            decade_label(*v)
        } else {
            format!("{}", trim(*v))
        }
    };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&|v| format!("{}", trim(*v)))
        .light_line_style(RGBColor(235, 235, 235));
    if log_x {
        mesh.x_labels(n_decades + 1);
    }
    mesh.draw()?;
    if draw_series(&mut chart, c, &data)? {
        chart
            .configure_series_labels()
            .label_font((FAMILY, 15))
            .position(legend_corner(&data, (x0, x1), (y0, y1)))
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
fn draw_series<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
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
        }
        if s.style == Style::LinePoints {
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
        }
    }
    Ok(any_label)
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
