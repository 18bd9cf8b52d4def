//! Figures of a tube set file: projections of Z, Ξ and Ξ̄ on pairs of states, K·Z against the
//! input bounds, and the nested iterates of Algorithm 1 with their radii.
//!
//! Every polygon is exact: Z's projection on two states of one block is the projection polygon
//! of that block's zonotope (on states of two blocks, the rectangle of the two intervals, as Z
//! is their product); Ξ and Ξ̄ are projected as H-polytopes. Z lives in error coordinates;
//! it is drawn around the centre of Ξ̄'s projection (where Ξ is bounded), so that the picture
//! shows Ξ̄ ⊕ Z inside Ξ.

use super::figure::{Bar, BarPanel, Figure, LinePanel, Panel, Role, SetPanel, Shape, ShapeKind};
use super::PlotError;
use crate::polytope::{HRep, Polytope, Zonotope};
use crate::vehicle::{INPUT_NAMES, STATE_NAMES, STATE_UNITS};
use nalgebra::{DMatrix, DVector};
use tubesynth_runtime::schema::{HRows, TubeFile};

/// The pairs `--all` shows: (vy_p, yaw_rate), (e_psi, e_y), (yaw_rate, e_psi), (vx_p, s).
pub const INFORMATIVE_PAIRS: [(usize, usize); 4] = [(0, 2), (3, 4), (2, 3), (1, 5)];

fn data(e: impl std::fmt::Display) -> PlotError {
    PlotError::Data(e.to_string())
}

/// "e_y [m]".
pub fn axis_label(i: usize) -> String {
    format!("{} [{}]", STATE_NAMES[i], STATE_UNITS[i])
}

/// The index of a state name.
pub fn state_index(name: &str) -> Result<usize, PlotError> {
    STATE_NAMES.iter().position(|s| *s == name).ok_or_else(|| {
        PlotError::Data(format!(
            "unknown state {name:?} (one of {})",
            STATE_NAMES.join(", ")
        ))
    })
}

fn block_zonotope(tf: &TubeFile, k: usize) -> Result<Zonotope, PlotError> {
    let b = &tf.tube.blocks[k];
    let g = &b.generators;
    let m = g.first().map_or(0, |r| r.len());
    Zonotope::new(
        DVector::from_column_slice(&b.center),
        DMatrix::from_fn(g.len(), m, |i, j| g[i][j]),
    )
    .map_err(data)
}

/// The columns of a 2 × k matrix of vertices as points.
pub fn polygon_points(m: &DMatrix<f64>) -> Vec<(f64, f64)> {
    m.column_iter().map(|c| (c[0], c[1])).collect()
}

/// The exact projection of Z on states (i, j), counter-clockwise, in error coordinates.
pub fn tube_polygon(tf: &TubeFile, i: usize, j: usize) -> Result<Vec<(f64, f64)>, PlotError> {
    let blocks = &tf.tube.blocks;
    let find = |s: usize| {
        blocks
            .iter()
            .enumerate()
            .find_map(|(k, b)| b.states.iter().position(|&x| x == s).map(|p| (k, p)))
            .ok_or_else(|| PlotError::Data(format!("state {s} is in no block")))
    };
    let ((bi, pi), (bj, pj)) = (find(i)?, find(j)?);
    if bi == bj {
        let z = block_zonotope(tf, bi)?;
        return Ok(polygon_points(&z.projection_polygon(pi, pj).map_err(data)?));
    }
    let (ri, rj) = (tf.tube.box_radius[i], tf.tube.box_radius[j]);
    let (ci, cj) = (blocks[bi].center[pi], blocks[bj].center[pj]);
    Ok(vec![
        (ci - ri, cj - rj),
        (ci + ri, cj - rj),
        (ci + ri, cj + rj),
        (ci - ri, cj + rj),
    ])
}

/// The projection of {x : a x ≤ b} on states (i, j), counter-clockwise; `None` when it is
/// unbounded there (e.g. the distance s, which the envelope leaves free).
pub fn constraint_polygon(
    rows: &HRows,
    i: usize,
    j: usize,
) -> Result<Option<Vec<(f64, f64)>>, PlotError> {
    let n = rows.a.first().map_or(0, |r| r.len());
    let used: Vec<usize> = (0..n)
        .filter(|&c| rows.a.iter().any(|r| r[c] != 0.0))
        .collect();
    let (Some(pi), Some(pj)) = (
        used.iter().position(|&c| c == i),
        used.iter().position(|&c| c == j),
    ) else {
        return Ok(None);
    };
    let a = DMatrix::from_fn(rows.a.len(), used.len(), |r, c| rows.a[r][used[c]]);
    let h = HRep::new(a, DVector::from_column_slice(&rows.b)).map_err(data)?;
    let p = Polytope::from_hrep(h);
    if !p.is_bounded().map_err(data)? {
        return Ok(None);
    }
    if p.is_empty().map_err(data)? {
        return Err(PlotError::Data("the constraint set is empty".into()));
    }
    let q = p.project(&[pi, pj]).map_err(data)?;
    let v = q.vertices().map_err(data)?;
    let mut pts = polygon_points(v);
    let (cx, cy) = pts
        .iter()
        .fold((0.0, 0.0), |acc, p| (acc.0 + p.0, acc.1 + p.1));
    let k = pts.len().max(1) as f64;
    let (cx, cy) = (cx / k, cy / k);
    pts.sort_by(|a, b| {
        (a.1 - cy)
            .atan2(a.0 - cx)
            .total_cmp(&(b.1 - cy).atan2(b.0 - cx))
    });
    Ok(Some(pts))
}

fn centre(pts: &[(f64, f64)]) -> (f64, f64) {
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for p in pts {
        lo = (lo.0.min(p.0), lo.1.min(p.1));
        hi = (hi.0.max(p.0), hi.1.max(p.1));
    }
    ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0)
}

/// Z, Ξ and Ξ̄ on states (x, y).
pub fn pair_panel(tf: &TubeFile, x: usize, y: usize) -> Result<SetPanel, PlotError> {
    let z = tube_polygon(tf, x, y)?;
    let envelope = constraint_polygon(&tf.constraints.state, x, y)?;
    let tightened = constraint_polygon(&tf.tightened.state, x, y)?;
    let mut shapes = Vec::new();
    let mut at = (0.0, 0.0);
    if let Some(e) = envelope {
        shapes.push(Shape {
            label: "envelope Ξ".into(),
            points: e,
            kind: ShapeKind::Filled,
            role: Role::Envelope,
        });
    }
    if let Some(t) = tightened {
        at = centre(&t);
        shapes.push(Shape {
            label: "tightened Ξ̄ = Ξ ⊖ Z".into(),
            points: t,
            kind: ShapeKind::Filled,
            role: Role::Tightened,
        });
    }
    let placed = if shapes.is_empty() {
        "error coordinates"
    } else {
        "around Ξ̄'s centre"
    };
    shapes.push(Shape {
        label: format!("tube Z ({placed})"),
        points: z.iter().map(|p| (p.0 + at.0, p.1 + at.1)).collect(),
        kind: ShapeKind::Filled,
        role: Role::Tube,
    });
    Ok(SetPanel {
        title: format!("{} – {}", STATE_NAMES[x], STATE_NAMES[y]),
        x_label: axis_label(x),
        y_label: axis_label(y),
        shapes,
    })
}

/// K·Z against each input's half-width.
pub fn input_bars(tf: &TubeFile) -> BarPanel {
    let (u, t) = (&tf.constraints.input, &tf.tightened.input);
    let bars = INPUT_NAMES
        .iter()
        .enumerate()
        .map(|(j, name)| {
            // rows 2j (≤ hi) and 2j + 1 (≥ lo) in both sets
            let half = (u.b[2 * j] + u.b[2 * j + 1]) / 2.0;
            let need = ((u.b[2 * j] - t.b[2 * j]) + (u.b[2 * j + 1] - t.b[2 * j + 1])) / 2.0;
            Bar {
                name: name.to_string(),
                value: need,
                bound: half,
            }
        })
        .collect();
    BarPanel {
        title: "K·Z per input".into(),
        y_label: "half-width [–]".into(),
        value_label: "K·Z (tube feedback)".into(),
        bound_label: "U (input bound)".into(),
        bars,
    }
}

fn title(tf: &TubeFile, source: &str) -> String {
    format!("{} — {} tube ({source})", tf.vehicle.name, tf.bound.mode)
}

/// One pair.
pub fn pair_figure(tf: &TubeFile, source: &str, x: usize, y: usize) -> Result<Figure, PlotError> {
    Ok(Figure {
        title: title(tf, source),
        panels: vec![Panel::Sets(pair_panel(tf, x, y)?)],
        columns: 1,
        panel_size: (760, 600),
    })
}

/// The informative pairs and the K·Z bar chart.
pub fn all_figure(tf: &TubeFile, source: &str) -> Result<Figure, PlotError> {
    let mut panels = Vec::new();
    for (x, y) in INFORMATIVE_PAIRS {
        panels.push(Panel::Sets(pair_panel(tf, x, y)?));
    }
    panels.push(Panel::Bars(input_bars(tf)));
    Ok(Figure {
        title: title(tf, source),
        panels,
        columns: 3,
        panel_size: (540, 440),
    })
}

/// The iterations whose outlines are drawn: 1, 2, 4, 8, … and the last.
pub fn picked_iterations(count: usize) -> Vec<usize> {
    let mut v: Vec<usize> = std::iter::successors(Some(1usize), |i| Some(i * 2))
        .take_while(|&i| i < count)
        .collect();
    v.push(count);
    v
}

/// An iterate's index i and the polygon of Ω_i's projection.
pub type IterateOutline = (usize, Vec<(f64, f64)>);

/// Nested outlines Ω_i on (x, y) and the box radii of every iteration relative to Z's.
/// `outlines` are the picked iterates' projections, (i, polygon), in order of i: the caller
/// runs Algorithm 1 for them (the plot layer takes plain data and never runs the engine).
pub fn iterations_figure(
    tf: &TubeFile,
    source: &str,
    (x, y): (usize, usize),
    picks: &[usize],
    outlines: Vec<IterateOutline>,
) -> Result<Figure, PlotError> {
    let mut shapes = vec![Shape {
        label: "tube Z".into(),
        points: tube_polygon(tf, x, y)?,
        kind: ShapeKind::Filled,
        role: Role::Tube,
    }];
    let last = outlines.len();
    for (k, (i, p)) in outlines.into_iter().enumerate() {
        let label = if k == 0 || k + 1 == last {
            format!("Ω_{i}")
        } else {
            String::new()
        };
        shapes.push(Shape {
            label,
            points: p,
            kind: ShapeKind::Outline,
            role: Role::Iterate,
        });
    }
    let nested = SetPanel {
        title: format!(
            "Algorithm 1: Ω_i for i = {}",
            picks
                .iter()
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
        x_label: format!("{} error [{}]", STATE_NAMES[x], STATE_UNITS[x]),
        y_label: format!("{} error [{}]", STATE_NAMES[y], STATE_UNITS[y]),
        shapes,
    };
    let series = (0..6)
        .filter(|&s| tf.tube.box_radius[s] > 0.0)
        .map(|s| {
            let pts = tf
                .synthesis
                .record
                .iter()
                .enumerate()
                .map(|(i, r)| ((i + 1) as f64, r.radii[s] / tf.tube.box_radius[s]))
                .collect();
            (STATE_NAMES[s].to_string(), pts)
        })
        .collect();
    let radii = LinePanel {
        title: "box radius of Ω_i relative to Z's".into(),
        x_label: "iteration i".into(),
        y_label: "radius(Ω_i) / radius(Z) [–]".into(),
        series,
    };
    Ok(Figure {
        title: title(tf, source),
        panels: vec![Panel::Sets(nested), Panel::Lines(radii)],
        columns: 2,
        panel_size: (640, 520),
    })
}
