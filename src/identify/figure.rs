//! The identification figure, as plain data for [`crate::plot`]: the paper's Fig. 4 (every
//! state's residuals against time, every trial overlaid, with the identified bound and the
//! vehicle file's), and a scatter of the most correlated pair with the box and the zonotope.
//!
//! An SVG of a million points is unreadable and huge: each trial's series is cut into windows
//! of consecutive residuals and only each window's lowest and highest value are drawn, so every
//! extreme stays visible with at most [`POINTS_PER_PANEL`] points per panel.

use super::fit::FittedW;
use super::Identification;
use crate::plot::{
    Figure, Marker, Panel, Role, ScatterPanel, ScatterSeries, SetPanel, Shape, ShapeKind,
};
use crate::polytope::Zonotope;
use crate::vehicle::{STATE_NAMES, STATE_UNITS};
use nalgebra::{DMatrix, DVector};

/// The most points drawn per panel.
pub const POINTS_PER_PANEL: usize = 24_000;

fn line(label: &str, role: Role, points: Vec<(f64, f64)>) -> Shape {
    Shape {
        label: label.into(),
        points,
        kind: ShapeKind::Line,
        role,
    }
}

/// The (t, e_i) of one trial, reduced to window minima and maxima, as pieces without gaps
/// (residuals left out, or a split, break the line).
fn reduced(id: &Identification, trial: usize, i: usize, window: usize) -> Vec<Vec<(f64, f64)>> {
    let (a, b) = id.residuals.ranges[trial];
    let r = &id.residuals;
    let gap = 1.5 * id.vehicle.ts;
    let mut pieces = Vec::new();
    let mut start = a;
    while start < b {
        let mut end = start + 1;
        while end < b && r.t[end] - r.t[end - 1] <= gap {
            end += 1;
        }
        let mut piece = Vec::new();
        let mut k = start;
        while k < end {
            let stop = (k + window).min(end);
            let (mut lo, mut hi) = (k, k);
            for j in k..stop {
                if r.e[j][i] < r.e[lo][i] {
                    lo = j;
                }
                if r.e[j][i] > r.e[hi][i] {
                    hi = j;
                }
            }
            let pair = if lo <= hi { [lo, hi] } else { [hi, lo] };
            for j in pair {
                piece.push((r.t[j], r.e[j][i]));
            }
            piece.dedup();
            k = stop;
        }
        pieces.push(piece);
        start = end;
    }
    pieces
}

/// The identification figure; `file_radius` is the vehicle file's W_d box hull.
pub fn identification_figure(id: &Identification, file_radius: &[f64]) -> Figure {
    let r = &id.residuals;
    let window = (2 * r.e.len()).div_ceil(POINTS_PER_PANEL).max(1);
    let radius = &id.report.w_d_radius;
    let (t0, t1) =
        r.t.iter()
            .fold((0.0f64, 0.0f64), |(a, b), &t| (a.min(t), b.max(t)));
    let mut panels: Vec<Panel> = (0..6)
        .map(|i| {
            let mut shapes = Vec::new();
            let (mut first_train, mut first_hold) = (true, true);
            for trial in 0..r.ranges.len() {
                if r.ranges[trial].1 == r.ranges[trial].0 {
                    continue;
                }
                let train = id.training[trial];
                let (label, role) = match (train, first_train, first_hold) {
                    (true, true, _) => ("residuals, one line per trial", Role::Series(0)),
                    (true, false, _) => ("", Role::Series(0)),
                    (false, _, true) => ("held-out trials", Role::Series(3)),
                    (false, _, false) => ("", Role::Series(3)),
                };
                first_train &= !train;
                first_hold &= train;
                for (k, piece) in reduced(id, trial, i, window).into_iter().enumerate() {
                    shapes.push(line(if k == 0 { label } else { "" }, role, piece));
                }
            }
            for (sign, label) in [(1.0, "identified W_d"), (-1.0, "")] {
                shapes.push(line(
                    label,
                    Role::Tube,
                    vec![(t0, sign * radius[i]), (t1, sign * radius[i])],
                ));
            }
            for (sign, label) in [(1.0, "the file's W_d"), (-1.0, "")] {
                shapes.push(line(
                    label,
                    Role::Envelope,
                    vec![(t0, sign * file_radius[i]), (t1, sign * file_radius[i])],
                ));
            }
            Panel::Sets(SetPanel {
                title: format!("e_p in {}", STATE_NAMES[i]),
                x_label: "t since the trial's start (s)".into(),
                y_label: format!("{} residual ({})", STATE_NAMES[i], STATE_UNITS[i]),
                shapes,
            })
        })
        .collect();
    panels.push(pair_panel(id));
    Figure {
        title: format!(
            "{}: one-step prediction errors ξ_k+1 − f_d(ξ_k, u_k), {} trials, {} residuals",
            id.report.vehicle,
            r.ranges.len(),
            r.e.len()
        ),
        panels,
        columns: 2,
        panel_size: (620, 320),
    }
}

/// The polygon of W's projection on (i, j), closed.
fn projection(w: &FittedW, i: usize, j: usize) -> Vec<(f64, f64)> {
    let g: DMatrix<f64> = w.generators();
    let z = Zonotope::new(DVector::zeros(6), g).and_then(|z| z.projection_polygon(i, j));
    let mut pts: Vec<(f64, f64)> = match z {
        Ok(p) => (0..p.ncols()).map(|k| (p[(0, k)], p[(1, k)])).collect(),
        Err(_) => Vec::new(),
    };
    if let Some(&first) = pts.first() {
        pts.push(first);
    }
    pts
}

fn pair_panel(id: &Identification) -> Panel {
    let (ni, nj, rho) = &id.report.most_correlated;
    let idx = |n: &str| STATE_NAMES.iter().position(|s| *s == n).unwrap_or(0);
    let (i, j) = (idx(ni), idx(nj));
    let r = &id.residuals;
    let stride = r.e.len().div_ceil(POINTS_PER_PANEL).max(1);
    let points: Vec<(f64, f64)> = r.e.iter().step_by(stride).map(|e| (e[i], e[j])).collect();
    let mut series = vec![ScatterSeries {
        label: if stride == 1 {
            "residuals".into()
        } else {
            format!("residuals (every {stride}th)")
        },
        points,
        marker: Marker::Dot,
        joined: false,
        role: Role::Series(0),
    }];
    let fits = [
        ("box fit", &id.box_fit, Role::Envelope),
        ("zonotope fit", &id.zonotope_fit, Role::Tube),
    ];
    for (label, w, role) in fits {
        let pts = projection(w, i, j);
        if pts.len() > 1 {
            series.push(ScatterSeries {
                label: label.into(),
                points: pts,
                marker: Marker::Dot,
                joined: true,
                role,
            });
        }
    }
    Panel::Scatter(ScatterPanel {
        title: format!("the most correlated pair: {ni}, {nj} (ρ = {rho:.2})"),
        x_label: format!("{ni} residual ({})", STATE_UNITS[i]),
        y_label: format!("{nj} residual ({})", STATE_UNITS[j]),
        series,
    })
}
