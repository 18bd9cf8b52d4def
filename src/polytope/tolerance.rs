//! Named tolerances of the polytope algebra.
//!
//! Every tolerance is *relative*: it is multiplied by the distance scale of the data it
//! is applied to (the largest absolute coordinate of a point set, or the largest |bᵢ| of a
//! normalised H-representation, never less than [`MIN_SCALE`]). Two kinds of error bound
//! them from below: rounding in orientation tests (a few ulps times the dimension, about
//! 1e-15 relative for d ≤ 8) and the accuracy of the interior-point LPs (Clarabel reaches
//! about 1e-10 relative). They are chosen a few orders above those, and well below the
//! smallest feature we promise to resolve (two facets at an angle of 1e-9 rad on a set of
//! unit size are kept apart: their vertices differ by ≥ 1e-9, see `docs/polytope.md`).

/// A point closer than `DIST_TOL · scale` to a hyperplane is *on* it. Quickhull treats it as
/// not outside (so coplanar points never create facets), facet merging uses it to decide
/// that two simplicial facets lie in one hyperplane, and vertex extraction uses it to find
/// the facets a point lies on.
pub const DIST_TOL: f64 = 1e-11;

/// Two points closer than `DUP_TOL · scale` (∞-norm) are duplicates.
pub const DUP_TOL: f64 = 1e-11;

/// Unit normals are independent when the Gram–Schmidt residual exceeds this (an angle, rad).
/// A point is a vertex iff the normals of the facets through it have full rank by this test.
pub const RANK_TOL: f64 = 1e-10;

/// Feasibility tolerance of LP-based decisions (emptiness, implicit equalities,
/// containment of a point in an H-set), relative to the scale. It is looser than
/// [`DIST_TOL`] because interior-point solutions are accurate to about 1e-10.
pub const LP_TOL: f64 = 1e-8;

/// A set whose Chebyshev radius is below `FLAT_TOL · scale` is treated as lower-dimensional
/// and its implicit equalities are detected and moved to equality rows.
pub const FLAT_TOL: f64 = 1e-8;

/// Default tolerance of [`crate::polytope::Polytope::approx_eq`] and containment tests
/// between polytopes, relative to the scale of the two operands.
pub const SET_TOL: f64 = 1e-7;

/// The scale never drops below this, so a set at the origin of size 0 (the point {0})
/// still gets meaningful absolute tolerances.
pub const MIN_SCALE: f64 = 1e-12;

/// Distance scale of a point set: its largest absolute coordinate (≥ [`MIN_SCALE`]).
pub fn point_scale<'a>(coords: impl IntoIterator<Item = &'a f64>) -> f64 {
    coords
        .into_iter()
        .fold(0.0_f64, |m, &x| m.max(x.abs()))
        .max(MIN_SCALE)
}

/// The accuracy promised by vertex enumeration, relative to the set's scale (largest absolute
/// vertex coordinate): every returned vertex lies within `VENUM_DELTA · scale` (Euclidean) of
/// an exact vertex of the rows as given, and every exact vertex within it of a returned one.
/// Ten times [`DIST_TOL`]: exact vertices closer than [`DUP_TOL`] (∞-norm, relative to the
/// rows' offsets) are returned as one, and the offsets' scale can exceed the vertices' by √n.
/// See `docs/polytope.md`, "Rounded input".
pub const VENUM_DELTA: f64 = 10.0 * DIST_TOL;
