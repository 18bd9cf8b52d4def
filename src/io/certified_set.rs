//! A vehicle file to a verified set file: synthesise, find κ*, build the set file, and re-check
//! it with the runtime's certificate check before anyone may write it.

use super::{to_tube_file, verify};
use crate::tube::{disturbance_margin, synthesize, Synthesis, TubeError};
use crate::vehicle::VehicleFile;
use tubesynth_runtime::schema::TubeFile;

/// The synthesis, κ* and the verified set file of `f`; `progress` hears the bisection steps of
/// the paper mode.
pub fn certified_set_file(
    f: &VehicleFile,
    progress: &mut dyn FnMut(String),
) -> Result<(Synthesis, f64, TubeFile), TubeError> {
    let s = synthesize(f)?;
    progress("disturbance margin".into());
    let margin = disturbance_margin(f, &mut |step| {
        progress(format!("disturbance margin: trial {step}"))
    })?;
    let tf = to_tube_file(&s, f, margin);
    // the file is used only after an independent re-check of what it contains
    verify(&tf)
        .map_err(|e| TubeError::Input(format!("the set file failed its own verification: {e}")))?;
    Ok((s, margin, tf))
}
