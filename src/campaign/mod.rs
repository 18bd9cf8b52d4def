//! Validation campaigns beyond one process: trials split into shards that run anywhere (a
//! Slurm array, a Kubernetes Indexed Job, GNU parallel), each writing a small *part*, and an
//! exact merge of the parts into the `summary.json` and `trials.csv` that one process running
//! every trial would have written.
//!
//! Why the merge can be exact: trial i draws everything it varies from `seed + i` alone
//! ([`crate::sim::randomise`], [`crate::sim::noise`]), so a trial gives the same result in any
//! shard; and a part carries, per controller, a [`crate::sim::tally::Tally`] whose every field
//! merges exactly (counts add, extrema take the extremum, histograms add their buckets). Only
//! the solve-time histogram, a measurement of the machine, differs between two runs.
//!
//! - [`shard`]: `--shard I/N` and `--trial-range A..B` as trial ranges;
//! - [`identity`]: what makes two parts parts of one campaign (hashes of the scenario, of every
//!   set file, of the tool's version and of the options that change results);
//! - [`part`]: the part file;
//! - [`merge`]: parts into one result, refusing foreign and overlapping parts and listing the
//!   missing trials.
//!
//! `docs/campaigns.md` has the recipes and the measured costs.

pub mod identity;
pub mod merge;
pub mod part;
pub mod shard;

pub use identity::Identity;
pub use merge::{merge_parts, Merged};
pub use part::Part;
pub use shard::TrialRange;

/// A campaign's parts cannot be merged, or a shard cannot be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CampaignError {
    /// A `--shard` or `--trial-range` value that does not parse or does not fit.
    #[error("{0}")]
    Range(String),
    /// A part file that cannot be read.
    #[error("{path}: {problem}")]
    Part {
        /// The file.
        path: String,
        /// Why.
        problem: String,
    },
    /// Two parts of different campaigns.
    #[error(
        "{path} is a part of another campaign than {first}: {what} differs ({theirs} vs {ours})"
    )]
    Foreign {
        /// The part that differs.
        path: String,
        /// The first part read.
        first: String,
        /// Which component of the identity differs.
        what: String,
        /// Its value in `path`.
        theirs: String,
        /// Its value in `first`.
        ours: String,
    },
    /// Two parts that both hold some trials.
    #[error("{a} (trials {a_range}) and {b} (trials {b_range}) overlap")]
    Overlap {
        /// One part.
        a: String,
        /// Its range.
        a_range: String,
        /// The other.
        b: String,
        /// Its range.
        b_range: String,
    },
    /// Trials no part holds, under `--require-complete`.
    #[error("missing trials {0} (--require-complete)")]
    Incomplete(String),
    /// No parts given.
    #[error("no part files given (or found in the directories given)")]
    Empty,
}
