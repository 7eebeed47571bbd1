//! `vesicle verify`: every golden scene with every integrator, compared with the golden data.
//!
//! Budget of a row = the golden data's own error budget + the integrator's error implied by
//! its settings. The golden part is the accumulated tolerance of the two reference solves,
//! recomputed from the file's provenance (their recorded step counts at the reference
//! tolerances, [`golden::Golden::reference_budget`]), never read from the file: the stored
//! `agreement.bound` (which their measured agreement had to meet) is only checked against
//! it when the file is loaded, and the file's content hash must match. The measured agreement
//! itself is no bound on the stored solver's error (both references can err the same way; on
//! the rigid scene SciPy's DOP853 is 7.9e-11 off the exact return while the two agree to
//! 5.3e-11). The integrator part is:
//! * adaptive methods: the accumulated local tolerance `steps (rtol |y|_max + atol)`
//!   ([`vesicle_ks::integrate::Stats::accumulated_tolerance`]);
//! * RK4: twice its Richardson estimate `16/15 max |y(dt) - y(dt/2)|` (order 4), the factor 2
//!   covering the pre-asymptotic regime, plus 1e-12 of round-off.
//!
//! A row passes when both max errors are within the budget. On a hard case (`hard-*`) a
//! clear integrator error (domain exit, step-size underflow, step bound) is an accepted
//! outcome; on any other scene it is a failure.

pub mod analysis;
pub mod golden;
pub mod order;
pub mod truth;

use crate::truth::TruthFile;
use golden::{Golden, GoldenError};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;
use vesicle_ks::error::IntegrateError;
use vesicle_ks::integrate::rk4::Rk4;
use vesicle_ks::integrate::{Ladder, Method};
use vesicle_ks::scene::{OutputMode, Scene, SceneFile, Trajectory};

/// The integrators and settings `vesicle verify` checks: the registry at
/// [`Ladder::VERIFY`] (the paper's RK4 and every adaptive method at rtol 1e-8, atol 1e-10).
pub fn verify_methods() -> Vec<Method> {
    Ladder::VERIFY.methods()
}

/// Outcome of one row.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Within budget.
    Pass,
    /// Outside budget.
    Fail,
    /// A clear integrator error on a hard case: accepted.
    ClearError,
    /// An integrator error on an ordinary scene: a failure.
    Error,
}

impl Outcome {
    /// Whether the row counts as passed.
    pub fn ok(&self) -> bool {
        matches!(self, Outcome::Pass | Outcome::ClearError)
    }
}

/// One row of the verify table.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Scene name.
    pub scene: String,
    /// Integrator name.
    pub integrator: String,
    /// Hard case?
    pub hard_case: bool,
    /// max |alpha - golden| over output and stroboscopic times.
    pub max_err_alpha: Option<f64>,
    /// max |theta - golden|.
    pub max_err_theta: Option<f64>,
    /// The row's error budget.
    pub budget: Option<f64>,
    /// Outcome.
    pub outcome: Outcome,
    /// The integrator's error message, if it failed.
    pub message: Option<String>,
    /// Accepted steps.
    pub steps: u64,
    /// RHS evaluations.
    pub rhs_evals: u64,
    /// Wall seconds of the run.
    pub wall_seconds: f64,
    /// The run's error against the extended-precision truth (scenes with a truth file).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth: Option<truth::TrueError>,
}

fn max_dev(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn errors(traj: &Trajectory, g: &Golden) -> (f64, f64) {
    (
        max_dev(traj.samples.alpha(), g.samples.alpha())
            .max(max_dev(traj.strobe.samples.alpha(), g.strobe.alpha())),
        max_dev(traj.samples.theta(), g.samples.theta())
            .max(max_dev(traj.strobe.samples.theta(), g.strobe.theta())),
    )
}

/// Runs one golden scene with one integrator; with the scene's truth, grades the same run
/// against it too ([`truth::TrueError`]).
pub fn verify_row(
    scene: &Scene,
    golden: &Golden,
    method: &Method,
    truth: Option<&TruthFile>,
) -> Row {
    let mut row = Row {
        scene: golden.name.clone(),
        integrator: method.name().to_string(),
        hard_case: golden.hard_case,
        max_err_alpha: None,
        max_err_theta: None,
        budget: None,
        outcome: Outcome::Error,
        message: None,
        steps: 0,
        rhs_evals: 0,
        wall_seconds: 0.0,
        truth: None,
    };
    let traj = match scene.run_with(method) {
        Ok(t) => t,
        Err(e) => {
            row.outcome = if golden.hard_case {
                Outcome::ClearError
            } else {
                Outcome::Error
            };
            row.message = Some(e.to_string());
            return row;
        }
    };
    let (ea, et) = errors(&traj, golden);
    let reference_uncertainty = match golden.reference_budget() {
        Ok(b) => b,
        Err(e) => {
            row.outcome = Outcome::Error;
            row.message = Some(format!("no budget for the golden data: {e}"));
            return row;
        }
    };
    // the agreement budget's scale: the golden trajectory's largest |alpha|, |theta|
    let scale = golden
        .samples
        .theta()
        .iter()
        .chain(golden.samples.alpha())
        .fold(1.0f64, |m, v| m.max(v.abs()));
    let own = own_budget(scene, &traj, method, scale);
    row.steps = traj.stats.steps;
    row.rhs_evals = traj.stats.rhs_evals;
    row.wall_seconds = traj.stats.wall_seconds;
    row.max_err_alpha = Some(ea);
    row.max_err_theta = Some(et);
    if let (Some(t), Ok(own)) = (truth, &own) {
        row.truth = Some(truth::TrueError::grade(t, &traj, method, *own, scale));
    }
    // RK4's agreement budget allows 1e-12 of round-off against the golden data (the true-error
    // budget derives its own, truth::TrueError::grade)
    let own = own.map(|o| {
        if matches!(method, Method::Rk4(_)) {
            o + 1e-12
        } else {
            o
        }
    });
    match own {
        Ok(own) => {
            let budget = own + reference_uncertainty;
            row.budget = Some(budget);
            row.outcome = if ea <= budget && et <= budget {
                Outcome::Pass
            } else {
                Outcome::Fail
            };
        }
        Err(e) => {
            row.outcome = if golden.hard_case {
                Outcome::ClearError
            } else {
                Outcome::Error
            };
            row.message = Some(format!(
                "half-step run for the Richardson budget failed: {e}"
            ));
        }
    }
    row
}

/// The error a run of `method` may have from its settings alone: for the adaptive methods the
/// accumulated local tolerance `steps (rtol scale + atol)` (plus [`DENSE_LOCAL_TOLERANCES`]
/// local tolerances where samples are interpolated); for RK4 twice its Richardson estimate
/// `16/15 max |y(dt) - y(dt/2)|` from a second run at `dt/2` (round-off not included: the
/// agreement and the true-error tables each add their own). `scale >= 1` is the largest
/// |alpha|, |theta| of the scene.
pub fn own_budget(
    scene: &Scene,
    traj: &Trajectory,
    method: &Method,
    scale: f64,
) -> Result<f64, IntegrateError> {
    match (method, method.tolerances()) {
        (Method::Adaptive(_) | Method::Explicit(_), Some((rtol, atol))) => {
            let interpolant = if scene.output() == OutputMode::Dense {
                DENSE_LOCAL_TOLERANCES * (rtol * scale + atol)
            } else {
                0.0
            };
            Ok(traj.stats.accumulated_tolerance(rtol, atol, scale) + interpolant)
        }
        (Method::Rk4(rk), _) => scene
            .run_with(&Method::Rk4(Rk4 {
                dt: rk.dt / 2.0,
                ..*rk
            }))
            .map(|half| {
                let (da, dt) = (
                    max_dev(traj.samples.alpha(), half.samples.alpha()),
                    max_dev(traj.samples.theta(), half.samples.theta()),
                );
                2.0 * 16.0 / 15.0 * da.max(dt)
            }),
        (other, _) => Err(IntegrateError::InvalidSetting {
            field: "integrator",
            value: other.name().into(),
            allowed:
                "a method verify can budget: rk4 (step halving) or an adaptive one (its tolerances)",
        }),
    }
}

/// Loads every golden scene of `dir` with its golden file and its truth file, if it has one
/// (errors name the file; a stale truth file is an error).
pub fn load_all(dir: &Path) -> Result<Vec<(Scene, Golden, Option<TruthFile>)>, GoldenError> {
    load_all_without_truth(dir)?
        .into_iter()
        .map(|(scene, g)| {
            let t = TruthFile::load(dir, &g)?;
            Ok((scene, g, t))
        })
        .collect()
}

/// Loads every golden scene of `dir` with its golden file (errors name the file).
pub fn load_all_without_truth(dir: &Path) -> Result<Vec<(Scene, Golden)>, GoldenError> {
    golden::scene_files(dir)?
        .into_iter()
        .map(|path| {
            let err = |message: String| GoldenError {
                path: path.display().to_string(),
                message,
            };
            let spec = SceneFile::read(&path).map_err(|e| err(e.to_string()))?;
            let g = Golden::load(&golden::golden_path(dir, &path), &spec)?;
            // Compare on exactly the golden times.
            let scene = Scene::new(spec)
                .and_then(|s| s.with_times(g.samples.t().to_vec()))
                .map_err(|e| err(e.to_string()))?;
            Ok((scene, g))
        })
        .collect()
}

/// The interpolant's share of a dense-output row's budget, in local tolerances
/// `rtol |y|_max + atol`. DOP853's continuous extension has a local error `O(h^8)` on steps the
/// controller sizes for a local error of one tolerance, so between the nodes it adds a few
/// local tolerances to the stepped solution's error (up to 7 measured on the TT scene); 20
/// allows for the larger steps of the slow shear phases. RK4's Hermite needs no share: its
/// Richardson budget compares dense output at `dt` and `dt/2`, whose difference holds the
/// interpolation error too (both are `O(h^4)`).
pub const DENSE_LOCAL_TOLERANCES: f64 = 20.0;

/// The whole verify table, rows in (scene, integrator) order whatever the thread count.
pub fn verify(dir: &Path, methods: &[Method]) -> Result<Vec<Row>, GoldenError> {
    table(load_all(dir)?, methods)
}

/// The dense-output table: every golden scene with every method of `methods` that has a
/// continuous extension of its own order ([`Method::has_dense_output`]: RK4's Hermite and
/// DOP853's 7th-order extension), run with `"output": {"mode": "dense"}` so that every sample
/// is evaluated on the interpolant rather than landed on, and checked against the golden data
/// as [`verify`] checks trajectories (budget plus [`DENSE_LOCAL_TOLERANCES`]).
pub fn verify_dense(dir: &Path, methods: &[Method]) -> Result<Vec<Row>, GoldenError> {
    let dense: Vec<Method> = methods
        .iter()
        .filter(|m| m.has_dense_output())
        .copied()
        .collect();
    let pairs = load_all(dir)?
        .into_iter()
        .map(|(scene, g, t)| {
            let scene = scene
                .with_output(OutputMode::Dense)
                .map_err(|e| GoldenError {
                    path: g.name.clone(),
                    message: e.to_string(),
                })?;
            Ok((scene, g, t))
        })
        .collect::<Result<Vec<_>, GoldenError>>()?;
    table(pairs, &dense)
}

/// Rows of `methods` on the loaded golden scenes, in (scene, integrator) order.
fn table(
    pairs: Vec<(Scene, Golden, Option<TruthFile>)>,
    methods: &[Method],
) -> Result<Vec<Row>, GoldenError> {
    let jobs: Vec<(usize, usize)> = (0..pairs.len())
        .flat_map(|i| (0..methods.len()).map(move |j| (i, j)))
        .collect();
    let pb = crate::progress::bar(jobs.len() as u64, "verify");
    let rows = jobs
        .par_iter()
        .map(|&(i, j)| {
            let (scene, golden, truth) = &pairs[i];
            let row = verify_row(scene, golden, &methods[j], truth.as_ref());
            pb.inc(1);
            row
        })
        .collect();
    pb.finish_and_clear();
    Ok(rows)
}

/// The table as markdown.
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::from("| scene | integrator | max err alpha | max err theta | budget | outcome | steps | RHS evals | wall s |\n|---|---|---|---|---|---|---|---|---|\n");
    let f = |v: Option<f64>| v.map(|v| format!("{v:.2e}")).unwrap_or_else(|| "-".into());
    for r in rows {
        let outcome = match (&r.outcome, &r.message) {
            (o, Some(m)) => format!("{o:?}: {}", m.chars().take(90).collect::<String>()),
            (o, None) => format!("{o:?}"),
        };
        s += &format!(
            "| {}{} | {} | {} | {} | {} | {} | {} | {} | {:.4} |\n",
            r.scene,
            if r.hard_case { " (hard)" } else { "" },
            r.integrator,
            f(r.max_err_alpha),
            f(r.max_err_theta),
            f(r.budget),
            outcome,
            r.steps,
            r.rhs_evals,
            r.wall_seconds
        );
    }
    s
}
