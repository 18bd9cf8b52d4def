//! Times one polytope operation on an input file, for `tools/compare_polytope.py`.
//!
//! Usage: `polytope_timing INPUT.json [--reps R] [--dump PATH]` with INPUT one of
//! `{"case", "op": "hull", "dim", "points"}`, `{"case", "op": "vertex_enum", "dim", "h": {"a", "b"}}`,
//! `{"case", "op": "minkowski", "dim", "p", "q"}`, `{"case", "op": "pontryagin", "dim", "h", "box"}`.
//! Prints one JSON line: `{"case", "median_s", "min_s", "n_vertices", "n_facets"}`. Each repetition
//! starts from the raw input (no cached conversion) and ends with the minimal H and V computed.
//! `--dump PATH` writes the last answer's vertices and rows as f64 bit patterns, to compare builds.

use nalgebra::{DMatrix, DVector};
use serde::Deserialize;
use std::time::Instant;
use tubesynth::polytope::{HRep, Polytope};

#[derive(Deserialize)]
struct H {
    a: Vec<Vec<f64>>,
    b: Vec<f64>,
}

#[derive(Deserialize)]
struct Input {
    case: String,
    op: String,
    dim: usize,
    points: Option<Vec<Vec<f64>>>,
    h: Option<H>,
    p: Option<Vec<Vec<f64>>>,
    q: Option<Vec<Vec<f64>>>,
    #[serde(rename = "box")]
    box_: Option<Vec<f64>>,
}

fn hrep(h: &H, n: usize) -> HRep {
    let a = DMatrix::from_fn(h.a.len(), n, |i, j| h.a[i][j]);
    HRep::new(a, DVector::from_column_slice(&h.b)).expect("valid H")
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .expect("usage: polytope_timing INPUT.json [--reps R] [--dump PATH]");
    let reps: usize = args
        .iter()
        .position(|a| a == "--reps")
        .and_then(|i| args.get(i + 1))
        .map(|r| r.parse().expect("--reps takes a number"))
        .unwrap_or(5);
    let input: Input =
        serde_json::from_str(&std::fs::read_to_string(path).expect("readable input"))
            .expect("valid input JSON");
    let n = input.dim;
    let run = || -> Polytope {
        let p = match input.op.as_str() {
            "hull" => {
                Polytope::from_rows(n, input.points.as_ref().expect("points")).expect("points")
            }
            "vertex_enum" => Polytope::from_hrep(hrep(input.h.as_ref().expect("h"), n)),
            "minkowski" => {
                let p = Polytope::from_rows(n, input.p.as_ref().expect("p")).expect("p");
                let q = Polytope::from_rows(n, input.q.as_ref().expect("q")).expect("q");
                p.minkowski_sum(&q).expect("sum")
            }
            "pontryagin" => {
                let p = Polytope::from_hrep(hrep(input.h.as_ref().expect("h"), n));
                let w = input.box_.as_ref().expect("box");
                let lo: Vec<f64> = w.iter().map(|x| -x).collect();
                let q = Polytope::boxed(&lo, w).expect("box");
                p.pontryagin_diff(&q).expect("difference")
            }
            other => panic!("unknown op {other}"),
        };
        p.canonical().expect("conversion");
        p
    };
    let mut times = Vec::with_capacity(reps);
    let mut last = None;
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        let p = run();
        times.push(t.elapsed().as_secs_f64());
        last = Some(p);
    }
    times.sort_by(f64::total_cmp);
    let c = last.expect("one run");
    let c = c.canonical().expect("converted");
    // `--dump PATH`: the answer's numbers, bit for bit, to compare two builds
    if let Some(dump) = args
        .iter()
        .position(|a| a == "--dump")
        .and_then(|i| args.get(i + 1))
    {
        let bits = |m: &nalgebra::DMatrix<f64>| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let text = serde_json::json!({
            "vertices": bits(&c.vertices),
            "a": bits(&c.h.a),
            "b": c.h.b.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        });
        std::fs::write(dump, text.to_string()).expect("a writable dump file");
    }
    println!(
        "{}",
        serde_json::json!({
            "case": input.case,
            "median_s": times[times.len() / 2],
            "min_s": times[0],
            "n_vertices": c.vertices.ncols(),
            "n_facets": c.h.n_ineq(),
        })
    );
}
