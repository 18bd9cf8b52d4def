//! The set-file certificate, re-checked from a file's content alone (SPEC §9, §10, §14).
//!
//! A set file is the contract between synthesis and control. This module is the one
//! implementation of its check: [`crate::TubeSet::load`] runs it before a controller may use a
//! file, and the synthesis crate's `synth` (before writing) and `verify` call it too.
//!
//! # What is proved
//!
//! For the error e = ξ − ξ̄ of the ancillary law u = ū + K e, the file claims that Z is robust
//! positively invariant for the *nonlinear* error system,
//!
//! ```text
//! A_K Z ⊕ W_d ⊕ B(Z) ⊆ Z,
//! ```
//!
//! and that its tightened sets keep the true state and input inside the specification:
//! ξ̄ ∈ Ξ̄, e ∈ Z ⇒ ξ ∈ Ξ, and ū ∈ Ū, e ∈ Z ⇒ ū + K e ∈ U. The check re-derives both:
//!
//! 1. **Records** ([`record`]): the model, W_d, the envelope Ξ, the inputs U, ΔU, the gain
//!    structure and the blocks are recomputed from the embedded vehicle record and the stored
//!    copies must agree; J̄, |Γ|J̄ and L_d must be no smaller than the sound bounds recomputed over
//!    the envelope ([`crate::model::nonlinearity_bounds`]). This yields A_K = Ad + Bd K (stored K),
//!    Γ, W_d and the bound B.
//! 2. **Closing** ([`closing`]): per block, W_d ⊕ B(r̄) ⊆ W̃, A_K^s W̃ ⊆ α W̃ with α < 1, Z equal
//!    to (1 − α)⁻¹ ⊕_{i<s} A_K^i W̃, and Z's box inside r̄ — the Raković conditions, which make Z
//!    invariant.
//! 3. **Tightening** ([`tightening`]): Ξ̄ ⊆ Ξ ⊖ Z, Ū ⊆ U ⊖ KZ, s_Z ≥ h_Z(±e_s),
//!    y_Z ≥ h_Z(±e_y), the box radii, and the H outer bound containing Z.
//!
//! Everything is exact support functions of zonotopes, ‖Gᵀd‖₁ ([`zonotope`]), facets of W̃ by
//! enumeration, and matrix powers; no LP, no polytope library. Every inequality holds with the
//! relative margins of [`tolerance`].
//!
//! # What is not checked here
//!
//! That K is the LQR gain of the stored weights: the certificate holds for whatever K the file
//! stores, which is the K the controller applies. Recomputing it needs a Riccati solver, and
//! `tubesynth verify` adds that comparison. The synthesis record (`synthesis.*`: Algorithm 1's
//! iterates, r*, the small-gain margin, κ*) and `certificate.min_slack` are reports, not
//! claims a controller relies on.
//!
//! # Example
//!
//! ```
//! use tubesynth_runtime::{certificate::check_file, SchemaFile, TubeFile};
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.json");
//! let mut file = TubeFile::load(&path).unwrap();
//! assert!(check_file(&file).is_ok());
//! file.tube.y_z = 0.0;
//! let e = check_file(&file).unwrap_err();
//! assert_eq!(e.field(), "tube.y_z");
//! ```

// Every inequality is written `!(lhs <= rhs)` on purpose: a NaN anywhere then fails the check
// instead of passing it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod closing;
pub mod constraints;
pub mod dynamics;
mod error;
pub mod record;
pub mod tightening;
pub mod tolerance;
pub mod weights;
pub mod zonotope;

pub use closing::{check_tube, BlockClosing, Certificate, CheckedTube};
pub use constraints::{constraint_rows, input_rates, input_rows};
pub use dynamics::{BoundMode, ErrorDynamics};
pub use error::CertificateError;
pub use record::error_dynamics;
pub use tightening::check_tightened;
pub use tolerance::{
    slack_tolerance, BOUND_AGREEMENT, CERT_MARGIN, FLAT_REL, GENERATOR_AGREEMENT, MATRIX_AGREEMENT,
    MAX_FACET_SUBSETS,
};
pub use weights::{gain_weights, structure_blocks};
pub use zonotope::{FacetError, Facets, ZonotopeProduct};

use crate::schema::{SchemaError, SchemaFile, TubeFile};
use nalgebra::{DMatrix, DVector};
use record::matrix;

/// What the check of a whole file found.
#[derive(Debug, Clone, PartialEq)]
pub struct FileCertificate {
    /// The slacks of the closing.
    pub certificate: Certificate,
    /// Largest relative difference between the stored and the recomputed matrices (model,
    /// W_d, the LQR weights).
    pub matrix_difference: f64,
}

/// Check a set file from its content alone: the schema, every record against the vehicle
/// record, the certificate, and the tightened sets. The error names the first failing field
/// and inequality, in one line.
pub fn check_file(tf: &TubeFile) -> Result<FileCertificate, CertificateError> {
    tf.validate().map_err(|e| match e {
        SchemaError::Invalid { field, problem } => CertificateError::record(field, problem),
        other => CertificateError::record("(file)", other.to_string()),
    })?;
    let (dynamics, matrix_difference) = error_dynamics(tf)?;
    let blocks: Vec<(DVector<f64>, DMatrix<f64>, DMatrix<f64>)> = tf
        .tube
        .blocks
        .iter()
        .map(|b| {
            (
                DVector::from_column_slice(&b.center),
                matrix(&b.generators),
                matrix(&b.w_tilde),
            )
        })
        .collect();
    let views: Vec<BlockClosing> = tf
        .tube
        .blocks
        .iter()
        .zip(&blocks)
        .map(|(b, (center, generators, w_tilde))| BlockClosing {
            name: &b.name,
            states: &b.states,
            center,
            generators,
            s: b.s,
            alpha: b.alpha,
            w_tilde,
        })
        .collect();
    let r_bar = DVector::from_column_slice(&tf.tube.r_bar);
    let checked = check_tube(&dynamics, &r_bar, &views)?;
    check_tightened(tf, &checked.z, &matrix(&tf.gain.k))?;
    Ok(FileCertificate {
        certificate: checked.certificate,
        matrix_difference,
    })
}
