//! The maximal RPI set of the tube's error dynamics against Z, per block, for a vehicle
//! (`docs/invariant.md`, "The vehicle's error dynamics").
//!
//! Usage: `error_recovery [VEHICLE.ron]` (the paper's car without an argument). Prints one
//! line per block: t*, rows and vertices of O_b, its volume against Z_b's (exact or bracketed)
//! and Z_b's box hull, the half-widths of both, and the time taken.

use std::time::Instant;
use tubesynth::invariant::{recovery_sets, InvariantSettings, VOLUME_BUDGET};
use tubesynth::tube::synthesize;
use tubesynth::vehicle::{VehicleFile, DEFAULT_VEHICLE, STATE_NAMES};

fn main() {
    let text = match std::env::args().nth(1) {
        Some(p) => std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}")),
        None => DEFAULT_VEHICLE.to_string(),
    };
    let file = VehicleFile::parse(&text).expect("a valid vehicle file");
    let syn = synthesize(&file).expect("a certified tube");
    let t1 = Instant::now();
    let blocks =
        recovery_sets(&syn, &InvariantSettings::default(), VOLUME_BUDGET).expect("recovery sets");
    let t_rec = t1.elapsed();
    println!(
        "tube {:.3} s, maximal RPI error sets and Z's exact volume {:.2} s",
        syn.elapsed.as_secs_f64(),
        t_rec.as_secs_f64()
    );
    for b in &blocks {
        let set = b.outcome.set.as_ref().expect("certified");
        let (lo, hi) = b.volume_ratio();
        let n = b.states.len() as i32;
        println!(
            "{}: t* = {:?}, {} rows, {} vertices, slack {:.2e}, Z ⊆ O slack {:.2e}",
            b.name,
            b.outcome.index,
            set.hrep().expect("H").n_ineq(),
            set.vertices().expect("V").ncols(),
            b.outcome
                .certificate
                .as_ref()
                .expect("cert")
                .invariance_slack,
            b.z_inclusion_slack
        );
        println!(
            "  vol O / vol Z in [{lo:.4}, {hi:.4}] ({}; per axis [{:.4}, {:.4}]), box hull / Z ≤ {:.4}",
            if b.z_volume.exact { "exact" } else { "bracketed" },
            lo.powf(1.0 / n as f64),
            hi.powf(1.0 / n as f64),
            b.box_volume / b.z_volume.lower
        );
        for (i, &s) in b.states.iter().enumerate() {
            println!(
                "  {:>8}: O ±{:.5}, Z ±{:.5}, r̄ {:.5}",
                STATE_NAMES[s], b.radii[i], b.z_radii[i], syn.tube.r_bar[s]
            );
        }
    }
}
