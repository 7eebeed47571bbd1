//! The conformance pack of `CONFORMANCE.md` (issue 28 item 9).
//!
//! What is asserted is what the pack's derivations justify, no more: every row ran and says
//! how it ended; the closed forms agree with the mpmath values of the file (and contradict
//! exactly the published values found wrong); errors shrink with the tolerance; and our
//! high-order pairs meet their budgets on the closed-form problems at rtol 1e-12. Rows that
//! fail their budget elsewhere are reported by the table, not asserted away.

use std::collections::BTreeMap;
use vesicle_harness::conformance::{
    render_table, run_pack, ConformanceReport, Row, Verdict, NONSTIFF_METHODS, STIFF_METHODS,
};

fn error_of(rows: &[&Row], problem: &str, method: &str, rtol: f64) -> f64 {
    rows.iter()
        .find(|r| r.problem == problem && r.method == method && r.rtol == Some(rtol))
        .and_then(|r| r.max_abs_error)
        .unwrap_or_else(|| panic!("{problem} {method} {rtol:e}: no error"))
}

fn check_rows(report: &ConformanceReport) {
    // 20 DETEST problems x (rk4 + 4 pairs x 3 rtols) + 4 stiff x 3 x 2 + dop853 on 2 x 2.
    assert_eq!(report.rows.len(), 20 * 13 + 4 * 6 + 2 * 2);
    for r in &report.rows {
        let what = format!("{} {} {:?}", r.problem, r.method, r.rtol);
        assert!(r.rhs_evals > 0, "{what}: no work recorded");
        match r.verdict {
            Verdict::Error => assert!(r.status != "ok" && !r.status.is_empty(), "{what}"),
            _ => {
                assert_eq!(r.status, "ok", "{what}");
                let e = r.max_abs_error.expect("a finished run has an error");
                assert!(e.is_finite(), "{what}: error {e}");
                assert!(r.budget.is_some_and(f64::is_finite), "{what}: budget");
            }
        }
    }
    // Every implicit method finishes every stiff problem.
    for r in report
        .rows
        .iter()
        .filter(|r| STIFF_METHODS.contains(&r.method.as_str()))
    {
        assert_ne!(
            r.verdict,
            Verdict::Error,
            "{} {}: {}",
            r.problem,
            r.method,
            r.status
        );
    }
}

fn check_decrease(report: &ConformanceReport) {
    let rows: Vec<&Row> = report.rows.iter().collect();
    let problems: Vec<&str> = {
        let mut p: Vec<&str> = rows.iter().map(|r| r.problem.as_str()).collect();
        p.dedup();
        p
    };
    let mut stiff = 0;
    for p in &problems {
        let is_stiff = rows.iter().any(|r| r.problem == *p && r.method == "bdf");
        let (methods, loose, tight): (&[&str], f64, f64) = if is_stiff {
            stiff += 1;
            (&STIFF_METHODS, 1e-6, 1e-8)
        } else {
            (&NONSTIFF_METHODS, 1e-6, 1e-12)
        };
        for m in methods {
            let (a, b) = (error_of(&rows, p, m, loose), error_of(&rows, p, m, tight));
            assert!(
                b < a,
                "{p} {m}: error {b:e} at rtol {tight:e} not below {a:e} at {loose:e}"
            );
        }
    }
    assert_eq!(stiff, 4);
}

fn check_closed_forms(report: &ConformanceReport) {
    for r in &report.rows {
        if r.source == "exact"
            && r.rtol == Some(1e-12)
            && ["dop853", "verner9"].contains(&r.method.as_str())
        {
            assert_eq!(
                r.verdict,
                Verdict::Pass,
                "{} {}: error {:?} above budget {:?}",
                r.problem,
                r.method,
                r.max_abs_error,
                r.budget
            );
        }
    }
}

fn check_references(report: &ConformanceReport) {
    let mut verdicts: BTreeMap<String, Vec<bool>> = BTreeMap::new();
    for c in &report.reference_checks {
        verdicts.entry(c.what.clone()).or_default().push(c.agrees);
    }
    // A5 is checked twice: the file's mpmath value (agrees), the published one (does not).
    assert_eq!(verdicts["A5 y"], vec![true, false]);
    let contradicted: Vec<&str> = report
        .reference_checks
        .iter()
        .filter(|c| !c.agrees)
        .map(|c| c.what.as_str())
        .collect();
    assert_eq!(
        contradicted,
        ["A1 y", "A5 y", "B3 y1", "B4 y1", "B4 y2", "B4 y3"],
        "the closed forms contradict exactly the published values found wrong"
    );
}

#[test]
fn conformance_pack() {
    let report = run_pack();
    println!("{}", render_table(&report));
    let json = serde_json::to_string(&report).expect("the report serializes");
    assert!(json.contains("\"rows\""));
    check_rows(&report);
    check_decrease(&report);
    check_closed_forms(&report);
    check_references(&report);
}
