//! Double-double numbers (an unevaluated sum hi + lo, about 32 significant digits) with the
//! few operations the adjacency search needs: +, −, ×, ÷ and comparison.
//!
//! Written here rather than taken from `twofloat`: that crate's `TwoFloat / TwoFloat` (0.8.4)
//! forms its correction 1 − b·(1/b) without a fused multiply-add, which rounds it to zero, so
//! its quotients are only f64-accurate; and its products call `fma`, which without a hardware
//! FMA target feature is a slow software routine. Here products use Dekker's splitting
//! (exact in IEEE double without FMA, so results do not depend on the machine), and quotients
//! long division, both accurate to a few units of 2⁻¹⁰⁶ (Dekker 1971; Shewchuk 1997).

use std::cmp::Ordering;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// hi + lo with |lo| ≤ ulp(hi)/2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dd {
    /// The leading part (the f64 nearest to the value).
    pub hi: f64,
    /// The trailing part.
    pub lo: f64,
}

/// Exact a + b as (sum, error) (Knuth's two-sum).
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// Exact a + b when |a| ≥ |b|.
#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// Veltkamp's split of a into two halves of 26 bits each.
#[inline]
fn split(a: f64) -> (f64, f64) {
    const SPLITTER: f64 = 134_217_729.0; // 2^27 + 1
    let t = SPLITTER * a;
    let hi = t - (t - a);
    (hi, a - hi)
}

/// Exact a · b as (product, error) (Dekker's two-product).
#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    let (ah, al) = split(a);
    let (bh, bl) = split(b);
    (p, ((ah * bh - p) + ah * bl + al * bh) + al * bl)
}

impl Dd {
    /// Zero.
    pub const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };

    /// The f64 x.
    #[inline]
    pub fn from(x: f64) -> Self {
        Dd { hi: x, lo: 0.0 }
    }

    /// The nearest f64.
    #[inline]
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// self · b for an f64 b.
    #[inline]
    pub fn mul_f64(self, b: f64) -> Self {
        let (p, e) = two_prod(self.hi, b);
        let (hi, lo) = quick_two_sum(p, e + self.lo * b);
        Dd { hi, lo }
    }

    /// self / b by long division.
    #[inline]
    pub fn div(self, b: Dd) -> Self {
        let q1 = self.hi / b.hi;
        let r = self - b.mul_f64(q1);
        let q2 = r.hi / b.hi;
        let r = r - b.mul_f64(q2);
        let q3 = r.hi / b.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo } + Dd::from(q3)
    }

    /// Is self > x (an f64)?
    #[inline]
    pub fn gt(self, x: f64) -> bool {
        self.hi > x || (self.hi == x && self.lo > 0.0)
    }

    /// Is self < x (an f64)?
    #[inline]
    pub fn lt(self, x: f64) -> bool {
        self.hi < x || (self.hi == x && self.lo < 0.0)
    }

    /// The total order of the values (NaN-free inputs).
    #[inline]
    pub fn cmp(self, other: Dd) -> Ordering {
        self.hi
            .total_cmp(&other.hi)
            .then(self.lo.total_cmp(&other.lo))
    }
}

impl Add for Dd {
    type Output = Dd;
    #[inline]
    fn add(self, b: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, b.hi);
        let (t, f) = two_sum(self.lo, b.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }
}

impl Neg for Dd {
    type Output = Dd;
    #[inline]
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for Dd {
    type Output = Dd;
    #[inline]
    fn sub(self, b: Dd) -> Dd {
        self + (-b)
    }
}

impl Mul for Dd {
    type Output = Dd;
    #[inline]
    fn mul(self, b: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, b.hi);
        let (hi, lo) = quick_two_sum(p, e + (self.hi * b.lo + self.lo * b.hi));
        Dd { hi, lo }
    }
}

impl AddAssign for Dd {
    #[inline]
    fn add_assign(&mut self, b: Dd) {
        *self = *self + b;
    }
}

impl SubAssign for Dd {
    #[inline]
    fn sub_assign(&mut self, b: Dd) {
        *self = *self - b;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirds_and_products_are_double_double_accurate() {
        let three = Dd::from(3.0);
        let third = Dd::from(1.0).div(three);
        let back = third * three - Dd::from(1.0);
        assert!(back.to_f64().abs() < 1e-31, "{back:?}");
        // 0.1 · 0.3 exactly: the error term of the f64 product is kept
        let p = Dd::from(0.1) * Dd::from(0.3);
        assert_eq!(p.hi, 0.1 * 0.3);
        assert!(p.lo != 0.0);
        let x = Dd::from(0.7).div(third);
        assert!((x * third - Dd::from(0.7)).to_f64().abs() < 1e-31);
        assert!(
            Dd::from(1.0).gt(0.5)
                && Dd {
                    hi: 1.0,
                    lo: -1e-20
                }
                .lt(1.0)
        );
    }
}
