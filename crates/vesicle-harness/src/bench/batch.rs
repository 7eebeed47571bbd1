//! The batch case of issue 14 (`vesicle bench batch`, and the batch rows of
//! `bench work-precision`): many initial angles of one scene, each run to the scene's end,
//! final angles kept.
//!
//! Ours runs three ways, side by side in one process: one trajectory after another
//! ([`Scene::run_with`] per start, the loop before the lane kernel), and through
//! [`Scene::run_batch`] (our explicit pairs: [`vesicle_ks::model::lanes::LANES`] trajectories
//! per step attempt, [`vesicle_ks::integrate::batch`]) on one and on two threads. The three
//! must give the same final angles bit for bit (checked and reported). A peer's loop comes in
//! through [`Peer`] (the CLI passes numbalsoda's DOP853 through the Python bridge); its wall
//! time against ours is the target's ratio.

use super::{load_average, time_repeated, BenchError, Timing};
use serde::Serialize;
use vesicle_ks::analysis::attractors::{
    converge, converge_many, initial_angles, initial_state, ConvergenceOptions,
};
use vesicle_ks::analysis::fixed_points::{newton_many, newton_map, MapKind, NewtonOptions};
use vesicle_ks::analysis::fold::alpha_bounds;
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::integrate::{registry, Method};
use vesicle_ks::scene::{InitialSpec, Scene};

/// How our starts are run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Batching {
    /// One trajectory after another ([`Scene::run_with`] per start).
    OneByOne,
    /// [`Scene::run_batch`]: lane groups.
    Lanes,
}

/// A peer's batch loop: the final angles for the given starts and its minimum wall time, or
/// why it could not run.
pub type Peer<'a> = dyn Fn(&[f64]) -> Result<(f64, Vec<f64>), String> + 'a;

/// One timed configuration.
#[derive(Debug, Clone, Serialize)]
pub struct BatchRow {
    /// Library and solver.
    pub solver: String,
    /// How ours ran (absent for a peer).
    pub batching: Option<Batching>,
    /// Threads (a peer's loop: 1).
    pub threads: usize,
    /// Minimum wall seconds of the repeats (a peer reports only this).
    pub wall_min: Option<f64>,
    /// Median wall seconds.
    pub wall_median: Option<f64>,
    /// Maximum wall seconds.
    pub wall_max: Option<f64>,
    /// Timed repeats.
    pub repeats: Option<usize>,
    /// max |final theta - ours (lanes, 1 thread)|.
    pub max_difference: Option<f64>,
    /// Why it did not run.
    pub failure: Option<String>,
}

/// The report of [`run`].
#[derive(Debug, Clone, Serialize)]
pub struct BatchReport {
    /// Starts.
    pub starts: usize,
    /// Our method.
    pub method: String,
    /// Load average before the run.
    pub load_average_before: String,
    /// Load average after it.
    pub load_average_after: String,
    /// The rows: ours one by one, lanes on 1 and 2 threads, then the peers.
    pub rows: Vec<BatchRow>,
    /// Whether our three ways gave the same final angles bit for bit.
    pub bit_identical: bool,
    /// The analyses (attractor search, fixed-point Newton), one start after another against
    /// lane batches.
    pub analyses: Vec<AnalysisRow>,
}

/// The initial angles of the batch: `n` evenly spaced in `[-pi/2, pi/2)`.
pub fn thetas(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * i as f64 / n as f64)
        .collect()
}

/// `thetas.len()` initial angles of `scene` at `method`, each run to the scene's end, on a
/// rayon pool of `threads`; returns the timing (at least 5 repeats, up to 1 s) and the final
/// angles in input order.
pub fn time_batch(
    scene: &Scene,
    thetas: &[f64],
    method: &Method,
    threads: usize,
    batching: Batching,
) -> Result<(Timing, Vec<f64>), BenchError> {
    let end = scene.times().last().copied().unwrap_or(0.0);
    let scene = scene.with_times(vec![end])?;
    let starts: Vec<InitialSpec> = thetas
        .iter()
        .map(|&theta| InitialSpec {
            theta,
            ..scene.spec().initial
        })
        .collect();
    let scenes: Vec<Scene> = match batching {
        Batching::Lanes => Vec::new(),
        Batching::OneByOne => starts
            .iter()
            .map(|&initial| {
                let mut spec = scene.spec().clone();
                spec.initial = initial;
                Scene::new(spec).and_then(|s| s.with_times(vec![end]))
            })
            .collect::<Result<_, _>>()?,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(BenchError::pool(threads))?;
    let run = || -> Result<Vec<f64>, BenchError> {
        use rayon::prelude::*;
        let trajectories: Vec<_> = pool.install(|| match batching {
            Batching::Lanes => scene.run_batch(method, &starts),
            Batching::OneByOne => scenes.par_iter().map(|s| s.run_with(method)).collect(),
        });
        trajectories
            .into_iter()
            .map(|r| {
                r.map(|t| t.samples.theta()[0])
                    .map_err(BenchError::integrate("batch"))
            })
            .collect()
    };
    let (timing, res) = time_repeated(1.0, 25, f64::INFINITY, run);
    let res = res?;
    // No time limit (infinite), so the warm-up is never refused.
    let timing = timing.unwrap_or_else(|warm| Timing {
        min: warm,
        median: warm,
        max: warm,
        repeats: 1,
    });
    Ok((timing, res))
}

/// Runs the batch of `n` starts of `scene` at `method`: ours three ways, then each peer; then
/// the analyses of each of `searches` (name, scene, initial angles) both ways
/// ([`analysis_rows`]).
pub fn run(
    scene: &Scene,
    n: usize,
    method: &Method,
    peers: &[(&str, &Peer<'_>)],
    searches: &[(&str, &Scene, usize)],
) -> Result<BatchReport, BenchError> {
    let load_before = load_average();
    let thetas = thetas(n);
    let ours = |batching, threads| -> Result<(BatchRow, Vec<f64>), BenchError> {
        let (t, th) = time_batch(scene, &thetas, method, threads, batching)?;
        Ok((
            BatchRow {
                solver: format!("vesicle-ks {}", method.name()),
                batching: Some(batching),
                threads,
                wall_min: Some(t.min),
                wall_median: Some(t.median),
                wall_max: Some(t.max),
                repeats: Some(t.repeats),
                max_difference: None,
                failure: None,
            },
            th,
        ))
    };
    // ROUNDS rounds, each timing every configuration once in turn, so that a slow phase of a
    // noisy machine does not fall on one configuration only; each row keeps its best.
    let mut rows: Vec<BatchRow> = Vec::new();
    let mut bit_identical = true;
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for _ in 0..ROUNDS {
        let (one, th_one) = ours(Batching::OneByOne, 1)?;
        let (lanes1, th1) = ours(Batching::Lanes, 1)?;
        let (lanes2, th2) = ours(Batching::Lanes, 2)?;
        bit_identical &= bits(&th_one) == bits(&th1) && bits(&th1) == bits(&th2);
        let mut round = vec![one, lanes1, lanes2];
        for (name, peer) in peers {
            round.push(match peer(&thetas) {
                Ok((_, th)) if th.len() != thetas.len() => BatchRow::failed(
                    name,
                    format!("returned {} final angles for {} starts", th.len(), n),
                ),
                Ok((wall, th)) => BatchRow {
                    max_difference: Some(
                        th.iter()
                            .zip(&th1)
                            .map(|(a, b)| (a - b).abs())
                            .fold(0.0, f64::max),
                    ),
                    wall_min: Some(wall),
                    ..BatchRow::failed(name, String::new())
                }
                .succeeded(),
                Err(e) => BatchRow::failed(name, e),
            });
        }
        rows = if rows.is_empty() {
            round
        } else {
            rows.into_iter()
                .zip(round)
                .map(|(a, b)| a.best_of(b))
                .collect()
        };
    }
    let mut analyses = Vec::new();
    for (name, s, k) in searches {
        analyses.extend(analysis_rows(s, name, *k)?);
    }
    Ok(BatchReport {
        analyses,
        starts: n,
        method: format!("{method:?}"),
        load_average_before: load_before,
        load_average_after: load_average(),
        rows,
        bit_identical,
    })
}

/// Rounds of [`run`].
pub const ROUNDS: usize = 3;

impl BatchRow {
    /// The row of two rounds: the faster minimum and median, the larger maximum, all repeats;
    /// a failure only when both failed.
    fn best_of(self, o: BatchRow) -> BatchRow {
        let pick = |a: Option<f64>, b: Option<f64>, f: fn(f64, f64) -> f64| match (a, b) {
            (Some(a), Some(b)) => Some(f(a, b)),
            (a, b) => a.or(b),
        };
        let min = |a, b| pick(a, b, f64::min);
        let max = |a, b| pick(a, b, f64::max);
        BatchRow {
            wall_min: min(self.wall_min, o.wall_min),
            wall_median: min(self.wall_median, o.wall_median),
            wall_max: max(self.wall_max, o.wall_max),
            repeats: self.repeats.zip(o.repeats).map(|(a, b)| a + b),
            max_difference: max(self.max_difference, o.max_difference),
            failure: if self.failure.is_some() && o.failure.is_some() {
                self.failure
            } else {
                None
            },
            ..self
        }
    }

    /// A peer's row that failed with `why`.
    fn failed(name: &str, why: String) -> Self {
        BatchRow {
            solver: name.into(),
            batching: None,
            threads: 1,
            wall_min: None,
            wall_median: None,
            wall_max: None,
            repeats: None,
            max_difference: None,
            failure: Some(why),
        }
    }
    fn succeeded(self) -> Self {
        BatchRow {
            failure: None,
            ..self
        }
    }
}

impl BatchReport {
    /// The minimum wall time of our lane batch on `threads` threads.
    fn lanes(&self, threads: usize) -> Option<f64> {
        self.rows
            .iter()
            .find(|r| r.batching == Some(Batching::Lanes) && r.threads == threads)
            .and_then(|r| r.wall_min)
    }

    /// The report as Markdown: the rows, and the ratios of minimum wall times.
    pub fn markdown(&self) -> String {
        let f = |x: Option<f64>, d: usize| x.map_or("-".into(), |v| format!("{v:.d$}"));
        let mut md = format!(
            "# Batch: {} initial angles of the TT scene, each to its end\n\nOur method: `{}`. Load average (1, 5, 15 min) before: {}; after: {}. Time: {} rounds, each running every configuration in turn (one warm-up, then at least 5 runs, up to 1 s; a peer reports its own minimum of 3); each row keeps its best round (minimum, median) and its slowest run (maximum). Ratios are of minimum wall times.\n\n| solver | how | threads | wall min (s) | median | max | repeats | time / ours (lanes, 1 thread) | max abs final-theta difference to ours |\n|---|---|---|---|---|---|---|---|---|\n",
            self.starts, self.method, self.load_average_before, self.load_average_after, ROUNDS
        );
        let base = self.lanes(1);
        for r in &self.rows {
            let how = match r.batching {
                Some(Batching::OneByOne) => "one by one",
                Some(Batching::Lanes) => "lane groups",
                None => "its loop",
            };
            let ratio = r.wall_min.zip(base).map(|(w, b)| w / b);
            match &r.failure {
                Some(why) => {
                    md += &format!(
                        "| {} | {how} | {} | failed: {why} | | | | | |\n",
                        r.solver, r.threads
                    )
                }
                None => {
                    md += &format!(
                        "| {} | {how} | {} | {} | {} | {} | {} | {} | {} |\n",
                        r.solver,
                        r.threads,
                        f(r.wall_min, 4),
                        f(r.wall_median, 4),
                        f(r.wall_max, 4),
                        r.repeats.map_or("-".into(), |n| n.to_string()),
                        f(ratio, 2),
                        r.max_difference.map_or("-".into(), |d| format!("{d:.1e}")),
                    )
                }
            }
        }
        md += &format!(
            "\nTwo threads over one (lanes): {}x. Our three ways give the same final angles bit for bit: {}.\n",
            f(self.lanes(1).zip(self.lanes(2)).map(|(a, b)| a / b), 2),
            if self.bit_identical { "yes" } else { "**no**" }
        );
        if !self.analyses.is_empty() {
            md += "\n## The analyses, one thread\n\nThe analyses' dop853 at rtol 1e-10, from the same initial angles. Attractor search (`find_attractors`): each start converges in chunks of 25 periods, one start after another (`converge`) against all open starts together in lane groups (`converge_many`). Fixed-point Newton (`find_fixed_points`): Newton on the period map with the variational equations, `newton_map` start after start against `newton_many` (one batch of the open starts per iteration). Minimum of 5 runs.\n\n| analysis | scene | starts | one by one (s) | lane groups (s) | speed-up | same outcomes, bit for bit |\n|---|---|---|---|---|---|---|\n";
            for a in &self.analyses {
                md += &format!(
                    "| {} | {} | {} | {:.3} | {:.3} | {:.2} | {} |\n",
                    a.analysis,
                    a.scene,
                    a.starts,
                    a.one_by_one_s,
                    a.lanes_s,
                    a.one_by_one_s / a.lanes_s,
                    if a.identical { "yes" } else { "**no**" }
                );
            }
        }
        md
    }
}

/// One analysis's side-by-side row: its starts one after another against all of them in lane
/// batches, on one thread, same outcomes required.
#[derive(Debug, Clone, Serialize)]
pub struct AnalysisRow {
    /// What was timed: `"attractor search"` ([`converge`] against [`converge_many`]) or
    /// `"fixed-point Newton"` ([`newton_map`] against [`newton_many`]).
    pub analysis: &'static str,
    /// The scene the search ran on (its flow, vesicle and initial alpha).
    pub scene: String,
    /// Initial angles.
    pub starts: usize,
    /// Minimum wall seconds, one start after another.
    pub one_by_one_s: f64,
    /// Minimum wall seconds, lane batches.
    pub lanes_s: f64,
    /// Whether both gave the same outcome for every start (states bit for bit).
    pub identical: bool,
}

/// Times two analyses of `scene` from `n` initial angles at the scene's initial alpha with the
/// analyses' method ([`vesicle_ks::integrate::registry::analysis`]), both ways, on a
/// one-thread pool: the attractor search, and the fixed-point search's Newton runs on the
/// period map (the variational equations, six components, in lanes).
pub fn analysis_rows(scene: &Scene, name: &str, n: usize) -> Result<Vec<AnalysisRow>, BenchError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(BenchError::pool(1))?;
    let method = registry::analysis();
    let opts = ConvergenceOptions::default();
    let newton = NewtonOptions::default();
    let (kind, bounds) = (MapKind::Period, alpha_bounds());
    let alpha = scene.spec().initial.alpha.unwrap_or(f64::NAN);
    let min = |t: Result<Timing, f64>| t.map_or_else(|w| w, |t| t.min);
    let row = |analysis, (one, many, identical)| AnalysisRow {
        analysis,
        scene: name.into(),
        starts: n,
        one_by_one_s: one,
        lanes_s: many,
        identical,
    };
    vesicle_ks::with_model!(scene, |model, _y0| {
        let map = StroboscopicMap::new(model, &method)?;
        let starts: Vec<_> = initial_angles(n)
            .iter()
            .map(|&x| initial_state(map.theta_idx, alpha, x * std::f64::consts::PI))
            .collect();
        let (one, a) = time_repeated(0.0, 3, f64::INFINITY, || {
            pool.install(|| {
                starts
                    .iter()
                    .map(|y0| converge(&map, *y0, &opts))
                    .collect::<Vec<_>>()
            })
        });
        let (many, b) = time_repeated(0.0, 3, f64::INFINITY, || {
            pool.install(|| converge_many(&map, &starts, &opts, &|| {}))
        });
        let search = (min(one), min(many), a == b);
        // Newton's outcomes compared through their debug form: every float of a root or a
        // failure printed to round-trip precision.
        let (one, a) = time_repeated(0.0, 3, f64::INFINITY, || {
            pool.install(|| {
                starts
                    .iter()
                    .map(|y0| format!("{:?}", newton_map(&map, kind, *y0, None, bounds, &newton)))
                    .collect::<Vec<_>>()
            })
        });
        let (many, b) = time_repeated(0.0, 3, f64::INFINITY, || {
            pool.install(|| {
                newton_many(&map, kind, &starts, None, bounds, &newton)
                    .iter()
                    .map(|r| format!("{r:?}"))
                    .collect::<Vec<_>>()
            })
        });
        let fixed = (min(one), min(many), a == b);
        Ok(vec![
            row("attractor search", search),
            row("fixed-point Newton", fixed),
        ])
    })
}
