//! The plain data a figure is made of.

/// What a shape stands for; it picks the colour, so that every figure uses one legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The envelope Ξ (or U).
    Envelope,
    /// The tightened set Ξ̄ = Ξ ⊖ Z.
    Tightened,
    /// The tube Z.
    Tube,
    /// An iterate or a secondary set (outlines).
    Iterate,
    /// The k-th line series of a panel.
    Series(usize),
    /// A stretch where a guarantee does not hold (light bands behind the data).
    Void,
}

/// How a shape is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeKind {
    /// A closed polygon, filled, with its outline.
    Filled,
    /// A closed polygon, outline only.
    Outline,
    /// An open polyline.
    Line,
}

/// A polygon or polyline in the panel's coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Legend entry (empty: no entry).
    pub label: String,
    /// Vertices in order (counter-clockwise for polygons).
    pub points: Vec<(f64, f64)>,
    /// How to draw it.
    pub kind: ShapeKind,
    /// Colour by role.
    pub role: Role,
}

/// Sets on a pair of axes, drawn in order (the first at the back).
#[derive(Debug, Clone, PartialEq)]
pub struct SetPanel {
    /// Panel caption.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// The shapes.
    pub shapes: Vec<Shape>,
}

/// One group of a bar chart: a demand against a bound.
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// Group name (e.g. an input).
    pub name: String,
    /// The demand (e.g. the half-width of K·Z).
    pub value: f64,
    /// What it is measured against (e.g. the input's half-width).
    pub bound: f64,
}

/// A bar chart of demands against bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct BarPanel {
    /// Caption.
    pub title: String,
    /// y-axis label.
    pub y_label: String,
    /// Legend of the demand bars.
    pub value_label: String,
    /// Legend of the bound bars.
    pub bound_label: String,
    /// The groups.
    pub bars: Vec<Bar>,
}

/// Line series against a common x.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePanel {
    /// Caption.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// (legend, points) per series.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

/// How the points of a scatter series are marked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A small filled dot.
    Dot,
    /// A larger filled circle.
    Circle,
    /// A cross (×).
    Cross,
}

/// One set of points of a scatter panel.
#[derive(Debug, Clone, PartialEq)]
pub struct ScatterSeries {
    /// Legend entry.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
    /// Their marker.
    pub marker: Marker,
    /// Joined by a line, in the given order (a front).
    pub joined: bool,
    /// Colour by role.
    pub role: Role,
}

/// Points on a pair of axes, drawn in order (the first at the back).
#[derive(Debug, Clone, PartialEq)]
pub struct ScatterPanel {
    /// Caption.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<ScatterSeries>,
}

/// Values on a grid of cells (columns x, rows y, both categorical), coloured by value; cells
/// without a value are grey and carry a one-letter code, explained in the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct HeatPanel {
    /// Caption.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Column values (e.g. v̄), in order.
    pub xs: Vec<f64>,
    /// Row values (e.g. μ), in order.
    pub ys: Vec<f64>,
    /// Cell values, column-major: cell (i, j) at `i * ys.len() + j`.
    pub values: Vec<Option<f64>>,
    /// Codes of the cells without a value, same layout.
    pub codes: Vec<Option<char>>,
    /// Legend lines (one per code).
    pub legend: Vec<String>,
    /// Decimals of the cell labels.
    pub digits: usize,
}

/// One panel of a figure.
#[derive(Debug, Clone, PartialEq)]
pub enum Panel {
    /// Sets.
    Sets(SetPanel),
    /// Bars.
    Bars(BarPanel),
    /// Lines.
    Lines(LinePanel),
    /// Points.
    Scatter(ScatterPanel),
    /// A grid of cells.
    Heat(HeatPanel),
}

impl Panel {
    /// Its caption.
    pub fn title(&self) -> &str {
        match self {
            Panel::Sets(p) => &p.title,
            Panel::Bars(p) => &p.title,
            Panel::Lines(p) => &p.title,
            Panel::Scatter(p) => &p.title,
            Panel::Heat(p) => &p.title,
        }
    }
}

/// Panels on a grid under one title.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Figure title.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    /// The plot size each panel asks for, px: a minimum. The canvas grows to what the
    /// content needs (heat-map rows, legends beside the plot, long captions).
    pub panel_size: (u32, u32),
}

impl Figure {
    /// A figure whose panels take the size their content needs and no more.
    pub fn sized(title: String, panels: Vec<Panel>, columns: usize) -> Self {
        Self {
            title,
            panels,
            columns,
            panel_size: (0, 0),
        }
    }
}
