//! The tuned vehicle file: the input's record with the tube-gain weights replaced, written in
//! the same RON schema, under comment lines that say what was tuned, by how much and how.

use super::objective::Evaluation;
use super::TuneError;
use crate::vehicle::VehicleFile;

/// The name the tuned file's record gets (`NAME_tuned`), so its set files do not overwrite the
/// original's.
pub fn tuned_name(name: &str) -> String {
    format!("{name}_tuned")
}

/// The tuned record: `f` with `after`'s weights and the tuned name.
pub fn tuned_vehicle(f: &VehicleFile, after: &Evaluation) -> VehicleFile {
    let mut g = f.clone();
    g.name = tuned_name(&f.name);
    g.tube_gain = after.gain.clone();
    g
}

/// The RON text of the tuned file. It parses back to `tuned` exactly (a test checks).
pub fn tuned_vehicle_text(
    original: &VehicleFile,
    tuned: &VehicleFile,
    before: &Evaluation,
    after: &Evaluation,
    command: &str,
) -> Result<String, TuneError> {
    let body = ron::ser::to_string_pretty(tuned, ron::ser::PrettyConfig::new().indentor("    "))
        .map_err(|e| TuneError::Input(format!("cannot write the tuned file: {e}")))?;
    let back = VehicleFile::parse(&body)
        .map_err(|e| TuneError::Input(format!("the tuned file does not read back: {e}")))?;
    if &back != tuned {
        return Err(TuneError::Input(
            "the tuned file does not read back to the same record".into(),
        ));
    }
    Ok(format!(
        "// {}: the tube-gain weights of {} tuned by `tubesynth tune` (docs/tuning.md); the \
         envelope, U, ΔU and W are the original's.\n\
         // objective: {:.4} before → {:.4} after ({} → {})\n\
         // command: {command}\n{body}\n",
        tuned.name,
        original.name,
        before.objective(),
        after.objective(),
        before.verdict(),
        after.verdict(),
    ))
}
