//! The plain-data description of a chart.

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    Line,
    Points,
    LinePoints,
    /// A dashed line (reference lines, fits).
    Dashed,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    /// (x, y) in the chart's display units.
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    /// Palette index; None: the series' position.
    pub colour: Option<usize>,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            label: label.into(),
            points,
            style,
            colour: None,
        }
    }

    pub fn with_colour(mut self, k: usize) -> Self {
        self.colour = Some(k);
        self
    }
}

/// An x–y chart of one or more series.
#[derive(Debug, Clone, PartialEq)]
pub struct XyChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Logarithmic x axis (points with x ≤ 0 are left out).
    pub log_x: bool,
    /// Fixed axis ranges; None: from the data.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
}

/// A bar chart of bins (lower edge, upper edge, height).
#[derive(Debug, Clone, PartialEq)]
pub struct BarsChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub label: String,
    pub bins: Vec<(f64, f64, f64)>,
    /// Extra lines over the bars (e.g. the mean).
    pub series: Vec<Series>,
}

/// A rose diagram in a meridian plane, loading axis vertical: θ bins (θ0, θ1, r) over [0, π] drawn on
/// both sides of the axis, and a curve r(θ).
#[derive(Debug, Clone, PartialEq)]
pub struct RoseChart {
    pub title: String,
    /// What the radius is (with units).
    pub radius_label: String,
    pub bins_label: String,
    pub bins: Vec<(f64, f64, f64)>,
    pub curve_label: String,
    /// (θ, r) samples over [0, π].
    pub curve: Vec<(f64, f64)>,
    /// Radius of a dashed reference circle (the isotropic value); None: no circle.
    pub reference: Option<(String, f64)>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum Chart {
    Xy(XyChart),
    Bars(BarsChart),
    Rose(RoseChart),
}

impl Chart {
    pub fn title(&self) -> &str {
        match self {
            Chart::Xy(c) => &c.title,
            Chart::Bars(c) => &c.title,
            Chart::Rose(c) => &c.title,
        }
    }
}
