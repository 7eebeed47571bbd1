//! Every integrator against every committed golden file (default build: no Python needed).
//!
//! Budgets are those of `vesicle verify` (src/verify/mod.rs): the golden data's accumulated
//! tolerance plus the integrator's own (adaptive: accumulated local tolerance; RK4: twice its
//! Richardson estimate). On hard cases a clear integrator error is accepted.

use std::path::{Path, PathBuf};
use vesicle_harness::provenance::SceneHash;
use vesicle_harness::verify::{self, golden, Outcome};

fn copy_golden(to: &Path) {
    let from = golden::default_dir();
    std::fs::create_dir_all(to.join("scenes")).unwrap();
    for sub in ["", "scenes"] {
        for e in std::fs::read_dir(from.join(sub)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "json") {
                std::fs::copy(&p, to.join(sub).join(p.file_name().unwrap())).unwrap();
            }
        }
    }
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vesicle-golden-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn every_integrator_matches_every_golden_file() {
    let rows = verify::verify(&golden::default_dir(), &verify::verify_methods()).unwrap();
    assert_eq!(
        rows.len(),
        golden::scene_files(&golden::default_dir()).unwrap().len() * verify::verify_methods().len()
    );
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| !r.outcome.ok())
        .map(|r| {
            format!(
                "{} / {}: {:?} err ({:?}, {:?}) budget {:?} {:?}",
                r.scene,
                r.integrator,
                r.outcome,
                r.max_err_alpha,
                r.max_err_theta,
                r.budget,
                r.message
            )
        })
        .collect();
    assert!(
        failed.is_empty(),
        "verify rows failed:\n{}",
        failed.join("\n")
    );
    // What must not drift silently: outcomes, and the fixed-step method's step counts (exact:
    // they follow from dt and the stop grid alone).
    let table: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "scene": r.scene,
                "integrator": r.integrator,
                "outcome": r.outcome,
                "rk4_steps": (r.integrator == "rk4").then_some(r.steps),
            })
        })
        .collect();
    insta::assert_json_snapshot!("verify_table", table);
    // Only a hard case may end in an error, and the one expected today is RK4 at dt = 5e-4
    // jumping through the sphere on hard-strong-shear.
    let errors: Vec<(&str, &str)> = rows
        .iter()
        .filter(|r| r.outcome == Outcome::ClearError)
        .map(|r| (r.scene.as_str(), r.integrator.as_str()))
        .collect();
    assert_eq!(errors, [("hard-strong-shear", "rk4")]);
}

#[test]
fn golden_files_carry_provenance_and_agree() {
    for (scene, g, _) in verify::load_all(&golden::default_dir()).unwrap() {
        assert_eq!(g.scene_hash, scene.spec().hash());
        for key in ["python", "numpy", "scipy", "jax", "diffrax"] {
            assert!(
                g.provenance["versions"][key].is_string(),
                "{}: no {key} version",
                g.name
            );
        }
        assert_eq!(
            (g.reference.library.as_str(), g.reference.solver.as_str()),
            ("scipy", "DOP853")
        );
        assert_eq!(
            (
                g.cross_check.library.as_str(),
                g.cross_check.solver.as_str()
            ),
            ("diffrax", "Dopri8")
        );
        assert!(g.reference.rtol <= 1e-12 && g.cross_check.rtol <= 1e-12);
        assert!(
            g.agreement.max_abs_alpha <= g.agreement.bound
                && g.agreement.max_abs_theta <= g.agreement.bound,
            "{}",
            g.name
        );
        assert_eq!(g.samples.t(), scene.times());
    }
}

#[test]
fn a_deleted_golden_file_fails_naming_it() {
    let dir = temp("deleted");
    copy_golden(&dir);
    std::fs::remove_file(dir.join("tt-f0.1.json")).unwrap();
    let err = verify::load_all(&dir).unwrap_err();
    assert!(err.path.ends_with("tt-f0.1.json"), "{err}");
    assert!(err.to_string().contains("regenerate"), "{err}");
}

#[test]
fn a_corrupted_golden_file_fails_naming_it() {
    let dir = temp("corrupt");
    copy_golden(&dir);
    // Truncated JSON.
    let path = dir.join("steady-tt.json");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, &text[..text.len() / 2]).unwrap();
    let err = verify::load_all(&dir).unwrap_err();
    assert!(
        err.path.ends_with("steady-tt.json") && err.message.contains("corrupt"),
        "{err}"
    );
    // A value edited by hand: the content hash no longer matches.
    let mut g: serde_json::Value = serde_json::from_str(&text).unwrap();
    g["theta"][50] = serde_json::json!(g["theta"][50].as_f64().unwrap() + 1e-4);
    std::fs::write(&path, serde_json::to_string(&g).unwrap()).unwrap();
    let err = verify::load_all(&dir).unwrap_err();
    assert!(
        err.path.ends_with("steady-tt.json") && err.message.contains("content_hash"),
        "{err}"
    );
    // The same edit with the hash recomputed (the hash is a check, not a signature): the
    // data no longer match, so the verify row fails.
    let mut g: golden::Golden = serde_json::from_value(g).unwrap();
    g.content_hash = g.compute_content_hash();
    std::fs::write(&path, g.to_text()).unwrap();
    let pairs = verify::load_all(&dir).unwrap();
    let (scene, g, _) = pairs
        .iter()
        .find(|(_, g, _)| g.name == "steady-tt")
        .unwrap();
    for m in verify::verify_methods() {
        let row = verify::verify_row(scene, g, &m, None);
        assert_eq!(
            row.outcome,
            Outcome::Fail,
            "{}: an edited golden value must fail",
            row.integrator
        );
    }
    // A scene edited without regenerating: stale.
    let mut g: serde_json::Value = serde_json::from_str(&text).unwrap();
    g["scene"]["time"]["end"] = serde_json::json!(51.0);
    std::fs::write(&path, serde_json::to_string(&g).unwrap()).unwrap();
    let err = verify::load_all(&dir).unwrap_err();
    assert!(
        err.path.ends_with("steady-tt.json") && err.message.contains("scene_hash"),
        "{err}"
    );
}

/// Issue 13: a golden whose data were shifted by 1e-3 and whose stored agreement bound was
/// set to 1e300 (content hash recomputed, so only the budget stands in the way) must fail:
/// the budget is derived from the provenance, and the stored bound is checked against it.
#[test]
fn a_tampered_bound_cannot_widen_the_budget() {
    let dir = temp("tampered-bound");
    copy_golden(&dir);
    let path = dir.join("tt-f0.1.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut g: golden::Golden = serde_json::from_str(&text).unwrap();
    let honest = g.reference_budget().unwrap();
    assert!(honest < 1e-8, "{honest}");
    for v in g.samples.alpha_mut().iter_mut().chain(g.strobe.alpha_mut()) {
        *v += 1e-3;
    }
    g.agreement.bound = 1e300;
    g.content_hash = g.compute_content_hash();
    std::fs::write(&path, g.to_text()).unwrap();
    let err = verify::verify(&dir, &verify::verify_methods()).unwrap_err();
    assert!(
        err.path.ends_with("tt-f0.1.json")
            && err.message.contains("bound")
            && err.message.contains("never trusted"),
        "{err}"
    );
    // Whatever was stored, the rows are judged on the recomputed budget and fail.
    let scene_file = dir.join("scenes").join("tt-f0.1.json");
    let spec = vesicle_ks::scene::SceneFile::read(&scene_file).unwrap();
    let scene = vesicle_ks::scene::Scene::new(spec)
        .unwrap()
        .with_times(g.samples.t().to_vec())
        .unwrap();
    for m in verify::verify_methods() {
        let row = verify::verify_row(&scene, &g, &m, None);
        assert_eq!(row.outcome, Outcome::Fail, "{}", row.integrator);
        assert!(row.budget.unwrap() < 1e-3, "{:?}", row.budget);
    }
}

/// A golden whose content hash does not match its content (any byte of data or metadata
/// edited) is an error naming the file; so is one without a hash.
#[test]
fn a_content_hash_mismatch_is_an_error() {
    let dir = temp("hash");
    copy_golden(&dir);
    let path = dir.join("rigid-f0.1.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let g: golden::Golden = serde_json::from_str(&text).unwrap();
    assert_eq!(g.content_hash, g.compute_content_hash());
    // Metadata: a library version.
    let edited = text.replacen("\"scipy\": \"", "\"scipy\": \"9", 1);
    assert_ne!(edited, text);
    std::fs::write(&path, &edited).unwrap();
    let err = verify::load_all(&dir).unwrap_err();
    assert!(
        err.path.ends_with("rigid-f0.1.json")
            && err.message.contains("content_hash does not match"),
        "{err}"
    );
    // No hash at all.
    let mut bare = g.clone();
    bare.content_hash.clear();
    std::fs::write(&path, bare.to_text()).unwrap();
    let err = verify::load_all(&dir).unwrap_err();
    assert!(err.message.contains("no content_hash"), "{err}");
    // The committed file itself is consistent.
    std::fs::write(&path, &text).unwrap();
    verify::load_all(&dir).unwrap();
}
