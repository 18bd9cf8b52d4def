//! The scheduled family in the closed loop: a short `speed_sweep` end to end through
//! `tubesynth simulate`, the scenario keys it adds, and (`--ignored`) the full 40 → 90 → 40 km/h
//! runs of docs/families.md: `cargo test --release --test sim_family -- --ignored --nocapture`.

mod common;

use common::{temp_dir, tubesynth_in};
use serde_json::Value;
use std::path::{Path, PathBuf};
use tubesynth::sim::scenario::{reference_speed, ControllerChoice, Friction, FrictionPatch};
use tubesynth::sim::Scenario;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A copy of a shipped scenario in `dir`, with its vehicle path made absolute and `edit` applied
/// to its text.
fn scenario_copy(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo(&format!("examples/scenarios/{name}.ron"))).unwrap();
    let vehicle = repo("examples/vehicles/gao2014.ron");
    let text = text.replace("\"../vehicles/gao2014.ron\"", &format!("{vehicle:?}"));
    let path = dir.join(format!("{name}.ron"));
    std::fs::write(&path, edit(text)).unwrap();
    path
}

fn simulate(dir: &Path, scenario: &Path, extra: &[&str]) -> (Value, String) {
    let mut args = vec!["simulate", scenario.to_str().unwrap(), "-o", "res"];
    args.extend_from_slice(extra);
    let (code, out, err) = tubesynth_in(dir, &args);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let text = std::fs::read_to_string(dir.join("res/summary.json")).unwrap();
    (serde_json::from_str(&text).unwrap(), out)
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

/// Every member's guaranteed steps were all inside its Z, and there were some.
fn every_member_kept_its_tube(c: &Value) -> usize {
    let members = c["per_member"].as_array().unwrap();
    for m in members {
        let g = m["guaranteed"].as_array().unwrap();
        assert_eq!(g[0], g[1], "a guaranteed step outside Z: {m}");
        assert!(g[0].as_u64().unwrap() > 0, "{m}");
    }
    members.len()
}

#[test]
fn a_short_speed_sweep_runs_end_to_end() {
    let dir = temp_dir("sweep-short");
    // 14 s: the 40 km/h obstacle, then the driver's speed up to 20 m/s
    let sc = scenario_copy(&dir, "speed_sweep", |t| {
        t.replace("duration_s: 48.0", "duration_s: 14.0")
    });
    let (s, out) = simulate(&dir, &sc, &["--trials", "1"]);
    assert!(out.contains("family"), "{out}");
    let (fam, single, nominal) = (&s["family"], &s["robust"], &s["nominal"]);
    assert_eq!(f(fam, "collisions"), 0.0, "{fam}");
    assert_eq!(f(fam, "road_departures"), 0.0, "{fam}");
    // the model plant, w in the active member's W_d: every step since a (re-)anchoring in Z
    assert_eq!(f(fam, "guaranteed_containment"), 1.0, "{fam}");
    assert!(f(fam, "guaranteed_steps") >= 270.0, "{fam}");
    assert!(f(fam, "switches") >= 3.0, "{fam}");
    assert!(every_member_kept_its_tube(fam) >= 4, "{fam}");
    // the family follows the driver; the single tube's envelope stops it near 14.9 m/s
    assert!(f(fam, "max_speed_error") < 3.0, "{fam}");
    assert!(f(single, "max_speed_error") > 4.0, "{single}");
    // the single tube starts outside its envelope: its plans need slack, so nothing is guaranteed
    assert!(f(single, "positive_slack_steps") > 0.0, "{single}");
    assert!(f(nominal, "switches") >= 3.0, "{nominal}");
    let trace = std::fs::read_to_string(dir.join("res/trace.csv")).unwrap();
    assert!(trace
        .lines()
        .any(|l| l.starts_with("family,") && l.contains(",17.5")));
    let svg = std::fs::read_to_string(dir.join("res/schedule.svg")).unwrap();
    assert!(svg.contains("active member") && svg.contains("v_ref"));
    let members = std::fs::read_dir(dir.join("res/family/members")).unwrap();
    assert_eq!(members.count(), 24, "12 members × (.ron, .json)");
}

#[test]
fn the_sweep_keys_are_read_and_checked() {
    let sc = Scenario::load(&repo("examples/scenarios/speed_sweep.ron")).unwrap();
    assert_eq!(sc.controller, ControllerChoice::All);
    let p = &sc.speed_profile;
    assert_eq!(reference_speed(p, -1.0), Some(11.1111));
    assert!((reference_speed(p, 11.0).unwrap() - (11.1111 + 25.0) / 2.0).abs() < 1e-12);
    assert_eq!(reference_speed(p, 100.0), Some(11.1111));
    assert_eq!(reference_speed(&[], 3.0), None);
    assert_eq!(sc.friction.at_position(299.9), Some(0.8));
    assert_eq!(sc.friction.at_position(300.0), Some(0.3));
    assert_eq!(sc.friction.at_position(420.0), Some(0.8));
    assert_eq!(Friction::Constant(0.5).at_position(350.0), None);
    let bad = |edit: &dyn Fn(&mut Scenario)| {
        let mut s = sc.clone();
        edit(&mut s);
        s.validate().unwrap_err().to_string()
    };
    let e = bad(&|s| s.speed_profile = vec![(0.0, 10.0), (0.0, 12.0)]);
    assert!(e.starts_with("speed_profile"), "{e}");
    let e = bad(&|s| s.mu_estimate_delay_s = f64::NAN);
    assert!(e.starts_with("mu_estimate_delay_s"), "{e}");
    let e = bad(&|s| s.family = None);
    assert!(e.starts_with("controller") && e.contains("family"), "{e}");
    let e = bad(&|s| {
        s.friction = Friction::Patches {
            base: 0.8,
            patches: vec![FrictionPatch {
                from_s: 10.0,
                to_s: 5.0,
                mu: 0.3,
            }],
        }
    });
    assert!(e.starts_with("friction"), "{e}");
}

#[test]
fn the_family_controller_without_a_family_is_refused() {
    let dir = temp_dir("sweep-nofamily");
    let sc = scenario_copy(&dir, "paper_7_1_model", |t| t);
    let (code, _, err) = tubesynth_in(
        &dir,
        &["simulate", sc.to_str().unwrap(), "--controller", "family"],
    );
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("needs the scenario's `family`"), "{err}");
}

/// The full 40 → 90 → 40 km/h sweep of docs/families.md on the model plant, the file's 10
/// trials.
#[test]
#[ignore]
fn the_full_sweep_on_the_model_plant_keeps_every_member_s_tube() {
    let dir = temp_dir("sweep-full");
    let sc = scenario_copy(&dir, "speed_sweep", |t| t);
    let (s, out) = simulate(&dir, &sc, &[]);
    println!("{out}");
    let fam = &s["family"];
    assert_eq!(f(fam, "collisions"), 0.0, "{fam}");
    assert_eq!(f(fam, "guaranteed_containment"), 1.0, "{fam}");
    assert_eq!(f(fam, "tube_containment"), 1.0, "{fam}");
    assert!(every_member_kept_its_tube(fam) >= 7, "{fam}");
}

/// The same sweep on the Pacejka plant with the true μ patch: reported, not guaranteed.
#[test]
#[ignore]
fn the_full_sweep_on_the_pacejka_plant() {
    let dir = temp_dir("sweep-pacejka");
    let sc = scenario_copy(&dir, "speed_sweep_pacejka", |t| t);
    let (s, out) = simulate(&dir, &sc, &[]);
    println!("{out}");
    assert_eq!(f(&s["family"], "aborted"), 0.0);
}
