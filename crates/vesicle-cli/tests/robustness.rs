//! Issue 13, items 1 and 2: each reproduction of the issue, with the behaviour it must have
//! now. Outputs are exactly what the run says (atomic replace of regular files, devices and
//! FIFOs written through, temporary files never left behind, every write error exit 1 and
//! never a panic); input is strict (size cap, one JSON object, one range-message style for
//! every numeric flag, short numbers, exit 2 for every input error).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_vesicle");

fn vesicle(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn code(out: &Output) -> Option<i32> {
    out.status.code()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scene_path(name: &str) -> String {
    repo()
        .join("scenes")
        .join(name)
        .to_str()
        .unwrap()
        .to_string()
}

/// A Jeffery scene (one state variable, fast) with `samples` output times.
fn jeffery_scene(dir: &Path, name: &str, samples: u64) -> String {
    let text = format!(
        r#"{{"vesicle": {{"reduced_volume": 0.9, "eta_in": 1.0, "eta_mb": 0.0, "shape": "jeffery"}},
 "flow": {{"mean": 0.0, "amplitude": 1.0, "frequency": 0.1}},
 "initial": {{"theta": 0.0}},
 "time": {{"end": 100.0, "samples": {samples}}},
 "integrator": {{"method": "rk4", "dt": 0.001}}}}"#
    );
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// Everything in `dir` whose name starts with `.` (our temporary files).
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

fn assert_exit(out: &Output, expected: i32, needle: &str) {
    assert_eq!(
        code(out),
        Some(expected),
        "stderr: {}\nstdout: {}",
        stderr(out),
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(
        stderr(out).contains(needle),
        "expected {needle:?} in stderr: {}",
        stderr(out)
    );
}

// ---------------------------------------------------------------- files

#[test]
fn out_dev_null_stays_a_device() {
    use std::os::unix::fs::FileTypeExt;
    let out = vesicle(&["run", &scene_path("steady-tt.json"), "--out", "/dev/null"]);
    assert_exit(&out, 0, "");
    let ft = std::fs::symlink_metadata("/dev/null").unwrap().file_type();
    assert!(ft.is_char_device(), "/dev/null was replaced");
}

#[test]
fn out_dev_full_is_exit_1_no_space() {
    use std::os::unix::fs::FileTypeExt;
    if !Path::new("/dev/full").exists() {
        return;
    }
    let out = vesicle(&["run", &scene_path("steady-tt.json"), "--out", "/dev/full"]);
    assert_exit(&out, 1, "cannot write /dev/full: No space left on device");
    let ft = std::fs::symlink_metadata("/dev/full").unwrap().file_type();
    assert!(ft.is_char_device(), "/dev/full was replaced");
}

#[test]
fn out_fifo_is_written_through() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    let st = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(st.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let out = vesicle(&[
        "run",
        &scene_path("steady-tt.json"),
        "--out",
        fifo.to_str().unwrap(),
    ]);
    assert_exit(&out, 0, "");
    let bytes = reader.join().unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    assert_eq!(doc["schema_version"], 1);
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
}

#[test]
fn out_symlink_replaces_its_target_and_stays_a_link() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("target.json");
    let link = dir.path().join("link.json");
    std::fs::write(&target, "old").unwrap();
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let out = vesicle(&[
        "run",
        &scene_path("steady-tt.json"),
        "--out",
        link.to_str().unwrap(),
    ]);
    assert_exit(&out, 0, "");
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&target).unwrap()).unwrap();
    assert_eq!(doc["schema_version"], 1);
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn out_folder_or_dangling_link_is_refused_exit_2_before_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = vesicle(&[
        "run",
        &scene_path("steady-tt.json"),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_exit(&out, 2, "refusing to write");
    let link = dir.path().join("dangling.json");
    std::os::unix::fs::symlink(dir.path().join("nowhere"), &link).unwrap();
    let out = vesicle(&[
        "run",
        &scene_path("steady-tt.json"),
        "--out",
        link.to_str().unwrap(),
    ]);
    assert_exit(&out, 2, "dangling symbolic link");
}

#[test]
fn a_users_partial_file_is_never_touched() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("out.json");
    for partial in ["out.json.partial", "out.partial", "out.json.json.partial"] {
        std::fs::write(dir.path().join(partial), "mine").unwrap();
    }
    let out = vesicle(&[
        "run",
        &scene_path("steady-tt.json"),
        "--out",
        out_path.to_str().unwrap(),
    ]);
    assert_exit(&out, 0, "");
    for partial in ["out.json.partial", "out.partial", "out.json.json.partial"] {
        assert_eq!(
            std::fs::read_to_string(dir.path().join(partial)).unwrap(),
            "mine"
        );
    }
    assert!(temporaries(dir.path()).is_empty());
}

#[test]
fn a_failed_run_leaves_the_old_out_file() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("out.json");
    std::fs::write(&out_path, "old").unwrap();
    let out = vesicle(&[
        "run",
        &scene_path("steady-tt.json"),
        "--rtol",
        "-1",
        "--out",
        out_path.to_str().unwrap(),
    ]);
    assert_exit(&out, 2, "integrator.rtol");
    assert_eq!(std::fs::read_to_string(&out_path).unwrap(), "old");
    assert!(temporaries(dir.path()).is_empty());
}

/// Two runs with the same `--out` at once: both exit 0, the file holds the whole result of
/// one of them, and no temporary file is left (the issue: 23 of 30 failed with "No such file
/// or directory" on a shared `<out>.partial`).
#[test]
fn concurrent_runs_with_one_out_never_collide() {
    let dir = tempfile::tempdir().unwrap();
    let a = jeffery_scene(dir.path(), "a.json", 20_001);
    let b = jeffery_scene(dir.path(), "b.json", 20_002);
    let out_path = dir.path().join("out.json");
    for _ in 0..8 {
        let spawn = |s: &str| {
            Command::new(BIN)
                .args(["run", s, "--out", out_path.to_str().unwrap()])
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        };
        let (pa, pb) = (spawn(&a), spawn(&b));
        for p in [pa, pb] {
            let o = p.wait_with_output().unwrap();
            assert_exit(&o, 0, "");
        }
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
        let n = doc["t"].as_array().unwrap().len();
        assert!(n == 20_001 || n == 20_002, "{n}");
        assert!(temporaries(dir.path()).is_empty());
    }
}

/// SIGTERM while the output is being written: the temporary file is removed, the old file
/// and a user's `<out>.partial` are as they were, the exit status is 128 + 15.
#[test]
fn sigterm_while_writing_leaves_no_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let scene = jeffery_scene(dir.path(), "big.json", 2_000_000);
    let out_path = dir.path().join("out.json");
    std::fs::write(&out_path, "old").unwrap();
    std::fs::write(dir.path().join("out.json.partial"), "mine").unwrap();
    let mut caught = false;
    for _ in 0..3 {
        let mut child = Command::new(BIN)
            .args(["run", &scene, "--out", out_path.to_str().unwrap()])
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(60) {
            if !temporaries(dir.path()).is_empty() {
                let st = Command::new("kill")
                    .args(["-TERM", &child.id().to_string()])
                    .status()
                    .unwrap();
                assert!(st.success());
                caught = true;
                break;
            }
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        let status = child.wait().unwrap();
        if caught {
            assert_eq!(status.code(), Some(143), "{status:?}");
            assert!(
                temporaries(dir.path()).is_empty(),
                "{:?}",
                temporaries(dir.path())
            );
            assert_eq!(std::fs::read_to_string(&out_path).unwrap(), "old");
            break;
        }
        // The write finished before we saw it: start again from the old content.
        std::fs::write(&out_path, "old").unwrap();
    }
    assert!(caught, "never saw the temporary file");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("out.json.partial")).unwrap(),
        "mine"
    );
}

fn sh(script: &str) -> Output {
    Command::new("bash")
        .args(["-c", script, "vesicle", BIN])
        .output()
        .unwrap()
}

#[test]
fn closed_stdout_is_exit_1_with_a_message() {
    let s = scene_path("steady-tt.json");
    let out = sh(&format!("\"$1\" run '{s}' >&-"));
    assert_exit(&out, 1, "stdout is closed");
    let out = sh("\"$1\" geometry --v-star 0.9 >&-");
    assert_exit(&out, 1, "stdout is closed");
    // A shell redirection to /dev/null is an open stdout.
    let out = sh(&format!("\"$1\" run '{s}' >/dev/null"));
    assert_exit(&out, 0, "");
}

#[test]
fn closed_stdout_and_stderr_is_exit_1_in_silence() {
    let s = scene_path("steady-tt.json");
    let out = sh(&format!("\"$1\" run '{s}' >&- 2>&-"));
    assert_eq!(code(&out), Some(1));
}

/// `vesicle run S 2>&1 | head -c 10`: the document does not fit the pipe, the write fails,
/// and the error message goes to the same closed pipe: exit 1, never a panic (101).
#[test]
fn a_closed_pipe_is_exit_1_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let scene = jeffery_scene(dir.path(), "s.json", 200_000);
    let out = sh(&format!(
        "\"$1\" run '{scene}' 2>&1 | head -c 10 >/dev/null; exit ${{PIPESTATUS[0]}}"
    ));
    assert_eq!(code(&out), Some(1), "{}", stderr(&out));
    // Both pipes closed before anything is written: silence, exit 1.
    let mut child = Command::new(BIN)
        .args(["run", &scene])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    drop(child.stderr.take());
    assert_eq!(child.wait().unwrap().code(), Some(1));
}

#[test]
fn stdout_on_a_full_device_is_exit_1() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let s = scene_path("steady-tt.json");
    let out = sh(&format!("\"$1\" run '{s}' >/dev/full"));
    assert_exit(&out, 1, "cannot write stdout");
}

#[test]
fn figure_out_an_existing_file_is_exit_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("FILE");
    std::fs::write(&file, "x").unwrap();
    let out = vesicle(&["figure", "2c", "--out", file.to_str().unwrap()]);
    assert_exit(&out, 2, file.to_str().unwrap());
    let out = vesicle(&["reproduce", "--out", file.to_str().unwrap()]);
    assert_exit(&out, 2, file.to_str().unwrap());
}

// ---------------------------------------------------------------- input

#[test]
fn dev_zero_fails_fast_naming_the_cap() {
    let start = Instant::now();
    let out = vesicle(&["run", "/dev/zero"]);
    assert_exit(&out, 2, "1 MiB");
    assert!(start.elapsed() < Duration::from_secs(10));
}

#[test]
fn a_scene_over_the_cap_is_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("huge.json");
    let text = std::fs::read_to_string(scene_path("steady-tt.json")).unwrap();
    std::fs::write(&p, text + &" ".repeat(1 << 20)).unwrap();
    let out = vesicle(&["run", p.to_str().unwrap()]);
    assert_exit(&out, 2, "larger than the cap");
}

fn scene_with(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn trailing_content_after_the_scene_is_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let valid = std::fs::read_to_string(scene_path("steady-tt.json")).unwrap();
    let cases = [
        (
            "garbage.json",
            format!("{valid}garbage"),
            "content after the scene",
        ),
        (
            "two.json",
            format!("{valid}\n{valid}"),
            "content after the scene",
        ),
        ("array.json", format!("[{valid}]"), "not an array"),
        (
            "comment.json",
            format!("// a comment\n{valid}"),
            "no comments",
        ),
        ("empty.json", String::new(), "empty"),
    ];
    for (name, text, needle) in cases {
        let p = scene_with(dir.path(), name, &text);
        let out = vesicle(&["run", &p]);
        assert_exit(&out, 2, needle);
    }
    // Trailing whitespace is fine.
    let p = scene_with(dir.path(), "ws.json", &format!("{valid}\n\n  \n"));
    assert_exit(&vesicle(&["run", &p]), 0, "");
}

#[test]
fn a_utf8_bom_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let valid = std::fs::read_to_string(scene_path("steady-tt.json")).unwrap();
    let p = scene_with(dir.path(), "bom.json", &format!("\u{feff}{valid}"));
    assert_exit(&vesicle(&["run", &p]), 0, "");
}

/// Negative values reach each flag's own range check (issue: clap's "unexpected argument").
#[test]
fn negative_numeric_flags_get_the_range_message() {
    let s = scene_path("tt-oscillation-f0.1.json");
    let cases: [&[&str]; 8] = [
        &["fold", "--eta", "1", "--amplitude", "-1"],
        &["fold", "--eta", "-1", "--amplitude", "1"],
        &["steady-boundaries", "--shear", "-1"],
        &["steady", "--eta", "1", "--shear", "-1"],
        &["attractors", &s, "--eta", "-1"],
        &["rotation-number", &s, "--frequency", "-0.1"],
        &["run", &s, "--dt", "-0.001"],
        &["geometry", "--v-star", "-0.9"],
    ];
    for args in cases {
        let out = vesicle(args);
        assert_eq!(code(&out), Some(2), "{args:?}: {}", stderr(&out));
        let e = stderr(&out);
        assert!(
            e.contains("invalid") && !e.contains("unexpected argument"),
            "{args:?}: {e}"
        );
    }
}

#[test]
fn large_numbers_are_echoed_in_short_form() {
    let dir = tempfile::tempdir().unwrap();
    let out = vesicle(&[
        "run",
        &scene_path("tt-oscillation-f0.1.json"),
        "--dt",
        "1e300",
    ]);
    assert_exit(&out, 2, "= 1e300:");
    assert!(!stderr(&out).contains("0000000000"), "{}", stderr(&out));
    let text = std::fs::read_to_string(scene_path("steady-tt.json"))
        .unwrap()
        .replace("\"eta_in\": 1.0", "\"eta_in\": 1e300");
    let p = scene_with(dir.path(), "big-eta.json", &text);
    let out = vesicle(&["run", &p]);
    assert_exit(&out, 2, "`vesicle.eta_in` = 1e300");
}

#[test]
fn verify_with_a_missing_golden_folder_is_exit_2() {
    let out = vesicle(&["verify", "--golden", "/nonexistent"]);
    assert_exit(&out, 2, "/nonexistent");
}

/// Issue 13 item 5 through the command line: a golden with shifted data and a stored bound
/// of 1e300 (its content hash recomputed) makes `verify` fail, naming the file.
#[test]
fn verify_rejects_a_golden_with_a_tampered_bound() {
    use vesicle_harness::verify::golden::Golden;
    let dir = tempfile::tempdir().unwrap();
    let from = repo().join("tests/golden");
    std::fs::create_dir_all(dir.path().join("scenes")).unwrap();
    let name = "tt-f0.1.json";
    std::fs::copy(
        from.join("scenes").join(name),
        dir.path().join("scenes").join(name),
    )
    .unwrap();
    std::fs::copy(from.join(name), dir.path().join(name)).unwrap();
    let path = dir.path().join("tt-f0.1.json");
    let mut g: Golden = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for v in g.samples.theta_mut().iter_mut().chain(g.strobe.theta_mut()) {
        *v += 1e-3;
    }
    g.agreement.bound = 1e300;
    g.content_hash = g.compute_content_hash();
    std::fs::write(&path, g.to_text()).unwrap();
    let out = vesicle(&["verify", "--golden", dir.path().to_str().unwrap()]);
    assert_exit(&out, 2, "tt-f0.1.json");
    assert!(stderr(&out).contains("never trusted"), "{}", stderr(&out));
    // Without the hash recomputed: the hash mismatch is named.
    g.agreement.bound = 1e301;
    std::fs::write(&path, g.to_text()).unwrap();
    let out = vesicle(&["verify", "--golden", dir.path().to_str().unwrap()]);
    assert_exit(&out, 2, "content_hash does not match");
}

// ---------------------------------------------------------------- bounded work (item 3)

/// A command whose estimated work exceeds the default limit is refused with exit 2 before
/// it starts, naming the estimate, the limit and `--max-work`. Each of these ran for more
/// than 120 s with no output in the issue. The bound on the refusal's time: starting the
/// binary and reading the scene take milliseconds; 5 s leaves room for a loaded CI machine
/// and is still 24 times below the 120 s the unbounded commands took.
#[test]
fn unbounded_work_is_refused_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene_path("tt-oscillation-f0.1.json");
    let noisy = |name: &str, edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(scene_path("rigid-oscillation.json")).unwrap(),
        )
        .unwrap();
        v["noise"] = serde_json::json!({"peclet": 100.0, "trajectories": 1000, "seed": 1});
        edit(&mut v);
        scene_with(dir.path(), name, &v.to_string())
    };
    let tiny_dt = noisy("tiny-dt.json", &|v| v["noise"]["dt"] = 1e-300.into());
    let many = noisy("many.json", &|v| {
        v["noise"]["trajectories"] = 100_000_000.into()
    });
    let mut cases: Vec<Vec<&str>> = vec![
        vec!["steady", "--eta", "1", "--shear", "1e-300"],
        vec!["steady-boundaries", "--shear", "10000"],
        vec!["distribution", &tiny_dt, "--method", "ensemble"],
        vec!["distribution", &many, "--method", "ensemble"],
    ];
    let dop853 = [
        "--integrator",
        "dop853",
        "--rtol",
        "1e-10",
        "--atol",
        "1e-12",
    ];
    for command in ["attractors", "strobe-fixed-points", "rotation-number"] {
        cases.push(vec![command, &s, "--frequency", "1e-12"]);
        let mut strong = vec![command, &s, "--amplitude", "1e6"];
        if command != "rotation-number" {
            cases.push(strong.clone()); // with the scene's rk4 (see below for rotation-number)
        }
        strong.extend(dop853);
        cases.push(strong);
    }
    for args in cases {
        let start = Instant::now();
        let out = vesicle(&args);
        let took = start.elapsed();
        assert_exit(&out, 2, "estimated work");
        let e = stderr(&out);
        assert!(
            e.contains("integrator steps")
                && e.contains("limit of 1e8")
                && e.contains("--max-work"),
            "{args:?}: {e}"
        );
        assert!(took < Duration::from_secs(5), "{args:?} took {took:?}");
    }
    // The scene's own rk4 (dt = 5e-4) at amplitude 1e6: 1200 periods are 2.4e7 steps, within
    // the limit, so it starts, and the unstable step leaves the shape family at once: exit 1
    // with the domain message, in well under a second of work.
    let start = Instant::now();
    let out = vesicle(&["rotation-number", &s, "--amplitude", "1e6"]);
    assert_exit(&out, 1, "left the model's domain");
    assert!(start.elapsed() < Duration::from_secs(5));
}

/// `--max-work` moves the limit both ways: a small limit refuses a quick run, naming it; a
/// bad value is the usual range message.
#[test]
fn max_work_moves_the_limit() {
    let s = scene_path("steady-tt.json");
    assert_exit(&vesicle(&["run", &s]), 0, "");
    assert_exit(
        &vesicle(&["run", &s, "--max-work", "10"]),
        2,
        "over the limit of 10",
    );
    for bad in ["0", "-1", "nan", "inf"] {
        assert_exit(
            &vesicle(&["run", &s, "--max-work", bad]),
            2,
            "invalid --max-work",
        );
    }
}

// ---------------------------------------------------------------- answers with errors (item 4)

/// A scene in a temporary folder from JSON pieces.
fn deformable_scene(
    dir: &Path,
    name: &str,
    vesicle: &str,
    flow: &str,
    alpha: f64,
    integrator: &str,
) -> String {
    let text = format!(
        r#"{{"vesicle": {vesicle}, "flow": {flow}, "initial": {{"alpha": {alpha}, "theta": 0.0}},
 "time": {{"end": 10.0, "samples": 11}}, "integrator": {integrator}}}"#
    );
    scene_with(dir, name, &text)
}

/// `run` reports its error estimate and an empty `warnings` list when it is accurate.
#[test]
fn run_reports_its_error_estimate() {
    for (scene, check) in [
        ("steady-tt.json", "rerun: bdf at rtol/10"),
        ("tt-oscillation-f0.1.json", "richardson: rk4 at dt/2"),
    ] {
        let out = vesicle(&["run", &scene_path(scene), "--strict"]);
        assert_exit(&out, 0, "");
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert!(
            doc["accuracy"]["check"]
                .as_str()
                .unwrap()
                .starts_with(check),
            "{scene}: {}",
            doc["accuracy"]
        );
        let e = doc["accuracy"]["theta_error"].as_f64().unwrap();
        // These scenes' goldens agree with SciPy to ~1e-8 rad: the estimate is far below
        // the 1e-2 rad warning threshold.
        assert!(e < 1e-6, "{scene}: {e}");
        assert_eq!(doc["warnings"], serde_json::json!([]), "{scene}");
    }
}

/// The issue's exit-0 wrong answers now end in an error or a warning (and `--strict` makes
/// the warning exit 1, with the result still written).
#[test]
fn wrong_answers_end_in_a_warning_or_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let jeffery = |name: &str, integrator: &str| {
        let text = format!(
            r#"{{"vesicle": {{"reduced_volume": 0.9, "eta_in": 1.0, "shape": "jeffery"}},
 "flow": {{"mean": 0.0, "amplitude": 1e6, "frequency": 0.1}}, "initial": {{"theta": 0.0}},
 "time": {{"end": 10.0, "samples": 11}}, "integrator": {integrator}}}"#
        );
        scene_with(dir.path(), name, &text)
    };
    // dop853 at rtol 1e-10 on amplitude 1e6: theta(10) = 53.93 where the exact value is 0.
    // About 4e8 steps with its check: refused by the work bound.
    let dop = jeffery(
        "j-dop.json",
        r#"{"method": "dop853", "rtol": 1e-10, "atol": 1e-12}"#,
    );
    assert_exit(&vesicle(&["run", &dop]), 2, "estimated work");
    // rk4 at dt = 1: theta = -79062. Ten steps: it runs, and Richardson disagrees.
    let rk = jeffery("j-rk4.json", r#"{"method": "rk4", "dt": 1.0}"#);
    let out = vesicle(&["run", &rk]);
    assert_exit(&out, 0, "warning: estimated global error of theta");
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(!doc["warnings"].as_array().unwrap().is_empty());
    let out = vesicle(&["run", &rk, "--strict"]);
    assert_exit(&out, 1, "--strict");
    assert!(!out.stdout.is_empty(), "the result is still written");
    // V* = 0.99, eta_mb = 1e6, amplitude 1e6 (dop853 81.07 against tsit45 40.76): refused
    // by the work bound with either method.
    let v99 = r#"{"reduced_volume": 0.99, "eta_in": 1.0, "eta_mb": 1e6, "shape": "deformable", "shape_functions": "ellipsoid"}"#;
    let strong = r#"{"mean": 0.0, "amplitude": 1e6, "frequency": 0.1}"#;
    for (name, integrator) in [
        (
            "v99-dop.json",
            r#"{"method": "dop853", "rtol": 1e-10, "atol": 1e-12}"#,
        ),
        (
            "v99-tsit.json",
            r#"{"method": "tsit45", "rtol": 1e-10, "atol": 1e-12}"#,
        ),
    ] {
        let p = deformable_scene(dir.path(), name, v99, strong, 0.05, integrator);
        assert_exit(&vesicle(&["run", &p]), 2, "estimated work");
    }
    // V* = 0.6, rk4 at dt = 1e-3 (-1576.9 against dop853's -9.40): 1e4 steps, runs; the
    // half-step check disagrees by thousands of radians: a warning.
    let v6 = r#"{"reduced_volume": 0.6, "eta_in": 1.0, "eta_mb": 1e6, "shape": "deformable", "shape_functions": "ellipsoid"}"#;
    let p = deformable_scene(
        dir.path(),
        "v6-rk4.json",
        v6,
        strong,
        0.7,
        r#"{"method": "rk4", "dt": 0.001}"#,
    );
    let out = vesicle(&["run", &p]);
    assert_exit(&out, 0, "warning: estimated global error of theta");
}

/// The golden `hard-strong-shear` scene with rk4 at dt = 5e-4 leaves the domain ("alpha <=
/// 0") where the converged solution's lowest alpha is 0.0213: the message now says the
/// half-step run gets further, that this is likely step instability, and suggests a
/// smaller dt.
#[test]
fn rk4_domain_exit_names_step_instability() {
    let s = repo().join("tests/golden/scenes/hard-strong-shear.json");
    let out = vesicle(&["run", s.to_str().unwrap(), "--dt", "0.0005"]);
    assert_exit(&out, 1, "alpha <= 0");
    assert!(
        stderr(&out).contains("step instability"),
        "{}",
        stderr(&out)
    );
    assert!(stderr(&out).contains("smaller dt"), "{}", stderr(&out));
}

/// The issue's `fold --eta 1e6 --amplitude 6` (exit 0, `"frequency": null`, or a branch
/// point at f = 0.2518 in another build): at eta = 1e6 the shape barely moves and the map is
/// nearly the rigid one, whose angle returns exactly after a period, so the cycle has a
/// multiplier within `1e-12` of 1 and `det(DP - I)` changes sign in the integration error.
/// That is the documented `neutral` outcome, with the stretch in the document, a null
/// frequency and a note.
#[test]
fn fold_on_a_neutral_cycle_says_neutral() {
    let out = vesicle(&[
        "fold",
        "--eta",
        "1e6",
        "--amplitude",
        "6",
        "--max-work",
        "2e8",
    ]);
    assert_exit(&out, 0, "neutral");
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["outcome"], "neutral", "{doc}");
    assert!(doc["frequency"].is_null());
    assert_eq!(doc["neutral"]["event"], "neutral");
    assert!(doc["neutral"]["closest"].as_f64().unwrap() <= 1e-6);
}

/// `--help` states the work bound's default as the code has it (it said 1e9 while the bound
/// was 1e8).
#[test]
fn help_states_the_default_work_bound() {
    let out = vesicle(&["--help"]);
    assert_exit(&out, 0, "");
    let help = String::from_utf8_lossy(&out.stdout);
    let default = format!(
        "default {}",
        vesicle_ks::error::short(vesicle_ks::scene::work::DEFAULT_MAX_WORK)
    );
    assert!(help.contains(&default), "{help}");
}

/// `fold` with nothing found is a documented outcome (`no_second_cycle` or
/// `no_event_down_to_f_min`) with a note on stderr, not a silent `"frequency": null`.
#[test]
fn fold_with_nothing_found_says_so() {
    let out = vesicle(&["fold", "--eta", "20", "--amplitude", "1"]);
    assert_exit(&out, 0, "nothing found");
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(doc["frequency"].is_null());
    let outcome = doc["outcome"].as_str().unwrap();
    assert!(
        outcome == "no_second_cycle" || outcome == "no_event_down_to_f_min",
        "{outcome}"
    );
}
