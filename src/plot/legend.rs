//! Legends drawn in a column beside the plot area, never over the data: a panel's entries are
//! collected from its plain data, the column is as wide as its longest label needs, and the
//! canvas grows by that width (see [`super::layout`]).

use super::figure::{Marker, Panel, Role, ShapeKind};
use super::style::{backend, colour, fill_opacity, text_width, FONT};
use super::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Font size of legend labels.
pub(super) const LEGEND_FONT: u32 = 13;
/// Height of one legend line, px.
const LINE: i32 = 20;
/// Space left of the swatch, the swatch itself, and between it and the label, px.
const LEAD: i32 = 8;
const SWATCH: i32 = 16;
const GAP: i32 = 6;
/// The column starts this far below the panel's top, level with the plot area under the caption.
const TOP: i32 = 44;

/// How an entry's sample is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Swatch {
    /// A filled square with the given opacity.
    Fill(f64),
    /// A line segment.
    Line,
    /// A scatter marker.
    Mark(Marker),
}

/// One legend entry.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Entry {
    pub label: String,
    pub colour: RGBColor,
    pub swatch: Swatch,
}

/// The entries of a panel, in drawing order (heat maps keep their code legend under the grid).
pub(super) fn entries(panel: &Panel) -> Vec<Entry> {
    let entry = |label: &str, colour, swatch| Entry {
        label: label.to_string(),
        colour,
        swatch,
    };
    match panel {
        Panel::Sets(p) => p
            .shapes
            .iter()
            .filter(|s| !s.label.is_empty())
            .map(|s| {
                let swatch = match s.kind {
                    ShapeKind::Filled => Swatch::Fill(fill_opacity(s.role).max(0.45)),
                    ShapeKind::Outline | ShapeKind::Line => Swatch::Line,
                };
                entry(&s.label, colour(s.role), swatch)
            })
            .collect(),
        Panel::Bars(p) => vec![
            entry(&p.value_label, colour(Role::Tube), Swatch::Fill(0.8)),
            entry(&p.bound_label, colour(Role::Envelope), Swatch::Fill(0.5)),
        ],
        Panel::Lines(p) => p
            .series
            .iter()
            .enumerate()
            .map(|(k, s)| entry(&s.0, colour(Role::Series(k)), Swatch::Line))
            .collect(),
        Panel::Scatter(p) => p
            .series
            .iter()
            .map(|s| {
                // a joined series (a front) reads as its line, not as its small markers
                let swatch = if s.joined {
                    Swatch::Line
                } else {
                    Swatch::Mark(s.marker)
                };
                entry(&s.label, colour(s.role), swatch)
            })
            .collect(),
        Panel::Heat(_) => vec![],
    }
}

/// Width of the legend column for these entries (0: no column).
pub(super) fn width(entries: &[Entry]) -> u32 {
    entries
        .iter()
        .map(|e| text_width(&e.label, LEGEND_FONT))
        .max()
        .map_or(0, |w| w + (LEAD + SWATCH + GAP) as u32 + 12)
}

/// Height the column needs below the panel's top.
pub(super) fn height(entries: &[Entry]) -> u32 {
    if entries.is_empty() {
        0
    } else {
        (TOP + LINE * entries.len() as i32 + 8) as u32
    }
}

/// Draw the column on `area` (its own strip beside the plot).
pub(super) fn draw(
    area: &DrawingArea<SVGBackend, Shift>,
    entries: &[Entry],
) -> Result<(), PlotError> {
    for (n, e) in entries.iter().enumerate() {
        let y = TOP + LINE * n as i32 + LINE / 2;
        let (x0, x1) = (LEAD, LEAD + SWATCH);
        let c = e.colour;
        match e.swatch {
            Swatch::Fill(alpha) => area.draw(&Rectangle::new(
                [(x0, y - 6), (x1, y + 6)],
                c.mix(alpha).filled(),
            )),
            Swatch::Line => area.draw(&PathElement::new(vec![(x0, y), (x1, y)], c.stroke_width(2))),
            Swatch::Mark(Marker::Dot) => {
                area.draw(&Circle::new((x0 + SWATCH / 2, y), 3, c.mix(0.5).filled()))
            }
            Swatch::Mark(Marker::Circle) => {
                area.draw(&Circle::new((x0 + SWATCH / 2, y), 5, c.filled()))
            }
            Swatch::Mark(Marker::Cross) => {
                area.draw(&Cross::new((x0 + SWATCH / 2, y), 5, c.stroke_width(2)))
            }
        }
        .map_err(backend)?;
        area.draw(&Text::new(
            e.label.clone(),
            (x1 + GAP, y),
            (FONT, LEGEND_FONT).into_font().color(&BLACK).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Left,
                    plotters::style::text_anchor::VPos::Center,
                ),
            ),
        ))
        .map_err(backend)?;
    }
    Ok(())
}
