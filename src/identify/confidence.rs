//! What a W fitted to N samples says about the next one: the scenario approach (SPEC §15).
//!
//! Fitting w_i = max_k |(T⁻¹e_k)_i| is a convex scenario program in the d = 6 scales (the basis T
//! fixed beforehand). If the N samples are independent and identically distributed, Campi &
//! Garatti (2008) give, for the violation probability V = P(a new sample ∉ W),
//!
//! ```text
//! P(V > ε) ≤ Σ_{i<d} C(N, i) ε^i (1 − ε)^{N−i},
//! ```
//!
//! and with k samples discarded by any rule that leaves them outside the final W (Campi &
//! Garatti 2011), P(V > ε) ≤ C(k+d−1, k) Σ_{i<k+d} C(N, i) ε^i (1 − ε)^{N−i}. The ε reported is
//! the smallest for which the right-hand side is ≤ β: then P(e ∉ W) ≤ ε with confidence 1 − β.
//! For d = 1, k = 0 it is ε = 1 − β^{1/N}.
//!
//! **Correlation.** Residuals of one trial are not independent (the same manoeuvre, the same
//! tyre state), so the theorem is applied to units that are:
//! * *trials*: a trial violates W when any of its residuals does; with independent trials, ε
//!   bounds the probability that a new trial has any residual outside W, hence also that a new
//!   residual is outside;
//! * *thinned residuals*: every L-th residual of each trial, L the lag at which every state's
//!   within-trial autocorrelation has fallen below [`DECORRELATION`]; this assumes residuals L
//!   steps apart independent, which small correlation does not prove.
//!
//! W is fitted on every training residual, a superset of either unit's samples, so it contains
//! the W the theorem is about and its violation probability is no larger.

/// The autocorrelation below which residuals are taken as decorrelated.
pub const DECORRELATION: f64 = 0.05;
/// The longest lag searched for.
pub const MAX_LAG: usize = 200;

/// ln P(Bin(n, ε) ≤ m), summed in log space.
fn ln_binomial_cdf(n: usize, m: usize, eps: f64) -> f64 {
    if eps <= 0.0 {
        return 0.0;
    }
    if eps >= 1.0 {
        return if m >= n { 0.0 } else { f64::NEG_INFINITY };
    }
    let (le, l1) = (eps.ln(), (-eps).ln_1p());
    let mut term = n as f64 * l1; // ln C(n,0) ε^0 (1−ε)^n
    let mut total = term;
    for i in 0..m.min(n) {
        term += ((n - i) as f64 / (i + 1) as f64).ln() + le - l1;
        let (hi, lo) = if term > total {
            (term, total)
        } else {
            (total, term)
        };
        total = hi + (lo - hi).exp().ln_1p();
    }
    total
}

/// ln C(n, k) for k ≤ n.
fn ln_choose(n: usize, k: usize) -> f64 {
    (0..k.min(n - k))
        .map(|i| ((n - i) as f64 / (i + 1) as f64).ln())
        .sum()
}

/// The smallest ε with C(k+d−1, k) P(Bin(n, ε) ≤ k+d−1) ≤ β: P(V > ε) ≤ β for a scenario
/// program with d support constraints on n samples, k of them discarded. `None` when n ≤ k + d − 1
/// (too few samples for any bound below 1).
pub fn scenario_epsilon(n: usize, d: usize, k: usize, beta: f64) -> Option<f64> {
    let m = k + d - 1;
    if n <= m || !(beta > 0.0 && beta < 1.0) {
        return None;
    }
    let lead = ln_choose(k + d - 1, k);
    let excess = |eps: f64| lead + ln_binomial_cdf(n, m, eps) - beta.ln();
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if excess(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi {
            break;
        }
    }
    Some(hi)
}

/// The decorrelation lag of residuals grouped in trials: the smallest L ≥ 1 at which every
/// state's pooled within-trial autocorrelation is below [`DECORRELATION`] in magnitude (`None`
/// when it is not within [`MAX_LAG`] steps).
pub fn decorrelation_lag(
    e: &[[f64; 6]],
    ranges: &[(usize, usize)],
    use_trial: &[bool],
) -> Option<usize> {
    use rayon::prelude::*;
    let trials: Vec<(usize, usize)> = ranges
        .iter()
        .zip(use_trial)
        .filter(|(_, u)| **u)
        .map(|(r, _)| *r)
        .collect();
    let n: usize = trials.iter().map(|(a, b)| b - a).sum();
    if n < 2 {
        return Some(1);
    }
    let mean: [f64; 6] = std::array::from_fn(|i| {
        trials
            .iter()
            .flat_map(|&(a, b)| e[a..b].iter())
            .map(|x| x[i])
            .sum::<f64>()
            / n as f64
    });
    let var: [f64; 6] = std::array::from_fn(|i| {
        trials
            .iter()
            .flat_map(|&(a, b)| e[a..b].iter())
            .map(|x| (x[i] - mean[i]).powi(2))
            .sum::<f64>()
            / n as f64
    });
    let rho = |lag: usize| -> f64 {
        (0..6)
            .into_par_iter()
            .filter(|&i| var[i] > 0.0)
            .map(|i| {
                let (mut s, mut c) = (0.0, 0usize);
                for &(a, b) in &trials {
                    for k in a..b.saturating_sub(lag) {
                        s += (e[k][i] - mean[i]) * (e[k + lag][i] - mean[i]);
                        c += 1;
                    }
                }
                if c == 0 {
                    0.0
                } else {
                    (s / c as f64 / var[i]).abs()
                }
            })
            .reduce(|| 0.0, f64::max)
    };
    (1..=MAX_LAG).find(|&l| rho(l) < DECORRELATION)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_support_constraint_without_discards_is_the_closed_form() {
        for (n, beta) in [(10usize, 0.05), (47, 1e-3), (1000, 1e-6), (200_000, 1e-9)] {
            let eps = scenario_epsilon(n, 1, 0, beta).unwrap();
            let exact = 1.0 - beta.powf(1.0 / n as f64);
            assert!((eps - exact).abs() <= 1e-9 * exact, "{n}: {eps} vs {exact}");
        }
        assert_eq!(scenario_epsilon(5, 6, 0, 0.01), None);
    }

    #[test]
    fn two_support_constraints_match_the_two_term_sum() {
        // β = (1 − ε)^N + N ε (1 − ε)^{N−1} at the reported ε
        let (n, beta) = (300usize, 1e-3);
        let eps = scenario_epsilon(n, 2, 0, beta).unwrap();
        let b = (1.0 - eps).powi(n as i32) + n as f64 * eps * (1.0 - eps).powi(n as i32 - 1);
        assert!((b - beta).abs() < 1e-9 * beta, "{b}");
        // discarding costs: a larger ε
        assert!(scenario_epsilon(n, 2, 3, beta).unwrap() > eps);
    }
}
