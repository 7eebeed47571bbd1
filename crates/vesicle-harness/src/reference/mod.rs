//! The pyo3 bridge to the SciPy and diffrax reference scripts in `reference/python/`
//! (feature `reference`; the default build never links libpython).
//!
//! The embedded interpreter does not read `VIRTUAL_ENV`, so the bridge adds the reference
//! virtual environment's site-packages (made by `ci/setup-python.sh`) with `site.addsitedir`
//! before importing anything, and puts `reference/python` on `sys.path`. Python exceptions
//! become [`ReferenceError`]s naming the script, the scene and the traceback; nothing panics
//! across the boundary.

pub mod analysis;
pub mod peers;
pub mod regenerate;
pub mod sde;

use pyo3::prelude::*;
use pyo3::types::PyList;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use vesicle_ks::scene::SceneFile;
use vesicle_ks::Samples;

/// The script module the bridge calls.
pub const SCRIPT: &str = "reference/python/vesicle_ref/solve.py";

/// A failure on the Python side, or a missing environment.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum ReferenceError {
    /// The virtual environment is not there.
    #[error("Python reference environment not found at {venv}: run `bash ci/setup-python.sh` (or set VESICLE_VENV)")]
    MissingEnvironment {
        /// Where it was looked for.
        venv: String,
    },
    /// A Python exception.
    #[error("{script} failed on scene {scene} ({library} {solver}): {message}")]
    Python {
        /// The script.
        script: String,
        /// Scene name or path.
        scene: String,
        /// Library.
        library: String,
        /// Solver.
        solver: String,
        /// Exception and traceback.
        message: String,
    },
    /// The two references disagree, or another check of regeneration failed.
    #[error("golden regeneration failed for {scene}: {message}")]
    Regeneration {
        /// Scene.
        scene: String,
        /// What failed.
        message: String,
    },
}

impl ReferenceError {
    /// The constructor of [`ReferenceError::Python`] for one call site: `script` run on
    /// `scene` with `library`/`solver` (`"-"` where none applies), taking the exception's
    /// message; for `map_err` or a local `fail`.
    pub fn python(
        script: &str,
        scene: &str,
        library: &str,
        solver: &str,
    ) -> impl Fn(String) -> Self {
        let (script, scene, library, solver) = (
            script.to_string(),
            scene.to_string(),
            library.to_string(),
            solver.to_string(),
        );
        move |message| ReferenceError::Python {
            script: script.clone(),
            scene: scene.clone(),
            library: library.clone(),
            solver: solver.clone(),
            message,
        }
    }
}

/// Arrays and metadata returned by `vesicle_ref.solve.solve`.
#[derive(Debug, Clone, Deserialize)]
pub struct ReferenceSolution {
    /// Sample times, alpha and theta.
    #[serde(flatten)]
    pub samples: Samples,
    /// Library statistics.
    pub stats: serde_json::Value,
    /// Library.
    pub library: String,
    /// Solver.
    pub solver: String,
    /// Versions of Python and every package.
    pub versions: serde_json::Value,
}

/// Where the reference environment lives: `$VESICLE_VENV`, else `<repo>/.venv`.
pub fn venv_dir() -> PathBuf {
    std::env::var_os("VESICLE_VENV")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join(".venv"))
}

fn repo_root() -> PathBuf {
    crate::repo_root()
}

fn site_packages(venv: &Path) -> Option<PathBuf> {
    let lib = venv.join("lib");
    std::fs::read_dir(&lib)
        .ok()?
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("site-packages"))
        .find(|p| p.is_dir())
}

/// Imports `sys`/`site`, adds the venv and the script folder (once), and returns the module
/// `vesicle_ref.solve`.
fn module<'py>(py: Python<'py>) -> Result<Bound<'py, PyModule>, (String, PyErr)> {
    import(py, "vesicle_ref.solve")
}

/// Like [`module`], for any module of `reference/python`.
fn import<'py>(py: Python<'py>, name: &str) -> Result<Bound<'py, PyModule>, (String, PyErr)> {
    let sys = py
        .import("sys")
        .map_err(|e| ("import sys".to_string(), e))?;
    let venv = venv_dir();
    let site_dir = site_packages(&venv).ok_or_else(|| {
        (
            "venv".to_string(),
            pyo3::exceptions::PyFileNotFoundError::new_err(venv.display().to_string()),
        )
    })?;
    let path = sys
        .getattr("path")
        .and_then(|p| p.cast_into::<PyList>().map_err(PyErr::from))
        .map_err(|e| ("sys.path".to_string(), e))?;
    let scripts = repo_root().join("reference").join("python");
    let scripts_s = scripts.display().to_string();
    let already: bool = path.contains(&scripts_s).unwrap_or(false);
    if !already {
        // addsitedir processes the venv's .pth files but appends; the venv must come first so
        // that no package of the base interpreter shadows a pinned one.
        let site_s = site_dir.display().to_string();
        py.import("site")
            .and_then(|site| site.call_method1("addsitedir", (site_s.as_str(),)))
            .map_err(|e| ("site.addsitedir".to_string(), e))?;
        path.insert(0, &site_s)
            .map_err(|e| ("sys.path.insert".to_string(), e))?;
        path.insert(0, &scripts_s)
            .map_err(|e| ("sys.path.insert".to_string(), e))?;
    }
    py.import(name).map_err(|e| (format!("import {name}"), e))
}

fn describe(py: Python<'_>, what: &str, e: PyErr) -> String {
    let tb = e
        .traceback(py)
        .and_then(|tb| tb.format().ok())
        .unwrap_or_default();
    format!("{what}: {e}\n{tb}")
}

/// `json.dumps` of a Python result, as text.
fn to_json(py: Python<'_>, value: Bound<'_, PyAny>) -> Result<String, String> {
    py.import("json")
        .and_then(|json| json.call_method1("dumps", (value,)))
        .and_then(|s| s.extract::<String>())
        .map_err(|e| describe(py, "json.dumps(result)", e))
}

/// Checks that the environment exists before touching Python.
pub fn check_environment() -> Result<(), ReferenceError> {
    let venv = venv_dir();
    if site_packages(&venv).is_none() {
        return Err(ReferenceError::MissingEnvironment {
            venv: venv.display().to_string(),
        });
    }
    Ok(())
}

/// `sys.version` of the embedded interpreter and the `version` line of the venv's
/// `pyvenv.cfg`, to check that the binary links the venv's own libpython.
pub fn interpreter_versions() -> Result<(String, String), ReferenceError> {
    check_environment()?;
    let cfg = std::fs::read_to_string(venv_dir().join("pyvenv.cfg")).unwrap_or_default();
    let venv_version = cfg
        .lines()
        .find_map(|l| {
            l.strip_prefix("version")
                .map(|r| r.trim_start_matches([' ', '=']).trim().to_string())
        })
        .unwrap_or_default();
    let embedded = Python::attach(|py| -> PyResult<String> {
        py.import("sys")?.getattr("version")?.extract()
    })
    .map_err(|e| ReferenceError::python("sys", "-", "-", "-")(e.to_string()))?;
    Ok((embedded, venv_version))
}

/// Solves `scene` with `library`/`solver` at the given tolerances, sampled at `t_eval`.
pub fn solve(
    scene: &SceneFile,
    scene_label: &str,
    library: &str,
    solver: &str,
    rtol: f64,
    atol: f64,
    t_eval: &[f64],
) -> Result<ReferenceSolution, ReferenceError> {
    check_environment()?;
    let scene_json = serde_json::to_string(scene).expect("scenes serialise");
    let fail = ReferenceError::python(SCRIPT, scene_label, library, solver);
    let text: Result<String, String> = Python::attach(|py| {
        let m = module(py).map_err(|(what, e)| describe(py, &what, e))?;
        let result = m
            .getattr("solve")
            .and_then(|f| {
                f.call1((
                    scene_json.as_str(),
                    library,
                    solver,
                    rtol,
                    atol,
                    t_eval.to_vec(),
                ))
            })
            .map_err(|e| describe(py, "solve()", e))?;
        to_json(py, result)
    });
    let text = text.map_err(&fail)?;
    let sol: ReferenceSolution =
        serde_json::from_str(&text).map_err(|e| fail(format!("unexpected result shape: {e}")))?;
    if sol.samples.len() != t_eval.len() {
        return Err(fail(format!(
            "returned {} samples for {} requested times",
            sol.samples.len(),
            t_eval.len()
        )));
    }
    if sol
        .samples
        .alpha()
        .iter()
        .chain(sol.samples.theta())
        .any(|v| !v.is_finite())
    {
        return Err(fail("returned a non-finite value".into()));
    }
    Ok(sol)
}
