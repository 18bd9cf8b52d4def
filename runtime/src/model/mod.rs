//! The force-input bicycle model of the paper (SPEC §2–§4): vehicle parameters, the continuous
//! model and its exact split ξ̇ = Aξ + Bu + g(ξ) + G + w about the nominal speed, the envelope,
//! and the zero-order-hold discretisation f_d — the prediction model of the nominal MPC and
//! the model the tube is built on — and the sound bounds of the nonlinearity over the envelope
//! (J̄, L), which the set-file certificate recomputes. It lives in the runtime crate so that a
//! controller has exactly the model the set file was synthesised for, and can re-check the
//! file's bounds without the synthesis crate.
//!
//! State ξ = (vy_p, vx_p, yaw_rate, e_psi, e_y, s) in SI units, input u = (β_xf, β_yf, β_r),
//! the axle forces normalised by μ·Fz. The lateral block is (0, 2, 3, 4) with input 1, the
//! longitudinal block (1, 5) with inputs 0 and 2; the linear part is block-diagonal in that
//! split and only g couples the blocks.

mod bicycle;
mod bounds;
mod discretise;
mod envelope;
mod error;
mod params;

pub use bicycle::{
    BicycleModel, Input, State, INPUT_NAMES, LAT, LAT_INPUT, LON, LON_INPUTS, STATE_NAMES,
    STATE_UNITS,
};
pub use bounds::{nonlinearity_bounds, NonlinearityBounds, ROUNDING_MARGIN, VERTEX_TOLERANCE};
pub use discretise::{discretise, expm, Discrete};
pub use envelope::Envelope;
pub use error::VehicleError;
pub use params::{VehicleParams, GRAVITY};
