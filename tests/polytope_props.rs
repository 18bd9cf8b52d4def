//! Property tests of the algebraic identities on seeded random polytopes (proptest with a
//! fixed seed: every run checks the same cases).

mod common;
use common::{rows_as_points, same_point_sets, Rng as Seeded};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use tubesynth::polytope::{Polytope, Zonotope};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x7b5e_2026),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A random polytope: the hull of 6..24 seeded points in the unit ball of R^n, n in 2..=5.
fn polytope() -> impl Strategy<Value = (usize, u64, usize)> {
    (2usize..=5, any::<u64>(), 6usize..24)
}

fn build(n: usize, seed: u64, k: usize) -> Polytope {
    Polytope::from_points(Seeded::new(seed).ball(n, k)).unwrap()
}

fn tol(p: &Polytope) -> f64 {
    1e-7 * p.scale().unwrap().max(1.0)
}

proptest! {
    #![proptest_config(config(48))]

    #[test]
    fn h_v_h_round_trip((n, seed, k) in polytope()) {
        let p = build(n, seed, k);
        let c = p.canonical().unwrap();
        let back = Polytope::from_hrep(c.h.clone());
        let cb = back.canonical().unwrap();
        prop_assert_eq!(cb.vertices.ncols(), c.vertices.ncols());
        prop_assert!(same_point_sets(&cb.vertices, &c.vertices, 1e-9));
        let again = Polytope::from_points(cb.vertices.clone()).unwrap();
        prop_assert_eq!(again.hrep().unwrap().n_ineq(), c.h.n_ineq());
        prop_assert!(same_point_sets(
            &rows_as_points(&again.hrep().unwrap().a, &again.hrep().unwrap().b),
            &rows_as_points(&c.h.a, &c.h.b),
            1e-9
        ));
    }

    #[test]
    fn hull_contains_its_points_and_facets_are_supported((n, seed, k) in polytope()) {
        let pts = Seeded::new(seed).ball(n, k);
        let p = Polytope::from_points(pts.clone()).unwrap();
        let c = p.canonical().unwrap();
        for x in pts.column_iter() {
            prop_assert!(c.h.violation(&x.into_owned()) <= 1e-12);
        }
        for i in 0..c.h.n_ineq() {
            let on = c.vertices.column_iter().filter(|v| (c.h.a.row(i).dot(&v.transpose()) - c.h.b[i]).abs() <= 1e-10).count();
            prop_assert!(on >= n, "facet {} has {} vertices", i, on);
        }
    }

    #[test]
    fn support_of_a_sum_is_the_sum_of_supports((n, seed, k) in polytope(), seed2 in any::<u64>()) {
        let p = build(n, seed, k);
        let q = build(n, seed2, 8);
        let s = p.minkowski_sum(&q).unwrap();
        let mut rng = Seeded::new(seed ^ seed2);
        for _ in 0..20 {
            let d = rng.unit_vector(n);
            let lhs = s.support(&d).unwrap().0;
            let rhs = p.support(&d).unwrap().0 + q.support(&d).unwrap().0;
            prop_assert!((lhs - rhs).abs() <= 1e-12 * (1.0 + rhs.abs()), "{} vs {}", lhs, rhs);
        }
    }

    #[test]
    fn sum_then_difference_gives_back_p((n, seed, k) in polytope(), seed2 in any::<u64>()) {
        let p = build(n, seed, k);
        let q = build(n, seed2, 6).scale_by(0.3).unwrap();
        let back = p.minkowski_sum(&q).unwrap().pontryagin_diff(&q).unwrap();
        prop_assert!(back.approx_eq_tol(&p, tol(&p)).unwrap());
    }

    #[test]
    fn difference_then_sum_is_inside_p((n, seed, k) in polytope(), seed2 in any::<u64>()) {
        let p = build(n, seed, k);
        let q = build(n, seed2, 6).scale_by(0.1).unwrap();
        let d = p.pontryagin_diff(&q).unwrap();
        if !d.is_empty().unwrap() {
            let back = d.minkowski_sum(&q).unwrap();
            prop_assert!(p.contains_tol(&back, tol(&p)).unwrap());
        }
    }

    #[test]
    fn linear_maps_distribute_over_sums((n, seed, k) in polytope(), seed2 in any::<u64>(), rows in 1usize..=5) {
        let p = build(n, seed, k);
        let q = build(n, seed2, 7);
        let mut rng = Seeded::new(seed2.rotate_left(7));
        let m = DMatrix::from_fn(rows, n, |_, _| rng.normal());
        let lhs = p.minkowski_sum(&q).unwrap().linear_map(&m).unwrap();
        let rhs = p.linear_map(&m).unwrap().minkowski_sum(&q.linear_map(&m).unwrap()).unwrap();
        prop_assert!(lhs.approx_eq_tol(&rhs, 1e-7 * lhs.scale().unwrap().max(1.0)).unwrap());
    }

    #[test]
    fn containment_survives_projection((n, seed, k) in polytope(), seed2 in any::<u64>()) {
        let p = build(n, seed, k);
        let dims: Vec<usize> = (0..n).filter(|i| (seed2 >> i) & 1 == 1).collect();
        let dims = if dims.is_empty() { vec![0] } else { dims };
        let pp = p.project(&dims).unwrap();
        // 0 is inside a ball-sampled polytope only typically; compare against the scaled copy
        // about the Chebyshev centre instead
        let c = p.chebyshev().unwrap().center;
        let shrunk = p.translate(&(-&c)).unwrap().scale_by(0.5).unwrap().translate(&c).unwrap();
        prop_assert!(pp.contains(&shrunk.project(&dims).unwrap()).unwrap());
        let x: DVector<f64> = p.vertices().unwrap().column(0).into_owned();
        let px = DVector::from_iterator(dims.len(), dims.iter().map(|&i| x[i]));
        prop_assert!(pp.contains_point(&px).unwrap());
    }

    #[test]
    fn zonotope_support_matches_its_polytope(n in 2usize..=4, m in 1usize..=7, seed in any::<u64>()) {
        let mut rng = Seeded::new(seed);
        let g = DMatrix::from_fn(n, m, |_, _| rng.normal());
        let c = DVector::from_fn(n, |_, _| rng.normal());
        let z = Zonotope::new(c, g).unwrap();
        let p = z.to_polytope(&Default::default()).unwrap();
        for _ in 0..10 {
            let d = rng.unit_vector(n);
            let (hz, xz) = z.support(&d).unwrap();
            let (hp, _) = p.support(&d).unwrap();
            prop_assert!((hz - hp).abs() <= 1e-9 * (1.0 + hz.abs()));
            prop_assert!((d.dot(&xz) - hz).abs() <= 1e-12 * (1.0 + hz.abs()));
        }
    }

    #[test]
    fn girard_reduction_contains_and_respects_its_bound(n in 2usize..=3, m in 4usize..=12, order in 1usize..=3, seed in any::<u64>()) {
        let mut rng = Seeded::new(seed);
        let z = Zonotope::new(DVector::zeros(n), DMatrix::from_fn(n, m, |_, _| rng.normal())).unwrap();
        let r = z.reduce_girard(order).unwrap();
        prop_assert!(r.zonotope.n_generators() <= order * n);
        let (pz, pr) = (z.to_polytope(&Default::default()).unwrap(), r.zonotope.to_polytope(&Default::default()).unwrap());
        prop_assert!(pr.contains(&pz).unwrap());
        let dh = pz.hausdorff(&pr).unwrap();
        prop_assert!(dh <= r.hausdorff_bound * (1.0 + 1e-9) + 1e-9, "{} > bound {}", dh, r.hausdorff_bound);
        prop_assert!(dh <= z.hausdorff_bound(&r.zonotope).unwrap() + 1e-9 || order * n >= m);
    }
}
