//! Scatter panels: point clouds with markers, optionally joined (a Pareto front).

use super::figure::{Marker, ScatterPanel};
use super::style::{backend, colour, range, xy_chart};
use super::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;

pub(super) fn scatter(
    area: &DrawingArea<SVGBackend, Shift>,
    p: &ScatterPanel,
) -> Result<(), PlotError> {
    let xs = range(p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)))?;
    let ys = range(p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1)))?;
    let mut chart = xy_chart(area, &p.title, &p.x_label, &p.y_label, xs, ys)?;
    for s in &p.series {
        let c = colour(s.role);
        if s.joined && s.points.len() > 1 {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    s.points.clone(),
                    c.stroke_width(1),
                )))
                .map_err(backend)?;
        }
        match s.marker {
            Marker::Dot => chart.draw_series(
                s.points
                    .iter()
                    .map(|&q| Circle::new(q, 2, c.mix(0.5).filled())),
            ),
            Marker::Circle => chart.draw_series(
                s.points
                    .iter()
                    .map(|&q| Circle::new(q, 6, c.filled().stroke_width(1))),
            ),
            Marker::Cross => chart.draw_series(
                s.points
                    .iter()
                    .map(|&q| Cross::new(q, 6, c.stroke_width(2))),
            ),
        }
        .map_err(backend)?;
    }
    Ok(())
}
