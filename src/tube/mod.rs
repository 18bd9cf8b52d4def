//! The tube engine (SPEC §6–§10): the small-gain analysis of Algorithm 1, the explicit
//! iteration for its record, the sound closing that yields a certified robust positively
//! invariant Z for the nonlinear error system, the certificate check, the tightened
//! constraints, and the plain linear ε-mRPI set.
//!
//! Sets are zonotopes throughout: the iterates are sums of hundreds of parallelotopes, whose
//! vertex count grows cubically in 4-D while the generator count grows linearly, and support
//! functions — all the tightening and the certificate need — are exact on generators.

mod algorithm1;
mod certificate;
mod certified;
mod error;
mod margin;
mod mrpi;
mod mrpi_implicit;
mod rakovic;
mod series;
mod small_gain;
mod synthesis;
mod tighten;

pub use algorithm1::{
    algorithm1, algorithm1_observed, step_disturbance, Algorithm1, IterationLimits,
    IterationRecord, IterationStatus,
};
pub use certificate::{check, Certificate, GENERATOR_AGREEMENT};
pub use certified::{
    certified_tube, check_blocks, w_tilde, BlockTube, Tube, TubeSettings, CERT_MARGIN, W_FLOOR_REL,
};
pub use error::TubeError;
pub use margin::{
    bisection_margin, closed_form_margin, disturbance_margin, margin_analysis,
    margin_or_divergence, scaled_disturbance, ClosedMargin, MarginAnalysis, MarginLimit,
    MARGIN_REL_TOL,
};
pub use mrpi::{
    mrpi, mrpi_polytope, sum_vertex_bound, Mrpi, MrpiOutcome, MrpiPolytopeOutcome, MrpiSettings,
};
pub use mrpi_implicit::{mrpi_implicit, template_directions, ImplicitMrpi};
pub use rakovic::{
    close, containment_factor, facets_of, Closing, ClosingLimits, ClosingOutcome, ALPHA_MARGIN,
};
pub use series::{abs_series, AbsSeries, MAX_SERIES_TERMS, SERIES_TAIL};
pub use small_gain::{Mode, SmallGain};
pub use synthesis::{outer_bound, settings_of, synthesize, Synthesis};
pub use tighten::{tighten, tube_needs, TightRow, Tightened, TubeNeeds};
