//! Which trials a shard runs. `--shard I/N` splits the campaign's T trials into N contiguous
//! ranges whose sizes differ by at most one, shard I (0-based, as `$SLURM_ARRAY_TASK_ID` and
//! `$JOB_COMPLETION_INDEX` count) taking [⌊I·T/N⌋, ⌊(I+1)·T/N⌋); `--trial-range A..B` names
//! the half-open range itself.

use super::CampaignError;
use serde::{Deserialize, Serialize};

/// Trials start..end (half-open).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct TrialRange {
    /// First trial.
    pub start: usize,
    /// One past the last.
    pub end: usize,
}

impl std::fmt::Display for TrialRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}..{}", self.start, self.end)
    }
}

impl TrialRange {
    /// All of `trials`.
    pub fn all(trials: usize) -> Self {
        Self {
            start: 0,
            end: trials,
        }
    }

    /// Trials in the range.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// No trials.
    pub fn is_empty(&self) -> bool {
        self.end <= self.start
    }

    /// Shard `i` of `n` of `trials` trials.
    pub fn shard(i: usize, n: usize, trials: usize) -> Result<Self, CampaignError> {
        if n == 0 || i >= n {
            return Err(CampaignError::Range(format!(
                "--shard {i}/{n}: needs 0 ≤ I < N"
            )));
        }
        let at = |k: usize| (k as u128 * trials as u128 / n as u128) as usize;
        Ok(Self {
            start: at(i),
            end: at(i + 1),
        })
    }

    /// Parse `I/N` against `trials`.
    pub fn parse_shard(text: &str, trials: usize) -> Result<Self, CampaignError> {
        let bad = || CampaignError::Range(format!("--shard {text:?}: expected I/N, e.g. 3/8"));
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let i = i.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Self::shard(i, n, trials)
    }

    /// Parse `A..B` against `trials`.
    pub fn parse_range(text: &str, trials: usize) -> Result<Self, CampaignError> {
        let bad = || {
            CampaignError::Range(format!(
                "--trial-range {text:?}: expected A..B (half-open), e.g. 0..100"
            ))
        };
        let (a, b) = text.split_once("..").ok_or_else(bad)?;
        let start = a.trim().parse().map_err(|_| bad())?;
        let end = b.trim().parse().map_err(|_| bad())?;
        if start >= end || end > trials {
            return Err(CampaignError::Range(format!(
                "--trial-range {start}..{end}: needs A < B ≤ {trials}, the campaign's trials"
            )));
        }
        Ok(Self { start, end })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_tile_the_trials() {
        for (t, n) in [(10, 3), (7, 8), (100_000, 1000), (5, 1)] {
            let ranges: Vec<TrialRange> = (0..n)
                .map(|i| TrialRange::shard(i, n, t).unwrap())
                .collect();
            assert_eq!(ranges[0].start, 0);
            assert_eq!(ranges[n - 1].end, t);
            assert!(ranges.windows(2).all(|w| w[0].end == w[1].start));
            let (lo, hi) = (
                ranges.iter().map(|r| r.len()).min().unwrap(),
                ranges.iter().map(|r| r.len()).max().unwrap(),
            );
            assert!(hi - lo <= 1);
        }
        assert_eq!(
            TrialRange::parse_shard("2/4", 10).unwrap(),
            TrialRange { start: 5, end: 7 }
        );
        assert!(TrialRange::parse_shard("4/4", 10).is_err());
        assert!(TrialRange::parse_shard("x", 10).is_err());
        assert_eq!(
            TrialRange::parse_range("3..9", 10).unwrap(),
            TrialRange { start: 3, end: 9 }
        );
        assert!(TrialRange::parse_range("3..11", 10).is_err());
        assert!(TrialRange::parse_range("5..5", 10).is_err());
    }
}
