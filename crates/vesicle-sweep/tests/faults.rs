//! The sweep engine under hostile input (issue 29), on the crate itself, so the CLI and the
//! Python package (both thin callers of [`SweepSpec::resolve`], [`plan`] and [`run_shard`])
//! get the same refusals.

use std::path::Path;
use vesicle_sweep::{Sweep, SweepSpec};

const BASE: &str = r#"{"vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "shape": "deformable"},
  "flow": {"mean": 1.0, "amplitude": 1.0, "frequency": 0.1}, "initial": {"alpha": 0.325, "theta": 0.0},
  "time": {"end": 1.0, "samples": 3}, "integrator": {"method": "rk4", "dt": 0.01}}"#;

/// A spec with `extra` members (each followed by a comma), `axes` and `analysis` (JSON).
fn spec_text(extra: &str, axes: &str, analysis: &str) -> String {
    format!(
        r#"{{{extra} "base": {BASE}, "axes": {axes}, "analysis": {analysis}, "shard_size": 2}}"#
    )
}

fn resolve(text: &str) -> Result<Sweep, String> {
    SweepSpec::parse(text, "spec.json")
        .and_then(|s| s.resolve(Path::new(".")))
        .map_err(|e| e.to_string())
}

const AXES: &str = r#"[{"field": "flow.amplitude", "values": [0.5, 1.0, 2.0]}]"#;

#[test]
fn a_name_that_is_not_one_plain_file_name_is_refused() {
    for name in [
        "../../victim/precious",
        "",
        ".",
        "..",
        ".x",
        "/abs",
        "a/b",
        "a\\b",
        "C:x",
        "nul\u{0}",
    ] {
        let text = spec_text(
            &format!("\"name\": {},", serde_json::json!(name)),
            AXES,
            r#"{"kind": "summary"}"#,
        );
        let e = resolve(&text).unwrap_err();
        assert!(
            e.contains("`name`") && e.contains("allowed"),
            "{name:?}: {e}"
        );
    }
    for name in ["fig4a-fine", "a b", "x.y", "théta_1"] {
        let text = spec_text(
            &format!("\"name\": {},", serde_json::json!(name)),
            AXES,
            r#"{"kind": "summary"}"#,
        );
        resolve(&text).unwrap();
    }
    // The canonical form a Dask worker re-resolves is checked too.
    let ok = resolve(&spec_text(
        r#""name": "ok","#,
        AXES,
        r#"{"kind": "summary"}"#,
    ))
    .unwrap();
    let bad = ok
        .canonical_json()
        .replace(r#""name":"ok""#, r#""name":"../x""#);
    assert!(Sweep::from_canonical(&bad)
        .unwrap_err()
        .to_string()
        .contains("`name`"));
}
