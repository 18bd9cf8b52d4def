//! Zonotopes: exact conversion counts, 2-D projection polygons, membership, limits, reach sets.

mod common;
use common::Rng;
use nalgebra::{DMatrix, DVector};
use tubesynth::polytope::{
    reach, reach_with_input, reach_zonotope, reach_zonotope_with_input, Polytope, PolytopeError,
    Zonotope, ZonotopeLimits,
};

fn binom(n: usize, k: usize) -> usize {
    (0..k).fold(1, |acc, i| acc * (n - i) / (i + 1))
}

#[test]
fn generic_zonotopes_have_the_known_face_counts() {
    // m generators in general position in R^n: 2 C(m, n−1) facets, 2 Σ_{i<n} C(m−1, i) vertices
    let mut rng = Rng::new(11);
    for n in 2..=4 {
        for m in n..=n + 4 {
            let z = Zonotope::new(
                DVector::zeros(n),
                DMatrix::from_fn(n, m, |_, _| rng.normal()),
            )
            .unwrap();
            let p = z.to_polytope(&ZonotopeLimits::default()).unwrap();
            let c = p.canonical().unwrap();
            let vertices: usize = 2 * (0..n).map(|i| binom(m - 1, i)).sum::<usize>();
            assert_eq!(c.h.n_ineq(), 2 * binom(m, n - 1), "n = {n}, m = {m}");
            assert_eq!(c.vertices.ncols(), vertices, "n = {n}, m = {m}");
        }
    }
}

#[test]
fn box_and_flat_zonotopes() {
    let b = Zonotope::from_box(&[1.0, 2.0, 3.0], &[0.5, 1.0, 0.0]).unwrap();
    assert_eq!(b.n_generators(), 2);
    let p = b.to_polytope(&ZonotopeLimits::default()).unwrap();
    assert_eq!(p.affine_dim().unwrap(), Some(2));
    assert!(p
        .approx_eq(&Polytope::boxed(&[0.5, 1.0, 3.0], &[1.5, 3.0, 3.0]).unwrap())
        .unwrap());
    let (lo, hi) = b.box_hull();
    assert_eq!((lo[0], hi[1], lo[2]), (0.5, 3.0, 3.0));
    // a segment in R⁴ and parallel generators that merge
    let g = DMatrix::from_column_slice(4, 2, &[1., 1., 0., 0., 2., 2., 0., 0.]);
    let seg = Zonotope::new(DVector::zeros(4), g).unwrap();
    assert_eq!(seg.compact().n_generators(), 1);
    let ps = seg.to_polytope(&ZonotopeLimits::default()).unwrap();
    assert_eq!(ps.vertices().unwrap().ncols(), 2);
    assert!((ps.box_hull().unwrap().1[0] - 3.0).abs() < 1e-12);
    let pt = Zonotope::point(DVector::from_vec(vec![1.0, 2.0]))
        .to_polytope(&ZonotopeLimits::default())
        .unwrap();
    assert_eq!(pt.affine_dim().unwrap(), Some(0));
}

#[test]
fn projection_polygon_is_exact() {
    let mut rng = Rng::new(12);
    for m in [1, 2, 5, 17] {
        let z = Zonotope::new(
            DVector::from_fn(4, |_, _| rng.normal()),
            DMatrix::from_fn(4, m, |_, _| rng.normal()),
        )
        .unwrap();
        let poly = z.projection_polygon(3, 1).unwrap();
        let expect = if m == 1 { 2 } else { 2 * m };
        assert_eq!(poly.ncols(), expect);
        // every polygon vertex is on the projection's boundary: for the edge normals of the
        // polygon, the support of the projected zonotope equals the polygon's support
        let proj = z
            .linear_map(&DMatrix::from_row_slice(
                2,
                4,
                &[0., 0., 0., 1., 0., 1., 0., 0.],
            ))
            .unwrap();
        let pp = Polytope::from_points(poly.clone()).unwrap();
        assert_eq!(
            pp.vertices().unwrap().ncols(),
            expect,
            "polygon vertices are all extreme"
        );
        let k = poly.ncols();
        for e in 0..k {
            let (a, b) = (poly.column(e), poly.column((e + 1) % k));
            let normal = DVector::from_vec(vec![b[1] - a[1], a[0] - b[0]]);
            if normal.norm() == 0.0 {
                continue;
            }
            let hz = proj.support(&normal).unwrap().0;
            assert!(
                (hz - normal.dot(&a.into_owned())).abs() <= 1e-9 * (1.0 + hz.abs()),
                "edge {e}"
            );
            // counter-clockwise: the polygon's interior is on the left of each edge
            let centre = proj.center();
            assert!(normal.dot(&(centre - a)) <= 1e-12);
        }
    }
    assert!(Zonotope::from_box(&[0., 0.], &[1., 1.])
        .unwrap()
        .projection_polygon(0, 0)
        .is_err());
}

#[test]
fn membership_lp() {
    let z = Zonotope::new(
        DVector::zeros(2),
        DMatrix::from_row_slice(2, 3, &[1., 0., 1., 0., 1., 1.]),
    )
    .unwrap();
    assert!(z
        .contains_point(&DVector::from_vec(vec![1.9, 1.9]))
        .unwrap());
    assert!(!z
        .contains_point(&DVector::from_vec(vec![2.1, 2.1]))
        .unwrap());
    assert!(!z
        .contains_point(&DVector::from_vec(vec![2.0, -0.5]))
        .unwrap());
    let margin = z
        .membership_margin(&DVector::from_vec(vec![2.0, 2.0]))
        .unwrap()
        .unwrap();
    assert!((margin - 1.0).abs() < 1e-7);
    // outside the span of a flat zonotope: no λ at all
    let flat = Zonotope::new(
        DVector::zeros(2),
        DMatrix::from_column_slice(2, 1, &[1., 0.]),
    )
    .unwrap();
    assert_eq!(
        flat.membership_margin(&DVector::from_vec(vec![0.0, 0.1]))
            .unwrap(),
        None
    );
}

#[test]
fn conversion_refuses_past_the_limit() {
    let mut rng = Rng::new(13);
    let z = Zonotope::new(
        DVector::zeros(4),
        DMatrix::from_fn(4, 60, |_, _| rng.normal()),
    )
    .unwrap();
    let limits = ZonotopeLimits { max_facets: 1000 };
    match z.to_polytope(&limits) {
        Err(PolytopeError::TooLarge { needed, limit, .. }) => {
            assert_eq!(needed, binom(60, 3));
            assert_eq!(limit, 1000);
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

#[test]
fn reach_sets_agree_between_polytopes_and_zonotopes() {
    let a = DMatrix::from_row_slice(2, 2, &[0.9, 0.2, -0.1, 0.8]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 0.1]);
    let (sz, wz, uz) = (
        Zonotope::from_box(&[0.0, 0.0], &[1.0, 0.5]).unwrap(),
        Zonotope::from_box(&[0.0, 0.0], &[0.05, 0.05]).unwrap(),
        Zonotope::from_box(&[0.0], &[1.0]).unwrap(),
    );
    let lim = ZonotopeLimits::default();
    let (sp, wp, up) = (
        sz.to_polytope(&lim).unwrap(),
        wz.to_polytope(&lim).unwrap(),
        uz.to_polytope(&lim).unwrap(),
    );
    let r1 = reach(&sp, &a, &wp).unwrap();
    let r2 = reach_zonotope(&sz, &a, &wz)
        .unwrap()
        .to_polytope(&lim)
        .unwrap();
    assert!(r1.approx_eq(&r2).unwrap());
    let r3 = reach_with_input(&sp, &a, &b, &up, &wp).unwrap();
    let r4 = reach_zonotope_with_input(&sz, &a, &b, &uz, &wz)
        .unwrap()
        .to_polytope(&lim)
        .unwrap();
    assert!(r3.approx_eq(&r4).unwrap());
    assert!(r3.contains(&r1).unwrap());
    // the iteration Ω_{i+1} = A Ω_i ⊕ W from {0} is nested (0 ∈ W)
    let mut omega = Zonotope::point(DVector::zeros(2));
    let mut prev = omega.to_polytope(&lim).unwrap();
    for _ in 0..15 {
        omega = reach_zonotope(&omega, &a, &wz).unwrap();
        let cur = omega.to_polytope(&lim).unwrap();
        assert!(cur.contains(&prev).unwrap());
        prev = cur;
    }
    assert_eq!(omega.n_generators(), 30);
}

#[test]
fn compact_merges_only_truly_parallel_generators() {
    // 1e-8 rad apart: merging them would lose a sliver of width 1e-8 in (0, 1)
    let g = DMatrix::from_row_slice(2, 3, &[1.0, 1.0, -2.0, 0.0, 1e-8, 0.0]);
    let z = Zonotope::new(DVector::zeros(2), g).unwrap();
    let c = z.compact();
    assert_eq!(
        c.n_generators(),
        2,
        "(1, 0) and (−2, 0) merge, (1, 1e-8) stays"
    );
    let d = DVector::from_vec(vec![0.0, 1.0]);
    assert_eq!(c.support(&d).unwrap().0, z.support(&d).unwrap().0);
    let e = DVector::from_vec(vec![1.0, 0.0]);
    assert_eq!(c.support(&e).unwrap().0, 4.0);
}
