//! Parts into one campaign result.
//!
//! The parts are read in parallel and checked one by one ([`Part::read`]); then every part must
//! carry the first one's identity (else the merge names the part and the component that
//! differs), no two may hold a trial in common (else it names both), and the trials no part
//! holds are listed. The tallies merge exactly and the rows of `trials.csv` concatenate in
//! trial order, so a complete merge writes the `summary.json` and `trials.csv` of one process
//! running every trial: byte for byte, but for the fields that time the machine.

use super::{CampaignError, Identity, Part, TrialRange};
use crate::io::write_atomic;
use crate::sim::report::{summary_json, RunInfo, TRIALS_CSV_HEADER};
use crate::sim::tally::Tally;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A merged campaign.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// The campaign.
    pub identity: Identity,
    /// The parts, by trial range.
    pub parts: Vec<(PathBuf, TrialRange)>,
    /// Trial ranges no part held.
    pub missing: Vec<TrialRange>,
    /// The run's header: the first part's, with the parts' wall times summed and the missing
    /// trials listed.
    pub run: RunInfo,
    /// Per controller, every part's trials.
    pub tallies: BTreeMap<String, Tally>,
    /// `trials.csv`, header included.
    pub trials_csv: String,
}

/// The part files among `inputs`: files as given, directories by their `part-*.json`.
pub fn part_paths(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, CampaignError> {
    let mut out = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let entries = std::fs::read_dir(p).map_err(|e| CampaignError::Part {
                path: p.display().to_string(),
                problem: format!("cannot list: {e}"),
            })?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("part-") && n.ends_with(".json"))
                })
                .collect();
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    if out.is_empty() {
        return Err(CampaignError::Empty);
    }
    Ok(out)
}

/// Merge the parts at `paths` (see the module docs); with `require_complete`, missing trials
/// are an error.
pub fn merge_parts(paths: &[PathBuf], require_complete: bool) -> Result<Merged, CampaignError> {
    if paths.is_empty() {
        return Err(CampaignError::Empty);
    }
    let parts: Vec<Part> = paths
        .par_iter()
        .map(|p| Part::read(p))
        .collect::<Result<_, _>>()?;
    let first = &parts[0];
    for (p, path) in parts.iter().zip(paths).skip(1) {
        if let Some((what, theirs, ours)) = first.campaign.difference(&p.campaign) {
            return Err(CampaignError::Foreign {
                path: path.display().to_string(),
                first: paths[0].display().to_string(),
                what,
                theirs,
                ours,
            });
        }
    }
    let mut order: Vec<usize> = (0..parts.len()).collect();
    order.sort_by_key(|&i| parts[i].trials);
    for w in order.windows(2) {
        let (a, b) = (&parts[w[0]], &parts[w[1]]);
        if b.trials.start < a.trials.end {
            return Err(CampaignError::Overlap {
                a: paths[w[0]].display().to_string(),
                a_range: a.trials.to_string(),
                b: paths[w[1]].display().to_string(),
                b_range: b.trials.to_string(),
            });
        }
    }
    let total = first.campaign.trials;
    let mut missing = Vec::new();
    let mut at = 0;
    for &i in &order {
        let r = parts[i].trials;
        if r.start > at {
            missing.push(TrialRange {
                start: at,
                end: r.start,
            });
        }
        at = r.end;
    }
    if at < total {
        missing.push(TrialRange {
            start: at,
            end: total,
        });
    }
    if require_complete && !missing.is_empty() {
        return Err(CampaignError::Incomplete(ranges_text(&missing)));
    }
    let mut tallies: BTreeMap<String, Tally> = BTreeMap::new();
    let mut csv = String::from(TRIALS_CSV_HEADER);
    let mut wall = 0.0;
    for &i in &order {
        let p = &parts[i];
        for (name, t) in &p.tallies {
            tallies.entry(name.clone()).or_default().merge(t);
        }
        csv += &p.trials_csv;
        wall += p.run.wall_time_s;
    }
    let mut run = first.run.clone();
    run.wall_time_s = wall;
    run.missing_trials = missing.iter().map(|r| (r.start, r.end)).collect();
    Ok(Merged {
        identity: first.campaign.clone(),
        parts: order
            .iter()
            .map(|&i| (paths[i].clone(), parts[i].trials))
            .collect(),
        missing,
        run,
        tallies,
        trials_csv: csv,
    })
}

/// `a..b, c..d` (or `none`).
pub fn ranges_text(ranges: &[TrialRange]) -> String {
    if ranges.is_empty() {
        return "none".into();
    }
    ranges
        .iter()
        .map(|r| r.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

impl Merged {
    /// Trials held by the parts.
    pub fn trials(&self) -> usize {
        self.parts.iter().map(|(_, r)| r.len()).sum()
    }

    /// The one-line table `merge` prints.
    pub fn table(&self) -> String {
        let missing: usize = self.missing.iter().map(|r| r.len()).sum();
        format!(
            "campaign {} ({}): {} parts, {} of {} trials, missing {}{}",
            self.identity.scenario,
            &self.identity.id[..12],
            self.parts.len(),
            self.trials(),
            self.identity.trials,
            ranges_text(&self.missing),
            if missing > 0 {
                format!(" ({missing} trials; merged the rest)")
            } else {
                String::new()
            }
        )
    }

    /// Write `summary.json` and `trials.csv` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, CampaignError> {
        let err = |p: &Path, e: String| CampaignError::Part {
            path: p.display().to_string(),
            problem: e,
        };
        std::fs::create_dir_all(dir).map_err(|e| err(dir, format!("cannot create: {e}")))?;
        let summary = dir.join("summary.json");
        let json = summary_json(&self.run, &self.tallies).map_err(|e| err(&summary, e))?;
        write_atomic(&summary, &json).map_err(|e| err(&summary, e.to_string()))?;
        let trials = dir.join("trials.csv");
        write_atomic(&trials, &self.trials_csv).map_err(|e| err(&trials, e.to_string()))?;
        Ok(vec![summary, trials])
    }
}
