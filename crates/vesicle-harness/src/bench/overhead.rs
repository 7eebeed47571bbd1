//! Overhead of the explicit methods (issue 14's target: wall <= 1.15 x (RHS evaluations x
//! RHS cost)): for each run, its fastest wall time against its RHS evaluations times one
//! evaluation's cost on the run's own stage states ([`rhs_cost`]), chained (the step loop's
//! dependency) and independent (a lower bound).
//!
//! `vesicle bench overhead` measures our explicit configurations of the full ladder on the
//! four benchmark scenes without the peers (no Python, a few minutes); `vesicle bench
//! work-precision` reports the same rows for the runs it times.

use super::{rhs_cost, time_repeated, Budget, RhsCost, Row};
use crate::progress;
use serde::Serialize;
use vesicle_ks::integrate::{Kind, Ladder, Method};
use vesicle_ks::scene::{Scene, SceneFile};

/// One run's overhead.
#[derive(Debug, Clone, Serialize)]
pub struct OverheadRow {
    /// Bench scene.
    pub scene: String,
    /// Registry name of the method.
    pub solver: String,
    /// Its rtol (adaptive) ...
    pub rtol: Option<f64>,
    /// ... or its step (RK4).
    pub dt: Option<f64>,
    /// RHS evaluations of the run.
    pub rhs_evals: u64,
    /// Fastest timed run (s).
    pub wall_min: f64,
    /// Median timed run (s).
    pub wall_median: f64,
    /// One evaluation on this run's stage states.
    pub cost: RhsCost,
    /// `wall_min / (rhs_evals x cost.chained)`: the target's ratio.
    pub over_chained: f64,
    /// `wall_min / (rhs_evals x cost.independent)`.
    pub over_independent: f64,
}

/// Whether `method`'s overhead is reported: ours (RK4 and the pairs) and diffsol's explicit
/// scheme (issue 14, item 5: its cost per step).
pub fn reported(method: &Method) -> bool {
    match method {
        Method::Rk4(_) | Method::Explicit(_) => true,
        Method::Adaptive(d) => d.scheme.info().kind == Kind::Explicit,
        // `Method` is non-exhaustive: a method added later is not reported until it is listed
        _ => false,
    }
}

impl OverheadRow {
    /// The overhead of `row` (a timed run of `method` on `scene`); `None` when the row has no
    /// timing or RHS count (a failed run), or the cost cannot be measured.
    pub fn of(scene: &Scene, row: &Row, method: &Method) -> Option<Self> {
        let (wall_min, wall_median, n) = (row.wall_min?, row.wall_median?, row.rhs_evals?);
        let cost = rhs_cost(scene, method).ok()?;
        let limit = |c: f64| n as f64 * c;
        Some(Self {
            scene: row.scene.clone(),
            solver: row.solver.clone(),
            rtol: row.rtol,
            dt: row.dt,
            rhs_evals: n,
            wall_min,
            wall_median,
            cost,
            over_chained: wall_min / limit(cost.chained),
            over_independent: wall_min / limit(cost.independent),
        })
    }
}

/// `vesicle bench overhead`: every reported method of `ladder` on every scene file.
#[derive(Debug, Clone, Serialize)]
pub struct OverheadReport {
    /// Load average before the run.
    pub load_before: String,
    /// ... and after.
    pub load_after: String,
    /// The rows, by scene then method.
    pub rows: Vec<OverheadRow>,
    /// Runs that failed or exceeded the limit: `(scene, solver, why)`.
    pub failures: Vec<(String, String, String)>,
}

/// Times every reported method of `ladder` on each `(name, scene file)` (at least
/// [`super::MIN_REPEATS`] runs within `budget.repeats_s`) and measures its overhead.
pub fn run(
    scenes: &[(String, SceneFile)],
    ladder: &Ladder,
    budget: Budget,
) -> Result<OverheadReport, String> {
    let methods: Vec<Method> = super::our_methods(ladder)
        .into_iter()
        .filter(reported)
        .collect();
    let load_before = super::load_average();
    let pb = progress::bar((scenes.len() * methods.len()) as u64, "overhead");
    let (mut rows, mut failures) = (Vec::new(), Vec::new());
    for (name, spec) in scenes {
        let scene = Scene::new(spec.clone()).map_err(|e| format!("{name}: {e}"))?;
        for m in &methods {
            let (timing, result) =
                time_repeated(budget.repeats_s, 25, budget.limit_s, || scene.run_with(m));
            let why = match (result, timing) {
                (Err(e), _) => Some(e.to_string()),
                (Ok(_), Err(warm)) => Some(format!(
                    "warm-up {warm:.1} s over the {} s limit",
                    budget.limit_s
                )),
                (Ok(traj), Ok(t)) => {
                    let row = Row {
                        wall_min: Some(t.min),
                        wall_median: Some(t.median),
                        rhs_evals: Some(traj.stats.rhs_evals),
                        ..Row::ours(name, m)
                    };
                    match OverheadRow::of(&scene, &row, m) {
                        Some(o) => {
                            rows.push(o);
                            None
                        }
                        None => Some("the RHS cost could not be measured".into()),
                    }
                }
            };
            if let Some(why) = why {
                failures.push((name.clone(), m.name().to_string(), why));
            }
            pb.inc(1);
        }
    }
    pb.finish_and_clear();
    Ok(OverheadReport {
        load_before,
        load_after: super::load_average(),
        rows,
        failures,
    })
}

/// The Markdown table of `rows`.
pub fn table(rows: &[OverheadRow]) -> String {
    let mut md = String::from("| scene | solver | setting | RHS evaluations | min wall (s) | ns per RHS, chained / independent | wall / limit, chained | wall / limit, independent |\n|---|---|---|---|---|---|---|---|\n");
    for o in rows {
        let setting = o
            .rtol
            .map(|r| format!("rtol {r:.0e}"))
            .or_else(|| o.dt.map(|d| format!("dt {d:.0e}")))
            .unwrap_or_default();
        md += &format!(
            "| {} | {} | {setting} | {} | {:.3e} | {:.1} / {:.1} | {:.2} | {:.2} |\n",
            o.scene,
            o.solver,
            o.rhs_evals,
            o.wall_min,
            o.cost.chained * 1e9,
            o.cost.independent * 1e9,
            o.over_chained,
            o.over_independent
        );
    }
    md
}

impl OverheadReport {
    /// The report: method, load average, the table and the failures.
    pub fn markdown(&self) -> String {
        let mut md = format!("# Overhead of the explicit methods\n\n`vesicle bench overhead`: each of our explicit configurations of the full tolerance ladder on the four benchmark scenes, no peers. Wall = fastest of at least {} timed runs after a warm-up. Limit = the run's RHS evaluations x one evaluation's cost, measured on the run's own stage states (every stage of every step, rejected ones included): chained (each input depending on the previous result, as consecutive stages do: the target's ratio) and independent (the CPU overlaps evaluations: a lower bound on the cost, an upper bound on the ratio). Target (issue 14): wall / limit <= 1.15 for the explicit pairs.\n\nLoad average (1, 5, 15 min) before: {}; after: {}.\n\n", super::MIN_REPEATS, self.load_before, self.load_after);
        md += &table(&self.rows);
        if !self.failures.is_empty() {
            md += "\nFailed or over the limit:\n\n";
            for (s, m, why) in &self.failures {
                md += &format!("- {s} {m}: {why}\n");
            }
        }
        md
    }
}
