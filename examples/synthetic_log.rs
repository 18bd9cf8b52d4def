//! Write a synthetic driving log of the default car with a known W, for timing `identify`:
//! `cargo run --release --example synthetic_log -- TRIALS STEPS OUT.csv` (W = Γ box(w_max) of
//! the paper's numbers read as a rate, so `identify --form rate` must find w_max).

use nalgebra::{DMatrix, DVector};
use tubesynth::identify::synthetic::{synthetic_log, SyntheticLog};
use tubesynth::vehicle::{TubeDesign, VehicleFile, DEFAULT_VEHICLE};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        eprintln!("usage: synthetic_log TRIALS STEPS OUT.csv");
        std::process::exit(2);
    }
    let (trials, steps) = match (args[1].parse(), args[2].parse()) {
        (Ok(t), Ok(s)) => (t, s),
        _ => {
            eprintln!("synthetic_log: TRIALS and STEPS must be whole numbers");
            std::process::exit(2);
        }
    };
    let f = VehicleFile::parse(DEFAULT_VEHICLE).expect("the built-in car parses");
    let design = TubeDesign::new(&f).expect("the built-in car has a design");
    let w = DVector::from_column_slice(&[0.2, 0.2, 0.2, 0.005, 0.05, 0.05]);
    let spec = SyntheticLog {
        trials,
        steps,
        w_generators: &design.gamma * DMatrix::from_diagonal(&w),
        excitation: 0.02,
        seed: 1,
    };
    let text = synthetic_log(&f, &spec).unwrap_or_else(|e| {
        eprintln!("synthetic_log: {e}");
        std::process::exit(1)
    });
    if let Err(e) = tubesynth::io::write_atomic(std::path::Path::new(&args[3]), &text) {
        eprintln!("synthetic_log: {}: {e}", args[3]);
        std::process::exit(1);
    }
}
