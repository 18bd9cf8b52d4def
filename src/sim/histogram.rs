//! Mergeable histograms of campaign quantities (solve times, clearances), so that shards run
//! anywhere merge into exactly the histogram one process would have filled.
//!
//! Values are quantised to an integer unit and recorded in an HdrHistogram (Gil Tene's
//! high-dynamic-range histogram, the `hdrhistogram` crate) with [`SIGNIFICANT_DIGITS`]
//! significant decimal digits: every bucket spans at most 10⁻³ of its value, so a quantile read
//! off it is within a relative 10⁻³ (plus one unit) of the sample's. Counts add exactly, so
//! the merged histogram, and every quantile read from it, does not depend on how the trials were
//! split. A signed quantity keeps its negative values in a second histogram of magnitudes.
//!
//! On disk a histogram is its list of non-empty buckets, `[[value, count], …]`, each value the
//! highest in its bucket: readable from any language, and exact on reloading.

use hdrhistogram::Histogram;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Decimal digits resolved in every bucket: a relative precision of 10⁻³.
pub const SIGNIFICANT_DIGITS: u8 = 3;
/// The largest magnitude recorded, in units; larger values saturate (1e12 µm is 10⁶ km, 1e12 µs
/// is 11 days).
const HIGHEST: u64 = 1_000_000_000_000;

/// A histogram of non-negative values in a fixed unit.
#[derive(Debug, Clone)]
pub struct Quantised {
    /// Units per value (1000 for ms recorded in µs).
    pub per_unit: f64,
    /// Allocated at the first value: an HdrHistogram of this range holds some 30 000 counters,
    /// too many to make and add for every run tallied.
    h: Option<Histogram<u64>>,
}

fn empty_histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, HIGHEST, SIGNIFICANT_DIGITS)
        .expect("the bounds are valid constants")
}

impl PartialEq for Quantised {
    fn eq(&self, other: &Self) -> bool {
        self.per_unit == other.per_unit && self.buckets() == other.buckets()
    }
}

impl Quantised {
    /// Empty, recording `value · per_unit` rounded to an integer.
    pub fn new(per_unit: f64) -> Self {
        Self { per_unit, h: None }
    }

    /// Record one value (non-finite values are skipped, negative ones recorded as 0).
    pub fn record(&mut self, value: f64) {
        if value.is_finite() {
            self.h
                .get_or_insert_with(empty_histogram)
                .saturating_record((value * self.per_unit).round().max(0.0) as u64);
        }
    }

    /// Add every count of `other`.
    pub fn merge(&mut self, other: &Self) {
        if let Some(o) = &other.h {
            self.h
                .get_or_insert_with(empty_histogram)
                .add(o)
                .expect("histograms of one kind share their bounds");
        }
    }

    /// Values recorded.
    pub fn len(&self) -> u64 {
        self.h.as_ref().map_or(0, |h| h.len())
    }

    /// Nothing recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The non-empty buckets as (highest value in the bucket, count), increasing.
    pub fn buckets(&self) -> Vec<(u64, u64)> {
        self.h.as_ref().map_or_else(Vec::new, |h| {
            h.iter_recorded()
                .map(|v| (v.value_iterated_to(), v.count_at_value()))
                .collect()
        })
    }

    /// The k-th smallest value (1-based), as the bucket's highest (`upper`) or lowest value.
    fn kth(&self, k: u64, upper: bool) -> Option<f64> {
        let mut seen = 0;
        for (value, count) in self.buckets() {
            seen += count;
            if seen >= k {
                let v = match (&self.h, upper) {
                    (Some(h), false) => h.lowest_equivalent(value),
                    _ => value,
                };
                return Some(v as f64 / self.per_unit);
            }
        }
        None
    }

    /// The nearest-rank quantile q ∈ [0, 1], as its bucket's highest value (`None`: empty).
    pub fn quantile(&self, q: f64) -> Option<f64> {
        let n = self.len();
        (n > 0).then(|| rank(q, n)).and_then(|k| self.kth(k, true))
    }

    /// The largest value, to its bucket's highest value (0 when empty).
    pub fn max(&self) -> f64 {
        match &self.h {
            Some(h) if !h.is_empty() => h.max() as f64 / self.per_unit,
            _ => 0.0,
        }
    }
}

/// The nearest rank of quantile q among n values, 1 ≤ rank ≤ n.
fn rank(q: f64, n: u64) -> u64 {
    ((q * n as f64).ceil() as u64).clamp(1, n)
}

impl Serialize for Quantised {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (self.per_unit, self.buckets()).serialize(s)
    }
}

impl<'de> Deserialize<'de> for Quantised {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (per_unit, buckets): (f64, Vec<(u64, u64)>) = Deserialize::deserialize(d)?;
        if !(per_unit.is_finite() && per_unit > 0.0) {
            return Err(serde::de::Error::custom(
                "a histogram's unit must be positive",
            ));
        }
        let mut q = Self::new(per_unit);
        for (value, count) in buckets {
            q.h.get_or_insert_with(empty_histogram)
                .record_n(value, count)
                .map_err(|e| {
                    serde::de::Error::custom(format!("histogram bucket {value}: {e:?}"))
                })?;
        }
        Ok(q)
    }
}

/// A histogram of signed values: magnitudes of the negative ones apart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Signed {
    /// Values ≥ 0.
    pub positive: Quantised,
    /// |value| of the values < 0.
    pub negative: Quantised,
}

impl Signed {
    /// Empty, in units of 1/per_unit.
    pub fn new(per_unit: f64) -> Self {
        Self {
            positive: Quantised::new(per_unit),
            negative: Quantised::new(per_unit),
        }
    }

    /// Record one value (non-finite ones are skipped).
    pub fn record(&mut self, value: f64) {
        if value < 0.0 {
            self.negative.record(-value);
        } else {
            self.positive.record(value);
        }
    }

    /// Add every count of `other`.
    pub fn merge(&mut self, other: &Self) {
        self.positive.merge(&other.positive);
        self.negative.merge(&other.negative);
    }

    /// Values recorded.
    pub fn len(&self) -> u64 {
        self.positive.len() + self.negative.len()
    }

    /// Nothing recorded.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The nearest-rank quantile q, rounded down to its bucket's edge: a lower bound on the
    /// sample quantile within the histogram's precision (`None`: empty).
    pub fn quantile_lower(&self, q: f64) -> Option<f64> {
        let n = self.len();
        if n == 0 {
            return None;
        }
        let k = rank(q, n);
        let n_neg = self.negative.len();
        if k <= n_neg {
            // the k-th smallest value is minus the (n_neg − k + 1)-th smallest magnitude
            self.negative.kth(n_neg - k + 1, true).map(|m| -m)
        } else {
            self.positive.kth(k - n_neg, false)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_within_the_stated_precision() {
        let mut q = Quantised::new(1000.0);
        let xs: Vec<f64> = (1..=10_000).map(|i| i as f64 * 0.0137).collect();
        for &x in &xs {
            q.record(x);
        }
        for p in [0.01, 0.5, 0.99, 1.0] {
            let exact = xs[(rank(p, xs.len() as u64) - 1) as usize];
            let got = q.quantile(p).unwrap();
            assert!(
                (got - exact).abs() <= 1e-3 * exact + 1e-3,
                "q{p}: {got} vs {exact}"
            );
            assert!(got >= exact - 1e-3, "the bucket's top lies above the value");
        }
        assert!((q.max() - 137.0).abs() <= 0.137);
    }

    #[test]
    fn merged_equals_filled_at_once_and_survives_json() {
        let xs: Vec<f64> = (0..3000)
            .map(|i| ((i * 7919) % 1000) as f64 * 0.37 - 100.0)
            .collect();
        let mut whole = Signed::new(1e6);
        xs.iter().for_each(|&x| whole.record(x));
        let mut merged = Signed::new(1e6);
        for chunk in xs.chunks(333) {
            let mut part = Signed::new(1e6);
            chunk.iter().for_each(|&x| part.record(x));
            let text = serde_json::to_string(&part).unwrap();
            merged.merge(&serde_json::from_str(&text).unwrap());
        }
        assert_eq!(merged, whole);
        let mut sorted = xs.clone();
        sorted.sort_by(f64::total_cmp);
        for p in [0.001, 0.01, 0.1, 0.5, 0.9] {
            let exact = sorted[(rank(p, 3000) - 1) as usize];
            let got = whole.quantile_lower(p).unwrap();
            assert!(got <= exact + 1e-6, "q{p}: {got} above {exact}");
            assert!(
                got >= exact - 1e-3 * exact.abs() - 1e-6,
                "q{p}: {got} vs {exact}"
            );
        }
        assert_eq!(Signed::new(1.0).quantile_lower(0.5), None);
    }
}
