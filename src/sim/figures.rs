//! The SVG figures of a run, drawn with [`crate::plot`]: the trajectory with its robust bounds
//! (the paper's Figures 5, 11, 13), the states against time (Figure 14), the inputs (Figures 6,
//! 12) and the Monte-Carlo bundles of both controllers (Figures 7–9).

use super::closed_loop::{Context, Controller, RunResult, Trace};
use crate::plot::{Figure, Panel, Role, SetPanel, Shape, ShapeKind};
use tubesynth_runtime::model::{INPUT_NAMES, STATE_NAMES, STATE_UNITS};

fn line(label: &str, role: Role, points: Vec<(f64, f64)>) -> Shape {
    Shape {
        label: label.to_string(),
        points,
        kind: ShapeKind::Line,
        role,
    }
}

fn road_and_obstacles(ctx: &Context, s_range: (f64, f64)) -> Vec<Shape> {
    let (lo, hi) = ctx.robust_set.file().vehicle.envelope.e_y;
    let mut v = vec![
        line(
            "road edge",
            Role::Envelope,
            vec![(s_range.0, hi), (s_range.1, hi)],
        ),
        line("", Role::Envelope, vec![(s_range.0, lo), (s_range.1, lo)]),
    ];
    // trial 0's layout: the one the traced runs drove (trials may draw their own)
    for (i, o) in ctx.scenario.trial_setup(0).obstacles.iter().enumerate() {
        let points = (0..72)
            .map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 72.0;
                (o.s_o + o.a_o * t.cos(), o.y_o + o.b_o * t.sin())
            })
            .collect();
        v.push(Shape {
            label: if i == 0 {
                "obstacle".into()
            } else {
                String::new()
            },
            points,
            kind: ShapeKind::Filled,
            role: Role::Iterate,
        });
    }
    v
}

fn s_range(paths: &[&[(f64, f64)]]) -> (f64, f64) {
    let xs = paths.iter().flat_map(|p| p.iter().map(|q| q.0));
    xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}

/// Half-widths of Z per state (its box hull).
fn tube_radius(ctx: &Context) -> &[f64] {
    &ctx.robust_set.file().tube.box_radius
}

/// Z's box half-widths per step of a trace: the active member's (the last active one while
/// none applies), or the single set's.
fn radii<'a>(ctx: &'a Context, tr: &Trace) -> Vec<&'a [f64]> {
    let mut last = tube_radius(ctx);
    tr.member
        .iter()
        .map(|m| {
            if let (Some(j), Some(f)) = (m, &ctx.family) {
                last = &f.family.members()[*j].file().tube.box_radius;
            }
            last
        })
        .collect()
}

/// The stretches of a trace (as (from, to) in the coordinate `x` of each step) during which the
/// monitor's guarantee was void: the steps whose e_k it did not cover.
fn void_stretches(tr: &Trace, x: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut open: Option<f64> = None;
    for k in 0..tr.t.len() {
        let void = tr.monitor.get(k).copied().flatten().is_some() && !tr.guaranteed[k];
        match (void, open) {
            (true, None) => open = Some(x(k)),
            (false, Some(a)) => {
                out.push((a, x(k)));
                open = None;
            }
            _ => {}
        }
    }
    if let Some(a) = open {
        out.push((a, x(tr.t.len() - 1)));
    }
    out
}

/// Grey bands over `stretches`, spanning the y-range of `shapes`, put behind them.
fn shade(shapes: &mut Vec<Shape>, stretches: &[(f64, f64)]) {
    let ys = shapes.iter().flat_map(|s| s.points.iter().map(|p| p.1));
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
        return;
    }
    let bands: Vec<Shape> = stretches
        .iter()
        .enumerate()
        .map(|(i, &(a, b))| Shape {
            label: if i == 0 {
                "guarantee void (monitor)".into()
            } else {
                String::new()
            },
            points: vec![(a, lo), (b, lo), (b, hi), (a, hi)],
            kind: ShapeKind::Filled,
            role: Role::Void,
        })
        .collect();
    shapes.splice(0..0, bands);
}

/// Trajectory of trial 0: nominal plan, actual path and ξ̄ ± Z in e_y, per controller.
pub fn trajectory(ctx: &Context, runs: &[&RunResult]) -> Figure {
    // one road length for every panel, so that the stacked panels share their s axis
    let paths: Vec<Vec<(f64, f64)>> = runs
        .iter()
        .filter_map(|r| r.trace.as_ref())
        .flat_map(|tr| [&tr.nominal, &tr.actual])
        .map(|xs| xs.iter().map(|x| (x[5], x[4])).collect())
        .collect();
    let common = s_range(&paths.iter().map(Vec::as_slice).collect::<Vec<_>>());
    let mut panels = Vec::new();
    for r in runs {
        let Some(tr) = &r.trace else { continue };
        let nominal: Vec<(f64, f64)> = tr.nominal.iter().map(|x| (x[5], x[4])).collect();
        let actual: Vec<(f64, f64)> = tr.actual.iter().map(|x| (x[5], x[4])).collect();
        let mut shapes = road_and_obstacles(ctx, common);
        if r.controller.has_tube() {
            let radii = radii(ctx, tr);
            let band = |sign: f64| {
                (tr.nominal.iter().zip(&radii))
                    .map(|(x, z)| (x[5], x[4] + sign * z[4]))
                    .collect()
            };
            let label = match r.controller {
                Controller::Family => "ē_y ± y_Z of the active member",
                _ => "robust bounds ē_y ± y_Z",
            };
            shapes.push(line(label, Role::Tube, band(1.0)));
            shapes.push(line("", Role::Tube, band(-1.0)));
        }
        shapes.push(line("nominal plan ξ̄", Role::Series(2), nominal));
        shapes.push(line("actual (CoP)", Role::Series(3), actual));
        if r.controller.has_tube() {
            shade(&mut shapes, &void_stretches(tr, |k| tr.actual[k][5]));
        }
        panels.push(Panel::Sets(SetPanel {
            title: format!("{} controller, trial 0", r.controller.name()),
            x_label: "s (m)".into(),
            y_label: "e_y (m)".into(),
            shapes,
        }));
    }
    Figure {
        title: format!("{}: trajectory", ctx.scenario.name),
        panels,
        columns: 1,
        panel_size: (1100, 380),
    }
}

fn time_panel(title: String, unit_label: String, shapes: Vec<Shape>) -> Panel {
    Panel::Sets(SetPanel {
        title,
        x_label: "t (s)".into(),
        y_label: unit_label,
        shapes,
    })
}

fn series(tr: &Trace, f: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
    (0..tr.t.len()).map(|k| (tr.t[k], f(k))).collect()
}

/// States of the robust run of trial 0 against time: actual, nominal, ξ̄ ± Z and Ξ.
pub fn states(ctx: &Context, run: &RunResult) -> Option<Figure> {
    let tr = run.trace.as_ref()?;
    let env = &ctx.robust_set.file().vehicle.envelope;
    let bounds = [env.vy_p, env.vx_p, env.yaw_rate, env.e_psi, env.e_y];
    let z = radii(ctx, tr);
    let (t0, t1) = (tr.t[0], *tr.t.last()?);
    let panels = (0..5)
        .map(|i| {
            let mut shapes = vec![
                line(
                    "Ξ",
                    Role::Envelope,
                    vec![(t0, bounds[i].1), (t1, bounds[i].1)],
                ),
                line(
                    "",
                    Role::Envelope,
                    vec![(t0, bounds[i].0), (t1, bounds[i].0)],
                ),
            ];
            if run.controller.has_tube() {
                shapes.push(line(
                    "ξ̄ ± Z",
                    Role::Tube,
                    series(tr, |k| tr.nominal[k][i] + z[k][i]),
                ));
                shapes.push(line(
                    "",
                    Role::Tube,
                    series(tr, |k| tr.nominal[k][i] - z[k][i]),
                ));
            }
            shapes.push(line(
                "nominal ξ̄",
                Role::Series(2),
                series(tr, |k| tr.nominal[k][i]),
            ));
            shapes.push(line(
                "actual ξ",
                Role::Series(3),
                series(tr, |k| tr.actual[k][i]),
            ));
            shade(&mut shapes, &void_stretches(tr, |k| tr.t[k]));
            time_panel(
                STATE_NAMES[i].to_string(),
                format!("{} ({})", STATE_NAMES[i], STATE_UNITS[i]),
                shapes,
            )
        })
        .collect();
    Some(Figure {
        title: format!(
            "{}: states, {} controller, trial 0",
            ctx.scenario.name,
            run.controller.name()
        ),
        panels,
        columns: 2,
        panel_size: (620, 320),
    })
}

/// Inputs of trial 0: applied u and planned ū of each controller, U and Ū.
pub fn inputs(ctx: &Context, runs: &[&RunResult]) -> Option<Figure> {
    let set = &ctx.robust_set;
    let first = runs.iter().find_map(|r| r.trace.as_ref())?;
    let (t0, t1) = (first.t[0], *first.t.last()?);
    let panels = (0..3)
        .map(|j| {
            let mut shapes = vec![
                line(
                    "U",
                    Role::Envelope,
                    vec![(t0, set.actuator_hi()[j]), (t1, set.actuator_hi()[j])],
                ),
                line(
                    "",
                    Role::Envelope,
                    vec![(t0, set.actuator_lo()[j]), (t1, set.actuator_lo()[j])],
                ),
                line(
                    "Ū",
                    Role::Tightened,
                    vec![(t0, set.input_hi()[j]), (t1, set.input_hi()[j])],
                ),
                line(
                    "",
                    Role::Tightened,
                    vec![(t0, set.input_lo()[j]), (t1, set.input_lo()[j])],
                ),
            ];
            for r in runs {
                let Some(tr) = &r.trace else { continue };
                let (planned, applied) = match r.controller {
                    Controller::Robust => (Role::Series(2), Role::Series(3)),
                    Controller::Nominal => (Role::Series(4), Role::Series(5)),
                    Controller::Family => (Role::Series(0), Role::Series(1)),
                };
                let name = r.controller.name();
                if r.controller.has_tube() {
                    shapes.push(line(
                        &format!("ū ({name})"),
                        planned,
                        series(tr, |k| tr.planned[k][j]),
                    ));
                }
                shapes.push(line(
                    &format!("u applied ({name})"),
                    applied,
                    series(tr, |k| tr.applied[k][j]),
                ));
            }
            if let Some(tr) = runs
                .iter()
                .find(|r| r.controller.has_tube())
                .and_then(|r| r.trace.as_ref())
            {
                shade(&mut shapes, &void_stretches(tr, |k| tr.t[k]));
            }
            time_panel(
                INPUT_NAMES[j].to_string(),
                format!("{} (-)", INPUT_NAMES[j]),
                shapes,
            )
        })
        .collect();
    Some(Figure {
        title: format!("{}: inputs, trial 0", ctx.scenario.name),
        panels,
        columns: 1,
        panel_size: (1000, 300),
    })
}

/// The CoG paths of every trial of both controllers on one pair of axes.
pub fn bundle(ctx: &Context, runs: &[RunResult]) -> Figure {
    let paths: Vec<&[(f64, f64)]> = runs.iter().map(|r| r.path.as_slice()).collect();
    let mut shapes = road_and_obstacles(ctx, s_range(&paths));
    let mut labelled = [false; 3];
    for r in runs {
        let (slot, role) = match r.controller {
            Controller::Nominal => (0, Role::Series(3)),
            Controller::Robust => (1, Role::Series(0)),
            Controller::Family => (2, Role::Series(1)),
        };
        let label = if labelled[slot] {
            String::new()
        } else {
            labelled[slot] = true;
            format!("{} controller (CoG)", r.controller.name())
        };
        shapes.push(line(&label, role, r.path.clone()));
    }
    let n = runs.iter().map(|r| r.trial).max().map_or(0, |m| m + 1);
    Figure {
        title: format!("{}: {n} trials per controller", ctx.scenario.name),
        panels: vec![Panel::Sets(SetPanel {
            title: "Monte-Carlo bundles".into(),
            x_label: "s (m)".into(),
            y_label: "e_y (m)".into(),
            shapes,
        })],
        columns: 1,
        panel_size: (1100, 420),
    }
}

/// Speed and friction of trial 0 against time, with the scheduled family's active member: the
/// driver's v_ref and each controller's vx_p, the active v̄; the true μ, μ̂ and the active μ.
pub fn schedule(ctx: &Context, runs: &[&RunResult]) -> Option<Figure> {
    let fam = ctx.family.as_ref()?;
    let family_run = runs.iter().find(|r| r.controller == Controller::Family)?;
    let ft = family_run.trace.as_ref()?;
    let active = |f: fn((f64, f64)) -> f64| -> Vec<(f64, f64)> {
        (0..ft.t.len())
            .filter_map(|k| ft.member[k].map(|j| (ft.t[k], f(fam.family.cell(j)))))
            .collect()
    };
    let mut speed = Vec::new();
    if ft.v_ref.iter().all(|v| v.is_finite()) {
        speed.push(line(
            "driver's v_ref",
            Role::Envelope,
            series(ft, |k| ft.v_ref[k]),
        ));
    }
    speed.push(line("active member's v̄", Role::Tube, active(|c| c.0)));
    for (i, r) in runs.iter().enumerate() {
        let Some(tr) = &r.trace else { continue };
        speed.push(line(
            &format!("vx_p ({})", r.controller.name()),
            Role::Series(2 + i),
            series(tr, |k| tr.actual[k][1]),
        ));
    }
    let friction = vec![
        line("true μ", Role::Envelope, series(ft, |k| ft.mu[k])),
        line("μ̂ (delayed)", Role::Series(3), series(ft, |k| ft.mu_hat[k])),
        line("active member's μ", Role::Tube, active(|c| c.1)),
    ];
    Some(Figure {
        title: format!(
            "{}: speed, friction and the active member, trial 0",
            ctx.scenario.name
        ),
        panels: vec![
            time_panel("speed".into(), "vx_p (m/s)".into(), speed),
            time_panel("friction".into(), "μ (-)".into(), friction),
        ],
        columns: 1,
        panel_size: (1100, 340),
    })
}
