//! The plans that the Python package's tests compare `tubesynth.Mpc` with
//! (python/tests/fixtures/mpc_*.plans.jsonl, written by tools/python_fixtures.sh through
//! examples/mpc_timing) must still be this crate's plans: each case is solved again here by a
//! fresh controller and must agree to 1e-12. A change to the MPC that moves a plan fails here
//! until the fixtures are regenerated.

use std::path::{Path, PathBuf};
use tubesynth_runtime::{Mpc, MpcSettings, Obstacle, SqpMode, TubeSet};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn the_python_fixtures_are_the_rust_apis_plans() {
    let mut checked = 0;
    for mode in ["rti", "converged"] {
        let input: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(repo(&format!("python/tests/fixtures/mpc_{mode}.json")))
                .unwrap(),
        )
        .unwrap();
        let plans = std::fs::read_to_string(repo(&format!(
            "python/tests/fixtures/mpc_{mode}.plans.jsonl"
        )))
        .unwrap();
        let plans: Vec<serde_json::Value> = plans
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let set = TubeSet::load(&repo(input["set"].as_str().unwrap())).unwrap();
        let n = |k: &str| input[k].as_u64().unwrap() as usize;
        let settings = MpcSettings {
            hp: n("hp"),
            hc: n("hc"),
            hi: n("hi"),
            mode: if mode == "converged" {
                SqpMode::Converged
            } else {
                SqpMode::RealTime
            },
            ..MpcSettings::default()
        };
        let cases = input["cases"].as_array().unwrap();
        assert_eq!(cases.len(), plans.len(), "{mode}: one plan per case");
        for (case, fixture) in cases.iter().zip(&plans) {
            assert_eq!(case["name"], fixture["name"]);
            let xi0: [f64; 6] = floats(&case["xi0"]).try_into().unwrap();
            let u_prev: [f64; 3] = floats(&case["u_prev"]).try_into().unwrap();
            let obstacles: Vec<Obstacle> = case["obstacles"]
                .as_array()
                .unwrap()
                .iter()
                .map(|o| {
                    let o = floats(o);
                    Obstacle {
                        s_o: o[0],
                        y_o: o[1],
                        a_o: o[2],
                        b_o: o[3],
                    }
                })
                .collect();
            let preview = floats(&case["preview"]);
            let mut mpc = Mpc::new(set.clone(), settings.clone()).unwrap();
            let plan = mpc.step(&xi0, &u_prev, &obstacles, &preview).unwrap();
            let expected: Vec<f64> = fixture["inputs"]
                .as_array()
                .unwrap()
                .iter()
                .flat_map(floats)
                .collect();
            let got = plan.inputs.concat();
            assert_eq!(got.len(), expected.len());
            let worst = got
                .iter()
                .zip(&expected)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= 1e-12,
                "{}: the plan moved by {worst:e}; rerun tools/python_fixtures.sh",
                case["name"]
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 3);
}
