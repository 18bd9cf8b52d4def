//! The edges leaving a vertex of the walk: q − 1 independent rows whose common line each lies
//! on, with its exact direction when it is known.
//!
//! At a simple vertex (q active rows B) the edges leave along the columns of −B⁻¹; at one
//! reached from a simple vertex they follow from the neighbour's by the simplex method's
//! update ([`Pivot`]); at a degenerate vertex they are the extreme rays of the active
//! rows' cone, exactly over (q − 1)-subsets when there are few, else through the cone's
//! section one dimension lower.
//!
//! A vertex's edges are stored flat, each edge's rows and direction at a fixed offset in one
//! array: the pivot runs once per vertex of a rounded walk, and a vector per edge's rows and
//! per direction were 2q + 1 allocations there, a quarter of the walk's.

use super::*;

/// The edges leaving one vertex.
pub(super) struct Edges {
    q: usize,
    n: usize,
    /// Each edge's q − 1 rows, sorted, edge after edge.
    basis: Vec<usize>,
    /// Each edge's exact direction (q entries), edge after edge, when `exact`; else empty.
    directions: Vec<Dd>,
    exact: bool,
    /// Each edge's approximate direction (q entries): what orients an edge without an exact
    /// direction, and what tells a degenerate cone's rays apart; empty when not needed.
    approx: Vec<f64>,
}

impl Edges {
    fn new(q: usize, exact: bool, capacity: usize) -> Self {
        Self {
            q,
            n: 0,
            basis: Vec::with_capacity(capacity * q.saturating_sub(1)),
            directions: Vec::with_capacity(if exact { capacity * q } else { 0 }),
            exact,
            approx: Vec::new(),
        }
    }

    pub(super) fn len(&self) -> usize {
        self.n
    }

    /// Edge j's rows, sorted.
    pub(super) fn basis(&self, j: usize) -> &[usize] {
        let w = self.q - 1;
        &self.basis[j * w..(j + 1) * w]
    }

    /// Edge j's exact direction, if the edges have them.
    pub(super) fn exact(&self, j: usize) -> Option<&[Dd]> {
        self.exact
            .then(|| &self.directions[j * self.q..(j + 1) * self.q])
    }

    /// Whether every edge has its exact direction.
    pub(super) fn all_exact(&self) -> bool {
        self.exact
    }

    /// Edge j's approximate direction (edges without exact directions have one).
    fn approx(&self, j: usize) -> &[f64] {
        &self.approx[j * self.q..(j + 1) * self.q]
    }
}

/// The edges leaving a vertex with active rows `act`.
pub(super) fn edges_at(rows: &Rows, act: &[usize]) -> Result<Edges> {
    let q = rows.q;
    if act.len() == q {
        let m: Vec<Dd> = act
            .iter()
            .flat_map(|&i| rows.row(i).iter().map(|&x| Dd::from(x)))
            .collect();
        if let Some(lu) = LuDd::new(m, q) {
            let mut edges = Edges::new(q, true, q);
            for j in 0..q {
                let mut e = vec![Dd::ZERO; q];
                e[j] = Dd::from(-1.0);
                let Some(d) = lu.solve(e) else { continue };
                edges.basis.extend(
                    act.iter()
                        .enumerate()
                        .filter(|&(k, _)| k != j)
                        .map(|(_, &i)| i),
                );
                edges.directions.extend_from_slice(&d);
                edges.n += 1;
            }
            if edges.n == q {
                return Ok(edges);
            }
        }
    }
    if q >= 2 && binomial(act.len(), q - 1) <= EXACT_CONE_SUBSETS {
        return Ok(cone_edges_exact(rows, act));
    }
    cone_edges(rows, act)
}

/// A fresh double-double factorisation of a simple vertex's rows at least every this many
/// vertices along a walk: the pivot update of the edge directions ([`Pivot`]) is exact
/// up to double-double rounding, which a chain of updates accumulates.
///
/// What the chain accumulates is the residual of the directions on their rows,
/// |aᵣ·dᵢ + δᵣᵢ| / (‖aᵣ‖‖dᵢ‖). A fresh factorisation leaves it below 1e-31. A pivot with a
/// large multiplier a_k·dᵢ / a_k·d_j cancels digits: one or two pivots take it to 1e-24 to
/// 2e-23 on rounded 6-D hulls, and later ones add 2e-23 to 4e-23 each. The worst measured
/// on the rounded hulls of 10 to 120 random points in 6-D, 60 in 5-D and 150 in 4-D, at any
/// age up to the walk's depth of 30 pivots, was 5.7e-22: more than three orders below
/// [`PIVOT_ACTIVE_TOL`], to which a vertex found along a pivoted direction is checked anyway
/// (a failed check ends the chain, see `walk_from`). A worst-case bound tracked through the
/// pivots is no use here: it multiplies by the multipliers and passed 1e-12 within four
/// pivots on the 6-D and 5-D hulls, while the true residual stayed near 1e-23. The test
/// `pivoted_directions_keep_a_small_residual` checks 1e-20 on the fixtures' walks.
///
/// At 8, a fifth of the walk's vertices on the 6-D hulls of 10 to 12 points paid for two
/// factorisations (the far end's basic solution, then its edges): the walk is breadth-first,
/// a vertex's age is its depth, and the walks of 10 to 15 points are 12 to 17 pivots deep.
/// At 16 the conversions of the hulls of 9 to 13 points took 0.72–0.83 of the time (paired).
pub(super) const PIVOTS_PER_FACTORISATION: usize = 32;

/// The edges at the simple vertex reached from a simple vertex along its edge `j`, stopped by
/// row `k`: the simplex method's update of −B⁻¹'s columns when row k replaces the row that
/// edge j left. With dᵢ the directions at the old vertex (aᵣ·dᵢ = −δᵣᵢ on its rows),
/// dᵢ' = dᵢ − (a_k·dᵢ / a_k·d_j) d_j keeps aᵣ·dᵢ' = −δᵣᵢ on the new rows; the edge back along
/// d_j becomes −d_j / a_k·d_j on edge j's rows. O(q²) double-double operations
/// instead of a q × q factorisation and q solves. `alpha` is a_k·d_j (the ratio test has it).
///
/// The update is taken lazily: a found vertex keeps its neighbour's edges and the pivot
/// ([`Pivot`]), its walk first forms only the edges' rows ([`Pivot::bases`]), which tell the
/// edges to known vertices, and pays for the directions ([`Pivot::directions`]) only when an
/// edge is left to walk. On the rounded 6-D hulls 41–45 % of the vertices walk none
/// (8 to 13 points).
pub(super) struct Pivot {
    /// The neighbour's edges, shared by every vertex found from it.
    pub(super) from: std::sync::Arc<Edges>,
    /// The neighbour's edge that led here.
    pub(super) j: usize,
    /// The row that stopped it.
    pub(super) k: usize,
    /// a_k·d_j.
    pub(super) alpha: Dd,
}

impl Pivot {
    /// The edges' rows, without their directions (to be filled by [`Self::directions`]); None
    /// when the pivot does not apply: a_k·d_j not positive (the row did not stop the move, so
    /// the rows are not what the walk assumed), or edges without exact directions.
    pub(super) fn bases(&self) -> Option<Edges> {
        let (edges, j, k) = (&*self.from, self.j, self.k);
        if !edges.all_exact() || j >= edges.len() || !self.alpha.gt(0.0) {
            return None;
        }
        let q = edges.q;
        let mut out = Edges::new(q, true, edges.len());
        // the edge back (it leaves row k) on the rows of edge j: the walk skips it, but a
        // complete set of q edges is what the next pivot starts from
        out.basis.extend_from_slice(edges.basis(j));
        out.n += 1;
        let bj = edges.basis(j);
        for i in (0..edges.len()).filter(|&i| i != j) {
            // the edge keeps the rows of the old one except the row edge j left, plus k: the
            // first of its rows not on edge j (both sorted: one merge, not a search per row)
            let bi = edges.basis(i);
            let mut at = 0;
            let left = bi.iter().copied().find(|&r| {
                while at < bj.len() && bj[at] < r {
                    at += 1;
                }
                at == bj.len() || bj[at] != r
            });
            let start = out.basis.len();
            let mut placed = false;
            for r in bi.iter().copied().filter(|&r| Some(r) != left) {
                if !placed && k <= r {
                    out.basis.push(k);
                    placed = true;
                }
                out.basis.push(r);
            }
            if !placed {
                out.basis.push(k);
            }
            if out.basis.len() - start != q - 1 {
                return None;
            }
            out.n += 1;
        }
        Some(out)
    }

    /// The exact directions of the edges `out` that [`Self::bases`] gave, in its order.
    pub(super) fn directions(&self, rows: &Rows, out: &mut Edges) {
        let (edges, j) = (&*self.from, self.j);
        let dj = edges.exact(j).expect("a pivot's edges are exact");
        // one division: the reciprocal's rounding (a few units of 2⁻¹⁰⁶) is the quotients'
        let inv = Dd::from(1.0).div(self.alpha);
        out.directions.clear();
        out.directions.extend(dj.iter().map(|&b| -(b * inv)));
        for i in (0..edges.len()).filter(|&i| i != j) {
            let di = edges.exact(i).expect("a pivot's edges are exact");
            let f = rows.dot(self.k, di) * inv;
            out.directions
                .extend(di.iter().zip(dj).map(|(&a, &b)| a - f * b));
        }
    }
}

/// The extreme rays of {d : aᵢ·d ≤ 0, i ∈ act} by brute force over the (q − 1)-subsets of
/// the active rows, each ray exact: the null direction of the subset, kept when every other
/// active row has aᵢ·d ≤ 0 (or ≥ 0, for −d) to double-double accuracy.
fn cone_edges_exact(rows: &Rows, act: &[usize]) -> Edges {
    let q = rows.q;
    let mut edges = Edges::new(q, true, 0);
    let mut subset: Vec<usize> = (0..q - 1).collect();
    loop {
        let basis: Vec<usize> = subset.iter().map(|&k| act[k]).collect();
        if independent_subset(rows, &basis, q - 1).len() == q - 1 {
            let span: Vec<Vec<f64>> = {
                let mut b: Vec<Vec<f64>> = Vec::new();
                for &i in &basis {
                    let mut r: Vec<f64> = rows.row(i).iter().map(|x| x / rows.norm[i]).collect();
                    orthogonalise(&mut r, &b);
                    let nr = norm(&r);
                    r.iter_mut().for_each(|x| *x /= nr);
                    b.push(r);
                }
                b
            };
            let g = free_direction(&span, q, 0);
            let mut unit = vec![Dd::ZERO; q];
            unit[q - 1] = Dd::from(1.0);
            if let Some(d) = rows.solve(&basis, &[&g], &unit) {
                let dn = norm(&d.iter().map(|x| x.hi).collect::<Vec<_>>());
                let (mut pos, mut neg) = (true, true);
                for &i in act.iter().filter(|i| !basis.contains(i)) {
                    let rd = rows.dot(i, &d);
                    let tiny = PARALLEL_DD * rows.norm[i] * dn;
                    pos &= !rd.gt(tiny);
                    neg &= !rd.lt(-tiny);
                }
                for (ok, sign) in [(pos, 1.0), (neg, -1.0)] {
                    if !ok || (pos && neg) {
                        continue;
                    }
                    let dir: Vec<f64> = d.iter().map(|x| x.mul_f64(sign).hi / dn).collect();
                    let seen = (0..edges.n).any(|e| {
                        edges
                            .approx(e)
                            .iter()
                            .zip(&dir)
                            .all(|(a, b)| (a - b).abs() <= 1e-12)
                    });
                    if !seen {
                        edges.basis.extend_from_slice(&basis);
                        edges.directions.extend(d.iter().map(|x| x.mul_f64(sign)));
                        edges.approx.extend_from_slice(&dir);
                        edges.n += 1;
                    }
                }
            }
        }
        // next subset in lexicographic order
        let k = act.len();
        let mut i = q - 1;
        loop {
            if i == 0 {
                return edges;
            }
            i -= 1;
            if subset[i] < k - (q - 1) + i {
                subset[i] += 1;
                for j in i + 1..q - 1 {
                    subset[j] = subset[j - 1] + 1;
                }
                break;
            }
        }
    }
}

/// The number of (q − 1)-subsets below which a degenerate cone is enumerated exactly.
const EXACT_CONE_SUBSETS: u64 = 4096;

fn binomial(n: usize, k: usize) -> u64 {
    let mut c: u64 = 1;
    for i in 0..k as u64 {
        c = c.saturating_mul(n as u64 - i) / (i + 1);
    }
    c
}

/// The extreme rays of {d : aᵢ·d ≤ 0, i ∈ act}, as the vertices of its section by g·d = −1.
fn cone_edges(rows: &Rows, act: &[usize]) -> Result<Edges> {
    let q = rows.q;
    if q == 1 {
        // a point on the line: the rays are ±1 wherever a row does not forbid them
        let mut edges = Edges::new(q, true, 2);
        for s in [1.0, -1.0] {
            if act.iter().all(|&i| rows.row(i)[0] * s <= 0.0) {
                edges.directions.push(Dd::from(s));
                edges.approx.push(s);
                edges.n += 1;
            }
        }
        return Ok(edges);
    }
    let unit = DMatrix::from_fn(act.len(), q, |i, j| rows.row(act[i])[j] / rows.norm[act[i]]);
    let mut g = DVector::zeros(q);
    for i in 0..act.len() {
        g += unit.row(i).transpose();
    }
    let ng = g.norm();
    if ng <= 1e-12 {
        return Err(PolytopeError::Numerical(
            "the active rows at a vertex sum to zero (the cone is not pointed)".into(),
        ));
    }
    let section = HRep::with_equalities(
        unit.clone(),
        DVector::zeros(act.len()),
        DMatrix::from_fn(1, q, |_, j| g[j] / ng),
        DVector::from_element(1, -1.0),
    )?;
    let rays = canonical_inner(&section, true, None)?;
    let mut edges = Edges::new(q, false, rays.vertices.ncols());
    for col in rays.vertices.column_iter() {
        let nd = col.norm();
        if nd == 0.0 {
            continue;
        }
        let d: Vec<f64> = col.iter().map(|x| x / nd).collect();
        let tight: Vec<usize> = (0..act.len())
            .filter(|&k| {
                unit.row(k)
                    .iter()
                    .zip(&d)
                    .map(|(a, b)| a * b)
                    .sum::<f64>()
                    .abs()
                    <= RAY_TIGHT
            })
            .map(|k| act[k])
            .collect();
        let basis = independent_subset(rows, &tight, q - 1);
        if basis.len() == q - 1 {
            edges.basis.extend_from_slice(&basis);
            edges.approx.extend_from_slice(&d);
            edges.n += 1;
        }
    }
    Ok(edges)
}

/// The line {aᵢ·x = bᵢ, i ∈ basis} of edge j, which has no exact direction, exactly: its
/// direction d and the point x0 on it with dir·x0 = dir·y; None if the rows lost their rank.
pub(super) fn edge_line(
    rows: &Rows,
    y: &[Dd],
    edges: &Edges,
    j: usize,
) -> Option<(Vec<Dd>, Vec<Dd>)> {
    let q = rows.q;
    let (basis, dir) = (edges.basis(j), edges.approx(j));
    let mut unit = vec![Dd::ZERO; q];
    unit[q - 1] = Dd::from(1.0);
    let d = rows.solve(basis, &[dir], &unit)?;
    let mut rhs: Vec<Dd> = basis.iter().map(|&i| Dd::from(rows.b[i])).collect();
    let mut dy = Dd::ZERO;
    for (a, b) in dir.iter().zip(y) {
        dy += b.mul_f64(*a);
    }
    rhs.push(dy);
    let x0 = rows.solve(basis, &[dir], &rhs)?;
    Some((x0, d))
}
