//! What the monitor says: the guarantee holds, or it is void since a step, for one reason.

use crate::model::{INPUT_NAMES, STATE_NAMES};

/// Why the guarantee does not cover the coming steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VoidReason {
    /// No re-anchoring (ξ̄ := ξ) has been observed yet: nothing is claimed.
    NotAnchored,
    /// The plan in effect used its slack ε > 0: the nominal left Ξ̄.
    Slack,
    /// ξ̄_k ∉ Ξ̄ or ū_k ∉ Ū without slack (a plan started outside Ξ̄, or a QP inaccuracy beyond
    /// the tolerance); `row` indexes Ξ̄'s rows, then Ū's (upper, lower per input).
    NominalOutsideTightened {
        /// The violated row: Ξ̄'s rows first, then Ū's.
        row: usize,
    },
    /// The measured ξ_k left the envelope Ξ, where the Lipschitz bounds were taken; `row`
    /// indexes Ξ's rows (the set file's `constraints.state`).
    OutsideEnvelope {
        /// The violated row of Ξ.
        row: usize,
    },
    /// The applied u_k differs from ū_k + K e_k in this input (it was clipped, or another law
    /// acted).
    InputClipped {
        /// The input.
        input: usize,
    },
    /// w_k = ξ_{k+1} − f_d(ξ_k, u_k) left W_d: `gauge` > 1, driven by `state`.
    DisturbanceOutside {
        /// The state driving the gauge.
        state: usize,
        /// The gauge of w_k in W_d.
        gauge: f64,
    },
    /// The nominal state was not propagated by f_d: ξ̄_{k+1} ≠ f_d(ξ̄_k, ū_k) without a
    /// re-anchoring.
    NominalOffModel,
    /// A family member's guarantee ended and no member applies (the scheduler's rule).
    NoMember,
    /// e_k ∉ Z although every condition held since the last re-anchoring: a soundness failure
    /// of the tool, never of the plant.
    ErrorOutsideZ,
}

impl VoidReason {
    /// A stable short name (counts, CSV, the C ABI).
    pub fn name(&self) -> &'static str {
        match self {
            Self::NotAnchored => "not_anchored",
            Self::Slack => "slack",
            Self::NominalOutsideTightened { .. } => "nominal_outside_tightened",
            Self::OutsideEnvelope { .. } => "outside_envelope",
            Self::InputClipped { .. } => "input_clipped",
            Self::DisturbanceOutside { .. } => "disturbance_outside",
            Self::NominalOffModel => "nominal_off_model",
            Self::NoMember => "no_member",
            Self::ErrorOutsideZ => "error_outside_z",
        }
    }

    /// Its index in [`REASONS`].
    pub fn index(&self) -> usize {
        REASONS
            .iter()
            .position(|r| *r == self.name())
            .expect("every reason is listed")
    }

    /// One line for a person, with the rows of Ξ (`envelope_rows`) and of Ξ̄ then Ū
    /// (`tightened_rows`) to name the rows.
    pub fn describe(&self, envelope_rows: &[String], tightened_rows: &[String]) -> String {
        let row = |names: &[String], i: usize| {
            names.get(i).cloned().unwrap_or_else(|| format!("row {i}"))
        };
        match *self {
            Self::NotAnchored => "no re-anchoring yet".into(),
            Self::Slack => "the plan used slack".into(),
            Self::NominalOutsideTightened { row: i } => {
                format!(
                    "the nominal left the tightened set ({})",
                    row(tightened_rows, i)
                )
            }
            Self::OutsideEnvelope { row: i } => {
                format!("the state left the envelope ({})", row(envelope_rows, i))
            }
            Self::InputClipped { input } => format!(
                "the applied {} is not ū + K e",
                INPUT_NAMES.get(input).unwrap_or(&"input")
            ),
            Self::DisturbanceOutside { state, gauge } => format!(
                "w left W in {} by {:.0} % (gauge {gauge:.3})",
                STATE_NAMES.get(state).unwrap_or(&"?"),
                100.0 * (gauge - 1.0)
            ),
            Self::NominalOffModel => "the nominal did not move by f_d".into(),
            Self::NoMember => "no family member applies".into(),
            Self::ErrorOutsideZ => "SOUNDNESS FAILURE: e left Z while every condition held".into(),
        }
    }
}

/// Every reason's name, in the order of [`VoidReason::index`] (and of the counts).
pub const REASONS: [&str; 9] = [
    "not_anchored",
    "slack",
    "nominal_outside_tightened",
    "outside_envelope",
    "input_clipped",
    "disturbance_outside",
    "nominal_off_model",
    "no_member",
    "error_outside_z",
];

/// The monitor's verdict about the coming steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MonitorStatus {
    /// Every condition has held since the last re-anchoring: e stays in Z.
    Guaranteed,
    /// A condition failed at step `since` (the first such since the last re-anchoring): the
    /// guarantee covers no later step until the next re-anchoring.
    Void {
        /// The step whose condition failed.
        since: u64,
        /// Which condition.
        reason: VoidReason,
    },
}

impl MonitorStatus {
    /// Whether the guarantee holds.
    pub fn is_guaranteed(&self) -> bool {
        matches!(self, Self::Guaranteed)
    }
}
