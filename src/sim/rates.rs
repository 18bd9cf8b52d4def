//! What a campaign exists for: the rate of an event over independent trials, with exact
//! (Clopper & Pearson 1934) confidence bounds.
//!
//! With k events in n independent trials, the one-sided upper bound at confidence c is the p
//! at which P(Bin(n, p) ≤ k) = 1 − c, that is the c-quantile of Beta(k + 1, n − k); the lower
//! bound is the (1 − c)-quantile of Beta(k, n − k + 1). They are exact in the sense that the
//! coverage is at least c for every true rate: no normal approximation, so they hold at k = 0,
//! where a campaign's headline lives. For k = 0 the upper bound has the closed form
//! 1 − (1 − c)^{1/n} (≈ 3/n at 95 %, the "rule of three"); 0 events in 300 000 trials bound
//! the rate by 9.99·10⁻⁶ at 95 %.
//!
//! Trials are the unit: each trial draws its scenario and disturbances from its own seed, so
//! trials are independent. Steps within a trial are not, which is why containment is stated
//! per trial (a trial counts if e ∈ Z at every step) and the step fraction carries no interval.

use serde::Serialize;
use statrs::function::beta::beta_reg;

/// Relative widening of a bisected bound, outward: it covers the error of the regularised
/// incomplete beta itself (measured 5·10⁻¹⁰ relative in the tail at k = 5, n = 300 000, against
/// a binomial sum in log space), so that the reported bound errs on the safe side only.
pub const BOUND_MARGIN: f64 = 1e-6;

/// Bisection steps on the defining equation: 2⁻⁹⁶ of [0, 1], below any f64 spacing near the
/// bounds a campaign can reach.
const BISECTIONS: usize = 96;

/// The quantile of I_p(a, b) = c to the last bisection step (I is increasing in p): `up`
/// gives the bracket's upper end, the smallest p found with I_p ≥ c, and otherwise its lower
/// end, the largest with I_p ≤ c — the side on which each bound stays conservative. statrs's
/// own inverse (Halley steps) was measured 5·10⁻⁷ off in probability at k = 5, n = 300 000, on
/// the optimistic side, so the quantile is bisected on the regularised incomplete beta itself.
fn beta_quantile(a: f64, b: f64, c: f64, up: bool) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let i = beta_reg(a, b, mid);
        if i > c || (up && i == c) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    if up {
        hi
    } else {
        lo
    }
}

/// The one-sided upper confidence bound on the rate, k events in n trials (n ≥ 1, k ≤ n).
pub fn upper_bound(k: u64, n: u64, confidence: f64) -> f64 {
    if k >= n {
        return 1.0;
    }
    if k == 0 {
        return 1.0 - (1.0 - confidence).powf(1.0 / n as f64);
    }
    (beta_quantile((k + 1) as f64, (n - k) as f64, confidence, true) * (1.0 + BOUND_MARGIN))
        .min(1.0)
}

/// The one-sided lower confidence bound on the rate.
pub fn lower_bound(k: u64, n: u64, confidence: f64) -> f64 {
    if k == 0 {
        return 0.0;
    }
    if k >= n {
        return (1.0 - confidence).powf(1.0 / n as f64);
    }
    beta_quantile(k as f64, (n - k + 1) as f64, 1.0 - confidence, false) * (1.0 - BOUND_MARGIN)
}

/// The rate of an event we want rare (collisions, road departures).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rate {
    /// Trials with the event.
    pub events: u64,
    /// Trials.
    pub trials: u64,
    /// events / trials.
    pub rate: f64,
    /// The exact upper bound at 95 %.
    pub upper_95: f64,
    /// The exact upper bound at 99 %.
    pub upper_99: f64,
}

impl Rate {
    /// Of k events in n trials (`None` for no trials).
    pub fn of(k: u64, n: u64) -> Option<Self> {
        (n > 0).then(|| Self {
            events: k,
            trials: n,
            rate: k as f64 / n as f64,
            upper_95: upper_bound(k, n, 0.95),
            upper_99: upper_bound(k, n, 0.99),
        })
    }
}

/// A fraction we want near 1 (trials whose error stayed in Z), with its two-sided interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Proportion {
    /// Trials counted.
    pub count: u64,
    /// Trials.
    pub trials: u64,
    /// count / trials.
    pub fraction: f64,
    /// The exact two-sided 95 % interval (each side at 97.5 %).
    pub interval_95: (f64, f64),
}

impl Proportion {
    /// Of k in n (`None` for no trials).
    pub fn of(k: u64, n: u64) -> Option<Self> {
        (n > 0).then(|| Self {
            count: k,
            trials: n,
            fraction: k as f64 / n as f64,
            interval_95: (lower_bound(k, n, 0.975), upper_bound(k, n, 0.975)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// P(Bin(n, p) ≤ k), summed in log space (independent of the Beta route).
    fn binomial_cdf(k: u64, n: u64, p: f64) -> f64 {
        let ln_choose = |n: u64, i: u64| -> f64 {
            (1..=i)
                .map(|j| ((n - i + j) as f64).ln() - (j as f64).ln())
                .sum()
        };
        (0..=k)
            .map(|i| (ln_choose(n, i) + i as f64 * p.ln() + (n - i) as f64 * (-p).ln_1p()).exp())
            .sum()
    }

    #[test]
    fn closed_forms() {
        // the example: 0 in 300 000 at 95 %
        let u = upper_bound(0, 300_000, 0.95);
        assert!((u - (1.0 - 0.05f64.powf(1.0 / 300_000.0))).abs() < 1e-18);
        assert!(u < 1e-5 && u > 0.99e-5, "{u}");
        // k = 0, n = 1: the upper bound is the confidence itself
        assert!((upper_bound(0, 1, 0.95) - 0.95).abs() < 1e-15);
        // k = n: the lower bound is (1 − c)^{1/n}
        assert!((lower_bound(10, 10, 0.975) - 0.025f64.powf(0.1)).abs() < 1e-15);
        // k = 1, n = 2, upper: 1 − p² = 0.05 → p = √0.95 (P(X ≤ 1) = 1 − p²)
        assert!((upper_bound(1, 2, 0.95) - 0.95f64.sqrt()).abs() < 2e-6);
        // k = 1, n = 2, lower: 1 − (1 − p)² = 0.05
        assert!((lower_bound(1, 2, 0.95) - (1.0 - 0.95f64.sqrt())).abs() < 2e-6);
    }

    #[test]
    fn bounds_solve_the_defining_equation() {
        for &(k, n) in &[(1, 50), (3, 100), (17, 10_000), (250, 1000), (5, 300_000)] {
            for c in [0.95, 0.99] {
                let u = upper_bound(k, n, c);
                let tail = binomial_cdf(k, n, u);
                assert!(
                    (tail - (1.0 - c)).abs() < 1e-4 * (1.0 - c),
                    "upper {k}/{n} at {c}: P(X ≤ k) = {tail}"
                );
                // conservative: at the bound, k or fewer events are no more likely than 1 − c
                assert!(tail <= 1.0 - c, "upper {k}/{n} at {c}: {tail}");
                let l = lower_bound(k, n, c);
                // P(X ≥ k) = 1 − c at the lower bound
                let tail = 1.0 - binomial_cdf(k - 1, n, l);
                assert!(tail <= 1.0 - c, "lower {k}/{n} at {c}: {tail}");
                assert!(
                    (tail - (1.0 - c)).abs() < 1e-4 * (1.0 - c),
                    "lower {k}/{n} at {c}: P(X ≥ k) = {tail}"
                );
                let p = k as f64 / n as f64;
                assert!(l < p && p < u);
            }
        }
        let p = Proportion::of(98, 100).unwrap();
        assert!(p.interval_95.0 < 0.98 && 0.98 < p.interval_95.1);
        assert_eq!(Rate::of(0, 0), None);
    }
}
