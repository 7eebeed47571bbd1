//! The `vesicle` binary: every example scene runs with every integrator; every invalid input
//! gives exit code 2 and a message naming the field (a test per rule), never a panic (101).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn vesicle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vesicle"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn scenes() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    assert!(v.len() >= 8, "expected the example scenes, found {v:?}");
    v
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}

#[test]
fn every_scene_runs_with_every_integrator() {
    for scene in scenes() {
        let s = scene.to_str().unwrap();
        let runs: [&[&str]; 6] = [
            &[
                "run",
                s,
                "--integrator",
                "dop853",
                "--rtol",
                "1e-9",
                "--atol",
                "1e-11",
            ],
            &["run", s, "--integrator", "rk4", "--dt", "0.0005"],
            &[
                "run",
                s,
                "--integrator",
                "bdf",
                "--rtol",
                "1e-7",
                "--atol",
                "1e-9",
            ],
            &[
                "run",
                s,
                "--integrator",
                "esdirk34",
                "--rtol",
                "1e-7",
                "--atol",
                "1e-9",
            ],
            &[
                "run",
                s,
                "--integrator",
                "tr_bdf2",
                "--rtol",
                "1e-6",
                "--atol",
                "1e-8",
            ],
            &[
                "run",
                s,
                "--integrator",
                "tsit45",
                "--rtol",
                "1e-8",
                "--atol",
                "1e-10",
            ],
        ];
        for args in runs {
            let doc = json(&vesicle(args));
            assert_eq!(doc["schema_version"], 1);
            let n = doc["scene"]["time"]["samples"].as_u64().unwrap() as usize;
            for key in ["t", "alpha", "theta"] {
                let arr = doc[key].as_array().unwrap();
                assert_eq!(arr.len(), n, "{s} {key}");
                assert!(
                    arr.iter().all(|v| v.as_f64().is_some_and(f64::is_finite)),
                    "{s} {key} has a non-number"
                );
            }
            let stats = &doc["stats"];
            assert!(
                stats["steps"].as_u64().unwrap() > 0 && stats["rhs_evals"].as_u64().unwrap() > 0,
                "{s}"
            );
            let f = doc["scene"]["flow"]["frequency"].as_f64().unwrap();
            let end = doc["scene"]["time"]["end"].as_f64().unwrap();
            let periods = if f > 0.0 && doc["scene"]["flow"]["amplitude"].as_f64().unwrap() > 0.0 {
                (end * f + 1e-9).floor() as usize + 1
            } else {
                0
            };
            assert_eq!(
                doc["strobe"]["t"].as_array().unwrap().len(),
                periods,
                "{s} strobe"
            );
            if doc["model"]["name"] != "deformable" {
                let a = doc["alpha"][0].as_f64().unwrap();
                assert!(
                    doc["alpha"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .all(|v| v.as_f64() == Some(a)),
                    "fixed shape keeps alpha"
                );
            }
        }
    }
}

#[test]
fn out_file_is_written_and_failure_keeps_it() {
    let dir = std::env::temp_dir().join(format!("vesicle-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("run.json");
    let scene = scenes()
        .into_iter()
        .find(|p| p.ends_with("tt-oscillation-f0.1.json"))
        .unwrap();
    let ok = vesicle(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok.status.success());
    let before = std::fs::read(&out).unwrap();
    // A numerical failure (step bound) must leave the earlier result in place.
    let bad = write_scene(&dir, "bad", |s| s["integrator"]["max_steps"] = 10.into());
    let failed = vesicle(&["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(
        failed.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&failed.stderr)
    );
    assert_eq!(std::fs::read(&out).unwrap(), before);
}

fn base() -> serde_json::Value {
    serde_json::json!({
        "vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "eta_mb": 0.0, "shape": "deformable"},
        "flow": {"mean": 0.0, "amplitude": 1.0, "frequency": 0.1},
        "initial": {"alpha": 0.325, "theta": 0.0},
        "time": {"end": 10.0, "samples": 21},
        "integrator": {"method": "rk4", "dt": 0.0005}
    })
}

fn write_scene(dir: &Path, name: &str, edit: impl Fn(&mut serde_json::Value)) -> PathBuf {
    let mut s = base();
    edit(&mut s);
    let p = dir.join(format!("{name}.json"));
    std::fs::write(&p, serde_json::to_string(&s).unwrap()).unwrap();
    p
}

/// Each rule: (case name, edit, text the message must contain).
#[test]
fn every_invalid_input_is_a_named_error_with_exit_code_2() {
    type Edit = fn(&mut serde_json::Value);
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "unknown-field",
            |s| s["vesicle"]["colour"] = "red".into(),
            "colour",
        ),
        ("unknown-top-field", |s| s["extra"] = 1.into(), "extra"),
        (
            "missing-block",
            |s| {
                s.as_object_mut().unwrap().remove("flow");
            },
            "flow",
        ),
        (
            "wrong-type",
            |s| s["time"]["samples"] = "many".into(),
            "samples",
        ),
        (
            "negative-viscosity",
            |s| s["vesicle"]["eta_in"] = (-1.0).into(),
            "vesicle.eta_in",
        ),
        (
            "zero-viscosity",
            |s| s["vesicle"]["eta_in"] = 0.0.into(),
            "vesicle.eta_in",
        ),
        (
            "negative-membrane-viscosity",
            |s| s["vesicle"]["eta_mb"] = (-0.5).into(),
            "vesicle.eta_mb",
        ),
        (
            "membrane-viscosity-with-paper-fits",
            |s| {
                s["vesicle"]["eta_mb"] = 0.5.into();
                s["vesicle"]["shape_functions"] = "paper-fit".into();
            },
            "vesicle.eta_mb",
        ),
        (
            "reduced-volume-too-small",
            |s| s["vesicle"]["reduced_volume"] = 0.5.into(),
            "vesicle.reduced_volume",
        ),
        (
            "reduced-volume-above-one",
            |s| s["vesicle"]["reduced_volume"] = 1.2.into(),
            "vesicle.reduced_volume",
        ),
        (
            "paper-fit-at-other-v",
            |s| {
                s["vesicle"]["reduced_volume"] = 0.85.into();
                s["vesicle"]["shape_functions"] = "paper-fit".into();
            },
            "vesicle.reduced_volume",
        ),
        (
            "unknown-shape-functions",
            |s| s["vesicle"]["shape_functions"] = "spline".into(),
            "shape_functions",
        ),
        (
            "unknown-shape",
            |s| s["vesicle"]["shape"] = "cube".into(),
            "shape",
        ),
        (
            "alpha-above-max",
            |s| s["initial"]["alpha"] = 0.36.into(),
            "initial.alpha",
        ),
        (
            "alpha-at-max",
            |s| s["initial"]["alpha"] = 0.356.into(),
            "initial.alpha",
        ),
        (
            "alpha-zero",
            |s| s["initial"]["alpha"] = 0.0.into(),
            "initial.alpha",
        ),
        (
            "alpha-missing",
            |s| {
                s["initial"].as_object_mut().unwrap().remove("alpha");
            },
            "initial.alpha",
        ),
        (
            "alpha-for-rigid",
            |s| s["vesicle"]["shape"] = "rigid".into(),
            "initial.alpha",
        ),
        (
            "dt-zero",
            |s| s["integrator"]["dt"] = 0.0.into(),
            "integrator.dt",
        ),
        (
            "dt-negative",
            |s| s["integrator"]["dt"] = (-1e-3).into(),
            "integrator.dt",
        ),
        (
            "dt-missing",
            |s| {
                s["integrator"].as_object_mut().unwrap().remove("dt");
            },
            "integrator.dt",
        ),
        (
            "dt-for-adaptive",
            |s| s["integrator"]["method"] = "bdf".into(),
            "integrator.dt",
        ),
        (
            "rtol-missing",
            |s| s["integrator"] = serde_json::json!({"method": "tsit45", "atol": 1e-9}),
            "integrator.rtol",
        ),
        (
            "rtol-too-small",
            |s| {
                s["integrator"] =
                    serde_json::json!({"method": "tsit45", "rtol": 1e-20, "atol": 1e-9})
            },
            "integrator.rtol",
        ),
        (
            "atol-negative",
            |s| s["integrator"] = serde_json::json!({"method": "bdf", "rtol": 1e-6, "atol": -1.0}),
            "integrator.atol",
        ),
        (
            "rtol-for-rk4",
            |s| s["integrator"]["rtol"] = 1e-6.into(),
            "integrator.rtol",
        ),
        (
            "unknown-method",
            |s| s["integrator"]["method"] = "euler".into(),
            "integrator.method",
        ),
        (
            "max-steps-zero",
            |s| s["integrator"]["max_steps"] = 0.into(),
            "integrator.max_steps",
        ),
        ("end-zero", |s| s["time"]["end"] = 0.0.into(), "time.end"),
        (
            "end-negative",
            |s| s["time"]["end"] = (-5.0).into(),
            "time.end",
        ),
        ("end-huge", |s| s["time"]["end"] = 1e12.into(), "time.end"),
        (
            "samples-zero",
            |s| s["time"]["samples"] = 0.into(),
            "time.samples",
        ),
        (
            "samples-huge",
            |s| s["time"]["samples"] = 100_000_000u64.into(),
            "time.samples",
        ),
        (
            "frequency-negative",
            |s| s["flow"]["frequency"] = (-0.1).into(),
            "flow.frequency",
        ),
        (
            "amplitude-negative",
            |s| s["flow"]["amplitude"] = (-1.0).into(),
            "flow.amplitude",
        ),
        (
            "theta-huge",
            |s| s["initial"]["theta"] = 1e300.into(),
            "initial.theta",
        ),
        (
            "not-json",
            |s| *s = serde_json::Value::String("oops".into()),
            "schema",
        ),
    ];
    let dir = std::env::temp_dir().join(format!("vesicle-invalid-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, edit, needle) in cases {
        let path = write_scene(&dir, name, edit);
        let out = vesicle(&["run", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{name}: exit {:?}, stderr {stderr}",
            out.status.code()
        );
        assert!(
            stderr.contains(needle),
            "{name}: message does not name `{needle}`: {stderr}"
        );
        assert!(out.stdout.is_empty(), "{name}: wrote output");
    }
    // Files that do not exist or flags out of range.
    let missing = vesicle(&["run", "/nonexistent/scene.json"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/scene.json"));
    let good = write_scene(&dir, "good", |_| {});
    for (flags, needle) in [
        (vec!["--dt", "-1"], "dt"),
        (
            vec!["--integrator", "bdf", "--rtol", "2", "--atol", "1e-9"],
            "rtol",
        ),
        (vec!["--integrator", "nope"], "integrator.method"),
    ] {
        let mut args = vec!["run", good.to_str().unwrap()];
        args.extend(flags.iter().copied());
        let out = vesicle(&args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{flags:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(needle),
            "{flags:?}"
        );
    }
    for args in [
        vec!["steady", "--eta", "-1", "--shear", "1"],
        vec!["steady", "--eta", "1", "--shear", "0"],
        vec!["steady", "--eta", "1", "--shear", "1", "--v-star", "0.5"],
        vec!["geometry", "--v-star", "0.3"],
        vec!["geometry", "--v-star", "0.9", "--alpha", "0.5"],
        vec!["bogus"],
    ] {
        let out = vesicle(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn steady_classifies_the_three_phases() {
    let tt = json(&vesicle(&["steady", "--eta", "1", "--shear", "1"]));
    assert_eq!(tt["phase"], "TT");
    let b = tt["B"].as_f64().unwrap();
    let theta = tt["theta_ss"].as_f64().unwrap();
    assert!((theta - 0.5 * (1.0 / b).acos()).abs() < 1e-12);
    assert!(tt["alpha_ss"].as_f64().unwrap() > 0.32483);
    assert_eq!(
        json(&vesicle(&["steady", "--eta", "8", "--shear", "1"]))["phase"],
        "TB"
    );
    let sw = json(&vesicle(&["steady", "--eta", "6", "--shear", "10"]));
    assert_eq!(sw["phase"], "SW");
    assert!(sw["B"].is_null() && sw["theta_ss"].is_null());
}

#[test]
fn list_prints_the_registry() {
    let doc = json(&vesicle(&["list"]));
    let names: Vec<&str> = doc["integrators"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["rk4", "bdf", "esdirk34", "tr_bdf2", "tsit45", "dop853", "verner7", "verner9"]
    );
    let models: Vec<&str> = doc["models"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(models, ["deformable", "rigid", "jeffery"]);
}

/// Regression (issue 11): `attractors --initial-alpha` is bounded by the scene's own shape
/// functions. At V* = 0.85 alpha_max is 0.437, so 0.40 (above the paper fit's 0.356) is a
/// valid start; 0.44 is not; and a Jeffery scene, whose shape is fixed, takes none.
#[test]
fn initial_alpha_bounds_come_from_the_scenes_shape_functions() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/scenes");
    let v085 = golden.join("tt-v0.85-f0.1.json");
    let v085 = v085.to_str().unwrap();
    let ok = vesicle(&[
        "attractors",
        v085,
        "--initial-alpha",
        "0.40",
        "--initial-thetas",
        "1",
        "--periods",
        "3",
        "--integrator",
        "dop853",
        "--rtol",
        "1e-8",
        "--atol",
        "1e-10",
    ]);
    assert_ne!(
        ok.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let bad = vesicle(&["attractors", v085, "--initial-alpha", "0.44"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("alpha_max = 0.43"));
    let jeffery = golden.join("jeffery-f0.1.json");
    let out = vesicle(&[
        "attractors",
        jeffery.to_str().unwrap(),
        "--initial-alpha",
        "0.3",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--initial-alpha"));
}

/// `vesicle sweep` then `vesicle sweep plot DIR`: the figure lands in `DIR/_plot` (PNG, SVG,
/// JSON), and the dataset directory holds nothing else that a Parquet dataset reader would
/// take for data (`pyarrow.parquet.read_table(DIR)` skips names starting with `_` or `.`;
/// a `plot/` folder made it fail on the figure's JSON).
#[test]
fn a_sweep_plot_stays_out_of_the_dataset() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.json");
    std::fs::write(
        &spec,
        r#"{"base": {"vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "shape": "deformable"},
  "flow": {"mean": 1.0, "amplitude": 0.0, "frequency": 0.0}, "initial": {"alpha": 0.325, "theta": 0.0},
  "time": {"end": 1.0, "samples": 2}, "integrator": {"method": "rk4", "dt": 0.01}},
 "axes": [{"field": "vesicle.eta_in", "values": [1.0, 8.0]}, {"field": "flow.mean", "values": [0.5, 1.0]}],
 "analysis": {"kind": "steady"}, "shard_size": 2}"#,
    )
    .unwrap();
    let data = dir.path().join("out");
    let data_s = data.to_str().unwrap();
    let out = vesicle(&["sweep", spec.to_str().unwrap(), "--out", data_s]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = vesicle(&["sweep", "plot", data_s]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for ext in ["png", "svg", "json"] {
        let figure = std::fs::read_dir(data.join("_plot"))
            .unwrap()
            .filter_map(|e| e.ok())
            .any(|e| e.path().extension().is_some_and(|x| x == ext));
        assert!(figure, "no .{ext} in {}", data.join("_plot").display());
    }
    for entry in std::fs::read_dir(&data).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(
            name.starts_with('_') || name.starts_with('.') || name.ends_with(".parquet"),
            "{name} would be read as part of the dataset"
        );
    }
}

/// `run --no-check` writes the same trajectory without the accuracy check's estimate, and
/// refuses `--strict` (whose warnings come from that check).
#[test]
fn run_without_the_accuracy_check() {
    let scene = scenes()[0].clone();
    let s = scene.to_str().unwrap();
    let checked = json(&vesicle(&["run", s]));
    let unchecked = json(&vesicle(&["run", s, "--no-check"]));
    assert_eq!(checked["theta"], unchecked["theta"]);
    assert_eq!(checked["alpha"], unchecked["alpha"]);
    assert!(checked["accuracy"]["theta_error"].is_number());
    assert!(unchecked["accuracy"]["theta_error"].is_null());
    assert!(unchecked["accuracy"]["check"]
        .as_str()
        .is_some_and(|c| c.starts_with("not run")));
    let both = vesicle(&["run", s, "--no-check", "--strict"]);
    assert_eq!(both.status.code(), Some(2));
}
