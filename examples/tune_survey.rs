//! The operating-point survey of `docs/tuning.md`: three cars (the paper's, a compact, an SUV) at
//! seven speeds and five friction levels, each with the default file's envelope rule (vx_p
//! within ±1 m/s of v̄, yaw rate within ±μg/v̄) and the default weights. Every point is
//! evaluated with the file's weights; the points that do not certify (or all, with `--all`) are
//! tuned with each optimiser asked for, and a Markdown table is printed.
//!
//! `cargo run --release --example tune_survey -- [--budget N] [--optimiser nm|pso|hybrid|all] [--all]`

use std::time::Instant;
use tubesynth::tune::{evaluate, tune, Evaluation, Optimiser, TuneSettings};
use tubesynth::vehicle::{VehicleFile, DEFAULT_VEHICLE, GRAVITY};

/// (name, mass, yaw inertia, a, b, cornering stiffness).
type Car = (&'static str, f64, f64, f64, f64, f64);
const CARS: [Car; 3] = [
    ("paper", 2050.0, 3344.0, 1.43, 1.47, 65000.0),
    ("compact", 1350.0, 2100.0, 1.05, 1.55, 55000.0),
    ("suv", 2400.0, 4200.0, 1.40, 1.60, 90000.0),
];
const SPEEDS: [f64; 7] = [5.0, 10.0, 13.8889, 20.0, 25.0, 30.0, 35.0];
const MUS: [f64; 5] = [0.2, 0.3, 0.5, 0.8, 1.0];

fn point(car: &Car, v: f64, mu: f64) -> VehicleFile {
    let mut f = VehicleFile::parse(DEFAULT_VEHICLE).expect("the built-in file parses");
    let &(name, m, iz, a, b, c) = car;
    f.name = format!("{name}_v{v:.1}_mu{mu}");
    f.vehicle.mass = m;
    f.vehicle.yaw_inertia = iz;
    f.vehicle.a = a;
    f.vehicle.b = b;
    f.vehicle.cornering_stiffness = c;
    f.vehicle.mu = mu;
    f.v_nominal = v;
    f.envelope.vx_p = (v - 1.0, v + 1.0);
    let r = mu * GRAVITY / v;
    f.envelope.yaw_rate = (-r, r);
    f
}

fn cell(e: &Evaluation) -> String {
    match e.figures() {
        Some(fig) => format!("{:.3} ({})", fig.margin, fig.binding),
        None => e.verdict(),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let budget: usize = value("--budget").map_or(2000, |b| b.parse().expect("--budget N"));
    let optimisers: Vec<Optimiser> = match value("--optimiser").as_deref() {
        Some("pso") => vec![Optimiser::ParticleSwarm],
        Some("hybrid") => vec![Optimiser::Hybrid],
        Some("all") => vec![
            Optimiser::NelderMead,
            Optimiser::ParticleSwarm,
            Optimiser::Hybrid,
        ],
        _ => vec![Optimiser::NelderMead],
    };
    let all = args.iter().any(|a| a == "--all");
    let (mut certified_before, mut certified_after, mut points) = (0, 0, 0);
    let mut header = "| car | v̄ m/s | μ | file's weights: κ* (binding) |".to_string();
    for o in &optimisers {
        header.push_str(&format!(" {}: κ* (binding) | time s |", o.name()));
    }
    println!("{header}");
    println!("|{}", "---|".repeat(4 + 2 * optimisers.len()));
    for car in &CARS {
        for &v in &SPEEDS {
            for &mu in &MUS {
                let f = point(car, v, mu);
                let before = evaluate(&f, &f.tube_gain, None).expect("the survey files are valid");
                points += 1;
                let ok_before = before.certifies();
                certified_before += usize::from(ok_before);
                if ok_before && !all {
                    certified_after += 1;
                    continue;
                }
                let mut line = format!("| {} | {v:.1} | {mu} | {} |", car.0, cell(&before));
                let mut any = ok_before;
                for &o in &optimisers {
                    let settings = TuneSettings {
                        optimiser: o,
                        budget,
                        ..TuneSettings::default()
                    };
                    let t0 = Instant::now();
                    let r = tune(&f, &settings, &|_| {}).expect("tune runs");
                    any |= r.after.certifies();
                    line.push_str(&format!(
                        " {} | {:.1} |",
                        cell(&r.after),
                        t0.elapsed().as_secs_f64()
                    ));
                }
                certified_after += usize::from(any);
                println!("{line}");
            }
        }
    }
    println!(
        "\n{points} points: {certified_before} certify with the file's weights, \
         {certified_after} after tuning (budget {budget})"
    );
}
