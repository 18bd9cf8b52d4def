//! `simulate` and `merge`: the closed-loop campaign of `tubesynth simulate` (a whole scenario,
//! or one shard of it) and the merge of its parts, returning the summary as a dict. They run
//! the CLI's own code (the argument parsing included), so a shard written here merges with
//! shards written by the binary on a cluster, and a Dask or notebook driver gets exactly what
//! `summary.json` holds.

use crate::errors::CampaignError;
use clap::Parser;
use pyo3::prelude::*;
use std::path::PathBuf;
use tubesynth::campaign::merge::{merge_parts, part_paths};
use tubesynth::campaign::Part;
use tubesynth::cli::{Cli, Command};
use tubesynth::sim::report::summary_json;

/// A JSON text as Python objects.
fn loads(py: Python<'_>, text: &str) -> PyResult<Py<PyAny>> {
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

fn error(e: impl std::fmt::Display) -> PyErr {
    CampaignError::new_err(e.to_string())
}

/// Run a scenario, or shard `shard` ("I/N") or trials `trial_range` ("A..B") of it. Returns
/// the summary: `summary.json`'s dict, or for a shard the same dict for its trials with the
/// key `"part"` (the part file's path) added.
#[pyfunction]
#[pyo3(signature = (scenario, shard = None, out = None, *, trials = None, trial_range = None, controller = None, set = None, monitor_restart = false))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    scenario: PathBuf,
    shard: Option<String>,
    out: Option<PathBuf>,
    trials: Option<usize>,
    trial_range: Option<String>,
    controller: Option<String>,
    set: Option<PathBuf>,
    monitor_restart: bool,
) -> PyResult<Py<PyAny>> {
    let mut argv: Vec<String> = vec!["tubesynth".into(), "simulate".into()];
    argv.push(scenario.display().to_string());
    let mut opt = |flag: &str, v: Option<String>| {
        if let Some(v) = v {
            argv.push(flag.into());
            argv.push(v);
        }
    };
    opt("--shard", shard);
    opt("--trial-range", trial_range);
    opt("-o", out.map(|p| p.display().to_string()));
    opt("--trials", trials.map(|n| n.to_string()));
    opt("--controller", controller);
    opt("--set", set.map(|p| p.display().to_string()));
    if monitor_restart {
        argv.push("--monitor-restart".into());
    }
    let cli = Cli::try_parse_from(&argv)
        .map_err(|e| crate::errors::input(e.to_string().trim().to_string()))?;
    let Some(Command::Simulate(args)) = cli.command else {
        unreachable!("the arguments name `simulate`")
    };
    let sharded = args.shard.is_some() || args.trial_range.is_some();
    let path = py
        .detach(|| tubesynth::cli::simulate::run(args, &mut std::io::sink()))
        .map_err(error)?;
    if !sharded {
        let text = std::fs::read_to_string(path.join("summary.json")).map_err(error)?;
        return loads(py, &text);
    }
    let part = Part::read(&path).map_err(error)?;
    let text = summary_json(&part.run, &part.tallies).map_err(error)?;
    let summary = loads(py, &text)?;
    summary
        .bind(py)
        .set_item("part", path.display().to_string())?;
    Ok(summary)
}

/// Merge part files (or directories of them) into the campaign's summary dict; with `out`,
/// also write `summary.json` and `trials.csv` there. The dict has the key `"table"`, the line
/// `tubesynth merge` prints.
#[pyfunction]
#[pyo3(signature = (parts, out = None, *, require_complete = false))]
pub fn merge(
    py: Python<'_>,
    parts: Vec<PathBuf>,
    out: Option<PathBuf>,
    require_complete: bool,
) -> PyResult<Py<PyAny>> {
    let merged = py
        .detach(|| {
            let paths = part_paths(&parts)?;
            let m = merge_parts(&paths, require_complete)?;
            if let Some(dir) = &out {
                m.write(dir)?;
            }
            Ok::<_, tubesynth::campaign::CampaignError>(m)
        })
        .map_err(error)?;
    let text = summary_json(&merged.run, &merged.tallies).map_err(error)?;
    let summary = loads(py, &text)?;
    summary.bind(py).set_item("table", merged.table())?;
    Ok(summary)
}
