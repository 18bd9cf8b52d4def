//! The `tubesynth` binary: see `tubesynth --help`.

use clap::Parser;
use std::process::ExitCode;
use tubesynth::cli::{run, Cli};

fn main() -> ExitCode {
    let cli = Cli::parse();
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    match run(cli, &mut lock) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tubesynth: {e}");
            ExitCode::FAILURE
        }
    }
}
