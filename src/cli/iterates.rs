//! The iterates Ω_i of Algorithm 1 for `tubesynth plot --iterations`, recomputed by re-running
//! the engine on the design of the set file's embedded vehicle record (deterministic; the run
//! must give as many iterations as the file records) and projected on a pair of states. This
//! lives in the CLI so that the plot layer takes plain polygons and never runs the engine.
//!
//! On two states of one block an iterate's projection is its zonotope's projection polygon; on
//! states of two blocks it is the rectangle of the two intervals (the iterate is a product of
//! its blocks).

use crate::plot::tube_figure::{polygon_points, IterateOutline};
use crate::polytope::Zonotope;
use crate::tube::{algorithm1_observed, settings_of, IterationLimits};
use crate::vehicle::TubeDesign;
use nalgebra::DVector;
use tubesynth_runtime::schema::TubeFile;

/// The projections on (x, y) of the iterates in `picks`, as (i, polygon) in order of i.
pub fn iterate_outlines(
    tf: &TubeFile,
    (x, y): (usize, usize),
    picks: &[usize],
) -> Result<Vec<IterateOutline>, String> {
    let f = &tf.vehicle;
    let d = TubeDesign::new(f).map_err(|e| e.to_string())?;
    let settings = settings_of(f);
    let limits = IterationLimits {
        epsilon: settings.epsilon,
        max_iterations: settings.max_iterations,
        max_generators: settings.max_generators,
        deadline: None,
    };
    let block_of = |s: usize| d.blocks.iter().position(|b| b.states.contains(&s));
    let (bx, by) = (block_of(x), block_of(y));
    let mut outlines = Vec::new();
    let mut failure = None;
    let run = algorithm1_observed(&d, settings.mode, &limits, &mut |i, gens| {
        if !picks.contains(&i) || failure.is_some() {
            return;
        }
        let poly = match (bx, by) {
            (Some(kx), Some(ky)) if kx == ky => {
                let st = &d.blocks[kx].states;
                let (px, py) = (
                    st.iter().position(|&s| s == x).unwrap_or(0),
                    st.iter().position(|&s| s == y).unwrap_or(0),
                );
                Zonotope::new(DVector::zeros(st.len()), gens[kx].clone())
                    .and_then(|z| z.projection_polygon(px, py))
                    .map(|m| polygon_points(&m))
                    .map_err(|e| e.to_string())
            }
            _ => {
                let r = |s: usize| {
                    let k = block_of(s).unwrap_or(0);
                    let p = d.blocks[k].states.iter().position(|&q| q == s).unwrap_or(0);
                    gens[k].row(p).abs().sum()
                };
                let (rx, ry) = (r(x), r(y));
                Ok(vec![(-rx, -ry), (rx, -ry), (rx, ry), (-rx, ry)])
            }
        };
        match poly {
            Ok(p) => outlines.push((i, p)),
            Err(e) => failure = Some(e),
        }
    })
    .map_err(|e| e.to_string())?;
    if let Some(e) = failure {
        return Err(e);
    }
    if run.record.len() != tf.synthesis.record.len() {
        return Err(format!(
            "re-running Algorithm 1 gave {} iterations, the file records {}",
            run.record.len(),
            tf.synthesis.record.len()
        ));
    }
    Ok(outlines)
}
