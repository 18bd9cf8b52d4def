//! The bounds on g are sound (≥ every one of 10⁵ seeded samples over Ξ) and tight (the
//! samples come within a stated factor of them).

use nalgebra::SMatrix;
use tubesynth::vehicle::{
    discretise, nonlinearity_bounds, BicycleModel, Envelope, State, VehicleParams,
};

struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn setup() -> (BicycleModel, Envelope, SMatrix<f64, 6, 6>) {
    let model = BicycleModel::new(VehicleParams::gao2014(0.5), 50.0 / 3.6).unwrap();
    let env = Envelope {
        lo: [-1.0, 12.0, -0.6, -0.2, -3.5, f64::NEG_INFINITY],
        hi: [1.0, 16.0, 0.6, 0.2, 3.5, f64::INFINITY],
        alpha_max: 4f64.to_radians(),
    };
    let gamma = discretise(&model, 0.05).unwrap().gamma;
    (model, env, gamma)
}

/// A seeded point of Ξ (rejection sampling of the slip bound; s drawn from a finite range).
fn sample(rng: &mut Rng, model: &BicycleModel, env: &Envelope) -> State {
    let pb = model.params.p() + model.params.b;
    loop {
        let x = State::from_fn(|i, _| {
            if i == 5 {
                rng.uniform(0.0, 100.0)
            } else {
                rng.uniform(env.lo[i], env.hi[i])
            }
        });
        if (x[0] - pb * x[2]).abs() <= env.slip_bound() {
            return x;
        }
    }
}

#[test]
fn jacobian_bound_is_sound_and_tight() {
    let (model, env, gamma) = setup();
    let bounds = nonlinearity_bounds(&model, &env, &gamma).unwrap();
    let mut rng = Rng(0x5eed_2026);
    let mut seen = SMatrix::<f64, 6, 6>::zeros();
    for _ in 0..100_000 {
        let x = sample(&mut rng, &model, &env);
        let j = model.jacobian_g(&x).abs();
        for k in 0..36 {
            assert!(
                j[k] <= bounds.jbar[k],
                "entry {k}: sample {} above bound {}",
                j[k],
                bounds.jbar[k]
            );
            seen[k] = seen[k].max(j[k]);
        }
    }
    // tightness: every non-zero entry is approached to within 10 % by the samples
    let mut worst: f64 = 1.0;
    for k in 0..36 {
        if bounds.jbar[k] > 0.0 {
            worst = worst.min(seen[k] / bounds.jbar[k]);
        } else {
            assert_eq!(seen[k], 0.0);
        }
    }
    eprintln!("J̄: worst sampled/bound ratio over the non-zero entries {worst:.4}");
    assert!(worst >= 0.9, "J̄ is looser than documented: {worst}");
}

#[test]
fn lipschitz_bounds_are_sound_on_pairs() {
    let (model, env, gamma) = setup();
    let bounds = nonlinearity_bounds(&model, &env, &gamma).unwrap();
    let mut rng = Rng(0xbeef_2026);
    let (mut l_seen, mut ld_seen): (f64, f64) = (0.0, 0.0);
    for i in 0..100_000 {
        let x = sample(&mut rng, &model, &env);
        // half the pairs are close (they probe the local Jacobian), half far apart
        let y = if i % 2 == 0 {
            loop {
                let y = x + State::from_fn(|_, _| rng.uniform(-1e-3, 1e-3));
                let pb = model.params.p() + model.params.b;
                let inside = (0..5).all(|k| y[k] >= env.lo[k] && y[k] <= env.hi[k])
                    && (y[0] - pb * y[2]).abs() <= env.slip_bound();
                if inside {
                    break y;
                }
            }
        } else {
            sample(&mut rng, &model, &env)
        };
        let (dg, dx) = (model.g(&x) - model.g(&y), x - y);
        // componentwise, as the tube uses it: |g(x) − g(y)| ≤ J̄ |x − y| and the discrete analogue
        let cw = bounds.jbar * dx.abs();
        let cwd = bounds.jbar_d * dx.abs();
        let gdg = gamma * dg;
        for k in 0..6 {
            assert!(dg[k].abs() <= cw[k] * (1.0 + 1e-9) + 1e-15, "component {k}");
            assert!(
                gdg[k].abs() <= cwd[k] * (1.0 + 1e-9) + 1e-15,
                "discrete component {k}"
            );
        }
        let l = dg.norm() / dx.norm();
        let ld = gdg.norm() / dx.norm();
        assert!(
            l <= bounds.lipschitz,
            "pair ratio {l} above L = {}",
            bounds.lipschitz
        );
        assert!(
            ld <= bounds.lipschitz_d,
            "pair ratio {ld} above L_d = {}",
            bounds.lipschitz_d
        );
        l_seen = l_seen.max(l);
        ld_seen = ld_seen.max(ld);
    }
    eprintln!("L = {:.4}, largest pair ratio {l_seen:.4} (factor {:.2}); L_d = {:.5}, largest {ld_seen:.5} (factor {:.2})",
        bounds.lipschitz, bounds.lipschitz / l_seen, bounds.lipschitz_d, bounds.lipschitz_d / ld_seen);
    // documented looseness of the single-constant bounds (docs: within a factor of 2)
    assert!(bounds.lipschitz <= 2.0 * l_seen);
    assert!(bounds.lipschitz_d <= 2.0 * ld_seen);
}

#[test]
fn bad_envelopes_are_refused() {
    let (model, env, gamma) = setup();
    let mut e = env;
    e.lo[1] = 0.0;
    assert!(nonlinearity_bounds(&model, &e, &gamma)
        .unwrap_err()
        .to_string()
        .starts_with("vx_p:"));
    let mut e = env;
    e.hi[3] = -1.0;
    assert!(nonlinearity_bounds(&model, &e, &gamma)
        .unwrap_err()
        .to_string()
        .contains("is above upper bound"));
    let mut e = env;
    e.hi[0] = f64::INFINITY;
    assert!(nonlinearity_bounds(&model, &e, &gamma).is_err());
    let mut e = env;
    e.alpha_max = 0.0;
    assert!(nonlinearity_bounds(&model, &e, &gamma)
        .unwrap_err()
        .to_string()
        .starts_with("alpha_max:"));
}
