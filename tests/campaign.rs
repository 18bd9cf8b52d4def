//! Campaigns: shards of a randomised scenario, run as separate processes and merged, give the
//! single process's `summary.json` and `trials.csv` (every field but the machine's timings);
//! foreign, overlapping and missing parts are refused or reported; a bad `randomise` block is
//! refused in one line. The Slurm end-to-end run is `--ignored` (`.ci/run` starts a one-node
//! cluster with `tools/slurm-local.sh` and runs it).

mod common;

use common::{temp_dir, tubesynth_in};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Trials of the test campaign: enough for 8 shards, few enough for the default suite.
const TRIALS: &str = "9";

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/campaign_7_1.ron")
}

fn run(dir: &Path, args: &[&str]) -> String {
    let (code, out, err) = tubesynth_in(dir, args);
    assert_eq!(code, Some(0), "tubesynth {args:?}: {err}");
    out
}

/// summary.json without the fields that time the machine.
fn deterministic_summary(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: Value = serde_json::from_str(&text).unwrap();
    let map = v.as_object_mut().unwrap();
    map["run"].as_object_mut().unwrap().remove("wall_time_s");
    for (key, c) in map.iter_mut() {
        if key != "run" {
            c.as_object_mut().unwrap().remove("solve_time_ms").unwrap();
        }
    }
    v
}

/// summary.json's text with the timing lines cut: what must be byte-identical.
fn deterministic_summary_text(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("summary.json"))
        .unwrap()
        .lines()
        .scan(false, |in_timing, l| {
            let t = l.trim_start();
            let keep = if t.starts_with("\"solve_time_ms\"") {
                *in_timing = true;
                false
            } else if *in_timing {
                *in_timing = !t.starts_with('}');
                false
            } else {
                !t.starts_with("\"wall_time_s\"")
            };
            Some(keep.then(|| l.to_string()))
        })
        .flatten()
        .collect::<Vec<_>>()
        .join("\n")
}

/// trials.csv without its timing columns.
fn deterministic_trials(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("trials.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let skip: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.starts_with("solve_"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(skip.len(), 2);
    text.lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| !skip.contains(i))
                .map(|(_, c)| c)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The campaign in one process, into `dir/whole`.
fn run_whole(dir: &Path) {
    let sc = scenario();
    run(
        dir,
        &[
            "simulate",
            sc.to_str().unwrap(),
            "--trials",
            TRIALS,
            "-o",
            "whole",
        ],
    );
}

fn shards(dir: &Path, n: usize, parts: &Path) {
    let sc = scenario();
    let parts = parts.to_str().unwrap();
    for i in 0..n {
        let shard = format!("{i}/{n}");
        run(
            dir,
            &[
                "simulate",
                sc.to_str().unwrap(),
                "--trials",
                TRIALS,
                "--shard",
                &shard,
                "-o",
                parts,
            ],
        );
    }
}

#[test]
fn sharded_and_merged_equals_one_process() {
    let dir = temp_dir("campaign-eq");
    run_whole(&dir);
    let whole = dir.join("whole");
    let summary = deterministic_summary(&whole);
    // the campaign statistics are there, and consistent with the counts
    let robust = &summary["robust"];
    assert_eq!(robust["trials"], 9);
    assert_eq!(robust["collision_rate"]["events"], robust["collisions"]);
    assert!(robust["collision_rate"]["upper_95"].as_f64().unwrap() > 0.0);
    for n in [1, 3, 8] {
        let parts = dir.join(format!("parts{n}"));
        shards(&dir, n, &parts);
        let merged = dir.join(format!("merged{n}"));
        let out = run(
            &dir,
            &[
                "merge",
                parts.to_str().unwrap(),
                "-o",
                merged.to_str().unwrap(),
                "--require-complete",
            ],
        );
        assert!(
            out.contains(&format!("{n} parts, 9 of 9 trials, missing none")),
            "{out}"
        );
        assert_eq!(deterministic_summary(&merged), summary, "N = {n}");
        assert_eq!(
            deterministic_summary_text(&merged),
            deterministic_summary_text(&whole),
            "N = {n}: summary.json text"
        );
        assert_eq!(
            deterministic_trials(&merged),
            deterministic_trials(&whole),
            "N = {n}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn foreign_overlapping_and_missing_parts() {
    let dir = temp_dir("campaign-bad");
    let sc = scenario();
    let sc = sc.to_str().unwrap();
    let sim = |extra: &[&str], out: &str| {
        let mut a = vec!["simulate", sc, "--controller", "robust", "-o", out];
        a.extend_from_slice(extra);
        run(&dir, &a);
    };
    sim(&["--trials", "6", "--shard", "0/3"], "a");
    sim(&["--trials", "6", "--shard", "2/3"], "a");
    sim(&["--trials", "6", "--trial-range", "1..3"], "b");
    sim(&["--trials", "7", "--shard", "1/3"], "c");
    let merge = |args: &[&str]| {
        let mut a = vec!["merge", "-o", "m"];
        a.extend_from_slice(args);
        tubesynth_in(&dir, &a)
    };
    // missing trials 2..4: reported, and the rest merged
    let (code, out, _) = merge(&["a"]);
    assert_eq!(code, Some(0));
    assert!(
        out.contains("2 parts, 4 of 6 trials, missing 2..4 (2 trials; merged the rest)"),
        "{out}"
    );
    let s = deterministic_summary(&dir.join("m"));
    assert_eq!(s["robust"]["trials"], 4);
    assert_eq!(s["run"]["missing_trials"], serde_json::json!([[2, 4]]));
    // … or refused
    let (code, _, err) = merge(&["a", "--require-complete"]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("missing trials 2..4 (--require-complete)"),
        "{err}"
    );
    // overlapping: both named
    let (code, _, err) = merge(&["a", "b"]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("part-00000000-00000002.json (trials 0..2) and")
            && err.contains("part-00000001-00000003.json (trials 1..3) overlap"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    // foreign: another campaign's part, and what differs
    let (code, _, err) = merge(&["a", "c"]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("is a part of another campaign")
            && err.contains("the campaign's trial count differs (7 vs 6)"),
        "{err}"
    );
    // a part edited by hand, and a file that is not a part
    let part = dir.join("a/part-00000000-00000002.json");
    let text = std::fs::read_to_string(&part).unwrap();
    std::fs::write(
        dir.join("edited.json"),
        text.replace("\"trials\":6", "\"trials\":60"),
    )
    .unwrap();
    let (code, _, err) = merge(&["edited.json"]);
    assert_eq!(code, Some(1));
    assert!(
        err.contains("its campaign id does not match its identity"),
        "{err}"
    );
    std::fs::write(dir.join("junk.json"), "{\"a\": 1}").unwrap();
    let (code, _, err) = merge(&["junk.json"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("not a campaign part"), "{err}");
    // bad shard arguments
    let (code, _, err) = tubesynth_in(&dir, &["simulate", sc, "--shard", "3/3", "-o", "x"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("--shard 3/3: needs 0 ≤ I < N"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_randomise_block_is_refused_naming_the_key() {
    let dir = temp_dir("campaign-randomise");
    let text = std::fs::read_to_string(scenario()).unwrap();
    let base = scenario().parent().unwrap().to_path_buf();
    for (from, to, key) in [
        (
            "speed: Some(Uniform(13.2, 14.6))",
            "speed: Some(Uniform(14.6, 13.2))",
            "randomise.speed:",
        ),
        (
            "b_o: Uniform(1.3, 1.7)",
            "b_o: Uniform(-1.0, 1.7)",
            "randomise.obstacles.b_o:",
        ),
        (
            "count: (1, 3)",
            "count: (1, 300)",
            "randomise.obstacles.count:",
        ),
        ("sd: 0.2", "sd: -0.2", "randomise.obstacles.y_o:"),
        (
            "w_scale: Some(Uniform(0.5, 1.0))",
            "w_scale: Some(Fixed(-1.0))",
            "randomise.w_scale:",
        ),
        (
            "friction: Some(Constant(Uniform(0.5, 0.8)))",
            "friction: Some(Constant(Uniform(0.5, 1.8)))",
            "randomise.friction.Constant:",
        ),
        ("w_scale: Some(", "w_scael: Some(", "w_scael"),
    ] {
        assert!(text.contains(from), "{from}");
        let path = base.join(format!("bad_randomise_{}.ron", std::process::id()));
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let (code, _, err) = tubesynth_in(&dir, &["simulate", path.to_str().unwrap(), "-o", "x"]);
        let _ = std::fs::remove_file(&path);
        assert_eq!(code, Some(1), "{to}");
        assert!(err.contains(key), "{to}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
    assert!(!dir.join("x").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The end-to-end run on a real batch engine: an 8-task Slurm array job, each task one shard,
/// then `merge`, compared with the single-process run. Needs `sbatch` on the PATH and a running
/// cluster (`eval "$(tools/slurm-local.sh start)"`).
#[test]
#[ignore]
fn slurm_array_job_merges_to_the_single_process_run() {
    let dir = temp_dir("campaign-slurm");
    let exe = env!("CARGO_BIN_EXE_tubesynth");
    let sc = scenario();
    let job = dir.join("job.sh");
    std::fs::write(
        &job,
        format!(
            "#!/bin/sh\n#SBATCH --array=0-7\n#SBATCH --cpus-per-task=1\n#SBATCH --output={d}/slurm-%A_%a.out\n\
             export RAYON_NUM_THREADS=1\n\
             exec {exe} simulate {sc} --trials {TRIALS} --shard \"$SLURM_ARRAY_TASK_ID/8\" -o {d}/parts\n",
            d = dir.display(),
            sc = sc.display()
        ),
    )
    .unwrap();
    let status = std::process::Command::new("sbatch")
        .args(["--wait", job.to_str().unwrap()])
        .current_dir(&dir)
        .status()
        .expect("sbatch on the PATH (apt-get install slurm-wlm; tools/slurm-local.sh start)");
    assert!(status.success(), "sbatch --wait: {status}");
    let parts = std::fs::read_dir(dir.join("parts")).unwrap().count();
    assert_eq!(parts, 8);
    run(
        &dir,
        &["merge", "parts", "-o", "merged", "--require-complete"],
    );
    run_whole(&dir);
    assert_eq!(
        deterministic_summary_text(&dir.join("merged")),
        deterministic_summary_text(&dir.join("whole"))
    );
    assert_eq!(
        deterministic_trials(&dir.join("merged")),
        deterministic_trials(&dir.join("whole"))
    );
    let _ = std::fs::remove_dir_all(&dir);
}
