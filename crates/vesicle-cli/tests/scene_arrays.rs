//! Issue 29, findings 9 and 15: a JSON array where a scene expects an object is refused
//! naming the field (it was read by position: `"flow": [1, 2, 3]` ran as mean 1, amplitude 2,
//! frequency 3), and the global `--max-work` works before or after the subcommand.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn vesicle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vesicle"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn scene() -> serde_json::Value {
    serde_json::json!({
        "vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "shape": "deformable"},
        "flow": {"mean": 1.0, "amplitude": 2.0, "frequency": 3.0},
        "initial": {"alpha": 0.3, "theta": 0.1},
        "time": {"end": 1.0, "samples": 3},
        "integrator": {"method": "dop853", "rtol": 1e-9, "atol": 1e-11}
    })
}

/// A fresh temporary folder for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "vesicle-scene-arrays-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, value: &serde_json::Value) -> String {
    let path = dir.join(name);
    std::fs::write(&path, value.to_string()).unwrap();
    path.to_str().unwrap().to_string()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// `vesicle run` of a scene with `block` replaced by an array exits 2 naming the field.
#[test]
fn an_array_where_an_object_is_expected_is_refused_naming_the_field() {
    let dir = temp_dir("blocks");
    for block in [
        "vesicle",
        "flow",
        "initial",
        "time",
        "integrator",
        "output",
        "noise",
    ] {
        let mut s = scene();
        s[block] = serde_json::json!([1.0, 2.0, 3.0]);
        let path = write(&dir, &format!("{block}.json"), &s);
        let out = vesicle(&["run", &path, "--no-check"]);
        assert_eq!(out.status.code(), Some(2), "{block}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(
            err.contains(&format!(
                "field `{block}`: expected an object, found an array"
            )),
            "{block}: {err}"
        );
    }
    let mut s = scene();
    s["events"] = serde_json::json!([["alpha_extremum", null, null, "falling", false]]);
    let out = vesicle(&["run", &write(&dir, "events.json", &s), "--no-check"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("field `events[0]`: expected an object, found an array"),
        "{}",
        stderr(&out)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The finding itself: the positional flow no longer runs; the same numbers as an object
/// still do, and `null` for an optional block is still its absence.
#[test]
fn flow_as_array_is_not_read_by_position() {
    let dir = temp_dir("flow");
    let mut positional = scene();
    positional["flow"] = serde_json::json!([1.0, 2.0, 3.0]);
    let out = vesicle(&[
        "run",
        &write(&dir, "positional.json", &positional),
        "--no-check",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let mut with_null = scene();
    with_null["output"] = serde_json::Value::Null;
    with_null["noise"] = serde_json::Value::Null;
    let a = vesicle(&["run", &write(&dir, "object.json", &scene()), "--no-check"]);
    let b = vesicle(&["run", &write(&dir, "null.json", &with_null), "--no-check"]);
    assert!(a.status.success(), "{}", stderr(&a));
    assert!(b.status.success(), "{}", stderr(&b));
    let doc: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    assert_eq!(doc["scene"]["flow"]["amplitude"], 2.0);
    let without_wall = |o: &Output| {
        let mut v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["stats"]["wall_seconds"] = serde_json::Value::Null;
        v
    };
    assert_eq!(without_wall(&a), without_wall(&b));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--max-work` is global: before the subcommand as after it, with the same effect.
#[test]
fn global_max_work_before_or_after_the_subcommand() {
    let dir = temp_dir("max-work");
    let path = write(&dir, "scene.json", &scene());
    for args in [
        vec!["--max-work", "1e9", "run", &path, "--no-check"],
        vec!["run", &path, "--no-check", "--max-work", "1e9"],
        vec!["run", "--max-work", "1e9", &path, "--no-check"],
    ] {
        let out = vesicle(&args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    }
    // and it is applied in both places: a bound of one step refuses the run (exit 2)
    for args in [
        vec!["--max-work", "1", "run", &path],
        vec!["run", &path, "--max-work", "1"],
    ] {
        let out = vesicle(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains("max-work"),
            "{args:?}: {}",
            stderr(&out)
        );
    }
    // another subcommand, before it
    let out = vesicle(&["--max-work", "1e9", "steady", "--eta", "1", "--shear", "1"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}
