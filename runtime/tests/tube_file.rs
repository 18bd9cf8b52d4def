//! The tube set-file schema: the shipped set loads in both formats; wrong versions, shapes,
//! non-finite numbers and empty tightened sets are refused with the field named.

use std::path::PathBuf;
use tubesynth_runtime::{FileFormat, SchemaError, SchemaFile, TubeFile};

fn shipped(ext: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../sets/gao2014.tube.{ext}"))
}

fn json() -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(shipped("json")).unwrap()).unwrap()
}

fn refused(v: serde_json::Value) -> String {
    match TubeFile::parse(&v.to_string(), FileFormat::Json) {
        Err(e @ SchemaError::Invalid { .. }) => e.to_string(),
        Err(e) => panic!("not a validation error: {e}"),
        Ok(_) => panic!("accepted"),
    }
}

#[test]
fn shipped_set_loads_in_both_formats_and_agrees() {
    let a = TubeFile::load(&shipped("ron")).unwrap();
    let b = TubeFile::load(&shipped("json")).unwrap();
    let (ja, jb) = (
        serde_json::to_value(&a).unwrap(),
        serde_json::to_value(&b).unwrap(),
    );
    let mut diffs = Vec::new();
    diff("", &ja, &jb, &mut diffs);
    assert!(
        diffs.is_empty(),
        "RON and JSON differ at {:?}",
        &diffs[..diffs.len().min(5)]
    );
    assert_eq!(a.model.state_names[4], "e_y");
    assert!(a.tube.y_z > 0.0 && a.tube.s_z > 0.0);
}

#[test]
fn bad_files_are_refused_naming_the_field() {
    let mut v = json();
    v["version"] = 7.into();
    assert!(refused(v).starts_with("version:"));
    let mut v = json();
    v["format"] = "tubesynth-polytope".into();
    assert!(refused(v).starts_with("format:"));
    let mut v = json();
    v["gain"]["k"].as_array_mut().unwrap().pop();
    let e = refused(v);
    assert!(e.starts_with("gain.k") && e.contains("rows"), "{e}");
    let mut v = json();
    v["model"]["ad"][2].as_array_mut().unwrap().push(1.0.into());
    assert!(refused(v).starts_with("model.ad[2]"));
    // β_yf ≥ 0.9 against β_yf ≤ 0.34: empty
    let mut v = json();
    v["tightened"]["input"]["b"][3] = (-0.9).into();
    let e = refused(v);
    assert!(e.contains("beta_yf") && e.contains("empty"), "{e}");
    let mut v = json();
    v["tube"]["blocks"][0]["states"][0] = 5.into();
    assert!(refused(v).contains("two blocks"));
    let mut v = json();
    v["model"]["mass"] = (-1.0).into();
    assert!(refused(v).starts_with("model.mass"));
    let mut v = json();
    v["tube"]["blocks"][1]["alpha"] = 1.0.into();
    assert!(refused(v).contains("alpha"));
    let mut v = json();
    v["bound"]["mode"] = "exact".into();
    assert!(refused(v).starts_with("bound.mode"));
    // JSON has no NaN: a string in a number's place is a parse error naming line and column
    let mut v = json();
    v["tube"]["s_z"] = "NaN".into();
    let e = TubeFile::parse(&v.to_string(), FileFormat::Json).unwrap_err();
    assert!(matches!(e, SchemaError::Json(_)), "{e}");
}

/// Paths where two JSON values differ.
fn diff(path: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
    use serde_json::Value::*;
    match (a, b) {
        (Object(x), Object(y)) => {
            for (k, v) in x {
                diff(&format!("{path}.{k}"), v, y.get(k).unwrap_or(&Null), out);
            }
        }
        (Array(x), Array(y)) if x.len() == y.len() => {
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                diff(&format!("{path}[{i}]"), u, v, out);
            }
        }
        _ if a == b => {}
        _ => out.push(format!("{path}: {a} vs {b}")),
    }
}
