//! The linear ε-mRPI set against independent references (tools/gen_mrpi_fixtures.py: the
//! support function of Σ A^i W in ~300 directions, with a rigorous tail bound), and the
//! `tubesynth mrpi` command.

mod common;

use nalgebra::{DMatrix, DVector};
use std::path::PathBuf;
use tubesynth::polytope::{Polytope, Zonotope};
use tubesynth::tube::{mrpi, mrpi_polytope, MrpiOutcome, MrpiPolytopeOutcome, MrpiSettings};

fn fixture(name: &str) -> serde_json::Value {
    let p =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("tests/fixtures/mrpi/{name}.json"));
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn matrix(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

const NAMES: [&str; 4] = ["double_integrator", "oscillator", "system4d", "zonotope_w"];

#[test]
fn mrpi_contains_the_reference_and_lies_within_epsilon_of_it() {
    for name in NAMES {
        let f = fixture(name);
        let a = matrix(&f["a"]);
        let g = matrix(&f["w_generators"]);
        let n = a.nrows();
        let w = Zonotope::new(DVector::zeros(n), g).unwrap();
        let lower: Vec<f64> = serde_json::from_value(f["lower"].clone()).unwrap();
        let upper: Vec<f64> = serde_json::from_value(f["upper"].clone()).unwrap();
        let dirs: Vec<Vec<f64>> = serde_json::from_value(f["directions"].clone()).unwrap();
        for eps in [1e-2, 1e-4] {
            let settings = MrpiSettings {
                epsilon: eps,
                ..MrpiSettings::default()
            };
            let MrpiOutcome::Done(m) = mrpi(&a, &w, &settings).unwrap() else {
                panic!("{name}: limit");
            };
            assert!(m.error_bound <= eps, "{name}: {}", m.error_bound);
            let mut excess: f64 = 0.0;
            for (k, d) in dirs.iter().enumerate() {
                let d = DVector::from_column_slice(d);
                let h = m.z.support(&d).unwrap().0;
                // contains the mRPI set: h_Z ≥ h_F∞ ≥ lower
                assert!(
                    h >= lower[k] * (1.0 - 1e-12),
                    "{name} dir {k}: {h} < {}",
                    lower[k]
                );
                // within ε in the ∞-norm: h_Z ≤ h_F∞ + ε‖d‖₁ ≤ upper + ε‖d‖₁
                let slack = upper[k] + eps * d.lp_norm(1) - h;
                assert!(slack >= -1e-12 * upper[k], "{name} dir {k}: {h} too large");
                excess = excess.max((h - upper[k]) / d.lp_norm(1));
            }
            // the reported distance bound is honest: no direction exceeds it
            assert!(
                excess <= m.error_bound * (1.0 + 1e-9) + 1e-15,
                "{name}: {excess} > {}",
                m.error_bound
            );
        }
    }
}

#[test]
fn mrpi_box_radii_match_the_reference() {
    for name in NAMES {
        let f = fixture(name);
        let a = matrix(&f["a"]);
        let w = Zonotope::new(DVector::zeros(a.nrows()), matrix(&f["w_generators"])).unwrap();
        let lo: Vec<f64> = serde_json::from_value(f["box_radius_lower"].clone()).unwrap();
        let MrpiOutcome::Done(m) = mrpi(
            &a,
            &w,
            &MrpiSettings {
                epsilon: 1e-9,
                ..Default::default()
            },
        )
        .unwrap() else {
            panic!()
        };
        let r = m.z.interval_radius();
        for i in 0..r.len() {
            assert!(
                (r[i] - lo[i]).abs() <= 1e-9 + 1e-12 * lo[i],
                "{name}: {} vs {}",
                r[i],
                lo[i]
            );
        }
    }
}

#[test]
fn polytope_w_gives_the_same_set_as_its_zonotope() {
    let f = fixture("double_integrator");
    let a = matrix(&f["a"]);
    let g = matrix(&f["w_generators"]);
    let wz = Zonotope::new(DVector::zeros(2), g.clone()).unwrap();
    let wp = Polytope::boxed(&[-g[(0, 0)], -g[(1, 1)]], &[g[(0, 0)], g[(1, 1)]]).unwrap();
    let settings = MrpiSettings {
        epsilon: 1e-3,
        ..MrpiSettings::default()
    };
    let MrpiOutcome::Done(m) = mrpi(&a, &wz, &settings).unwrap() else {
        panic!()
    };
    let MrpiPolytopeOutcome::Done { set, s, .. } =
        mrpi_polytope(&a, &wp, &settings, 100_000).unwrap()
    else {
        panic!()
    };
    assert_eq!(s, m.s);
    let zp = m.z.to_polytope(&Default::default()).unwrap();
    assert!(set.approx_eq_tol(&zp, 1e-9).unwrap());
}

#[test]
fn unstable_or_flat_inputs_are_refused() {
    let w = Zonotope::from_box(&[0.0, 0.0], &[0.1, 0.1]).unwrap();
    let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 1.0]);
    let e = mrpi(&a, &w, &MrpiSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("not stable"), "{e}");
    let flat = Zonotope::from_box(&[0.0, 0.0], &[0.1, 0.0]).unwrap();
    let a = DMatrix::from_row_slice(2, 2, &[0.5, 0.1, 0.0, 0.5]);
    let e = mrpi(&a, &flat, &MrpiSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("flat"), "{e}");
    let e = mrpi(
        &a,
        &w,
        &MrpiSettings {
            epsilon: -1.0,
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("epsilon"), "{e}");
}

#[test]
fn mrpi_command_writes_polytope_and_zonotope() {
    let dir = std::env::temp_dir().join(format!("tubesynth-mrpi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("a.json"), "[[0.9, 0.1], [-0.1, 0.8]]").unwrap();
    std::fs::write(
        dir.join("w.json"),
        r#"{"format": "tubesynth-polytope", "version": 1, "dim": 2,
            "z": {"center": [0, 0], "generators": [[0.1, 0.0], [0.0, 0.05]]}}"#,
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_tubesynth"))
        .args([
            "mrpi", "--a", "a.json", "--w", "w.json", "--eps", "1e-4", "-o", "z.json",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("z.json")).unwrap()).unwrap();
    assert!(v["z"]["generators"][0].as_array().unwrap().len() > 10);
    assert!(v["v"].as_array().unwrap().len() > 4);
    // an unstable A: one-line error, exit 1, no output
    std::fs::write(dir.join("b.json"), "[[1.1, 0.0], [0.0, 0.5]]").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_tubesynth"))
        .args(["mrpi", "--a", "b.json", "--w", "w.json", "-o", "y.json"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("not stable") && err.lines().count() == 1,
        "{err}"
    );
    assert!(!dir.join("y.json").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// The box |w| ≤ (0.1, 0.1, 0.05, 0.01) given as a zonotope, as its 16 vertices and as its 8
/// rows: all three take the zonotope path and give the same set (to the recognition
/// tolerance), and a cross-polytope W, which no zonotope is, is refused by the explicit method
/// at once and answered by the implicit one.
#[test]
fn mrpi_of_a_box_w_in_three_forms_agrees() {
    let dir = tempdir("mrpi_forms");
    let a = "[[0.62, 0.31, -0.05, 0.1], [0.2, -0.35, 0.12, 0.04], [-0.08, 0.15, 0.48, 0.2], [0.1, 0.02, -0.1, 0.3]]";
    std::fs::write(dir.join("A.json"), a).unwrap();
    let r = [0.1, 0.1, 0.05, 0.01];
    let hdr = r#""format": "tubesynth-polytope", "version": 1, "dim": 4"#;
    let gens: Vec<String> = (0..4)
        .map(|i| {
            format!(
                "{:?}",
                (0..4)
                    .map(|j| if i == j { r[i] } else { 0.0 })
                    .collect::<Vec<_>>()
            )
        })
        .collect();
    std::fs::write(
        dir.join("Wz.json"),
        format!(
            r#"{{{hdr}, "z": {{"center": [0, 0, 0, 0], "generators": [{}]}}}}"#,
            gens.join(",")
        ),
    )
    .unwrap();
    let mut verts = Vec::new();
    for k in 0..16 {
        let v: Vec<f64> = (0..4)
            .map(|i| if k >> i & 1 == 1 { r[i] } else { -r[i] })
            .collect();
        verts.push(format!("{v:?}"));
    }
    std::fs::write(
        dir.join("Wv.json"),
        format!(r#"{{{hdr}, "v": [{}]}}"#, verts.join(",")),
    )
    .unwrap();
    let (mut rows, mut b) = (Vec::new(), Vec::new());
    for (i, ri) in r.iter().enumerate() {
        for s in [1.0, -1.0] {
            let row: Vec<f64> = (0..4).map(|j| if i == j { s } else { 0.0 }).collect();
            rows.push(format!("{row:?}"));
            b.push(*ri);
        }
    }
    std::fs::write(
        dir.join("Wh.json"),
        format!(
            r#"{{{hdr}, "h": {{"a": [{}], "b": {b:?}}}}}"#,
            rows.join(",")
        ),
    )
    .unwrap();
    let mut sets = Vec::new();
    for form in ["Wz", "Wv", "Wh"] {
        let out = dir.join(format!("{form}_out.json"));
        let (ok, stdout, stderr) = tubesynth(&[
            "mrpi",
            "--a",
            dir.join("A.json").to_str().unwrap(),
            "--w",
            dir.join(format!("{form}.json")).to_str().unwrap(),
            "--eps",
            "1e-3",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(ok, "{form}: {stderr}");
        if form != "Wz" {
            assert!(stdout.contains("W is a zonotope"), "{form}: {stdout}");
        }
        let f: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let g = matrix(&f["z"]["generators"]);
        sets.push(Zonotope::new(DVector::zeros(4), g).unwrap());
    }
    for k in 0..40 {
        let d = DVector::from_fn(4, |i, _| ((k * 7 + i * 3) as f64 * 0.61).sin());
        let h0 = sets[0].support(&d).unwrap().0;
        for z in &sets[1..] {
            let h = z.support(&d).unwrap().0;
            assert!((h - h0).abs() <= 1e-8 * h0.abs().max(1.0), "{h} vs {h0}");
            assert!(
                h >= h0 * (1.0 - 1e-15),
                "the recognised W must contain the given one"
            );
        }
    }
    // a cross-polytope is no zonotope: refused at once by --method explicit, answered by auto
    let cross: Vec<String> = (0..8)
        .map(|k| {
            let v: Vec<f64> = (0..4)
                .map(|i| {
                    if i == k / 2 {
                        if k % 2 == 0 {
                            r[i]
                        } else {
                            -r[i]
                        }
                    } else {
                        0.0
                    }
                })
                .collect();
            format!("{v:?}")
        })
        .collect();
    std::fs::write(
        dir.join("Wc.json"),
        format!(r#"{{{hdr}, "v": [{}]}}"#, cross.join(",")),
    )
    .unwrap();
    let args = |method: &'static str| {
        vec![
            "mrpi".to_string(),
            "--a".into(),
            dir.join("A.json").to_str().unwrap().into(),
            "--w".into(),
            dir.join("Wc.json").to_str().unwrap().into(),
            "--method".into(),
            method.into(),
            "-o".into(),
            dir.join(format!("Wc_{method}.json"))
                .to_str()
                .unwrap()
                .into(),
        ]
    };
    let explicit = args("explicit");
    let (ok, _, stderr) = tubesynth(&explicit.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert!(!ok && stderr.contains("above the limit"), "{stderr}");
    assert!(!dir.join("Wc_explicit.json").exists());
    let auto = args("auto");
    let (ok, stdout, stderr) = tubesynth(&auto.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert!(ok, "{stderr}");
    assert!(stdout.contains("template hull"), "{stdout}");
}

fn tempdir(name: &str) -> PathBuf {
    common::temp_dir(name)
}

fn tubesynth(args: &[&str]) -> (bool, String, String) {
    let (code, out, err) = common::tubesynth_in(&std::env::temp_dir(), args);
    (code == Some(0), out, err)
}
