//! SVG figures from plain data: filled sets with outlines (projections of tubes and constraint
//! sets), bar charts and line series, arranged as small multiples. The renderer knows nothing
//! about tubes — [`tube_figure`] turns a set file into a [`Figure`], and the closed-loop
//! simulation can hand it trajectories and bands the same way.
//!
//! Rendering uses plotters' SVG backend without its `ttf` feature: text is written as SVG
//! `<text>` elements and the viewer supplies the font, so no system fonts are needed.

mod error;
pub mod family_figure;
mod figure;
mod heat;
pub mod invariant_figure;
mod layout;
mod legend;
mod render;
mod scatter;
mod style;
pub mod tube_figure;
pub mod tuning_figure;

pub use error::PlotError;
pub use figure::{
    Bar, BarPanel, Figure, HeatPanel, LinePanel, Marker, Panel, Role, ScatterPanel, ScatterSeries,
    SetPanel, Shape, ShapeKind,
};
pub use render::render_svg;
