//! Where a figure goes when no `-o` is given: beside its set file, with the set suffix
//! replaced by `.svg`. Shared by `plot` of tube sets and of invariant sets, so neither command's
//! file reaches into the other's for it.

use std::path::{Path, PathBuf};

/// `sets/gao2014.tube.ron` → `sets/gao2014.svg`.
pub fn default_svg_path(set: &Path) -> PathBuf {
    let s = set.to_string_lossy();
    let stem = s
        .strip_suffix(".tube.ron")
        .or_else(|| s.strip_suffix(".tube.json"))
        .or_else(|| s.strip_suffix(".ron"))
        .or_else(|| s.strip_suffix(".json"))
        .unwrap_or(&s);
    PathBuf::from(format!("{stem}.svg"))
}
