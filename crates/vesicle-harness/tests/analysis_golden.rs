//! The analyses against the analysis goldens of the independent Python reference (the
//! analysis table of `vesicle verify`; budgets in `vesicle_harness::verify::analysis`), and a
//! golden whose result was edited is refused.

use vesicle_harness::verify::{analysis, golden, Outcome};

#[test]
fn every_analysis_matches_the_independent_reference() {
    let rows = analysis::rows(&golden::default_dir()).expect("analysis goldens load");
    println!("{}", analysis::markdown(&rows));
    assert!(rows.len() >= 13 + 8 + 5, "only {} rows", rows.len());
    let failed: Vec<_> = rows.iter().filter(|r| r.outcome != Outcome::Pass).collect();
    assert!(failed.is_empty(), "failed rows: {failed:#?}");
}

#[test]
fn an_edited_analysis_golden_is_refused() {
    let dir = std::env::temp_dir().join(format!("vesicle-analysis-golden-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("analysis")).unwrap();
    let text =
        std::fs::read_to_string(golden::default_dir().join("analysis/analysis.json")).unwrap();
    let edited = text.replacen("0.015934599256505234", "0.016934599256505234", 1);
    assert_ne!(
        edited, text,
        "the (0.1, 1) pitchfork frequency is in the golden"
    );
    std::fs::write(dir.join("analysis/analysis.json"), edited).unwrap();
    let err = analysis::rows(&dir).unwrap_err();
    assert!(err.message.contains("result_sha256"), "{}", err.message);
    let _ = std::fs::remove_dir_all(&dir);
}
