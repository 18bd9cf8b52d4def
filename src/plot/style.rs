//! What every panel kind draws with: the font, the colour of each role, padded axis ranges,
//! tick labels, a captioned xy chart, and the estimate of a text's width that sizes canvases.
//! The panel renderers ([`super::render`], [`super::heat`], [`super::scatter`]) take these
//! from here and from nowhere else, so that none of them calls back into another.

use super::figure::Role;
use super::PlotError;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

pub(super) const FONT: &str = "sans-serif";

/// Pixels of one character per unit of plotters' font size. plotters writes a size s as
/// s / 1.24 px, and sans-serif faces average about 0.5 em per character; 0.6 leaves room for
/// wide glyphs, so that space reserved from this estimate holds the text in any viewer font.
const PX_PER_CHAR_PER_SIZE: f64 = 0.6 / 1.24;

/// Estimated width in pixels of `text` at plotters font size `size`.
pub(super) fn text_width(text: &str, size: u32) -> u32 {
    (text.chars().count() as f64 * size as f64 * PX_PER_CHAR_PER_SIZE).ceil() as u32
}

pub(super) fn colour(role: Role) -> RGBColor {
    match role {
        Role::Envelope => RGBColor(150, 150, 150),
        Role::Tightened => RGBColor(31, 119, 180),
        Role::Tube => RGBColor(230, 110, 20),
        Role::Iterate => RGBColor(90, 60, 160),
        // Okabe–Ito reddish purple: apart from the series colours for colour-blind readers
        Role::Void => RGBColor(204, 121, 167),
        Role::Series(k) => {
            // series 2 and 3 are drawn together most (nominal against actual, nominal against
            // robust): Okabe–Ito's bluish green against red stays apart for red–green colour
            // blindness, where tab10's green against red does not
            const P: [RGBColor; 6] = [
                RGBColor(31, 119, 180),
                RGBColor(230, 110, 20),
                RGBColor(0, 158, 115),
                RGBColor(214, 39, 40),
                RGBColor(148, 103, 189),
                RGBColor(140, 86, 75),
            ];
            P[k % P.len()]
        }
    }
}

pub(super) fn fill_opacity(role: Role) -> f64 {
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

/// Tick labels with as many decimals as the axis span needs, and no "−0".
pub(super) fn tick(v: f64, span: f64) -> String {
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
