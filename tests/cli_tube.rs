//! `tubesynth` (default job), `synth` and `verify` end to end, and the committed set files.

mod common;

use std::path::Path;
use tubesynth_runtime::SchemaFile;

use common::{temp_dir, tubesynth_in as run_in};

fn repo(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn default_job_writes_and_verifies_the_default_set() {
    let d = temp_dir("default");
    let (code, out, err) = run_in(&d, &[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        out.contains("certificate: A_K Z ⊕ W_d ⊕ B(Z) ⊆ Z holds"),
        "{out}"
    );
    assert!(
        out.contains("wrote sets/gao2014.tube.ron and sets/gao2014.tube.json"),
        "{out}"
    );
    for f in ["sets/gao2014.tube.ron", "sets/gao2014.tube.json"] {
        let (code, out, err) = run_in(&d, &["verify", f]);
        assert_eq!(code, Some(0), "{err}");
        assert!(out.contains("certificate holds"), "{out}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn committed_sets_still_verify_and_match_a_fresh_synthesis() {
    let d = temp_dir("committed");
    for f in ["sets/gao2014.tube.ron", "sets/gao2014.tube.json"] {
        let (code, out, err) = run_in(&d, &["verify", &repo(f)]);
        assert_eq!(code, Some(0), "{f}: {err}");
        assert!(out.contains("certificate holds"), "{out}");
    }
    let (code, _, err) = run_in(
        &d,
        &[
            "synth",
            &repo("examples/vehicles/gao2014.ron"),
            "-o",
            "fresh",
        ],
    );
    assert_eq!(code, Some(0), "{err}");
    let load = |p: &Path| tubesynth_runtime::TubeFile::load(p).unwrap();
    let (fresh, committed) = (
        load(&d.join("fresh/gao2014.tube.ron")),
        load(Path::new(&repo("sets/gao2014.tube.ron"))),
    );
    // the same synthesis (to rounding, which may differ between CPUs' FMA use):
    // regenerate with `cargo run --release`
    let stale = "sets/ is stale: run `cargo run --release`";
    let close = |a: &[f64], b: &[f64]| {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1e-3))
    };
    assert!(
        close(&fresh.tube.box_radius, &committed.tube.box_radius),
        "{stale}"
    );
    assert!(close(&fresh.tube.r_bar, &committed.tube.r_bar), "{stale}");
    for (a, b) in fresh.tube.blocks.iter().zip(&committed.tube.blocks) {
        assert_eq!(
            (a.s, a.generators[0].len()),
            (b.s, b.generators[0].len()),
            "{stale}"
        );
    }
    let offsets = |t: &tubesynth_runtime::TubeFile| -> Vec<f64> {
        let r = &t.tightened;
        r.state.b.iter().chain(&r.input.b).copied().collect()
    };

    assert!(close(&offsets(&fresh), &offsets(&committed)), "{stale}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn the_same_vehicle_file_gives_byte_identical_set_files() {
    // no wall-clock time or other run-dependent content in a set file: its SHA-256 names it
    let d = temp_dir("deterministic");
    let vehicle = repo("examples/vehicles/gao2014.ron");
    for out in ["first", "second"] {
        let (code, _, err) = run_in(&d, &["synth", &vehicle, "-o", out]);
        assert_eq!(code, Some(0), "{err}");
    }
    for ext in ["ron", "json"] {
        let read = |dir: &str| std::fs::read(d.join(format!("{dir}/gao2014.tube.{ext}"))).unwrap();
        let (a, b) = (read("first"), read("second"));
        assert!(!a.is_empty());
        assert!(a == b, "two syntheses of the same file differ ({ext})");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn verify_refuses_a_tampered_file_with_one_line_and_exit_1() {
    let d = temp_dir("tamper");
    let text = std::fs::read_to_string(repo("sets/gao2014.tube.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["tube"]["blocks"][0]["alpha"] = serde_json::json!(1e-9);
    std::fs::write(d.join("alpha.tube.json"), v.to_string()).unwrap();
    let (code, _, err) = run_in(&d, &["verify", "alpha.tube.json"]);
    assert_eq!(code, Some(1), "{err}");
    // a hand-edited gain
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["gain"]["k"][1][3] = serde_json::json!(-7.0);
    std::fs::write(d.join("bad.tube.json"), v.to_string()).unwrap();
    let (code, _, err) = run_in(&d, &["verify", "bad.tube.json"]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("bad.tube.json") && err.contains("gain.k differs"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    v["version"] = serde_json::json!(1);
    std::fs::write(d.join("v1.tube.json"), v.to_string()).unwrap();
    let (code, _, err) = run_in(&d, &["verify", "v1.tube.json"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("version"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn synth_failures_leave_no_output() {
    let d = temp_dir("fail");
    let text = std::fs::read_to_string(repo("examples/vehicles/gao2014.ron")).unwrap();
    let cases = [
        (
            "paper.ron",
            text.replace("bounding: Componentwise", "bounding: Paper"),
            "small-gain margin",
        ),
        (
            "perstep.ron",
            text.replace("disturbance: Rate", "disturbance: PerStep"),
            "tightened sets are empty",
        ),
        ("nan.ron", text.replace("mu: 0.5", "mu: NaN"), "mu"),
    ];
    for (file, body, needle) in cases {
        std::fs::write(d.join(file), body).unwrap();
        let (code, _, err) = run_in(&d, &["synth", file, "-o", "out"]);
        assert_eq!(code, Some(1), "{file}");
        assert!(err.contains(file) && err.contains(needle), "{file}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!d.join("out").exists(), "{file} left output behind");
    }
    // --mode overrides the file's bounding and is recorded in the set file
    let (code, _, err) = run_in(&d, &["synth", "--mode", "paper", "-o", "out"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("paper bounding (18) cannot converge"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}
