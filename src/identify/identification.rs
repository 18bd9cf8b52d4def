//! The whole identification: residuals, the hold-out split, the fit with discards, the
//! confidence of each sampling unit, the statistics and κ* of the result.

use super::confidence::{decorrelation_lag, scenario_epsilon, DECORRELATION, MAX_LAG};
use super::fit::{basis, largest, FittedW, Form};
use super::log::Logs;
use super::report::{IdentifyReport, LogReport, MarginReport, UnitConfidence, WReport};
use super::residuals::{family_assignment, residuals_of, Member, Residuals};
use super::stats::{most_correlated, state_stats, Location};
use super::IdentifyError;
use crate::family::member_vehicle;
use crate::sim::noise::Noise;
use crate::tube::margin_or_divergence;
use crate::vehicle::{Disturbance, TubeDesign, VehicleFile, STATE_NAMES};

/// Support constraints of every form's fit: its six scales.
pub const SUPPORT_CONSTRAINTS: usize = 6;

/// The share of the training trials that choose the zonotope's directions (at least one, and
/// at least one left for the bound).
pub const DIRECTION_SHARE: f64 = 0.25;

/// A family grid to identify one template W for (docs/identification.md, "Families").
#[derive(Debug, Clone, PartialEq)]
pub struct FamilySpec {
    /// Nominal speeds v̄, m/s.
    pub speeds: Vec<f64>,
    /// Friction coefficients μ.
    pub mu: Vec<f64>,
    /// Half-width Δ of each member's vx_p range, m/s (`tubesynth family`'s step/2 + overlap).
    pub delta: f64,
}

/// Settings of `identify`.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifySettings {
    /// The form of W.
    pub form: Form,
    /// The share of trials held out of the fit, in [0, 1).
    pub holdout: f64,
    /// Residuals discarded from the fit: the largest in the full fit's gauge.
    pub discard: usize,
    /// β: the confidence is 1 − β.
    pub beta: f64,
    /// Seed of the hold-out and direction splits.
    pub seed: u64,
    /// Identify the template W of a family: each sample against the member in charge of it.
    pub family: Option<FamilySpec>,
}

impl Default for IdentifySettings {
    fn default() -> Self {
        Self {
            form: Form::Box,
            holdout: 0.0,
            discard: 0,
            beta: 1e-3,
            seed: 0,
            family: None,
        }
    }
}

impl IdentifySettings {
    /// Ranges.
    pub fn validate(&self) -> Result<(), IdentifyError> {
        if !(self.holdout >= 0.0 && self.holdout < 1.0) {
            return Err(IdentifyError::Input(format!(
                "--holdout must lie in [0, 1), is {}",
                self.holdout
            )));
        }
        if !(self.beta > 0.0 && self.beta < 1.0) {
            return Err(IdentifyError::Input(format!(
                "--confidence (β) must lie in (0, 1), is {}",
                self.beta
            )));
        }
        Ok(())
    }
}

/// Everything an identification found.
#[derive(Debug, Clone)]
pub struct Identification {
    /// The vehicle file with the identified W.
    pub vehicle: VehicleFile,
    /// The fitted W.
    pub fitted: FittedW,
    /// The box fit of the same residuals (for the figure).
    pub box_fit: FittedW,
    /// A zonotope fit of the same residuals (the fitted W for `--form zonotope`; otherwise
    /// with directions from every training trial), for the figure.
    pub zonotope_fit: FittedW,
    /// The residuals.
    pub residuals: Residuals,
    /// Per trial: used for the fit (`false`: held out).
    pub training: Vec<bool>,
    /// Per residual, its gauge in the fitted W.
    pub gauges: Vec<f64>,
    /// The report.
    pub report: IdentifyReport,
}

/// Shuffle `0..n` with the seed (Fisher–Yates on SplitMix64) and return the first `k`.
fn seeded_choice(n: usize, k: usize, seed: u64) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..n).collect();
    let mut noise = Noise::new(seed);
    for i in (1..n).rev() {
        let j = (noise.next_u64() % (i as u64 + 1)) as usize;
        idx.swap(i, j);
    }
    idx.truncate(k);
    idx
}

fn indices(res: &Residuals, trials: &[bool]) -> Vec<usize> {
    res.ranges
        .iter()
        .zip(trials)
        .filter(|(_, t)| **t)
        .flat_map(|(r, _)| r.0..r.1)
        .collect()
}

fn w_report(d: &Disturbance, design: &TubeDesign) -> WReport {
    let (w, generators) = match d {
        Disturbance::PerStep(w) | Disturbance::Rate(w) => (Some(w.clone()), None),
        Disturbance::Zonotope { generators } => (None, Some(generators.clone())),
    };
    WReport {
        reading: d.reading().name().into(),
        w,
        generators,
        w_d_radius: design.w_radius(),
    }
}

/// Identify W for `f` from `logs`.
pub fn identify(
    f: &VehicleFile,
    logs: &Logs,
    settings: &IdentifySettings,
) -> Result<Identification, IdentifyError> {
    settings.validate()?;
    let cells: Vec<(f64, f64)> = match &settings.family {
        Some(g) => g
            .speeds
            .iter()
            .flat_map(|&v| g.mu.iter().map(move |&m| (v, m)))
            .collect(),
        None => vec![(f.v_nominal, f.vehicle.mu)],
    };
    let members: Vec<Member> = match &settings.family {
        Some(g) => {
            if let Some(file) = logs
                .rows
                .iter()
                .zip(&logs.files)
                .find(|(rows, _)| rows.iter().any(|s| s.mu_hat.is_nan()))
                .map(|(_, f)| f.file.clone())
            {
                return Err(IdentifyError::File {
                    file,
                    problem: "a family's samples are assigned by the scheduler's estimate: the \
                              log needs a `mu_hat` column"
                        .into(),
                });
            }
            cells
                .iter()
                .map(|&(v, m)| Member::new(&member_vehicle(f, v, m, g.delta, false)))
                .collect::<Result<_, _>>()?
        }
        None => vec![Member::new(f)?],
    };
    let (res, counts) = match &settings.family {
        Some(_) => residuals_of(&members, &family_assignment(&cells, &members), logs)?,
        None => residuals_of(&members, &|_| Some(0), logs)?,
    };
    let design = TubeDesign::new(&members[0].vehicle)
        .map_err(|e| IdentifyError::Input(format!("vehicle: {e}")))?;
    // a rate W is Γ_j box(w) for member j: its residuals in the first member's coordinates,
    // Γ_0 Γ_j⁻¹ e, are fitted with Γ_0 (box and zonotope W do not depend on the member)
    let transformed: Option<Vec<[f64; 6]>> = (settings.form == Form::Rate && members.len() > 1)
        .then(|| {
            let to_first: Vec<nalgebra::SMatrix<f64, 6, 6>> = members
                .iter()
                .map(|m| {
                    members[0].model.gamma
                        * m.model
                            .gamma
                            .try_inverse()
                            .unwrap_or_else(nalgebra::SMatrix::zeros)
                })
                .collect();
            res.e
                .iter()
                .zip(&res.member)
                .map(|(e, &m)| (to_first[m as usize] * nalgebra::SVector::from(*e)).into())
                .collect()
        });
    let fit_e: &[[f64; 6]] = transformed.as_deref().unwrap_or(&res.e);
    // trials with residuals are the units of the split
    let with: Vec<usize> = (0..res.ranges.len())
        .filter(|&i| res.ranges[i].1 > res.ranges[i].0)
        .collect();
    let mut training = vec![false; res.ranges.len()];
    with.iter().for_each(|&i| training[i] = true);
    if settings.holdout > 0.0 {
        if with.len() < 2 {
            return Err(IdentifyError::Input(format!(
                "--holdout needs at least 2 trials with residuals, the logs have {}",
                with.len()
            )));
        }
        let k = ((settings.holdout * with.len() as f64).round() as usize).clamp(1, with.len() - 1);
        for j in seeded_choice(with.len(), k, settings.seed) {
            training[with[j]] = false;
        }
    }
    let train_trials: Vec<usize> = with.iter().copied().filter(|&i| training[i]).collect();
    // the zonotope's directions come from trials the confidence does not count
    let mut unit_trial = training.clone();
    let mut direction_trials = 0;
    if settings.form == Form::Zonotope {
        let n = train_trials.len();
        let k = if n >= 2 {
            ((DIRECTION_SHARE * n as f64).round() as usize).clamp(1, n - 1)
        } else {
            n
        };
        for j in seeded_choice(n, k, settings.seed ^ 0x5eed_d1ec) {
            unit_trial[train_trials[j]] = false;
        }
        direction_trials = k;
    }
    let direction_set: Vec<bool> = (0..training.len())
        .map(|i| training[i] && !unit_trial[i])
        .collect();
    let train = indices(&res, &training);
    let holdout_set: Vec<bool> = (0..training.len())
        .map(|i| !training[i] && res.ranges[i].1 > res.ranges[i].0)
        .collect();
    let holdout = indices(&res, &holdout_set);
    let fit = |form: Form, dir: &[usize], e: &[[f64; 6]]| {
        let t = basis(form, &design, &res, dir);
        FittedW::fit(form, t, e, &train)
            .ok_or_else(|| IdentifyError::Input(format!("the {} basis is singular", form.name())))
    };
    let direction = indices(&res, &direction_set);
    let full = fit(settings.form, &direction, fit_e)?;
    let discarded = largest(&full, fit_e, &train, settings.discard);
    let kept: Vec<usize> = {
        let mut drop = vec![false; res.e.len()];
        discarded.iter().for_each(|&k| drop[k] = true);
        train.iter().copied().filter(|&k| !drop[k]).collect()
    };
    if kept.is_empty() {
        return Err(IdentifyError::Input(format!(
            "--discard {} leaves no residual to fit ({} in the training trials)",
            settings.discard,
            train.len()
        )));
    }
    let fitted = full.refit(fit_e, &kept);
    let box_fit = FittedW::fit(Form::Box, nalgebra::SMatrix::identity(), &res.e, &kept)
        .expect("the identity is invertible");
    let zonotope_fit = if settings.form == Form::Zonotope {
        fitted.clone()
    } else {
        fit(Form::Zonotope, &train, &res.e)?.refit(&res.e, &kept)
    };
    let inside = |set: &[usize]| -> Option<f64> {
        (!set.is_empty()).then(|| {
            set.iter()
                .filter(|&&k| fitted.gauge(&fit_e[k]) <= 1.0)
                .count() as f64
                / set.len() as f64
        })
    };
    // confidence: trials as the unit, and thinned residuals
    let units: Vec<usize> = (0..training.len()).filter(|&i| unit_trial[i]).collect();
    let discarded_in = |trial: usize| discarded.iter().any(|&k| res.trial[k] as usize == trial);
    let k_trials = units.iter().filter(|&&i| discarded_in(i)).count();
    let by_trial = UnitConfidence {
        unit: "trials".into(),
        samples: units.len(),
        discarded: k_trials,
        lag: None,
        epsilon: scenario_epsilon(units.len(), SUPPORT_CONSTRAINTS, k_trials, settings.beta),
        assumes: "the trials are independent and drawn from the conditions the tube is for".into(),
    };
    let by_residual = match decorrelation_lag(&res.e, &res.ranges, &unit_trial) {
        Some(lag) => {
            let thinned: Vec<usize> = units
                .iter()
                .flat_map(|&i| (res.ranges[i].0..res.ranges[i].1).step_by(lag))
                .collect();
            let k = discarded
                .iter()
                .filter(|k| thinned.binary_search(k).is_ok())
                .count();
            UnitConfidence {
                unit: "thinned residuals".into(),
                samples: thinned.len(),
                discarded: k,
                lag: Some(lag),
                epsilon: scenario_epsilon(thinned.len(), SUPPORT_CONSTRAINTS, k, settings.beta),
                assumes: format!(
                    "residuals {lag} steps apart within a trial are independent (their \
                     autocorrelation is below {DECORRELATION}), and the trials are independent"
                ),
            }
        }
        None => UnitConfidence {
            unit: "thinned residuals".into(),
            samples: 0,
            discarded: 0,
            lag: None,
            epsilon: None,
            assumes: format!(
                "not claimed: the residuals' autocorrelation stays above {DECORRELATION} for \
                 {MAX_LAG} steps (a systematic error, not noise)"
            ),
        },
    };
    let mut vehicle = f.clone();
    vehicle.disturbance = fitted.disturbance();
    vehicle
        .check_ranges()
        .map_err(|m| IdentifyError::Input(format!("the identified W: {m}")))?;
    let mut with_w = members[0].vehicle.clone();
    with_w.disturbance = vehicle.disturbance.clone();
    let new_design =
        TubeDesign::new(&with_w).map_err(|e| IdentifyError::Input(format!("vehicle: {e}")))?;
    let margin_of = |v: &VehicleFile| match margin_or_divergence(v) {
        Ok(Ok(m)) => MarginReport {
            kappa: Some(m.margin.kappa),
            binding: m.margin.binding,
        },
        Ok(Err(sg)) => MarginReport {
            kappa: None,
            binding: sg.diagnosis(),
        },
        Err(e) => MarginReport {
            kappa: None,
            binding: e.to_string(),
        },
    };
    let member_margins: Vec<(String, MarginReport)> = members
        .iter()
        .map(|m| {
            let mut v = m.vehicle.clone();
            v.disturbance = vehicle.disturbance.clone();
            (v.name.clone(), margin_of(&v))
        })
        .collect();
    // a family's headline is its weakest member
    let margin = member_margins
        .iter()
        .map(|(_, m)| m.clone())
        .min_by(|a, b| {
            a.kappa
                .unwrap_or(f64::NEG_INFINITY)
                .total_cmp(&b.kappa.unwrap_or(f64::NEG_INFINITY))
        })
        .expect("at least one member");
    let all: Vec<usize> = (0..res.e.len()).collect();
    let locate = |k: usize| {
        let trial = &logs.trials[res.trial[k] as usize];
        Location {
            file: logs.files[trial.file].file.clone(),
            trial: trial.label.clone(),
            t: res.t[k],
        }
    };
    let (i, j, r) = most_correlated(&res.e, &kept);
    let box_volume = box_fit.volume();
    let report = IdentifyReport {
        vehicle: f.name.clone(),
        logs: logs
            .files
            .iter()
            .zip(&counts)
            .map(|(s, c)| LogReport {
                read: s.clone(),
                residuals: c.residuals,
                outside_envelope: c.outside,
            })
            .collect(),
        form: settings.form.name().into(),
        w: (settings.form != Form::Zonotope).then(|| fitted.scales.to_vec()),
        generators: match &vehicle.disturbance {
            Disturbance::Zonotope { generators } => Some(generators.clone()),
            _ => None,
        },
        w_d_radius: new_design.w_radius(),
        stats: state_stats(&res.e, &all, &locate),
        file_w: w_report(&f.disturbance, &design),
        trials: (train_trials.len(), with.len() - train_trials.len()),
        residuals: (train.len(), holdout.len()),
        coverage_train: inside(&train).unwrap_or(1.0),
        coverage_holdout: inside(&holdout),
        epsilon: by_trial.epsilon,
        confidence: 1.0 - settings.beta,
        discarded: discarded.len(),
        confidence_by_unit: vec![by_trial, by_residual],
        direction_trials,
        most_correlated: (STATE_NAMES[i].into(), STATE_NAMES[j].into(), r),
        volume_ratio_to_box: if box_volume > 0.0 {
            fitted.volume() / box_volume
        } else {
            f64::NAN
        },
        certified: member_margins
            .iter()
            .all(|(_, m)| m.kappa.is_some_and(|k| k > 1.0)),
        members: if settings.family.is_some() {
            member_margins
        } else {
            Vec::new()
        },
        margin,
    };
    let gauges = fit_e.iter().map(|e| fitted.gauge(e)).collect();
    Ok(Identification {
        gauges,
        vehicle,
        fitted,
        box_fit,
        zonotope_fit,
        residuals: res,
        training,
        report,
    })
}
