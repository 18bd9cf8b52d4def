//! Times the ε-mRPI set of one input, for `tools/compare_mrpi.py`.
//!
//! Usage: `mrpi_timing INPUT.json [--reps R]` with INPUT
//! `{"case", "a": [[…]], "w_generators": [[…]], "epsilon"}` (W = G[−1,1]^m, rows of G).
//! Prints one JSON line: `{"case", "median_s", "min_s", "s", "alpha", "generators",
//! "box_radii", "support": [h_Z(d) for the input's "directions", if any]}`.

use nalgebra::{DMatrix, DVector};
use serde::Deserialize;
use std::time::Instant;
use tubesynth::polytope::Zonotope;
use tubesynth::tube::{mrpi, MrpiOutcome, MrpiSettings};

#[derive(Deserialize)]
struct Input {
    case: String,
    a: Vec<Vec<f64>>,
    w_generators: Vec<Vec<f64>>,
    epsilon: f64,
    #[serde(default)]
    directions: Vec<Vec<f64>>,
}

fn matrix(r: &[Vec<f64>]) -> DMatrix<f64> {
    DMatrix::from_fn(r.len(), r[0].len(), |i, j| r[i][j])
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .expect("usage: mrpi_timing INPUT.json [--reps R]");
    let reps: usize = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1))
        .map_or(5, |r| r.parse().expect("--reps takes a number"));
    let input: Input =
        serde_json::from_str(&std::fs::read_to_string(path).expect("readable input"))
            .expect("valid input");
    let a = matrix(&input.a);
    let w = Zonotope::new(DVector::zeros(a.nrows()), matrix(&input.w_generators)).expect("valid W");
    let settings = MrpiSettings {
        epsilon: input.epsilon,
        ..MrpiSettings::default()
    };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        let r = mrpi(&a, &w, &settings).expect("mrpi");
        times.push(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    times.sort_by(f64::total_cmp);
    let Some(MrpiOutcome::Done(m)) = last else {
        panic!("mrpi hit a limit")
    };
    let support: Vec<f64> = input
        .directions
        .iter()
        .map(|d| {
            m.z.support(&DVector::from_column_slice(d))
                .expect("support")
                .0
        })
        .collect();
    let out = serde_json::json!({
        "case": input.case,
        "median_s": times[times.len() / 2],
        "min_s": times[0],
        "s": m.s,
        "alpha": m.alpha,
        "generators": m.z.n_generators(),
        "box_radii": m.z.interval_radius().iter().copied().collect::<Vec<f64>>(),
        "support": support,
    });
    println!("{out}");
}
