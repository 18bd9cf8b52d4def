//! The size of each panel from its content, so that a canvas holds everything drawn on it: a
//! heat map is as tall as its rows of cells plus its axes, caption and code legend, and as
//! wide as its columns or its longest legend line; an xy panel is its plot area plus the
//! legend column beside it. A figure's cells all take the largest panel's size.

use super::figure::Panel;
use super::legend;
use super::style::text_width;

/// Height of the figure title band, px, and the title's font size.
pub(super) const TITLE_BAND: u32 = 40;
pub(super) const TITLE_FONT: u32 = 22;
/// Font size of panel captions.
pub(super) const CAPTION_FONT: u32 = 17;
/// The plot area of an xy panel when the figure asks for less, px.
const PLOT_MIN: (u32, u32) = (420, 300);
/// One heat-map cell, px: room for a two-decimal value at font size 12.
const CELL: (u32, u32) = (60, 34);
/// A heat map's chart around its cells: margins (12 each side), the y label area (56), the
/// x label area (42) and the caption (about 30), px.
const HEAT_CHROME: (u32, u32) = (2 * 12 + 56, 2 * 12 + 42 + 30);
/// Height of one line of a heat map's code legend, its font size and its indent, px.
pub(super) const HEAT_LEGEND_LINE: u32 = 18;
pub(super) const HEAT_LEGEND_FONT: u32 = 13;
pub(super) const HEAT_LEGEND_INDENT: u32 = 64;

/// The height a heat map's code legend takes under the grid.
pub(super) fn heat_legend_height(lines: usize) -> u32 {
    if lines == 0 {
        0
    } else {
        HEAT_LEGEND_LINE * lines as u32 + 6
    }
}

/// The size a panel needs, given the plot size the figure asks for (a minimum).
pub(super) fn panel_size(panel: &Panel, requested: (u32, u32)) -> (u32, u32) {
    let caption = |t: &str| text_width(t, CAPTION_FONT) + 24;
    match panel {
        Panel::Heat(p) => {
            let grid = HEAT_CHROME.0 + CELL.0 * p.xs.len() as u32;
            let legend = p
                .legend
                .iter()
                .map(|l| HEAT_LEGEND_INDENT + text_width(l, HEAT_LEGEND_FONT) + 12)
                .max()
                .unwrap_or(0);
            let w = grid.max(legend).max(caption(&p.title));
            let h = HEAT_CHROME.1 + CELL.1 * p.ys.len() as u32 + heat_legend_height(p.legend.len());
            (w, h)
        }
        other => {
            let entries = legend::entries(other);
            let plot_w = requested.0.max(PLOT_MIN.0).max(caption(other.title()));
            let plot_h = requested.1.max(PLOT_MIN.1).max(legend::height(&entries));
            (plot_w + legend::width(&entries), plot_h)
        }
    }
}
