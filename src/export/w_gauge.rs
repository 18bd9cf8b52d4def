//! The gauge of a disturbance in W_d for the C header: the smallest λ ≥ 0 with w ∈ λ W_d, and
//! the state driving it, as the run-time monitor computes them (SPEC §15).
//!
//! When W_d has a basis, W_d = T diag(s) [−1, 1]⁶ with T invertible, and the gauge is
//! max_j |(T⁻¹w)_j| / s_j: six dot products, exact and allocation-free. The three cases are the
//! runtime's (`tubesynth_runtime::monitor::DisturbanceGauge`), decided here in the same way:
//!
//! * `PerStep` (a box): T = I, s = w_max;
//! * `Rate`: T = Γ, s = w_max;
//! * `Zonotope` with six generators whose smallest singular value is above
//!   [`BASIS_CONDITION`] times the largest: T = G, s = 1.
//!
//! T⁻¹ is nalgebra's inverse of the same matrix, so the header's numbers are the runtime's bit
//! for bit. Coefficient j is attributed to a state: its own for a box or a rate, otherwise the
//! state in which generator j spans the largest share of W_d's box hull. Any other W_d (more
//! generators, or nearly dependent ones) has only the LP gauge, which a header does not carry:
//! no function is written, and a comment says why.

use super::c_text::{array_1d, array_2d, num};
use nalgebra::SMatrix;
use std::fmt::Write;
use tubesynth_runtime::monitor::{BASIS_CONDITION, GAUGE_TOL};
use tubesynth_runtime::schema::Reading;
use tubesynth_runtime::TubeSet;

type M6 = SMatrix<f64, 6, 6>;

/// W_d = T diag(scales) [−1, 1]⁶, with T⁻¹ and the state of each coefficient.
#[derive(Debug, Clone, PartialEq)]
pub struct GaugeBasis {
    /// T⁻¹, row-major.
    pub t_inv: [[f64; 6]; 6],
    /// s.
    pub scales: [f64; 6],
    /// The state coefficient j is attributed to.
    pub state_of: [usize; 6],
    /// What T and s are, for the header's comment.
    pub what: &'static str,
}

/// The state in which each of the generators `g` (6 × m, rows) spans the largest share of the
/// box hull (the first such state on a tie), as the runtime attributes it.
fn dominant_states(g: &[Vec<f64>], m: usize) -> Vec<usize> {
    let radius: Vec<f64> = (0..6)
        .map(|i| (0..m).fold(0.0, |r, j| r + g[i][j].abs()))
        .collect();
    let share = |i: usize, j: usize| {
        if radius[i] > 0.0 {
            g[i][j].abs() / radius[i]
        } else {
            0.0
        }
    };
    (0..m)
        .map(|j| {
            (0..6).fold(0, |best, i| {
                if share(i, j) > share(best, j) {
                    i
                } else {
                    best
                }
            })
        })
        .collect()
}

/// The basis of `set`'s W_d, or why it has none (one line).
pub fn gauge_basis(set: &TubeSet) -> Result<GaugeBasis, String> {
    let d = &set.file().disturbance;
    let reading = Reading::from_name(&d.reading)
        .ok_or_else(|| format!("disturbance.reading {:?} is not known", d.reading))?;
    let m = d.generators.first().map_or(0, Vec::len);
    let w_max: [f64; 6] = std::array::from_fn(|i| d.w_max[i]);
    let own: [usize; 6] = std::array::from_fn(|i| i);
    let (t, scales, state_of, what) = match reading {
        Reading::PerStep => (
            M6::identity(),
            w_max,
            own,
            "T = I and W_SCALE = w_max (W_d a box, read as PerStep),",
        ),
        Reading::Rate => (
            set.model().gamma,
            w_max,
            own,
            "T = Gamma and W_SCALE = w_max (W_d read as Rate: w = Gamma d, |d_j| <= w_max_j),",
        ),
        Reading::Zonotope if m == 6 => {
            let t = M6::from_fn(|i, j| d.generators[i][j]);
            let sv = t.singular_values();
            if sv.min() <= BASIS_CONDITION * sv.max() {
                return Err(format!(
                    "W_d's six generators are nearly dependent (condition below {BASIS_CONDITION:e})"
                ));
            }
            let states = dominant_states(&d.generators, m);
            let state_of = std::array::from_fn(|j| states[j]);
            (
                t,
                [1.0; 6],
                state_of,
                "T = G and W_SCALE = 1 (W_d a parallelotope of six generators G),",
            )
        }
        Reading::Zonotope => {
            return Err(format!(
                "W_d is a zonotope of {m} generators, not a parallelotope"
            ))
        }
    };
    let inv = t
        .try_inverse()
        .ok_or("the disturbance basis T is singular")?;
    Ok(GaugeBasis {
        t_inv: std::array::from_fn(|i| std::array::from_fn(|j| inv[(i, j)])),
        scales,
        state_of,
        what,
    })
}

/// The gauge's data and `PREFIX_w_gauge` into `o` when W_d has a basis; otherwise a comment
/// saying why there is none. `PREFIX_HAS_W_GAUGE` is 1 or 0 either way.
pub fn write_w_gauge(o: &mut String, set: &TubeSet, p: &str) {
    let basis = match gauge_basis(set) {
        Ok(b) => b,
        Err(why) => {
            let _ = writeln!(
                o,
                "/* No {p}_w_gauge: {why}. Its gauge is a linear program\n \
                 * (min ||c||_inf subject to G c = w), which this header does not carry; the C ABI's\n \
                 * tsr_monitor computes it (docs/export.md). */\n#define {p}_HAS_W_GAUGE 0\n"
            );
            return;
        }
    };
    let _ = writeln!(
        o,
        "/* The gauge of a disturbance w in W_d: the smallest lambda >= 0 with w in lambda W_d, as the\n \
         * runtime's monitor computes it. W_d = T diag(W_SCALE) [-1, 1]^6 with\n \
         * {}\n \
         * so the gauge is max_j |(T^-1 w)_j| / W_SCALE[j]. w is in W_d when it is at most\n \
         * 1 + W_GAUGE_TOL (the certificate's margin). Coefficient j is attributed to the state\n \
         * W_STATE_OF[j]. */",
        basis.what
    );
    let _ = writeln!(o, "#define {p}_HAS_W_GAUGE 1");
    let _ = writeln!(o, "#define {p}_W_GAUGE_TOL {}", num(GAUGE_TOL));
    let rows: Vec<Vec<f64>> = basis.t_inv.iter().map(|r| r.to_vec()).collect();
    array_2d(o, "T^-1 (6 x 6)", &format!("{p}_W_T_INV[6][6]"), &rows);
    array_1d(
        o,
        "the scales s_j",
        &format!("{p}_W_SCALE[6]"),
        &basis.scales,
    );
    let states: Vec<String> = basis.state_of.iter().map(usize::to_string).collect();
    let _ = writeln!(
        o,
        "/* the state each coefficient is attributed to (0 vy_p ... 5 s) */\n\
         static const int {p}_W_STATE_OF[6] = {{{}}};",
        states.join(", ")
    );
    let _ = writeln!(
        o,
        "\n/* The gauge of w in W_d; *state (state may be NULL) is the state driving it, the\n \
         * attributed state of the largest |c_j| / W_SCALE[j] (0 when w = 0). No allocation. */\n\
         static inline double {p}_w_gauge(const double w[6], int *state)\n\
         {{\n    double value = 0.0;\n    int driving = 0;\n    int j, i;\n    \
         for (j = 0; j < 6; ++j) {{\n        double c = 0.0, r;\n        \
         for (i = 0; i < 6; ++i) {{\n            c += {p}_W_T_INV[j][i] * w[i];\n        }}\n        \
         r = c == 0.0 ? 0.0 : fabs(c) / {p}_W_SCALE[j];\n        \
         if (r > value) {{\n            value = r;\n            driving = {p}_W_STATE_OF[j];\n        }}\n    }}\n    \
         if (state) {{\n        *state = driving;\n    }}\n    return value;\n}}\n"
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_generator_goes_to_the_state_of_its_largest_share() {
        // generator 0 is 3/4 of vy_p's hull but 1/1 of e_psi's
        let mut g = vec![vec![0.0; 2]; 6];
        g[0] = vec![3.0, 1.0];
        g[3] = vec![1.0, 0.0];
        g[5] = vec![0.0, 2.0];
        assert_eq!(dominant_states(&g, 2), vec![3, 5]);
        // a tie keeps the first state
        let g = vec![vec![1.0]; 6];
        assert_eq!(dominant_states(&g, 1), vec![0]);
    }
}
