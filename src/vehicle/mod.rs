//! The vehicle side of the synthesis (SPEC §2–§8). The model itself — parameters, the split
//! ξ̇ = Aξ + Bu + g(ξ) + G + w, the envelope, the discretisation — and the vehicle-file schema
//! live in the runtime crate (`tubesynth_runtime::model`, `::schema`) so that a controller
//! uses exactly the model a set file was made for; they are re-exported here, as are the sound
//! bounds of the nonlinearity over the envelope (J̄, L), which the runtime's set-file check
//! recomputes. This module adds what only the synthesis needs: the DARE/LQR gain and the
//! [`TubeDesign`] that collects everything.

mod design;
mod riccati;

pub use design::{Block, TubeDesign};
pub use riccati::{lqr, solve_dare, spectral_radius, DareSolution, RESIDUAL_TOL};
pub use tubesynth_runtime::model::{
    discretise, expm, nonlinearity_bounds, BicycleModel, Discrete, Envelope, Input,
    NonlinearityBounds, State, VehicleError, VehicleParams, GRAVITY, INPUT_NAMES, LAT, LAT_INPUT,
    LON, LON_INPUTS, ROUNDING_MARGIN, STATE_NAMES, STATE_UNITS,
};
pub use tubesynth_runtime::schema::{
    Bounding, Disturbance, EnvelopeFile, InputsFile, Interval, SynthesisFile, TubeGain,
    VehicleFile, VehicleFileError, Weights,
};

/// The built-in default car (paper Table 1), compiled in for `cargo run --release`.
pub const DEFAULT_VEHICLE: &str = include_str!("../../examples/vehicles/gao2014.ron");
