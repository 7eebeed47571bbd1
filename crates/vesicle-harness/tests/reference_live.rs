//! Live cross-check through the pyo3 bridge (feature `reference` and the Python environment
//! of `ci/setup-python.sh`): the references still reproduce the committed golden data byte
//! for byte, and the embedded interpreter is the venv's own.
#![cfg(feature = "reference")]

use vesicle_harness::reference;
use vesicle_harness::verify::golden;

#[test]
fn embedded_python_is_the_venv_interpreter() {
    let (embedded, venv) =
        reference::interpreter_versions().expect("run `bash ci/setup-python.sh` first");
    assert!(!venv.is_empty(), "pyvenv.cfg has no version line");
    assert!(
        embedded.starts_with(&venv),
        "embedded Python {embedded} is not the venv's {venv} (libpython rpath?)"
    );
}

#[test]
fn regeneration_reproduces_committed_golden_files_byte_for_byte() {
    let dir = std::env::temp_dir().join(format!("vesicle-regen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let committed = golden::default_dir();
    let scenes = golden::scene_files(&committed).unwrap();
    let written = reference::regenerate::regenerate(&dir, &scenes).unwrap();
    assert_eq!(written.len(), scenes.len());
    for (scene, path) in scenes.iter().zip(&written) {
        let fresh = std::fs::read(path).unwrap();
        let old = std::fs::read(golden::golden_path(&committed, scene)).unwrap();
        assert!(
            fresh == old,
            "{} no longer reproduces {}",
            path.display(),
            golden::golden_path(&committed, scene).display()
        );
    }
}

#[test]
fn a_python_exception_names_script_and_scene() {
    let mut spec =
        vesicle_ks::scene::SceneFile::read(&golden::default_dir().join("scenes/tt-f0.1.json"))
            .unwrap();
    spec.vesicle.reduced_volume = 0.5; // outside the range [0.6, 0.99] of the Python geometry
    let err = reference::solve(
        &spec,
        "edited-scene",
        "scipy",
        "DOP853",
        1e-8,
        1e-10,
        &[0.0, 1.0],
    )
    .unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("solve.py") && msg.contains("edited-scene") && msg.contains("reduced_volume"),
        "{msg}"
    );
}
