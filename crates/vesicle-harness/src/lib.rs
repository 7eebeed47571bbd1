//! # vesicle-harness
//!
//! The cross-validation harness of the [`vesicle_ks`] kernel: golden files and the
//! `vesicle verify` table ([`verify`]), the work-precision and noise benchmarks ([`bench`]),
//! the scene hash ([`provenance`]), progress bars ([`progress`]), atomic output files
//! ([`output`]) and, with the `reference`
//! feature, the pyo3 bridge to the SciPy/diffrax reference scripts ([`reference`]).
//!
//! The harness depends on the kernel, never the other way. Repository paths (golden files,
//! benchmark scenes, the Python scripts) are found at run time from the repository root
//! ([`repo_root`]), never compiled in.
#![warn(missing_docs)]

pub mod bench;
pub mod conformance;
pub mod output;
pub mod progress;
pub mod provenance;
#[cfg(feature = "reference")]
pub mod reference;
pub mod truth;
pub mod verify;

use std::path::{Path, PathBuf};

/// The repository root: `$VESICLE_ROOT` if set, else the nearest folder at or above the
/// current directory that holds `tests/golden/scenes` (the layout of a vesicle-ks checkout),
/// else the current directory.
pub fn repo_root() -> PathBuf {
    if let Some(root) = std::env::var_os("VESICLE_ROOT") {
        return PathBuf::from(root);
    }
    let cwd = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
    find_root(&cwd).unwrap_or(cwd)
}

fn find_root(start: &Path) -> Option<PathBuf> {
    start
        .ancestors()
        .find(|d| d.join("tests/golden/scenes").is_dir())
        .map(Path::to_path_buf)
}
