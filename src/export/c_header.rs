//! The C99 header of a tube set: layout macros, the data as `static const double` arrays
//! (row-major, each number printed so that it reads back bit for bit), and allocation-free
//! `static inline` functions: the ancillary law, the tightened-state test and, when W_d has a
//! basis, the gauge of a disturbance in W_d ([`super::w_gauge`]).
//!
//! Every number is written by [`super::c_text`], so that it reads back bit for bit.

use super::c_text::{array_1d, array_2d, num};
use super::w_gauge::write_w_gauge;
use std::fmt::Write;
use tubesynth_runtime::TubeSet;
use tubesynth_runtime::CLIP_TOLERANCE;

/// `name` as an upper-case C identifier: letters and digits kept, anything else `_`, and a
/// leading `_` when it would start with a digit.
pub fn c_identifier(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    s
}

fn c_string(s: &str) -> String {
    let escaped: String = s
        .chars()
        .flat_map(|c| match c {
            '"' => vec!['\\', '"'],
            '\\' => vec!['\\', '\\'],
            c if c.is_ascii() && !c.is_ascii_control() => vec![c],
            _ => vec!['?'],
        })
        .collect();
    format!("\"{escaped}\"")
}

fn names(out: &mut String, p: &str, what: &str, list: &[String]) {
    let quoted: Vec<String> = list.iter().map(|n| c_string(n)).collect();
    let _ = writeln!(out, "/* {what}, in order: {} */", list.join(", "));
    let _ = writeln!(
        out,
        "static const char *const {p}_{}_NAMES[{}] = {{{}}};",
        what.to_ascii_uppercase(),
        list.len(),
        quoted.join(", ")
    );
}

/// The header for `set`, read from the file `source` whose bytes have SHA-256 `sha256` (hex),
/// with every identifier prefixed by `prefix` (a C identifier).
pub fn c_header(set: &TubeSet, source: &str, sha256: &str, prefix: &str) -> String {
    let f = set.file();
    let p = prefix;
    let m = &f.model;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "/* {p}: the certified tube set of vehicle {}, exported by tubesynth {} from {} (docs/export.md).\n \
         * Generated: do not edit. Every number reads back bit for bit. Units: states (vy_p m/s,\n \
         * vx_p m/s, yaw_rate rad/s, e_psi rad, e_y m, s m), inputs the force ratios beta (-). */",
        f.vehicle.name.replace("*/", "* /"),
        env!("CARGO_PKG_VERSION"),
        source.replace("*/", "* /")
    );
    let _ = writeln!(o, "#ifndef {p}_H\n#define {p}_H\n\n#include <math.h>\n");
    let _ = writeln!(o, "#define {p}_FORMAT_VERSION {}", f.version);
    let _ = writeln!(o, "#define {p}_VEHICLE {}", c_string(&f.vehicle.name));
    let _ = writeln!(o, "#define {p}_SOURCE {}", c_string(source));
    let _ = writeln!(o, "#define {p}_SOURCE_SHA256 {}", c_string(sha256));
    let n_rows = set.state_b().len();
    let n_z = f.tube.h.b.len();
    let _ = writeln!(o, "#define {p}_N_STATES 6\n#define {p}_N_INPUTS 3");
    let _ = writeln!(
        o,
        "#define {p}_N_STATE_ROWS {n_rows}\n#define {p}_N_Z_ROWS {n_z}"
    );
    let _ = writeln!(o, "#define {p}_TS {}\n", num(m.ts));
    names(&mut o, p, "state", &m.state_names);
    names(&mut o, p, "input", &m.input_names);
    let _ = writeln!(o);
    let k: Vec<Vec<f64>> = (0..3)
        .map(|j| (0..6).map(|i| set.k()[(j, i)]).collect())
        .collect();
    array_2d(
        &mut o,
        "K (3 x 6): u = u_bar + K (xi - xi_bar)",
        &format!("{p}_K[3][6]"),
        &k,
    );
    array_2d(
        &mut o,
        "Ad = e^{A Ts} (6 x 6)",
        &format!("{p}_AD[6][6]"),
        &m.ad,
    );
    array_2d(
        &mut o,
        "Bd = Gamma B (6 x 3)",
        &format!("{p}_BD[6][3]"),
        &m.bd,
    );
    array_2d(
        &mut o,
        "Gamma = int_0^Ts e^{A t} dt (6 x 6): xi+ = Ad xi + Bd u + Gamma (g(xi) + G)",
        &format!("{p}_GAMMA[6][6]"),
        &m.gamma,
    );
    let sa: Vec<Vec<f64>> = (0..n_rows)
        .map(|i| (0..6).map(|c| set.state_a()[(i, c)]).collect())
        .collect();
    let rows_named = set.state_names().join(", ");
    array_2d(
        &mut o,
        &format!("the tightened state set: STATE_A xi <= STATE_B, rows {rows_named}"),
        &format!("{p}_STATE_A[{p}_N_STATE_ROWS][6]"),
        &sa,
    );
    array_1d(
        &mut o,
        "right-hand sides of the tightened state rows",
        &format!("{p}_STATE_B[{p}_N_STATE_ROWS]"),
        set.state_b().as_slice(),
    );
    array_1d(
        &mut o,
        "the tightened input box: lower",
        &format!("{p}_INPUT_LO[3]"),
        &set.input_lo(),
    );
    array_1d(
        &mut o,
        "the tightened input box: upper",
        &format!("{p}_INPUT_HI[3]"),
        &set.input_hi(),
    );
    array_1d(
        &mut o,
        "the actuator box U, which the ancillary law clips to: lower",
        &format!("{p}_ACTUATOR_LO[3]"),
        &set.actuator_lo(),
    );
    array_1d(
        &mut o,
        "the actuator box U: upper",
        &format!("{p}_ACTUATOR_HI[3]"),
        &set.actuator_hi(),
    );
    array_1d(
        &mut o,
        "the tightened rate limit per step, |u_k - u_{k-1}| <= RATE",
        &format!("{p}_RATE[3]"),
        &set.rate(),
    );
    let _ = writeln!(
        o,
        "/* the tube's half-widths in s and e_y (m), for the obstacle margins */\n\
         static const double {p}_S_Z = {};\nstatic const double {p}_Y_Z = {};",
        num(set.s_z()),
        num(set.y_z())
    );
    array_2d(
        &mut o,
        "Z's H outer bound: Z_A e <= Z_B contains the tube Z (e = xi - xi_bar)",
        &format!("{p}_Z_A[{p}_N_Z_ROWS][6]"),
        &f.tube.h.a,
    );
    array_1d(
        &mut o,
        "right-hand sides of Z's outer bound",
        &format!("{p}_Z_B[{p}_N_Z_ROWS]"),
        &f.tube.h.b,
    );
    let _ = writeln!(
        o,
        "\n/* u = u_bar + K (xi - xi_bar), clipped to U. Returns a bit mask: bit j is set when input j\n \
         * was clipped by more than {clip:?}. No allocation; nothing beyond <math.h>. */\n\
         static inline int {p}_ancillary(const double u_bar[3], const double xi[6], const double xi_bar[6], double u[3])\n\
         {{\n    int mask = 0;\n    int j, i;\n    for (j = 0; j < 3; ++j) {{\n        double fb = 0.0, raw, v;\n        \
         for (i = 0; i < 6; ++i) {{\n            fb += {p}_K[j][i] * (xi[i] - xi_bar[i]);\n        }}\n        \
         raw = u_bar[j] + fb;\n        v = raw < {p}_ACTUATOR_LO[j] ? {p}_ACTUATOR_LO[j] : raw;\n        \
         v = v > {p}_ACTUATOR_HI[j] ? {p}_ACTUATOR_HI[j] : v;\n        u[j] = v;\n        \
         if (fabs(v - raw) > {clip:?}) {{\n            mask |= 1 << j;\n        }}\n    }}\n    return mask;\n}}\n",
        clip = CLIP_TOLERANCE
    );
    let _ = writeln!(
        o,
        "/* 1 when STATE_A xi <= STATE_B + tol in every row, else 0. */\n\
         static inline int {p}_in_tightened_state(const double xi[6], double tol)\n\
         {{\n    int r, i;\n    for (r = 0; r < {p}_N_STATE_ROWS; ++r) {{\n        double v = 0.0;\n        \
         for (i = 0; i < 6; ++i) {{\n            v += {p}_STATE_A[r][i] * xi[i];\n        }}\n        \
         if (!(v <= {p}_STATE_B[r] + tol)) {{\n            return 0;\n        }}\n    }}\n    return 1;\n}}\n"
    );
    write_w_gauge(&mut o, set, p);
    let _ = writeln!(
        o,
        "/* No {p}_w_residual: w = xi_next - f_d(xi, u) needs f_d's tyre term g(xi), which this\n \
         * header does not carry (it has Ad, Bd and Gamma only); the C ABI's tsr_set_step_model and\n \
         * tsr_monitor_observe compute it. */\n"
    );
    let _ = writeln!(o, "#endif /* {p}_H */");
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_upper_case_c_identifiers() {
        assert_eq!(c_identifier("gao2014_snow80"), "GAO2014_SNOW80");
        assert_eq!(c_identifier("my car-2"), "MY_CAR_2");
        assert_eq!(c_identifier("2car"), "_2CAR");
        assert_eq!(c_identifier("μ"), "_");
        assert_eq!(c_identifier(""), "_");
    }
}
