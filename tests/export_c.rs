//! `tubesynth export --to c`: the header compiles as strict C99 and as C++17, its ancillary law
//! and tightened-state test agree with the runtime crate on random points (to 1e-12, with the
//! same clip masks), and a tampered set file is refused. The system compiler is required: this
//! test fails, it does not skip, when `cc` or `c++` is missing (`.ci/run` installs them).

mod common;

use common::{temp_dir, tubesynth_in};
use std::path::{Path, PathBuf};
use std::process::Command;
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
}
