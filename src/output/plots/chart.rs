//! The plain-data description of a chart.

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A solid line through the points.
    Line,
    /// Filled markers at the points.
    Points,
    /// Hollow markers at the points, a little larger than the filled ones so that both stay visible where
    /// they coincide (extrapolated values, a second quantity over a first).
    Hollow,
    /// A solid line with markers.
    LinePoints,
    /// A dashed line (reference lines, fits).
    Dashed,
    /// Vertical error bars with caps: the points taken two at a time, (x, low end) then (x, high end).
    ErrorBars,
    /// A shaded band: the points are its outline, the upper edge left to right then the lower edge back.
    Band,
    /// Small faint markers (individual values behind their mean).
    Faint,
}

/// One series of an x–y or bar chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label; empty: not in the legend.
    pub label: String,
    /// (x, y) in the chart's display units.
    pub points: Vec<(f64, f64)>,
    /// How the series is drawn.
    pub style: Style,
    /// Palette index; None: the series' position.
    pub colour: Option<usize>,
}

impl Series {
    /// A series in the colour of its position.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            label: label.into(),
            points,
            style,
            colour: None,
        }
    }

    /// The series in palette colour `k`.
    pub fn with_colour(mut self, k: usize) -> Self {
        self.colour = Some(k);
        self
    }
}

/// An x–y chart of one or more series.
#[derive(Debug, Clone, PartialEq)]
pub struct XyChart {
    /// Title above the chart.
    pub title: String,
    /// Label of the x axis (with units).
    pub x_label: String,
    /// Label of the y axis (with units).
    pub y_label: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Logarithmic x axis (points with x ≤ 0 are left out).
    pub log_x: bool,
    /// Fixed axis ranges; None: from the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; None: from the data.
    pub y_range: Option<(f64, f64)>,
    /// Warnings and remarks printed under the plot (e.g. a fit refused, two series that coincide).
    pub notes: Vec<String>,
}

/// A bar chart of bins (lower edge, upper edge, height).
#[derive(Debug, Clone, PartialEq)]
pub struct BarsChart {
    /// Title above the chart.
    pub title: String,
    /// Label of the x axis (with units).
    pub x_label: String,
    /// Label of the y axis (with units).
    pub y_label: String,
    /// Legend label of the bars.
    pub label: String,
    /// Bins (lower edge, upper edge, height) in display units.
    pub bins: Vec<(f64, f64, f64)>,
    /// Extra lines over the bars (e.g. the mean).
    pub series: Vec<Series>,
}

/// A rose diagram in a meridian plane, loading axis vertical: θ bins (θ0, θ1, r) over [0, π] drawn on
/// both sides of the axis, and a curve r(θ).
#[derive(Debug, Clone, PartialEq)]
pub struct RoseChart {
    /// Title above the chart.
    pub title: String,
    /// What the radius is (with units).
    pub radius_label: String,
    /// Legend label of the wedges.
    pub bins_label: String,
    /// θ bins (θ0, θ1, r), angles in radians.
    pub bins: Vec<(f64, f64, f64)>,
    /// Legend label of the curve.
    pub curve_label: String,
    /// (θ, r) samples over [0, π].
    pub curve: Vec<(f64, f64)>,
    /// Radius of a dashed reference circle (the isotropic value); None: no circle.
    pub reference: Option<(String, f64)>,
}

/// Any chart the plots module draws.
#[derive(Debug, Clone, PartialEq)]
pub enum Chart {
    /// An x–y chart.
    Xy(XyChart),
    /// A bar chart.
    Bars(BarsChart),
    /// A rose diagram.
    Rose(RoseChart),
}

impl Chart {
    /// The chart's title.
    pub fn title(&self) -> &str {
        match self {
            Chart::Xy(c) => &c.title,
            Chart::Bars(c) => &c.title,
            Chart::Rose(c) => &c.title,
        }
    }
}
