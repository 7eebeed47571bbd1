//! The committed truth files: every golden scene the truth states has one, they load (fresh,
//! self-checked), and the true-error grading they feed can fail: a truth value moved by 1e-4
//! fails the rows it touches, and a truth file of another golden version is refused.

use vesicle_harness::truth::{truth_path, TruthFile};
use vesicle_harness::verify::{self, golden, verify_methods, Outcome};

#[test]
fn every_stated_golden_scene_has_a_fresh_truth_within_its_bound() {
    let dir = golden::default_dir();
    let mut with_truth = 0;
    for (scene, g, t) in verify::load_all(&dir).unwrap() {
        let stated = vesicle_harness::truth::problem_for(&scene, &g).is_ok();
        assert_eq!(
            t.is_some(),
            stated,
            "{}: truth file present = {}, stated = {stated}",
            g.name,
            t.is_some()
        );
        if let Some(t) = t {
            assert!(t.self_check <= 1e-20, "{}: {:e}", g.name, t.self_check);
            assert_eq!(t.runs.len(), 2);
            with_truth += 1;
        }
    }
    assert!(with_truth >= 19, "{with_truth}");
}

#[test]
fn a_moved_truth_value_fails_the_true_error_rows() {
    let dir = golden::default_dir();
    let pairs = verify::load_all(&dir).unwrap();
    let (scene, g, t) = pairs.iter().find(|(_, g, _)| g.name == "tt-f0.1").unwrap();
    let mut t = t.clone().expect("tt-f0.1 has a truth");
    let method = verify_methods()
        .into_iter()
        .find(|m| m.name() == "dop853")
        .unwrap();
    let row = verify::verify_row(scene, g, &method, Some(&t));
    assert_eq!(
        row.truth.as_ref().unwrap().outcome,
        Outcome::Pass,
        "{row:?}"
    );
    // theta at t = 50 moved by 1e-4: far above dop853's budget at rtol 1e-8 (~1e-6 is the
    // accumulated tolerance, so 1e-4 leaves no doubt)
    let k = t.t.iter().position(|&x| x == 50.0).unwrap();
    let i = t.components.iter().position(|c| c == "theta").unwrap();
    let v: f64 = t.values[k][i].parse().unwrap();
    t.values[k][i] = format!("{:.25e}", v + 1e-4);
    let row = verify::verify_row(scene, g, &method, Some(&t));
    assert_eq!(
        row.truth.as_ref().unwrap().outcome,
        Outcome::Fail,
        "{row:?}"
    );
}

#[test]
fn a_truth_file_of_another_golden_version_is_refused() {
    let from = golden::default_dir();
    let dir = std::env::temp_dir().join(format!("vesicle-truth-stale-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    std::fs::create_dir_all(dir.join("truth")).unwrap();
    for f in ["tt-f0.1.json", "scenes/tt-f0.1.json", "truth/tt-f0.1.json"] {
        std::fs::copy(from.join(f), dir.join(f)).unwrap();
    }
    assert!(verify::load_all(&dir).unwrap()[0].2.is_some());
    let path = truth_path(&dir, "tt-f0.1");
    let mut file: TruthFile =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    file.golden_content_hash = "0".repeat(64);
    std::fs::write(&path, file.to_text()).unwrap();
    let err = verify::load_all(&dir).unwrap_err();
    assert!(err.to_string().contains("stale"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
