//! Work-precision benchmark (`vesicle bench work-precision`): for each benchmark scene, each
//! integrator of ours over a sweep of tolerances (fixed-step RK4: a sweep of dt) — and, with
//! the `reference` feature, each peer library through the pyo3 bridge — the error reached
//! against a high-accuracy reference and the time it took, side by side in one run.
//!
//! Error (issues 4, 14): max of |alpha - ref| and |theta - ref| over the scene's 200 evenly
//! spaced samples and its stroboscopic points `t = n/f` ([`error_times`]); the final-time
//! error is recorded too. Time: at least [`MIN_REPEATS`] timed runs after one warm-up, with
//! their minimum, median and maximum; a ratio of two medians is called a tie when the two
//! min-max bands overlap ([`Verdict`]). A configuration whose warm-up exceeds the
//! per-configuration limit becomes a row saying so, and the run goes on. Each library's best
//! configurations are its Pareto front (error against median time, [`pareto_front`]).
//! Nothing here asserts a time.

pub mod batch;
mod error;
pub mod noise;
pub mod overhead;
mod rhs_cost;

pub use error::BenchError;
pub use rhs_cost::{rhs_cost, RhsCost};

use serde::Serialize;
use std::path::Path;
use std::time::Instant;
use vesicle_ks::integrate::{Ladder, Method};
use vesicle_ks::scene::{Scene, Trajectory};
use vesicle_ks::Samples;
use vesicle_plot::{Figure, Marker, Panel, Series};

/// Timed runs per configuration, at least (after one warm-up).
pub const MIN_REPEATS: usize = 5;

/// How long one configuration may take (the same rules in quick and full mode, only the
/// numbers differ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Budget {
    /// A warm-up run slower than this (seconds) makes the configuration a row saying so; it
    /// is not repeated and the run goes on.
    pub limit_s: f64,
    /// Timed repeats stop once they have taken this long (seconds): ours after at least
    /// [`MIN_REPEATS`], a peer's possibly earlier (at least one run), so a slow peer costs
    /// about this much and not five times its run. A row says how many repeats it has.
    pub repeats_s: f64,
}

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
    /// The reference's own error: the truth's self-check plus the f64 rounding of its values
    /// (the floor line of the plots).
    pub agreement: f64,
}

/// The benchmark's reference of a scene: its extended-precision truth at `scene.times()`
/// ([`crate::truth`], 128 and 192 bits, self-checked), so that no library — SciPy included —
/// is measured against itself or against a solver of its own family. The truth is cached in
/// `cache_dir/NAME.json` (the scene's hash and the times must match; else it is computed,
/// 10 to 60 s a scene, and written). The f64 rounding of the truth's values adds at most
/// half an ulp of each value to a measured error: [`Reference::agreement`] is the truth's
/// self-check plus that rounding, the floor below which no error can be resolved.
pub fn truth_reference(scene: &Scene, name: &str, cache_dir: &Path) -> Result<Reference, String> {
    use crate::provenance::SceneHash;
    use crate::truth::{problem_at, TruthFile};
    let hash = scene.spec().hash();
    let path = cache_dir.join(format!("{name}.json"));
    let cached = std::fs::read_to_string(&path)
        .ok()
        .and_then(|t| serde_json::from_str::<TruthFile>(&t).ok())
        .filter(|f| {
            f.scene_hash == hash
                && f.t.len() == scene.times().len()
                && f.t
                    .iter()
                    .zip(scene.times())
                    .all(|(a, b)| a.to_bits() == b.to_bits())
        });
    let file = match cached {
        Some(f) => f,
        None => {
            let (problem, stated) =
                problem_at(scene, name, scene.times().to_vec()).map_err(|e| e.to_string())?;
            let truth =
                vesicle_truth::reference::truth(&problem).map_err(|e| format!("{name}: {e}"))?;
            let mut f = TruthFile::from_truth(name, &problem, truth);
            f.scene_hash = hash;
            f.golden_content_hash = "none (a benchmark scene)".into();
            f.problem = stated;
            f.provenance.generator = "vesicle bench work-precision".into();
            std::fs::create_dir_all(cache_dir)
                .map_err(|e| format!("{}: {e}", cache_dir.display()))?;
            crate::output::write_file(&path, f.to_text().as_bytes()).map_err(|e| e.to_string())?;
            f
        }
    };
    let column = |c: &str| -> Option<Vec<f64>> {
        let i = file.components.iter().position(|x| x == c)?;
        Some(
            file.values
                .iter()
                .map(|v| v[i].parse::<f64>().unwrap_or(f64::NAN))
                .collect(),
        )
    };
    let theta = column("theta").ok_or("truth without theta")?;
    let alpha = column("alpha")
        .unwrap_or_else(|| vec![file.problem.alpha_rest.unwrap_or(f64::NAN); file.t.len()]);
    let rounding = alpha
        .iter()
        .chain(&theta)
        .fold(0.0f64, |m, v| m.max(0.5 * f64::EPSILON * v.abs()));
    let samples = Samples::new(file.t.clone(), alpha, theta).map_err(|e| e.to_string())?;
    Ok(Reference {
        source: format!(
            "the extended-precision truth (vesicle-truth: Gragg-Bulirsch-Stoer at 128 and 192 bits, self-check {:.1e}), rounded to f64",
            file.self_check
        ),
        samples,
        agreement: file.self_check + rounding,
    })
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
    /// Maximum wall seconds over the repeats (with the minimum: the band).
    pub wall_max: Option<f64>,
    /// Timed repeats.
    pub repeats: Option<usize>,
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
    /// The failure is the per-configuration time limit ([`Budget::limit_s`]).
    pub timed_out: bool,
}

/// The text of a failure row for a warm-up run of ours over the limit.
fn over_limit(limit_s: f64, warm_s: f64) -> String {
    format!("exceeded the per-configuration time limit of {limit_s} s (the warm-up run took {warm_s:.2} s); not repeated")
}

/// The row of a peer's configuration not run because a looser tolerance `looser` of the same
/// peer on the same scene already exceeded the time limit.
pub fn skipped_row(scene: &str, peer: &str, rtol: f64, looser: f64, budget: Budget) -> Row {
    let (library, solver) = peer.split_once('-').unwrap_or((peer, peer));
    Row {
        scene: scene.into(),
        library: library.into(),
        solver: solver.into(),
        rtol: Some(rtol),
        failure: Some(format!(
            "not run: rtol {looser:.0e} already exceeded the per-configuration time limit of {} s",
            budget.limit_s
        )),
        timed_out: true,
        ..Row::default()
    }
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

/// Wall times of repeated runs: minimum, median, maximum and their number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Fastest run.
    pub min: f64,
    /// Median run.
    pub median: f64,
    /// Slowest run.
    pub max: f64,
    /// Timed runs.
    pub repeats: usize,
}

/// Times `f`: one warm-up, then at least [`MIN_REPEATS`] runs and more until `budget_s` or
/// `max_repeats`. A warm-up slower than `limit_s` is not repeated: `Err(its seconds)`.
pub fn time_repeated<T>(
    budget_s: f64,
    max_repeats: usize,
    limit_s: f64,
    mut f: impl FnMut() -> T,
) -> (Result<Timing, f64>, T) {
    let t0 = Instant::now();
    let mut last = f();
    let warm = t0.elapsed().as_secs_f64();
    if warm > limit_s {
        return (Err(warm), last);
    }
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < MIN_REPEATS
        || (times.len() < max_repeats && start.elapsed().as_secs_f64() < budget_s)
    {
        let t0 = Instant::now();
        last = f();
        times.push(t0.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let timing = Timing {
        min: times[0],
        median: times[times.len() / 2],
        max: times[times.len() - 1],
        repeats: times.len(),
    };
    (Ok(timing), last)
}

/// The times the error is measured at: the scene's samples and every stroboscopic point
/// `t = n/f` (`n >= 1`) up to its end (periodic shear only), sorted, without duplicates.
pub fn error_times(scene: &Scene) -> Vec<f64> {
    let mut t = scene.times().to_vec();
    let end = t.last().copied().unwrap_or(0.0);
    let f = scene.spec().flow.frequency;
    if f > 0.0 && scene.spec().flow.amplitude != 0.0 {
        let mut n = 1.0;
        while n / f <= end * (1.0 + 1e-12) {
            t.push((n / f).min(end));
            n += 1.0;
        }
    }
    t.sort_by(f64::total_cmp);
    t.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1.0));
    t
}

/// The benchmark scenes `bench/scenes/*.json` of this source tree, sorted (`quick`: the TT
/// scene only).
pub fn scene_files(quick: bool) -> Result<Vec<std::path::PathBuf>, String> {
    let dir = crate::repo_root().join("bench").join("scenes");
    let mut v: Vec<std::path::PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("cannot read {}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    v.sort();
    if quick {
        v.retain(|p| p.ends_with("tt.json"));
    }
    Ok(v)
}

/// The 1-, 5- and 15-minute load averages of the machine (`/proc/loadavg`), for the report.
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

impl Row {
    /// An empty row of ours: `method` on scene `name`, its setting filled in.
    pub fn ours(name: &str, method: &Method) -> Self {
        Row {
            scene: name.into(),
            library: "vesicle-ks".into(),
            solver: method.name().into(),
            rtol: method.tolerances().map(|t| t.0),
            dt: match method {
                Method::Rk4(r) => Some(r.dt),
                _ => None,
            },
            ..Row::default()
        }
    }
}

/// Runs one of our configurations on a scene and measures it.
pub fn our_row(
    scene: &Scene,
    name: &str,
    reference: &Reference,
    method: &Method,
    budget: Budget,
) -> Row {
    let mut row = Row::ours(name, method);
    // Repeats stop after `budget.repeats_s` (at least MIN_REPEATS), so slow configurations
    // cost a few runs only.
    let limit_s = budget.limit_s;
    let (timing, result) = time_repeated(budget.repeats_s, 25, limit_s, || scene.run_with(method));
    match (result, timing) {
        (Err(e), _) => row.failure = Some(e.to_string()),
        (Ok(_), Err(warm)) => {
            row.failure = Some(over_limit(limit_s, warm));
            row.timed_out = true;
        }
        (Ok(traj), Ok(timing)) => fill(&mut row, reference, &traj, timing),
    }
    row
}

fn fill(row: &mut Row, reference: &Reference, traj: &Trajectory, timing: Timing) {
    let (e, ef) = errors(reference, traj.samples.alpha(), traj.samples.theta());
    row.error = Some(e);
    row.error_final = Some(ef);
    row.wall_min = Some(timing.min);
    row.wall_median = Some(timing.median);
    row.wall_max = Some(timing.max);
    row.repeats = Some(timing.repeats);
    row.steps = Some(traj.stats.steps);
    row.rejected = Some(traj.stats.rejected);
    row.rhs_evals = Some(traj.stats.rhs_evals);
}

/// The fastest configuration of `library` on `scene` reaching `target` (by median wall
/// time): the point of the library's Pareto front at that error.
pub fn fastest<'a>(rows: &'a [Row], scene: &str, library: &str, target: f64) -> Option<&'a Row> {
    rows.iter()
        .filter(|r| {
            r.scene == scene
                && r.library == library
                && r.failure.is_none()
                && r.error.is_some_and(|e| e <= target)
                && r.wall_median.is_some()
        })
        .min_by(|a, b| median(a).total_cmp(&median(b)))
}

fn median(r: &Row) -> f64 {
    r.wall_median.unwrap_or(f64::INFINITY)
}

/// The configurations of `library` on `scene` that no other of its configurations beats in
/// both error and median time (its Pareto front), fastest first.
pub fn pareto_front<'a>(rows: &'a [Row], scene: &str, library: &str) -> Vec<&'a Row> {
    let ok: Vec<&Row> = rows
        .iter()
        .filter(|r| {
            r.scene == scene
                && r.library == library
                && r.failure.is_none()
                && r.error.is_some()
                && r.wall_median.is_some()
        })
        .collect();
    let err = |r: &Row| r.error.unwrap_or(f64::INFINITY);
    let mut front: Vec<&Row> = ok
        .iter()
        .copied()
        .filter(|r| {
            !ok.iter().any(|o| {
                median(o) <= median(r)
                    && err(o) <= err(r)
                    && (median(o) < median(r) || err(o) < err(r))
            })
        })
        .collect();
    front.sort_by(|a, b| median(a).total_cmp(&median(b)));
    front
}

/// How a peer's time compares with ours at one target error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// The min-max bands are disjoint and ours is faster.
    OursFaster,
    /// The bands overlap.
    Tie,
    /// The bands are disjoint and the peer is faster.
    PeerFaster,
}

/// The verdict on two rows' timings (bands `[wall_min, wall_max]`).
pub fn verdict(ours: &Row, peer: &Row) -> Option<Verdict> {
    let (ol, oh) = (ours.wall_min?, ours.wall_max.or(ours.wall_median)?);
    let (pl, ph) = (peer.wall_min?, peer.wall_max.or(peer.wall_median)?);
    Some(if oh < pl {
        Verdict::OursFaster
    } else if ph < ol {
        Verdict::PeerFaster
    } else {
        Verdict::Tie
    })
}

fn config(r: &Row) -> String {
    match (r.rtol, r.dt) {
        (Some(rt), _) => format!("{} rtol={rt:.0e}", r.solver),
        (_, Some(dt)) => format!("{} dt={dt:.0e}", r.solver),
        _ => r.solver.clone(),
    }
}

fn band(r: &Row) -> String {
    match (r.wall_min, r.wall_median, r.wall_max) {
        (Some(lo), Some(m), Some(hi)) => format!("{m:.3e} [{lo:.2e}, {hi:.2e}]"),
        (Some(lo), Some(m), None) => format!("{m:.3e} [{lo:.2e}, ?]"),
        _ => "-".into(),
    }
}

fn libraries(rows: &[Row]) -> Vec<String> {
    let mut libs: Vec<String> = Vec::new();
    for r in rows {
        if !libs.contains(&r.library) {
            libs.push(r.library.clone());
        }
    }
    libs
}

/// The markdown summary. Per scene and target error: each library's fastest configuration
/// reaching it (its Pareto point there), its median time with the min-max band and number of
/// repeats, the ratio of its median to ours (> 1: ours is faster) and the verdict (a tie
/// when the bands overlap). Then each library's Pareto front per scene, and every failed or
/// timed-out configuration with its reason.
pub fn summary(rows: &[Row], scenes: &[String]) -> String {
    let libs = libraries(rows);
    let mut s = String::new();
    for scene in scenes {
        s += &format!("\n### {scene}\n\n| target error | library | fastest configuration | error | median time [min, max] (s) | repeats | time / ours (medians) | verdict |\n|---|---|---|---|---|---|---|---|\n");
        for target in TARGETS {
            let ours = fastest(rows, scene, "vesicle-ks", target);
            for lib in &libs {
                match fastest(rows, scene, lib, target) {
                    Some(r) => {
                        let ratio = ours
                            .and_then(|o| Some(r.wall_median? / o.wall_median?))
                            .map(|x| format!("{x:.2}"))
                            .unwrap_or_else(|| "-".into());
                        let v = match ours.and_then(|o| verdict(o, r)) {
                            _ if lib == "vesicle-ks" => "-".to_string(),
                            Some(Verdict::OursFaster) => "ours faster".into(),
                            Some(Verdict::Tie) => "**tie** (bands overlap)".into(),
                            Some(Verdict::PeerFaster) => "**peer faster**".into(),
                            None => "ours none".into(),
                        };
                        s += &format!(
                            "| {target:.0e} | {lib} | {} | {:.1e} | {} | {} | {ratio} | {v} |\n",
                            config(r),
                            r.error.unwrap_or(f64::NAN),
                            band(r),
                            r.repeats.map_or("?".into(), |n| n.to_string()),
                        );
                    }
                    None => {
                        let failures = rows
                            .iter()
                            .filter(|r| {
                                &r.scene == scene && &r.library == lib && r.failure.is_some()
                            })
                            .count();
                        s += &format!("| {target:.0e} | {lib} | none reached it ({failures} configurations failed) | - | - | - | - | - |\n");
                    }
                }
            }
        }
        s += &format!("\nPareto fronts on {scene} (error against median time; each library's configurations that no other of its own beats in both):\n\n| library | front (configuration: error @ median s) |\n|---|---|\n");
        for lib in &libs {
            let front = pareto_front(rows, scene, lib);
            let cells: Vec<String> = front
                .iter()
                .map(|r| {
                    format!(
                        "{}: {:.1e} @ {:.2e}",
                        config(r),
                        r.error.unwrap_or(f64::NAN),
                        median(r)
                    )
                })
                .collect();
            s += &format!(
                "| {lib} | {} |\n",
                if cells.is_empty() {
                    "none (every configuration failed)".into()
                } else {
                    cells.join("; ")
                }
            );
        }
    }
    let failed: Vec<&Row> = rows.iter().filter(|r| r.failure.is_some()).collect();
    s += &format!(
        "\n### Failed or timed-out configurations ({})\n\n",
        failed.len()
    );
    if failed.is_empty() {
        s += "None.\n";
    } else {
        s += "| scene | library | configuration | reason |\n|---|---|---|---|\n";
        for r in failed {
            let reason = r.failure.as_deref().unwrap_or("").replace('|', "/");
            let reason: String = reason
                .lines()
                .next()
                .unwrap_or("")
                .chars()
                .take(200)
                .collect();
            s += &format!(
                "| {} | {} | {} | {reason} |\n",
                r.scene,
                r.library,
                config(r)
            );
        }
    }
    s
}

/// Colour family of a library: (darkest first) shades, and its marker. Ours are blue; each
/// peer has its own hue, so no two libraries share a colour.
pub fn family(library: &str) -> (&'static [(u8, u8, u8)], Marker) {
    // As many shades as the library has solvers (ours: 8, SciPy 4, diffrax 3, SUNDIALS and
    // numbalsoda 2), so that no two solvers of [`plot_solvers`] share a colour.
    const BLUES: &[(u8, u8, u8)] = &[
        (8, 48, 107),
        (33, 113, 181),
        (107, 174, 214),
        (0, 139, 139),
        (8, 81, 156),
        (66, 146, 198),
        (0, 96, 128),
        (100, 149, 237),
    ];
    const GREENS: &[(u8, u8, u8)] = &[(0, 109, 44), (49, 163, 84), (116, 196, 118), (0, 68, 27)];
    const ORANGES: &[(u8, u8, u8)] = &[(166, 54, 3), (230, 85, 13), (253, 141, 60)];
    const PURPLES: &[(u8, u8, u8)] = &[(84, 39, 143), (117, 107, 177), (158, 154, 200)];
    const REDS: &[(u8, u8, u8)] = &[(165, 15, 21), (222, 45, 38), (251, 106, 74)];
    const GREYS: &[(u8, u8, u8)] = &[(37, 37, 37), (99, 99, 99), (150, 150, 150)];
    match library {
        "vesicle-ks" => (BLUES, Marker::Circle),
        "scipy" => (GREENS, Marker::Square),
        "diffrax" => (ORANGES, Marker::Triangle),
        "sundials" => (PURPLES, Marker::Diamond),
        "numbalsoda" => (REDS, Marker::Cross),
        _ => (GREYS, Marker::Circle),
    }
}

fn label(lib: &str) -> String {
    if lib == "vesicle-ks" {
        "ours (vesicle-ks)".into()
    } else {
        lib.into()
    }
}

/// Log-log error against median wall time, one panel per scene: each library's Pareto front
/// in its own colour and marker, a whisker per point from the fastest to the slowest repeat.
pub fn plot(rows: &[Row], scenes: &[String]) -> Figure {
    plot_with_floor(rows, scenes, &[])
}

/// [`plot`] with each scene's reference floor (`(scene, floor)`: the truth's own error and the
/// f64 rounding of its values) drawn as a dashed grey line across the panel.
pub fn plot_with_floor(rows: &[Row], scenes: &[String], floors: &[(String, f64)]) -> Figure {
    let mut fig = Figure::new(
        "work-precision",
        "Work-precision: each library's Pareto front, max error (samples and t = n/f) against median wall time; whiskers: min-max over the repeats",
        scenes.len().clamp(1, 2),
    );
    let libs = libraries(rows);
    for scene in scenes {
        let mut panel = Panel::new(
            scene.clone(),
            "median wall time (s)",
            "max error in alpha, theta",
        )
        .log_log();
        for lib in &libs {
            let front = pareto_front(rows, scene, lib);
            if front.is_empty() {
                continue;
            }
            let (shades, marker) = family(lib);
            let (r, g, b) = shades[0];
            let x: Vec<f64> = front.iter().map(|r| median(r)).collect();
            let y: Vec<f64> = front
                .iter()
                .map(|r| r.error.unwrap_or(f64::NAN).max(1e-17))
                .collect();
            let band: Vec<(f64, f64)> = front
                .iter()
                .map(|r| {
                    (
                        r.wall_min.unwrap_or(median(r)),
                        r.wall_max.unwrap_or(median(r)),
                    )
                })
                .collect();
            let series = Series::line(label(lib), x, y)
                .rgb(r, g, b)
                .marker(marker)
                .x_band(band);
            panel = panel.with(if lib == "vesicle-ks" {
                series
            } else {
                Series {
                    style: vesicle_plot::Style::Dashed,
                    ..series
                }
            });
        }
        if let Some((_, floor)) = floors.iter().find(|(s, _)| s == scene) {
            let times: Vec<f64> = rows
                .iter()
                .filter(|r| &r.scene == scene && r.error.is_some())
                .map(median)
                .filter(|t| t.is_finite() && *t > 0.0)
                .collect();
            let (lo, hi) = times
                .iter()
                .fold((f64::INFINITY, 0.0f64), |(a, b), &t| (a.min(t), b.max(t)));
            if lo.is_finite() && hi > 0.0 {
                panel = panel.with(
                    Series::dashed(
                        "the truth's error + f64 rounding",
                        vec![lo, hi],
                        vec![floor.max(1e-17); 2],
                    )
                    .rgb(120, 120, 120),
                );
            }
        }
        fig = fig.with(panel);
    }
    fig
}

/// Every configuration of every solver, one panel per library: each of its solvers in a
/// shade of the library's colour family with its own marker, one colour per scene-free
/// solver; the scenes are the panels' rows (`scene: library`).
pub fn plot_solvers(rows: &[Row], scenes: &[String]) -> Figure {
    const MARKERS: [Marker; 5] = [
        Marker::Circle,
        Marker::Square,
        Marker::Triangle,
        Marker::Diamond,
        Marker::Cross,
    ];
    let mut fig = Figure::new(
        "work-precision-solvers",
        "Every solver configuration: max error against median wall time, one panel per scene and library family",
        2,
    );
    let libs = libraries(rows);
    for scene in scenes {
        for lib in &libs {
            let mut solvers: Vec<&str> = Vec::new();
            for r in rows
                .iter()
                .filter(|r| &r.scene == scene && &r.library == lib)
            {
                if !solvers.contains(&r.solver.as_str()) {
                    solvers.push(&r.solver);
                }
            }
            let (shades, _) = family(lib);
            let mut panel = Panel::new(
                format!("{scene}: {}", label(lib)),
                "median wall time (s)",
                "max error",
            )
            .log_log();
            for (k, solver) in solvers.iter().enumerate() {
                let mut pts: Vec<&Row> = rows
                    .iter()
                    .filter(|r| {
                        &r.scene == scene
                            && &r.library == lib
                            && r.solver == *solver
                            && r.failure.is_none()
                            && r.error.is_some()
                            && r.wall_median.is_some()
                    })
                    .collect();
                pts.sort_by(|a, b| median(a).total_cmp(&median(b)));
                let (r, g, b) = shades[k % shades.len()];
                panel = panel.with(
                    Series::line(
                        solver.to_string(),
                        pts.iter().map(|r| median(r)).collect(),
                        pts.iter()
                            .map(|r| r.error.unwrap_or(f64::NAN).max(1e-17))
                            .collect(),
                    )
                    .rgb(r, g, b)
                    .marker(MARKERS[k % MARKERS.len()]),
                );
            }
            fig = fig.with(panel);
        }
    }
    fig
}

/// Where the time goes (issue 14, item 5): on `scene`, for every solver of every library,
/// its fastest configuration reaching `target`, with its RHS evaluations, accepted and
/// rejected steps, median wall time, and the limit `RHS evaluations x rhs_cost` (our RHS,
/// measured in process: a peer's own RHS may cost more or less), and wall / limit.
pub fn time_budget(rows: &[Row], scene: &str, target: f64, rhs_cost: f64) -> String {
    let mut s = format!("\n## Where the time goes: {scene} at error {target:.0e}\n\nOur RHS costs {:.1} ns per evaluation (timed in process on the stage states of our dop853 rtol 1e-9 run, chained: `bench::rhs_cost`); the limit is RHS evaluations x that cost (a peer's own RHS may cost more or less: numba's and JAX's compiled kernels, SciPy's and SUNDIALS' Python callbacks cost far more, so their wall / limit mostly measures that). Counters: ours from the integrator; SciPy's steps and SUNDIALS' steps from one extra untimed run (no rejected count exposed); diffrax from its solver statistics; numbalsoda counts nothing, so its RHS evaluations come from one extra untimed run with a counting cfunc (steps and rejections: `?`, not exposed). `?`: not known.\n\n| library | solver | configuration | error | RHS evaluations | steps | rejected | median wall (s) | limit (s) | wall / limit |\n|---|---|---|---|---|---|---|---|---|---|\n", rhs_cost * 1e9);
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for r in rows.iter().filter(|r| r.scene == scene) {
        if !keys.contains(&(r.library.as_str(), r.solver.as_str())) {
            keys.push((&r.library, &r.solver));
        }
    }
    for (lib, solver) in keys {
        let best = rows
            .iter()
            .filter(|r| {
                r.scene == scene
                    && r.library == lib
                    && r.solver == solver
                    && r.failure.is_none()
                    && r.error.is_some_and(|e| e <= target)
            })
            .min_by(|a, b| median(a).total_cmp(&median(b)));
        let opt = |v: Option<u64>| v.map_or("?".into(), |n| n.to_string());
        match best {
            Some(r) => {
                let limit = r.rhs_evals.map(|n| n as f64 * rhs_cost);
                s += &format!(
                    "| {lib} | {solver} | {} | {:.1e} | {} | {} | {} | {:.3e} | {} | {} |\n",
                    config(r),
                    r.error.unwrap_or(f64::NAN),
                    opt(r.rhs_evals),
                    opt(r.steps),
                    opt(r.rejected),
                    median(r),
                    limit.map_or("?".into(), |l| format!("{l:.3e}")),
                    limit.map_or("?".into(), |l| format!("{:.2}", median(r) / l)),
                );
            }
            None => {
                s +=
                    &format!("| {lib} | {solver} | none reached it | - | - | - | - | - | - | - |\n")
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use vesicle_ks::scene::SceneFile;

    /// A finished row of `library` with an error and a (min, median, max) timing.
    fn row(library: &str, solver: &str, error: f64, t: (f64, f64, f64)) -> Row {
        Row {
            scene: "s".into(),
            library: library.into(),
            solver: solver.into(),
            rtol: Some(1e-6),
            error: Some(error),
            wall_min: Some(t.0),
            wall_median: Some(t.1),
            wall_max: Some(t.2),
            repeats: Some(MIN_REPEATS),
            ..Row::default()
        }
    }

    #[test]
    fn pareto_front_keeps_the_undominated_configurations_fastest_first() {
        // (error, median): b (1e-6 @ 2) is beaten by a (1e-7 @ 1) in both; c is the most
        // accurate and slowest; d failed and is never on the front.
        let rows = vec![
            row("x", "a", 1e-7, (0.9, 1.0, 1.1)),
            row("x", "b", 1e-6, (1.9, 2.0, 2.1)),
            row("x", "c", 1e-9, (2.9, 3.0, 3.1)),
            Row {
                failure: Some("failed".into()),
                ..row("x", "d", 1e-12, (0.1, 0.1, 0.1))
            },
            row("y", "e", 1e-12, (0.1, 0.1, 0.1)),
        ];
        let front: Vec<&str> = pareto_front(&rows, "s", "x")
            .iter()
            .map(|r| r.solver.as_str())
            .collect();
        assert_eq!(front, ["a", "c"]);
        // The fastest reaching 1e-8 is c (a does not reach it), by median.
        assert_eq!(fastest(&rows, "s", "x", 1e-8).unwrap().solver, "c");
    }

    #[test]
    fn a_ratio_is_a_tie_exactly_when_the_bands_overlap() {
        let ours = row("vesicle-ks", "o", 1e-7, (1.0, 1.1, 1.2));
        let slower = row("p", "p", 1e-7, (1.3, 1.5, 1.8));
        let overlapping = row("p", "p", 1e-7, (1.15, 1.3, 1.4));
        let faster = row("p", "p", 1e-7, (0.5, 0.6, 0.9));
        assert_eq!(verdict(&ours, &slower), Some(Verdict::OursFaster));
        assert_eq!(verdict(&ours, &overlapping), Some(Verdict::Tie));
        assert_eq!(verdict(&ours, &faster), Some(Verdict::PeerFaster));
        let md = summary(&[ours, overlapping], &["s".to_string()]);
        assert!(md.contains("**tie**"), "{md}");
    }

    #[test]
    fn failed_and_timed_out_configurations_are_rows_of_the_report() {
        let budget = Budget {
            limit_s: 30.0,
            repeats_s: 2.0,
        };
        let rows = vec![
            row("vesicle-ks", "o", 1e-7, (1.0, 1.1, 1.2)),
            skipped_row("s", "scipy-Radau", 1e-12, 1e-11, budget),
        ];
        let md = summary(&rows, &["s".to_string()]);
        assert!(
            md.contains("### Failed or timed-out configurations (1)"),
            "{md}"
        );
        assert!(md.contains("| s | scipy | Radau rtol=1e-12 | not run: rtol 1e-11 already exceeded the per-configuration time limit of 30 s |"), "{md}");
        assert!(rows[1].timed_out);
    }

    #[test]
    fn timing_repeats_at_least_five_times_and_a_slow_warm_up_is_not_repeated() {
        let mut calls = 0;
        let (t, _) = time_repeated(0.0, 25, f64::INFINITY, || calls += 1);
        let t = t.unwrap();
        // One warm-up plus MIN_REPEATS (a budget of 0 s stops the repeats at the minimum).
        assert_eq!((t.repeats, calls), (MIN_REPEATS, MIN_REPEATS + 1));
        assert!(t.min <= t.median && t.median <= t.max);
        let mut calls = 0;
        let (t, _) = time_repeated(1.0, 25, 0.0, || {
            calls += 1;
            std::thread::sleep(std::time::Duration::from_millis(1))
        });
        assert!(t.is_err_and(|warm| warm >= 1e-3));
        assert_eq!(calls, 1);
    }

    fn tt(frequency: f64) -> Scene {
        let path = crate::repo_root().join("bench/scenes/tt.json");
        let mut spec = SceneFile::read(&path).expect("bench/scenes/tt.json");
        spec.flow.frequency = frequency;
        Scene::new(spec).expect("valid scene")
    }

    #[test]
    fn error_times_add_the_stroboscopic_points() {
        // TT: 200 samples t_k = 100 k / 199, k = 0..199. f = 0.1: t = n/f = 10 n, n = 1..10;
        // 10 n = 100 k / 199 needs 199 | 10 n, so only n = 10 (t = 100) is a sample: 9 added.
        let t = error_times(&tt(0.1));
        assert_eq!(t.len(), 200 + 9);
        assert!(t.contains(&10.0) && t.contains(&90.0));
        // f = 0.3: t = n / 0.3, n = 1..30, a sample only where 199 n / 30 is an integer
        // (n = 30, t = 100): 29 added.
        let t = error_times(&tt(0.3));
        assert_eq!(t.len(), 200 + 29);
        assert!(t.windows(2).all(|w| w[0] < w[1]));
        assert!(t.iter().any(|&x| (x - 10.0 / 0.3).abs() < 1e-12));
    }

    #[test]
    fn every_solver_of_ours_has_its_own_shade_and_libraries_their_own_hue() {
        let (ours, _) = family("vesicle-ks");
        assert!(vesicle_ks::integrate::METHODS.len() <= ours.len());
        let firsts: Vec<_> = ["vesicle-ks", "scipy", "diffrax", "sundials", "numbalsoda"]
            .iter()
            .map(|l| family(l).0[0])
            .collect();
        for (i, a) in firsts.iter().enumerate() {
            assert!(!firsts[i + 1..].contains(a));
        }
        let mut shades = ours.to_vec();
        shades.sort();
        shades.dedup();
        assert_eq!(shades.len(), ours.len());
    }
}
