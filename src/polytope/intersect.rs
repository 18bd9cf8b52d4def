//! Intersection and Cartesian product.
//!
//! P ∩ Q stacks the rows of both H-forms (redundancy is removed on conversion). P × Q is
//! known in closed form: its facets are (facet of P) × Q and P × (facet of Q), its vertices
//! all pairs of vertices, its affine hull the product of the two — so no conversion is run.

use super::affine::AffineFrame;
use super::canonical::Canonical;
use super::error::Result;
use super::hrep::HRep;
use super::polytope::Polytope;
use nalgebra::{DMatrix, DVector};

impl Polytope {
    /// P ∩ Q.
    pub fn intersect(&self, other: &Polytope) -> Result<Polytope> {
        self.check_dim(other.dim(), "second operand")?;
        let h = self.hrep()?.stack(other.hrep()?)?;
        Ok(Polytope::from_hrep(h))
    }

    /// P × Q ⊂ R^{n+m}.
    pub fn cartesian_product(&self, other: &Polytope) -> Result<Polytope> {
        let (n, m) = (self.dim(), other.dim());
        let (cp, cq) = (self.canonical()?, other.canonical()?);
        if cp.is_empty() || cq.is_empty() {
            return Ok(Polytope::empty(n + m));
        }
        let block = |x: &DMatrix<f64>, y: &DMatrix<f64>| {
            let mut z = DMatrix::zeros(x.nrows() + y.nrows(), x.ncols() + y.ncols());
            z.view_mut((0, 0), x.shape()).copy_from(x);
            z.view_mut((x.nrows(), x.ncols()), y.shape()).copy_from(y);
            z
        };
        let cat = |x: &DVector<f64>, y: &DVector<f64>| {
            DVector::from_iterator(x.len() + y.len(), x.iter().chain(y.iter()).copied())
        };
        let h = HRep {
            a: block(&cp.h.a, &cq.h.a),
            b: cat(&cp.h.b, &cq.h.b),
            ae: block(&cp.h.ae, &cq.h.ae),
            be: cat(&cp.h.be, &cq.h.be),
        };
        let (vp, vq) = (&cp.vertices, &cq.vertices);
        let mut vertices = DMatrix::zeros(n + m, vp.ncols() * vq.ncols());
        let mut k = 0;
        for p in vp.column_iter() {
            for q in vq.column_iter() {
                vertices.set_column(k, &cat(&p.into_owned(), &q.into_owned()));
                k += 1;
            }
        }
        let (fp, fq) = (
            cp.frame.as_ref().expect("non-empty"),
            cq.frame.as_ref().expect("non-empty"),
        );
        let frame = AffineFrame {
            origin: cat(&fp.origin, &fq.origin),
            basis: block(&fp.basis, &fq.basis),
            complement: block(&fp.complement, &fq.complement),
            simplex: vec![],
        };
        Ok(Polytope::from_canonical(
            n + m,
            Canonical {
                h,
                vertices,
                frame: Some(frame),
            },
        ))
    }
}
