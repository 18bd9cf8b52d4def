//! SVG figures: well-formed XML with the expected labels and one filled polygon per drawn set;
//! the projected polygons of Z are exact (their edges touch Z's support function).

use std::path::{Path, PathBuf};
use std::process::Command;
use tubesynth::plot::tube_figure::{constraint_polygon, tube_polygon, INFORMATIVE_PAIRS};
use tubesynth::plot::{render_svg, Figure};
use tubesynth_runtime::{SchemaFile, TubeFile};

fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn shipped() -> TubeFile {
    TubeFile::load(&repo("sets/gao2014.tube.ron")).unwrap()
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tubesynth-plot-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn plot(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_tubesynth"))
        .arg("plot")
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

struct Svg {
    texts: Vec<String>,
    polygons: usize,
    polylines: usize,
}

fn parse(path: &Path) -> Svg {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let count = |name: &str| {
        doc.descendants()
            .filter(|n| n.tag_name().name() == name)
            .count()
    };
    Svg {
        texts: doc
            .descendants()
            .filter(|n| n.tag_name().name() == "text")
            .filter_map(|n| n.text().map(str::to_string))
            .collect(),
        polygons: count("polygon"),
        polylines: count("polyline"),
    }
}

fn has(svg: &Svg, label: &str) -> bool {
    svg.texts.iter().any(|t| t.contains(label))
}

#[test]
fn all_figure_has_its_labels_and_one_filled_polygon_per_set() {
    let d = temp_dir("all");
    let (code, err) = plot(
        &d,
        &[
            repo("sets/gao2014.tube.ron").to_str().unwrap(),
            "--all",
            "-o",
            "all.svg",
        ],
    );
    assert_eq!(code, Some(0), "{err}");
    let svg = parse(&d.join("all.svg"));
    for label in [
        "gao2014",
        "componentwise",
        "vy_p [m/s]",
        "yaw_rate [rad/s]",
        "e_psi [rad]",
        "e_y [m]",
        "vx_p [m/s]",
        "s [m]",
        "envelope Ξ",
        "tightened Ξ̄ = Ξ ⊖ Z",
        "tube Z",
        "K·Z per input",
        "beta_yf",
        "32 %",
    ] {
        assert!(has(&svg, label), "missing {label:?} in {:?}", svg.texts);
    }
    // three sets (Ξ, Ξ̄, Z) on three pairs, Z alone on (vx_p, s) where Ξ is unbounded
    assert_eq!(svg.polygons, 3 * 3 + 1);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn pair_and_iteration_figures() {
    let d = temp_dir("pair");
    let set = repo("sets/gao2014.tube.json");
    let (code, err) = plot(
        &d,
        &[
            set.to_str().unwrap(),
            "--axes",
            "e_y,e_psi",
            "-o",
            "pair.svg",
        ],
    );
    assert_eq!(code, Some(0), "{err}");
    let svg = parse(&d.join("pair.svg"));
    assert_eq!(svg.polygons, 3);
    assert!(has(&svg, "e_y [m]") && has(&svg, "e_psi [rad]"));
    let (code, err) = plot(
        &d,
        &[set.to_str().unwrap(), "--iterations", "-o", "iter.svg"],
    );
    assert_eq!(code, Some(0), "{err}");
    let svg = parse(&d.join("iter.svg"));
    assert_eq!(svg.polygons, 1, "only Z is filled");
    // Ω_1, Ω_2, Ω_4, … Ω_95 outlines (8) + Z's outline, and six radius series
    let picks = tubesynth::plot::tube_figure::picked_iterations(shipped().synthesis.record.len());
    assert!(
        svg.polylines >= picks.len() + 1 + 6,
        "{} polylines",
        svg.polylines
    );
    assert!(has(&svg, "Ω_1") && has(&svg, "iteration i"));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn projected_tube_polygons_touch_the_support_function_of_z() {
    let tf = shipped();
    // h_Z(d) = Σ_b d_bᵀ c_b + ‖G_bᵀ d_b‖₁
    let h = |d: &[f64; 6]| -> f64 {
        tf.tube
            .blocks
            .iter()
            .map(|b| {
                let db: Vec<f64> = b.states.iter().map(|&s| d[s]).collect();
                let c: f64 = db.iter().zip(&b.center).map(|(x, y)| x * y).sum();
                let m = b.generators[0].len();
                c + (0..m)
                    .map(|j| {
                        (0..db.len())
                            .map(|i| db[i] * b.generators[i][j])
                            .sum::<f64>()
                            .abs()
                    })
                    .sum::<f64>()
            })
            .sum()
    };
    for (x, y) in INFORMATIVE_PAIRS.into_iter().chain([(0, 4), (1, 3)]) {
        let p = tube_polygon(&tf, x, y).unwrap();
        assert!(p.len() >= 4, "({x}, {y})");
        let scale = tf.tube.box_radius[x].max(tf.tube.box_radius[y]);
        for k in 0..p.len() {
            let (a, b) = (p[k], p[(k + 1) % p.len()]);
            // outward normal of a counter-clockwise edge
            let (nx, ny) = (b.1 - a.1, a.0 - b.0);
            let norm = (nx * nx + ny * ny).sqrt();
            if norm < 1e-14 * scale {
                continue;
            }
            let mut d = [0.0; 6];
            d[x] = nx / norm;
            d[y] = ny / norm;
            let hz = h(&d);
            let on_edge = (a.0 * d[x] + a.1 * d[y]).max(b.0 * d[x] + b.1 * d[y]);
            assert!(
                (on_edge - hz).abs() <= 1e-9 * scale,
                "({x},{y}) edge {k}: {on_edge} vs {hz}"
            );
            // and no vertex lies beyond it
            for q in &p {
                assert!(q.0 * d[x] + q.1 * d[y] <= hz + 1e-9 * scale);
            }
        }
    }
}

#[test]
fn constraint_projections_are_bounded_only_where_the_envelope_is() {
    let tf = shipped();
    let xi = constraint_polygon(&tf.constraints.state, 0, 2)
        .unwrap()
        .unwrap();
    // the (vy_p, yaw_rate) envelope is the box cut by the two rear-slip rows: a hexagon
    assert_eq!(xi.len(), 6);
    assert!(constraint_polygon(&tf.constraints.state, 1, 5)
        .unwrap()
        .is_none());
    let tight = constraint_polygon(&tf.tightened.state, 3, 4)
        .unwrap()
        .unwrap();
    let half = tight.iter().map(|p| p.1).fold(0.0, f64::max);
    assert!((half - tf.tightened.state.b[9]).abs() < 1e-12, "{half}");
}

#[test]
fn bad_arguments_are_refused() {
    let d = temp_dir("bad");
    let set = repo("sets/gao2014.tube.ron");
    let s = set.to_str().unwrap();
    let (code, err) = plot(&d, &[s, "--axes", "e_y,heading"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("unknown state \"heading\""), "{err}");
    let (code, err) = plot(&d, &[s, "--axes", "e_y"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("two state names"), "{err}");
    let (code, err) = plot(&d, &[s, "-o", "x.png"]);
    assert_eq!(code, Some(1));
    assert!(err.contains(".svg"), "{err}");
    let (code, _) = plot(&d, &["missing.tube.ron"]);
    assert_eq!(code, Some(1));
    assert_eq!(
        std::fs::read_dir(&d).unwrap().count(),
        0,
        "no output on failure"
    );
    let empty = Figure {
        title: "t".into(),
        panels: vec![],
        columns: 1,
        panel_size: (100, 100),
    };
    assert!(render_svg(&empty).is_err());
    std::fs::remove_dir_all(&d).ok();
}
