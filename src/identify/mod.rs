//! Identifying the disturbance set W from driving logs (the paper's §4.3, SPEC §15).
//!
//! The tube's guarantee rests on w_k ∈ W_d at every step. The paper does not guess W: it compares
//! the one-step prediction of its discretised model with measured states over 47 trials, and
//! bounds the errors by a box (its Fig. 4, with the biases of Remark 4.1). This module does that
//! step, soundly where soundness is possible and honestly where it is not:
//!
//! 1. **Logs** ([`log`]): CSV rows (t, ξ, u), split into trials and gap-free segments, decimated
//!    to Ts where the inputs are held, every bad value refused with its file, line and column.
//! 2. **Residuals** ([`residuals`]): e_k = ξ_{k+1} − f_d(ξ_k, u_k) with the vehicle file's own
//!    f_d, where (ξ_k, u_k) ∈ Ξ × U — the only place the tube claims anything.
//! 3. **Fit** ([`fit`]): W = {T c : |c_i| ≤ w_i}, w_i = max_k |(T⁻¹e_k)_i|, for T = I (box,
//!    `PerStep`), Γ (`Rate`) or a correlation-aligned parallelotope (`Zonotope`); every training
//!    residual lies in W. Optionally the K largest are discarded first.
//! 4. **Confidence** ([`confidence`]): a fit says nothing about the next sample by itself; the
//!    scenario approach does, for independent samples. Residuals of one trial are correlated, so
//!    the headline ε takes whole trials as the unit; a second ε on residuals thinned at their
//!    decorrelation lag is reported beside it, with the stronger assumption it needs.
//! 5. **Hold-out**: a seeded share of the trials is left out of the fit, and the share of its
//!    residuals inside W is the honest figure.
//!
//! The result is the vehicle file with only its disturbance replaced ([`vehicle_text`]), κ* of
//! that file with its tube gain, a report ([`report`]) and the figure ([`figure`]).

pub mod confidence;
mod error;
pub mod figure;
pub mod fit;
mod identification;
pub mod log;
pub mod report;
pub mod residuals;
pub mod stats;
pub mod synthetic;
pub mod vehicle_text;

pub use error::IdentifyError;
pub use fit::{FittedW, Form};
pub use identification::{
    identify, FamilySpec, Identification, IdentifySettings, DIRECTION_SHARE, SUPPORT_CONSTRAINTS,
};
pub use log::{read_logs, LogSettings, Logs};
pub use report::IdentifyReport;
