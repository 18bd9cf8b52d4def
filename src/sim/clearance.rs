//! Distances to obstacle ellipses, for the reported clearance (a figure of the run, not a
//! bound that a guarantee rests on; collisions themselves are decided exactly by the ellipse
//! inequality).

use super::scenario::ScenarioObstacle;

/// Is the point strictly inside the ellipse?
pub fn inside(o: &ScenarioObstacle, s: f64, e_y: f64) -> bool {
    ((s - o.s_o) / o.a_o).powi(2) + ((e_y - o.y_o) / o.b_o).powi(2) < 1.0
}

/// Signed Euclidean distance from (s, e_y) to the ellipse's boundary: positive outside,
/// negative inside. The closest boundary point (a cos θ, b sin θ) is found in the point's
/// quadrant by a grid of 64 angles, then golden-section search on the best bracket (the
/// distance is smooth in θ; the result is accurate to about 1e-9 m).
pub fn signed_distance(o: &ScenarioObstacle, s: f64, e_y: f64) -> f64 {
    let (x, y) = ((s - o.s_o).abs(), (e_y - o.y_o).abs());
    let (a, b) = (o.a_o, o.b_o);
    let dist = |t: f64| (x - a * t.cos()).hypot(y - b * t.sin());
    const GRID: usize = 64;
    let h = std::f64::consts::FRAC_PI_2 / GRID as f64;
    let best = (0..=GRID)
        .min_by(|&i, &j| dist(i as f64 * h).total_cmp(&dist(j as f64 * h)))
        .unwrap_or(0);
    let (mut lo, mut hi) = (
        (best as f64 - 1.0).max(0.0) * h,
        (best as f64 + 1.0).min(GRID as f64) * h,
    );
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (m1, m2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if dist(m1) < dist(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    let d = dist(0.5 * (lo + hi));
    if inside(o, s, e_y) {
        -d
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_on_the_axes_and_inside() {
        let o = ScenarioObstacle {
            s_o: 10.0,
            y_o: 1.0,
            a_o: 4.0,
            b_o: 1.5,
            appear_s: 0.0,
        };
        assert!((signed_distance(&o, 10.0, 3.5) - 1.0).abs() < 1e-9);
        assert!((signed_distance(&o, 16.0, 1.0) - 2.0).abs() < 1e-9);
        assert!((signed_distance(&o, 10.0, 1.0) + 1.5).abs() < 1e-9);
        assert!(inside(&o, 11.0, 1.5) && !inside(&o, 14.5, 1.0));
        // a circle: distance is |p − c| − r
        let c = ScenarioObstacle {
            a_o: 2.0,
            b_o: 2.0,
            ..o
        };
        let d = signed_distance(&c, 13.0, 5.0);
        assert!((d - 3.0).abs() < 1e-9, "{d}");
    }
}
