//! `examples/c/controller.c` built against the static library, as C99 and as C++17 (which
//! compiles `tubesynth_runtime.h` both ways, with -Werror): its 100-step closed loop runs, its
//! first plan equals the Rust API's to 1e-9, both builds print the same loop, and it refuses
//! a missing or tampered set file with the code and message. `examples/c/monitor.c`, built
//! both ways, prints each change of the monitor's status and its counts.

mod common;

use common::{compile, repo, run, temp_dir, C99, CXX17};
use std::path::PathBuf;
use tubesynth_runtime::{Mpc, MpcSettings, Obstacle, TubeSet};

/// `examples/c/{name}.c` built as `lang` ("c" or "cpp") into a directory of the test `test`'s
/// own.
fn example(name: &str, lang: &str, test: &str) -> PathBuf {
    let dir = temp_dir(&format!("{test}-{lang}"));
    let exe = dir.join(name);
    let (compiler, flags) = if lang == "c" {
        ("cc", C99)
    } else {
        ("c++", CXX17)
    };
    compile(
        compiler,
        flags,
        &[&repo(&format!("examples/c/{name}.c"))],
        true,
        &exe,
    );
    exe
}

/// The controller example built as `lang`.
fn controller(lang: &str, test: &str) -> PathBuf {
    example("controller", lang, test)
}

fn numbers(line: &str) -> Vec<f64> {
    line.split_whitespace()
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect()
}

/// The first plan of the example's loop, through the Rust API.
fn rust_first_plan() -> Vec<f64> {
    let set = TubeSet::load(&repo("sets/gao2014.tube.ron")).unwrap();
    let settings = MpcSettings {
        hp: 32,
        hc: 32,
        ..MpcSettings::default()
    };
    let xi0 = [0.0, set.v_nominal(), 0.0, 0.0, 0.2, 0.0];
    let obstacles = [
        Obstacle {
            s_o: 25.0,
            y_o: 0.5,
            a_o: 4.0,
            b_o: 1.5,
        },
        Obstacle {
            s_o: 70.0,
            y_o: -0.5,
            a_o: 4.0,
            b_o: 1.5,
        },
    ];
    let mut mpc = Mpc::new(set, settings).unwrap();
    mpc.step(&xi0, &[0.0; 3], &obstacles, &[])
        .unwrap()
        .inputs
        .concat()
}

/// The output without its timings (the part after "; step median").
fn untimed(out: &str) -> String {
    out.lines()
        .map(|l| l.split("; step median").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_c_closed_loop_runs_and_its_first_plan_is_the_rust_apis() {
    let exe = controller("c", "first-plan");
    let (code, out, err) = run(
        &exe,
        &[
            "sets/gao2014.tube.ron",
            "--print-first-plan",
            "--print-final-state",
        ],
    );
    assert_eq!(code, Some(0), "{out}\n{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 3, "{out}");
    let c_plan = numbers(lines[0]);
    let rust_plan = rust_first_plan();
    assert_eq!(c_plan.len(), 3 * 32);
    let worst = c_plan
        .iter()
        .zip(&rust_plan)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-9, "first plan differs by {worst:e}");
    assert!(
        rust_plan.iter().any(|u| u.abs() > 1e-3),
        "a plan that does something"
    );
    // the loop: 100 steps, no fallback, no clip, the error within Z's outer bound throughout
    let summary = lines[1];
    for part in [
        "100 steps (Hp 32)",
        " 0 fallbacks",
        " 0 clipped",
        "outer bound 100/100",
    ] {
        assert!(summary.contains(part), "{part:?} not in {summary}");
    }
    let xi = numbers(lines[2]);
    // without the test flags, the example prints its one summary line
    let (code, out, _) = run(&exe, &["sets/gao2014.tube.ron", "--steps", "10"]);
    assert_eq!((code, out.lines().count()), (Some(0), 1), "{out}");
    assert!(
        xi[5] > 60.0 && xi[5] < 75.0,
        "5 s at about 13.9 m/s: s = {}",
        xi[5]
    );
}

#[test]
fn the_cpp_build_prints_the_same_loop() {
    let (c, cpp) = (controller("c", "same"), controller("cpp", "same"));
    let args = [
        "sets/gao2014.tube.ron",
        "--steps",
        "40",
        "--seed",
        "7",
        "--print-final-state",
    ];
    let (code_c, out_c, err_c) = run(&c, &args);
    let (code_cpp, out_cpp, err_cpp) = run(&cpp, &args);
    assert_eq!((code_c, code_cpp), (Some(0), Some(0)), "{err_c}\n{err_cpp}");
    assert_eq!(untimed(&out_c), untimed(&out_cpp));
    // another seed is another loop
    let (_, other, _) = run(
        &c,
        &["sets/gao2014.tube.ron", "--steps", "40", "--seed", "8"],
    );
    assert_ne!(untimed(&out_c), untimed(&other));
}

#[test]
fn the_example_refuses_a_missing_or_tampered_set_with_the_code() {
    let exe = controller("c", "refuses");
    let (code, _, err) = run(&exe, &["sets/missing.tube.ron"]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("TSR_ERR_IO") && err.contains("missing.tube.ron"),
        "{err}"
    );
    let dir = temp_dir("controller-tampered");
    let text = std::fs::read_to_string(repo("sets/gao2014.tube.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["gain"]["k"][1][4] = serde_json::json!(v["gain"]["k"][1][4].as_f64().unwrap() * 1.01);
    let path = dir.join("tampered.tube.json");
    std::fs::write(&path, v.to_string()).unwrap();
    let (code, _, err) = run(&exe, &[path.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    assert!(err.contains("TSR_ERR_SET"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn the_monitor_example_prints_each_status_change_and_the_counts() {
    let (c, cpp) = (
        example("monitor", "c", "monitor"),
        example("monitor", "cpp", "monitor"),
    );
    let (code, out, err) = run(&c, &["sets/gao2014.tube.ron"]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let (code, out_cpp, err) = run(&cpp, &["sets/gao2014.tube.ron"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(out, out_cpp, "C and C++ print the same");
    let lines: Vec<&str> = out.lines().collect();
    // nothing is claimed before the first re-anchoring; the gust from step 11 voids the
    // guarantee for step 12 on, naming the state and the gauge; the re-anchoring at 25
    // restores it
    assert_eq!(
        lines[..4],
        [
            "step 0: void since 0 — no re-anchoring yet",
            "step 1: guaranteed",
            "step 12: void since 11 — w left W in yaw_rate by 30 % (gauge 1.300)",
            "step 26: guaranteed",
        ],
        "{out}"
    );
    assert_eq!(lines.len(), 5, "{out}");
    for part in [
        "monitor: 40 steps, 27 guaranteed (27 in Z), 0 soundness failures, 2 re-anchorings;",
        "largest gauge 1.300 in yaw_rate;",
        "w outside W by state: yaw_rate 10;",
        "failed conditions: disturbance_outside 10",
    ] {
        assert!(lines[4].contains(part), "{part:?} not in {}", lines[4]);
    }
    // without the gust, every step after the first re-anchoring is covered
    let (code, out, _) = run(&c, &["sets/gao2014.tube.ron", "--steps", "11"]);
    assert_eq!(code, Some(0));
    assert!(
        out.contains("monitor: 11 steps, 11 guaranteed (11 in Z)") && out.contains("none\n"),
        "{out}"
    );
    let (code, _, err) = run(&c, &["sets/missing.tube.ron"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("TSR_ERR_IO"), "{err}");
}
