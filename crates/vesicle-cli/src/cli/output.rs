//! JSON documents written by the CLI, and atomic file output.

use super::{Failure, SCHEMA_VERSION};
use std::io::Write;
use std::path::Path;
use vesicle_harness::provenance::SceneHash;
use vesicle_ks::integrate::Method;
use vesicle_ks::scene::{Scene, Trajectory};

/// The `vesicle run` document.
pub fn run_document(scene: &Scene, traj: &Trajectory) -> serde_json::Value {
    let integrator = integrator_doc(&scene.method);
    let mut doc = serde_json::json!({
        "schema_version": SCHEMA_VERSION,
        "scene": scene.spec,
        "scene_hash": scene.spec.hash(),
        "model": scene.model_summary(),
        "integrator": integrator,
        "stats": traj.stats,
        "t": traj.t,
        "alpha": traj.alpha,
        "theta": traj.theta,
        "strobe": traj.strobe,
    });
    if !traj.events.is_empty() {
        doc["events"] = serde_json::json!(traj.events);
    }
    doc
}

/// The `integrator` block of an output document.
pub fn integrator_doc(method: &Method) -> serde_json::Value {
    match method {
        Method::Rk4(m) => {
            serde_json::json!({"method": "rk4", "dt": m.dt, "max_steps": m.max_steps})
        }
        Method::Adaptive(m) => {
            serde_json::json!({"method": m.scheme, "rtol": m.rtol, "atol": m.atol, "max_steps": m.max_steps})
        }
        Method::Explicit(m) => {
            serde_json::json!({"method": m.pair, "rtol": m.rtol, "atol": m.atol, "max_steps": m.max_steps})
        }
    }
}

/// Writes `doc` to stdout, or to `path` through a temporary file renamed into place, so a
/// failed run never clobbers an existing result.
pub fn write_json(doc: &serde_json::Value, path: Option<&Path>) -> Result<(), Failure> {
    let text = serde_json::to_string(doc).expect("JSON values always serialise");
    match path {
        None => {
            let mut out = std::io::stdout().lock();
            writeln!(out, "{text}").map_err(|e| Failure::io(format!("cannot write to stdout: {e}")))
        }
        Some(path) => {
            let tmp = path.with_extension("json.partial");
            std::fs::write(&tmp, text + "\n")
                .and_then(|_| std::fs::rename(&tmp, path))
                .map_err(|e| Failure::io(format!("cannot write {}: {e}", path.display())))
        }
    }
}
