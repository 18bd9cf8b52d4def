//! The `tubesynth` binary: see `tubesynth --help`.

use clap::Parser;
use std::process::ExitCode;
use tubesynth::cli::{run, Cli};

/// Bytes glibc's allocator takes beyond a request when it grows a heap, and keeps when it
/// trims one (`M_TOP_PAD`; its default is 128 KiB).
///
/// The parallel vertex walk allocates in two worker threads what the committing thread frees,
/// batch after batch; with the default padding each worker's heap was grown and trimmed again
/// at every batch: 1068 `mprotect` calls and about 900 more page faults in the rounded 6-D
/// hull of 15 points. With the padding the 6-D hulls of 15 to 25 points convert in 0.93–0.96 of
/// the time as a process (40 points: the same; docs/performance.md). The memory kept is at
/// most this much per heap.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const HEAP_TOP_PAD: libc::c_int = 8 << 20;

/// Asks glibc to pad its heaps by [`HEAP_TOP_PAD`]; other allocators keep their own policy.
fn pad_heaps() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets a tunable of the allocator, and it runs before any other
    // thread exists. Its status is ignored: refused, the default padding stays, which is
    // only slower.
    unsafe {
        libc::mallopt(libc::M_TOP_PAD, HEAP_TOP_PAD);
    }
}

fn main() -> ExitCode {
    pad_heaps();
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
