//! Randomised scenarios: the scenario key `randomise`, seeded draws per trial of what a
//! validation campaign varies (ISO 21448 asks for the rate of a hazard over the scenario space,
//! not over the disturbance alone).
//!
//! Each quantity is a [`Draw`]: fixed, uniform on [lo, hi], or a normal truncated to [lo, hi].
//! The truncated normal is drawn by inversion, x = μ + σ Φ⁻¹(Φ(a) + u (Φ(b) − Φ(a))) with
//! a, b the standardised bounds, so one uniform number gives one draw: no rejection loop, and
//! the stream stays aligned however narrow the bounds.
//!
//! Trial i's draws come from streams of `seed + i` alone, one stream per key (the key's name is
//! hashed into the seed), so adding a key leaves every other key's draws, and the disturbance
//! draws, as they were; and any subset of the trials, run anywhere, gets exactly the draws it
//! gets in the full run.

use super::noise::Noise;
use super::scenario_parts::{Friction, FrictionPatch, Initial, ScenarioObstacle};
use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};

/// The most obstacles or friction patches one trial may draw.
pub const MAX_COUNT: usize = 32;
/// A normal's bounds must keep some mass: a standardised bound beyond this many σ on the wrong
/// side leaves too little for the inversion to resolve in double precision.
const MAX_SIGMAS_OUTSIDE: f64 = 8.0;

/// One randomised quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Draw {
    /// Always this value.
    Fixed(f64),
    /// Uniform on [lo, hi].
    Uniform(f64, f64),
    /// Normal with this mean and standard deviation, truncated to [lo, hi].
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
}

impl Draw {
    /// The smallest and largest value it can take.
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Self::Fixed(x) => (x, x),
            Self::Uniform(lo, hi) | Self::Normal { lo, hi, .. } => (lo, hi),
        }
    }

    /// Well formed, and within `[min, max]` (`open_min`: strictly above `min`).
    fn check(&self, key: &str, min: f64, max: f64, open_min: bool) -> Result<(), String> {
        let (lo, hi) = self.bounds();
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(format!("randomise.{key}: {self:?}: bounds must be finite"));
        }
        if lo > hi {
            return Err(format!("randomise.{key}: {self:?}: lo must not exceed hi"));
        }
        if let Self::Normal { mean, sd, .. } = *self {
            if !(mean.is_finite() && sd.is_finite() && sd > 0.0) {
                return Err(format!(
                    "randomise.{key}: {self:?}: needs a finite mean and sd > 0"
                ));
            }
            if (lo - mean) / sd > MAX_SIGMAS_OUTSIDE || (hi - mean) / sd < -MAX_SIGMAS_OUTSIDE {
                return Err(format!(
                    "randomise.{key}: {self:?}: [lo, hi] lies more than {MAX_SIGMAS_OUTSIDE} sd from the mean"
                ));
            }
        }
        let below = if open_min { lo <= min } else { lo < min };
        if below || hi > max {
            let open = if open_min { "(" } else { "[" };
            return Err(format!(
                "randomise.{key}: {self:?}: must lie in {open}{min}, {max}]"
            ));
        }
        Ok(())
    }

    /// One draw from `n`.
    pub fn sample(&self, n: &mut Noise) -> f64 {
        match *self {
            Self::Fixed(x) => x,
            Self::Uniform(lo, hi) => n.uniform(lo, hi),
            Self::Normal { mean, sd, lo, hi } => {
                let u = n.unit();
                let std = Normal::standard();
                let (a, b) = (std.cdf((lo - mean) / sd), std.cdf((hi - mean) / sd));
                let p = (a + u * (b - a)).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON);
                (mean + sd * std.inverse_cdf(p)).clamp(lo, hi)
            }
        }
    }
}

/// A count drawn uniformly from lo..=hi.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Count(pub usize, pub usize);

impl Count {
    fn check(&self, key: &str) -> Result<(), String> {
        if self.0 > self.1 || self.1 > MAX_COUNT {
            return Err(format!(
                "randomise.{key}: ({}, {}) must satisfy lo ≤ hi ≤ {MAX_COUNT}",
                self.0, self.1
            ));
        }
        Ok(())
    }

    fn sample(&self, n: &mut Noise) -> usize {
        self.0 + (n.next_u64() % (self.1 - self.0 + 1) as u64) as usize
    }
}

/// The obstacles of a trial: a drawn count, each with drawn centre and size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleDraws {
    /// How many.
    pub count: Count,
    /// Centre along the road (m); the obstacles are sorted along the road.
    pub s_o: Draw,
    /// Centre offset (m).
    pub y_o: Draw,
    /// Semi-axis along the road, car included (m).
    pub a_o: Draw,
    /// Semi-axis across, car included (m).
    pub b_o: Draw,
    /// When each becomes visible to the MPC (s).
    #[serde(default = "zero_draw")]
    pub appear_s: Draw,
    /// The k-th obstacle along the road (from 0) is moved k · `min_gap_m` further, so that
    /// consecutive centres lie at least this far apart (m; a car needs room to swerve back).
    #[serde(default)]
    pub min_gap_m: f64,
    /// Read `y_o` as a distance from the centre line and put the obstacles on alternate sides,
    /// the first on a side drawn at random (the paper's §7.1 layout; an obstacle centred on the
    /// line leaves a linearised avoidance constraint no side to prefer).
    #[serde(default)]
    pub alternate_sides: bool,
}

fn zero_draw() -> Draw {
    Draw::Fixed(0.0)
}

/// The road friction of a trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum FrictionDraw {
    /// One μ for the whole trial.
    Constant(Draw),
    /// μ `base` except on a drawn number of patches, each starting at `from_s` and `length_m`
    /// long with its own μ.
    Patches {
        /// μ off the patches.
        base: Draw,
        /// How many patches.
        count: Count,
        /// Where each starts along the road (m).
        from_s: Draw,
        /// How long each is (m).
        length_m: Draw,
        /// μ on each.
        mu: Draw,
    },
    /// The §7.2 process: μ uniform in [lo, hi], redrawn every `period_s`, with lo and hi
    /// themselves drawn per trial (swapped if drawn in the wrong order).
    Process {
        /// Lower end.
        lo: Draw,
        /// Upper end.
        hi: Draw,
        /// Redraw period (s).
        period_s: Draw,
    },
}

/// The scenario key `randomise`: every quantity left out keeps the scenario's fixed value.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Randomise {
    /// Replaces the scenario's `obstacles`.
    #[serde(default)]
    pub obstacles: Option<ObstacleDraws>,
    /// The initial lateral offset e_y (m).
    #[serde(default)]
    pub initial_e_y: Option<Draw>,
    /// The initial heading error e_ψ (rad).
    #[serde(default)]
    pub initial_e_psi: Option<Draw>,
    /// The speed (m/s): the start speed and the driver's reference speed throughout.
    #[serde(default)]
    pub speed: Option<Draw>,
    /// Multiplies the scenario's `speed_profile` speeds (and the start speed), for a profile
    /// drawn as a whole.
    #[serde(default)]
    pub speed_profile_scale: Option<Draw>,
    /// Replaces the scenario's `friction`.
    #[serde(default)]
    pub friction: Option<FrictionDraw>,
    /// Multiplies the scenario's disturbance scale (≥ 0; > 1 leaves W on purpose).
    #[serde(default)]
    pub w_scale: Option<Draw>,
}

/// What `randomise` drew for one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialDraws {
    /// Obstacles (`None`: the scenario's).
    pub obstacles: Option<Vec<ScenarioObstacle>>,
    /// Start.
    pub initial: Initial,
    /// The driver's reference speed.
    pub speed_profile: Vec<(f64, f64)>,
    /// Friction (`None`: the scenario's).
    pub friction: Option<Friction>,
    /// The factor on the disturbance scale.
    pub w_scale: f64,
}

const MU_MAX: f64 = 1.5;

/// The stream of one key of trial `i`: FNV-1a of the key's name mixed into `seed + i`.
fn stream(seed: u64, i: usize, key: &str) -> Noise {
    let h = key.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    });
    Noise::new(seed.wrapping_add(i as u64) ^ h)
}

impl Randomise {
    /// Every draw well formed and in its physical range; the message names the key.
    pub fn validate(&self) -> Result<(), String> {
        if let Some(o) = &self.obstacles {
            o.count.check("obstacles.count")?;
            o.s_o.check("obstacles.s_o", -1e4, 1e4, false)?;
            o.y_o.check("obstacles.y_o", -50.0, 50.0, false)?;
            o.a_o.check("obstacles.a_o", 0.0, 1e3, true)?;
            o.b_o.check("obstacles.b_o", 0.0, 1e3, true)?;
            o.appear_s.check("obstacles.appear_s", 0.0, 600.0, false)?;
            if o.alternate_sides && o.y_o.bounds().0 < 0.0 {
                return Err(format!(
                    "randomise.obstacles.y_o: {:?}: with alternate_sides it is a distance, ≥ 0",
                    o.y_o
                ));
            }
            if !(o.min_gap_m.is_finite() && (0.0..=1e3).contains(&o.min_gap_m)) {
                return Err(format!(
                    "randomise.obstacles.min_gap_m: {} must lie in [0, 1000] m",
                    o.min_gap_m
                ));
            }
        }
        if let Some(d) = &self.initial_e_y {
            d.check("initial_e_y", -50.0, 50.0, false)?;
        }
        if let Some(d) = &self.initial_e_psi {
            d.check("initial_e_psi", -1.5, 1.5, false)?;
        }
        if let Some(d) = &self.speed {
            d.check("speed", 1.0, 100.0, true)?;
        }
        if let Some(d) = &self.speed_profile_scale {
            d.check("speed_profile_scale", 0.0, 10.0, true)?;
        }
        if self.speed.is_some() && self.speed_profile_scale.is_some() {
            return Err(
                "randomise.speed_profile_scale: give either `speed` or `speed_profile_scale`"
                    .into(),
            );
        }
        match &self.friction {
            None => {}
            Some(FrictionDraw::Constant(d)) => d.check("friction.Constant", 0.0, MU_MAX, true)?,
            Some(FrictionDraw::Patches {
                base,
                count,
                from_s,
                length_m,
                mu,
            }) => {
                base.check("friction.base", 0.0, MU_MAX, true)?;
                count.check("friction.count")?;
                from_s.check("friction.from_s", -1e4, 1e4, false)?;
                length_m.check("friction.length_m", 0.0, 1e4, true)?;
                mu.check("friction.mu", 0.0, MU_MAX, true)?;
            }
            Some(FrictionDraw::Process { lo, hi, period_s }) => {
                lo.check("friction.lo", 0.0, MU_MAX, true)?;
                hi.check("friction.hi", 0.0, MU_MAX, true)?;
                period_s.check("friction.period_s", 0.0, 600.0, true)?;
            }
        }
        if let Some(d) = &self.w_scale {
            d.check("w_scale", 0.0, 100.0, false)?;
        }
        Ok(())
    }

    /// Trial `i`'s draws, from the scenario's fixed `initial` and `speed_profile`.
    pub fn trial(
        &self,
        seed: u64,
        i: usize,
        initial: Initial,
        speed_profile: &[(f64, f64)],
    ) -> TrialDraws {
        let obstacles = self.obstacles.as_ref().map(|o| {
            let mut n = stream(seed, i, "obstacles");
            let (gap, alternate) = (o.min_gap_m, o.alternate_sides);
            let count = o.count.sample(&mut n);
            let mut v: Vec<ScenarioObstacle> = (0..count)
                .map(|_| ScenarioObstacle {
                    s_o: o.s_o.sample(&mut n),
                    y_o: o.y_o.sample(&mut n),
                    a_o: o.a_o.sample(&mut n),
                    b_o: o.b_o.sample(&mut n),
                    appear_s: o.appear_s.sample(&mut n),
                })
                .collect();
            v.sort_by(|a, b| a.s_o.total_cmp(&b.s_o));
            let first_left = n.next_u64() & 1 == 0;
            for (k, o) in v.iter_mut().enumerate() {
                o.s_o += k as f64 * gap;
                if alternate && (k % 2 == 0) != first_left {
                    o.y_o = -o.y_o;
                }
            }
            v
        });
        let draw = |d: &Option<Draw>, key: &str| d.map(|d| d.sample(&mut stream(seed, i, key)));
        let mut initial = Initial {
            e_y: draw(&self.initial_e_y, "initial_e_y").unwrap_or(initial.e_y),
            e_psi: draw(&self.initial_e_psi, "initial_e_psi").unwrap_or(initial.e_psi),
            ..initial
        };
        let mut profile = speed_profile.to_vec();
        if let Some(v) = draw(&self.speed, "speed") {
            initial.speed = v;
            profile = vec![(0.0, v)];
        }
        if let Some(f) = draw(&self.speed_profile_scale, "speed_profile_scale") {
            initial.speed *= f;
            for p in &mut profile {
                p.1 *= f;
            }
        }
        let friction = self.friction.as_ref().map(|f| {
            let mut n = stream(seed, i, "friction");
            match f {
                FrictionDraw::Constant(d) => Friction::Constant(d.sample(&mut n)),
                FrictionDraw::Patches {
                    base,
                    count,
                    from_s,
                    length_m,
                    mu,
                } => {
                    let base = base.sample(&mut n);
                    let k = count.sample(&mut n);
                    let mut patches: Vec<FrictionPatch> = (0..k)
                        .map(|_| {
                            let from = from_s.sample(&mut n);
                            FrictionPatch {
                                from_s: from,
                                to_s: from + length_m.sample(&mut n),
                                mu: mu.sample(&mut n),
                            }
                        })
                        .collect();
                    // the first patch that covers a position rules it (Friction::at_position)
                    patches.sort_by(|a, b| a.from_s.total_cmp(&b.from_s));
                    Friction::Patches { base, patches }
                }
                FrictionDraw::Process { lo, hi, period_s } => {
                    let (a, b) = (lo.sample(&mut n), hi.sample(&mut n));
                    Friction::Uniform {
                        lo: a.min(b),
                        hi: a.max(b),
                        period_s: period_s.sample(&mut n),
                    }
                }
            }
        });
        TrialDraws {
            obstacles,
            initial,
            speed_profile: profile,
            friction,
            w_scale: draw(&self.w_scale, "w_scale").unwrap_or(1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn initial() -> Initial {
        Initial {
            speed: 13.9,
            e_y: 0.0,
            e_psi: 0.0,
        }
    }

    #[test]
    fn truncated_normal_stays_in_bounds_with_the_right_mean() {
        // N(0, 1) truncated to [0, ∞) in effect: the half-normal, mean √(2/π)
        let d = Draw::Normal {
            mean: 0.0,
            sd: 1.0,
            lo: 0.0,
            hi: 40.0,
        };
        let mut n = Noise::new(5);
        let xs: Vec<f64> = (0..40_000).map(|_| d.sample(&mut n)).collect();
        assert!(xs.iter().all(|x| (0.0..=40.0).contains(x)));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let half_normal = (2.0 / std::f64::consts::PI).sqrt();
        assert!((mean - half_normal).abs() < 0.01, "{mean} vs {half_normal}");
        // a narrow window far in the tail still answers inside it
        let tail = Draw::Normal {
            mean: 0.0,
            sd: 1.0,
            lo: 6.0,
            hi: 6.1,
        };
        let x = tail.sample(&mut n);
        assert!((6.0..=6.1).contains(&x), "{x}");
    }

    #[test]
    fn keys_draw_from_their_own_streams() {
        let mut r = Randomise {
            initial_e_y: Some(Draw::Uniform(-0.5, 0.5)),
            ..Default::default()
        };
        let a = r.trial(7, 3, initial(), &[]);
        r.speed = Some(Draw::Uniform(10.0, 20.0));
        r.w_scale = Some(Draw::Uniform(0.5, 1.0));
        let b = r.trial(7, 3, initial(), &[]);
        assert_eq!(a.initial.e_y, b.initial.e_y);
        assert_ne!(a.initial.speed, b.initial.speed);
        assert_eq!(b.speed_profile, vec![(0.0, b.initial.speed)]);
        assert_eq!(r.trial(7, 3, initial(), &[]), b);
        assert_ne!(r.trial(7, 4, initial(), &[]), b);
    }

    #[test]
    fn obstacles_and_patches_are_sorted_and_in_range() {
        let r = Randomise {
            obstacles: Some(ObstacleDraws {
                count: Count(0, 3),
                s_o: Draw::Uniform(20.0, 90.0),
                y_o: Draw::Normal {
                    mean: 0.0,
                    sd: 0.5,
                    lo: -1.0,
                    hi: 1.0,
                },
                a_o: Draw::Uniform(3.0, 5.0),
                b_o: Draw::Fixed(1.5),
                appear_s: Draw::Fixed(0.0),
                min_gap_m: 10.0,
                alternate_sides: false,
            }),
            friction: Some(FrictionDraw::Patches {
                base: Draw::Fixed(0.9),
                count: Count(1, 2),
                from_s: Draw::Uniform(0.0, 100.0),
                length_m: Draw::Uniform(5.0, 20.0),
                mu: Draw::Uniform(0.3, 0.6),
            }),
            ..Default::default()
        };
        assert!(r.validate().is_ok());
        let mut counts = [0usize; 4];
        for i in 0..200 {
            let t = r.trial(1, i, initial(), &[]);
            let obs = t.obstacles.unwrap();
            counts[obs.len()] += 1;
            assert!(obs.windows(2).all(|w| w[0].s_o + 10.0 <= w[1].s_o));
            assert!(obs
                .iter()
                .all(|o| (20.0..=110.0).contains(&o.s_o) && o.y_o.abs() <= 1.0));
            let Some(Friction::Patches { patches, .. }) = t.friction else {
                panic!("patches expected")
            };
            assert!(patches.iter().all(|p| p.from_s < p.to_s && p.mu <= 0.6));
        }
        assert!(counts.iter().all(|&c| c > 20), "{counts:?}");
        // alternate sides: signs alternate along the road, both first sides occur
        let mut r = r;
        if let Some(o) = &mut r.obstacles {
            o.alternate_sides = true;
            o.count = Count(2, 3);
            o.y_o = Draw::Uniform(0.3, 0.8);
        }
        let mut firsts = [0; 2];
        for i in 0..50 {
            let obs = r.trial(1, i, initial(), &[]).obstacles.unwrap();
            assert!(obs.windows(2).all(|w| w[0].y_o * w[1].y_o < 0.0));
            firsts[usize::from(obs[0].y_o > 0.0)] += 1;
        }
        assert!(firsts[0] > 5 && firsts[1] > 5, "{firsts:?}");
    }

    #[test]
    fn a_bad_block_names_its_key() {
        let bad = |r: Randomise, key: &str| {
            let e = r.validate().unwrap_err();
            assert!(e.starts_with(&format!("randomise.{key}:")), "{e}");
            assert!(!e.contains('\n'));
        };
        bad(
            Randomise {
                initial_e_y: Some(Draw::Uniform(1.0, -1.0)),
                ..Default::default()
            },
            "initial_e_y",
        );
        bad(
            Randomise {
                speed: Some(Draw::Normal {
                    mean: 10.0,
                    sd: 0.0,
                    lo: 5.0,
                    hi: 15.0,
                }),
                ..Default::default()
            },
            "speed",
        );
        bad(
            Randomise {
                friction: Some(FrictionDraw::Constant(Draw::Uniform(0.2, 2.0))),
                ..Default::default()
            },
            "friction.Constant",
        );
        bad(
            Randomise {
                w_scale: Some(Draw::Fixed(f64::NAN)),
                ..Default::default()
            },
            "w_scale",
        );
        bad(
            Randomise {
                obstacles: Some(ObstacleDraws {
                    count: Count(2, 1),
                    s_o: Draw::Fixed(0.0),
                    y_o: Draw::Fixed(0.0),
                    a_o: Draw::Fixed(1.0),
                    b_o: Draw::Fixed(1.0),
                    appear_s: Draw::Fixed(0.0),
                    min_gap_m: 0.0,
                    alternate_sides: false,
                }),
                ..Default::default()
            },
            "obstacles.count",
        );
    }
}
