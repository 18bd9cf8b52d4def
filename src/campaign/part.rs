//! The part file a shard writes: JSON, `part-AAAAAAAA-BBBBBBBB.json` for trials A..B.
//!
//! It holds the campaign's [`Identity`], the trial range, the run's header, one
//! [`Tally`] per controller and the shard's rows of `trials.csv`: everything the merge needs,
//! and nothing per step. Its size is dominated by the `trials.csv` rows (about 150 bytes per trial
//! and controller, measured) plus a few kilobytes for the tallies' histograms;
//! `docs/campaigns.md` gives measured sizes.

use super::{CampaignError, Identity, TrialRange};
use crate::io::write_atomic;
use crate::sim::report::RunInfo;
use crate::sim::tally::Tally;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The format tag of part files.
pub const FORMAT: &str = "tubesynth-campaign-part/1";

/// One shard's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// [`FORMAT`].
    pub format: String,
    /// The campaign.
    pub campaign: Identity,
    /// The trials it holds.
    pub trials: TrialRange,
    /// The run's header (its wall time is the shard's).
    pub run: RunInfo,
    /// Per controller, its trials tallied.
    pub tallies: BTreeMap<String, Tally>,
    /// Its rows of `trials.csv`, in trial then controller order, without the header.
    pub trials_csv: String,
}

fn part_error(path: &Path, problem: impl Into<String>) -> CampaignError {
    CampaignError::Part {
        path: path.display().to_string(),
        problem: problem.into(),
    }
}

impl Part {
    /// The file name of the part holding `range`.
    pub fn file_name(range: TrialRange) -> String {
        format!("part-{:08}-{:08}.json", range.start, range.end)
    }

    /// Write into `dir` (atomically); returns the path and the size in bytes.
    pub fn write(&self, dir: &Path) -> Result<(PathBuf, usize), CampaignError> {
        std::fs::create_dir_all(dir).map_err(|e| part_error(dir, format!("cannot create: {e}")))?;
        let path = dir.join(Self::file_name(self.trials));
        let text = serde_json::to_string(self).map_err(|e| part_error(&path, e.to_string()))?;
        write_atomic(&path, &text).map_err(|e| part_error(&path, e.to_string()))?;
        Ok((path, text.len()))
    }

    /// Read and check one part: its format, that its id matches its identity, that its range
    /// lies in the campaign, and that it holds every trial of its range for every controller.
    pub fn read(path: &Path) -> Result<Self, CampaignError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| part_error(path, format!("cannot read: {e}")))?;
        let format: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| part_error(path, format!("not JSON: {e}")))?;
        match format.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some(other) => {
                return Err(part_error(
                    path,
                    format!("format {other:?}, this tool reads {FORMAT:?}"),
                ))
            }
            None => return Err(part_error(path, "not a campaign part (no \"format\")")),
        }
        let p: Part =
            serde_json::from_value(format).map_err(|e| part_error(path, e.to_string()))?;
        if !p.campaign.is_consistent() {
            return Err(part_error(
                path,
                "its campaign id does not match its identity",
            ));
        }
        if p.trials.is_empty() || p.trials.end > p.campaign.trials {
            return Err(part_error(
                path,
                format!(
                    "trials {} do not lie in the campaign's 0..{}",
                    p.trials, p.campaign.trials
                ),
            ));
        }
        let names: Vec<&String> = p.tallies.keys().collect();
        let mut expected = p.campaign.controllers.clone();
        expected.sort();
        if names != expected.iter().collect::<Vec<_>>() {
            return Err(part_error(
                path,
                format!("tallies {names:?} are not the campaign's controllers {expected:?}"),
            ));
        }
        for (name, t) in &p.tallies {
            if t.trials != p.trials.len() as u64 {
                return Err(part_error(
                    path,
                    format!(
                        "{name} tallies {} trials, its range {} has {}",
                        t.trials,
                        p.trials,
                        p.trials.len()
                    ),
                ));
            }
        }
        let rows = p.trials_csv.lines().count();
        if rows != p.trials.len() * expected.len() {
            return Err(part_error(
                path,
                format!(
                    "{rows} rows of trials.csv for {} trials × {} controllers",
                    p.trials.len(),
                    expected.len()
                ),
            ));
        }
        Ok(p)
    }
}
