//! Per-state statistics of the residuals, their biases (the paper's Remark 4.1) and the most
//! correlated pair of states.

use super::fit::moments;
use crate::vehicle::STATE_NAMES;
use rayon::prelude::*;
use serde::Serialize;

/// Where a residual was taken.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Location {
    /// The log.
    pub file: String,
    /// The trial's label.
    pub trial: String,
    /// Time since the trial's first row, s.
    pub t: f64,
}

/// One state's residual statistics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StateStats {
    /// The state.
    pub state: &'static str,
    /// Mean (the bias of Remark 4.1).
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
    /// max |e|.
    pub max_abs: f64,
    /// Where max |e| was reached.
    pub max_at: Option<Location>,
    /// 99th percentile of |e| (nearest rank).
    pub p99: f64,
    /// 99.9th percentile of |e| (nearest rank).
    pub p999: f64,
    /// The half-width a box centred on the mean would need: max |e − mean|.
    pub centred_half_width: f64,
    /// How much smaller than max |e| that is, as a fraction (0: none).
    pub centring_gain: f64,
}

/// The statistics of the residuals `use_`; `locate` names a residual's place.
pub fn state_stats(
    e: &[[f64; 6]],
    use_: &[usize],
    locate: &(dyn Fn(usize) -> Location + Sync),
) -> Vec<StateStats> {
    let (mean, cov) = moments(e, use_);
    (0..6)
        .into_par_iter()
        .map(|i| {
            let mut a: Vec<f64> = use_.iter().map(|&k| e[k][i].abs()).collect();
            let (mut max_abs, mut at, mut centred) = (0.0f64, None, 0.0f64);
            for &k in use_ {
                if e[k][i].abs() > max_abs || at.is_none() {
                    max_abs = e[k][i].abs();
                    at = Some(k);
                }
                centred = centred.max((e[k][i] - mean[i]).abs());
            }
            StateStats {
                state: STATE_NAMES[i],
                mean: mean[i],
                std: cov[(i, i)].sqrt(),
                max_abs,
                max_at: at.map(locate),
                p99: percentile(&mut a, 0.99),
                p999: percentile(&mut a, 0.999),
                centred_half_width: centred,
                centring_gain: if max_abs > 0.0 {
                    1.0 - centred / max_abs
                } else {
                    0.0
                },
            }
        })
        .collect()
}

/// The nearest-rank percentile q of `xs` (reordered in place; 0 when empty).
pub fn percentile(xs: &mut [f64], q: f64) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    let rank = ((q * xs.len() as f64).ceil() as usize).clamp(1, xs.len());
    *xs.select_nth_unstable_by(rank - 1, f64::total_cmp).1
}

/// The most correlated pair of states (i < j) and their correlation.
pub fn most_correlated(e: &[[f64; 6]], use_: &[usize]) -> (usize, usize, f64) {
    let (_, cov) = moments(e, use_);
    let mut best = (0, 1, 0.0f64);
    for i in 0..6 {
        for j in i + 1..6 {
            let d = (cov[(i, i)] * cov[(j, j)]).sqrt();
            let r = if d > 0.0 { cov[(i, j)] / d } else { 0.0 };
            if r.abs() > best.2.abs() {
                best = (i, j, r);
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let mut xs: Vec<f64> = (1..=1000).map(f64::from).collect();
        assert_eq!(percentile(&mut xs, 0.99), 990.0);
        assert_eq!(percentile(&mut xs, 0.999), 999.0);
        assert_eq!(percentile(&mut [], 0.5), 0.0);
    }
}
