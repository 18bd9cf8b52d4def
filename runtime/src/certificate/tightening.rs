//! The tightened sets and Z's summaries against the certified Z (SPEC §5, §10).
//!
//! With h_Z the exact support function of the recomputed, certified Z:
//!
//! * **Ξ̄ ⊆ Ξ ⊖ Z**: for every row aᵢᵀξ ≤ bᵢ of Ξ, the stored b̄ᵢ ≤ bᵢ − h_Z(aᵢ). Then ξ̄ ∈ Ξ̄ and
//!   e ∈ Z give aᵢᵀ(ξ̄ + e) ≤ b̄ᵢ + h_Z(aᵢ) ≤ bᵢ.
//! * **Ū ⊆ U ⊖ KZ**: for every row cⱼᵀu ≤ dⱼ of U, the stored d̄ⱼ ≤ dⱼ − h_Z(Kᵀcⱼ), since
//!   h_{KZ}(c) = h_Z(Kᵀc). Then ū ∈ Ū gives ū + Ke ∈ U: the ancillary law never clips.
//! * **s_Z ≥ h_Z(±e_s), y_Z ≥ h_Z(±e_y)**: the obstacle tightening (33) grows each ellipse by
//!   at least Z's box in (s, e_y).
//! * **box radii**: the stored half-widths are Z's, h_Z(eᵢ) (they are a summary; both ways).
//! * **H ⊇ Z**: for every row aᵢᵀe ≤ bᵢ of the outer bound, h_Z(aᵢ) ≤ bᵢ. This is exactly
//!   "Z ⊆ H", by the definition of the support function — no LP.
//!
//! Every bound is compared as `tubesynth verify` always has: the synthesis enlarges each
//! support value by [`CERT_MARGIN`], and a stored number may be looser than the recomputed
//! one by at most [`slack_tolerance`] of it.

use super::tolerance::{slack_tolerance, CERT_MARGIN};
use super::zonotope::ZonotopeProduct;
use super::CertificateError;
use crate::model::STATE_NAMES;
use crate::schema::{HRows, TubeFile};
use nalgebra::DMatrix;

fn row_name(rows: &HRows, i: usize) -> String {
    rows.names
        .get(i)
        .cloned()
        .unwrap_or_else(|| format!("row {i}"))
}

/// Check `tightened`, `tube.s_z`, `tube.y_z`, `tube.box_radius` and `tube.h` of a file
/// whose records have been checked, against the certified `z` and the stored K.
pub fn check_tightened(
    tf: &TubeFile,
    z: &ZonotopeProduct,
    k: &DMatrix<f64>,
) -> Result<(), CertificateError> {
    let h = |a: &[f64]| z.support(a) * (1.0 + CERT_MARGIN);
    let (xi, xi_bar) = (&tf.constraints.state, &tf.tightened.state);
    for i in 0..xi.b.len() {
        let need = xi.b[i] - h(&xi.a[i]);
        if !(xi_bar.b[i] <= need + slack_tolerance(need)) {
            return Err(CertificateError::inequality(
                format!("tightened.state.b[{i}]"),
                format!(
                    "Ξ̄ exceeds Ξ ⊖ Z in {:?} by {:.3e} (stored {}, Ξ ⊖ Z allows {need})",
                    row_name(xi, i),
                    xi_bar.b[i] - need,
                    xi_bar.b[i]
                ),
            ));
        }
    }
    let (u, u_bar) = (&tf.constraints.input, &tf.tightened.input);
    for i in 0..u.b.len() {
        let kt_a: Vec<f64> = (0..k.ncols())
            .map(|c| (0..k.nrows()).map(|r| k[(r, c)] * u.a[i][r]).sum())
            .collect();
        let need = u.b[i] - h(&kt_a);
        if !(u_bar.b[i] <= need + slack_tolerance(need)) {
            return Err(CertificateError::inequality(
                format!("tightened.input.b[{i}]"),
                format!(
                    "Ū exceeds U ⊖ KZ in {:?} by {:.3e} (stored {}, U ⊖ KZ allows {need})",
                    row_name(u, i),
                    u_bar.b[i] - need,
                    u_bar.b[i]
                ),
            ));
        }
    }
    let unit = |i: usize, s: f64| -> Vec<f64> {
        (0..z.dim).map(|j| if j == i { s } else { 0.0 }).collect()
    };
    for (field, stored, axis) in [("tube.s_z", tf.tube.s_z, 5), ("tube.y_z", tf.tube.y_z, 4)] {
        let need = h(&unit(axis, 1.0)).max(h(&unit(axis, -1.0)));
        if !(stored >= need - slack_tolerance(need)) {
            return Err(CertificateError::inequality(
                field,
                format!(
                    "{stored} is below Z's half-width h_Z(±e) = {need} in {}",
                    STATE_NAMES[axis]
                ),
            ));
        }
    }
    let radii = z.radii();
    for i in 0..z.dim {
        let stored = tf.tube.box_radius[i];
        if !((stored - radii[i]).abs() <= slack_tolerance(radii[i])) {
            return Err(CertificateError::inequality(
                format!("tube.box_radius[{i}]"),
                format!(
                    "{stored} is not Z's half-width {} in {}",
                    radii[i], STATE_NAMES[i]
                ),
            ));
        }
    }
    for (i, (a, b)) in tf.tube.h.a.iter().zip(&tf.tube.h.b).enumerate() {
        let hz = z.support(a);
        if !(hz <= *b + slack_tolerance(*b)) {
            return Err(CertificateError::inequality(
                format!("tube.h.b[{i}]"),
                format!("the outer bound cuts into Z (h_Z = {hz:.6e} > offset {b:.6e})"),
            ));
        }
    }
    Ok(())
}
