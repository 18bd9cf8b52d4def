//! Linear maps, translation, scaling and coordinate projection.
//!
//! A linear map by any M (m × n; square, singular or not square) sends vertices to points
//! whose hull is M P, so it acts on the V-form (no inverse needed, flat images are fine).
//! Translation and positive scaling keep the canonical form and just move it.

use super::canonical::Canonical;
use super::error::{PolytopeError, Result};
use super::hrep::HRep;
use super::polytope::Polytope;
use nalgebra::{DMatrix, DVector};

impl Polytope {
    /// M P = {M x : x ∈ P} for any matrix M with n columns.
    pub fn linear_map(&self, m: &DMatrix<f64>) -> Result<Polytope> {
        self.check_dim(m.ncols(), "columns of the map")?;
        if m.iter().any(|x| !x.is_finite()) {
            return Err(PolytopeError::NonFinite("map matrix".into()));
        }
        let pts = self.support_points()?;
        if pts.ncols() == 0 {
            return Ok(Polytope::empty(m.nrows()));
        }
        Polytope::from_points(m * pts)
    }

    /// P + t.
    pub fn translate(&self, t: &DVector<f64>) -> Result<Polytope> {
        self.check_dim(t.len(), "translation")?;
        if t.iter().any(|x| !x.is_finite()) {
            return Err(PolytopeError::NonFinite("translation".into()));
        }
        let c = self.canonical()?;
        if c.is_empty() {
            return Ok(self.clone());
        }
        let h = HRep {
            a: c.h.a.clone(),
            b: &c.h.b + &c.h.a * t,
            ae: c.h.ae.clone(),
            be: &c.h.be + &c.h.ae * t,
        };
        let mut vertices = c.vertices.clone();
        for mut col in vertices.column_iter_mut() {
            col += t;
        }
        let mut frame = c.frame.clone().expect("non-empty");
        frame.origin += t;
        Ok(Polytope::from_canonical(
            self.dim(),
            Canonical {
                h,
                vertices,
                frame: Some(frame),
            },
        ))
    }

    /// s P for a scalar s (s = 0 gives {0}; s < 0 reflects).
    pub fn scale_by(&self, s: f64) -> Result<Polytope> {
        if !s.is_finite() {
            return Err(PolytopeError::NonFinite("scale factor".into()));
        }
        let c = self.canonical()?;
        if c.is_empty() {
            return Ok(self.clone());
        }
        if s <= 0.0 {
            return Polytope::from_points(&c.vertices * s);
        }
        let h = HRep {
            a: c.h.a.clone(),
            b: &c.h.b * s,
            ae: c.h.ae.clone(),
            be: &c.h.be * s,
        };
        let mut frame = c.frame.clone().expect("non-empty");
        frame.origin *= s;
        Ok(Polytope::from_canonical(
            self.dim(),
            Canonical {
                h,
                vertices: &c.vertices * s,
                frame: Some(frame),
            },
        ))
    }

    /// Projection onto the coordinates `dims` (in that order; each index < n).
    pub fn project(&self, dims: &[usize]) -> Result<Polytope> {
        if dims.is_empty() {
            return Err(PolytopeError::InvalidArgument(
                "projection onto no coordinates".into(),
            ));
        }
        if let Some(&bad) = dims.iter().find(|&&d| d >= self.dim()) {
            return Err(PolytopeError::InvalidArgument(format!(
                "projection index {bad} out of range for dimension {}",
                self.dim()
            )));
        }
        let mut m = DMatrix::zeros(dims.len(), self.dim());
        for (i, &d) in dims.iter().enumerate() {
            m[(i, d)] = 1.0;
        }
        self.linear_map(&m)
    }
}
