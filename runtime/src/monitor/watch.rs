//! The [`Monitor`]: every condition the tube's guarantee rests on, checked at every step.

use super::gauge::{DisturbanceGauge, Gauge};
use super::membership::{MembershipWorkspace, TubeMembership};
use super::status::{MonitorStatus, VoidReason, REASONS};

const _: () = assert!(REASONS.len() == 9);
use crate::model::{Discrete, Input, State};
use crate::schema::HRows;
use crate::TubeSet;
use nalgebra::{DMatrix, DVector, SMatrix};

/// A w whose gauge exceeds 1 by at most this is in W_d: the certificate holds with
/// `CERT_MARGIN` (10⁻⁹) to spare in W_d ⊕ B(r̄) ⊆ W̃, so (1 + 10⁻⁹) W_d is still covered.
pub const GAUGE_TOL: f64 = crate::certificate::CERT_MARGIN;

/// Settings of a [`Monitor`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonitorSettings {
    /// Steps over which the windowed largest gauge is taken.
    pub window: usize,
    /// A plan's slack ε at or below this counts as none (ε is normalised by each row's
    /// half-width).
    pub slack_tol: f64,
    /// Relative tolerance of ξ̄ ∈ Ξ̄ and ū ∈ Ū (the QP solves to about 1e-8).
    pub nominal_tol: f64,
    /// Relative tolerance of ξ̄_{k+1} = f_d(ξ̄_k, ū_k) (the same f_d gives the same bits).
    pub model_tol: f64,
    /// Absolute tolerance of u = ū + K e (normalised force; the ancillary law's
    /// [`crate::CLIP_TOLERANCE`]).
    pub input_tol: f64,
    /// Restart the guarantee at any step whose e_k ∈ Z the exact test confirms, not only at a
    /// re-anchoring: the induction needs e_k ∈ Z, however it is known. Off by default, so that
    /// "void since k" lasts until the controller re-anchors.
    pub restart_on_containment: bool,
}

impl Default for MonitorSettings {
    fn default() -> Self {
        Self {
            window: 200,
            slack_tol: 1e-6,
            nominal_tol: 1e-6,
            model_tol: 1e-9,
            input_tol: crate::CLIP_TOLERANCE,
            restart_on_containment: false,
        }
    }
}

impl MonitorSettings {
    /// Ranges; the error names the field.
    pub fn validate(&self) -> Result<(), MonitorError> {
        if self.window == 0 {
            return Err(MonitorError::Settings(
                "window: must be at least 1 step".into(),
            ));
        }
        for (field, x) in [
            ("slack_tol", self.slack_tol),
            ("nominal_tol", self.nominal_tol),
            ("model_tol", self.model_tol),
            ("input_tol", self.input_tol),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(MonitorError::Settings(format!(
                    "{field}: must be finite and ≥ 0, is {x}"
                )));
            }
        }
        Ok(())
    }
}

/// Why a monitor cannot be built, or an observation cannot be taken.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MonitorError {
    /// The set's tube or disturbance cannot be monitored.
    #[error("monitor: {0}")]
    Set(String),
    /// Out-of-range settings.
    #[error("monitor settings: {0}")]
    Settings(String),
    /// A non-finite observation (the field is named).
    #[error("observation: {0}")]
    Input(String),
}

/// What the controller did at step k, and what was measured after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepObservation {
    /// The measured ξ_k.
    pub xi: [f64; 6],
    /// The input applied over the step.
    pub u: [f64; 3],
    /// The measured ξ_{k+1}.
    pub xi_next: [f64; 6],
    /// The plan's nominal ξ̄_k.
    pub xi_bar: [f64; 6],
    /// The plan's nominal ū_k.
    pub u_bar: [f64; 3],
    /// The plan's slack ε (0 when every soft constraint held).
    pub slack: f64,
    /// The road heading rate ψ̇_d the nominal's f_d used for this step (the MPC's preview).
    pub psi_dot_d: f64,
    /// ξ̄_k was set to ξ_k at this step (a plan from the measured state, a family switch).
    pub reanchored: bool,
}

/// Which conditions of step k failed (all of them, not just the first).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Failed {
    /// The plan used slack.
    pub slack: bool,
    /// ξ̄_k ∉ Ξ̄ or ū_k ∉ Ū.
    pub nominal_outside: bool,
    /// ξ_k ∉ Ξ.
    pub outside_envelope: bool,
    /// u_k ≠ ū_k + K e_k.
    pub clipped: bool,
    /// w_k ∉ W_d.
    pub disturbance: bool,
    /// ξ̄_k ≠ f_d(ξ̄_{k−1}, ū_{k−1}) without a re-anchoring.
    pub off_model: bool,
}

/// The monitor's finding at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepVerdict {
    /// The step k (0 for the first observation).
    pub step: u64,
    /// e_k was covered by the guarantee (every condition held since the last re-anchoring).
    pub guaranteed: bool,
    /// e_k ∈ Z, exactly.
    pub in_z: bool,
    /// Covered, yet outside Z: a soundness failure of the tool.
    pub soundness_failure: bool,
    /// w_k = ξ_{k+1} − f_d(ξ_k, u_k).
    pub w: [f64; 6],
    /// Its gauge in W_d, the state driving it, and the gauge per state.
    pub gauge: Gauge,
    /// The conditions of step k that failed.
    pub failed: Failed,
    /// The status for the coming steps (e_{k+1} onwards).
    pub status: MonitorStatus,
}

/// Counts since construction (or [`Monitor::reset`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MonitorStats {
    /// Steps observed.
    pub steps: u64,
    /// Steps whose e_k was covered by the guarantee.
    pub guaranteed_steps: u64,
    /// Of them, with e_k ∈ Z (must equal `guaranteed_steps`).
    pub guaranteed_in_z: u64,
    /// Covered steps with e_k ∉ Z: soundness failures (must be 0).
    pub soundness_failures: u64,
    /// Steps with e_k ∈ Z, covered or not.
    pub in_z: u64,
    /// Re-anchorings observed.
    pub reanchors: u64,
    /// Per reason (in the order of [`REASONS`]), the steps at which that condition failed.
    pub reason_counts: [u64; 9],
    /// Steps with w ∉ W_d, by the state that drove the gauge.
    pub w_outside_by_state: [u64; 6],
    /// The largest gauge per state since construction.
    pub max_gauge: [f64; 6],
    /// The largest gauge per state over the last `window` steps.
    pub window_max_gauge: [f64; 6],
}

/// The guarantee of one tube set, watched step by step.
///
/// ```
/// use tubesynth_runtime::monitor::{Monitor, MonitorSettings, StepObservation};
/// use tubesynth_runtime::model::{Input, State};
/// use tubesynth_runtime::TubeSet;
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../sets/gao2014.tube.json");
/// let set = TubeSet::load(&path).unwrap();
/// let mut monitor = Monitor::new(&set, MonitorSettings::default()).unwrap();
/// let xi = [0.0, set.v_nominal(), 0.0, 0.0, 0.0, 0.0];
/// // the model's own step, planned from the measured state: w = 0, e = 0
/// let next = set.model().step(&State::from(xi), &Input::zeros(), 0.0);
/// let obs = StepObservation {
///     xi, u: [0.0; 3], xi_next: next.into(), xi_bar: xi, u_bar: [0.0; 3],
///     slack: 0.0, psi_dot_d: 0.0, reanchored: true,
/// };
/// let v = monitor.observe(&obs).unwrap();
/// assert!(v.guaranteed && v.in_z && v.status.is_guaranteed());
/// ```
#[derive(Debug)]
pub struct Monitor {
    settings: MonitorSettings,
    model: Discrete,
    k: SMatrix<f64, 3, 6>,
    envelope: HRows,
    tight_a: DMatrix<f64>,
    tight_b: DVector<f64>,
    input_lo: [f64; 3],
    input_hi: [f64; 3],
    gauge: DisturbanceGauge,
    membership: TubeMembership,
    workspace: MembershipWorkspace,
    step: u64,
    status: MonitorStatus,
    /// ξ̄_k, ū_k and ψ̇_d of the last step, for the next step's f_d check.
    last_nominal: Option<([f64; 6], [f64; 3], f64)>,
    /// e ∈ Z of the last tested e, bit for bit.
    cache: Option<([f64; 6], bool)>,
    window: Vec<[f64; 6]>,
    stats: MonitorStats,
    pending_void: Option<VoidReason>,
}

impl MonitorStats {
    /// Add `other`'s counts to these (maxima of the maxima): the counts of two monitors that
    /// watched disjoint steps, such as a family's members.
    pub fn merge(&mut self, other: &MonitorStats) {
        self.steps += other.steps;
        self.guaranteed_steps += other.guaranteed_steps;
        self.guaranteed_in_z += other.guaranteed_in_z;
        self.soundness_failures += other.soundness_failures;
        self.in_z += other.in_z;
        self.reanchors += other.reanchors;
        for i in 0..self.reason_counts.len() {
            self.reason_counts[i] += other.reason_counts[i];
        }
        for i in 0..6 {
            self.w_outside_by_state[i] += other.w_outside_by_state[i];
            self.max_gauge[i] = self.max_gauge[i].max(other.max_gauge[i]);
            self.window_max_gauge[i] = self.window_max_gauge[i].max(other.window_max_gauge[i]);
        }
    }
}

const ZERO_STATS: MonitorStats = MonitorStats {
    steps: 0,
    guaranteed_steps: 0,
    guaranteed_in_z: 0,
    soundness_failures: 0,
    in_z: 0,
    reanchors: 0,
    reason_counts: [0; 9],
    w_outside_by_state: [0; 6],
    max_gauge: [0.0; 6],
    window_max_gauge: [0.0; 6],
};

fn finite(xs: &[f64], what: &str) -> Result<(), MonitorError> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(MonitorError::Input(format!(
            "{what}[{i}] is {}, not a finite number",
            xs[i]
        ))),
        None => Ok(()),
    }
}

impl Monitor {
    /// The monitor of a checked set; it allocates here and nowhere after, but for the LPs of a
    /// general zonotope W and of errors near Z's boundary, which run in workspaces built here.
    pub fn new(set: &TubeSet, settings: MonitorSettings) -> Result<Self, MonitorError> {
        settings.validate()?;
        let membership = set.membership().map_err(MonitorError::Set)?.clone();
        let workspace = membership.workspace().map_err(MonitorError::Set)?;
        Ok(Self {
            settings,
            model: set.model().clone(),
            k: *set.k(),
            envelope: set.file().constraints.state.clone(),
            tight_a: set.state_a().clone(),
            tight_b: set.state_b().clone(),
            input_lo: set.input_lo(),
            input_hi: set.input_hi(),
            gauge: DisturbanceGauge::new(set).map_err(MonitorError::Set)?,
            membership,
            workspace,
            step: 0,
            status: MonitorStatus::Void {
                since: 0,
                reason: VoidReason::NotAnchored,
            },
            last_nominal: None,
            cache: None,
            window: vec![[0.0; 6]; settings.window],
            stats: ZERO_STATS,
            pending_void: None,
        })
    }

    /// The status for the coming steps.
    pub fn status(&self) -> MonitorStatus {
        self.status
    }

    /// The counts so far (the windowed maxima computed now).
    pub fn stats(&self) -> MonitorStats {
        let mut s = self.stats;
        let n = (self.stats.steps as usize).min(self.window.len());
        s.window_max_gauge = [0.0; 6];
        for g in &self.window[..n] {
            for (m, x) in s.window_max_gauge.iter_mut().zip(g) {
                *m = m.max(*x);
            }
        }
        s
    }

    /// Whether the exact gauge needs no LP (a box or parallelotope W).
    pub fn exact_gauge(&self) -> bool {
        self.gauge.is_basis()
    }

    /// Forget everything: the next observation must be a re-anchoring to be guaranteed.
    pub fn reset(&mut self) {
        self.step = 0;
        self.status = MonitorStatus::Void {
            since: 0,
            reason: VoidReason::NotAnchored,
        };
        self.last_nominal = None;
        self.cache = None;
        self.window.iter_mut().for_each(|g| *g = [0.0; 6]);
        self.stats = ZERO_STATS;
        self.pending_void = None;
    }

    /// Void the guarantee from outside at the coming observation (a family scheduler without an
    /// active member), for `reason`.
    pub fn void_next(&mut self, reason: VoidReason) {
        self.pending_void = Some(reason);
    }

    /// e ∈ Z, exactly (the simulator's test; the last answer is kept for the same e).
    pub fn contains(&mut self, e: &[f64; 6]) -> Result<bool, MonitorError> {
        if let Some((last, v)) = self.cache {
            if last == *e {
                return Ok(v);
            }
        }
        let v = self
            .membership
            .contains_in(e, &mut self.workspace)
            .map_err(MonitorError::Set)?;
        self.cache = Some((*e, v));
        Ok(v)
    }

    fn void(&mut self, since: u64, reason: VoidReason) {
        if self.status.is_guaranteed() {
            self.status = MonitorStatus::Void { since, reason };
        }
    }

    /// Step k: check the nominal's transition into it, e_k ∈ Z, and the conditions for e_{k+1}.
    pub fn observe(&mut self, o: &StepObservation) -> Result<StepVerdict, MonitorError> {
        for (xs, what) in [
            (&o.xi[..], "xi"),
            (&o.u[..], "u"),
            (&o.xi_next[..], "xi_next"),
            (&o.xi_bar[..], "xi_bar"),
            (&o.u_bar[..], "u_bar"),
            (&[o.slack, o.psi_dot_d][..], "slack, psi_dot_d"),
        ] {
            finite(xs, what)?;
        }
        let k = self.step;
        let st = self.settings;
        let mut failed = Failed::default();
        if o.reanchored {
            self.status = MonitorStatus::Guaranteed;
            self.stats.reanchors += 1;
        } else if let Some((xb, ub, psi)) = self.last_nominal {
            let pred = self.model.step(&State::from(xb), &Input::from(ub), psi);
            let off = (0..6)
                .any(|i| (o.xi_bar[i] - pred[i]).abs() > st.model_tol * (1.0 + pred[i].abs()));
            if off {
                failed.off_model = true;
                self.void(k.saturating_sub(1), VoidReason::NominalOffModel);
            }
        }
        let outside_void = self.pending_void.take();
        if let Some(reason) = outside_void {
            self.void(k, reason);
        }
        let guaranteed = self.status.is_guaranteed();
        let e: [f64; 6] = std::array::from_fn(|i| o.xi[i] - o.xi_bar[i]);
        let in_z = self.contains(&e)?;
        let soundness_failure = guaranteed && !in_z;
        if soundness_failure {
            self.status = MonitorStatus::Void {
                since: k,
                reason: VoidReason::ErrorOutsideZ,
            };
        } else if in_z && !guaranteed && st.restart_on_containment && outside_void.is_none() {
            // e_k ∈ Z confirmed: the induction may start here
            self.status = MonitorStatus::Guaranteed;
        }
        // the conditions of step k, for e_{k+1}
        let mut first: Option<VoidReason> = None;
        let mut note = |r: VoidReason| {
            first.get_or_insert(r);
        };
        if o.slack > st.slack_tol {
            failed.slack = true;
            note(VoidReason::Slack);
        }
        let n_rows = self.tight_b.len();
        let tight_row = (0..n_rows).find(|&i| {
            let v: f64 = (0..6).map(|j| self.tight_a[(i, j)] * o.xi_bar[j]).sum();
            v > self.tight_b[i] + st.nominal_tol * (1.0 + self.tight_b[i].abs())
        });
        let input_row = (0..3).find_map(|j| {
            let tol = st.nominal_tol * (1.0 + self.input_hi[j].abs().max(self.input_lo[j].abs()));
            if o.u_bar[j] > self.input_hi[j] + tol {
                Some(n_rows + 2 * j)
            } else if o.u_bar[j] < self.input_lo[j] - tol {
                Some(n_rows + 2 * j + 1)
            } else {
                None
            }
        });
        if let Some(row) = tight_row.or(input_row) {
            failed.nominal_outside = true;
            note(VoidReason::NominalOutsideTightened { row });
        }
        if let Some(row) = self.envelope.violated(&o.xi, 0.0) {
            failed.outside_envelope = true;
            note(VoidReason::OutsideEnvelope { row });
        }
        let ke = self.k * nalgebra::SVector::<f64, 6>::from(e);
        if let Some(j) = (0..3).find(|&j| (o.u[j] - (o.u_bar[j] + ke[j])).abs() > st.input_tol) {
            failed.clipped = true;
            note(VoidReason::InputClipped { input: j });
        }
        let pred = self
            .model
            .step(&State::from(o.xi), &Input::from(o.u), o.psi_dot_d);
        let w: [f64; 6] = std::array::from_fn(|i| o.xi_next[i] - pred[i]);
        let gauge = self.gauge.gauge(&w);
        // a NaN gauge (it cannot arise from finite inputs) would count as outside
        if gauge.value.is_nan() || gauge.value > 1.0 + GAUGE_TOL {
            failed.disturbance = true;
            note(VoidReason::DisturbanceOutside {
                state: gauge.state,
                gauge: gauge.value,
            });
            self.stats.w_outside_by_state[gauge.state] += 1;
        }
        if let Some(r) = first {
            self.void(k, r);
        }
        // statistics
        let s = &mut self.stats;
        s.steps += 1;
        s.in_z += u64::from(in_z);
        s.guaranteed_steps += u64::from(guaranteed);
        s.guaranteed_in_z += u64::from(guaranteed && in_z);
        s.soundness_failures += u64::from(soundness_failure);
        let flags = [
            (failed.slack, VoidReason::Slack),
            (
                failed.nominal_outside,
                VoidReason::NominalOutsideTightened { row: 0 },
            ),
            (
                failed.outside_envelope,
                VoidReason::OutsideEnvelope { row: 0 },
            ),
            (failed.clipped, VoidReason::InputClipped { input: 0 }),
            (
                failed.disturbance,
                VoidReason::DisturbanceOutside {
                    state: 0,
                    gauge: 0.0,
                },
            ),
            (failed.off_model, VoidReason::NominalOffModel),
            (soundness_failure, VoidReason::ErrorOutsideZ),
        ];
        for (hit, reason) in flags {
            s.reason_counts[reason.index()] += u64::from(hit);
        }
        if let Some(reason) = outside_void {
            s.reason_counts[reason.index()] += 1;
        }
        for i in 0..6 {
            s.max_gauge[i] = s.max_gauge[i].max(gauge.by_state[i]);
        }
        let slot = (k as usize) % self.window.len();
        self.window[slot] = gauge.by_state;
        self.last_nominal = Some((o.xi_bar, o.u_bar, o.psi_dot_d));
        self.step += 1;
        Ok(StepVerdict {
            step: k,
            guaranteed,
            in_z,
            soundness_failure,
            w,
            gauge,
            failed,
            status: self.status,
        })
    }
}
