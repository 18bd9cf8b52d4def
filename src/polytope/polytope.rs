//! `Polytope`: a bounded convex polytope held as points, half-spaces, or both.
//!
//! The representation a polytope was built from is kept as given; the canonical form
//! (minimal H **and** V, see [`super::canonical`]) is computed on first need and cached, so a
//! polytope built from points answers support-function queries without any hull, and one
//! built from half-spaces is converted once however many operations follow. The cache is a
//! `OnceLock`, so polytopes are `Send + Sync` and clones share nothing mutable.

use super::canonical::Canonical;
use super::error::{PolytopeError, Result};
use super::hrep::HRep;
use super::hull::hull_of_points;
use super::venum::canonical_from_h;
use nalgebra::{DMatrix, DVector};
use std::sync::{Arc, OnceLock};

#[derive(Debug, Clone)]
enum Source {
    Empty,
    /// Built from a canonical form that is already in the cache.
    Canonical,
    Points(DMatrix<f64>),
    Halfspaces(HRep),
}

/// A bounded convex polytope in R^n (possibly empty or lower-dimensional).
#[derive(Debug, Clone)]
pub struct Polytope {
    dim: usize,
    source: Source,
    canon: OnceLock<std::result::Result<Arc<Canonical>, PolytopeError>>,
}

impl Polytope {
    /// The empty set in R^n.
    pub fn empty(dim: usize) -> Self {
        Self::with(dim, Source::Empty)
    }

    /// Convex hull of the columns of `points` (n × k).
    pub fn from_points(points: DMatrix<f64>) -> Result<Self> {
        if points.iter().any(|x| !x.is_finite()) {
            return Err(PolytopeError::NonFinite("points".into()));
        }
        let n = points.nrows();
        if points.ncols() == 0 {
            return Ok(Self::empty(n));
        }
        Ok(Self::with(n, Source::Points(points)))
    }

    /// Convex hull of points given as rows (each of length `dim`).
    pub fn from_rows(dim: usize, rows: &[Vec<f64>]) -> Result<Self> {
        let mut m = DMatrix::zeros(dim, rows.len());
        for (j, r) in rows.iter().enumerate() {
            if r.len() != dim {
                return Err(PolytopeError::DimensionMismatch {
                    what: format!("point {j}"),
                    expected: dim,
                    got: r.len(),
                });
            }
            m.set_column(j, &DVector::from_column_slice(r));
        }
        Self::from_points(m)
    }

    /// `{x : A x ≤ b, E x = f}`. Boundedness is checked on first conversion: operations on
    /// an unbounded set return [`PolytopeError::Unbounded`].
    pub fn from_hrep(h: HRep) -> Self {
        Self::with(h.dim(), Source::Halfspaces(h))
    }

    /// The box `lo ≤ x ≤ hi` (empty if some lo > hi; flat where lo = hi).
    pub fn boxed(lo: &[f64], hi: &[f64]) -> Result<Self> {
        // a full-dimensional box is its own canonical form: no LP, no polar hull; anything
        // else (and bad input, which HRep::boxed names) goes the general way
        Ok(match Canonical::of_box(lo, hi) {
            Some(c) => Self::from_canonical(lo.len(), c),
            None => Self::from_hrep(HRep::boxed(lo, hi)?),
        })
    }

    /// The single point x.
    pub fn point(x: &[f64]) -> Result<Self> {
        Self::from_points(DMatrix::from_column_slice(x.len(), 1, x))
    }

    /// A polytope whose minimal H and V are already known (trusted, e.g. from a zonotope).
    pub(crate) fn from_canonical(dim: usize, c: Canonical) -> Self {
        let p = Self::with(dim, Source::Canonical);
        let _ = p.canon.set(Ok(Arc::new(c)));
        p
    }

    fn with(dim: usize, source: Source) -> Self {
        Self {
            dim,
            source,
            canon: OnceLock::new(),
        }
    }

    /// Ambient dimension n.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The canonical form (minimal H and V), computed once.
    pub fn canonical(&self) -> Result<&Canonical> {
        let c = self.canon.get_or_init(|| {
            match &self.source {
                Source::Empty => Ok(Canonical::empty(self.dim)),
                Source::Canonical => unreachable!("the canonical form is set at construction"),
                Source::Points(p) => hull_of_points(p),
                Source::Halfspaces(h) => canonical_from_h(h),
            }
            .map(Arc::new)
        });
        match c {
            Ok(c) => Ok(c),
            Err(e) => Err(e.clone()),
        }
    }

    /// The rows exactly as given, for a set built from half-spaces (no conversion).
    pub fn given_hrep(&self) -> Option<&HRep> {
        match &self.source {
            Source::Halfspaces(h) => Some(h),
            _ => None,
        }
    }

    /// Minimal H-representation.
    pub fn hrep(&self) -> Result<&HRep> {
        Ok(&self.canonical()?.h)
    }

    /// Extreme points as columns (n × nv).
    pub fn vertices(&self) -> Result<&DMatrix<f64>> {
        Ok(&self.canonical()?.vertices)
    }

    /// Is the set empty?
    pub fn is_empty(&self) -> Result<bool> {
        match &self.source {
            Source::Empty => Ok(true),
            Source::Points(_) => Ok(false),
            Source::Halfspaces(_) | Source::Canonical => Ok(self.canonical()?.is_empty()),
        }
    }

    /// Is the set bounded? (Only an H-source can fail to be.)
    pub fn is_bounded(&self) -> Result<bool> {
        match self.canonical() {
            Ok(_) => Ok(true),
            Err(PolytopeError::Unbounded) => Ok(false),
            Err(e) => Err(e),
        }
    }

    /// Dimension of the affine hull (0 for a point; `None` for the empty set).
    pub fn affine_dim(&self) -> Result<Option<usize>> {
        let c = self.canonical()?;
        Ok((!c.is_empty()).then(|| c.affine_dim()))
    }

    /// Some H-representation: the given half-spaces if the polytope was built from them (not
    /// necessarily minimal, no conversion), else the canonical one.
    pub(crate) fn any_hrep(&self) -> Result<&HRep> {
        match &self.source {
            Source::Halfspaces(h) => Ok(h),
            _ => self.hrep(),
        }
    }

    /// The points that answer support queries: raw input points if any, else the vertices.
    pub(crate) fn support_points(&self) -> Result<&DMatrix<f64>> {
        match &self.source {
            Source::Points(p) => Ok(p),
            _ => self.vertices(),
        }
    }

    /// Support function h(d) = max_{x ∈ P} dᵀx and a maximiser (`Err(Empty)` for ∅).
    pub fn support(&self, d: &DVector<f64>) -> Result<(f64, DVector<f64>)> {
        self.check_dim(d.len(), "direction")?;
        let pts = self.support_points()?;
        if pts.ncols() == 0 {
            return Err(PolytopeError::Empty);
        }
        let mut best = (f64::NEG_INFINITY, 0);
        for (j, c) in pts.column_iter().enumerate() {
            let v = c.dot(d);
            if v > best.0 {
                best = (v, j);
            }
        }
        Ok((best.0, pts.column(best.1).into_owned()))
    }

    /// Support values in each of the rows of `dirs` (m × n).
    pub fn support_rows(&self, dirs: &DMatrix<f64>) -> Result<DVector<f64>> {
        self.check_dim(dirs.ncols(), "directions")?;
        let pts = self.support_points()?;
        if pts.ncols() == 0 {
            return Err(PolytopeError::Empty);
        }
        let prod = dirs * pts; // m × k
        Ok(DVector::from_iterator(
            dirs.nrows(),
            prod.row_iter().map(|r| r.max()),
        ))
    }

    /// Box hull: (lower corner, upper corner).
    pub fn box_hull(&self) -> Result<(DVector<f64>, DVector<f64>)> {
        let pts = self.support_points()?;
        if pts.ncols() == 0 {
            return Err(PolytopeError::Empty);
        }
        let lo = DVector::from_iterator(self.dim, pts.row_iter().map(|r| r.min()));
        let hi = DVector::from_iterator(self.dim, pts.row_iter().map(|r| r.max()));
        Ok((lo, hi))
    }

    /// Distance scale of the set (largest absolute vertex coordinate), for tolerances.
    pub fn scale(&self) -> Result<f64> {
        Ok(super::tolerance::point_scale(self.support_points()?.iter()))
    }

    pub(crate) fn check_dim(&self, got: usize, what: &str) -> Result<()> {
        if got == self.dim {
            Ok(())
        } else {
            Err(PolytopeError::DimensionMismatch {
                what: what.into(),
                expected: self.dim,
                got,
            })
        }
    }
}
