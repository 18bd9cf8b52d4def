//! The force-input bicycle model of the paper (SPEC §2–§4, §8): vehicle parameters, the
//! continuous model and its exact split ξ̇ = Aξ + Bu + g(ξ) + G + w about the nominal speed,
//! the zero-order-hold discretisation, and the discrete LQR gain of the tube.
//!
//! State ξ = (vy_p, vx_p, yaw_rate, e_psi, e_y, s) in SI units, input u = (β_xf, β_yf, β_r),
//! the axle forces normalised by μ·Fz. The lateral block is (0, 2, 3, 4) with input 1, the
//! longitudinal block (1, 5) with inputs 0 and 2; the linear part is block-diagonal in that
//! split and only g couples the blocks.

mod bounds;
mod design;
mod discretise;
mod envelope;
mod error;
mod file;
mod model;
mod params;
mod riccati;

pub use bounds::{nonlinearity_bounds, NonlinearityBounds, ROUNDING_MARGIN};
pub use design::{Block, TubeDesign};
pub use discretise::{discretise, expm, Discrete};
pub use envelope::Envelope;
pub use error::VehicleError;
pub use file::{
    Bounding, Disturbance, EnvelopeFile, InputsFile, Interval, SynthesisFile, TubeGain,
    VehicleFile, VehicleFileError, Weights, DEFAULT_VEHICLE,
};
pub use model::{
    BicycleModel, Input, State, INPUT_NAMES, LAT, LAT_INPUT, LON, LON_INPUTS, STATE_NAMES,
};
pub use params::{VehicleParams, GRAVITY};
pub use riccati::{lqr, solve_dare, spectral_radius, DareSolution, RESIDUAL_TOL};
