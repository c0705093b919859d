//! Plots (model.md §7) as PNG and SVG. A [`Chart`] is plain data (series of points with labels and axis
//! titles with units); [`figures`] builds the paper's kinds of figures from plain numbers in SI units;
//! [`render_png`] and [`render_svg`] draw any chart. Text uses an embedded DejaVu Sans, so rendering
//! needs no system font.

mod chart;
mod draw_bars;
mod draw_rose;
mod draw_xy;
pub mod figures;
mod font;
mod render;

pub use chart::{BarsChart, Chart, RoseChart, Series, Style, XyChart};
pub use draw_xy::{log_ticks, range_with_min_span};
pub use figures::Curve;
pub use render::{PlotError, render_png, render_svg, write_png, write_svg};

/// Default figure width in pixels.
pub const WIDTH: u32 = 900;
/// Default figure height in pixels.
pub const HEIGHT: u32 = 600;
