//! The true-error table of `vesicle verify`: every integrator at the verify settings, and the
//! two double-precision references (the golden's SciPy DOP853 data and diffrax Dopri8),
//! graded against the extended-precision truth ([`crate::truth`]).
//!
//! Budget of a row = the method's own error implied by its settings + the truth's stated
//! error (its self-check). No reference's error is in it any more: that is the point.
//! * adaptive methods and the references: the accumulated local tolerance
//!   `steps (rtol |y|_max + atol)` (each accepted step's local error is within one tolerance,
//!   and on these contracting or neutral flows the global error is at most their sum; the
//!   dense-output share of [`super::DENSE_LOCAL_TOLERANCES`] where samples are interpolated);
//! * RK4: twice its Richardson estimate `16/15 max |y(dt) - y(dt/2)|` (the truncation error of
//!   an order-4 method, the factor 2 for the pre-asymptotic regime) plus its round-off, at most
//!   one unit of `eps |y|_max` per step: `steps eps |y|_max`.
//!
//! `error / rtol` shows tolerance proportionality: an adaptive method whose true error is many
//! times its tolerance is not controlling what it claims to.

use super::{golden::Golden, Outcome, Row};
use crate::truth::TruthFile;
use serde::Serialize;
use vesicle_ks::integrate::Method;
use vesicle_ks::scene::Trajectory;

/// A run's error against the truth.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrueError {
    /// max |alpha - truth| (deformable scenes).
    pub max_err_alpha: Option<f64>,
    /// max |theta - truth|.
    pub max_err_theta: Option<f64>,
    /// The largest of the two divided by the method's rtol (adaptive methods).
    pub error_over_rtol: Option<f64>,
    /// The row's budget.
    pub budget: f64,
    /// Pass or fail against it.
    pub outcome: Outcome,
}

impl TrueError {
    /// Grades `traj` (run by `method`) against `truth`, given the method's own error budget
    /// from its settings (`own`: accumulated tolerance, or twice the Richardson estimate).
    pub fn grade(
        truth: &TruthFile,
        traj: &Trajectory,
        method: &Method,
        own: f64,
        scale: f64,
    ) -> TrueError {
        let (ea, et) = truth.true_errors(&traj.samples, Some(&traj.strobe.samples));
        let roundoff = match method {
            Method::Rk4(_) => traj.stats.steps.max(1) as f64 * f64::EPSILON * scale,
            _ => 0.0,
        };
        Self::from_errors(
            ea,
            et,
            own + roundoff + truth.self_check,
            method.tolerances().map(|t| t.0),
        )
    }

    fn from_errors(ea: Option<f64>, et: Option<f64>, budget: f64, rtol: Option<f64>) -> TrueError {
        let worst = ea.unwrap_or(0.0).max(et.unwrap_or(0.0));
        TrueError {
            max_err_alpha: ea,
            max_err_theta: et,
            error_over_rtol: rtol.map(|r| worst / r),
            budget,
            outcome: if worst <= budget && et.is_some() {
                Outcome::Pass
            } else {
                Outcome::Fail
            },
        }
    }
}

/// One reference library graded against the truth on one scene.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReferenceRow {
    /// Scene.
    pub scene: String,
    /// `scipy DOP853 (golden data)` or `diffrax Dopri8`.
    pub solver: String,
    /// Its error and budget.
    pub error: TrueError,
    /// Its accepted steps (from the golden's provenance).
    pub steps: u64,
}

fn steps_of(stats: &serde_json::Value) -> u64 {
    stats
        .get("steps")
        .and_then(serde_json::Value::as_u64)
        .unwrap_or(0)
}

/// The two references of every scene with a truth: the golden's SciPy data graded live (the
/// arrays are in the golden file), diffrax from the grade recorded when the truth was written
/// (its arrays are not stored); budget `steps (rtol |y|_max + atol)` of each, plus the truth's
/// self-check.
pub fn reference_rows(pairs: &[(Golden, TruthFile)]) -> Vec<ReferenceRow> {
    let mut rows = Vec::new();
    for (g, t) in pairs {
        let scale = g.scale();
        let (ea, et) = t.true_errors(&g.samples, Some(&g.strobe));
        let budget = |rec: &super::golden::SolverRecord| {
            super::golden::reference_bound(steps_of(&rec.stats), rec.rtol, rec.atol, scale)
                + t.self_check
        };
        rows.push(ReferenceRow {
            scene: g.name.clone(),
            solver: format!(
                "{} {} (golden data)",
                g.reference.library, g.reference.solver
            ),
            error: TrueError::from_errors(ea, et, budget(&g.reference), Some(g.reference.rtol)),
            steps: steps_of(&g.reference.stats),
        });
        let cc = &g.cross_check;
        let graded = t
            .graded
            .iter()
            .find(|r| r.library == cc.library && r.solver == cc.solver);
        rows.push(ReferenceRow {
            scene: g.name.clone(),
            solver: format!("{} {}", cc.library, cc.solver),
            error: match graded {
                Some(r) => TrueError::from_errors(
                    r.max_err_alpha,
                    Some(r.max_err_theta),
                    budget(cc),
                    Some(cc.rtol),
                ),
                None => TrueError::from_errors(None, None, budget(cc), Some(cc.rtol)),
            },
            steps: steps_of(&cc.stats),
        });
    }
    rows
}

fn worst(e: &TrueError) -> Option<f64> {
    match (e.max_err_alpha, e.max_err_theta) {
        (None, None) => None,
        (a, t) => Some(a.unwrap_or(0.0).max(t.unwrap_or(0.0))),
    }
}

/// The true-error table as markdown: per scene, every integrator row and both references,
/// then which reference is closer to the truth.
pub fn markdown(rows: &[Row], refs: &[ReferenceRow]) -> String {
    let f = |v: Option<f64>| v.map(|v| format!("{v:.2e}")).unwrap_or_else(|| "-".into());
    let mut s = String::from(
        "| scene | solver | true err alpha | true err theta | err / rtol | budget | outcome |\n|---|---|---|---|---|---|---|\n",
    );
    let mut scenes: Vec<&str> = refs.iter().map(|r| r.scene.as_str()).collect();
    scenes.dedup();
    let mut verdicts = Vec::new();
    for scene in scenes {
        for r in rows.iter().filter(|r| r.scene == scene) {
            match &r.truth {
                Some(e) => {
                    s += &format!(
                        "| {scene} | {} | {} | {} | {} | {:.2e} | {:?} |\n",
                        r.integrator,
                        f(e.max_err_alpha),
                        f(e.max_err_theta),
                        f(e.error_over_rtol),
                        e.budget,
                        e.outcome
                    )
                }
                None => {
                    s += &format!(
                        "| {scene} | {} | - | - | - | - | {:?} (not graded) |\n",
                        r.integrator, r.outcome
                    )
                }
            }
        }
        let mine: Vec<&ReferenceRow> = refs.iter().filter(|r| r.scene == scene).collect();
        for r in &mine {
            let e = &r.error;
            s += &format!(
                "| {scene} | {} | {} | {} | {} | {:.2e} | {:?} |\n",
                r.solver,
                f(e.max_err_alpha),
                f(e.max_err_theta),
                f(e.error_over_rtol),
                e.budget,
                e.outcome
            );
        }
        if let [a, b] = mine.as_slice() {
            let (ea, eb) = (worst(&a.error), worst(&b.error));
            verdicts.push(match (ea, eb) {
                (Some(x), Some(y)) if x <= y => format!(
                    "{scene}: {} is closer to the truth ({x:.2e} against {y:.2e})",
                    a.solver
                ),
                (Some(x), Some(y)) => format!(
                    "{scene}: {} is closer to the truth ({y:.2e} against {x:.2e})",
                    b.solver
                ),
                _ => format!("{scene}: {} graded only", a.solver),
            });
        }
    }
    s += "\n";
    for v in verdicts {
        s += &format!("- {v}\n");
    }
    s
}
