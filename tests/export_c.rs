//! `tubesynth export --to c`: the header compiles as strict C99 and as C++17, its ancillary law
//! and tightened-state test agree with the runtime crate on random points (to 1e-12, with the
//! same clip masks), its gauge of a disturbance in W_d agrees with the run-time monitor's (to
//! 1e-12, with the same driving state) for a Rate, a box and a parallelotope W_d and is left
//! out for a W_d without a basis, and a tampered set file is refused. The system compiler is required: this
//! test fails, it does not skip, when `cc` or `c++` is missing (`.ci/run` installs them).

mod common;

use common::{set_with, temp_dir, tubesynth_in, zonotope_w, SMALL_BOX};
use std::path::{Path, PathBuf};
use std::process::Command;
use tubesynth::vehicle::Disturbance;
use tubesynth_runtime::monitor::DisturbanceGauge;
use tubesynth_runtime::TubeSet;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn compile_and_run(dir: &Path, compiler: &str, flags: &[&str], src: &Path) -> String {
    let exe = dir.join(format!("check_{compiler}"));
    let status = Command::new(compiler)
        .args(flags)
        .arg("-o")
        .arg(&exe)
        .arg(src)
        .arg("-lm")
        .status()
        .unwrap_or_else(|e| panic!("the system compiler `{compiler}` is needed: {e}"));
    assert!(status.success(), "{compiler} {flags:?} failed");
    let out = Command::new(&exe).output().unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

fn f(x: f64) -> String {
    format!("{x:?}")
}

#[test]
fn the_exported_header_agrees_with_the_runtime_in_c_and_cpp() {
    let dir = temp_dir("export-c");
    let set_path = repo("sets/gao2014.tube.ron");
    let (code, out, err) = tubesynth_in(
        &dir,
        &[
            "export",
            set_path.to_str().unwrap(),
            "--to",
            "c",
            "-o",
            "gao.h",
        ],
    );
    assert_eq!(code, Some(0), "{out}\n{err}");
    assert!(out.contains("GAO2014_*"), "{out}");
    let header = std::fs::read_to_string(dir.join("gao.h")).unwrap();
    assert!(header.contains("#define GAO2014_SOURCE_SHA256 \""));
    let set = TubeSet::load(&set_path).unwrap();
    // random points around the envelope, some far enough out to clip and to leave Ξ̄
    let mut state = 99u64;
    let mut rnd = |lo: f64, hi: f64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let env = &set.file().vehicle.envelope;
    let bounds = [
        env.vy_p,
        env.vx_p,
        env.yaw_rate,
        env.e_psi,
        env.e_y,
        (-5.0, 5.0),
    ];
    let n = 300;
    let points: Vec<([f64; 3], [f64; 6], [f64; 6])> = (0..n)
        .map(|_| {
            let widen = |(lo, hi): (f64, f64), r: &mut dyn FnMut(f64, f64) -> f64| {
                let m = 0.2 * (hi - lo);
                r(lo - m, hi + m)
            };
            let ub =
                std::array::from_fn(|j| widen((set.input_lo()[j], set.input_hi()[j]), &mut rnd));
            let xi: [f64; 6] = std::array::from_fn(|i| widen(bounds[i], &mut rnd));
            // ξ̄ within 1.5 tube radii of ξ: the feedback then clips some points, not all
            let r = &set.file().tube.box_radius;
            let xb = std::array::from_fn(|i| xi[i] - rnd(-1.5 * r[i], 1.5 * r[i]));
            (ub, xi, xb)
        })
        .collect();
    let rows = |v: &dyn Fn(usize) -> String| (0..n).map(v).collect::<Vec<_>>().join(",\n");
    let src = format!(
        "#include <stdio.h>\n#include \"gao.h\"\n\
         static const double UB[{n}][3] = {{{}}};\n\
         static const double XI[{n}][6] = {{{}}};\n\
         static const double XB[{n}][6] = {{{}}};\n\
         int main(void) {{\n    int k;\n    for (k = 0; k < {n}; ++k) {{\n        double u[3];\n        \
         int m = GAO2014_ancillary(UB[k], XI[k], XB[k], u);\n        \
         printf(\"%d %.17g %.17g %.17g %d %d\\n\", m, u[0], u[1], u[2], \
         GAO2014_in_tightened_state(XI[k], 0.0), GAO2014_in_tightened_state(XB[k], 1e-3));\n    }}\n    \
         return 0;\n}}\n",
        rows(&|k| format!("{{{}}}", points[k].0.map(f).join(", "))),
        rows(&|k| format!("{{{}}}", points[k].1.map(f).join(", "))),
        rows(&|k| format!("{{{}}}", points[k].2.map(f).join(", "))),
    );
    let c_src = dir.join("check.c");
    std::fs::write(&c_src, &src).unwrap();
    let strict_c = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"];
    let strict_cpp = [
        "-std=c++17",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-pedantic",
        "-x",
        "c++",
    ];
    let c_out = compile_and_run(&dir, "cc", &strict_c, &c_src);
    let cpp_out = compile_and_run(&dir, "c++", &strict_cpp, &c_src);
    assert_eq!(c_out, cpp_out, "C and C++ disagree");
    let inside = |x: &[f64; 6], tol: f64| {
        (0..set.state_b().len()).all(|r| {
            let v: f64 = (0..6).map(|i| set.state_a()[(r, i)] * x[i]).sum();
            v <= set.state_b()[r] + tol
        })
    };
    let (mut clipped, mut outside) = (0, 0);
    for (k, line) in c_out.lines().enumerate() {
        let v: Vec<&str> = line.split_whitespace().collect();
        let (ub, xi, xb) = &points[k];
        let a = set.ancillary(ub, xi, xb);
        let mask: i32 = (0..3).map(|j| i32::from(a.clipped[j]) << j).sum();
        assert_eq!(v[0].parse::<i32>().unwrap(), mask, "point {k}: clip mask");
        for j in 0..3 {
            let c: f64 = v[1 + j].parse().unwrap();
            assert!(
                (c - a.u[j]).abs() <= 1e-12,
                "point {k}, u[{j}]: {c} against {}",
                a.u[j]
            );
        }
        assert_eq!(v[4] == "1", inside(xi, 0.0), "point {k}: ξ ∈ Ξ̄");
        assert_eq!(v[5] == "1", inside(xb, 1e-3), "point {k}: ξ̄ ∈ Ξ̄ (tol 1e-3)");
        clipped += usize::from(mask != 0);
        outside += usize::from(v[4] == "0");
    }
    assert_eq!(c_out.lines().count(), n);
    // the draws reach both sides of every test
    assert!(clipped > 10 && clipped < n - 10, "{clipped} clipped");
    assert!(outside > 10 && outside < n - 10, "{outside} outside");
}

#[test]
fn a_tampered_set_is_not_exported() {
    let dir = temp_dir("export-tampered");
    let text = std::fs::read_to_string(repo("sets/gao2014.tube.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let y = v["tube"]["y_z"].as_f64().unwrap();
    v["tube"]["y_z"] = serde_json::json!(y * 0.5);
    std::fs::write(dir.join("bad.tube.json"), v.to_string()).unwrap();
    let (code, out, err) = tubesynth_in(
        &dir,
        &["export", "bad.tube.json", "--to", "c", "-o", "bad.h"],
    );
    assert_eq!(code, Some(1), "{out}\n{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("does not verify"), "{err}");
    assert!(!dir.join("bad.h").exists());
    let (code, _, err) = tubesynth_in(
        &dir,
        &[
            "export",
            repo("sets/gao2014.tube.ron").to_str().unwrap(),
            "--to",
            "c",
            "--prefix",
            "my car",
            "-o",
            "x.h",
        ],
    );
    assert_ne!(code, Some(0));
    assert!(err.contains("not an upper-case C identifier"), "{err}");
}

#[test]
fn the_header_only_example_builds_as_c99_and_cpp17_and_reports_its_cases() {
    let dir = temp_dir("export-header-only");
    let set_path = repo("sets/gao2014.tube.ron");
    let (code, out, err) = tubesynth_in(
        &dir,
        &[
            "export",
            set_path.to_str().unwrap(),
            "--to",
            "c",
            "--prefix",
            "TUBE",
            "-o",
            "tube_set.h",
        ],
    );
    assert_eq!(code, Some(0), "{out}\n{err}");
    let include = format!("-I{}", dir.display());
    let src = repo("examples/c/header_only.c");
    let strict = ["-Wall", "-Wextra", "-Werror", "-pedantic", include.as_str()];
    let c_flags: Vec<&str> = ["-std=c99"].iter().chain(&strict).copied().collect();
    let cpp_flags: Vec<&str> = ["-x", "c++", "-std=c++17"]
        .iter()
        .chain(&strict)
        .copied()
        .collect();
    let c_out = compile_and_run(&dir, "cc", &c_flags, &src);
    let cpp_out = compile_and_run(&dir, "c++", &cpp_flags, &src);
    assert_eq!(c_out, cpp_out);
    let line = |start: &str| {
        c_out
            .lines()
            .find(|l| l.starts_with(start))
            .unwrap_or_else(|| panic!("no {start:?} line in\n{c_out}"))
            .to_string()
    };
    assert!(
        line("gao2014 tube").contains("12 tightened state rows"),
        "{c_out}"
    );
    let small = line("small error");
    assert!(
        small.contains("clipped 0, xi_bar in tightened set 1, e in Z's outer bound 1"),
        "{small}"
    );
    let large = line("large lateral error");
    assert!(
        large.contains("clipped 2,") && large.ends_with("outer bound 0"),
        "{large}"
    );
    let out_of_set = line("nominal outside the set");
    assert!(out_of_set.contains("tightened set 0"), "{out_of_set}");
    assert!(
        line("linear error loop").ends_with("throughout 1"),
        "{c_out}"
    );
    // the gauge of the example's w, which leaves W_d in yaw_rate
    let set = TubeSet::load(&set_path).unwrap();
    let r = DisturbanceGauge::new(&set)
        .unwrap()
        .gauge(&[0.002, 0.001, 0.0105, 0.0001, 0.001, 0.0005]);
    assert_eq!(
        line("disturbance gauge"),
        format!(
            "disturbance gauge {:.3}, driven by yaw_rate: outside W_d, the guarantee does not cover the next step",
            r.value
        )
    );
    assert_eq!(r.state, 2);
}

/// `set`'s header with prefix `prefix`, written into `dir` as `{name}.h`.
fn write_header(dir: &Path, set: &TubeSet, name: &str, prefix: &str) -> PathBuf {
    let path = dir.join(format!("{name}.h"));
    let header = tubesynth::export::c_header(set, name, &"0".repeat(64), prefix);
    std::fs::write(&path, header).unwrap();
    path
}

/// `n` disturbances w = G c with c uniform in [−1.4, 1.4]^m: about a sixth inside W_d.
fn draws(set: &TubeSet, n: usize, seed: u64) -> Vec<[f64; 6]> {
    let g = &set.file().disturbance.generators;
    let m = g[0].len();
    let mut state = seed;
    let mut rnd = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let c: Vec<f64> = (0..m).map(|_| 2.8 * rnd() - 1.4).collect();
            std::array::from_fn(|i| (0..m).map(|j| g[i][j] * c[j]).sum())
        })
        .collect()
}

/// The header's gauge and driving state of each of `ws`, from a C99 program (and, with
/// `cpp`, the same from C++17, which must agree).
fn c_gauges(
    dir: &Path,
    header: &Path,
    prefix: &str,
    ws: &[[f64; 6]],
    cpp: bool,
) -> Vec<(f64, usize)> {
    let rows: Vec<String> = ws
        .iter()
        .map(|w| format!("{{{}}}", w.map(f).join(", ")))
        .collect();
    let src = format!(
        "#include <stdio.h>\n#include \"{}\"\n\
         static const double W[{n}][6] = {{{}}};\n\
         int main(void) {{\n    int k;\n    for (k = 0; k < {n}; ++k) {{\n        int s = -1;\n        \
         double g = {prefix}_w_gauge(W[k], &s);\n        printf(\"%.17g %d\\n\", g, s);\n    }}\n    \
         return 0;\n}}\n",
        header.display(),
        rows.join(",\n"),
        n = ws.len(),
    );
    let c_src = dir.join(format!("gauge_{prefix}.c"));
    std::fs::write(&c_src, &src).unwrap();
    let strict_c = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"];
    let out = compile_and_run(dir, "cc", &strict_c, &c_src);
    if cpp {
        let strict_cpp = [
            "-std=c++17",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-x",
            "c++",
        ];
        assert_eq!(out, compile_and_run(dir, "c++", &strict_cpp, &c_src));
    }
    out.lines()
        .map(|l| {
            let (g, s) = l.split_once(' ').unwrap();
            (g.parse().unwrap(), s.parse().unwrap())
        })
        .collect()
}

#[test]
fn the_exported_gauge_is_the_monitors_for_a_rate_a_box_and_a_parallelotope() {
    let dir = temp_dir("export-gauge");
    // the shipped Rate set, through the CLI
    let set_path = repo("sets/gao2014.tube.ron");
    let (code, out, err) = tubesynth_in(
        &dir,
        &[
            "export",
            set_path.to_str().unwrap(),
            "--to",
            "c",
            "-o",
            "rate.h",
        ],
    );
    assert_eq!(code, Some(0), "{out}\n{err}");
    let rate = TubeSet::load(&set_path).unwrap();
    let boxed = set_with(Disturbance::PerStep(SMALL_BOX.to_vec()));
    // a lateral parallelotope with correlated vy_p and yaw_rate, within the gain's blocks
    let parallelotope = set_with(zonotope_w(false));
    assert_eq!(parallelotope.file().disturbance.generators[0].len(), 6);
    let cases = [
        (&rate, dir.join("rate.h"), "GAO2014", "Rate"),
        (
            &boxed,
            write_header(&dir, &boxed, "box", "BOX"),
            "BOX",
            "PerStep",
        ),
        (
            &parallelotope,
            write_header(&dir, &parallelotope, "par", "PAR"),
            "PAR",
            "Zonotope",
        ),
    ];
    for (k, (set, header, prefix, reading)) in cases.into_iter().enumerate() {
        assert_eq!(set.file().disturbance.reading, reading);
        let text = std::fs::read_to_string(&header).unwrap();
        assert!(
            text.contains(&format!("#define {prefix}_HAS_W_GAUGE 1")),
            "{reading}"
        );
        assert!(
            text.contains(&format!("No {prefix}_w_residual")),
            "{reading}"
        );
        let mut ws = draws(set, 300, 7 + k as u64);
        ws.push([0.0; 6]);
        let mut gauge = DisturbanceGauge::new(set).unwrap();
        assert!(gauge.is_basis(), "{reading}");
        let c = c_gauges(&dir, &header, prefix, &ws, k == 0);
        assert_eq!(c.len(), ws.len());
        let mut inside = 0;
        let mut states = [0usize; 6];
        for (i, (w, &(c_value, c_state))) in ws.iter().zip(&c).enumerate() {
            let r = gauge.gauge(w);
            assert!(
                (c_value - r.value).abs() <= 1e-12 * r.value.max(1e-300),
                "{reading} w {i}: C {c_value:e}, Rust {:e}",
                r.value
            );
            assert_eq!(
                c_state, r.state,
                "{reading} w {i}: the state driving the gauge"
            );
            inside += usize::from(r.value <= 1.0);
            states[r.state] += 1;
        }
        // the draws reach both sides of W_d and every state drives some
        assert!(inside > 10 && inside < 200, "{reading}: {inside} inside");
        assert!(states.iter().all(|&n| n > 0), "{reading}: {states:?}");
        assert_eq!(c[300], (0.0, 0), "{reading}: w = 0");
    }
}

#[test]
fn a_w_without_a_basis_gets_no_gauge_function_and_says_why() {
    // a generator coupling the blocks is split: seven generators, no basis
    let set = set_with(zonotope_w(true));
    assert!(!DisturbanceGauge::new(&set).unwrap().is_basis());
    let dir = temp_dir("export-no-gauge");
    let header = write_header(&dir, &set, "zono", "ZONO");
    let text = std::fs::read_to_string(&header).unwrap();
    assert!(text.contains("#define ZONO_HAS_W_GAUGE 0"), "{text}");
    assert!(
        text.contains("No ZONO_w_gauge: W_d is a zonotope of 7 generators"),
        "{text}"
    );
    assert!(!text.contains("ZONO_w_gauge(const"));
    // the header still compiles, and a program can test for the gauge
    let src = dir.join("no_gauge.c");
    std::fs::write(
        &src,
        format!(
            "#include <stdio.h>\n#include \"{}\"\nint main(void) {{\n#if ZONO_HAS_W_GAUGE\n    \
             printf(\"gauge\\n\");\n#else\n    printf(\"no gauge\\n\");\n#endif\n    return 0;\n}}\n",
            header.display()
        ),
    )
    .unwrap();
    let strict_c = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"];
    assert_eq!(compile_and_run(&dir, "cc", &strict_c, &src), "no gauge\n");
}
