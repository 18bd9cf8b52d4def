//! An interior point without the interior-point LP: near the Chebyshev centre for the walk,
//! and at the analytic centre for the polar hull.
//!
//! The conversion's first LP is the Chebyshev ball, max t s.t. aᵢ·y + t ≤ bᵢ (unit rows). On
//! the small rounded H-forms that go to the walk, Clarabel's solve of it took 5–30 % of the
//! time (0.15–0.8 ms for 28–197 rows), yet the walk needs only a point well inside the set:
//! its radius decides that the set is neither empty nor thin, and the walk starts from it.
//!
//! This is the primal active-set method on that LP, in f64 and q + 1 variables: from
//! (y, t) = (0, min bᵢ), move along the objective projected on the null space of the active
//! rows; a row that blocks the move joins them; when the projection vanishes, a row with a
//! negative multiplier leaves (Bland's rule picks the rows, so degenerate vertices do not
//! cycle). Every step is O(m·q) and there are a few
//! times q of them. The answer's radius is then computed from the rows themselves,
//! r = minᵢ (bᵢ − aᵢ·y), so it holds whatever rounding the iteration met: the ball of radius r
//! about y is inside the set, and the Chebyshev radius is at least r. Anything unclear
//! (dependent rows, an unbounded move, too many steps) gives `None`, and the caller solves the
//! LP.
//!
//! **The polar hull wants a central point**, not just an interior one: its points are
//! wᵢ = aᵢ/sᵢ with sᵢ the slacks at the point, and an LP vertex that touches a few rows at
//! distance r while others are far leaves the polar points badly spread (a 6-D hull's H-form
//! then defeated the polar path and fell to the walk, with 100 966 vertex candidates instead
//! of 39). [`analytic_centre`] moves from the Chebyshev point to the minimiser of the barrier
//! −Σ log sᵢ by damped Newton steps (Nesterov & Nemirovskii's step 1/(1 + λ), λ the Newton
//! decrement, keeps every iterate strictly inside: the barrier is self-concordant). There the
//! gradient Σ aᵢ/sᵢ = Σ wᵢ vanishes: the origin is the mean of the polar points, as central in
//! their hull as a point can be made in O(m·q²) per step.

use nalgebra::{DMatrix, DVector};

/// Steps allowed per variable before the method gives up.
const STEPS_PER_VARIABLE: usize = 20;

/// A multiplier, a rate or a step below this (relative) is zero.
const ZERO: f64 = 1e-12;

/// A projected objective shorter than this (the objective has norm 1) is zero: the active
/// rows then hold the optimum or a row leaves.
const PROJECTION_ZERO: f64 = 1e-9;

/// A point y and the radius r = minᵢ (bᵢ − aᵢ·y) of a ball about it inside {aᵢ·y ≤ bᵢ}
/// (`rows`: unit normals and right-hand sides), near the Chebyshev centre; `None` if the
/// active-set method did not settle.
pub(super) fn interior_point(
    rows: &[(usize, DVector<f64>, f64)],
    q: usize,
) -> Option<(DVector<f64>, f64)> {
    let m = rows.len();
    let n = q + 1;
    let first = (0..m).min_by(|&i, &j| rows[i].2.total_cmp(&rows[j].2))?;
    let mut z = DVector::zeros(n);
    z[q] = rows[first].2;
    let mut active = vec![first];
    // (aᵢ, 1)·v for a row i and a point or direction v of the lifted space
    let lifted = |i: usize, v: &DVector<f64>| rows[i].1.dot(&v.rows(0, q)) + v[q];
    let mut c = DVector::zeros(n);
    c[q] = 1.0;
    for _ in 0..STEPS_PER_VARIABLE * n {
        let aw = DMatrix::from_fn(active.len(), n, |k, j| {
            if j < q {
                rows[active[k]].1[j]
            } else {
                1.0
            }
        });
        // λ = argmin ‖c − A_Wᵀλ‖ and the projection p = c − A_Wᵀλ (zero at a vertex, where
        // the active rows are square)
        let (lambda, p) = if active.len() == n {
            (aw.transpose().lu().solve(&c)?, DVector::zeros(n))
        } else {
            let lambda = aw.transpose().svd(true, true).solve(&c, ZERO).ok()?;
            let p = &c - aw.transpose() * &lambda;
            (lambda, p)
        };
        if p.norm() > PROJECTION_ZERO {
            // the first row that the move along p meets joins the active rows
            // (rows are read in order and a tie keeps the first: Bland's rule, so degenerate
            // vertices, where many rows block at step 0, do not cycle)
            let mut best: Option<(f64, usize)> = None;
            for i in (0..m).filter(|i| !active.contains(i)) {
                let rate = lifted(i, &p);
                if rate <= ZERO * p.norm() {
                    continue;
                }
                let step = ((rows[i].2 - lifted(i, &z)) / rate).max(0.0);
                if best.is_none_or(|(s, _)| step < s - ZERO) {
                    best = Some((step, i));
                }
            }
            let (step, i) = best?; // no row blocks: the LP is unbounded
            z += step * &p;
            active.push(i);
            if active.len() > n {
                return None;
            }
        } else {
            // optimal when no multiplier is negative; otherwise the negative row of the
            // smallest index leaves (Bland's rule)
            let leaving = (0..active.len())
                .filter(|&k| lambda[k] < -ZERO)
                .min_by_key(|&k| active[k]);
            let Some(k) = leaving else {
                let y = z.rows(0, q).into_owned();
                let r = rows
                    .iter()
                    .map(|(_, a, b)| b - a.dot(&y))
                    .fold(f64::INFINITY, f64::min);
                return Some((y, r));
            };
            active.remove(k);
        }
    }
    None
}

/// Newton steps allowed towards the analytic centre: from the Chebyshev point, damped steps
/// lower the barrier by at least 0.0284 each and the quadratic phase takes a handful.
const NEWTON_STEPS: usize = 60;

/// Newton decrement² below which the point is taken as the analytic centre (the barrier is
/// then within about λ²/2 = 5e-9 of its minimum).
const DECREMENT_SQ_DONE: f64 = 1e-8;

/// The analytic centre of `{aᵢ·y ≤ bᵢ}` (bounded, with `y0` strictly inside), the minimiser of
/// −Σ log(bᵢ − aᵢ·y), by damped Newton steps from y0. `None` if a step's system is singular
/// (an unbounded set has no analytic centre) or rounding put an iterate outside; after
/// [`NEWTON_STEPS`] the last iterate is returned, strictly inside and more central than y0.
pub(super) fn analytic_centre(
    rows: &[(usize, DVector<f64>, f64)],
    q: usize,
    y0: &DVector<f64>,
) -> Option<DVector<f64>> {
    let mut y = y0.clone();
    let mut g = DVector::zeros(q);
    let mut h = DMatrix::zeros(q, q);
    for _ in 0..NEWTON_STEPS {
        g.fill(0.0);
        h.fill(0.0);
        for (_, a, b) in rows {
            let s = b - a.dot(&y);
            if s.is_nan() || s <= 0.0 {
                return None;
            }
            let inv = 1.0 / s;
            g.axpy(inv, a, 1.0);
            h.ger(inv * inv, a, a, 1.0);
        }
        // Newton step dy = −H⁻¹g and decrement λ² = gᵀH⁻¹g
        let dy = -h.clone().cholesky()?.solve(&g);
        let lambda_sq = -g.dot(&dy);
        if !lambda_sq.is_finite() {
            return None;
        }
        if lambda_sq < DECREMENT_SQ_DONE {
            y += dy;
            break;
        }
        let lambda = lambda_sq.sqrt();
        let step = if lambda > 0.25 {
            1.0 / (1.0 + lambda)
        } else {
            1.0
        };
        y.axpy(step, &dy, 1.0);
    }
    rows.iter()
        .all(|(_, a, b)| b - a.dot(&y) > 0.0)
        .then_some(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_rows(a: &[&[f64]], b: &[f64]) -> Vec<(usize, DVector<f64>, f64)> {
        a.iter()
            .zip(b)
            .enumerate()
            .map(|(i, (r, &rhs))| {
                let v = DVector::from_column_slice(r);
                let n = v.norm();
                (i, v / n, rhs / n)
            })
            .collect()
    }

    #[test]
    fn the_centre_of_a_box_and_of_a_shifted_triangle() {
        // the box [−1, 3] × [0, 1]: Chebyshev radius 0.5 (the centres form a segment)
        let boxed = unit_rows(
            &[&[1., 0.], &[-1., 0.], &[0., 1.], &[0., -1.]],
            &[3., 1., 1., 0.],
        );
        let (y, r) = interior_point(&boxed, 2).unwrap();
        assert!(
            (r - 0.5).abs() < 1e-12 && (y[1] - 0.5).abs() < 1e-12,
            "{y} {r}"
        );
        // the triangle x ≥ 2, y ≥ 0, x + y ≤ 4 (not containing the start point 0): its
        // inscribed radius is 2 / (2 + √2)
        let tri = unit_rows(&[&[-1., 0.], &[0., -1.], &[1., 1.]], &[-2., 0., 4.]);
        let (y, r) = interior_point(&tri, 2).unwrap();
        let want = 2.0 / (2.0 + 2f64.sqrt());
        assert!((r - want).abs() < 1e-12, "{y} {r}");
        assert!(tri.iter().all(|(_, a, b)| b - a.dot(&y) >= r - 1e-15));
    }

    #[test]
    fn the_analytic_centre_balances_the_polar_points() {
        // the box [−1, 3] × [0, 1] is symmetric about (1, 0.5); the triangle x, y ≥ 0,
        // x + y ≤ 1 has its analytic centre at (1/3, 1/3), where Σ aᵢ/sᵢ = 0
        let boxed = unit_rows(
            &[&[1., 0.], &[-1., 0.], &[0., 1.], &[0., -1.]],
            &[3., 1., 1., 0.],
        );
        let (y0, _) = interior_point(&boxed, 2).unwrap();
        let y = analytic_centre(&boxed, 2, &y0).unwrap();
        assert!(
            (y[0] - 1.0).abs() < 1e-9 && (y[1] - 0.5).abs() < 1e-9,
            "{y}"
        );
        let tri = unit_rows(&[&[-1., 0.], &[0., -1.], &[1., 1.]], &[0., 0., 1.]);
        let (y0, _) = interior_point(&tri, 2).unwrap();
        let y = analytic_centre(&tri, 2, &y0).unwrap();
        assert!(
            (&y - DVector::from_element(2, 1.0 / 3.0)).amax() < 1e-9,
            "{y}"
        );
        let mean: DVector<f64> = tri
            .iter()
            .map(|(_, a, b)| a / (b - a.dot(&y)))
            .fold(DVector::zeros(2), |s, w| s + w);
        assert!(mean.amax() < 1e-6, "{mean}");
        // a slab has no analytic centre
        let slab = unit_rows(&[&[0., 1.], &[0., -1.]], &[1., 1.]);
        assert!(analytic_centre(&slab, 2, &DVector::zeros(2)).is_none());
    }

    #[test]
    fn an_unbounded_or_empty_set_is_left_to_the_lp() {
        // a half-plane: the move is never blocked
        let half = unit_rows(&[&[1., 0.]], &[1.]);
        assert!(interior_point(&half, 2).is_none());
        // an empty set: the radius comes out negative (the caller's threshold refuses it)
        let empty = unit_rows(
            &[&[1., 0.], &[-1., 0.], &[0., 1.], &[0., -1.]],
            &[-1., -1., 1., 1.],
        );
        assert!(interior_point(&empty, 2).is_none_or(|(_, r)| r < 0.0));
    }
}
