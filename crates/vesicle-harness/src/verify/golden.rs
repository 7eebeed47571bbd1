//! Golden snapshots: one JSON file per scene in `tests/golden/`, written only by
//! `vesicle golden regenerate` (the [`crate::reference`] bridge) and read here.
//!
//! Each file carries its provenance: the scene and its hash, the reference solver and its
//! tolerances, the library and Python versions, and the agreement between the two
//! independent reference libraries on that scene.
//!
//! A golden file cannot vouch for itself. Its `content_hash` (SHA-256 of the file's canonical
//! text without that field, [`Golden::compute_content_hash`]) must match, so an edit by
//! hand is an error. And its error budget is never read from it: [`Golden::reference_budget`]
//! recomputes it from the provenance (the solvers' tolerances, which must be the ones
//! regeneration uses, their step counts) and the data, the way regeneration derived it; the
//! stored `agreement.bound` is only checked against that recomputation.

use crate::provenance::SceneHash;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use vesicle_ks::scene::SceneFile;
use vesicle_ks::Samples;

/// Format tag of golden files.
pub const FORMAT: &str = "vesicle-ks golden v1";

/// Relative tolerance of both reference solves: as tight as both libraries hold in double
/// precision (regeneration uses it; verify accepts no other).
pub const REFERENCE_RTOL: f64 = 1e-12;
/// Absolute tolerance of both reference solves.
pub const REFERENCE_ATOL: f64 = 1e-14;

/// The accumulated-tolerance bound on the global error of the reference data: each solve
/// keeps its local error per step within `rtol |y| + atol`, so the two solves' steps
/// together bound both global errors by `steps (rtol |y|_max + atol)`, `|y|_max >= 1` the
/// largest stored |alpha|, |theta|. Regeneration requires the two references to agree
/// within it, and verify adds it to each integrator's own budget.
pub fn reference_bound(steps: u64, rtol: f64, atol: f64, scale: f64) -> f64 {
    steps.max(1) as f64 * (rtol * scale + atol)
}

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
    /// SHA-256 of the file's canonical text without this field
    /// ([`Golden::compute_content_hash`]): data and metadata. Empty (absent) in a file that
    /// predates it, which [`Golden::load`] rejects.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub content_hash: String,
    /// Versions of the crate, Python and each library, and the generating command.
    pub provenance: serde_json::Value,
    /// The solver whose arrays are stored.
    pub reference: SolverRecord,
    /// The independent solver it was checked against.
    pub cross_check: SolverRecord,
    /// Their agreement.
    pub agreement: Agreement,
    /// alpha and theta at the output times.
    #[serde(flatten)]
    pub samples: Samples,
    /// Stroboscopic samples (at `t = n/f`; an object `{t, alpha, theta}`).
    pub strobe: Samples,
}

/// Why a golden file's error budget cannot be derived from its provenance
/// ([`Golden::reference_budget`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BudgetError {
    /// A solve was not run at the reference tolerances.
    #[error("{solver} solved at rtol {rtol:e}, atol {atol:e}: golden references are solved at rtol {ref_rtol:e}, atol {ref_atol:e}", ref_rtol = REFERENCE_RTOL, ref_atol = REFERENCE_ATOL)]
    Tolerances {
        /// `reference` or `cross_check`.
        solver: &'static str,
        /// Its relative tolerance.
        rtol: f64,
        /// Its absolute tolerance.
        atol: f64,
    },
    /// A solve's statistics have no step count.
    #[error("{solver}.stats has no step count: cannot derive the budget")]
    NoStepCount {
        /// `reference` or `cross_check`.
        solver: &'static str,
    },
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
        if g.content_hash.is_empty() {
            return Err(err(
                "no content_hash: written before golden files were hashed; run `vesicle golden regenerate`".into(),
            ));
        }
        let content = g.compute_content_hash();
        if g.content_hash != content {
            return Err(err(format!(
                "content_hash does not match its content (edited by hand?): stored {}, computed {content}; run `vesicle golden regenerate`",
                g.content_hash
            )));
        }
        if g.scene != *scene {
            return Err(err(
                "stale: its scene differs from the scene file; run `vesicle golden regenerate`"
                    .into(),
            ));
        }
        // Equal array lengths were checked on reading ([`Samples`]).
        if g.samples.is_empty() {
            return Err(err("no samples".into()));
        }
        let all = (g.samples.iter().chain(g.strobe.iter())).flat_map(|(t, a, th)| [t, a, th]);
        if let Some(v) = all.into_iter().find(|v| !v.is_finite()) {
            return Err(err(format!("non-finite value {v}")));
        }
        let bound = g.reference_budget().map_err(|e| err(e.to_string()))?;
        let a = &g.agreement;
        let consistent = (a.bound - bound).abs() <= 1e-12 * bound;
        if !(consistent && a.max_abs_alpha <= bound && a.max_abs_theta <= bound) {
            return Err(err(format!(
                "agreement {{bound {:e}, max |d alpha| {:e}, max |d theta| {:e}}} is not what its provenance gives: bound {bound:e} recomputed from the step counts and tolerances (the stored bound is never trusted)",
                a.bound, a.max_abs_alpha, a.max_abs_theta
            )));
        }
        Ok(g)
    }

    /// The largest stored |alpha|, |theta| (output and stroboscopic times), at least 1: the
    /// `|y|_max` of [`reference_bound`].
    pub fn scale(&self) -> f64 {
        self.samples
            .alpha()
            .iter()
            .chain(self.samples.theta())
            .chain(self.strobe.alpha())
            .chain(self.strobe.theta())
            .fold(1.0f64, |m, v| m.max(v.abs()))
    }

    /// The error budget of the stored data, derived from the provenance: [`reference_bound`]
    /// over both solves' recorded step counts, at the recorded tolerances, which must be
    /// [`REFERENCE_RTOL`] and [`REFERENCE_ATOL`] (looser references cannot vouch for the
    /// integrators verify checks at rtol 1e-8).
    pub fn reference_budget(&self) -> Result<f64, BudgetError> {
        let mut steps = 0u64;
        for (solver, r) in [
            ("reference", &self.reference),
            ("cross_check", &self.cross_check),
        ] {
            if r.rtol != REFERENCE_RTOL || r.atol != REFERENCE_ATOL {
                return Err(BudgetError::Tolerances {
                    solver,
                    rtol: r.rtol,
                    atol: r.atol,
                });
            }
            let n = r
                .stats
                .get("steps")
                .and_then(|v| v.as_u64())
                .ok_or(BudgetError::NoStepCount { solver })?;
            steps = steps.saturating_add(n);
        }
        Ok(reference_bound(
            steps,
            REFERENCE_RTOL,
            REFERENCE_ATOL,
            self.scale(),
        ))
    }

    /// SHA-256 (hex) of [`Golden::to_text`] of this golden with `content_hash` left out:
    /// every byte of data and metadata.
    pub fn compute_content_hash(&self) -> String {
        use sha2::{Digest, Sha256};
        let bare = Golden {
            content_hash: String::new(),
            ..self.clone()
        };
        let digest = Sha256::digest(bare.to_text().as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The canonical text of a golden file (what regeneration writes; deterministic).
    pub fn to_text(&self) -> String {
        serde_json::to_string_pretty(self).expect("golden files serialise") + "\n"
    }
}
