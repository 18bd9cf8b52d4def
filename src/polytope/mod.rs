//! Polytope and zonotope algebra in any dimension (tested 1-D to 8-D), in f64.
//!
//! * [`Polytope`] — a bounded convex polytope held as points (V), half-spaces (H) or both,
//!   converting lazily to a cached **canonical form**: minimal H (unit facet rows, equality
//!   rows for the affine hull of a flat set) and minimal V (extreme points only).
//! * Facet enumeration by quickhull ([`hull`]), vertex enumeration and redundancy removal by
//!   polar duality ([`venum`]); both handle duplicates, coplanar points, degenerate vertices
//!   and lower-dimensional sets, and report unbounded H-sets as [`PolytopeError::Unbounded`].
//! * Operations: support function, containment, approximate equality, Hausdorff distance,
//!   intersection, Cartesian product, linear maps, translation, scaling, projection, Minkowski
//!   sum, Pontryagin difference, hull of a union, box hull, Chebyshev ball, volume.
//! * [`Zonotope`] — centre + generators, for the long Minkowski sums of the tube iteration:
//!   exact sum, map, support function, box hull, conversion, 2-D projection, Girard reduction.
//! * [`reach`] sets of linear systems for both.
//!
//! Tolerances are named in [`tolerance`] and scaled to the data. Results are deterministic:
//! no randomness, fixed iteration orders, no hash-order dependence.
//!
//! ```
//! use tubesynth::polytope::Polytope;
//! use nalgebra::DVector;
//! let square = Polytope::boxed(&[-1.0, -1.0], &[1.0, 1.0]).unwrap();
//! let small = Polytope::boxed(&[-0.25, -0.5], &[0.25, 0.5]).unwrap();
//! let tight = square.pontryagin_diff(&small).unwrap();     // [-0.75, 0.75] × [-0.5, 0.5]
//! assert!((tight.volume().unwrap() - 1.5).abs() < 1e-9);
//! let back = tight.minkowski_sum(&small).unwrap();
//! assert!(back.approx_eq(&square).unwrap());
//! let (h, _) = square.support(&DVector::from_vec(vec![1.0, 1.0])).unwrap();
//! assert_eq!(h, 2.0);
//! ```

pub mod affine;
pub mod canonical;
pub mod chebyshev;
pub mod containment;
pub mod error;
pub mod facets;
pub mod hrep;
pub mod hull;
pub mod intersect;
pub mod lp;
pub mod minkowski;
#[allow(clippy::module_inception)]
pub mod polytope;
pub mod pontryagin;
pub mod quickhull;
pub mod reach;
mod ridges;
pub mod simplify;
pub mod tolerance;
pub mod transform;
pub mod venum;
pub mod volume;
pub mod zonotope;
pub mod zonotope_convert;
pub mod zonotope_detect;
pub mod zonotope_reduce;
pub mod zonotope_volume;

pub use chebyshev::ChebyshevBall;
pub use error::{PolytopeError, Result};
pub use hrep::HRep;
pub use polytope::Polytope;
pub use reach::{reach, reach_with_input, reach_zonotope, reach_zonotope_with_input};
pub use simplify::{simplify, Simplified, SimplifySettings};
pub use zonotope::Zonotope;
pub use zonotope_convert::ZonotopeLimits;
pub use zonotope_detect::DETECT_TOL;
pub use zonotope_reduce::Reduced;
pub use zonotope_volume::VolumeBracket;
