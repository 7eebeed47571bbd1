//! `vesicle golden regenerate-analysis`: writes `tests/golden/analysis/analysis.json`, the
//! analysis goldens, from the independent Python reference
//! `reference/python/vesicle_ref/analysis` (`golden(spec)`: stroboscopic fixed points and
//! Floquet multipliers from the variational equations, pseudo-arclength continuation with
//! fold / period-doubling / Neimark–Sacker test functions, the Hopf and TB-start points of the
//! steady system, rotation numbers, attractor counts; written from the mathematics, not from
//! the Rust analyses).
//!
//! The input is `tests/golden/analysis/spec.json` (which points, written by hand like a
//! scene); the output carries the spec, its hash, the reference's tolerances and library
//! versions, and a SHA-256 of the result, so `vesicle verify` can tell an edited file from a
//! regenerated one. The file is written to a temporary file in the same folder and renamed,
//! so a failed regeneration leaves the old golden as it was.

use super::{describe, import, to_json, ReferenceError};
use crate::provenance::sha256_hex;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

/// Format tag of the analysis golden file.
pub const FORMAT: &str = "vesicle-ks analysis golden v1";
/// The spec file inside the analysis golden folder.
pub const SPEC_FILE: &str = "spec.json";
/// The golden file inside the analysis golden folder.
pub const GOLDEN_FILE: &str = "analysis.json";
/// The Python entry point.
pub const SCRIPT: &str = "reference/python/vesicle_ref/analysis (golden)";

/// Runs the Python reference on `DIR/analysis/spec.json` and writes `DIR/analysis/analysis.json`.
pub fn regenerate(golden_dir: &Path) -> Result<PathBuf, ReferenceError> {
    super::check_environment()?;
    let dir = golden_dir.join("analysis");
    let spec_path = dir.join(SPEC_FILE);
    let fail = |message: String| ReferenceError::Regeneration {
        scene: spec_path.display().to_string(),
        message,
    };
    let spec_text = std::fs::read_to_string(&spec_path)
        .map_err(|e| fail(format!("cannot read the spec: {e}")))?;
    let spec: serde_json::Value =
        serde_json::from_str(&spec_text).map_err(|e| fail(format!("invalid spec JSON: {e}")))?;
    let spec_json = serde_json::to_string(&spec).expect("a JSON value serialises");
    let text: Result<String, String> = Python::attach(|py| {
        let json = py
            .import("json")
            .map_err(|e| describe(py, "import json", e))?;
        let spec_py = json
            .call_method1("loads", (spec_json.as_str(),))
            .map_err(|e| describe(py, "json.loads(spec)", e))?;
        let m = import(py, "vesicle_ref.analysis").map_err(|(what, e)| describe(py, &what, e))?;
        let result = m
            .getattr("golden")
            .and_then(|f| f.call1((spec_py,)))
            .map_err(|e| describe(py, "golden(spec)", e))?;
        to_json(py, result)
    });
    let text = text.map_err(ReferenceError::python(
        SCRIPT,
        &spec_path.display().to_string(),
        "scipy",
        "DOP853 + variational equations",
    ))?;
    let result: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| fail(format!("the reference returned invalid JSON: {e}")))?;
    let result_json = serde_json::to_string(&result).expect("a JSON value serialises");
    let doc = serde_json::json!({
        "format": FORMAT,
        "generator": "vesicle golden regenerate-analysis",
        "spec_sha256": sha256_hex(&spec_json),
        "result_sha256": sha256_hex(&result_json),
        "spec": spec,
        "result": result,
    });
    let out = dir.join(GOLDEN_FILE);
    let tmp = dir.join(format!(".{GOLDEN_FILE}.{}.tmp", std::process::id()));
    let body = serde_json::to_string_pretty(&doc).expect("a JSON value serialises") + "\n";
    std::fs::write(&tmp, body)
        .and_then(|_| std::fs::rename(&tmp, &out))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            fail(format!("cannot write {}: {e}", out.display()))
        })?;
    Ok(out)
}
