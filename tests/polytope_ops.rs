//! Explicit cases of the polytope algebra: known answers in 1-D to 8-D, degenerate inputs,
//! lower-dimensional operands, empty and unbounded results.

mod common;
use common::*;
use nalgebra::{DMatrix, DVector};
use tubesynth::polytope::{HRep, Polytope, PolytopeError, Zonotope, ZonotopeLimits};

fn counts(p: &Polytope) -> (usize, usize) {
    let c = p.canonical().unwrap();
    (c.h.n_ineq(), c.vertices.ncols())
}

#[test]
fn cubes_cross_polytopes_and_simplices_from_1d_to_8d() {
    for n in 1..=8 {
        // cube from H: 2n facets, 2^n vertices, volume 2^n
        let c = cube(n);
        assert_eq!(counts(&c), (2 * n, 1 << n), "cube {n}");
        assert!((c.volume().unwrap() - 2f64.powi(n as i32)).abs() < 1e-9 * 2f64.powi(n as i32));
        // cube from its vertices gives back 2n facets
        let from_v = Polytope::from_points(c.vertices().unwrap().clone()).unwrap();
        assert_eq!(counts(&from_v), (2 * n, 1 << n), "cube from V {n}");
        assert!(from_v.approx_eq(&c).unwrap());
        // cross-polytope: 2^n facets, 2n vertices, volume 2^n / n!
        let x = cross_polytope(n);
        assert_eq!(counts(&x), (1 << n, 2 * n), "cross-polytope {n}");
        let vol = 2f64.powi(n as i32) / factorial(n);
        assert!(
            (x.volume().unwrap() - vol).abs() < 1e-9 * vol,
            "cross-polytope volume {n}"
        );
        // back through H: vertex enumeration with n-fold degenerate... (2^{n-1} facets per vertex)
        let back = Polytope::from_hrep(x.hrep().unwrap().clone());
        assert_eq!(counts(&back), (1 << n, 2 * n), "cross-polytope from H {n}");
        assert!(same_point_sets(
            back.vertices().unwrap(),
            x.vertices().unwrap(),
            1e-12
        ));
        // standard simplex: n + 1 facets and vertices, volume 1/n!
        let mut s = DMatrix::zeros(n, n + 1);
        for i in 0..n {
            s[(i, i + 1)] = 1.0;
        }
        let s = Polytope::from_points(s).unwrap();
        assert_eq!(counts(&s), (n + 1, n + 1));
        assert!((s.volume().unwrap() - 1.0 / factorial(n)).abs() < 1e-12);
    }
}

#[test]
fn duplicate_and_interior_points_are_dropped() {
    let mut rng = Rng::new(1);
    let c = cube(3);
    let v = c.vertices().unwrap();
    let inner = rng.ball(3, 50) * 0.9;
    let mut all = DMatrix::zeros(3, 3 * 8 + 50);
    for k in 0..3 {
        for j in 0..8 {
            all.set_column(k * 8 + j, &v.column(j));
        }
    }
    for j in 0..50 {
        all.set_column(24 + j, &inner.column(j));
    }
    let p = Polytope::from_points(all).unwrap();
    assert_eq!(counts(&p), (6, 8));
    assert!(same_point_sets(p.vertices().unwrap(), v, 0.0));
}

#[test]
fn cube_with_face_centres_and_edge_midpoints() {
    for n in [2, 3, 4] {
        let mut pts = Vec::new();
        // all points of {-1, 0, 1}^n: corners, edge and face centres, the centre
        let total = 3usize.pow(n as u32);
        for code in 0..total {
            let mut c = code;
            let p: Vec<f64> = (0..n)
                .map(|_| {
                    let d = c % 3;
                    c /= 3;
                    d as f64 - 1.0
                })
                .collect();
            pts.push(p);
        }
        let p = Polytope::from_rows(n, &pts).unwrap();
        assert_eq!(counts(&p), (2 * n, 1 << n), "n = {n}");
        assert!(p.vertices().unwrap().iter().all(|x| x.abs() == 1.0));
    }
}

#[test]
fn many_points_on_one_facet() {
    let mut rng = Rng::new(2);
    // a pyramid over the square [-1,1]² × {0} with apex (0, 0, 1), 300 points on the base
    let mut pts = vec![
        vec![-1., -1., 0.],
        vec![1., -1., 0.],
        vec![1., 1., 0.],
        vec![-1., 1., 0.],
        vec![0., 0., 1.],
    ];
    for _ in 0..300 {
        pts.push(vec![
            rng.uniform() * 2.0 - 1.0,
            rng.uniform() * 2.0 - 1.0,
            0.0,
        ]);
    }
    let p = Polytope::from_rows(3, &pts).unwrap();
    assert_eq!(counts(&p), (5, 5));
    assert!((p.volume().unwrap() - 4.0 / 3.0).abs() < 1e-12);
    // the apex is a degenerate vertex of the H-form (4 facets meet): back through H
    let back = Polytope::from_hrep(p.hrep().unwrap().clone());
    assert_eq!(counts(&back), (5, 5));
}

#[test]
fn nearly_parallel_facets_at_1e_9_rad_are_kept_apart() {
    let theta: f64 = 1e-9;
    // square [-1, 1]² cut by a row at angle θ to x ≤ 1 through (1, 0)
    let a = DMatrix::from_row_slice(
        5,
        2,
        &[1., 0., -1., 0., 0., 1., 0., -1., theta.cos(), theta.sin()],
    );
    let b = DVector::from_vec(vec![1., 1., 1., 1., theta.cos()]);
    let p = Polytope::from_hrep(HRep::new(a, b).unwrap());
    let (f, v) = counts(&p);
    assert_eq!((f, v), (5, 5), "both nearly parallel rows are facets");
    // the vertex on the two near-parallel rows: (1, 0); the other new one: (1 − θ·1 ..., 1)
    let verts = p.vertices().unwrap();
    let has = |x: f64, y: f64, tol: f64| {
        verts
            .column_iter()
            .any(|c| (c[0] - x).abs() <= 1e-12 && (c[1] - y).abs() <= tol)
    };
    // the intersection of two lines at angle θ is conditioned like 1/θ along them
    assert!(has(1.0, 0.0, 1e-6), "{verts}");
    assert!(
        has((theta.cos() - theta.sin()) / theta.cos(), 1.0, 1e-12),
        "{verts}"
    );
    // and from points: the hull keeps the vertex that sticks out by ~θ
    let pts = vec![
        vec![-1., -1.],
        vec![1., -1.],
        vec![1. + 1e-9, 0.],
        vec![1., 1.],
        vec![-1., 1.],
    ];
    let q = Polytope::from_rows(2, &pts).unwrap();
    assert_eq!(counts(&q), (5, 5));
    // below the tolerance (1e-13 relative) the bump is treated as coplanar
    let pts = vec![
        vec![-1., -1.],
        vec![1., -1.],
        vec![1. + 1e-14, 0.],
        vec![1., 1.],
        vec![-1., 1.],
    ];
    assert_eq!(counts(&Polytope::from_rows(2, &pts).unwrap()), (4, 4));
}

#[test]
fn lower_dimensional_sets_in_r4() {
    // a segment and a square inside R⁴
    let seg = Polytope::from_rows(
        4,
        &[
            vec![0., 0., 0., 0.],
            vec![1., 1., 0., 0.],
            vec![0.5, 0.5, 0., 0.],
        ],
    )
    .unwrap();
    let c = seg.canonical().unwrap();
    assert_eq!(seg.affine_dim().unwrap(), Some(1));
    assert_eq!((c.h.n_ineq(), c.h.n_eq(), c.vertices.ncols()), (2, 3, 2));
    let sq = Polytope::from_rows(
        4,
        &[
            vec![0., 0., 1., 1.],
            vec![1., 0., 1., 1.],
            vec![0., 1., 1., 1.],
            vec![1., 1., 1., 1.],
        ],
    )
    .unwrap();
    let c = sq.canonical().unwrap();
    assert_eq!((c.h.n_ineq(), c.h.n_eq(), c.vertices.ncols()), (4, 2, 4));
    assert_eq!(sq.volume().unwrap(), 0.0);
    // Minkowski sum of a segment and a square in R⁴: a 3-D prism (6 facets, 8 vertices, 1 equality)
    let up = Polytope::from_rows(4, &[vec![0., 0., 0., 0.], vec![0., 0., 1., 0.]]).unwrap();
    let sum = up.minkowski_sum(&sq).unwrap();
    // a segment inside the square's plane adds nothing to its dimension
    assert_eq!(
        seg.minkowski_sum(&sq).unwrap().affine_dim().unwrap(),
        Some(2)
    );
    let c = sum.canonical().unwrap();
    assert_eq!(sum.affine_dim().unwrap(), Some(3));
    assert_eq!((c.h.n_ineq(), c.h.n_eq(), c.vertices.ncols()), (6, 1, 8));
    // flat H-input: the square given with equality rows converts to the same set
    let h = sq.hrep().unwrap().clone();
    let again = Polytope::from_hrep(h);
    assert!(again.approx_eq(&sq).unwrap());
    assert_eq!(again.vertices().unwrap().ncols(), 4);
    // flat H-input given by opposite inequalities (implicit equalities)
    let flat = boxed(&[0., 0., 1., 1.], &[1., 1., 1., 1.]);
    assert_eq!(flat.affine_dim().unwrap(), Some(2));
    assert!(flat.approx_eq(&sq).unwrap());
    // Pontryagin difference of a flat set by a parallel flat set, and by a transversal one
    let small = Polytope::from_rows(4, &[vec![0., 0., 0., 0.], vec![0.5, 0., 0., 0.]]).unwrap();
    let d = sq.pontryagin_diff(&small).unwrap();
    assert!((d.box_hull().unwrap().1[0] - 0.5).abs() < 1e-9);
    let across = Polytope::from_rows(4, &[vec![0., 0., 0., 0.], vec![0., 0., 0.1, 0.]]).unwrap();
    assert!(sq.pontryagin_diff(&across).unwrap().is_empty().unwrap());
    // point, support and containment on flat sets
    let x = DVector::from_vec(vec![0.5, 0.5, 1.0, 1.0]);
    assert!(sq.contains_point(&x).unwrap());
    assert!(!sq
        .contains_point(&DVector::from_vec(vec![0.5, 0.5, 1.1, 1.0]))
        .unwrap());
    assert!(sum.contains(&sq).unwrap());
}

#[test]
fn pontryagin_difference_of_a_set_by_itself_is_the_origin() {
    let mut rng = Rng::new(3);
    for n in 2..=5 {
        let p = Polytope::from_points(rng.ball(n, 20)).unwrap();
        let d = p.pontryagin_diff(&p).unwrap();
        assert!(!d.is_empty().unwrap(), "P ⊖ P must not be empty (n = {n})");
        assert_eq!(d.affine_dim().unwrap(), Some(0));
        assert!(
            d.vertices().unwrap().amax() < 1e-7,
            "{}",
            d.vertices().unwrap()
        );
    }
    let c = cube(3);
    let d = c.pontryagin_diff(&c).unwrap();
    assert_eq!(d.vertices().unwrap().ncols(), 1);
}

#[test]
fn empty_results() {
    let a = boxed(&[0., 0.], &[1., 1.]);
    let b = boxed(&[2., 0.], &[3., 1.]);
    let i = a.intersect(&b).unwrap();
    assert!(i.is_empty().unwrap());
    assert_eq!(i.vertices().unwrap().ncols(), 0);
    assert_eq!(i.volume().unwrap(), 0.0);
    let big = boxed(&[-2., -2.], &[2., 2.]);
    assert!(a.pontryagin_diff(&big).unwrap().is_empty().unwrap());
    assert!(matches!(
        a.pontryagin_diff(&Polytope::empty(2)),
        Err(PolytopeError::Empty)
    ));
    assert!(a
        .minkowski_sum(&Polytope::empty(2))
        .unwrap()
        .is_empty()
        .unwrap());
    assert!(matches!(i.chebyshev(), Err(PolytopeError::Empty)));
    // touching boxes intersect in a segment, not the empty set
    let t = boxed(&[1., 0.], &[2., 1.]);
    let seg = a.intersect(&t).unwrap();
    assert_eq!(seg.affine_dim().unwrap(), Some(1));
    // inverted bounds
    assert!(boxed(&[1.], &[0.]).is_empty().unwrap());
}

#[test]
fn unbounded_h_sets_are_reported() {
    let half = HRep::new(
        DMatrix::from_row_slice(1, 2, &[1., 0.]),
        DVector::from_vec(vec![1.]),
    )
    .unwrap();
    let strip = HRep::new(
        DMatrix::from_row_slice(2, 2, &[1., 0., -1., 0.]),
        DVector::from_vec(vec![1., 1.]),
    )
    .unwrap();
    let cone = HRep::new(
        DMatrix::from_row_slice(2, 2, &[-1., 1., -1., -1.]),
        DVector::from_vec(vec![0., 0.]),
    )
    .unwrap();
    let wedge3 = HRep::new(
        DMatrix::from_row_slice(4, 3, &[1., 0., 0., -1., 0., 0., 0., 1., 0., 0., -1., 0.]),
        DVector::from_vec(vec![1., 1., 1., 1.]),
    )
    .unwrap();
    for h in [half, strip, cone, wedge3] {
        let p = Polytope::from_hrep(h);
        assert!(!p.is_bounded().unwrap());
        assert_eq!(p.vertices().unwrap_err(), PolytopeError::Unbounded);
    }
    // no rows at all
    let none = Polytope::from_hrep(HRep::new(DMatrix::zeros(0, 2), DVector::zeros(0)).unwrap());
    assert!(!none.is_bounded().unwrap());
}

#[test]
fn linear_maps_of_every_shape() {
    let sq = cube(2);
    // singular: projection to the line x = y
    let m = DMatrix::from_row_slice(2, 2, &[0.5, 0.5, 0.5, 0.5]);
    let l = sq.linear_map(&m).unwrap();
    assert_eq!(l.affine_dim().unwrap(), Some(1));
    assert_eq!(l.vertices().unwrap().ncols(), 2);
    // non-square: R² → R³ embedding (flat image) and R³ → R²
    let up = DMatrix::from_row_slice(3, 2, &[1., 0., 0., 1., 1., 1.]);
    let e = sq.linear_map(&up).unwrap();
    assert_eq!(e.affine_dim().unwrap(), Some(2));
    assert_eq!(e.vertices().unwrap().ncols(), 4);
    let down = DMatrix::from_row_slice(2, 3, &[1., 0., 0., 0., 1., 1.]);
    let d = cube(3).linear_map(&down).unwrap();
    assert!(d.approx_eq(&boxed(&[-1., -2.], &[1., 2.])).unwrap());
    // rotation keeps the volume
    let (s, c) = (0.3f64.sin(), 0.3f64.cos());
    let r = DMatrix::from_row_slice(2, 2, &[c, -s, s, c]);
    assert!((sq.linear_map(&r).unwrap().volume().unwrap() - 4.0).abs() < 1e-12);
    // zero map
    let z = sq.linear_map(&DMatrix::zeros(2, 2)).unwrap();
    assert_eq!(z.affine_dim().unwrap(), Some(0));
    // wrong shape
    assert!(matches!(
        sq.linear_map(&DMatrix::zeros(2, 3)),
        Err(PolytopeError::DimensionMismatch { .. })
    ));
}

#[test]
fn translation_scaling_projection_product_and_union() {
    let b = boxed(&[0., 0.], &[2., 1.]);
    let t = b.translate(&DVector::from_vec(vec![1., -1.])).unwrap();
    assert!(t.approx_eq(&boxed(&[1., -1.], &[3., 0.])).unwrap());
    let s = b.scale_by(0.5).unwrap();
    assert!(s.approx_eq(&boxed(&[0., 0.], &[1., 0.5])).unwrap());
    let neg = b.scale_by(-1.0).unwrap();
    assert!(neg.approx_eq(&boxed(&[-2., -1.], &[0., 0.])).unwrap());
    let c3 = boxed(&[0., 1., 2.], &[1., 3., 5.]);
    let pr = c3.project(&[2, 0]).unwrap();
    assert!(pr.approx_eq(&boxed(&[2., 0.], &[5., 1.])).unwrap());
    assert!(c3.project(&[3]).is_err());
    let prod = b.cartesian_product(&cross_polytope(2)).unwrap();
    let (f, v) = counts(&prod);
    assert_eq!((f, v), (8, 16));
    assert!((prod.volume().unwrap() - 2.0 * 2.0).abs() < 1e-12);
    // the closed-form product agrees with the converted one
    let conv = Polytope::from_points(prod.vertices().unwrap().clone()).unwrap();
    assert!(conv.approx_eq(&prod).unwrap());
    assert_eq!(counts(&conv), (8, 16));
    let u = boxed(&[0., 0.], &[1., 1.])
        .hull_union(&boxed(&[2., 2.], &[3., 3.]))
        .unwrap();
    assert_eq!(counts(&u), (6, 6));
    assert!((u.volume().unwrap() - 5.0).abs() < 1e-12);
}

#[test]
fn support_containment_hausdorff_and_chebyshev() {
    let b = boxed(&[-1., -2.], &[1., 2.]);
    let (h, x) = b.support(&DVector::from_vec(vec![1., 1.])).unwrap();
    assert_eq!(h, 3.0);
    assert_eq!(x, DVector::from_vec(vec![1., 2.]));
    let ball = b.chebyshev().unwrap();
    assert!((ball.radius - 1.0).abs() < 1e-8 && ball.center[0].abs() < 1e-7);
    let flat = boxed(&[0., 0., 1.], &[2., 4., 1.]);
    let fb = flat.chebyshev().unwrap();
    assert_eq!(fb.radius, 0.0);
    assert!((fb.relative_radius - 1.0).abs() < 1e-7 && (fb.center[2] - 1.0).abs() < 1e-9);
    // Hausdorff distance of a box and its shift by (3, 4): 5; of nested boxes: corner distance
    let s = b.translate(&DVector::from_vec(vec![3., 4.])).unwrap();
    assert!((b.hausdorff(&s).unwrap() - 5.0).abs() < 1e-6);
    let inner = boxed(&[-0.5, -0.5], &[0.5, 0.5]);
    let expect = (0.5f64.powi(2) + 1.5f64.powi(2)).sqrt();
    assert!((b.hausdorff(&inner).unwrap() - expect).abs() < 1e-6);
    assert!(b.contains(&inner).unwrap() && !inner.contains(&b).unwrap());
    assert!(b.hausdorff(&b).unwrap() < 1e-9);
    // approximate equality: a 1e-10 perturbation is equal, 1e-3 is not
    let eps = boxed(&[-1., -2.], &[1. + 1e-10, 2.]);
    assert!(b.approx_eq(&eps).unwrap());
    let far = boxed(&[-1., -2.], &[1. + 1e-3, 2.]);
    assert!(!b.approx_eq(&far).unwrap());
}

#[test]
fn redundancy_removal_keeps_exactly_the_facets() {
    // a cube with redundant rows, a scaled duplicate and a row touching only at a vertex
    let mut rows = Vec::new();
    let mut rhs = Vec::new();
    for i in 0..3 {
        for s in [1.0, -1.0] {
            let mut r = vec![0.0; 3];
            r[i] = s;
            rows.push(r.clone());
            rhs.push(1.0);
            rows.push(r.iter().map(|x| 3.0 * x).collect());
            rhs.push(3.0); // scaled duplicate
            rows.push(r);
            rhs.push(2.0); // redundant
        }
    }
    rows.push(vec![1., 1., 1.]);
    rhs.push(3.0); // touches the cube only at (1, 1, 1): weakly redundant
    let a = DMatrix::from_fn(rows.len(), 3, |i, j| rows[i][j]);
    let p = Polytope::from_hrep(HRep::new(a, DVector::from_vec(rhs)).unwrap());
    assert_eq!(counts(&p), (6, 8));
    let h = p.hrep().unwrap();
    for i in 0..h.n_ineq() {
        assert!(
            (h.a.row(i).norm() - 1.0).abs() < 1e-15,
            "rows are normalised"
        );
        assert!((h.b[i] - 1.0).abs() < 1e-12);
    }
}

#[test]
fn conversions_are_deterministic_bit_for_bit() {
    let mut rng = Rng::new(9);
    let pts = rng.ball(4, 300);
    let p1 = Polytope::from_points(pts.clone()).unwrap();
    let p2 = Polytope::from_points(pts).unwrap();
    let (c1, c2) = (p1.canonical().unwrap(), p2.canonical().unwrap());
    assert_eq!(c1.h, c2.h);
    assert_eq!(c1.vertices, c2.vertices);
    let q1 = Polytope::from_hrep(c1.h.clone());
    let q2 = Polytope::from_hrep(c1.h.clone());
    assert_eq!(
        q1.canonical().unwrap().vertices,
        q2.canonical().unwrap().vertices
    );
}

#[test]
fn hull_and_venum_agree_on_random_sets() {
    let mut rng = Rng::new(5);
    for n in 2..=6 {
        for trial in 0..3 {
            let pts = if trial % 2 == 0 {
                rng.ball(n, 40)
            } else {
                rng.sphere(n, 25)
            };
            let p = Polytope::from_points(pts.clone()).unwrap();
            let c = p.canonical().unwrap();
            // every input point inside, every facet supported by ≥ n vertices
            for x in pts.column_iter() {
                assert!(c.h.violation(&x.into_owned()) <= 1e-10);
            }
            for i in 0..c.h.n_ineq() {
                let on = c
                    .vertices
                    .column_iter()
                    .filter(|v| (c.h.a.row(i).dot(&v.transpose()) - c.h.b[i]).abs() <= 1e-9)
                    .count();
                assert!(on >= n, "facet {i} has {on} vertices");
            }
            let back = Polytope::from_hrep(c.h.clone());
            assert!(
                same_point_sets(back.vertices().unwrap(), &c.vertices, 1e-9),
                "n = {n}: {} vs {} vertices",
                back.vertices().unwrap().ncols(),
                c.vertices.ncols()
            );
            assert!(
                (back.volume().unwrap() - p.volume().unwrap()).abs() <= 1e-9 * p.volume().unwrap()
            );
        }
    }
}

/// A point set on which quickhull once lost a point (0.21 outside a facet of the result):
/// the recovery pass must put every point inside and agree with Qhull's counts.
#[test]
fn quickhull_loses_no_point_of_the_4d_lifted_preset_vertices() {
    let text = std::fs::read_to_string("tests/fixtures/regress/hull_lost_point_4d.json").unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let pts: Vec<Vec<f64>> = serde_json::from_value(v["points"].clone()).unwrap();
    let p = Polytope::from_rows(4, &pts).unwrap();
    let h = p.hrep().unwrap();
    for x in &pts {
        let viol = h.violation(&nalgebra::DVector::from_column_slice(x));
        assert!(viol <= 1e-9, "a point is {viol:.3e} outside the hull");
    }
    assert_eq!(h.n_ineq(), v["qhull_facets"].as_u64().unwrap() as usize);
    assert_eq!(
        p.vertices().unwrap().ncols(),
        v["qhull_vertices"].as_u64().unwrap() as usize
    );
}

/// A polygon whose edges turn by tiny angles: the paper car's 2-D longitudinal tube, 296
/// generators, near-parallel edges (`tools/gen_regress_polygon.py`, areas by Qhull and by the
/// zonotope formula). The first volume code skipped an edge whenever a neighbouring vertex lay
/// within its incidence tolerance of the edge's line and came out 12 % low here.
#[test]
fn the_volume_of_a_polygon_with_near_parallel_edges_agrees_with_qhull() {
    let text =
        std::fs::read_to_string("tests/fixtures/regress/polygon_near_parallel_edges.json").unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let rows: Vec<Vec<f64>> = serde_json::from_value(v["generators"].clone()).unwrap();
    let g = DMatrix::from_fn(2, rows[0].len(), |i, j| rows[i][j]);
    let qhull = v["qhull_area"].as_f64().unwrap();
    assert!((v["det_sum_area"].as_f64().unwrap() - qhull).abs() <= 1e-12 * qhull);
    let z = Zonotope::new(DVector::zeros(2), g).unwrap();
    let det_sum = z.volume(1_000_000).unwrap();
    assert!(
        (det_sum - qhull).abs() <= 1e-9 * qhull,
        "{det_sum} vs {qhull}"
    );
    let exact = z.to_polytope(&ZonotopeLimits::default()).unwrap();
    let from_h = exact.volume().unwrap();
    assert!(
        (from_h - qhull).abs() <= 1e-9 * qhull,
        "{from_h} vs {qhull}"
    );
    let hull = Polytope::from_points(z.projection_polygon(0, 1).unwrap()).unwrap();
    let from_v = hull.volume().unwrap();
    assert!(
        (from_v - qhull).abs() <= 1e-9 * qhull,
        "{from_v} vs {qhull}"
    );
}

/// A 3-D hull of 37 points with near-duplicates: the default quickhull lost a point 3.6e-3
/// outside a facet (found by `simplify`); Qhull's vertex count is recorded.
#[test]
fn quickhull_loses_no_point_of_near_duplicate_3d_points() {
    let text = std::fs::read_to_string("tests/fixtures/regress/hull_lost_point_3d.json").unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let pts: Vec<Vec<f64>> = serde_json::from_value(v["points"].clone()).unwrap();
    let p = Polytope::from_rows(3, &pts).unwrap();
    let h = p.hrep().unwrap();
    for x in &pts {
        // within quickhull's recovery threshold (1e4 tolerances, 1e-7 relative): nearer points
        // are the visibility test's rounding
        let viol = h.violation(&DVector::from_column_slice(x));
        assert!(viol <= 1e-7, "a point is {viol:.3e} outside the hull");
    }
    let qhull = v["qhull_vertices"].as_u64().unwrap() as usize;
    let ours = p.vertices().unwrap().ncols();
    // near-duplicates (1e-10 apart) may count once or twice
    assert!(ours.abs_diff(qhull) <= 5, "{ours} vs Qhull's {qhull}");
}
