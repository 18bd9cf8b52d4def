//! Is an H-form visibly rounded? Then the polar hull is skipped.
//!
//! Rows printed with 6 to 12 significant digits (MPT3 exports, CSV files, the 9-digit
//! fixtures of `tests/fixtures/rounded/`) split every degenerate vertex of the polytope they
//! came from into a cluster of exact vertices 1e-11 to 1e-5 apart. The polar hull's f64
//! orientation tests cannot resolve those clusters: its attempt fails its checks, and the
//! walk of [`super::pivot`] answers. On the 24 rounded fixtures the failed attempt was 15–20 %
//! of the time. This test costs one shortest decimal form per number.
//!
//! Rows with few digits (boxes, cross-polytopes, integer data) are kept on the polar path:
//! their degeneracy is exact, which the polar hull handles and the walk pays for.

use crate::polytope::hrep::HRep;
use std::fmt::Write;

/// At most this many significant digits: a number that survives a round trip through 12
/// digits was printed with at most 12.
const ROUNDED_DIGITS: usize = 12;

/// A number that survives a round trip through this many digits is "nice" (0.5, 3, 0.125).
const NICE_DIGITS: usize = 5;

/// The significant digits of the shortest decimal that reads back as x. x survives printing
/// with d digits exactly when this is at most d: the d-digit decimal nearest x is at least
/// as close as any other. The shortest form (`{:e}`) is a fast path of the formatter, where
/// a fixed precision takes its slow exact one.
fn significant_digits(x: f64) -> usize {
    let mut count = MantissaDigits::default();
    // writing into the counter cannot fail; the digits are counted as they are written,
    // without a string per number (an allocation per entry of A was a third of this test)
    let _ = write!(count, "{:e}", x.abs());
    count.digits
}

/// Counts the digits written before the exponent's `e`.
#[derive(Default)]
struct MantissaDigits {
    digits: usize,
    in_exponent: bool,
}

impl std::fmt::Write for MantissaDigits {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        for b in s.bytes() {
            if b == b'e' {
                self.in_exponent = true;
            } else if !self.in_exponent && b.is_ascii_digit() {
                self.digits += 1;
            }
        }
        Ok(())
    }
}

/// Every number of the row normals has at most [`ROUNDED_DIGITS`] significant digits, and at
/// least half of the nonzero ones have more than [`NICE_DIGITS`]. The offsets are not looked
/// at: rounded normals alone split the degenerate vertices (a Pontryagin difference computes
/// its offsets, b − h_W(a), and keeps the user's rounded normals).
pub(super) fn looks_rounded(h: &HRep) -> bool {
    let (mut nonzero, mut long) = (0usize, 0usize);
    for &x in h.a.iter() {
        if x == 0.0 {
            continue;
        }
        let digits = significant_digits(x);
        if digits > ROUNDED_DIGITS {
            return false;
        }
        nonzero += 1;
        if digits > NICE_DIGITS {
            long += 1;
        }
    }
    nonzero > 0 && 2 * long >= nonzero
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    fn h(a: &[f64], b: &[f64]) -> HRep {
        HRep::new(
            DMatrix::from_row_slice(b.len(), a.len() / b.len(), a),
            DVector::from_column_slice(b),
        )
        .unwrap()
    }

    #[test]
    fn nine_digits_are_rounded_full_precision_and_nice_numbers_are_not() {
        let nine = h(
            &[0.123456789, -0.987654321, -0.5, 0.333333333],
            &[1.23456789, 2.0],
        );
        assert!(looks_rounded(&nine));
        let third = 1.0 / 3.0;
        let full = h(
            &[third, -0.987654321, -0.5, 0.333333333],
            &[1.23456789, 2.0],
        );
        assert!(!looks_rounded(&full));
        let square = h(
            &[1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, -1.0],
            &[1.0, 1.0, 0.5, 0.5],
        );
        assert!(!looks_rounded(&square));
    }

    #[test]
    fn significant_digits_agree_with_round_trips_at_every_precision() {
        // the definition: x survives printing with d significant digits
        let round_trips = |x: f64, d: usize| {
            format!("{:.*e}", d - 1, x)
                .parse::<f64>()
                .is_ok_and(|y| y == x)
        };
        let mut xs = vec![
            1.0,
            0.5,
            3.0,
            0.125,
            1e-300,
            123456789.0,
            0.1 + 0.2,
            1.0 / 3.0,
        ];
        for k in 1..400 {
            let x = (k as f64 * 0.618_033_988_749_894_9).fract() * 10f64.powi(k % 13 - 6);
            xs.push(x);
            xs.push(format!("{x:.8e}").parse().unwrap());
            xs.push(-format!("{x:.3e}").parse::<f64>().unwrap());
        }
        for &x in xs.iter().filter(|x| **x != 0.0) {
            for d in 1..=17 {
                assert_eq!(
                    significant_digits(x) <= d,
                    round_trips(x, d),
                    "{x:e} at {d} digits"
                );
            }
        }
    }
}
