//! Drawing a [`Figure`] with plotters' SVG backend.

use super::figure::{BarPanel, Figure, LinePanel, Panel, Role, SetPanel, ShapeKind};
use super::PlotError;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

pub(super) const FONT: &str = "sans-serif";
/// Height of the figure title band, px.
const TITLE_BAND: u32 = 40;

pub(super) fn colour(role: Role) -> RGBColor {
    match role {
        Role::Envelope => RGBColor(150, 150, 150),
        Role::Tightened => RGBColor(31, 119, 180),
        Role::Tube => RGBColor(230, 110, 20),
        Role::Iterate => RGBColor(90, 60, 160),
        // Okabe–Ito reddish purple: apart from the series colours for colour-blind readers
        Role::Void => RGBColor(204, 121, 167),
        Role::Series(k) => {
            const P: [RGBColor; 6] = [
                RGBColor(31, 119, 180),
                RGBColor(230, 110, 20),
                RGBColor(44, 160, 44),
                RGBColor(214, 39, 40),
                RGBColor(148, 103, 189),
                RGBColor(140, 86, 75),
            ];
            P[k % P.len()]
        }
    }
}

fn fill_opacity(role: Role) -> f64 {
    match role {
        Role::Envelope => 0.18,
        Role::Tightened => 0.22,
        Role::Void => 0.16,
        _ => 0.55,
    }
}

pub(super) fn backend<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Backend(format!("{e:?}"))
}

/// Padded [lo, hi] of some values (a unit range around a single value).
pub(super) fn range(values: impl Iterator<Item = f64>) -> Result<(f64, f64), PlotError> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        if !v.is_finite() {
            return Err(PlotError::Data(format!("non-finite coordinate {v}")));
        }
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return Err(PlotError::Data("a panel has nothing to draw".into()));
    }
    let pad = if hi > lo {
        0.06 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    Ok((lo - pad, hi + pad))
}

/// The figure as an SVG document.
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    if fig.panels.is_empty() || fig.columns == 0 {
        return Err(PlotError::Data("a figure needs at least one panel".into()));
    }
    let cols = fig.columns.min(fig.panels.len());
    let rows = fig.panels.len().div_ceil(cols);
    let (pw, ph) = fig.panel_size;
    let size = (pw * cols as u32, ph * rows as u32 + TITLE_BAND);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(backend)?;
        let (top, body) = root.split_vertically(TITLE_BAND);
        top.draw(&Text::new(
            fig.title.clone(),
            (12, 10),
            (FONT, 22).into_font().color(&BLACK),
        ))
        .map_err(backend)?;
        let areas = body.split_evenly((rows, cols));
        for (panel, area) in fig.panels.iter().zip(&areas) {
            match panel {
                Panel::Sets(p) => sets(area, p)?,
                Panel::Bars(p) => bars(area, p)?,
                Panel::Lines(p) => lines(area, p)?,
                Panel::Scatter(p) => super::scatter::scatter(area, p)?,
                Panel::Heat(p) => super::heat::heat(area, p)?,
            }
        }
        root.present().map_err(backend)?;
    }
    Ok(svg)
}

/// Tick labels with as many decimals as the axis span needs, and no "−0".
fn tick(v: f64, span: f64) -> String {
    let decimals = (1.0 - (span.max(f64::MIN_POSITIVE)).log10().floor()).clamp(0.0, 8.0) as usize;
    let t = format!("{v:.decimals$}");
    if t.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        t.trim_start_matches('-').to_string()
    } else {
        t
    }
}

pub(super) type XyChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A captioned chart on [xs] × [ys] with labelled axes and no minor grid.
pub(super) fn xy_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    xs: (f64, f64),
    ys: (f64, f64),
) -> Result<XyChart<'a, 'b>, PlotError> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 17))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
        .map_err(backend)?;
    let (xspan, yspan) = (xs.1 - xs.0, ys.1 - ys.0);
    chart
        .configure_mesh()
        .x_label_formatter(&|v| tick(*v, xspan))
        .y_label_formatter(&|v| tick(*v, yspan))
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(backend)?;
    Ok(chart)
}

fn sets(area: &DrawingArea<SVGBackend, Shift>, p: &SetPanel) -> Result<(), PlotError> {
    let xs = range(p.shapes.iter().flat_map(|s| s.points.iter().map(|q| q.0)))?;
    let ys = range(p.shapes.iter().flat_map(|s| s.points.iter().map(|q| q.1)))?;
    // room above the sets for the legend, one line per labelled shape
    let labelled = p.shapes.iter().filter(|s| !s.label.is_empty()).count() as f64;
    let ys = (ys.0, ys.1 + (0.08 + 0.07 * labelled) * (ys.1 - ys.0));
    let mut chart = xy_chart(area, &p.title, &p.x_label, &p.y_label, xs, ys)?;
    for s in &p.shapes {
        let c = colour(s.role);
        let mut closed = s.points.clone();
        if s.kind != ShapeKind::Line {
            if let Some(&first) = s.points.first() {
                closed.push(first);
            }
        }
        if s.kind == ShapeKind::Filled {
            let fill = c.mix(fill_opacity(s.role)).filled();
            let drawn = chart
                .draw_series(std::iter::once(Polygon::new(s.points.clone(), fill)))
                .map_err(backend)?;
            if !s.label.is_empty() {
                drawn.label(s.label.clone()).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 14, y + 6)], c.mix(0.6).filled())
                });
            }
            chart
                .draw_series(std::iter::once(PathElement::new(closed, c.stroke_width(2))))
                .map_err(backend)?;
        } else {
            let width = if s.kind == ShapeKind::Line { 2 } else { 1 };
            let drawn = chart
                .draw_series(std::iter::once(PathElement::new(
                    closed,
                    c.stroke_width(width),
                )))
                .map_err(backend)?;
            if !s.label.is_empty() {
                drawn.label(s.label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 14, y)], c.stroke_width(2))
                });
            }
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

pub(super) fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), PlotError> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font((FONT, 13))
        .draw()
        .map_err(|e| PlotError::Backend(format!("{e:?}")))
}

fn bars(area: &DrawingArea<SVGBackend, Shift>, p: &BarPanel) -> Result<(), PlotError> {
    let n = p.bars.len();
    if n == 0 {
        return Err(PlotError::Data("a bar chart needs bars".into()));
    }
    let top = p
        .bars
        .iter()
        .map(|b| b.value.max(b.bound))
        .fold(0.0, f64::max)
        * 1.25;
    let names: Vec<String> = p.bars.iter().map(|b| b.name.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, 17))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..n as f64, 0.0..top.max(f64::MIN_POSITIVE))
        .map_err(backend)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(2 * n + 1)
        .x_label_formatter(&|x| {
            let i = x.floor() as usize;
            if (x - x.floor() - 0.5).abs() < 1e-6 && i < names.len() {
                names[i].clone()
            } else {
                String::new()
            }
        })
        .y_desc(&p.y_label)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(backend)?;
    let (cv, cb) = (colour(Role::Tube), colour(Role::Envelope));
    chart
        .draw_series(p.bars.iter().enumerate().map(|(i, b)| {
            Rectangle::new(
                [(i as f64 + 0.52, 0.0), (i as f64 + 0.85, b.bound)],
                cb.mix(0.5).filled(),
            )
        }))
        .map_err(backend)?
        .label(p.bound_label.clone())
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], cb.mix(0.5).filled()));
    chart
        .draw_series(p.bars.iter().enumerate().map(|(i, b)| {
            Rectangle::new(
                [(i as f64 + 0.15, 0.0), (i as f64 + 0.48, b.value)],
                cv.mix(0.8).filled(),
            )
        }))
        .map_err(backend)?
        .label(p.value_label.clone())
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], cv.mix(0.8).filled()));
    chart
        .draw_series(p.bars.iter().enumerate().map(|(i, b)| {
            let share = if b.bound > 0.0 {
                100.0 * b.value / b.bound
            } else {
                0.0
            };
            Text::new(
                format!("{share:.0} %"),
                (i as f64 + 0.17, b.value + 0.03 * top),
                (FONT, 13).into_font(),
            )
        }))
        .map_err(backend)?;
    legend(&mut chart, SeriesLabelPosition::UpperLeft)
}

fn lines(area: &DrawingArea<SVGBackend, Shift>, p: &LinePanel) -> Result<(), PlotError> {
    let xs = range(p.series.iter().flat_map(|s| s.1.iter().map(|q| q.0)))?;
    let ys = range(
        p.series
            .iter()
            .flat_map(|s| s.1.iter().map(|q| q.1))
            .chain([0.0]),
    )?;
    let mut chart = xy_chart(area, &p.title, &p.x_label, &p.y_label, xs, ys)?;
    for (k, (label, pts)) in p.series.iter().enumerate() {
        let c = colour(Role::Series(k));
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(backend)?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], c.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)
}
