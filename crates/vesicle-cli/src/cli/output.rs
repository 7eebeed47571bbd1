//! JSON documents written by the CLI, and atomic file output.

use super::{Failure, SCHEMA_VERSION};
use std::path::Path;
use vesicle_harness::provenance::SceneHash;
use vesicle_ks::scene::accuracy::Accuracy;
use vesicle_ks::scene::{Scene, Trajectory};

/// The `vesicle run` document: the trajectory, its statistics, and `accuracy` (the estimate
/// of its global error, [`vesicle_ks::scene::accuracy`]) with its `warnings`.
pub fn run_document(scene: &Scene, traj: &Trajectory, acc: &Accuracy) -> serde_json::Value {
    let integrator = integrator_doc(scene.method());
    let mut doc = serde_json::json!({
        "schema_version": SCHEMA_VERSION,
        "scene": scene.spec(),
        "scene_hash": scene.spec().hash(),
        "model": scene.model_summary(),
        "integrator": integrator,
        "stats": traj.stats,
        "t": traj.samples.t(),
        "alpha": traj.samples.alpha(),
        "theta": traj.samples.theta(),
        "strobe": traj.strobe,
        "accuracy": acc,
        "warnings": acc.warnings,
    });
    if !traj.events.is_empty() {
        doc["events"] = serde_json::json!(traj.events);
    }
    doc
}

pub use vesicle_harness::provenance::integrator_doc;

/// Writes `doc` (one line) to stdout, or to `path` by [`vesicle_harness::output::write_file`]:
/// a regular file is replaced atomically (unique temporary file, fsync, rename), a device or
/// FIFO is written through, anything else is refused (exit 2); a write error is exit 1.
pub fn write_json(doc: &serde_json::Value, path: Option<&Path>) -> Result<(), Failure> {
    let text = serde_json::to_string(doc).expect("JSON values always serialise") + "\n";
    match path {
        None => write_stdout(&text),
        Some(path) => write_file(path, text.as_bytes()),
    }
}

/// Writes text to stdout; a closed stdout or a failed write is exit 1.
pub fn write_stdout(text: &str) -> Result<(), Failure> {
    vesicle_harness::output::write_stdout(text).map_err(Failure::from)
}

/// Writes a file (see [`write_json`]).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    vesicle_harness::output::write_file(path, bytes).map_err(Failure::from)
}

/// A note on stderr (silent when stderr is closed).
pub fn note(text: &str) {
    vesicle_harness::output::note(text)
}

/// Checks before any work that `--out` names something we write to (exit 2 if not).
pub fn check_out(path: Option<&Path>) -> Result<(), Failure> {
    match path {
        Some(p) => vesicle_harness::output::check_destination(p).map_err(Failure::from),
        None => Ok(()),
    }
}
