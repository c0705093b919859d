//! Rose diagrams: θ bins as wedges in a meridian plane (loading axis up, mirrored about it) with a
//! curve r(θ) and an optional reference circle; concentric rings mark the radius scale, drawn over the wedges
//! with their labels on white boxes.

use super::chart::RoseChart;
use super::draw_xy::{PALETTE, trim};
use super::font::FAMILY;
use super::render::DrawResult;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::ComposedElement;
use plotters::prelude::*;
use std::f64::consts::PI;

/// Point at zenith angle θ (from the vertical axis) and radius r, right (side = 1) or left (−1).
fn polar(theta: f64, r: f64, side: f64) -> (f64, f64) {
    (side * r * theta.sin(), r * theta.cos())
}

fn nice_step(max: f64) -> f64 {
    // The largest 1-2-5 step giving at least three rings.
    let raw = max / 3.0;
    let p = 10f64.powf(raw.log10().floor());
    [5.0, 2.5, 2.0, 1.0]
        .into_iter()
        .map(|k| k * p)
        .find(|s| *s <= raw)
        .unwrap_or(p)
}

pub fn draw<DB: DrawingBackend>(c: &RoseChart, root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let r_max = c
        .bins
        .iter()
        .map(|b| b.2)
        .chain(c.curve.iter().map(|p| p.1))
        .chain(c.reference.iter().map(|r| r.1))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let r_max = if r_max > 0.0 { r_max } else { 1.0 };
    let lim = 1.15 * r_max;
    // Keep the plot square below the title so circles stay circles.
    let below = root.titled(&c.title, (FAMILY, 22))?;
    let (w, h) = below.dim_in_pixel();
    let side = w.min(h) as i32 - 16;
    let (mx, my) = ((w as i32 - side) / 2, (h as i32 - side) / 2);
    let area = below.margin(my, my, mx, mx);
    let mut chart = ChartBuilder::on(&area).build_cartesian_2d(-lim..lim, -lim..lim)?;
    // Opaque, so adjacent wedges leave no seams.
    let fill = RGBColor(150, 190, 225).filled();
    let wedges = c.bins.iter().flat_map(|&(t0, t1, r)| {
        [1.0, -1.0].map(|s| {
            let mut pts = vec![(0.0, 0.0)];
            pts.extend((0..=8).map(|i| polar(t0 + (t1 - t0) * i as f64 / 8.0, r, s)));
            Polygon::new(pts, fill)
        })
    });
    chart
        .draw_series(wedges)?
        .label(&c.bins_label)
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], fill));
    // Over the opaque wedges, so that the rings and their labels stay readable.
    draw_scale(&mut chart, c, r_max, lim)?;
    let style = PALETTE[3].stroke_width(2);
    let mut curve: Vec<_> = c.curve.iter().map(|&(t, r)| polar(t, r, 1.0)).collect();
    curve.extend(c.curve.iter().rev().map(|&(t, r)| polar(t, r, -1.0)));
    if let Some(first) = curve.first().copied() {
        curve.push(first);
    }
    chart
        .draw_series(LineSeries::new(curve, style))?
        .label(&c.curve_label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
    if let Some((label, r)) = &c.reference {
        let ring: Vec<_> = (0..=120)
            .map(|i| polar(2.0 * PI * i as f64 / 120.0, *r, 1.0))
            .collect();
        let dash = BLACK.stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(ring, 6, 4, dash))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], dash));
    }
    chart
        .configure_series_labels()
        .label_font((FAMILY, 14))
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// The radius scale: rings at a 1-2-5 step up to `r_max` with their labels, the axes through the centre
/// and the axis and radius labels; the plot spans ±`lim`.
fn draw_scale<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    c: &RoseChart,
    r_max: f64,
    lim: f64,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let grey = RGBColor(200, 200, 200);
    let step = nice_step(r_max);
    let mut k = 1.0;
    while k * step <= 1.001 * r_max {
        let r = k * step;
        let ring: Vec<_> = (0..=120)
            .map(|i| polar(2.0 * PI * i as f64 / 120.0, r, 1.0))
            .collect();
        chart.draw_series(LineSeries::new(ring, grey))?;
        chart.draw_series(std::iter::once(boxed_label(
            format!("{}", trim(r)),
            (0.02 * lim, -r),
            13,
        )))?;
        k += 1.0;
    }
    chart.draw_series(LineSeries::new([(0.0, -lim), (0.0, lim)], grey))?;
    chart.draw_series(LineSeries::new([(-lim, 0.0), (lim, 0.0)], grey))?;
    chart.draw_series(std::iter::once(boxed_label(
        "loading axis (θ = 0)".into(),
        (0.03 * lim, 0.97 * lim),
        14,
    )))?;
    chart.draw_series(std::iter::once(boxed_label(
        c.radius_label.clone(),
        (-0.98 * lim, -0.92 * lim),
        14,
    )))?;
    Ok(())
}

/// A text on a box, placed at a data point.
type BoxedLabel<DB> =
    ComposedElement<(f64, f64), DB, Rectangle<(i32, i32)>, Text<'static, (i32, i32), String>>;

/// Text at `at` (its top-left corner) on a translucent white box, readable over the wedges and the rings.
fn boxed_label<DB: DrawingBackend>(text: String, at: (f64, f64), size: u32) -> BoxedLabel<DB> {
    // DejaVu Sans averages about 0.6 em per character.
    let width = (0.62 * size as f64 * text.chars().count() as f64).ceil() as i32 + 4;
    let h = size as i32 + 3;
    EmptyElement::at(at)
        + Rectangle::new([(-2, -1), (width, h)], WHITE.mix(0.85).filled())
        + Text::new(text, (0, 0), (FAMILY, size))
}
