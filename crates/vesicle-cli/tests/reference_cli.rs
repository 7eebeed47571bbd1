//! The `vesicle` commands that need the pyo3 bridge (feature `reference`).
#![cfg(feature = "reference")]

use std::process::Command;

#[test]
fn a_missing_environment_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("vesicle-novenv-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_vesicle"))
        .args(["golden", "regenerate", "--golden", dir.to_str().unwrap()])
        .env("VESICLE_VENV", "/nonexistent/venv")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("/nonexistent/venv") && stderr.contains("setup-python.sh"),
        "{stderr}"
    );
}
