//! Bar charts (histograms) with optional overlaid lines.

use super::chart::{BarsChart, Style};
use super::draw_xy::{PALETTE, padded_range, trim};
use super::font::FAMILY;
use super::render::DrawResult;
use plotters::coord::Shift;
use plotters::prelude::*;

pub fn draw<DB: DrawingBackend>(c: &BarsChart, root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let xs = c.bins.iter().flat_map(|b| [b.0, b.1]);
    let (x0, x1) = padded_range(xs, 0.02);
    let y_max = c
        .bins
        .iter()
        .map(|b| b.2)
        .chain(c.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)))
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    let y1 = if y_max > 0.0 { 1.08 * y_max } else { 1.0 };
    let mut chart = ChartBuilder::on(root)
        .caption(&c.title, (FAMILY, 24))
        .margin(16)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, 0.0..y1)?;
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .x_label_formatter(&|v| format!("{}", trim(*v)))
        .y_label_formatter(&|v| format!("{}", trim(*v)))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let fill = PALETTE[0].mix(0.75).filled();
    chart
        .draw_series(
            c.bins
                .iter()
                .map(|&(a, b, h)| Rectangle::new([(a, 0.0), (b, h)], fill)),
        )?
        .label(&c.label)
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], fill));
    // Thin white edges keep neighbouring bars apart.
    chart.draw_series(
        c.bins
            .iter()
            .map(|&(a, b, h)| Rectangle::new([(a, 0.0), (b, h)], WHITE.stroke_width(1))),
    )?;
    for (k, s) in c.series.iter().enumerate() {
        let style = PALETTE[(k + 1) % PALETTE.len()].stroke_width(2);
        let pts = s.points.iter().copied();
        let anno = if s.style == Style::Dashed {
            chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?
        } else {
            chart.draw_series(LineSeries::new(pts, style))?
        };
        anno.label(&s.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
    }
    chart
        .configure_series_labels()
        .label_font((FAMILY, 15))
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}
