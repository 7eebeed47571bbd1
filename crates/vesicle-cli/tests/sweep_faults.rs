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

// ---- 2. one sweep per dataset folder; --out named for what it is ----

/// `--out` at a regular file, `/dev/null`, a dangling link or a folder of the user's own files
/// is refused with what it is (not "File exists"), and nothing is written there.
#[test]
fn sweep_refuses_an_out_that_is_not_a_new_empty_or_own_folder() {
    let root = tempfile::tempdir().unwrap();
    let spec = write(root.path(), "spec.json", &spec_text("", "[1.0, 8.0]", 2));
    let file = write(root.path(), "file", "mine");
    let dangling = root.path().join("dangling");
    std::os::unix::fs::symlink(root.path().join("nowhere"), &dangling).unwrap();
    let mine = root.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    write(&mine, "data.csv", "mine");
    for (out, what) in [
        (file.as_path(), "a regular file, not a folder"),
        (Path::new("/dev/null"), "a device"),
        (dangling.as_path(), "dangling symbolic link"),
        (mine.as_path(), "not empty"),
    ] {
        let run = sweep(&spec, out, &[]);
        let e = stderr(&run);
        assert!(!run.status.success(), "{}: accepted", out.display());
        assert!(e.contains(what) && !e.contains("File exists"), "{e}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    assert!(!root.path().join("nowhere").exists());
    assert_eq!(tree(&mine), [mine.join("data.csv")]);
}

/// A second sweep of another spec into a dataset folder is refused before it writes anything,
/// and the same spec again resumes (computes nothing).
#[test]
fn a_second_spec_into_a_dataset_folder_writes_nothing() {
    let root = tempfile::tempdir().unwrap();
    let one = write(root.path(), "one.json", &spec_text("", "[1.0, 8.0]", 2));
    let two = write(root.path(), "two.json", &spec_text("", "[2.0, 8.0]", 2));
    let data = root.path().join("data");
    assert_ok(&sweep(&one, &data, &[]));
    let before: Vec<(PathBuf, Vec<u8>)> = tree(&data)
        .into_iter()
        .map(|p| (p.clone(), std::fs::read(&p).unwrap()))
        .collect();
    let run = sweep(&two, &data, &[]);
    assert!(!run.status.success());
    assert!(
        stderr(&run).contains("holds another sweep"),
        "{}",
        stderr(&run)
    );
    let after: Vec<(PathBuf, Vec<u8>)> = tree(&data)
        .into_iter()
        .map(|p| (p.clone(), std::fs::read(&p).unwrap()))
        .collect();
    assert_eq!(before, after);
    let again = sweep(&one, &data, &[]);
    assert_ok(&again);
    assert!(
        stderr(&again).contains("computed 0 shards"),
        "{}",
        stderr(&again)
    );
}

// ---- 3. shards verified before they are drawn ----

/// `sweep plot` draws only a complete, verified dataset: a shard of another spec (eta_in = 2
/// copied into an eta_in = 1 dataset was drawn, exit 0), a shard copied over another, and a
/// flipped bit are each refused with the shard named, and no figure is written.
#[test]
fn sweep_plot_refuses_a_shard_that_does_not_verify() {
    let root = tempfile::tempdir().unwrap();
    let one = write(
        root.path(),
        "one.json",
        &spec_text("", "[1.0, 4.0, 8.0]", 2),
    );
    let two = write(
        root.path(),
        "two.json",
        &spec_text("", "[1.0, 4.0, 8.0]", 2).replace(r#""eta_in": 1.0"#, r#""eta_in": 2.0"#),
    );
    let (a, b) = (root.path().join("a"), root.path().join("b"));
    assert_ok(&sweep(&one, &a, &[]));
    assert_ok(&sweep(&two, &b, &[]));
    let shard = |dir: &Path, k: usize| dir.join(format!("shard-{k:06}.parquet"));
    let digest = |dir: &Path, k: usize| dir.join(format!("_digests/shard-{k:06}.parquet.sha256"));
    let good: Vec<Vec<u8>> = (0..3)
        .map(|k| std::fs::read(shard(&a, k)).unwrap())
        .collect();
    let restore = || {
        for (k, bytes) in good.iter().enumerate() {
            std::fs::write(shard(&a, k), bytes).unwrap();
        }
    };
    let plot = || vesicle(&["sweep", "plot", a.to_str().unwrap()]);
    // the foreign shard with its digest
    std::fs::copy(shard(&b, 1), shard(&a, 1)).unwrap();
    let saved = std::fs::read(digest(&a, 1)).unwrap();
    std::fs::copy(digest(&b, 1), digest(&a, 1)).unwrap();
    assert_refused(&plot(), &["shard-000001.parquet", "another sweep"]);
    std::fs::write(digest(&a, 1), saved).unwrap();
    restore();
    // shard 0 copied over shard 2
    std::fs::copy(shard(&a, 0), shard(&a, 2)).unwrap();
    assert_refused(&plot(), &["shard-000002.parquet", "1 of 3 shards"]);
    restore();
    // one bit
    let mut bytes = good[0].clone();
    let at = bytes.len() / 2;
    bytes[at] ^= 1;
    std::fs::write(shard(&a, 0), bytes).unwrap();
    assert_refused(&plot(), &["shard-000000.parquet", "digest"]);
    assert!(!a.join("_plot").exists(), "a figure was drawn");
    restore();
    assert_ok(&plot());
    assert!(a.join("_plot").exists());
}

// ---- 4. thread counts in range ----

/// `--threads` outside 1..=1024 is refused (exit 2) with a message naming `--threads` and the
/// range, a negative value too (it said "invalid digit found in string"), before `--out` is
/// created; a count above the points is capped at them and said so (100000 hung).
#[test]
fn threads_out_of_range_are_refused_and_more_than_the_points_capped() {
    let root = tempfile::tempdir().unwrap();
    let spec = write(root.path(), "spec.json", &spec_text("", "[1.0, 8.0]", 2));
    let out = root.path().join("out");
    for bad in [
        "-1",
        "0",
        "1025",
        "100000",
        "-100000",
        "abc",
        "1.5",
        "",
        "99999999999999999999999",
    ] {
        let run = sweep(&spec, &out, &["--threads", bad]);
        assert_refused(&run, &["--threads", "1 to 1024"]);
        assert!(!stderr(&run).contains("invalid digit"), "{}", stderr(&run));
        assert!(!out.exists(), "--threads {bad}: --out created");
    }
    let start = std::time::Instant::now();
    let run = sweep(&spec, &out, &["--threads", "1024"]);
    assert_ok(&run);
    assert!(stderr(&run).contains("capped at 4"), "{}", stderr(&run));
    assert!(start.elapsed().as_secs() < 30, "{:?}", start.elapsed());
    assert!(stderr(&run).contains("on 4 threads"), "{}", stderr(&run));
}

// ---- 5. the whole spec checked before any work ----

/// An invalid analysis option, an unknown key in `analysis` and an axis written as an array
/// are refused (exit 2) before `--out` is created, naming the field.
#[test]
fn sweep_refuses_invalid_analysis_options_and_arrays_before_any_work() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let good = spec_text("", "[1.0, 8.0]", 2);
    for (text, words) in [
        (
            good.replace(
                r#"{"kind": "steady"}"#,
                r#"{"kind": "fold", "precision": 0}"#,
            ),
            &["precision = 0", "1e-10 <= precision <= 0.1"][..],
        ),
        (
            good.replace(
                r#"{"kind": "steady"}"#,
                r#"{"kind": "steady", "periods": 4}"#,
            ),
            &["`analysis.periods`"],
        ),
        (
            good.replace(r#""values": [0.5, 1.0]"#, r#""values": [0.0, 1.0]"#),
            &["point 0", "flow.mean"],
        ),
        (
            good.replace(
                r#"{"field": "flow.mean", "values": [0.5, 1.0]}"#,
                r#"["flow.mean", [0.5, 1.0], null]"#,
            ),
            &["`axes[1]`", "not an array"],
        ),
    ] {
        let spec = write(root.path(), "spec.json", &text);
        let run = sweep(&spec, &out, &[]);
        assert_refused(&run, words);
        assert!(!out.exists(), "--out created for {text}");
    }
}
