//! Golden snapshots: one JSON file per scene in `tests/golden/`, written only by
//! `vesicle golden regenerate` (the [`crate::reference`] bridge) and read here.
//!
//! Each file carries its provenance: the scene and its hash, the reference solver and its
//! tolerances, the library and Python versions, and the agreement between the two
//! independent reference libraries on that scene.

use crate::provenance::SceneHash;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use vesicle_ks::scene::SceneFile;

/// Format tag of golden files.
pub const FORMAT: &str = "vesicle-ks golden v1";

/// One reference solve: which library and solver, at which tolerances, and its work.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverRecord {
    /// `scipy` or `diffrax`.
    pub library: String,
    /// Solver name in that library.
    pub solver: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// The library's statistics (as it reports them).
    pub stats: serde_json::Value,
}

/// How far the two reference libraries are apart on this scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Agreement {
    /// max |alpha_ref - alpha_check| over all output and stroboscopic times.
    pub max_abs_alpha: f64,
    /// max |theta_ref - theta_check|.
    pub max_abs_theta: f64,
    /// The bound they had to meet.
    pub bound: f64,
    /// Where they are furthest apart.
    pub worst_t: f64,
}

/// Samples at `t = n/f`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct GoldenStrobe {
    /// Times.
    pub t: Vec<f64>,
    /// alpha.
    pub alpha: Vec<f64>,
    /// theta.
    pub theta: Vec<f64>,
}

/// A golden file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Golden {
    /// [`FORMAT`].
    pub format: String,
    /// Scene name (the file stem).
    pub name: String,
    /// A hard case (MODEL.md): a clear integrator error is an acceptable outcome.
    pub hard_case: bool,
    /// The scene as regenerated.
    pub scene: SceneFile,
    /// [`SceneFile::hash`] of `scene`.
    pub scene_hash: String,
    /// Versions of the crate, Python and each library, and the generating command.
    pub provenance: serde_json::Value,
    /// The solver whose arrays are stored.
    pub reference: SolverRecord,
    /// The independent solver it was checked against.
    pub cross_check: SolverRecord,
    /// Their agreement.
    pub agreement: Agreement,
    /// Output times.
    pub t: Vec<f64>,
    /// alpha at `t`.
    pub alpha: Vec<f64>,
    /// theta at `t`.
    pub theta: Vec<f64>,
    /// Stroboscopic samples.
    pub strobe: GoldenStrobe,
}

/// A golden file is missing, unreadable, corrupt or stale.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
#[error("golden file {path}: {message}")]
pub struct GoldenError {
    /// The file.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

/// The committed golden directory of the checkout ([`crate::repo_root`]).
pub fn default_dir() -> PathBuf {
    crate::repo_root().join("tests").join("golden")
}

/// The golden scene files (`DIR/scenes/*.json`), sorted by name.
pub fn scene_files(dir: &Path) -> Result<Vec<PathBuf>, GoldenError> {
    let scenes = dir.join("scenes");
    let err = |message: String| GoldenError {
        path: scenes.display().to_string(),
        message,
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&scenes)
        .map_err(|e| err(e.to_string()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(err("no golden scenes".into()));
    }
    Ok(files)
}

/// Path of the golden file of a scene file.
pub fn golden_path(dir: &Path, scene_file: &Path) -> PathBuf {
    dir.join(scene_file.file_name().expect("scene files have names"))
}

/// A hard case is named `hard-*`.
pub fn is_hard_case(scene_file: &Path) -> bool {
    scene_file
        .file_stem()
        .and_then(|s| s.to_str())
        .is_some_and(|s| s.starts_with("hard-"))
}

impl Golden {
    /// Reads a golden file and checks it against its scene file: format, hash, array lengths,
    /// finiteness. Every failure names the file.
    pub fn load(path: &Path, scene: &SceneFile) -> Result<Self, GoldenError> {
        let err = |message: String| GoldenError {
            path: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| {
            err(format!(
                "cannot read: {e} (run `vesicle golden regenerate`)"
            ))
        })?;
        let g: Golden = serde_json::from_str(&text).map_err(|e| err(format!("corrupt: {e}")))?;
        if g.format != FORMAT {
            return Err(err(format!("format {:?}, expected {FORMAT:?}", g.format)));
        }
        if g.scene_hash != g.scene.hash() {
            return Err(err(
                "scene_hash does not match the scene stored in the file (edited by hand?)".into(),
            ));
        }
        if g.scene != *scene {
            return Err(err(
                "stale: its scene differs from the scene file; run `vesicle golden regenerate`"
                    .into(),
            ));
        }
        let n = g.t.len();
        if n == 0
            || g.alpha.len() != n
            || g.theta.len() != n
            || g.strobe.alpha.len() != g.strobe.t.len()
            || g.strobe.theta.len() != g.strobe.t.len()
        {
            return Err(err("array lengths do not match".into()));
        }
        let all =
            g.t.iter()
                .chain(&g.alpha)
                .chain(&g.theta)
                .chain(&g.strobe.t)
                .chain(&g.strobe.alpha)
                .chain(&g.strobe.theta);
        if let Some(v) = all.into_iter().find(|v| !v.is_finite()) {
            return Err(err(format!("non-finite value {v}")));
        }
        Ok(g)
    }

    /// The canonical text of a golden file (what regeneration writes; deterministic).
    pub fn to_text(&self) -> String {
        serde_json::to_string_pretty(self).expect("golden files serialise") + "\n"
    }
}
