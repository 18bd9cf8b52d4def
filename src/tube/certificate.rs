//! The certificate of a tube (SPEC §9), checked by the runtime crate's implementation
//! ([`tubesynth_runtime::certificate::check_tube`]) — the same code `TubeSet::load` runs on a
//! set file, so that the synthesis and the controller accept exactly the same tubes.
//!
//! For every block b, with A = A_K,b and the stored (s, α, W̃_b, r̄):
//!
//! 1. W_d,b ⊕ B_b(r̄) ⊆ W̃_b: the required disturbance set is recomputed from the design and
//!    its support in every facet normal of W̃_b stays below the facet's offset;
//! 2. A^s W̃_b ⊆ α W̃_b with α < 1: α_s is recomputed exactly from W̃_b's facets;
//! 3. Z_b = (1−α)⁻¹ ⊕_{i<s} A^i W̃_b: recomputed, and the stored generators must agree;
//! 4. the box hull of Z = Π Z_b lies inside r̄, so every e ∈ Z has its Lipschitz box inside
//!    B(r̄).
//!
//! (1)–(2) make Z_b RPI for the linear system with W̃_b (Raković), (3)–(4) make Z RPI for the
//! nonlinear error system. Every inequality must hold with the relative margin
//! [`super::CERT_MARGIN`]; the smallest relative slack found is reported.

use super::certified::Tube;
use super::TubeError;
use crate::vehicle::TubeDesign;
use tubesynth_runtime::certificate::{check_tube, BlockClosing};
pub use tubesynth_runtime::certificate::{Certificate, GENERATOR_AGREEMENT};

/// Check `tube` against `design`; an error names the first failing inequality.
pub fn check(design: &TubeDesign, tube: &Tube) -> Result<Certificate, TubeError> {
    let blocks: Vec<BlockClosing> = tube
        .blocks
        .iter()
        .map(|b| BlockClosing {
            name: b.name,
            states: &b.states,
            center: b.z.center(),
            generators: b.z.generators(),
            s: b.s,
            alpha: b.alpha,
            w_tilde: &b.w_tilde,
        })
        .collect();
    check_tube(&design.dynamics(tube.mode), &tube.r_bar, &blocks)
        .map(|c| c.certificate)
        .map_err(|e| TubeError::Certificate(e.to_string()))
}
