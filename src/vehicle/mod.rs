//! The vehicle side of the synthesis (SPEC §2–§8). The model itself — parameters, the split
//! ξ̇ = Aξ + Bu + g(ξ) + G + w, the envelope, the discretisation — and the vehicle-file schema
//! live in the runtime crate (`tubesynth_runtime::model`, `::schema`) so that a controller
//! uses exactly the model a set file was made for; they are re-exported here. This module adds
//! what only the synthesis needs: the DARE/LQR gain, the sound bounds of the nonlinearity over
//! the envelope, and the [`TubeDesign`] that collects them.

mod bounds;
mod design;
mod riccati;

pub use bounds::{nonlinearity_bounds, NonlinearityBounds, ROUNDING_MARGIN};
pub use design::{Block, TubeDesign};
pub use riccati::{lqr, solve_dare, spectral_radius, DareSolution, RESIDUAL_TOL};
pub use tubesynth_runtime::model::{
    discretise, expm, BicycleModel, Discrete, Envelope, Input, State, VehicleError, VehicleParams,
    GRAVITY, INPUT_NAMES, LAT, LAT_INPUT, LON, LON_INPUTS, STATE_NAMES, STATE_UNITS,
};
pub use tubesynth_runtime::schema::{
    Bounding, Disturbance, EnvelopeFile, InputsFile, Interval, SynthesisFile, TubeGain,
    VehicleFile, VehicleFileError, Weights,
};

/// The built-in default car (paper Table 1), compiled in for `cargo run --release`.
pub const DEFAULT_VEHICLE: &str = include_str!("../../examples/vehicles/gao2014.ron");
