//! The road: a centre line of piecewise-constant curvature κ(s), and the heading-rate
//! signal ψ̇_d = κ(s)·ṡ it implies for the model (SPEC §3).

use serde::{Deserialize, Serialize};

/// Curvature segments along the centre line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Road {
    /// `(s_start, κ)` pairs in increasing s (1/m; positive: the road turns left). κ before the
    /// first start is 0. Empty: a straight road.
    #[serde(default)]
    pub curvature: Vec<(f64, f64)>,
}

impl Road {
    /// A straight road.
    pub fn straight() -> Self {
        Self { curvature: vec![] }
    }

    /// κ(s).
    pub fn curvature_at(&self, s: f64) -> f64 {
        self.curvature
            .iter()
            .take_while(|(s0, _)| *s0 <= s)
            .last()
            .map_or(0.0, |(_, k)| *k)
    }

    /// The preview ψ̇_d over `n` steps of `ts` from s at speed `v` (the MPC's road input).
    pub fn preview(&self, s: f64, v: f64, ts: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| self.curvature_at(s + k as f64 * ts * v) * v)
            .collect()
    }

    /// Problems with the segments, if any.
    pub fn validate(&self) -> Result<(), String> {
        for (i, (s0, k)) in self.curvature.iter().enumerate() {
            if !s0.is_finite() || !k.is_finite() {
                return Err(format!("road.curvature[{i}] must be finite"));
            }
            if k.abs() > 0.2 {
                return Err(format!(
                    "road.curvature[{i}] = {k} 1/m: a radius under 5 m is not a road"
                ));
            }
            if i > 0 && *s0 <= self.curvature[i - 1].0 {
                return Err(format!(
                    "road.curvature[{i}] does not start after the previous segment"
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_and_preview() {
        let r = Road {
            curvature: vec![(10.0, 0.01), (20.0, 0.0)],
        };
        assert_eq!(r.curvature_at(5.0), 0.0);
        assert_eq!(r.curvature_at(10.0), 0.01);
        assert_eq!(r.curvature_at(25.0), 0.0);
        let p = r.preview(9.0, 10.0, 0.05, 4);
        assert_eq!(p, vec![0.0, 0.0, 0.1, 0.1]);
        assert!(Road {
            curvature: vec![(1.0, 0.0), (1.0, 0.0)]
        }
        .validate()
        .is_err());
    }
}
