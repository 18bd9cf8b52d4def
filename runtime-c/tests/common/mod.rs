//! Building and running C programs against the C ABI's static library.
//!
//! `cargo test` builds only the rlib of this crate, so the static library is built here by a
//! nested `cargo build -p tubesynth-runtime-c` of the same profile into the same target
//! directory (cargo has released its lock by the time tests run), once per test binary. The
//! system C and C++ compilers are required: these tests fail, they do not skip, without them
//! (`.ci/run` installs them).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The repository root.
pub fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

/// target/<profile>/, from this test executable's path (target/<profile>/deps/NAME-HASH).
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

/// The static library, built on first use.
pub fn staticlib() -> &'static Path {
    static LIB: OnceLock<PathBuf> = OnceLock::new();
    LIB.get_or_init(|| {
        let dir = profile_dir();
        let mut cmd = Command::new(env!("CARGO"));
        cmd.args(["build", "-p", "tubesynth-runtime-c", "--lib"]);
        if dir.file_name().is_some_and(|n| n == "release") {
            cmd.arg("--release");
        }
        let out = cmd
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("run cargo");
        assert!(
            out.status.success(),
            "cargo build of the static library failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let lib = dir.join("libtubesynth_runtime_c.a");
        assert!(lib.exists(), "{} was not built", lib.display());
        lib
    })
}

/// A fresh scratch directory under the target directory.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = profile_dir().join("c-abi-tests").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Compile `sources` with `compiler` (`cc` or `c++`) and `flags`, linked with the static
/// library when `link` is set, into `exe`; panics with the compiler's output on failure.
pub fn compile(compiler: &str, flags: &[&str], sources: &[&Path], link: bool, exe: &Path) {
    let mut cmd = Command::new(compiler);
    cmd.args(flags)
        .arg(format!("-I{}", repo("runtime-c/include").display()))
        .args(sources)
        // back to guessing the language from the extension, for the library
        .args(["-x", "none"])
        .arg("-o")
        .arg(exe);
    if link {
        cmd.arg(staticlib()).args(["-lpthread", "-ldl", "-lm"]);
    } else {
        cmd.arg("-lm");
    }
    let out = cmd.output().unwrap_or_else(|e| {
        panic!("{compiler} is required for this test (.ci/run installs it): {e}")
    });
    assert!(
        out.status.success(),
        "{compiler} {flags:?} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The strict C99 flags of the issue.
pub const C99: &[&str] = &[
    "-std=c99",
    "-O2",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
];
/// The same as C++17 (the `.c` file compiled as C++).
pub const CXX17: &[&str] = &[
    "-x",
    "c++",
    "-std=c++17",
    "-O2",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
];

/// Run `exe` with `args`: (exit code, stdout, stderr).
pub fn run(exe: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(exe)
        .args(args)
        .current_dir(repo(""))
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
