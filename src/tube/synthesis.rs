//! The whole synthesis of one vehicle file: design → small gain → Algorithm 1 (record) →
//! certified closing → certificate check → tightened sets → a bounded-size H outer bound.

use super::algorithm1::{algorithm1, Algorithm1, IterationLimits};
use super::certificate::{check, Certificate};
use super::certified::{certified_tube, Tube, TubeSettings, CERT_MARGIN};
use super::small_gain::{Mode, SmallGain};
use super::tighten::{tighten, Tightened};
use super::TubeError;
use crate::vehicle::{Bounding, TubeDesign, VehicleFile};
use nalgebra::{DMatrix, DVector};
use std::time::{Duration, Instant};

/// Everything the synthesis produced.
#[derive(Debug, Clone)]
pub struct Synthesis {
    /// The design.
    pub design: TubeDesign,
    /// Settings used.
    pub settings: TubeSettings,
    /// Small-gain analysis.
    pub small_gain: SmallGain,
    /// Algorithm 1's record.
    pub iteration: Algorithm1,
    /// The certified tube.
    pub tube: Tube,
    /// Its certificate.
    pub certificate: Certificate,
    /// Ξ̄, Ū.
    pub tightened: Tightened,
    /// H outer bound of Z: rows and offsets.
    pub outer: (DMatrix<f64>, DVector<f64>),
    /// Wall-clock time.
    pub elapsed: Duration,
}

/// The engine settings of a vehicle file.
pub fn settings_of(f: &VehicleFile) -> TubeSettings {
    TubeSettings {
        mode: match f.bounding {
            Bounding::Componentwise => Mode::Componentwise,
            Bounding::Paper => Mode::Paper,
        },
        epsilon: f.synthesis.epsilon,
        max_iterations: f.synthesis.max_iterations,
        max_generators: f.synthesis.max_generators,
        time_limit: Duration::from_secs_f64(f.synthesis.time_limit_s),
    }
}

/// The first steps every tube takes: validated settings, the design and its small-gain
/// analysis, whatever its number.
pub(super) fn design_and_small_gain(
    f: &VehicleFile,
) -> Result<(TubeSettings, TubeDesign, SmallGain), TubeError> {
    let settings = settings_of(f);
    settings.validate()?;
    let design = TubeDesign::new(f)?;
    let small_gain = SmallGain::new(&design, settings.mode)?;
    Ok((settings, design, small_gain))
}

/// A small-gain number ≥ 1 (or no fixed point): Algorithm 1 diverges, no tube at any scale.
pub(super) fn diverges(sg: &SmallGain) -> bool {
    sg.margin >= 1.0 || sg.r_star.is_none()
}

/// [`design_and_small_gain`], with divergence as the error [`TubeError::SmallGain`] carrying
/// its diagnosis.
pub(super) fn design_with_small_gain(
    f: &VehicleFile,
) -> Result<(TubeSettings, TubeDesign, SmallGain), TubeError> {
    let (settings, design, small_gain) = design_and_small_gain(f)?;
    if diverges(&small_gain) {
        return Err(TubeError::SmallGain(small_gain.diagnosis()));
    }
    Ok((settings, design, small_gain))
}

/// Run the synthesis.
pub fn synthesize(f: &VehicleFile) -> Result<Synthesis, TubeError> {
    let started = Instant::now();
    let (settings, design, small_gain) = design_with_small_gain(f)?;
    let iteration = algorithm1(
        &design,
        settings.mode,
        &IterationLimits {
            epsilon: settings.epsilon,
            max_iterations: settings.max_iterations,
            max_generators: settings.max_generators,
            deadline: Some(started + settings.time_limit),
        },
    )?;
    let tube = certified_tube(&design, &small_gain, &settings, started)?;
    let certificate = check(&design, &tube)?;
    let slip_gain = design.model.params.p() + design.model.params.b;
    let tightened = tighten(&tube, &design.envelope, slip_gain, &f.inputs, &design.k)?;
    let outer = outer_bound(&tube, &design.k, slip_gain);
    Ok(Synthesis {
        design,
        settings,
        small_gain,
        iteration,
        tube,
        certificate,
        tightened,
        outer,
        elapsed: started.elapsed(),
    })
}

/// A template H-polytope containing Z: per block the directions ±eᵢ and ±eᵢ/r̄ᵢ ± eⱼ/r̄ⱼ
/// (pairs, scaled by the tube's radii so they cut corners evenly), the block's rows of K and
/// the rear-slip direction, each with offset h_Z(a)(1 + margin). 2n² + … rows per block.
pub fn outer_bound(tube: &Tube, k: &DMatrix<f64>, slip_gain: f64) -> (DMatrix<f64>, DVector<f64>) {
    let n = tube.r_bar.len();
    let mut dirs: Vec<DVector<f64>> = Vec::new();
    for b in &tube.blocks {
        let st = &b.states;
        let scale = |i: usize| 1.0 / tube.r_bar[i].max(f64::MIN_POSITIVE);
        for (x, &i) in st.iter().enumerate() {
            dirs.push(DVector::from_fn(n, |r, _| if r == i { 1.0 } else { 0.0 }));
            for &j in &st[x + 1..] {
                for sj in [1.0, -1.0] {
                    let mut d = DVector::zeros(n);
                    d[i] = scale(i);
                    d[j] = sj * scale(j);
                    dirs.push(d.normalize());
                }
            }
        }
        for row in k.row_iter() {
            let d = DVector::from_fn(n, |i, _| if st.contains(&i) { row[i] } else { 0.0 });
            if d.norm() > 0.0 {
                dirs.push(d.normalize());
            }
        }
        if st.contains(&0) && st.contains(&2) {
            let mut d = DVector::zeros(n);
            d[0] = 1.0;
            d[2] = -slip_gain;
            dirs.push(d.normalize());
        }
    }
    let all: Vec<DVector<f64>> = dirs.iter().flat_map(|d| [d.clone(), -d]).collect();
    let a = DMatrix::from_fn(all.len(), n, |r, c| all[r][c]);
    let b = DVector::from_fn(all.len(), |r, _| {
        tube.support(&all[r]) * (1.0 + CERT_MARGIN)
    });
    (a, b)
}
