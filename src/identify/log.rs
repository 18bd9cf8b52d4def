//! Driving logs (docs/logs.md): CSV with a header row, one row per sample.
//!
//! Columns: `t` (s); the states `vy_p, vx_p, yaw_rate, e_psi, e_y, s` in the model's
//! coordinates (SPEC §1); the inputs `beta_xf, beta_yf, beta_r`, each the command applied from
//! this row's time to the next; optionally `trial` (text) and `psi_dot_d`, the road heading rate
//! (rad/s, 0 when absent: a straight road), and `mu_hat`, the friction estimate a scheduler read
//! (used to assign samples to the members of a family). Any other column is ignored and listed.
//!
//! **Trials and segments.** A trial is a run of consecutive rows with the same `trial` label (the
//! whole file without the column). Within a trial, t increases by the sampling period; a jump by
//! a whole number k ≥ 2 of periods (missing rows) ends a *segment*, and no residual spans two
//! segments. The period is the vehicle file's Ts, or Ts/n for an integer n: such a log is
//! decimated to Ts, but only where every input is held over each tube step (all n rows of a step
//! carry the same command, at one phase for the whole segment); otherwise it is refused.
//!
//! **Bad data.** An unparsable or non-finite number, or a t that does not increase, is refused
//! with the file, line and column; with `skip_bad_rows` the row is dropped and ends the segment
//! instead, and is counted.

use super::IdentifyError;
use crate::vehicle::{INPUT_NAMES, STATE_NAMES};
use rayon::prelude::*;
use std::path::Path;

/// Two times are one period apart when they differ by it to within this fraction of the period
/// (logs print t with a few digits: at 20 Hz, 1e-4 s is 0.2 %).
pub const TIME_TOL: f64 = 0.01;

/// Two commands are the same when they differ by at most this much (relative, with 1 added):
/// a held input printed twice with the same digits.
pub const HOLD_TOL: f64 = 1e-9;

/// One row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// The measured state ξ.
    pub xi: [f64; 6],
    /// The command u applied until the next row.
    pub u: [f64; 3],
    /// The road heading rate ψ̇_d, rad/s.
    pub psi_dot_d: f64,
    /// The friction estimate μ̂ a scheduler read (NaN without a `mu_hat` column).
    pub mu_hat: f64,
}

/// Consecutive tube steps: sample j is `rows[first + j·step]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Segment {
    /// Its first row.
    pub first: usize,
    /// Rows per tube step (the decimation factor).
    pub step: usize,
    /// Tube-step samples.
    pub count: usize,
}

impl Segment {
    /// The index in `rows` of sample `j`.
    pub fn row(&self, j: usize) -> usize {
        self.first + j * self.step
    }
}

/// A trial of one log.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Its label (the file's name without a `trial` column).
    pub label: String,
    /// The log it comes from (index into [`Logs::files`]).
    pub file: usize,
    /// Its segments.
    pub segments: Vec<Segment>,
}

/// What one log held.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LogSummary {
    /// The path as given.
    pub file: String,
    /// Trials.
    pub trials: usize,
    /// Data rows.
    pub rows: usize,
    /// Splits: segment ends inside a trial (gaps in t, and dropped bad rows).
    pub splits: usize,
    /// Rows dropped by `skip_bad_rows`.
    pub bad_rows: usize,
    /// Rows per tube step (1: sampled at Ts).
    pub decimation: usize,
    /// Columns that were not used.
    pub ignored_columns: Vec<String>,
}

/// Every log, parsed.
#[derive(Debug, Clone, PartialEq)]
pub struct Logs {
    /// Per file, its rows.
    pub rows: Vec<Vec<Sample>>,
    /// Every trial of every file.
    pub trials: Vec<Trial>,
    /// Per file, what it held (filled in further by the residuals).
    pub files: Vec<LogSummary>,
}

/// How to read the logs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogSettings {
    /// The vehicle file's Ts, s.
    pub ts: f64,
    /// Turn bad rows into counted splits instead of refusing the log.
    pub skip_bad_rows: bool,
}

/// One parsed log: its rows, its trials (label, segments) and its summary.
pub type ParsedLog = (Vec<Sample>, Vec<(String, Vec<Segment>)>, LogSummary);

/// Read every log (in parallel); the first error of any file is returned.
pub fn read_logs(paths: &[&Path], settings: &LogSettings) -> Result<Logs, IdentifyError> {
    let parsed: Vec<ParsedLog> = paths
        .par_iter()
        .map(|p| {
            let name = p.display().to_string();
            let text = std::fs::read(p).map_err(|e| IdentifyError::Io {
                file: name.clone(),
                message: e.to_string(),
            })?;
            parse_log(&name, &text, settings)
        })
        .collect::<Result<_, _>>()?;
    let mut logs = Logs {
        rows: Vec::new(),
        trials: Vec::new(),
        files: Vec::new(),
    };
    for (file, (rows, trials, summary)) in parsed.into_iter().enumerate() {
        logs.rows.push(rows);
        logs.files.push(summary);
        logs.trials
            .extend(trials.into_iter().map(|(label, segments)| Trial {
                label,
                file,
                segments,
            }));
    }
    Ok(logs)
}

/// Where each needed column is.
struct Columns {
    t: usize,
    xi: [usize; 6],
    u: [usize; 3],
    trial: Option<usize>,
    psi: Option<usize>,
    mu_hat: Option<usize>,
    names: Vec<String>,
}

fn columns(file: &str, header: &csv::ByteRecord) -> Result<(Columns, Vec<String>), IdentifyError> {
    let names: Vec<String> = header
        .iter()
        .map(|h| String::from_utf8_lossy(h).trim().to_string())
        .collect();
    let find = |c: &str| names.iter().position(|n| n == c);
    let need = |c: &str| {
        find(c).ok_or_else(|| IdentifyError::File {
            file: file.into(),
            problem: format!(
                "missing column `{c}` (a log needs t, {}, {})",
                STATE_NAMES.join(", "),
                INPUT_NAMES.join(", ")
            ),
        })
    };
    let t = need("t")?;
    let mut xi = [0; 6];
    for (i, s) in STATE_NAMES.iter().enumerate() {
        xi[i] = need(s)?;
    }
    let mut u = [0; 3];
    for (j, s) in INPUT_NAMES.iter().enumerate() {
        u[j] = need(s)?;
    }
    let used: Vec<&str> = ["t", "trial", "psi_dot_d", "mu_hat"]
        .into_iter()
        .chain(STATE_NAMES)
        .chain(INPUT_NAMES)
        .collect();
    let ignored = names
        .iter()
        .filter(|n| !used.contains(&n.as_str()))
        .cloned()
        .collect();
    Ok((
        Columns {
            t,
            xi,
            u,
            trial: find("trial"),
            psi: find("psi_dot_d"),
            mu_hat: find("mu_hat"),
            names,
        },
        ignored,
    ))
}

/// One row as read: the sample, or why it is bad (column, problem).
enum Read {
    Good(Sample),
    Bad(String, String),
}

fn read_row(c: &Columns, r: &csv::ByteRecord) -> Read {
    let num = |i: usize| -> Result<f64, (String, String)> {
        let raw = r.get(i).unwrap_or(b"");
        let text = std::str::from_utf8(raw).map_err(|_| (i, "is not UTF-8".to_string()));
        let parsed = text.and_then(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| (i, format!("`{s}` is not a number")))
        });
        match parsed {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(v) => Err((i, format!("is {v}, not a finite number"))),
            Err(e) => Err(e),
        }
        .map_err(|(i, p)| (c.names[i].clone(), p))
    };
    let sample = (|| {
        let t = num(c.t)?;
        let mut xi = [0.0; 6];
        for (x, &i) in xi.iter_mut().zip(&c.xi) {
            *x = num(i)?;
        }
        let mut u = [0.0; 3];
        for (x, &i) in u.iter_mut().zip(&c.u) {
            *x = num(i)?;
        }
        let psi_dot_d = c.psi.map(num).transpose()?.unwrap_or(0.0);
        let mu_hat = c.mu_hat.map(num).transpose()?.unwrap_or(f64::NAN);
        Ok(Sample {
            t,
            xi,
            u,
            psi_dot_d,
            mu_hat,
        })
    })();
    match sample {
        Ok(s) => Read::Good(s),
        Err((col, problem)) => Read::Bad(col, problem),
    }
}

/// A row of a chunk: its line, what was read, and its trial label (an index into the chunk's
/// label table).
struct ChunkRow {
    line: u64,
    read: Read,
    label: u32,
}

/// The rows of one chunk of the body (whole lines), and its distinct labels in order.
type Chunk = (Vec<ChunkRow>, Vec<Vec<u8>>);

/// Parse the lines of `body`, the first of which is line `first_line` of the file.
fn parse_chunk(
    file: &str,
    body: &[u8],
    first_line: u64,
    c: &Columns,
) -> Result<Chunk, IdentifyError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(false)
        .from_reader(body);
    let mut record = csv::ByteRecord::new();
    let (mut rows, mut labels) = (Vec::with_capacity(body.len() / 96), Vec::<Vec<u8>>::new());
    loop {
        match reader.read_byte_record(&mut record) {
            Ok(true) => {}
            Ok(false) => break,
            Err(e) => {
                let line = e
                    .position()
                    .map_or(first_line, |p| first_line + p.line() - 1);
                return Err(IdentifyError::Row {
                    file: file.into(),
                    line,
                    problem: match e.kind() {
                        csv::ErrorKind::UnequalLengths {
                            len, expected_len, ..
                        } => format!("has {len} fields, the header has {expected_len}"),
                        _ => e.to_string(),
                    },
                });
            }
        }
        let line = record
            .position()
            .map_or(first_line, |p| first_line + p.line() - 1);
        let label = c.trial.map_or(&b""[..], |i| record.get(i).unwrap_or(b""));
        if labels
            .last()
            .is_none_or(|l: &Vec<u8>| l.as_slice() != label)
        {
            labels.push(label.to_vec());
        }
        rows.push(ChunkRow {
            line,
            read: read_row(c, &record),
            label: (labels.len() - 1) as u32,
        });
    }
    Ok((rows, labels))
}

/// Cut the body into about `n` pieces of whole lines, with the file line each starts at (the
/// body starts at line 2). A body with quotes is one piece: a quoted field may hold a newline.
fn pieces(body: &[u8], n: usize) -> Vec<(&[u8], u64)> {
    if n <= 1 || body.len() < 1 << 16 || body.contains(&b'"') {
        return vec![(body, 2)];
    }
    let mut cuts = vec![0];
    for k in 1..n {
        let at = body.len() * k / n;
        let next = body[at..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(body.len(), |p| at + p + 1);
        if next > *cuts.last().expect("one cut") && next < body.len() {
            cuts.push(next);
        }
    }
    cuts.push(body.len());
    let spans: Vec<&[u8]> = cuts.windows(2).map(|w| &body[w[0]..w[1]]).collect();
    let newlines: Vec<u64> = spans
        .par_iter()
        .map(|s| s.iter().filter(|&&b| b == b'\n').count() as u64)
        .collect();
    let mut line = 2;
    spans
        .into_iter()
        .zip(newlines)
        .map(|(s, nl)| {
            let first = line;
            line += nl;
            (s, first)
        })
        .collect()
}

/// A stretch of good rows of one trial without a break: (first row, one past the last).
type Run = (usize, usize);

/// Parse one log's bytes: its rows, its trials (label, segments) and its summary.
pub fn parse_log(
    file: &str,
    text: &[u8],
    settings: &LogSettings,
) -> Result<ParsedLog, IdentifyError> {
    let header_end = text
        .iter()
        .position(|&b| b == b'\n')
        .map_or(text.len(), |p| p + 1);
    let header = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_reader(&text[..header_end])
        .byte_headers()
        .map_err(|e| IdentifyError::File {
            file: file.into(),
            problem: format!("the header row: {e}"),
        })?
        .clone();
    let (cols, ignored_columns) = columns(file, &header)?;
    // the lines in parallel, then the trials in order
    let chunks: Vec<Chunk> = pieces(&text[header_end..], 4 * rayon::current_num_threads())
        .into_par_iter()
        .map(|(body, first)| parse_chunk(file, body, first, &cols))
        .collect::<Result<_, _>>()?;
    let n_rows: usize = chunks.iter().map(|c| c.0.len()).sum();
    let mut rows: Vec<Sample> = Vec::with_capacity(n_rows);
    let mut lines: Vec<u64> = Vec::with_capacity(n_rows);
    // trials as (label, runs of rows without a break)
    let mut trials: Vec<(String, Vec<Run>)> = Vec::new();
    let mut label: Option<&[u8]> = None;
    let mut open = false; // the last run of the last trial may still grow
    let mut bad_rows = 0usize;
    let default_label = Path::new(file)
        .file_stem()
        .map_or(file.to_string(), |s| s.to_string_lossy().into_owned());
    for (chunk_rows, labels) in &chunks {
        for r in chunk_rows {
            let bad = |column: String, problem: String| IdentifyError::Data {
                file: file.into(),
                line: r.line,
                column,
                problem,
            };
            let sample = match &r.read {
                Read::Good(s) => *s,
                Read::Bad(..) if settings.skip_bad_rows => {
                    bad_rows += 1;
                    open = false;
                    continue;
                }
                Read::Bad(col, problem) => return Err(bad(col.clone(), problem.clone())),
            };
            let this_label = labels[r.label as usize].as_slice();
            if trials.is_empty() || Some(this_label) != label {
                label = Some(this_label);
                let name = if cols.trial.is_some() {
                    String::from_utf8_lossy(this_label).into_owned()
                } else {
                    default_label.clone()
                };
                trials.push((name, Vec::new()));
                open = false;
            } else if open {
                let last = rows[rows.len() - 1].t;
                // t is finite here: a plain comparison
                if sample.t <= last {
                    let problem =
                        format!("t = {} does not increase (previous row {last})", sample.t);
                    if !settings.skip_bad_rows {
                        return Err(bad("t".into(), problem));
                    }
                    bad_rows += 1;
                    open = false;
                    continue;
                }
            }
            let runs = &mut trials.last_mut().expect("a trial is open").1;
            if open {
                runs.last_mut().expect("an open run").1 += 1;
            } else {
                runs.push((rows.len(), rows.len() + 1));
                open = true;
            }
            rows.push(sample);
            lines.push(r.line);
        }
    }
    if rows.is_empty() {
        return Err(IdentifyError::File {
            file: file.into(),
            problem: "the log has no data rows".into(),
        });
    }
    let step = decimation(file, &rows, &lines, &trials, settings.ts)?;
    let period = settings.ts / step as f64;
    let mut splits = bad_rows;
    let mut out = Vec::with_capacity(trials.len());
    for (name, runs) in trials {
        let mut segments = Vec::new();
        for (a, b) in runs {
            // cut each run at its gaps
            let mut start = a;
            for i in a + 1..b {
                let k = periods(rows[i].t - rows[i - 1].t, period).ok_or_else(|| {
                    IdentifyError::Row {
                        file: file.into(),
                        line: lines[i],
                        problem: format!(
                            "t jumps by {} s, not a whole number of the sampling period {period} s \
                             (the vehicle file's Ts is {} s)",
                            rows[i].t - rows[i - 1].t,
                            settings.ts
                        ),
                    }
                })?;
                if k > 1 {
                    segments.extend(held(file, &rows, &lines, (start, i), step)?);
                    splits += 1;
                    start = i;
                }
            }
            segments.extend(held(file, &rows, &lines, (start, b), step)?);
        }
        out.push((name, segments));
    }
    let summary = LogSummary {
        file: file.into(),
        trials: out.len(),
        rows: rows.len(),
        splits,
        bad_rows,
        decimation: step,
        ignored_columns,
    };
    Ok((rows, out, summary))
}

/// How many periods `dt` is, when it is a whole number of them (≥ 1).
fn periods(dt: f64, period: f64) -> Option<usize> {
    let k = (dt / period).round();
    (k >= 1.0 && (dt - k * period).abs() <= TIME_TOL * period).then_some(k as usize)
}

/// Rows per tube step: Ts over the log's period, which must be Ts/n for a whole n ≥ 1. The period
/// is the median spacing of consecutive rows within runs.
fn decimation(
    file: &str,
    rows: &[Sample],
    lines: &[u64],
    trials: &[(String, Vec<Run>)],
    ts: f64,
) -> Result<usize, IdentifyError> {
    let mut dts: Vec<(f64, usize)> = trials
        .iter()
        .flat_map(|(_, runs)| runs.iter())
        .flat_map(|&(a, b)| (a + 1..b).map(|i| (rows[i].t - rows[i - 1].t, i)))
        .collect();
    if dts.is_empty() {
        return Ok(1);
    }
    let mid = dts.len() / 2;
    dts.select_nth_unstable_by(mid, |x, y| x.0.total_cmp(&y.0));
    let (median, at) = dts[mid];
    let n = (ts / median).round();
    if n >= 1.0 && (ts / n - median).abs() <= TIME_TOL * ts / n {
        return Ok(n as usize);
    }
    Err(IdentifyError::Row {
        file: file.into(),
        line: lines[at],
        problem: format!(
            "rows are {} s apart: the vehicle file's Ts is {ts} s, and a log must be sampled at \
             Ts or an integer factor faster",
            (median * 1e9).round() / 1e9
        ),
    })
}

fn same(a: &[f64; 3], b: &[f64; 3]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= HOLD_TOL * (1.0 + x.abs().max(y.abs())))
}

/// The segment of rows `a..b` (gap-free, at the log's period) at Ts: every row (step 1), or
/// every `step`-th row from the phase at which the input is held over every tube step.
fn held(
    file: &str,
    rows: &[Sample],
    lines: &[u64],
    (a, b): Run,
    step: usize,
) -> Result<Option<Segment>, IdentifyError> {
    let len = b - a;
    if step == 1 {
        return Ok((len > 0).then_some(Segment {
            first: a,
            step,
            count: len,
        }));
    }
    // the first row, per phase, whose input differs from its tube step's first row
    let offender = |phase: usize| {
        (a + phase..b).find(|&i| {
            !same(
                &rows[i].u,
                &rows[a + phase + (i - a - phase) / step * step].u,
            )
        })
    };
    let mut first_bad = None;
    for phase in 0..step.min(len) {
        match offender(phase) {
            None => {
                let count = (len - phase - 1) / step + 1;
                return Ok(Some(Segment {
                    first: a + phase,
                    step,
                    count,
                }));
            }
            Some(i) => {
                first_bad.get_or_insert(i);
            }
        }
    }
    match first_bad {
        None => Ok(None),
        Some(i) => Err(IdentifyError::Row {
            file: file.into(),
            line: lines[i],
            problem: format!(
                "the log is sampled {step}× faster than Ts, and the inputs change within a tube \
                 step: decimation needs them held over each Ts"
            ),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log(rows: &[&str]) -> String {
        let mut s =
            String::from("t,vy_p,vx_p,yaw_rate,e_psi,e_y,s,beta_xf,beta_yf,beta_r,trial,speed\n");
        for r in rows {
            s += r;
            s.push('\n');
        }
        s
    }

    fn settings(ts: f64) -> LogSettings {
        LogSettings {
            ts,
            skip_bad_rows: false,
        }
    }

    #[test]
    fn trials_gaps_and_ignored_columns() {
        let text = log(&[
            "0.0,0,13,0,0,0,0,0,0,0,a,1",
            "0.05,0,13,0,0,0,0.65,0,0,0,a,1",
            "0.10,0,13,0,0,0,1.3,0,0,0,a,1",
            "0.20,0,13,0,0,0,2.6,0,0,0,a,1",
            "0.25,0,13,0,0,0,3.25,0,0,0,a,1",
            "0.0,0,13,0,0,0,0,0,0,0,b,1",
            "0.05,0,13,0,0,0,0.65,0,0,0,b,1",
        ]);
        let (rows, trials, summary) = parse_log("x.csv", text.as_bytes(), &settings(0.05)).unwrap();
        assert_eq!(rows.len(), 7);
        assert_eq!(trials.len(), 2);
        assert_eq!(
            trials[0].1.len(),
            2,
            "the missing row at t = 0.15 splits trial a"
        );
        assert_eq!(summary.splits, 1);
        assert_eq!(summary.ignored_columns, vec!["speed".to_string()]);
        assert_eq!(trials[1].0, "b");
    }

    #[test]
    fn a_faster_log_is_decimated_where_the_input_is_held() {
        // 100 Hz rows, Ts = 50 ms: pairs of rows share a command, starting at the second row
        let mut rows = Vec::new();
        for i in 0..9 {
            let u = (i + 1) / 2; // rows 1,2 share u=1, rows 3,4 share u=2 …
            rows.push(format!(
                "{},0,13,0,0,0,0,{},0,0,a,0",
                i as f64 * 0.01,
                u as f64 * 0.1
            ));
        }
        let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
        let (_, trials, summary) =
            parse_log("f.csv", log(&refs).as_bytes(), &settings(0.02)).unwrap();
        assert_eq!(summary.decimation, 2);
        let seg = trials[0].1[0];
        assert_eq!((seg.first, seg.step, seg.count), (1, 2, 4));
        // a command that changes mid-step is refused, naming the line
        rows[4] = "0.04,0,13,0,0,0,0,0.9,0,0,a,0".into();
        rows[1] = "0.01,0,13,0,0,0,0,0.7,0,0,a,0".into();
        let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
        let e = parse_log("f.csv", log(&refs).as_bytes(), &settings(0.02)).unwrap_err();
        assert!(e.to_string().starts_with("f.csv: line "), "{e}");
        assert!(e.to_string().contains("held over each Ts"), "{e}");
    }

    #[test]
    fn bad_rows_are_refused_or_become_splits() {
        let text = log(&[
            "0.0,0,13,0,0,0,0,0,0,0,a,1",
            "0.05,0,13,NaN,0,0,0.65,0,0,0,a,1",
            "0.10,0,13,0,0,0,1.3,0,0,0,a,1",
            "0.10,0,13,0,0,0,1.3,0,0,0,a,1",
            "0.15,0,13,0,0,0,1.3,0,0,0,a,1",
        ]);
        let e = parse_log("b.csv", text.as_bytes(), &settings(0.05)).unwrap_err();
        assert_eq!(
            e.to_string(),
            "b.csv: line 3, column yaw_rate: is NaN, not a finite number"
        );
        let skip = LogSettings {
            ts: 0.05,
            skip_bad_rows: true,
        };
        let (rows, trials, summary) = parse_log("b.csv", text.as_bytes(), &skip).unwrap();
        assert_eq!((rows.len(), summary.bad_rows, summary.splits), (3, 2, 2));
        assert_eq!(trials[0].1.len(), 3);
    }
}
