//! The heat maps of a family file: κ* and y_Z over (v̄, μ), failed cells grey with a code for
//! their reason.

use super::figure::{Figure, HeatPanel, Panel};
use tubesynth_runtime::schema::{FamilyFile, MemberStatus};

/// The reason codes, with the words that identify them in synth's one-line messages.
const CODES: [(char, &str, &str); 4] = [
    (
        'S',
        "small-gain",
        "S: small-gain ρ(M) ≥ 1 — Algorithm 1 diverges",
    ),
    (
        'E',
        "empty",
        "E: a tightened set is empty — the tube needs more than the room",
    ),
    ('L', "limit", "L: a computation limit was hit"),
    ('X', "", "X: another reason (see the family file)"),
];

/// The code of a failure reason.
pub fn reason_code(reason: &str) -> char {
    CODES
        .iter()
        .find(|(_, key, _)| reason.contains(key))
        .map_or('X', |c| c.0)
}

/// The figure of a family file.
pub fn family_figure(ff: &FamilyFile) -> Figure {
    let codes: Vec<Option<char>> = ff
        .members
        .iter()
        .map(|m| match m.status {
            MemberStatus::Failed => Some(reason_code(m.reason.as_deref().unwrap_or(""))),
            MemberStatus::Certified => None,
        })
        .collect();
    let legend: Vec<String> = CODES
        .iter()
        .filter(|c| codes.contains(&Some(c.0)))
        .map(|c| c.2.to_string())
        .collect();
    let panel = |title: &str, values: Vec<Option<f64>>, digits| {
        Panel::Heat(HeatPanel {
            title: title.into(),
            x_label: "v̄, m/s".into(),
            y_label: "μ".into(),
            xs: ff.grid.speeds.clone(),
            ys: ff.grid.mu.clone(),
            values,
            codes: codes.clone(),
            legend: legend.clone(),
            digits,
        })
    };
    Figure::sized(
        format!(
            "{}: tube family, {} of {} cells certified",
            ff.vehicle,
            codes.iter().filter(|c| c.is_none()).count(),
            codes.len()
        ),
        vec![
            panel(
                "disturbance margin κ*",
                ff.members.iter().map(|m| m.margin).collect(),
                2,
            ),
            panel(
                "lateral tube half-width y_Z, m",
                ff.members.iter().map(|m| m.y_z).collect(),
                2,
            ),
        ],
        2,
    )
}
