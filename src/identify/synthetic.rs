//! Synthetic logs with a known W, for the tests and the benchmark: the vehicle file's own f_d
//! plus w_k = G c_k with c_k uniform in [−1, 1]^m, so that every residual is exactly a w_k (to
//! rounding) and an identification must recover W.
//!
//! The car is held near (0, v̄, 0, 0, 0, v̄ t) by the LQR gain of the file plus a seeded random
//! excitation of the inputs, clipped to U, so that the samples stay in the envelope.

use crate::sim::noise::Noise;
use crate::vehicle::{TubeDesign, VehicleFile};
use nalgebra::DMatrix;
use std::fmt::Write;
use tubesynth_runtime::model::{discretise, Input, State};

/// What to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticLog {
    /// Trials (each a `trial` label of its own).
    pub trials: usize,
    /// Tube steps per trial.
    pub steps: usize,
    /// G (6 × m): w = G c, c ∈ [−1, 1]^m.
    pub w_generators: DMatrix<f64>,
    /// Amplitude of the random input excitation (normalised force).
    pub excitation: f64,
    /// Seed (trial i uses seed + i).
    pub seed: u64,
}

/// The CSV text of the log (docs/logs.md), with full-precision numbers.
pub fn synthetic_log(f: &VehicleFile, spec: &SyntheticLog) -> Result<String, String> {
    let design = TubeDesign::new(f).map_err(|e| e.to_string())?;
    let model = discretise(&design.model, f.ts).map_err(|e| e.to_string())?;
    let u_box = [f.inputs.beta_xf, f.inputs.beta_yf, f.inputs.beta_r];
    let g = &spec.w_generators;
    let mut s = String::from("t,vy_p,vx_p,yaw_rate,e_psi,e_y,s,beta_xf,beta_yf,beta_r,trial\n");
    for trial in 0..spec.trials {
        let mut noise = Noise::new(spec.seed.wrapping_add(trial as u64));
        let v = f.v_nominal;
        let mut xi = [0.0, v, 0.0, 0.0, 0.0, 0.0];
        for k in 0..spec.steps {
            let t = k as f64 * f.ts;
            let reference = [0.0, v, 0.0, 0.0, 0.0, v * t];
            let u: [f64; 3] = std::array::from_fn(|j| {
                let fb: f64 = (0..6)
                    .map(|i| design.k[(j, i)] * (xi[i] - reference[i]))
                    .sum();
                let kick = spec.excitation * noise.uniform(-1.0, 1.0);
                (fb + kick).clamp(u_box[j].0, u_box[j].1)
            });
            let _ = writeln!(
                s,
                "{t},{},{},{},{},{},{},{},{},{},trial-{trial}",
                xi[0], xi[1], xi[2], xi[3], xi[4], xi[5], u[0], u[1], u[2]
            );
            let next = model.step(&State::from(xi), &Input::from(u), 0.0);
            let c: Vec<f64> = (0..g.ncols()).map(|_| noise.uniform(-1.0, 1.0)).collect();
            xi = std::array::from_fn(|i| {
                next[i] + (0..g.ncols()).map(|j| g[(i, j)] * c[j]).sum::<f64>()
            });
        }
    }
    Ok(s)
}
