//! Every figure fits its canvas: each element of the SVG — text (with an estimate of its
//! extent), rectangles, lines, polylines, polygons and circles — lies inside the declared
//! width × height. Checked for every panel kind, for heat maps of 1, 4 and 7 rows and 1 and
//! 15 columns, and for every shipped SVG.

use std::path::{Path, PathBuf};
use tubesynth::plot::{
    render_svg, Bar, BarPanel, Figure, HeatPanel, LinePanel, Marker, Panel, Role, ScatterPanel,
    ScatterSeries, SetPanel, Shape, ShapeKind,
};

/// Width of one character, in ems: above the average of common sans-serif faces (≈ 0.5), so
/// that a label the test passes fits in the viewer's font too.
const EM_PER_CHAR: f64 = 0.58;

/// Pixels an element may reach past the edge (stroke widths and rounding).
const SLACK_PX: f64 = 1.5;

fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn attr(n: &roxmltree::Node, name: &str) -> f64 {
    n.attribute(name)
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.0)
}

/// The box of a text element: its anchor and baseline shift, the font size, the characters
/// and a rotation about a point, as plotters writes them.
fn text_box(n: &roxmltree::Node) -> Vec<(f64, f64)> {
    let (x, y, fs) = (attr(n, "x"), attr(n, "y"), attr(n, "font-size"));
    let chars = n.text().unwrap_or("").trim().chars().count() as f64;
    let w = EM_PER_CHAR * fs * chars;
    let (x0, x1) = match n.attribute("text-anchor") {
        Some("middle") => (x - w / 2.0, x + w / 2.0),
        Some("end") => (x - w, x),
        _ => (x, x + w),
    };
    let (y0, y1) = match n.attribute("dy") {
        Some("0.76em") => (y, y + fs),
        Some("0.5ex") => (y - 0.5 * fs, y + 0.5 * fs),
        Some("-0.5ex") => (y - fs, y),
        _ => (y - 0.8 * fs, y + 0.2 * fs),
    };
    let corners = vec![(x0, y0), (x1, y0), (x0, y1), (x1, y1)];
    let Some(t) = n.attribute("transform") else {
        return corners;
    };
    let args: Vec<f64> = t
        .trim_start_matches("rotate(")
        .trim_end_matches(')')
        .split(',')
        .map(|a| a.trim().parse().expect("rotate(angle, cx, cy)"))
        .collect();
    let (a, cx, cy) = (args[0].to_radians(), args[1], args[2]);
    corners
        .into_iter()
        .map(|(px, py)| {
            let (dx, dy) = (px - cx, py - cy);
            (
                cx + dx * a.cos() - dy * a.sin(),
                cy + dx * a.sin() + dy * a.cos(),
            )
        })
        .collect()
}

/// The points every drawn element reaches.
fn extents(n: &roxmltree::Node) -> Vec<(f64, f64)> {
    match n.tag_name().name() {
        "text" => text_box(n),
        "rect" => {
            let (x, y) = (attr(n, "x"), attr(n, "y"));
            vec![(x, y), (x + attr(n, "width"), y + attr(n, "height"))]
        }
        "line" => vec![
            (attr(n, "x1"), attr(n, "y1")),
            (attr(n, "x2"), attr(n, "y2")),
        ],
        "circle" => {
            let (x, y, r) = (attr(n, "cx"), attr(n, "cy"), attr(n, "r"));
            vec![(x - r, y - r), (x + r, y + r)]
        }
        "polyline" | "polygon" => n
            .attribute("points")
            .unwrap_or("")
            .split_whitespace()
            .map(|p| {
                let (a, b) = p.split_once(',').expect("x,y");
                (a.parse().unwrap(), b.parse().unwrap())
            })
            .collect(),
        _ => vec![],
    }
}

/// The elements that leave the canvas, described (empty: it fits).
fn outside(svg: &str) -> Vec<String> {
    let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
    let root = doc.root_element();
    let (w, h) = (attr(&root, "width"), attr(&root, "height"));
    assert!(w > 0.0 && h > 0.0, "the canvas has a size");
    let mut out = Vec::new();
    for n in doc.descendants().filter(|n| n.is_element()) {
        for (x, y) in extents(&n) {
            if x < -SLACK_PX || y < -SLACK_PX || x > w + SLACK_PX || y > h + SLACK_PX {
                out.push(format!(
                    "<{}> {:?} reaches ({x:.0}, {y:.0}) on a {w} × {h} canvas",
                    n.tag_name().name(),
                    n.text().unwrap_or("")
                ));
                break;
            }
        }
    }
    out
}

fn assert_fits(name: &str, svg: &str) {
    let out = outside(svg);
    if !out.is_empty() {
        // kept for a look: the figure that failed
        let keep = std::env::temp_dir().join(format!(
            "plot_fit_{}.svg",
            name.replace(|c: char| !c.is_ascii_alphanumeric(), "_")
        ));
        let _ = std::fs::write(&keep, svg);
    }
    assert!(
        out.is_empty(),
        "{name}: {} elements outside the canvas, e.g. {:#?}",
        out.len(),
        &out[..out.len().min(4)]
    );
}

fn heat(nx: usize, ny: usize, codes_every: usize) -> Figure {
    let xs: Vec<f64> = (0..nx).map(|i| 10.0 + 2.5 * i as f64).collect();
    let ys: Vec<f64> = (0..ny).map(|j| 0.3 + 0.1 * j as f64).collect();
    let n = nx * ny;
    let failed = |k: usize| codes_every > 0 && k.is_multiple_of(codes_every);
    let values: Vec<Option<f64>> = (0..n)
        .map(|k| (!failed(k)).then_some(0.4 + 0.01 * k as f64))
        .collect();
    let codes: Vec<Option<char>> = (0..n)
        .map(|k| failed(k).then_some(['S', 'E', 'L', 'X'][k % 4]))
        .collect();
    let legend = if codes_every > 0 {
        vec![
            "S: small-gain ρ(M) ≥ 1 — Algorithm 1 diverges".into(),
            "E: a tightened set is empty — the tube needs more than the room".into(),
            "L: a computation limit was hit".into(),
            "X: another reason (see the family file)".into(),
        ]
    } else {
        vec![]
    };
    let panel = |title: &str| {
        Panel::Heat(HeatPanel {
            title: title.into(),
            x_label: "v̄, m/s".into(),
            y_label: "μ".into(),
            xs: xs.clone(),
            ys: ys.clone(),
            values: values.clone(),
            codes: codes.clone(),
            legend: legend.clone(),
            digits: 2,
        })
    };
    Figure::sized(
        format!("heat map {nx} × {ny}: a title as long as a family's"),
        vec![
            panel("disturbance margin κ*"),
            panel("lateral tube half-width y_Z, m"),
        ],
        2,
    )
}

#[test]
fn heat_maps_of_every_shape_fit_their_canvas() {
    for nx in [1, 15] {
        for ny in [1, 4, 7] {
            for codes_every in [0, 3] {
                let svg = render_svg(&heat(nx, ny, codes_every)).unwrap();
                assert_fits(&format!("heat {nx} × {ny}, codes {codes_every}"), &svg);
            }
        }
    }
}

/// A heat map's cells keep their height as rows are added: the canvas grows instead.
#[test]
fn heat_map_canvases_grow_with_their_rows() {
    let height = |ny| {
        let svg = render_svg(&heat(4, ny, 0)).unwrap();
        let doc = roxmltree::Document::parse(&svg).unwrap();
        attr(&doc.root_element(), "height")
    };
    let (h1, h4, h7) = (height(1), height(4), height(7));
    assert!(h1 < h4 && h4 < h7, "{h1} {h4} {h7}");
    assert!(
        ((h7 - h4) - (h4 - h1)).abs() < 1.0,
        "each row adds the same height: {h1} {h4} {h7}"
    );
}

fn square(label: &str, r: f64, role: Role, kind: ShapeKind) -> Shape {
    Shape {
        label: label.into(),
        points: vec![(-r, -r), (r, -r), (r, r), (-r, r)],
        kind,
        role,
    }
}

#[test]
fn set_bar_line_and_scatter_figures_fit_their_canvas() {
    let sets = Panel::Sets(SetPanel {
        title: "v_y [m/s] × yaw rate [rad/s]".into(),
        x_label: "v_y, m/s".into(),
        y_label: "yaw rate, rad/s".into(),
        shapes: vec![
            square("envelope Ξ", 2.0, Role::Envelope, ShapeKind::Filled),
            square(
                "tightened Ξ̄ = Ξ ⊖ Z",
                1.5,
                Role::Tightened,
                ShapeKind::Filled,
            ),
            square("tube Z", 0.5, Role::Tube, ShapeKind::Filled),
            square("iterate", 0.7, Role::Iterate, ShapeKind::Outline),
        ],
    });
    let bars = Panel::Bars(BarPanel {
        title: "K·Z against the input bounds".into(),
        y_label: "N".into(),
        value_label: "half-width of K·Z".into(),
        bound_label: "input half-width".into(),
        bars: ["F_yf", "F_xf", "F_xr"]
            .iter()
            .enumerate()
            .map(|(i, n)| Bar {
                name: n.to_string(),
                value: 100.0 * (i + 1) as f64,
                bound: 900.0,
            })
            .collect(),
    });
    let lines = Panel::Lines(LinePanel {
        title: "Algorithm 1: half-widths per iteration".into(),
        x_label: "iteration".into(),
        y_label: "half-width".into(),
        series: (0..6)
            .map(|k| {
                (
                    format!("state {k}"),
                    (0..20)
                        .map(|i| (i as f64, (k + 1) as f64 * (1.0 - 0.8f64.powi(i))))
                        .collect(),
                )
            })
            .collect(),
    });
    let scatter = Panel::Scatter(ScatterPanel {
        title: "tuning: margin against tube width".into(),
        x_label: "κ*".into(),
        y_label: "y_Z, m".into(),
        series: vec![
            ScatterSeries {
                label: "evaluated designs".into(),
                points: (0..200)
                    .map(|i| ((i % 17) as f64 * 0.1, (i % 13) as f64 * 0.05))
                    .collect(),
                marker: Marker::Dot,
                joined: false,
                role: Role::Iterate,
            },
            ScatterSeries {
                label: "Pareto front".into(),
                points: (0..8)
                    .map(|i| (i as f64 * 0.2, 0.6 - i as f64 * 0.05))
                    .collect(),
                marker: Marker::Circle,
                joined: true,
                role: Role::Tube,
            },
            ScatterSeries {
                label: "chosen".into(),
                points: vec![(1.0, 0.4)],
                marker: Marker::Cross,
                joined: false,
                role: Role::Envelope,
            },
        ],
    });
    for (name, panels, columns) in [
        ("sets", vec![sets.clone()], 1),
        ("sets × 3", vec![sets.clone(), sets.clone(), sets], 2),
        ("bars", vec![bars], 1),
        ("lines", vec![lines.clone(), lines], 2),
        ("scatter", vec![scatter], 1),
    ] {
        let svg = render_svg(&Figure::sized(name.to_string(), panels, columns)).unwrap();
        assert_fits(name, &svg);
    }
}

fn shipped_svgs(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            shipped_svgs(&p, out);
        } else if p.extension().is_some_and(|x| x == "svg") {
            out.push(p);
        }
    }
}

#[test]
fn every_shipped_svg_fits_its_canvas() {
    let mut files = Vec::new();
    for d in ["docs", "sets", "examples"] {
        shipped_svgs(&repo(d), &mut files);
    }
    assert!(files.len() >= 5, "the shipped figures are found: {files:?}");
    for f in &files {
        assert_fits(
            &f.display().to_string(),
            &std::fs::read_to_string(f).unwrap(),
        );
    }
}
