//! # tubesynth
//!
//! Certified tubes (robust positively invariant sets) and tightened constraint sets for
//! tube-based robust nonlinear MPC of ground vehicles, after Gao, Gray, Tseng & Borrelli (2014).
//! See `SPEC.md` of the project and `docs/`.
//!
//! This release contains the polytope and zonotope algebra ([`polytope`]) that the tube engine
//! is built on, its file format ([`io`]) and the `tubesynth poly` command line ([`cli`]).

#![warn(missing_docs)]

pub mod cli;
pub mod io;
pub mod polytope;
pub mod tube;
pub mod vehicle;
