//! `vesicle sweep` and `vesicle sweep plot` under hostile input (issue 29): names from a spec
//! never leave the output folder, one sweep per dataset folder, shards verified before they
//! are kept or drawn, thread counts in range, and the whole spec checked before any work.
//! Every sweep here is a few steady-phase points (no integration), so the file runs in
//! seconds.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary under test (`VESICLE_FAULTS_BIN` overrides it, to run these tests against
/// another build, e.g. the one before a fix).
fn vesicle(args: &[&str]) -> Output {
    let bin = std::env::var_os("VESICLE_FAULTS_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_vesicle")));
    Command::new(bin)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        stderr(out)
    );
}

/// Asserts exit 2 (invalid input) and that the message contains every one of `words`.
fn assert_refused(out: &Output, words: &[&str]) {
    let e = stderr(out);
    assert_eq!(out.status.code(), Some(2), "{e}");
    for w in words {
        assert!(e.contains(w), "no {w:?} in: {e}");
    }
}

const BASE: &str = r#"{"vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "shape": "deformable"},
  "flow": {"mean": 1.0, "amplitude": 0.0, "frequency": 0.0}, "initial": {"alpha": 0.325, "theta": 0.0},
  "time": {"end": 1.0, "samples": 2}, "integrator": {"method": "rk4", "dt": 0.01}}"#;

/// The text of a steady-phase sweep over eta_in (`eta`, JSON list) x 2 shear rates, with
/// `extra` (JSON members, each followed by a comma) before the required fields.
fn spec_text(extra: &str, eta: &str, shard_size: usize) -> String {
    format!(
        r#"{{{extra} "base": {BASE},
 "axes": [{{"field": "vesicle.eta_in", "values": {eta}}}, {{"field": "flow.mean", "values": [0.5, 1.0]}}],
 "analysis": {{"kind": "steady"}}, "shard_size": {shard_size}}}"#
    )
}

/// Writes `text` as `file` in `dir` and returns its path.
fn write(dir: &Path, file: &str, text: &str) -> PathBuf {
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(spec: &Path, out: &Path, more: &[&str]) -> Output {
    let mut args = vec![
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(more);
    vesicle(&args)
}

/// Every file under `dir` (recursively), sorted.
fn tree(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.extend(tree(&p));
            } else {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

// ---- 1. names from a spec never leave the output folder ----

/// A spec named `../../victim/precious` wrote `victim/precious.{png,svg,json}` outside the
/// dataset and replaced a file there. Such a name is refused when the spec is read (exit 2,
/// naming the field `name`), before `--out` is even created, and nothing outside is touched.
#[test]
fn a_name_that_leaves_the_output_folder_is_refused_before_any_work() {
    let root = tempfile::tempdir().unwrap();
    let victim = root.path().join("victim");
    std::fs::create_dir(&victim).unwrap();
    for ext in ["png", "svg", "json"] {
        std::fs::write(victim.join(format!("precious.{ext}")), "precious").unwrap();
    }
    let work = root.path().join("a/b");
    std::fs::create_dir_all(&work).unwrap();
    for name in [
        "../../victim/precious",
        "",
        ".",
        "..",
        ".hidden",
        "/tmp/absolute",
        "a/b",
        "a\\b",
        "C:precious",
        "tab\there",
    ] {
        let spec = write(
            &work,
            "spec.json",
            &spec_text(
                &format!("\"name\": {},", serde_json::json!(name)),
                "[1.0, 8.0]",
                2,
            ),
        );
        let out = work.join("out");
        let run = sweep(&spec, &out, &[]);
        assert_refused(&run, &["`name`", "allowed"]);
        assert!(
            !out.exists(),
            "name {name:?}: --out created before the refusal"
        );
    }
    for ext in ["png", "svg", "json"] {
        let text = std::fs::read_to_string(victim.join(format!("precious.{ext}"))).unwrap();
        assert_eq!(text, "precious", "precious.{ext} was replaced");
    }
    assert_eq!(tree(&victim).len(), 3, "nothing written beside the victim");
}

/// The plot guards its own paths too: a dataset whose manifest carries such a name (edited by
/// hand, or written by an older version) is refused by `sweep plot`, and nothing is written
/// outside the dataset.
#[test]
fn sweep_plot_refuses_a_manifest_name_that_leaves_the_plot_folder() {
    let root = tempfile::tempdir().unwrap();
    let work = root.path().join("a/b");
    std::fs::create_dir_all(&work).unwrap();
    let spec = write(
        &work,
        "spec.json",
        &spec_text(r#""name": "fine","#, "[1.0, 8.0]", 2),
    );
    let data = work.join("data");
    assert_ok(&sweep(&spec, &data, &[]));
    let manifest_path = data.join("_sweep.json");
    let mut manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest_path).unwrap()).unwrap();
    let before = tree(root.path());
    for name in ["../../../victim", "", "..", "/tmp/vesicle-victim"] {
        manifest["sweep"]["name"] = serde_json::json!(name);
        std::fs::write(&manifest_path, manifest.to_string()).unwrap();
        let plot = vesicle(&["sweep", "plot", data.to_str().unwrap()]);
        assert_refused(&plot, &["name", "allowed"]);
    }
    assert_eq!(tree(root.path()), before, "sweep plot wrote a file");
    assert!(!Path::new("/tmp/vesicle-victim.png").exists());
}
