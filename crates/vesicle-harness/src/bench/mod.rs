//! Work-precision benchmark (`vesicle bench work-precision`): for each benchmark scene, each
//! integrator of ours over a sweep of tolerances (fixed-step RK4: a sweep of dt) — and, with
//! the `reference` feature, each peer library through the pyo3 bridge — the error reached
//! against a high-accuracy reference and the time it took, side by side in one run.
//!
//! Error (issue 4): max over 200 evenly spaced times of |alpha - ref| and |theta - ref|; the
//! final-time error is recorded too. Time: the minimum and the median of repeated runs after
//! one warm-up (these machines are noisy: rank by the minimum). Nothing here asserts a time.

mod error;
pub mod noise;

pub use error::BenchError;

use serde::Serialize;
use std::time::Instant;
use vesicle_ks::analysis::attractors::initial_state;
use vesicle_ks::analysis::strobe::theta_index;
use vesicle_ks::integrate::{Ladder, Method};
use vesicle_ks::model::VectorField;
use vesicle_ks::scene::{Scene, Trajectory};
use vesicle_ks::Samples;
use vesicle_plot::{Figure, Panel, Series};

/// Target errors of the summary table.
pub const TARGETS: [f64; 3] = [1e-4, 1e-6, 1e-9];

/// A reference solution at the scene's output times.
#[derive(Debug, Clone, Serialize)]
pub struct Reference {
    /// How it was obtained.
    pub source: String,
    /// Times, alpha and theta.
    #[serde(flatten)]
    pub samples: Samples,
    /// Max disagreement of the two independent references it was checked against.
    pub agreement: f64,
}

/// One configuration of one solver on one scene.
#[derive(Debug, Clone, Serialize, Default)]
pub struct Row {
    /// Scene name.
    pub scene: String,
    /// Library: `vesicle-ks`, `scipy`, `diffrax`, `sundials`, `numbalsoda`.
    pub library: String,
    /// Solver within the library.
    pub solver: String,
    /// Relative tolerance (adaptive).
    pub rtol: Option<f64>,
    /// Step (fixed-step).
    pub dt: Option<f64>,
    /// max over the 200 times of |alpha - ref| and |theta - ref|.
    pub error: Option<f64>,
    /// Error at the final time.
    pub error_final: Option<f64>,
    /// Minimum wall seconds over the repeats.
    pub wall_min: Option<f64>,
    /// Median wall seconds.
    pub wall_median: Option<f64>,
    /// JIT compile seconds (reported separately, not in the wall time).
    pub compile_seconds: Option<f64>,
    /// Accepted steps, where known.
    pub steps: Option<u64>,
    /// Rejected steps, where known.
    pub rejected: Option<u64>,
    /// RHS evaluations, where known.
    pub rhs_evals: Option<u64>,
    /// Why the configuration failed, if it did (a row that says so, not a gap).
    pub failure: Option<String>,
}

/// Errors of a trajectory against the reference: (max over all times, final time).
pub fn errors(reference: &Reference, alpha: &[f64], theta: &[f64]) -> (f64, f64) {
    let dev = |k: usize| {
        (alpha[k] - reference.samples.alpha()[k])
            .abs()
            .max((theta[k] - reference.samples.theta()[k]).abs())
    };
    let n = reference.samples.len();
    ((0..n).map(dev).fold(0.0, f64::max), dev(n - 1))
}

/// Our configurations: the registry over a ladder (RK4 over its steps, every adaptive
/// method over its tolerances; see [`Ladder::methods`]).
pub fn our_methods(ladder: &Ladder) -> Vec<Method> {
    ladder.methods()
}

/// Times `f` (one warm-up, then repeats until `budget_s` or `max_repeats`): (min, median).
pub fn time_repeated<T>(
    budget_s: f64,
    max_repeats: usize,
    mut f: impl FnMut() -> T,
) -> (f64, f64, T) {
    let mut last = f();
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < 3 || (times.len() < max_repeats && start.elapsed().as_secs_f64() < budget_s)
    {
        let t0 = Instant::now();
        last = f();
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    (times[0], times[times.len() / 2], last)
}

/// Runs one of our configurations on a scene and measures it.
pub fn our_row(
    scene: &Scene,
    name: &str,
    reference: &Reference,
    method: &Method,
    budget_s: f64,
) -> Row {
    let mut row = Row {
        scene: name.into(),
        library: "vesicle-ks".into(),
        solver: method.name().into(),
        rtol: method.tolerances().map(|t| t.0),
        dt: match method {
            Method::Rk4(r) => Some(r.dt),
            _ => None,
        },
        ..Row::default()
    };
    // Repeats stop after `budget_s` (at least 3), so slow configurations cost a few runs only.
    let (wmin, wmed, result) = time_repeated(budget_s, 25, || scene.run_with(method));
    match result {
        Ok(traj) => fill(&mut row, reference, &traj, wmin, wmed),
        Err(e) => row.failure = Some(e.to_string()),
    }
    row
}

fn fill(row: &mut Row, reference: &Reference, traj: &Trajectory, wmin: f64, wmed: f64) {
    let (e, ef) = errors(reference, traj.samples.alpha(), traj.samples.theta());
    row.error = Some(e);
    row.error_final = Some(ef);
    row.wall_min = Some(wmin);
    row.wall_median = Some(wmed);
    row.steps = Some(traj.stats.steps);
    row.rejected = Some(traj.stats.rejected);
    row.rhs_evals = Some(traj.stats.rhs_evals);
}

/// Cost of one RHS evaluation of a scene's model in seconds, measured on the states of a
/// trajectory (so branches and magnitudes are realistic), best of 5 passes.
pub fn rhs_cost(scene: &Scene, traj: &Trajectory) -> f64 {
    vesicle_ks::with_model!(scene, |model, _y0| {
        let ti = theta_index(model);
        let states: Vec<(f64, _)> = traj
            .samples
            .iter()
            .map(|(t, a, th)| (t, initial_state(ti, a, th)))
            .collect();
        let reps = 200_000 / states.len().max(1) + 1;
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let start = Instant::now();
            let mut acc = 0.0;
            for _ in 0..reps {
                for (t, y) in &states {
                    acc += std::hint::black_box(
                        model.rhs(std::hint::black_box(*t), std::hint::black_box(y)),
                    )[0];
                }
            }
            std::hint::black_box(acc);
            best = best.min(start.elapsed().as_secs_f64() / (reps * states.len()) as f64);
        }
        best
    })
}

/// The fastest configuration of `library` on `scene` reaching `target` (by minimum wall time).
pub fn fastest<'a>(rows: &'a [Row], scene: &str, library: &str, target: f64) -> Option<&'a Row> {
    rows.iter()
        .filter(|r| {
            r.scene == scene
                && r.library == library
                && r.failure.is_none()
                && r.error.is_some_and(|e| e <= target)
        })
        .min_by(|a, b| {
            a.wall_min
                .unwrap_or(f64::INFINITY)
                .total_cmp(&b.wall_min.unwrap_or(f64::INFINITY))
        })
}

/// The markdown summary: per scene and target error, the fastest configuration of each
/// library, its time, and its time divided by ours (> 1: ours is faster).
pub fn summary(rows: &[Row], scenes: &[String]) -> String {
    let mut libraries: Vec<String> = Vec::new();
    for r in rows {
        if !libraries.contains(&r.library) {
            libraries.push(r.library.clone());
        }
    }
    let mut s = String::new();
    for scene in scenes {
        s += &format!("\n### {scene}\n\n| target error | library | fastest configuration | error | time (min) | time / ours |\n|---|---|---|---|---|---|\n");
        for target in TARGETS {
            let ours = fastest(rows, scene, "vesicle-ks", target);
            for lib in &libraries {
                match fastest(rows, scene, lib, target) {
                    Some(r) => {
                        let cfg = match (r.rtol, r.dt) {
                            (Some(rt), _) => format!("{} rtol={rt:.0e}", r.solver),
                            (_, Some(dt)) => format!("{} dt={dt:.0e}", r.solver),
                            _ => r.solver.clone(),
                        };
                        let ratio = ours
                            .and_then(|o| Some(r.wall_min? / o.wall_min?))
                            .map(|x| format!("{x:.2}"))
                            .unwrap_or_else(|| "-".into());
                        s += &format!(
                            "| {target:.0e} | {lib} | {cfg} | {:.1e} | {:.3e} s | {ratio} |\n",
                            r.error.unwrap_or(f64::NAN),
                            r.wall_min.unwrap_or(f64::NAN)
                        );
                    }
                    None => {
                        let failures = rows
                            .iter()
                            .filter(|r| {
                                &r.scene == scene && &r.library == lib && r.failure.is_some()
                            })
                            .count();
                        s += &format!("| {target:.0e} | {lib} | none reached it ({failures} configurations failed) | - | - | - |\n");
                    }
                }
            }
        }
    }
    s
}

/// Log-log error against time: one panel per scene, one line per solver.
pub fn plot(rows: &[Row], scenes: &[String]) -> Figure {
    let mut fig = Figure::new(
        "work-precision",
        "Work-precision: max error over 200 times against minimum wall time",
        2,
    );
    for scene in scenes {
        let mut panel =
            Panel::new(scene.clone(), "wall time (s)", "max error in alpha, theta").log_log();
        let mut solvers: Vec<(String, String)> = Vec::new();
        for r in rows.iter().filter(|r| &r.scene == scene) {
            let key = (r.library.clone(), r.solver.clone());
            if !solvers.contains(&key) {
                solvers.push(key);
            }
        }
        for (i, (lib, solver)) in solvers.iter().enumerate() {
            let mut pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| &r.scene == scene && &r.library == lib && &r.solver == solver)
                .filter_map(|r| Some((r.wall_min?, r.error?.max(1e-16))))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = if lib == "vesicle-ks" {
                format!("ours {solver}")
            } else {
                format!("{lib} {solver}")
            };
            let series = Series::line(
                label,
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
            )
            .color(i);
            panel = panel.with(if lib == "vesicle-ks" {
                series
            } else {
                Series {
                    style: vesicle_plot::Style::Dashed,
                    ..series
                }
            });
        }
        fig = fig.with(panel);
    }
    fig
}

/// The batch case: `thetas.len()` initial angles of a scene at `method`, on a rayon pool of
/// `threads`; returns (min wall seconds, final thetas in input order).
pub fn batch(
    scene: &Scene,
    thetas: &[f64],
    method: &Method,
    threads: usize,
) -> Result<(f64, Vec<f64>), BenchError> {
    use rayon::prelude::*;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(BenchError::pool(threads))?;
    let mut scenes: Vec<Scene> = Vec::with_capacity(thetas.len());
    for &th in thetas {
        let mut spec = scene.spec().clone();
        spec.initial.theta = th;
        let end = scene.times().last().copied().unwrap_or(0.0);
        let s = Scene::new(spec).and_then(|s| s.with_times(vec![end]))?;
        scenes.push(s);
    }
    let run = || -> Result<Vec<f64>, BenchError> {
        pool.install(|| {
            scenes
                .par_iter()
                .map(|s| {
                    s.run_with(method)
                        .map(|t| t.samples.theta()[0])
                        .map_err(BenchError::integrate("batch"))
                })
                .collect()
        })
    };
    let (wmin, _, res) = time_repeated(1.0, 5, run);
    Ok((wmin, res?))
}
