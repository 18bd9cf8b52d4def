//! A `Zonotope(generators)` disturbance through the whole stack: synthesis, the set file, the
//! runtime's check (which refuses tampered generators), `verify`, and the closed loop on f_d
//! with w drawn inside W.

mod common;

use common::{car_with, temp_dir, tubesynth_in, zonotope_w, SMALL_BOX};
use std::path::{Path, PathBuf};
use tubesynth::io::{certified_set_file, verify};
use tubesynth::sim::closed_loop::{Context, Controller};
use tubesynth::sim::monte_carlo::{run_trials, ControllerSummary};
use tubesynth::sim::Scenario;
use tubesynth::vehicle::{Disturbance, DEFAULT_VEHICLE};
use tubesynth_runtime::{FileFormat, SchemaError, TubeSet};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

#[test]
fn a_zonotope_of_the_box_axes_is_the_box() {
    let per_step = car_with(Disturbance::PerStep(SMALL_BOX.to_vec()));
    let zono = car_with(Disturbance::Zonotope {
        generators: (0..6)
            .map(|j| {
                (0..6)
                    .map(|i| if i == j { SMALL_BOX[j] } else { 0.0 })
                    .collect()
            })
            .collect(),
    });
    let (_, _, a) = certified_set_file(&per_step, &mut |_| {}).unwrap();
    let (_, _, b) = certified_set_file(&zono, &mut |_| {}).unwrap();
    assert_eq!(a.tube.blocks, b.tube.blocks);
    assert_eq!(a.tube.box_radius, b.tube.box_radius);
    assert_eq!(b.disturbance.reading, "Zonotope");
    assert_eq!(b.disturbance.w_max, SMALL_BOX.to_vec());
}

#[test]
fn a_zonotope_set_file_verifies_loads_and_refuses_tampering() {
    let f = car_with(zonotope_w(true));
    let (_, margin, tf) = certified_set_file(&f, &mut |_| {}).unwrap();
    assert!(margin > 1.0, "{margin}");
    verify(&tf).unwrap();
    // the coupling generator is split into its lateral and its longitudinal part
    let cols = tf.disturbance.generators[0].len();
    assert_eq!(cols, 7, "{:?}", tf.disturbance.generators);
    for j in 0..cols {
        let lat = [0, 2, 3, 4]
            .iter()
            .any(|&i| tf.disturbance.generators[i][j] != 0.0);
        let lon = [1, 5]
            .iter()
            .any(|&i| tf.disturbance.generators[i][j] != 0.0);
        assert!(lat ^ lon, "column {j} lies in one block");
    }
    let text = tf.render(FileFormat::Json).unwrap();
    let set = TubeSet::parse(&text, FileFormat::Json).unwrap();
    assert_eq!(set.file().disturbance.generators.len(), 6);
    // a generator made smaller than the vehicle record says is refused, naming the field
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let x = v["disturbance"]["generators"][2][0].as_f64().unwrap();
    v["disturbance"]["generators"][2][0] = (x * 0.5).into();
    match TubeSet::parse(&v.to_string(), FileFormat::Json) {
        Err(SchemaError::Certificate(e)) => {
            assert!(e.field().starts_with("disturbance.generators"), "{e}")
        }
        Err(e) => panic!("refused, but not by the certificate: {e}"),
        Ok(_) => panic!("a tampered W loaded"),
    }
    // the CLI: synth writes it, verify accepts it
    let d = temp_dir("zono-cli");
    let car = d.join("car.ron");
    let text = tubesynth::identify::vehicle_text::identified_text(DEFAULT_VEHICLE, &f);
    std::fs::write(&car, text).unwrap();
    let (code, _, err) = tubesynth_in(&d, &["synth", "car.ron", "-o", "sets"]);
    assert_eq!(code, Some(0), "{err}");
    let (code, out, err) = tubesynth_in(&d, &["verify", "sets/gao2014.tube.ron"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("certificate holds"), "{out}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn with_w_drawn_inside_a_zonotope_every_guaranteed_step_is_in_the_tube() {
    let f = car_with(zonotope_w(true));
    let (_, _, tf) = certified_set_file(&f, &mut |_| {}).unwrap();
    let set = TubeSet::from_file(tf).unwrap();
    let mut sc = Scenario::load(&repo("examples/scenarios/paper_7_1_model.ron")).unwrap();
    sc.duration_s = 4.0;
    let ctx = Context::new(sc, set).unwrap();
    let runs = run_trials(&ctx, &[Controller::Robust], 3, false, None).unwrap();
    let s = ControllerSummary::of(&runs.iter().collect::<Vec<_>>());
    // slack voids the rest of a run until e leaves Z and the plan re-anchors
    assert!(s.guaranteed_steps >= 40, "{s:?}");
    assert_eq!(s.guaranteed_containment, Some(1.0), "{s:?}");
}
