//! The `tubesynth` binary: see `tubesynth --help`.

use clap::Parser;
use std::process::ExitCode;
use tubesynth::cli::{run, Cli};

/// The binary's allocator on Linux: mimalloc, which backs its arenas with transparent huge
/// pages where the system allows them on request (`madvise` mode, as on this project's
/// machines), so a conversion's heap is faulted in 2 MiB at a time instead of 4 KiB.
///
/// One 4 KiB page fault costs about 3 µs on our machines and a 2 MiB one about 0.3 µs per
/// 4 KiB; the rounded 6-D hull of 15 points took about 2 700 faults with glibc's allocator
/// and takes about 220. As a process, paired against glibc (with its heaps padded by
/// `M_TOP_PAD`, what this replaces): 0.90–0.95 of the time on the 6-D hulls of 15 to 40
/// points, and the same time with mimalloc's huge pages turned off
/// (`MIMALLOC_ALLOW_THP=0`), so the gain is the pages, not the allocator. The price is
/// memory: a peak of 137 MB instead of 60 MB on the 40-point hull, 163 MB instead of
/// 137 MB on the 90-point one (docs/performance.md). The library, the C ABI and the Python
/// package keep their host's allocator.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
