//! Maximal invariant sets of linear systems, each with a certificate.
//!
//! For x⁺ = A x + B u + w with x ∈ X, u ∈ U, w ∈ W (polytopes):
//!
//! | kind | set | method |
//! |---|---|---|
//! | `mpi` | O∞ of x⁺ = A x (or A + BK) in X (∩ K⁻¹U) | finite determination, Gilbert & Tan (1991) |
//! | `mrpi-max` | the maximal RPI set of x⁺ = A x + w | X ⊖ W ⊖ AW ⊖ … pulled back, Kolmanovsky & Gilbert (1998) |
//! | `ci` | C∞ of x⁺ = A x + B u | Ω ← Pre(Ω) ∩ Ω from X |
//! | `rci` | the robust C∞ | the same with Ω ⊖ W |
//! | `nstep` | K_N(X, T) | N backward steps from T |
//!
//! * [`maximal`](maximal::maximal) — O_t block by block until the next block is redundant:
//!   t* is reported, and an O_t that is empty says that W is too large.
//! * [`preset`] — Pre(Ω) as the projection of a lifted polytope in (x, u).
//! * [`control`] — the pre-set iteration; it stops on equality within a stated tolerance, or
//!   returns the outer iterate labelled *not invariant* with a certified inner set.
//! * [`recovery`] — for the vehicle: the maximal RPI set of the tube's error dynamics in
//!   the constraints the tightening spends, against Z.
//! * [`certificate`] — the invariance inclusion of every set marked invariant, by support
//!   functions on vertices, charged for the vertices' accuracy; the smallest slack is kept.
//!
//! `docs/invariant.md` has the definitions, the termination and certificate story, and
//! figures.

mod backward;
pub mod certificate;
mod control;
mod error;
mod inner;
pub(crate) mod maximal;
pub mod outcome;
mod preset;
pub mod problem;
pub mod recovery;
pub mod rows;

pub use certificate::{
    certify_autonomous, certify_control, Certificate, CertificateKind, CERT_TOL,
};
pub use control::EQUALITY_TOL;
pub use error::InvariantError;
pub use maximal::TERMINATION_TOL;
pub use outcome::{InnerSet, InvariantOutcome, InvariantSettings, Progress, Verdict};
pub use problem::{Kind, Problem};
pub use recovery::{recovery_sets, RecoveryBlock, VOLUME_BUDGET};

use crate::polytope::{HRep, Polytope};
use maximal::{maximal, MaximalEnd};
use rows::rows_of;

/// Compute the set `problem.kind` asks for. `progress` hears every iteration.
pub fn compute(
    problem: &Problem,
    settings: &InvariantSettings,
    progress: &mut dyn FnMut(Progress),
) -> Result<InvariantOutcome, InvariantError> {
    settings.validate()?;
    problem.validate()?;
    match problem.kind {
        Kind::Mpi | Kind::MrpiMax => autonomous(problem, settings, progress),
        Kind::Ci | Kind::Rci => control::control_invariant(problem, settings, progress),
        Kind::NStep => backward::n_step(problem, settings, progress),
    }
}

/// The certificate of `set` (its rows) for `problem`: control invariance for `ci`, `rci` and
/// a control `nstep`, else invariance of the (closed-loop) autonomous system.
pub fn certify(problem: &Problem, set: &HRep) -> Result<Certificate, InvariantError> {
    let w = problem.w.as_ref();
    match (&problem.b, problem.is_control()) {
        (Some(b), true) => certify_control(
            &problem.a,
            b,
            &rows_of(&problem.x)?,
            &problem.input_rows()?,
            w,
            set,
        ),
        _ => certify_autonomous(&problem.closed_loop(), &problem.constraint_rows()?, w, set),
    }
}

fn autonomous(
    problem: &Problem,
    settings: &InvariantSettings,
    progress: &mut dyn FnMut(Progress),
) -> Result<InvariantOutcome, InvariantError> {
    let a = problem.closed_loop();
    let y = problem.constraint_rows()?;
    let w = problem.w.as_ref();
    let m = maximal(
        &a,
        &y,
        w,
        settings.max_iterations,
        settings.keep_iterates,
        progress,
    )?;
    let name = if w.is_some() {
        "the maximal RPI set"
    } else {
        "O∞"
    };
    let mut out = InvariantOutcome {
        verdict: Verdict::Empty,
        set: None,
        invariant: false,
        index: None,
        iterations: m.iterations,
        certificate: None,
        inner: None,
        iterates: m.iterates,
        note: String::new(),
    };
    match m.end {
        MaximalEnd::Empty(t) => {
            out.note = if w.is_some() {
                format!(
                    "{name} is empty: O_{t} (Y ⊖ W ⊖ AW ⊖ … pulled back over {t} steps) is empty, W is too large for these dynamics"
                )
            } else {
                format!("{name} is empty: the constraints Y are empty")
            };
        }
        MaximalEnd::Determined(t) => {
            // the set written and certified is O_t's minimal H-form, its vertices re-enumerated
            let set = Polytope::from_hrep(m.rows.clone());
            let cert = certify(problem, set.hrep()?)?;
            out.invariant = cert.holds();
            out.verdict = if out.invariant {
                Verdict::Invariant
            } else {
                Verdict::NotConverged
            };
            out.index = Some(t);
            out.note = if out.invariant {
                format!("{name} is determined at t* = {t}; certificate holds")
            } else {
                format!(
                    "determined at t* = {t} by the redundancy test, but the certificate fails: {}",
                    cert.describe()
                )
            };
            out.certificate = Some(cert);
            out.set = Some(set);
        }
        MaximalEnd::Limit => {
            let n = settings.max_iterations;
            let inner = inner::autonomous_inner(&a, &y, w)?;
            out.verdict = Verdict::NotConverged;
            out.set = m.set;
            out.note = match &inner {
                Ok(i) => format!(
                    "t* exceeds {n}: O_{n} is an outer bound of {name}, not invariant; certified inner set: {}",
                    i.method
                ),
                Err(why) => format!(
                    "t* exceeds {n}: O_{n} is an outer bound of {name}, not invariant; no certified inner set ({why})"
                ),
            };
            out.inner = inner.ok();
        }
    }
    Ok(out)
}
