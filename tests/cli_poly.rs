//! The `tubesynth poly` command line: every subcommand on files, and bad input giving one
//! clear line, a non-zero exit and no output file.

use std::path::{Path, PathBuf};
use std::process::Command;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tubesynth-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(d: &Path, name: &str, text: &str) -> PathBuf {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tubesynth"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const SQUARE: &str = r#"{"format": "tubesynth-polytope", "version": 1, "dim": 2, "h": null,
  "v": [[-1, -1], [1, -1], [1, 1], [-1, 1], [0, 0], [1, 1]]}"#;
const SMALL_BOX_RON: &str = r#"(format: "tubesynth-polytope", version: 1, dim: 2,
  h: Some((a: [[1, 0], [0, 1], [-1, 0], [0, -1]], b: [0.25, 0.5, 0.25, 0.5])), v: None)"#;

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

#[test]
fn every_subcommand_writes_both_minimal_representations() {
    let d = dir("ok");
    let sq = write(&d, "square.json", SQUARE);
    let sb = write(&d, "small.ron", SMALL_BOX_RON);
    let m = write(&d, "m.json", "[[2, 0], [0, 1], [1, 1]]");
    let cases: Vec<(Vec<String>, usize, usize)> = vec![
        (vec!["convert".into(), s(&sq).into()], 4, 4),
        (vec!["minkowski".into(), s(&sq).into(), s(&sb).into()], 4, 4),
        (
            vec!["pontryagin".into(), s(&sq).into(), s(&sb).into()],
            4,
            4,
        ),
        (vec!["intersect".into(), s(&sq).into(), s(&sb).into()], 4, 4),
        (vec!["hull".into(), s(&sq).into(), s(&sb).into()], 4, 4),
        (
            vec!["map".into(), s(&sq).into(), "--matrix".into(), s(&m).into()],
            4,
            4,
        ),
        (
            vec!["project".into(), s(&sq).into(), "--dims".into(), "1".into()],
            2,
            2,
        ),
    ];
    for (i, (args, nf, nv)) in cases.into_iter().enumerate() {
        for ext in ["json", "ron"] {
            let out = d.join(format!("out{i}.{ext}"));
            let mut full = vec!["poly".to_string()];
            full.extend(args.iter().cloned());
            full.extend(["-o".to_string(), s(&out).to_string()]);
            let refs: Vec<&str> = full.iter().map(|x| x.as_str()).collect();
            let (ok, _, err) = run(&refs);
            assert!(ok, "{full:?}: {err}");
            let (okk, info, err) = run(&["poly", "info", s(&out)]);
            assert!(okk, "{err}");
            let info: serde_json::Value = serde_json::from_str(&info).unwrap();
            assert_eq!(info["n_facets"], nf, "{full:?}");
            assert_eq!(info["n_vertices"], nv, "{full:?}");
        }
    }
    // the pontryagin difference is the box [-0.75, 0.75] × [-0.5, 0.5]
    let (ok, _, _) = run(&[
        "poly",
        "pontryagin",
        s(&sq),
        s(&sb),
        "-o",
        s(&d.join("p.json")),
    ]);
    assert!(ok);
    let p = read_json(&d.join("p.json"));
    assert_eq!(p["v"].as_array().unwrap().len(), 4);
    assert_eq!(p["h"]["a"].as_array().unwrap().len(), 4);
    let (_, info, _) = run(&["poly", "info", s(&d.join("p.json"))]);
    let info: serde_json::Value = serde_json::from_str(&info).unwrap();
    assert!((info["volume"].as_f64().unwrap() - 1.5).abs() < 1e-9);
    assert!((info["chebyshev_radius"].as_f64().unwrap() - 0.5).abs() < 1e-7);
    assert_eq!(info["box_hi"][0].as_f64().unwrap(), 0.75);
}

#[test]
fn info_reports_every_field() {
    let d = dir("info");
    let sq = write(&d, "square.json", SQUARE);
    let (ok, out, err) = run(&["poly", "info", s(&sq)]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "dim",
        "empty",
        "bounded",
        "n_facets",
        "n_vertices",
        "volume",
        "chebyshev_center",
        "chebyshev_radius",
        "box_lo",
        "box_hi",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["volume"], 4.0);
    // unbounded and empty sets are reported, not errors
    let half = write(
        &d,
        "half.json",
        r#"{"format":"tubesynth-polytope","version":1,"dim":2,"h":{"a":[[1,0]],"b":[1]},"v":null}"#,
    );
    let (ok, out, _) = run(&["poly", "info", s(&half)]);
    assert!(ok);
    assert!(out.contains("\"bounded\":false"), "{out}");
    let empty = write(
        &d,
        "empty.json",
        r#"{"format":"tubesynth-polytope","version":1,"dim":1,"h":{"a":[[1],[-1]],"b":[0,-1]},"v":null}"#,
    );
    let (ok, out, _) = run(&["poly", "info", s(&empty)]);
    assert!(ok);
    assert!(out.contains("\"empty\":true"), "{out}");
}

#[test]
fn zonotope_files_convert_to_h_and_v() {
    let d = dir("zono");
    let z = write(
        &d,
        "z.json",
        r#"{"format":"tubesynth-polytope","version":1,"dim":2,
        "z":{"center":[1,0],"generators":[[1,0,1],[0,1,1]]}}"#,
    );
    let out = d.join("zc.json");
    let (ok, _, err) = run(&["poly", "convert", s(&z), "-o", s(&out)]);
    assert!(ok, "{err}");
    let f = read_json(&out);
    assert_eq!(f["v"].as_array().unwrap().len(), 6);
    assert_eq!(f["h"]["a"].as_array().unwrap().len(), 6);
    assert!(f["z"].is_object(), "the zonotope is kept");
    // past the limit: a clear refusal
    let (ok, _, err) = run(&[
        "poly",
        "convert",
        s(&z),
        "-o",
        s(&d.join("no.json")),
        "--max-facets",
        "2",
    ]);
    assert!(!ok);
    assert!(err.contains("above the limit of 2"), "{err}");
    assert!(!d.join("no.json").exists());
}

#[test]
fn bad_input_gives_one_line_and_no_output() {
    let d = dir("bad");
    let good = write(&d, "good.json", SQUARE);
    let cases: Vec<(&str, String, &str)> = vec![
        ("malformed.json", "{\"format\": ".into(), "malformed JSON"),
        ("malformed.ron", "(format: \"tubesynth-polytope\", version: ".into(), "malformed RON"),
        ("format.json", SQUARE.replace("tubesynth-polytope", "something-else"), "format: is \"something-else\""),
        ("version.json", SQUARE.replace("\"version\": 1", "\"version\": 2"), "version: is 2"),
        ("ragged.json", SQUARE.replace("[1, -1]", "[1, -1, 3]"), "v[1]: has 3 entries, expected 2"),
        ("nan.ron", "(format: \"tubesynth-polytope\", version: 1, dim: 2, v: Some([[0, 0], [NaN, 1], [1, 0]]))".into(), "v[1][0]"),
        ("inf.ron", "(format: \"tubesynth-polytope\", version: 1, dim: 2, v: Some([[0, 0], [inf, 1], [1, 0]]))".into(), "not a finite number"),
        ("unbounded.json", r#"{"format":"tubesynth-polytope","version":1,"dim":2,"h":{"a":[[1,0],[0,1]],"b":[1,1]},"v":null}"#.into(), "unbounded"),
        ("dim3.json", r#"{"format":"tubesynth-polytope","version":1,"dim":3,"v":[[0,0,0],[1,0,0],[0,1,0],[0,0,1]]}"#.into(), "dimension mismatch"),
        ("none.json", r#"{"format":"tubesynth-polytope","version":1,"dim":2}"#.into(), "none of the representations"),
        ("unknown.json", r#"{"format":"tubesynth-polytope","version":1,"dim":2,"v":[[0,0]],"extra":1}"#.into(), "unknown field"),
        ("wrongext.txt", SQUARE.into(), "unknown file extension"),
    ];
    for (name, text, expect) in cases {
        let bad = write(&d, name, &text);
        let out = d.join(format!("{name}.out.json"));
        let (ok, _, err) = run(&["poly", "minkowski", s(&good), s(&bad), "-o", s(&out)]);
        assert!(!ok, "{name} should fail");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{name}: one line, got {err:?}"
        );
        assert!(err.contains(expect), "{name}: {err}");
        assert!(
            err.contains(name),
            "{name}: the message names the file: {err}"
        );
        assert!(!out.exists(), "{name}: no output written");
        let leftovers: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "temporary files left behind");
    }
    // bad matrix and bad projection indices and a bad output extension
    let m = write(&d, "m.json", "[[1, 2, 3]]");
    let (ok, _, err) = run(&[
        "poly",
        "map",
        s(&good),
        "--matrix",
        s(&m),
        "-o",
        s(&d.join("o.json")),
    ]);
    assert!(!ok && err.contains("row 0 has 3 entries"), "{err}");
    let (ok, _, err) = run(&[
        "poly",
        "project",
        s(&good),
        "--dims",
        "0,5",
        "-o",
        s(&d.join("o.json")),
    ]);
    assert!(!ok && err.contains("out of range"), "{err}");
    let (ok, _, err) = run(&["poly", "convert", s(&good), "-o", s(&d.join("o.txt"))]);
    assert!(!ok && err.contains("unknown file extension"), "{err}");
    let (ok, _, err) = run(&["poly", "info", s(&d.join("missing.json"))]);
    assert!(!ok && err.contains("cannot read"), "{err}");
    // an empty tightened result is written as the empty set, not an error
    let big = write(
        &d,
        "big.json",
        r#"{"format":"tubesynth-polytope","version":1,"dim":2,"v":[[-5,-5],[5,-5],[5,5],[-5,5]]}"#,
    );
    let (ok, _, err) = run(&[
        "poly",
        "pontryagin",
        s(&good),
        s(&big),
        "-o",
        s(&d.join("e.json")),
    ]);
    assert!(ok, "{err}");
    assert_eq!(
        read_json(&d.join("e.json"))["v"].as_array().unwrap().len(),
        0
    );
}

/// `poly convert --simplify TOL`: the JSON line, the points inside the rows, and a refused
/// tolerance giving one line, a non-zero exit and no output file.
#[test]
fn simplify_prints_its_guarantee_and_refuses_a_tolerance_it_cannot_meet() {
    let d = dir("simplify");
    // an octagon's rows printed with 9 digits: the rounded rows' exact polygon is the octagon
    let c = (std::f64::consts::FRAC_1_SQRT_2 * 1e9).round() / 1e9;
    let rows = format!(
        r#"{{"format": "tubesynth-polytope", "version": 1, "dim": 2, "v": null,
  "h": {{"a": [[1, 0], [{c}, {c}], [0, 1], [-{c}, {c}], [-1, 0], [-{c}, -{c}], [0, -1], [{c}, -{c}]],
         "b": [1, 1, 1, 1, 1, 1, 1, 1]}}}}"#
    );
    let input = write(&d, "octagon.json", &rows);
    let out = d.join("few.json");
    let (ok, stdout, stderr) = run(&[
        "poly",
        "convert",
        "--simplify",
        "1e-6",
        s(&input),
        "-o",
        s(&out),
    ]);
    assert!(ok, "{stderr}");
    let line: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(line["met"], true, "{line}");
    assert_eq!(line["vertices"], 8, "{line}");
    let distance = line["distance"].as_f64().unwrap();
    let scale = line["scale"].as_f64().unwrap();
    assert!(distance >= 0.0 && distance <= 1e-6 * scale, "{line}");
    let v = read_json(&out)["v"].clone();
    let points: Vec<Vec<f64>> = serde_json::from_value(v).unwrap();
    assert_eq!(points.len(), 8);
    let normals = [
        (1.0, 0.0),
        (c, c),
        (0.0, 1.0),
        (-c, c),
        (-1.0, 0.0),
        (-c, -c),
        (0.0, -1.0),
        (c, -c),
    ];
    for p in &points {
        for (a0, a1) in normals {
            assert!(a0 * p[0] + a1 * p[1] <= 1.0 + 1e-12, "{p:?} outside");
        }
    }
    let refused = d.join("refused.json");
    let (ok, _, stderr) = run(&[
        "poly",
        "convert",
        "--simplify",
        "1e-12",
        s(&input),
        "-o",
        s(&refused),
    ]);
    assert!(!ok);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("simplify tolerance 1e-12"), "{stderr}");
    assert!(!refused.exists());
}
