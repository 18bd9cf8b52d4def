//! A set file that has not proved itself never becomes a `TubeSet`: the pristine files load,
//! and every tampered copy is refused with one line that names the edited field. Tampered
//! files are made by editing the shipped JSON as a `serde_json::Value`.

use serde_json::Value;
use std::path::PathBuf;
use tubesynth_runtime::certificate::CertificateError;
use tubesynth_runtime::{FileFormat, SchemaError, TubeFile, TubeSet};

fn shipped(ext: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../sets/gao2014.tube.{ext}"))
}

fn json() -> Value {
    serde_json::from_str(&std::fs::read_to_string(shipped("json")).unwrap()).unwrap()
}

fn edit(v: &mut Value, path: &[&str], f: impl Fn(f64) -> f64) {
    let mut x = &mut *v;
    for k in path {
        x = match k.parse::<usize>() {
            Ok(i) => &mut x[i],
            Err(_) => &mut x[*k],
        };
    }
    let old = x
        .as_f64()
        .unwrap_or_else(|| panic!("{path:?} is not a number"));
    *x = f(old).into();
}

fn scale_all(v: &mut Value, path: &[&str], factor: f64) {
    let mut x = &mut *v;
    for k in path {
        x = &mut x[*k];
    }
    for e in x.as_array_mut().unwrap() {
        *e = (e.as_f64().unwrap() * factor).into();
    }
}

/// The refusal of a tampered file: a certificate error, in one line.
fn refusal(v: &Value) -> CertificateError {
    match TubeSet::parse(&v.to_string(), FileFormat::Json) {
        Err(SchemaError::Certificate(e)) => {
            let line = SchemaError::Certificate(e.clone()).to_string();
            assert!(!line.contains('\n'), "{line}");
            assert!(line.contains(e.field()), "{line}");
            e
        }
        Err(e) => panic!("refused, but not by the certificate check: {e}"),
        Ok(_) => panic!("a tampered set file loaded"),
    }
}

fn refused_at(v: &Value, field: &str) -> String {
    let e = refusal(v);
    assert_eq!(e.field(), field, "{e}");
    e.to_string()
}

#[test]
fn the_pristine_files_load() {
    for ext in ["json", "ron"] {
        let set = TubeSet::load(&shipped(ext)).unwrap();
        let c = &set.certificate().certificate;
        assert!(c.radius_slack > 0.0 && c.alpha_slack > 0.0 && c.disturbance_slack > 0.0);
        assert!(set.y_z() > 0.0 && set.s_z() > 0.0);
    }
    // the same, through the text path
    TubeSet::parse(&json().to_string(), FileFormat::Json).unwrap();
}

#[test]
fn the_issue_edits_are_refused_one_by_one_and_all_together() {
    // Ū wider than U itself
    let mut v = json();
    scale_all(&mut v, &["tightened", "input", "b"], 1.5);
    let e = refused_at(&v, "tightened.input.b[0]");
    assert!(e.contains("Ū exceeds U ⊖ KZ"), "{e}");
    // Ξ̄ loosened by 30 %
    let mut v = json();
    scale_all(&mut v, &["tightened", "state", "b"], 1.3);
    let e = refused_at(&v, "tightened.state.b[0]");
    assert!(e.contains("Ξ̄ exceeds Ξ ⊖ Z"), "{e}");
    // no obstacle margin at all
    let mut v = json();
    v["tube"]["y_z"] = 0.0.into();
    v["tube"]["s_z"] = 0.0.into();
    refused_at(&v, "tube.s_z");
    // all three at once
    let mut v = json();
    scale_all(&mut v, &["tightened", "input", "b"], 1.5);
    scale_all(&mut v, &["tightened", "state", "b"], 1.3);
    v["tube"]["y_z"] = 0.0.into();
    v["tube"]["s_z"] = 0.0.into();
    let e = refusal(&v);
    assert!(
        ["tightened.state.b[0]", "tightened.input.b[0]", "tube.s_z"].contains(&e.field()),
        "{e}"
    );
}

#[test]
fn the_obstacle_margins_are_each_checked() {
    for (key, field) in [("s_z", "tube.s_z"), ("y_z", "tube.y_z")] {
        let mut v = json();
        v["tube"][key] = 0.0.into();
        refused_at(&v, field);
        // y_Z just below h_Z(e_y): a part in a million is far beyond the tolerance
        let mut v = json();
        edit(&mut v, &["tube", key], |x| x * (1.0 - 1e-6));
        let e = refused_at(&v, field);
        assert!(e.contains("below Z's half-width"), "{e}");
        // a larger margin is conservative and loads
        let mut v = json();
        edit(&mut v, &["tube", key], |x| x * 1.5);
        TubeSet::parse(&v.to_string(), FileFormat::Json).unwrap();
    }
}

#[test]
fn tampered_closings_are_refused() {
    // one generator of Z shrunk
    let mut v = json();
    for row in v["tube"]["blocks"][0]["generators"].as_array_mut().unwrap() {
        row[5] = (row[5].as_f64().unwrap() * 0.9).into();
    }
    let e = refused_at(&v, "tube.blocks[0].generators");
    assert!(e.contains("stored Z is not"), "{e}");
    // α lowered: A_K^s W̃ ⊆ α W̃ no longer holds
    let mut v = json();
    edit(&mut v, &["tube", "blocks", "1", "alpha"], |a| a * 0.5);
    let e = refused_at(&v, "tube.blocks[1].alpha");
    assert!(e.contains("A_K^s W̃ ⊆ α W̃ fails"), "{e}");
    // α raised: the stored Z is not (1 − α)⁻¹ F_s for it
    let mut v = json();
    v["tube"]["blocks"][1]["alpha"] = 0.5.into();
    let e = refused_at(&v, "tube.blocks[1].generators");
    assert!(e.contains("α = 5.000000e-1"), "{e}");
    // s changed either way
    for ds in [1i64, -1] {
        let mut v = json();
        let s = v["tube"]["blocks"][0]["s"].as_i64().unwrap();
        v["tube"]["blocks"][0]["s"] = (s + ds).into();
        refused_at(&v, "tube.blocks[0].s");
    }
    // W̃ too small for W_d ⊕ B(r̄)
    let mut v = json();
    edit(&mut v, &["tube", "blocks", "0", "w_tilde", "0", "0"], |x| {
        x * 0.5
    });
    let e = refused_at(&v, "tube.blocks[0].w_tilde");
    assert!(e.contains("W_d ⊕ B(r̄) is not inside"), "{e}");
    // r̄ below the tube's own box
    let mut v = json();
    edit(&mut v, &["tube", "r_bar", "4"], |x| x * 0.5);
    let e = refusal(&v);
    assert!(
        e.field() == "tube.r_bar[4]" || e.field() == "tube.blocks[0].w_tilde",
        "{e}"
    );
}

#[test]
fn loosened_tightened_sets_are_refused_and_tightened_ones_load() {
    for i in 0..json()["tightened"]["state"]["b"].as_array().unwrap().len() {
        let mut v = json();
        edit(&mut v, &["tightened", "state", "b", &i.to_string()], |b| {
            b + 1e-3
        });
        refused_at(&v, &format!("tightened.state.b[{i}]"));
        let mut v = json();
        edit(&mut v, &["tightened", "state", "b", &i.to_string()], |b| {
            b - 1e-3
        });
        TubeSet::parse(&v.to_string(), FileFormat::Json).unwrap();
    }
    for i in 0..6 {
        let mut v = json();
        edit(&mut v, &["tightened", "input", "b", &i.to_string()], |b| {
            b + 1e-3
        });
        let e = refused_at(&v, &format!("tightened.input.b[{i}]"));
        assert!(
            e.contains("Ū exceeds U ⊖ KZ") && e.contains("by 1.000e-3"),
            "{e}"
        );
        let mut v = json();
        edit(&mut v, &["tightened", "input", "b", &i.to_string()], |b| {
            b - 1e-3
        });
        TubeSet::parse(&v.to_string(), FileFormat::Json).unwrap();
    }
    // a faster rate than ΔU allows
    let mut v = json();
    edit(&mut v, &["tightened", "input_rate_hi", "1"], |r| r * 2.0);
    refused_at(&v, "tightened.input_rate_hi[1]");
}

#[test]
fn a_lowered_jbar_entry_is_refused_naming_it() {
    let v0 = json();
    let jbar = v0["bound"]["jbar"].as_array().unwrap();
    let mut checked = 0;
    for (i, row) in jbar.iter().enumerate() {
        for (j, x) in row.as_array().unwrap().iter().enumerate() {
            if x.as_f64().unwrap() == 0.0 {
                continue;
            }
            let mut v = v0.clone();
            edit(
                &mut v,
                &["bound", "jbar", &i.to_string(), &j.to_string()],
                |x| x * 0.99,
            );
            let e = refused_at(&v, &format!("bound.jbar[{i}][{j}]"));
            assert!(e.contains("below the bound"), "{e}");
            checked += 1;
        }
    }
    assert_eq!(checked, 9, "the nine non-zero entries of J̄");
    let mut v = json();
    edit(&mut v, &["bound", "jacobian_bound", "2", "0"], |x| x * 0.99);
    refused_at(&v, "bound.jacobian_bound[2][0]");
    let mut v = json();
    edit(&mut v, &["bound", "lipschitz"], |x| x * 0.99);
    refused_at(&v, "bound.lipschitz");
}

#[test]
fn records_that_disagree_with_the_vehicle_record_are_refused() {
    let mut v = json();
    edit(&mut v, &["model", "ad", "0", "2"], |x| x * 1.01);
    refused_at(&v, "model.ad[0][2]");
    let mut v = json();
    v["vehicle"]["vehicle"]["mu"] = 0.6.into();
    let e = refusal(&v);
    assert!(e.field().starts_with("model."), "{e}");
    let mut v = json();
    edit(&mut v, &["disturbance", "w_max", "0"], |x| x * 0.5);
    refused_at(&v, "disturbance.w_max");
    // a wider envelope than the one J̄ was computed over
    let mut v = json();
    edit(&mut v, &["constraints", "state", "b", "0"], |x| x + 1.0);
    refused_at(&v, "constraints.state.b[0]");
    let mut v = json();
    v["vehicle"]["envelope"]["vx_p"][1] = 20.0.into();
    let e = refusal(&v);
    assert!(
        e.field().starts_with("bound.") || e.field().starts_with("constraints."),
        "{e}"
    );
    let mut v = json();
    v["tube"]["h_is_invariant"] = true.into();
    refused_at(&v, "tube.h_is_invariant");
    let mut v = json();
    edit(&mut v, &["tube", "h", "b", "3"], |x| x * 0.95);
    let e = refused_at(&v, "tube.h.b[3]");
    assert!(e.contains("cuts into Z"), "{e}");
    let mut v = json();
    edit(&mut v, &["tube", "box_radius", "2"], |x| x * 1.1);
    refused_at(&v, "tube.box_radius[2]");
}

#[test]
fn a_tampered_file_on_disk_does_not_load_in_either_format() {
    let dir = std::env::temp_dir().join(format!("tubesynth-tampered-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut v = json();
    v["tube"]["y_z"] = 0.0.into();
    let file: TubeFile = serde_json::from_value(v).unwrap();
    for fmt in [FileFormat::Json, FileFormat::Ron] {
        let ext = if fmt == FileFormat::Json {
            "json"
        } else {
            "ron"
        };
        let p = dir.join(format!("bad.tube.{ext}"));
        std::fs::write(&p, file.render(fmt).unwrap()).unwrap();
        let e = TubeSet::load(&p).unwrap_err().to_string();
        assert!(e.starts_with("certificate check failed: tube.y_z:"), "{e}");
        assert!(TubeSet::from_file(file.clone()).is_err());
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Every numeric leaf of a JSON value, as a path.
fn leaves(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Number(_) => out.push(path.clone()),
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                path.push(i.to_string());
                leaves(x, path, out);
                path.pop();
            }
        }
        Value::Object(o) => {
            for (k, x) in o {
                path.push(k.clone());
                leaves(x, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

#[test]
fn arbitrary_edits_never_panic() {
    // seeded edits of numbers anywhere in the file, including absurd ones: each is either
    // refused with a one-line error or loads; none may panic or hang
    let v0 = json();
    let mut all = Vec::new();
    leaves(&v0, &mut Vec::new(), &mut all);
    let mut seed = 0x5eed_u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let factors = [0.0, -1.0, 0.5, 2.0, 1e300, 1e-300, 1.0 + 1e-12];
    for _ in 0..300 {
        let path = &all[(next() % all.len() as u64) as usize];
        let f = factors[(next() % factors.len() as u64) as usize];
        let mut v = v0.clone();
        let keys: Vec<&str> = path.iter().map(|s| s.as_str()).collect();
        let mut x = &mut v;
        for k in &keys {
            x = match k.parse::<usize>() {
                Ok(i) if x.is_array() => &mut x[i],
                _ => &mut x[*k],
            };
        }
        let old = x.as_f64().unwrap();
        *x = if x.is_u64() {
            ((old * f).abs().min(1e6) as u64).into()
        } else {
            (old * f).into()
        };
        match TubeSet::parse(&v.to_string(), FileFormat::Json) {
            Ok(_) => {}
            Err(e) => assert!(!e.to_string().contains('\n'), "{path:?}: {e}"),
        }
    }
}
