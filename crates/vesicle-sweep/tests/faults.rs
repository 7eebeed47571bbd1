//! The sweep engine under hostile input (issue 29), on the crate itself, so the CLI and the
//! Python package (both thin callers of [`SweepSpec::resolve`], [`plan`] and [`run_shard`])
//! get the same refusals.

use std::path::Path;
use vesicle_sweep::run::MANIFEST;
use vesicle_sweep::shard::{digest_path, shard_path, verify_shard};
use vesicle_sweep::{plan, run_local, run_shard, Sweep, SweepSpec};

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

/// Names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

/// Two different sweeps planned at once into one new folder (here 4 threads each, released
/// together, 40 times): exactly one spec gets the folder, every plan of the other is refused,
/// and the folder holds that one manifest and nothing else (the check was a read, then a
/// write: both could see no manifest and both write theirs).
#[test]
fn of_two_sweeps_started_at_once_into_one_folder_one_is_refused() {
    let a = resolve(&spec_text(
        r#""name": "a","#,
        AXES,
        r#"{"kind": "summary"}"#,
    ))
    .unwrap();
    let b = resolve(&spec_text(
        r#""name": "b","#,
        AXES,
        r#"{"kind": "summary"}"#,
    ))
    .unwrap();
    let root = tempfile::tempdir().unwrap();
    for round in 0..40 {
        let dir = root.path().join(format!("out{round}"));
        let barrier = std::sync::Barrier::new(8);
        let results: Vec<(bool, Result<Vec<usize>, String>)> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..8)
                .map(|t| {
                    let (sweep, dir, barrier) = (if t % 2 == 0 { &a } else { &b }, &dir, &barrier);
                    s.spawn(move || {
                        barrier.wait();
                        (t % 2 == 0, plan(sweep, dir).map_err(|e| e.to_string()))
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let a_ok = results
            .iter()
            .filter(|(is_a, r)| *is_a && r.is_ok())
            .count();
        let b_ok = results
            .iter()
            .filter(|(is_a, r)| !*is_a && r.is_ok())
            .count();
        assert!(
            (a_ok, b_ok) == (4, 0) || (a_ok, b_ok) == (0, 4),
            "round {round}: {results:?}"
        );
        for (_, r) in &results {
            if let Err(e) = r {
                assert!(e.contains("holds another sweep"), "{e}");
            }
        }
        assert_eq!(names(&dir), [MANIFEST], "round {round}");
        let winner = if a_ok == 4 { &a } else { &b };
        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(MANIFEST)).unwrap()).unwrap();
        assert_eq!(manifest["spec_hash"], winner.hash().as_str());
    }
}

/// A shard is written only into the dataset of its own sweep (a Dask task handed another
/// sweep's folder, or a folder never planned, writes nothing).
#[test]
fn a_shard_is_written_only_into_a_folder_planned_for_its_sweep() {
    let a = resolve(&spec_text(
        r#""name": "a","#,
        AXES,
        r#"{"kind": "summary"}"#,
    ))
    .unwrap();
    let b = resolve(&spec_text(
        r#""name": "b","#,
        AXES,
        r#"{"kind": "summary"}"#,
    ))
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let e = run_shard(&a, dir.path(), 0, &|| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains(MANIFEST), "{e}");
    assert!(names(dir.path()).is_empty());
    plan(&a, dir.path()).unwrap();
    let e = run_shard(&b, dir.path(), 0, &|| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds another sweep"), "{e}");
    assert!(!shard_path(dir.path(), 0).exists());
    assert!(run_shard(&a, dir.path(), 0, &|| {}).unwrap());
}

/// `--out` must be new, empty or a dataset of this sweep: a folder with the user's own files
/// is refused before anything is written there (a dataset reader would have read them as
/// data), and so are a regular file, a device and a dangling link, each named for what it is
/// (it was a misleading "File exists").
#[test]
fn an_unrelated_folder_a_file_a_device_or_a_dangling_link_is_refused_as_out() {
    let a = resolve(&spec_text(
        r#""name": "a","#,
        AXES,
        r#"{"kind": "summary"}"#,
    ))
    .unwrap();
    let root = tempfile::tempdir().unwrap();
    let mine = root.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("notes.csv"), "x\n1\n").unwrap();
    let e = plan(&a, &mine).unwrap_err().to_string();
    assert!(e.contains("not empty") && e.contains("notes.csv"), "{e}");
    assert_eq!(names(&mine), ["notes.csv"]);
    // Hidden files are no data (readers skip them): such a folder counts as empty.
    let hidden = root.path().join("hidden");
    std::fs::create_dir(&hidden).unwrap();
    std::fs::write(hidden.join(".keep"), "").unwrap();
    plan(&a, &hidden).unwrap();
    let file = root.path().join("file");
    std::fs::write(&file, "x").unwrap();
    let e = plan(&a, &file).unwrap_err().to_string();
    assert!(e.contains("a regular file, not a folder"), "{e}");
    let e = plan(&a, Path::new("/dev/null")).unwrap_err().to_string();
    assert!(e.contains("a device"), "{e}");
    let dangling = root.path().join("dangling");
    std::os::unix::fs::symlink(root.path().join("nowhere"), &dangling).unwrap();
    let e = plan(&a, &dangling).unwrap_err().to_string();
    assert!(e.contains("dangling symbolic link"), "{e}");
    assert!(!root.path().join("nowhere").exists());
    let to_file = root.path().join("to-file");
    std::os::unix::fs::symlink(&file, &to_file).unwrap();
    let e = plan(&a, &to_file).unwrap_err().to_string();
    assert!(e.contains("a symbolic link to a regular file"), "{e}");
    // A link to a folder is that folder.
    let to_dir = root.path().join("to-dir");
    std::os::unix::fs::symlink(&hidden, &to_dir).unwrap();
    plan(&a, &to_dir).unwrap();
}

const TEN: &str =
    r#"[{"field": "flow.amplitude", "range": {"start": 0.5, "stop": 2.0, "num": 10}}]"#;

/// Every shard file of `sweep` in `dir`, with its digest file.
fn shard_bytes(sweep: &Sweep, dir: &Path) -> Vec<(Vec<u8>, Vec<u8>)> {
    (0..sweep.shards())
        .map(|k| {
            (
                std::fs::read(shard_path(dir, k)).unwrap(),
                std::fs::read(digest_path(dir, k)).unwrap(),
            )
        })
        .collect()
}

/// A restart keeps only shards that verify: a shard copied over another (with or without its
/// digest: `cp shard-000000.parquet shard-000004.parquet` passed as "computed 0 shards"), one
/// of another spec (eta_in = 2 in an eta_in = 1 dataset), a one-bit flip anywhere in a file
/// (one made the page unreadable to pyarrow and was kept, one changed a document and was
/// kept), and a shard whose digest is missing are each recomputed, and the dataset ends with
/// the bytes of an uninterrupted run.
#[test]
fn a_restart_recomputes_every_shard_that_does_not_verify() {
    let s = resolve(&spec_text(
        r#""name": "one","#,
        TEN,
        r#"{"kind": "summary"}"#,
    ))
    .unwrap();
    assert_eq!(s.shards(), 5);
    let other = resolve(
        &spec_text(r#""name": "one","#, TEN, r#"{"kind": "summary"}"#)
            .replace(r#""eta_in": 1.0"#, r#""eta_in": 2.0"#),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_eq!(run_local(&s, d, &|| {}).unwrap().computed, 5);
    let reference = shard_bytes(&s, d);
    let foreign = tempfile::tempdir().unwrap();
    run_local(&other, foreign.path(), &|| {}).unwrap();
    let cp = |from: &Path, to: &Path| {
        std::fs::copy(from, to).unwrap();
    };
    let len = reference[2].0.len();
    let flips = [0, 7, len / 3, len / 2, len - 40, len - 1];
    for case in 0..4 + flips.len() {
        let what = match case {
            0 => {
                cp(&shard_path(d, 0), &shard_path(d, 4));
                "shard 0 copied over shard 4".to_string()
            }
            1 => {
                cp(&shard_path(d, 0), &shard_path(d, 4));
                cp(&digest_path(d, 0), &digest_path(d, 4));
                "shard 0 and its digest copied over shard 4".to_string()
            }
            2 => {
                cp(&shard_path(foreign.path(), 1), &shard_path(d, 1));
                cp(&digest_path(foreign.path(), 1), &digest_path(d, 1));
                "shard 1 of another spec, with its digest".to_string()
            }
            3 => {
                std::fs::remove_file(digest_path(d, 3)).unwrap();
                "the digest of shard 3 removed".to_string()
            }
            _ => {
                let at = flips[case - 4];
                let mut b = std::fs::read(shard_path(d, 2)).unwrap();
                b[at] ^= 0x10;
                std::fs::write(shard_path(d, 2), b).unwrap();
                format!("one bit flipped at byte {at} of shard 2")
            }
        };
        let pending = plan(&s, d).unwrap();
        assert_eq!(pending.len(), 1, "{what}: pending {pending:?}");
        let k = pending[0];
        assert!(verify_shard(d, k, &s.hash(), s.shard_points(k)).is_err());
        let again = run_local(&s, d, &|| {}).unwrap();
        assert_eq!(again.computed, 1, "{what}");
        assert_eq!(shard_bytes(&s, d), reference, "{what}");
    }
}

/// Invalid analysis options, and options that no point of the sweep can take, are refused
/// when the spec is resolved (before any work), naming the field and its range: each ran to
/// exit 0 with every row `failed` and the folder locked to the bad spec.
#[test]
fn invalid_analysis_options_are_refused_before_any_work() {
    let cases: [(&str, &str, &[&str]); 12] = [
        (
            r#"{"kind": "attractor", "periods": 0}"#,
            BASE,
            &["periods = 0", "1 <= periods <= 10000000"],
        ),
        (
            r#"{"kind": "fold", "precision": 0}"#,
            BASE,
            &["precision = 0", "1e-10 <= precision <= 0.1"],
        ),
        (
            r#"{"kind": "rotation_number", "periods": 0}"#,
            BASE,
            &["periods = 0", "1 <= periods"],
        ),
        (
            r#"{"kind": "rotation_number", "transient_periods": 20000000}"#,
            BASE,
            &["transient_periods", "<= 10000000"],
        ),
        (
            r#"{"kind": "attractors", "initial_thetas": 0}"#,
            BASE,
            &["initial_thetas = 0", "1 <= initial_thetas <= 100000"],
        ),
        (
            r#"{"kind": "attractors", "initial_alpha": 5}"#,
            BASE,
            &["initial_alpha = 5", "alpha_max"],
        ),
        (
            r#"{"kind": "attractors", "initial_alpha": 0.4}"#,
            BASE,
            &["point 0", "initial_alpha = 0.4", "alpha_max = 0.3"],
        ),
        (
            r#"{"kind": "distribution"}"#,
            BASE,
            &["point 0", "noise", "missing"],
        ),
        (
            r#"{"kind": "distribution", "phase": 0.3}"#,
            BASE,
            &["phase = 0.3", "0 or 0.5"],
        ),
        (
            r#"{"kind": "distribution", "bins": 1}"#,
            BASE,
            &["bins = 1", "2 <= bins <= 100000"],
        ),
        (
            r#"{"kind": "steady"}"#,
            &BASE.replace(r#""mean": 1.0"#, r#""mean": 0.0"#),
            &["point 0", "flow.mean", "allowed"],
        ),
        (
            r#"{"kind": "attractor"}"#,
            &BASE.replace(r#""frequency": 0.1"#, r#""frequency": 0.0"#),
            &["point 0", "periodic shear"],
        ),
    ];
    for (analysis, base, words) in cases {
        let text = spec_text("", AXES, analysis).replace(BASE, base);
        let e = resolve(&text).unwrap_err();
        assert!(e.contains("analysis"), "{analysis}: {e}");
        for w in words {
            assert!(e.contains(w), "{analysis}: no {w:?} in {e}");
        }
    }
    // In range: accepted.
    for analysis in [
        r#"{"kind": "attractor", "periods": 1}"#,
        r#"{"kind": "attractors", "initial_thetas": 4, "initial_alpha": 0.3, "periods": 10}"#,
        r#"{"kind": "fold", "precision": 0.1}"#,
        r#"{"kind": "rotation_number", "transient_periods": 0, "periods": 1}"#,
        r#"{"kind": "steady"}"#,
    ] {
        resolve(&spec_text("", AXES, analysis)).unwrap_or_else(|e| panic!("{analysis}: {e}"));
    }
}

/// An unknown key inside `analysis` is refused (it was accepted and ignored), naming it and
/// the analysis's options; so is a JSON array where an object is expected (serde's derives
/// read a sequence by position: a range `[0.5, 2, 3]` was start, stop, num).
#[test]
fn unknown_analysis_keys_and_arrays_for_objects_are_refused() {
    for (analysis, words) in [
        (
            r#"{"kind": "attractor", "period": 5}"#,
            &["`analysis.period`", "`periods`"][..],
        ),
        (
            r#"{"kind": "summary", "periods": 5}"#,
            &["`analysis.periods`", "allowed none"],
        ),
        (r#"{"kind": "steady", "x": 1}"#, &["`analysis.x`"]),
        (
            r#"{"kind": "distribution", "bin": 5}"#,
            &["`analysis.bin`", "`bins`"],
        ),
        (r#"["attractor", 5]"#, &["field `analysis`", "not an array"]),
    ] {
        let e = resolve(&spec_text("", AXES, analysis)).unwrap_err();
        for w in words {
            assert!(e.contains(w), "{analysis}: no {w:?} in {e}");
        }
    }
    for (axes, words) in [
        (
            r#"[["flow.amplitude", [0.5, 1.0], null]]"#,
            &["field `axes[0]`", "not an array"][..],
        ),
        (
            r#"[{"field": "flow.amplitude", "range": [0.5, 2.0, 3]}]"#,
            &["field `axes[0].range`", "not an array"],
        ),
    ] {
        let e = resolve(&spec_text("", axes, r#"{"kind": "summary"}"#)).unwrap_err();
        for w in words {
            assert!(e.contains(w), "{axes}: no {w:?} in {e}");
        }
    }
    let e = resolve(r#"[{"field": "flow.amplitude"}]"#).unwrap_err();
    assert!(e.contains("not an array"), "{e}");
}
