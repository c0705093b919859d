//! Drawing a [`Chart`] on a bitmap (encoded as PNG) or into an SVG string.

use super::chart::Chart;
use super::{draw_bars, draw_rose, draw_xy, font};
use crate::atomic::write_atomic;
use plotters::prelude::*;
use std::path::Path;

/// A chart that could not be drawn, encoded or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The drawing backend failed.
    #[error("drawing {title:?}: {reason}")]
    Draw {
        /// The chart's title.
        title: String,
        /// What the backend said.
        reason: String,
    },
    /// The PNG encoder failed.
    #[error("encoding PNG: {0}")]
    Png(#[from] png::EncodingError),
    /// The file could not be written.
    #[error("writing {path}: {source}")]
    Io {
        /// The file's path.
        path: String,
        /// What the system said.
        source: std::io::Error,
    },
}

pub(super) type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn draw<DB: DrawingBackend>(
    chart: &Chart,
    root: DrawingArea<DB, plotters::coord::Shift>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    match chart {
        Chart::Xy(c) => draw_xy::draw(c, &root)?,
        Chart::Bars(c) => draw_bars::draw(c, &root)?,
        Chart::Rose(c) => draw_rose::draw(c, &root)?,
    }
    root.present()?;
    Ok(())
}

fn draw_error(chart: &Chart, e: Box<dyn std::error::Error>) -> PlotError {
    PlotError::Draw {
        title: chart.title().to_string(),
        reason: e.to_string(),
    }
}

/// The chart as an RGB PNG of `width` × `height` pixels.
pub fn render_png(chart: &Chart, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
    font::ensure_registered();
    let mut rgb = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        draw(chart, root).map_err(|e| draw_error(chart, e))?;
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        enc.set_filter(png::FilterType::Paeth);
        let mut w = enc.write_header()?;
        w.write_image_data(&rgb)?;
        w.finish()?;
    }
    Ok(out)
}

/// The chart as an SVG document of `width` × `height` pixels.
pub fn render_svg(chart: &Chart, width: u32, height: u32) -> Result<String, PlotError> {
    font::ensure_registered();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (width, height)).into_drawing_area();
        draw(chart, root).map_err(|e| draw_error(chart, e))?;
    }
    Ok(s)
}

fn io_error(path: &Path, source: std::io::Error) -> PlotError {
    PlotError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Render and write a PNG atomically; returns its bytes.
pub fn write_png(
    chart: &Chart,
    path: &Path,
    width: u32,
    height: u32,
) -> Result<Vec<u8>, PlotError> {
    let bytes = render_png(chart, width, height)?;
    write_atomic(path, &bytes).map_err(|e| io_error(path, e))?;
    Ok(bytes)
}

/// Render and write an SVG atomically; returns its text.
pub fn write_svg(chart: &Chart, path: &Path, width: u32, height: u32) -> Result<String, PlotError> {
    let s = render_svg(chart, width, height)?;
    write_atomic(path, s.as_bytes()).map_err(|e| io_error(path, e))?;
    Ok(s)
}
