//! The Pareto figure of a tuning run: every design that certifies at the file's W, as y_Z
//! against the largest K·Z share of an input's range, with the front, the file's own design and
//! the chosen one marked.

use super::figure::{Figure, Marker, Panel, Role, ScatterPanel, ScatterSeries};
use crate::tune::{pareto_front, Evaluation, TuneResult};

fn point(e: &Evaluation) -> Option<(f64, f64)> {
    e.figures().map(|f| {
        (
            100.0 * f.input_share.iter().fold(0.0_f64, |a, b| a.max(*b)),
            f.y_z,
        )
    })
}

/// The figure; `None` when no design certifies (nothing to draw).
pub fn pareto_figure(r: &TuneResult, vehicle: &str) -> Option<Figure> {
    let all: Vec<(f64, f64)> = r
        .trials
        .iter()
        .filter(|t| t.eval.certifies())
        .filter_map(|t| point(&t.eval))
        .collect();
    if all.is_empty() {
        return None;
    }
    let mut front: Vec<(f64, f64)> = pareto_front(&r.trials)
        .into_iter()
        .filter_map(|i| point(&r.trials[i].eval))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut series = vec![
        ScatterSeries {
            label: format!("certified designs ({})", all.len()),
            points: all,
            marker: Marker::Dot,
            joined: false,
            role: Role::Envelope,
        },
        ScatterSeries {
            label: "Pareto front".into(),
            points: front,
            marker: Marker::Dot,
            joined: true,
            role: Role::Tightened,
        },
    ];
    for (e, name, marker, role) in [
        (&r.before, "file's weights", Marker::Cross, Role::Iterate),
        (&r.after, "chosen", Marker::Circle, Role::Tube),
    ] {
        if let Some(p) = point(e).filter(|_| e.certifies()) {
            series.push(ScatterSeries {
                label: format!("{name} (κ* {:.2})", e.margin()),
                points: vec![p],
                marker,
                joined: false,
                role,
            });
        }
    }
    Some(Figure {
        title: format!("{vehicle}: tube-gain designs that certify"),
        panels: vec![Panel::Scatter(ScatterPanel {
            title: "lateral tube half-width against the input spent on K·Z".into(),
            x_label: "largest K·Z share of an input's range, %".into(),
            y_label: "y_Z, m".into(),
            series,
        })],
        columns: 1,
        panel_size: (760, 520),
    })
}
