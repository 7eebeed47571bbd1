//! The sweep runner's contract, tested on the crate itself (the CLI's `vesicle sweep` and the
//! Python package's `vesicle_ks.sweep` are thin callers; their own tests compare the two):
//! the point grid, shard resumption to the same bytes, failed points as rows, the work bound
//! per point, and a directory of another sweep refused. Every scene is small (rk4 over one
//! time unit), so the whole file runs in well under a second of integration.

use std::path::Path;
use vesicle_sweep::analysis::Analysis;
use vesicle_sweep::shard::{read_rows, shard_path};
use vesicle_sweep::{plan, run_local, DocError, Sweep, SweepSpec};

/// A sweep over `axes` (JSON) of the trajectory summary of a small deformable scene.
fn sweep(axes: &str, shard_size: usize) -> Result<Sweep, String> {
    sweep_of(
        r#"{"method": "rk4", "dt": 0.01}"#,
        0.1,
        1.0,
        axes,
        r#"{"kind": "summary"}"#,
        shard_size,
    )
}

/// A sweep of `analysis` over `axes` of a deformable scene (gamma_0 = 1, eta_in = 1) at
/// frequency `f` to time `end`, with `integrator` (JSON).
fn sweep_of(
    integrator: &str,
    f: f64,
    end: f64,
    axes: &str,
    analysis: &str,
    shard_size: usize,
) -> Result<Sweep, String> {
    let text = format!(
        r#"{{
  "name": "test",
  "base": {{
    "vesicle": {{"reduced_volume": 0.9, "eta_in": 1.0, "eta_mb": 0.0, "shape": "deformable"}},
    "flow": {{"mean": 0.0, "amplitude": 1.0, "frequency": {f}}},
    "initial": {{"alpha": 0.325, "theta": 0.0}},
    "time": {{"end": {end}, "samples": 3}},
    "integrator": {integrator}
  }},
  "axes": {axes},
  "analysis": {analysis},
  "shard_size": {shard_size}
}}"#
    );
    SweepSpec::parse(&text, "test.json")
        .and_then(|s| s.resolve(Path::new(".")))
        .map_err(|e| e.to_string())
}

const GRID: &str = r#"[
    {"field": "flow.amplitude", "values": [0.5, 1.0, 2.0]},
    {"field": "initial.theta", "range": {"start": 0.0, "stop": 1.0, "num": 4}}
]"#;

#[test]
fn points_are_the_product_of_the_axes_last_axis_fastest() {
    let s = sweep(GRID, 5).unwrap();
    assert_eq!((s.points(), s.shards()), (12, 3));
    assert_eq!(s.shard_points(0), 0..5);
    assert_eq!(s.shard_points(2), 10..12);
    assert_eq!(s.coordinates(0), vec![0.5, 0.0]);
    assert_eq!(s.coordinates(3), vec![0.5, 1.0]);
    assert_eq!(s.coordinates(5), vec![1.0, 1.0 / 3.0]);
    assert_eq!(s.coordinates(11), vec![2.0, 1.0]);
    // The point's scene carries its coordinates, and nothing else changes.
    let scene = s.scene(5).unwrap();
    assert_eq!(scene.spec().flow.amplitude, 1.0);
    assert_eq!(scene.spec().initial.theta, 1.0 / 3.0);
    assert_eq!(scene.spec().flow.frequency, 0.1);
}

#[test]
fn a_range_includes_both_ends_exactly() {
    let s = sweep(
        r#"[{"field": "flow.frequency", "range": {"start": 0.01, "stop": 0.5, "num": 200, "scale": "log"}}]"#,
        64,
    )
    .unwrap();
    let v = &s.axes[0].values;
    assert_eq!((v[0], v[199], v.len()), (0.01, 0.5, 200));
    assert!(v.windows(2).all(|w| w[0] < w[1]), "increasing");
    // evenly spaced logarithms: every ratio is (0.5/0.01)^(1/199) to rounding (a few ulp of
    // the exp of the interpolated logarithm)
    let ratio = (0.5f64 / 0.01).powf(1.0 / 199.0);
    for w in v.windows(2) {
        assert!((w[1] / w[0] - ratio).abs() < 1e-13, "{w:?}");
    }
}

#[test]
fn bad_specs_name_the_field_or_the_point() {
    let e = sweep(r#"[{"field": "flow.nonsense", "values": [1.0]}]"#, 4).unwrap_err();
    assert!(e.contains("flow.nonsense"), "{e}");
    let e = sweep(r#"[{"field": "vesicle.eta_in", "values": [1.0, -1.0]}]"#, 4).unwrap_err();
    assert!(e.contains("vesicle.eta_in") && e.contains("point 1"), "{e}");
    let e = sweep(r#"[{"field": "flow.frequency", "range": {"start": 0.0, "stop": 1.0, "num": 3, "scale": "log"}}]"#, 4).unwrap_err();
    assert!(e.contains("log range"), "{e}");
    let e = sweep(GRID, 0).unwrap_err();
    assert!(e.contains("shard_size"), "{e}");
}

fn files(dir: &Path, shards: usize) -> Vec<Vec<u8>> {
    (0..shards)
        .map(|k| std::fs::read(shard_path(dir, k)).unwrap())
        .collect()
}

#[test]
fn an_interrupted_run_resumes_to_the_same_bytes() {
    let s = sweep(GRID, 5).unwrap();
    let whole = tempfile::tempdir().unwrap();
    let first = run_local(&s, whole.path(), &|| {}).unwrap();
    assert_eq!((first.computed, first.computed_points), (3, 12));
    let reference = files(whole.path(), 3);
    // A second run over a finished directory computes nothing.
    let again = run_local(&s, whole.path(), &|| {}).unwrap();
    assert_eq!(again.computed, 0);
    // "Killed" after shard 0: shard 1 never written, shard 2 left as a torn file (what a
    // writer without the atomic rename would leave). The rerun computes exactly those two and
    // ends with the uninterrupted run's bytes.
    let cut = tempfile::tempdir().unwrap();
    assert_eq!(plan(&s, cut.path()).unwrap(), vec![0, 1, 2]);
    vesicle_sweep::run_shard(&s, cut.path(), 0, &|| {}).unwrap();
    std::fs::write(shard_path(cut.path(), 2), &reference[2][..100]).unwrap();
    assert_eq!(plan(&s, cut.path()).unwrap(), vec![1, 2]);
    let resumed = run_local(&s, cut.path(), &|| {}).unwrap();
    assert_eq!((resumed.computed, resumed.computed_points), (2, 7));
    assert_eq!(files(cut.path(), 3), reference);
}

#[test]
fn a_failing_point_is_a_failed_row_with_its_message() {
    // max_steps = 10 cannot reach t = 1 at dt = 0.01: a numerical failure at that point only.
    let s = sweep(
        r#"[{"field": "integrator.max_steps", "values": [1000, 10, 1000]}]"#,
        8,
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    run_local(&s, dir.path(), &|| {}).unwrap();
    let rows = read_rows(&shard_path(dir.path(), 0)).unwrap();
    assert_eq!(rows.len(), 3, "no row dropped");
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str().unwrap()).collect();
    assert_eq!(status, ["ok", "failed", "ok"]);
    let message = rows[1]["message"].as_str().unwrap();
    assert!(message.contains("steps"), "{message}");
    assert!(rows[0]["message"].is_null() || rows[0]["message"] == "");
}

#[test]
fn a_point_over_the_work_bound_is_refused_before_it_runs() {
    let s = sweep(r#"[{"field": "time.end", "values": [1.0, 1e6]}]"#, 8).unwrap();
    let small = s.scene(0).unwrap();
    let large = s.scene(1).unwrap();
    // rk4 at dt = 0.01 to t = 1e6 is 1e8 steps: over a bound of 1e7, under the default.
    assert!(Analysis::Summary.document(&small, 1e7).is_ok());
    match Analysis::Summary.document(&large, 1e7) {
        Err(DocError::Work(w)) => assert!(w.estimate >= 1e8 && w.limit == 1e7, "{w:?}"),
        other => panic!("expected the work bound, got {other:?}"),
    }
}

#[test]
fn a_directory_of_another_sweep_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = sweep(GRID, 5).unwrap();
    let b = sweep(GRID, 6).unwrap();
    assert_ne!(a.hash(), b.hash());
    plan(&a, dir.path()).unwrap();
    let e = plan(&b, dir.path()).unwrap_err().to_string();
    assert!(e.contains("holds another sweep"), "{e}");
}

/// A sweep of `analysis` over the amplitude and the initial angle (dop853, f = 0.25, where
/// TT and the cycle around -pi/2 coexist at amplitude 1): the points of one amplitude run
/// together in one lane batch (`run::shard_rows`), and each row is, to the bit, the row of
/// that point evaluated alone (`Analysis::row`), including its document.
fn rows_together_and_alone(analysis: &str) -> Vec<serde_json::Value> {
    let axes = r#"[
        {"field": "flow.amplitude", "values": [0.5, 1.0]},
        {"field": "initial.theta", "range": {"start": -1.5, "stop": 1.5, "num": 6}}
    ]"#;
    let dop853 = r#"{"method": "dop853", "rtol": 1e-9, "atol": 1e-11}"#;
    let s = sweep_of(dop853, 0.25, 40.0, axes, analysis, 12).unwrap();
    assert!(s.analysis.runs_together());
    let together = vesicle_sweep::run::shard_rows(&s, 0, &|| {});
    assert_eq!(together.len(), 12);
    together
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let alone = s.analysis.row(i, s.coordinates(i), &s.scene(i).unwrap());
            assert_eq!(row.point, i);
            assert_eq!(row.status, "ok", "{:?}", row.message);
            assert_eq!(row, &alone, "point {i}");
            serde_json::from_str(row.document.as_ref().unwrap()).unwrap()
        })
        .collect()
}

#[test]
fn attractor_points_differing_only_in_the_initial_angle_run_together_with_their_own_bits() {
    let docs = rows_together_and_alone(r#"{"kind": "attractor", "periods": 200}"#);
    let classes: std::collections::BTreeSet<String> = docs
        .iter()
        .map(|d| d["attractor"]["class"].to_string())
        .collect();
    assert!(classes.len() >= 2, "both basins are sampled: {classes:?}");
}

#[test]
fn summary_points_differing_only_in_the_initial_angle_run_together_with_their_own_bits() {
    let docs = rows_together_and_alone(r#"{"kind": "summary"}"#);
    assert!(docs
        .iter()
        .all(|d| d["stats"]["steps"].as_u64().unwrap() > 10));
}
