//! Zonotopes Z = c ⊕ G [−1, 1]^m: centre c ∈ R^n, generators as the columns of G (n × m).
//!
//! The tube iteration is a long Minkowski sum of boxes: its vertex count grows like O(i³) in
//! 4-D after i steps, its generator count only linearly. Sum = concatenated generators, linear
//! map = mapped generators, support function h_Z(d) = dᵀc + Σⱼ |gⱼᵀd| — all exact.

use super::error::{PolytopeError, Result};
use super::lp::{solve, LpStatus};
use super::tolerance::LP_TOL;
use nalgebra::{DMatrix, DVector};

/// Sine of the angle below which [`Zonotope::compact`] treats two generators as parallel.
pub const PARALLEL_SINE: f64 = 1e-13;

/// A zonotope `c ⊕ G [−1, 1]^m`.
#[derive(Debug, Clone, PartialEq)]
pub struct Zonotope {
    center: DVector<f64>,
    generators: DMatrix<f64>,
}

impl Zonotope {
    /// From a centre and generators (columns), checked for shape and finiteness.
    pub fn new(center: DVector<f64>, generators: DMatrix<f64>) -> Result<Self> {
        if generators.nrows() != center.len() {
            return Err(PolytopeError::DimensionMismatch {
                what: "generator rows".into(),
                expected: center.len(),
                got: generators.nrows(),
            });
        }
        if center
            .iter()
            .chain(generators.iter())
            .any(|x| !x.is_finite())
        {
            return Err(PolytopeError::NonFinite("zonotope".into()));
        }
        Ok(Self { center, generators })
    }

    /// The box with centre c and half-widths r (zero half-widths give no generator).
    pub fn from_box(center: &[f64], radii: &[f64]) -> Result<Self> {
        if center.len() != radii.len() {
            return Err(PolytopeError::DimensionMismatch {
                what: "box radii".into(),
                expected: center.len(),
                got: radii.len(),
            });
        }
        if radii.iter().any(|&r| r < 0.0) {
            return Err(PolytopeError::InvalidArgument("negative box radius".into()));
        }
        let n = center.len();
        let nz: Vec<usize> = (0..n).filter(|&i| radii[i] > 0.0).collect();
        let g = DMatrix::from_fn(n, nz.len(), |i, j| if i == nz[j] { radii[i] } else { 0.0 });
        Self::new(DVector::from_column_slice(center), g)
    }

    /// The single point c.
    pub fn point(c: DVector<f64>) -> Self {
        let n = c.len();
        Self {
            center: c,
            generators: DMatrix::zeros(n, 0),
        }
    }

    /// Dimension n.
    pub fn dim(&self) -> usize {
        self.center.len()
    }
    /// Centre c.
    pub fn center(&self) -> &DVector<f64> {
        &self.center
    }
    /// Generators (columns).
    pub fn generators(&self) -> &DMatrix<f64> {
        &self.generators
    }
    /// Number of generators m.
    pub fn n_generators(&self) -> usize {
        self.generators.ncols()
    }
    /// Order m / n.
    pub fn order(&self) -> f64 {
        self.n_generators() as f64 / self.dim().max(1) as f64
    }

    fn check(&self, other: usize, what: &str) -> Result<()> {
        if other == self.dim() {
            Ok(())
        } else {
            Err(PolytopeError::DimensionMismatch {
                what: what.into(),
                expected: self.dim(),
                got: other,
            })
        }
    }

    /// Z ⊕ Y (exact): centres add, generators concatenate.
    pub fn minkowski_sum(&self, other: &Zonotope) -> Result<Zonotope> {
        self.check(other.dim(), "second operand")?;
        let n = self.dim();
        let (m1, m2) = (self.n_generators(), other.n_generators());
        let mut g = DMatrix::zeros(n, m1 + m2);
        g.columns_mut(0, m1).copy_from(&self.generators);
        g.columns_mut(m1, m2).copy_from(&other.generators);
        Ok(Zonotope {
            center: &self.center + &other.center,
            generators: g,
        })
    }

    /// M Z (exact) for any M with n columns.
    pub fn linear_map(&self, m: &DMatrix<f64>) -> Result<Zonotope> {
        self.check(m.ncols(), "columns of the map")?;
        Zonotope::new(m * &self.center, m * &self.generators)
    }

    /// Z + t.
    pub fn translate(&self, t: &DVector<f64>) -> Result<Zonotope> {
        self.check(t.len(), "translation")?;
        Zonotope::new(&self.center + t, self.generators.clone())
    }

    /// h_Z(d) = dᵀc + Σ |gⱼᵀd| and a maximiser c + Σ sign(gⱼᵀd) gⱼ.
    pub fn support(&self, d: &DVector<f64>) -> Result<(f64, DVector<f64>)> {
        self.check(d.len(), "direction")?;
        let proj = self.generators.tr_mul(d);
        let mut x = self.center.clone();
        for (j, &p) in proj.iter().enumerate() {
            if p != 0.0 {
                x.axpy(p.signum(), &self.generators.column(j), 1.0);
            }
        }
        Ok((
            d.dot(&self.center) + proj.iter().map(|p| p.abs()).sum::<f64>(),
            x,
        ))
    }

    /// Support values in each row of `dirs` (k × n).
    pub fn support_rows(&self, dirs: &DMatrix<f64>) -> Result<DVector<f64>> {
        self.check(dirs.ncols(), "directions")?;
        let proj = dirs * &self.generators;
        let c = dirs * &self.center;
        Ok(DVector::from_fn(dirs.nrows(), |i, _| {
            c[i] + proj.row(i).iter().map(|p| p.abs()).sum::<f64>()
        }))
    }

    /// Half-widths of the box hull: Σⱼ |gⱼ| row-wise.
    pub fn interval_radius(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.dim(),
            self.generators
                .row_iter()
                .map(|r| r.iter().map(|x| x.abs()).sum::<f64>()),
        )
    }

    /// Box hull (lower, upper corner).
    pub fn box_hull(&self) -> (DVector<f64>, DVector<f64>) {
        let r = self.interval_radius();
        (&self.center - &r, &self.center + &r)
    }

    /// Drop zero generators and merge parallel ones (g and αg become (1 + |α|) g): the same set.
    pub fn compact(&self) -> Zonotope {
        let n = self.dim();
        let scale = self.generators.amax().max(1e-300);
        let mut kept: Vec<DVector<f64>> = Vec::new();
        'outer: for g in self.generators.column_iter() {
            let nr = g.norm();
            if nr <= 1e-14 * scale {
                continue;
            }
            for k in kept.iter_mut() {
                // parallel when the sine of the angle is at rounding level; a cosine test
                // (|cos| ≈ 1 to 1e-14) would merge generators 1e-7 rad apart, and the merged
                // sum is a strictly smaller set
                let kk = k.norm_squared();
                let residual = (g - &*k * (k.dot(&g) / kk)).norm();
                if residual <= PARALLEL_SINE * nr {
                    let kn = kk.sqrt();
                    *k *= (kn + nr) / kn;
                    continue 'outer;
                }
            }
            kept.push(g.into_owned());
        }
        let mut m = DMatrix::zeros(n, kept.len());
        for (j, k) in kept.iter().enumerate() {
            m.set_column(j, k);
        }
        Zonotope {
            center: self.center.clone(),
            generators: m,
        }
    }

    /// Membership margin: min ‖λ‖∞ s.t. c + G λ = x (an LP); x ∈ Z iff the margin ≤ 1.
    /// `None` when x − c is not in the span of G at all.
    pub fn membership_margin(&self, x: &DVector<f64>) -> Result<Option<f64>> {
        self.check(x.len(), "point")?;
        let (n, m) = (self.dim(), self.n_generators());
        let rhs = x - &self.center;
        if m == 0 {
            return Ok((rhs.amax() <= LP_TOL * x.amax().max(1.0)).then_some(0.0));
        }
        // variables (λ, t): min t, G λ = x − c, λ − t ≤ 0, −λ − t ≤ 0
        let mut e = DMatrix::zeros(n, m + 1);
        e.view_mut((0, 0), (n, m)).copy_from(&self.generators);
        let mut a = DMatrix::zeros(2 * m, m + 1);
        for j in 0..m {
            a[(j, j)] = 1.0;
            a[(j, m)] = -1.0;
            a[(m + j, j)] = -1.0;
            a[(m + j, m)] = -1.0;
        }
        let mut c = vec![0.0; m + 1];
        c[m] = 1.0;
        match solve(None, &c, &a, &vec![0.0; 2 * m], &e, rhs.as_slice())? {
            LpStatus::Optimal { x, .. } => Ok(Some(x[m].max(0.0))),
            LpStatus::Infeasible => Ok(None),
            LpStatus::Unbounded => Err(PolytopeError::Solver("membership LP unbounded".into())),
        }
    }

    /// Is x ∈ Z (up to a relative tolerance of 1e-9 on the margin)?
    pub fn contains_point(&self, x: &DVector<f64>) -> Result<bool> {
        Ok(self.membership_margin(x)?.is_some_and(|t| t <= 1.0 + 1e-9))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_algebra() {
        let z = Zonotope::new(
            DVector::from_vec(vec![1., 0.]),
            DMatrix::from_row_slice(2, 2, &[1., 1., 0., 1.]),
        )
        .unwrap();
        let (h, x) = z.support(&DVector::from_vec(vec![0., 1.])).unwrap();
        assert_eq!(h, 1.0);
        assert_eq!(x[1], 1.0);
        assert_eq!(z.interval_radius(), DVector::from_vec(vec![2., 1.]));
        let w = Zonotope::from_box(&[0., 0.], &[0.5, 0.0]).unwrap();
        let s = z.minkowski_sum(&w).unwrap();
        assert_eq!(s.n_generators(), 3);
        assert_eq!(s.interval_radius()[0], 2.5);
        let m = z
            .linear_map(&DMatrix::from_row_slice(1, 2, &[1., 1.]))
            .unwrap();
        assert_eq!((m.dim(), m.interval_radius()[0]), (1, 3.0));
        assert!(Zonotope::new(DVector::zeros(2), DMatrix::zeros(3, 1)).is_err());
        assert!(Zonotope::from_box(&[0.], &[-1.]).is_err());
    }
}
