//! Drawing a [`Figure`] with plotters' SVG backend: the canvas from the panels' sizes
//! ([`super::layout`]), each panel's plot beside its legend column ([`super::legend`]), and the
//! set, bar and line panels (heat maps and scatter panels have their own files).

use super::figure::{BarPanel, Figure, LinePanel, Panel, Role, SetPanel, ShapeKind};
use super::layout::{panel_size, TITLE_BAND, TITLE_FONT};
use super::style::{backend, colour, fill_opacity, range, text_width, xy_chart, FONT};
use super::{legend, PlotError};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The figure as an SVG document.
pub fn render_svg(fig: &Figure) -> Result<String, PlotError> {
    if fig.panels.is_empty() || fig.columns == 0 {
        return Err(PlotError::Data("a figure needs at least one panel".into()));
    }
    let cols = fig.columns.min(fig.panels.len());
    let rows = fig.panels.len().div_ceil(cols);
    // every cell takes the largest panel's size, so the grid stays aligned
    let (pw, ph) = fig
        .panels
        .iter()
        .map(|p| panel_size(p, fig.panel_size))
        .fold((0, 0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    let width = (pw * cols as u32).max(text_width(&fig.title, TITLE_FONT) + 24);
    let size = (width, ph * rows as u32 + TITLE_BAND);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(backend)?;
        let (top, body) = root.split_vertically(TITLE_BAND);
        top.draw(&Text::new(
            fig.title.clone(),
            (12, 10),
            (FONT, TITLE_FONT).into_font().color(&BLACK),
        ))
        .map_err(backend)?;
        let areas = body.split_evenly((rows, cols));
        // one legend width for every panel, so that panels stacked in a column share their
        // plot width and their x axes line up
        let side_w = fig
            .panels
            .iter()
            .map(|p| legend::width(&legend::entries(p)))
            .max()
            .unwrap_or(0);
        for (panel, area) in fig.panels.iter().zip(&areas) {
            let entries = legend::entries(panel);
            let (w, _) = area.dim_in_pixel();
            let (plot, side) = area.split_horizontally(w.saturating_sub(side_w));
            match panel {
                Panel::Sets(p) => sets(&plot, p)?,
                Panel::Bars(p) => bars(&plot, p)?,
                Panel::Lines(p) => lines(&plot, p)?,
                Panel::Scatter(p) => super::scatter::scatter(&plot, p)?,
                Panel::Heat(p) => super::heat::heat(&plot, p)?,
            }
            legend::draw(&side, &entries)?;
        }
        root.present().map_err(backend)?;
    }
    Ok(svg)
}

fn sets(area: &DrawingArea<SVGBackend, Shift>, p: &SetPanel) -> Result<(), PlotError> {
    let xs = range(p.shapes.iter().flat_map(|s| s.points.iter().map(|q| q.0)))?;
    let ys = range(p.shapes.iter().flat_map(|s| s.points.iter().map(|q| q.1)))?;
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
            chart
                .draw_series(std::iter::once(Polygon::new(s.points.clone(), fill)))
                .map_err(backend)?;
            chart
                .draw_series(std::iter::once(PathElement::new(closed, c.stroke_width(2))))
                .map_err(backend)?;
        } else {
            let width = if s.kind == ShapeKind::Line { 2 } else { 1 };
            chart
                .draw_series(std::iter::once(PathElement::new(
                    closed,
                    c.stroke_width(width),
                )))
                .map_err(backend)?;
        }
    }
    Ok(())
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
        .map_err(backend)?;
    chart
        .draw_series(p.bars.iter().enumerate().map(|(i, b)| {
            Rectangle::new(
                [(i as f64 + 0.15, 0.0), (i as f64 + 0.48, b.value)],
                cv.mix(0.8).filled(),
            )
        }))
        .map_err(backend)?;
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
    Ok(())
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
    for (k, (_, pts)) in p.series.iter().enumerate() {
        let c = colour(Role::Series(k));
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
            .map_err(backend)?;
    }
    Ok(())
}
