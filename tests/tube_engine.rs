//! The tube engine on the shipped cars: certificate, nonlinear invariance by simulation of the
//! true error dynamics, consistency of Algorithm 1 with the small-gain recursion, refusals.

mod common;

use common::Rng;
use nalgebra::{DMatrix, DVector};
use tubesynth::io::{to_tube_file, verify};
use tubesynth::polytope::Zonotope;
use tubesynth::tube::{
    check, mrpi, synthesize, BlockTube, MrpiOutcome, MrpiSettings, Synthesis, Tube, TubeError,
};
use tubesynth::vehicle::{Input, State, VehicleFile, DEFAULT_VEHICLE};
use tubesynth_runtime::SchemaFile;

fn default_file() -> VehicleFile {
    VehicleFile::parse(DEFAULT_VEHICLE).unwrap()
}

fn with(edit: impl Fn(&mut VehicleFile)) -> VehicleFile {
    let mut f = default_file();
    edit(&mut f);
    f
}

fn default_synthesis() -> Synthesis {
    synthesize(&default_file()).expect("the default car has a certified tube")
}

/// A point of the tightened envelope Ξ̄ (rejection sampling of the box against the slip rows).
fn sample_tightened_state(s: &Synthesis, rng: &mut Rng) -> State {
    let rows = &s.tightened.state_rows;
    let bound = |i: usize, upper: bool| {
        let mut a = [0.0; 6];
        a[i] = if upper { 1.0 } else { -1.0 };
        rows.iter()
            .find(|r| r.a == a)
            .map(|r| if upper { r.b_tight } else { -r.b_tight })
            .unwrap_or(if upper { 100.0 } else { -100.0 })
    };
    loop {
        let x = State::from_fn(|i, _| {
            let (lo, hi) = (bound(i, false), bound(i, true));
            lo + (hi - lo) * rng.uniform()
        });
        if rows
            .iter()
            .all(|r| (0..6).map(|i| r.a[i] * x[i]).sum::<f64>() <= r.b_tight)
        {
            return x;
        }
    }
}

/// A point of a zonotope: mostly vertices (sign vectors), where invariance is tightest.
fn sample_zonotope(z: &Zonotope, rng: &mut Rng, vertex: bool) -> DVector<f64> {
    let m = z.n_generators();
    let coef = DVector::from_fn(m, |_, _| {
        let u = rng.uniform();
        if vertex {
            if u < 0.5 {
                -1.0
            } else {
                1.0
            }
        } else {
            2.0 * u - 1.0
        }
    });
    z.center() + z.generators() * coef
}

fn sample_tube(t: &[BlockTube], rng: &mut Rng, vertex: bool) -> State {
    let mut e = State::zeros();
    for b in t {
        let eb = sample_zonotope(&b.z, rng, vertex);
        for (i, &s) in b.states.iter().enumerate() {
            e[s] = eb[i];
        }
    }
    e
}

/// The point of Π Z_b that maximises cᵀe (a vertex: Σ g sign(gᵀc) per block).
fn support_point(t: &[BlockTube], c: &State) -> State {
    let mut e = State::zeros();
    for b in t {
        let cb = DVector::from_fn(b.states.len(), |i, _| c[b.states[i]]);
        let signs =
            b.z.generators()
                .tr_mul(&cb)
                .map(|x| if x >= 0.0 { 1.0 } else { -1.0 });
        let eb = b.z.center() + b.z.generators() * signs;
        for (i, &s) in b.states.iter().enumerate() {
            e[s] = eb[i];
        }
    }
    e
}

fn support(t: &[BlockTube], d: &State) -> f64 {
    d.dot(&support_point(t, d))
}

/// For a random direction d: e ∈ Z maximising dᵀA_K e and w ∈ W_d maximising dᵀw — the
/// worst case of the linear part — then the true step; returns (d, e⁺).
fn worst_linear_case(s: &Synthesis, t: &[BlockTube], rng: &mut Rng) -> (State, State) {
    let d = &s.design;
    let dir = State::from_fn(|_, _| rng.normal());
    let ak = nalgebra::SMatrix::<f64, 6, 6>::from_fn(|i, j| d.ak[(i, j)]);
    let e = support_point(t, &(ak.transpose() * dir));
    let gw = nalgebra::SMatrix::<f64, 6, 6>::from_fn(|i, j| d.w_generators[(i, j)]);
    let zeta = (gw.transpose() * dir).map(|x| if x >= 0.0 { 1.0 } else { -1.0 });
    let w = gw * zeta;
    (dir, error_step_with(s, rng, &e, &w))
}

fn contains(t: &[BlockTube], e: &State) -> bool {
    t.iter().all(|b| {
        let eb = DVector::from_fn(b.states.len(), |i, _| e[b.states[i]]);
        b.z.contains_point(&eb).unwrap()
    })
}

/// One step of the true error dynamics with w a random point (or vertex) of W_d.
fn error_step(s: &Synthesis, rng: &mut Rng, e: &State, vertex: bool) -> State {
    let zeta = DVector::from_fn(6, |_, _| {
        let r = rng.uniform();
        if vertex {
            if r < 0.5 {
                -1.0
            } else {
                1.0
            }
        } else {
            2.0 * r - 1.0
        }
    });
    let w = &s.design.w_generators * zeta;
    error_step_with(s, rng, e, &State::from_fn(|i, _| w[i]))
}

/// One step of the true error dynamics: e⁺ = f_d(ξ̄ + e, ū + K e) + w − f_d(ξ̄, ū) for a
/// random nominal ξ̄ ∈ Ξ̄, ū ∈ Ū and road heading rate.
fn error_step_with(s: &Synthesis, rng: &mut Rng, e: &State, w: &State) -> State {
    let d = &s.design;
    let xi_bar = sample_tightened_state(s, rng);
    let u_bar = Input::from_fn(|j, _| {
        let (lo, hi) = (s.tightened.input_lo[j], s.tightened.input_hi[j]);
        lo + (hi - lo) * rng.uniform()
    });
    let k = nalgebra::SMatrix::<f64, 3, 6>::from_fn(|i, j| d.k[(i, j)]);
    let u = u_bar + k * e;
    for j in 0..3 {
        let (lo, hi) = (
            s.tightened.input_lo[j] - s.tightened.input_support[j],
            s.tightened.input_hi[j] + s.tightened.input_support[j],
        );
        assert!(u[j] >= lo - 1e-12 && u[j] <= hi + 1e-12, "u leaves U");
    }
    let psi_dot_d = 0.1 * (2.0 * rng.uniform() - 1.0);
    let plus = d.discrete.step(&(xi_bar + e), &u, psi_dot_d);
    let nominal = d.discrete.step(&xi_bar, &u_bar, psi_dot_d);
    plus - nominal + w
}

#[test]
fn default_car_has_a_certified_tube_with_room_left() {
    let s = default_synthesis();
    assert!(s.small_gain.margin < 1.0);
    let c = check(&s.design, &s.tube).unwrap();
    assert!(c.radius_slack > 0.0 && c.alpha_slack > 0.0 && c.disturbance_slack > 0.0);
    // a nominal plan needs room to steer: at least half of β_yf and most of the envelope
    let t = &s.tightened;
    assert!(t.input_hi[1] - t.input_lo[1] > 0.5, "{t:?}");
    for j in 0..3 {
        assert!(t.input_lo[j] < t.input_hi[j]);
    }
    for r in &t.state_rows {
        assert!(r.b_tight > 0.3 * r.b.abs() || r.b < 0.0, "{r:?}");
    }
    // the Algorithm 1 record is nested and below the tube, which lies below r̄
    let radii = s.tube.radii();
    let mut prev = vec![0.0; 6];
    for rec in &s.iteration.record {
        for i in 0..6 {
            assert!(rec.radii[i] + 1e-15 >= prev[i], "iterates not nested");
            assert!(rec.radii[i] <= radii[i] * (1.0 + 1e-9), "Ω_i ⊄ Z's box");
            assert!(radii[i] <= s.tube.r_bar[i]);
        }
        prev = rec.radii.clone();
    }
}

#[test]
fn algorithm1_radii_are_bounded_by_the_small_gain_recursion() {
    let s = default_synthesis();
    let mut r = DVector::zeros(6);
    for rec in &s.iteration.record {
        // the recursion's r_i uses the full series (the linear mRPI radii), so it dominates
        // the radii of Ω_i, which is a finite sum
        r = s.small_gain.step(&r);
        for i in 0..6 {
            assert!(
                rec.radii[i] <= r[i] * (1.0 + 1e-12),
                "{} > {}",
                rec.radii[i],
                r[i]
            );
        }
    }
    let r_star = s.small_gain.r_star.as_ref().unwrap();
    let last = &s.iteration.record.last().unwrap().radii;
    for i in 0..6 {
        assert!(
            last[i] <= r_star[i] && last[i] >= 0.95 * r_star[i],
            "{last:?} vs {r_star}"
        );
    }
}

#[test]
fn the_tube_is_invariant_for_the_true_nonlinear_error_dynamics() {
    let s = default_synthesis();
    let mut rng = Rng::new(41);
    let mut worst: f64 = 0.0;
    for trial in 0..300 {
        let vertex = trial % 3 != 0;
        let e = sample_tube(&s.tube.blocks, &mut rng, vertex);
        let next = error_step(&s, &mut rng, &e, vertex);
        assert!(
            contains(&s.tube.blocks, &next),
            "trial {trial}: e = {e:?} maps outside Z to {next:?}"
        );
        worst = worst.max(
            (0..6)
                .map(|i| next[i].abs() / s.tube.radii()[i])
                .fold(0.0, f64::max),
        );
    }
    assert!(
        worst > 0.3,
        "the samples never came near the tube's boundary ({worst})"
    );
    // the linear worst case in random directions, where the linear part alone is tight
    let mut closest = f64::INFINITY;
    for trial in 0..300 {
        let (d, next) = worst_linear_case(&s, &s.tube.blocks, &mut rng);
        assert!(
            contains(&s.tube.blocks, &next),
            "worst case {trial} leaves Z"
        );
        let h = support(&s.tube.blocks, &d);
        closest = closest.min((h - d.dot(&next)) / h);
    }
    assert!(
        closest < 0.05,
        "never within 5 % of the boundary ({closest})"
    );
}

#[test]
fn a_linear_tube_without_the_lipschitz_box_is_not_invariant() {
    // the test above has teeth: the ε-mRPI of the linear error system alone fails it
    let s = default_synthesis();
    let d = &s.design;
    let mut blocks = Vec::new();
    for b in &d.blocks {
        let nb = b.states.len();
        let a = DMatrix::from_fn(nb, nb, |i, j| d.ak[(b.states[i], b.states[j])]);
        let w = DMatrix::from_fn(nb, nb, |i, j| d.w_generators[(b.states[i], b.states[j])]);
        let wz = Zonotope::new(DVector::zeros(nb), w).unwrap();
        let settings = MrpiSettings {
            epsilon: 1e-6,
            ..MrpiSettings::default()
        };
        let MrpiOutcome::Done(m) = mrpi(&a, &wz, &settings).unwrap() else {
            panic!("mrpi hit a limit");
        };
        blocks.push(BlockTube {
            name: b.name,
            states: b.states.clone(),
            z: m.z,
            s: m.s,
            alpha: m.alpha,
            w_tilde: DMatrix::zeros(nb, 0),
        });
    }
    let mut rng = Rng::new(7);
    let escaped = (0..300)
        .filter(|_| {
            let (_, next) = worst_linear_case(&s, &blocks, &mut rng);
            !contains(&blocks, &next)
        })
        .count();
    assert!(
        escaped > 30,
        "the nonlinear term rarely mattered ({escaped} of 300)"
    );
}

#[test]
fn set_file_round_trip_verifies_in_both_formats() {
    let f = default_file();
    let s = synthesize(&f).unwrap();
    let tf = to_tube_file(&s, &f, 1.0);
    for fmt in [
        tubesynth_runtime::FileFormat::Ron,
        tubesynth_runtime::FileFormat::Json,
    ] {
        let text = tf.render(fmt).unwrap();
        let back = tubesynth_runtime::TubeFile::parse(&text, fmt).unwrap();
        assert_eq!(back, tf);
        let v = verify(&back).unwrap();
        assert!(v.certificate.radius_slack > 0.0);
        assert_eq!(v.matrix_difference, 0.0);
    }
}

fn tampered(edit: impl Fn(&mut tubesynth_runtime::TubeFile)) -> String {
    let f = default_file();
    let s = synthesize(&f).unwrap();
    let mut tf = to_tube_file(&s, &f, 1.0);
    edit(&mut tf);
    match verify(&tf) {
        Ok(_) => panic!("a tampered file verified"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn verify_rejects_tampered_files() {
    let e = tampered(|t| t.tube.blocks[0].alpha *= 0.5);
    assert!(e.contains("A_K^s W̃ ⊆ α W̃"), "{e}");
    let e = tampered(|t| t.tube.blocks[1].generators[0][3] *= 0.9);
    assert!(e.contains("stored Z"), "{e}");
    // every generator shrunk by 5 %
    let e = tampered(|t| {
        for b in &mut t.tube.blocks {
            for row in &mut b.generators {
                row.iter_mut().for_each(|x| *x *= 0.95);
            }
        }
    });
    assert!(e.contains("stored Z"), "{e}");
    let e = tampered(|t| t.tube.h.b.iter_mut().for_each(|x| *x *= 0.95));
    assert!(e.contains("tube.h.b["), "{e}");
    let e = tampered(|t| t.gain.k[1][3] *= 1.01);
    assert!(e.contains("gain.k"), "{e}");
    let e = tampered(|t| t.tube.r_bar[0] *= 0.9);
    assert!(e.contains("W̃") || e.contains("half-width"), "{e}");
    let e = tampered(|t| t.bound.jbar[0][2] *= 0.5);
    assert!(e.contains("jbar[0][2]"), "{e}");
    let e = tampered(|t| t.model.mu = 0.6);
    assert!(e.contains("model.mu"), "{e}");
    let e = tampered(|t| t.vehicle.vehicle.mu = 0.6);
    assert!(e.contains("differs from the value recomputed"), "{e}");
    let e = tampered(|t| t.tightened.input.b[2] += 0.01);
    assert!(
        e.contains("beta_yf") && e.contains("Ū exceeds U ⊖ KZ"),
        "{e}"
    );
    let e = tampered(|t| t.tightened.state.b[0] += 0.01);
    assert!(e.contains("Ξ̄ exceeds Ξ ⊖ Z"), "{e}");
    let e = tampered(|t| t.tube.blocks[0].w_tilde[0][0] *= 0.5);
    assert!(e.contains("W̃"), "{e}");
    let e = tampered(|t| t.tube.y_z *= 0.9);
    assert!(e.contains("y_z"), "{e}");
    let e = tampered(|t| t.constraints.state.b[0] += 1.0);
    assert!(e.contains("constraints"), "{e}");
}

#[test]
fn paper_bounding_stops_at_once_with_its_margin() {
    let f = with(|f| f.bounding = tubesynth::vehicle::Bounding::Paper);
    let t0 = std::time::Instant::now();
    let e = synthesize(&f).unwrap_err();
    assert!(t0.elapsed().as_secs_f64() < 5.0);
    let msg = e.to_string();
    assert!(matches!(e, TubeError::SmallGain(_)), "{msg}");
    assert!(
        msg.contains("small-gain margin") && msg.contains("≥ 1"),
        "{msg}"
    );
    assert!(!msg.contains('\n'));
}

#[test]
fn a_large_envelope_fails_the_small_gain_test_naming_the_entries() {
    let f = with(|f| {
        f.envelope.vx_p = (5.0, 25.0);
        f.envelope.yaw_rate = (-1.5, 1.5);
        f.envelope.vy_p = (-3.0, 3.0);
        f.envelope.alpha_max_deg = 20.0;
    });
    let msg = synthesize(&f).unwrap_err().to_string();
    assert!(msg.contains("small-gain margin"), "{msg}");
    assert!(msg.contains("∂g[yaw_rate]/∂"), "{msg}");
}

#[test]
fn per_step_reading_of_the_paper_w_empties_the_tightened_inputs() {
    // SPEC §6: read per step, the paper's w_max needs more than the whole β_yf range
    let f = with(|f| {
        if let tubesynth::vehicle::Disturbance::Rate(w) = &f.disturbance {
            f.disturbance = tubesynth::vehicle::Disturbance::PerStep(w.clone());
        }
    });
    let msg = synthesize(&f).unwrap_err().to_string();
    assert!(msg.contains("input beta_yf: K·Z needs"), "{msg}");
    assert!(msg.contains("too much"), "{msg}");
}

#[test]
fn limits_are_reported_not_looped() {
    let f = with(|f| f.synthesis.max_iterations = 5);
    let msg = synthesize(&f).unwrap_err().to_string();
    assert!(msg.contains("term limit 5"), "{msg}");
    let f = with(|f| f.synthesis.max_generators = 50);
    let msg = synthesize(&f).unwrap_err().to_string();
    assert!(msg.contains("generator limit 50"), "{msg}");
}

#[test]
fn a_tube_with_a_shrunken_block_fails_the_certificate() {
    let s = default_synthesis();
    let mut t: Tube = s.tube.clone();
    let b = &mut t.blocks[0];
    b.z = Zonotope::new(b.z.center().clone(), b.z.generators() * 0.99).unwrap();
    let e = check(&s.design, &t).unwrap_err().to_string();
    assert!(e.contains("stored Z"), "{e}");
}

#[test]
fn closed_form_margin_brackets_the_synthesis() {
    // Z(κ) = κ Z(1) exactly (α_s does not depend on the scale of W̃, r* is linear in w), so κ*
    // is the smallest ratio of a constraint's room to the tube's need in it; a full synthesis
    // just below κ* must certify and one just above must find an empty tightened set — also
    // for a file whose W is too large (κ* < 1) and one where the slip band binds
    use tubesynth::tube::{margin_analysis, scaled_disturbance, synthesize, TubeError};
    let base = default_file();
    let mut slip_bound = default_file();
    slip_bound.envelope.alpha_max_deg = 1.2;
    for (label, f) in [
        ("default", base.clone()),
        ("W × 10", scaled_disturbance(&base, 10.0)),
        ("tight slip", slip_bound),
    ] {
        let m = margin_analysis(&f).unwrap();
        let kappa = m.margin.kappa;
        if label == "tight slip" {
            assert_eq!(m.margin.binding, "envelope rear slip");
        }
        assert!(kappa.is_finite() && kappa > 0.0, "{label}: {kappa}");
        let below = synthesize(&scaled_disturbance(&f, kappa * (1.0 - 1e-6)));
        assert!(below.is_ok(), "{label}: κ* = {kappa}: {:?}", below.err());
        match synthesize(&scaled_disturbance(&f, kappa * (1.0 + 1e-6))) {
            Err(TubeError::Empty(msg)) => {
                let name = m
                    .margin
                    .binding
                    .trim_start_matches("envelope ")
                    .trim_start_matches("input ");
                assert!(
                    msg.contains(name),
                    "{label}: binding {} but {msg}",
                    m.margin.binding
                );
            }
            other => panic!("{label}: above κ* = {kappa}: {:?}", other.map(|_| ())),
        }
    }
    let kappa = tubesynth::tube::disturbance_margin(&base, &mut |_| {}).unwrap();
    let bisected = tubesynth::tube::bisection_margin(&base, &mut |_| {}).unwrap();
    assert!(
        bisected <= kappa && bisected >= kappa * (1.0 - 2e-3),
        "{bisected} vs {kappa}"
    );
}

#[test]
fn an_undisturbed_state_is_a_clear_error_not_a_term_limit() {
    // a zero fixed-point radius (no disturbance reaches the state) has the degenerate tube
    // {0} there; the closing must refuse it with the reason, not run to its term limit
    let f = default_file();
    let d = tubesynth::vehicle::TubeDesign::new(&f).unwrap();
    let mut sg = tubesynth::tube::SmallGain::new(&d, tubesynth::tube::Mode::Componentwise).unwrap();
    if let Some(r) = sg.r_star.as_mut() {
        r[5] = 0.0;
    }
    let settings = tubesynth::tube::settings_of(&f);
    let e = tubesynth::tube::certified_tube(&d, &sg, &settings, std::time::Instant::now())
        .unwrap_err()
        .to_string();
    assert!(e.contains("s: no disturbance reaches this state"), "{e}");
}
