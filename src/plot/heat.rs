//! Heat-map panels: a categorical grid of cells coloured by value, with the value written in
//! each cell, and coded grey cells where there is none (their legend under the grid).

use super::figure::HeatPanel;
use super::layout::{heat_legend_height, HEAT_LEGEND_FONT, HEAT_LEGEND_INDENT, HEAT_LEGEND_LINE};
use super::style::{backend, FONT};
use super::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Light yellow (low) to dark blue (high).
fn shade(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    RGBColor(mix(255, 23), mix(240, 70), mix(170, 140))
}

fn label(xs: &[f64], v: f64) -> String {
    let i = v.round();
    if (v - i).abs() > 1e-6 || i < 0.0 || i as usize >= xs.len() {
        return String::new();
    }
    let x = xs[i as usize];
    let t = format!("{x:.2}");
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

pub(super) fn heat(area: &DrawingArea<SVGBackend, Shift>, p: &HeatPanel) -> Result<(), PlotError> {
    let (nx, ny) = (p.xs.len(), p.ys.len());
    if nx == 0 || ny == 0 || p.values.len() != nx * ny || p.codes.len() != nx * ny {
        return Err(PlotError::Data(
            "a heat map needs a full grid of cells".into(),
        ));
    }
    let legend_h = heat_legend_height(p.legend.len());
    // dim_in_pixel is (width, height): the legend strip comes off the height
    let (_, h) = area.dim_in_pixel();
    let (grid, legend) = area.split_vertically(h.saturating_sub(legend_h));
    let mut chart = ChartBuilder::on(&grid)
        .caption(&p.title, (FONT, 17))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(56)
        .build_cartesian_2d(-0.5..nx as f64 - 0.5, -0.5..ny as f64 - 0.5)
        .map_err(backend)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&|v| label(&p.xs, *v))
        .y_label_formatter(&|v| label(&p.ys, *v))
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(backend)?;
    let known: Vec<f64> = p.values.iter().flatten().copied().collect();
    let lo = known.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = known.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for i in 0..nx {
        for j in 0..ny {
            let k = i * ny + j;
            let (x, y) = (i as f64, j as f64);
            let corners = [(x - 0.48, y - 0.48), (x + 0.48, y + 0.48)];
            let (fill, text, dark) = match (p.values[k], p.codes[k]) {
                (Some(v), _) => {
                    let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                    (shade(t), format!("{v:.*}", p.digits), t > 0.55)
                }
                (None, c) => (
                    RGBColor(200, 200, 200),
                    c.map(String::from).unwrap_or_default(),
                    false,
                ),
            };
            chart
                .draw_series(std::iter::once(Rectangle::new(corners, fill.filled())))
                .map_err(backend)?;
            let colour = if dark { WHITE } else { BLACK };
            chart
                .draw_series(std::iter::once(Text::new(
                    text,
                    (x, y),
                    (FONT, 12).into_font().color(&colour).pos(
                        plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Center,
                            plotters::style::text_anchor::VPos::Center,
                        ),
                    ),
                )))
                .map_err(backend)?;
        }
    }
    for (n, line) in p.legend.iter().enumerate() {
        legend
            .draw(&Text::new(
                line.clone(),
                (
                    HEAT_LEGEND_INDENT as i32,
                    n as i32 * HEAT_LEGEND_LINE as i32,
                ),
                (FONT, HEAT_LEGEND_FONT).into_font().color(&BLACK),
            ))
            .map_err(backend)?;
    }
    Ok(())
}
