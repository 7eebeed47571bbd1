//! `vesicle` subcommands (clap). Each returns a [`Failure`] that maps to an exit code.

mod analysis;
#[cfg(feature = "reference")]
mod bench;
mod distribution;
mod figures;
mod output;
mod overrides;
mod sweep;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::path::PathBuf;

use vesicle_ks::error::{IntegrateError, SceneError};
use vesicle_ks::integrate::METHODS;
use vesicle_ks::scene::{accuracy, work, MODELS};

/// Version of the JSON documents `vesicle` writes.
pub use vesicle_sweep::SCHEMA_VERSION;

#[derive(Parser)]
#[command(
    name = "vesicle",
    version,
    about = "Generalized Keller-Skalak vesicle dynamics in shear flow"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Largest estimated work accepted, in integrator steps (default 1e8, a few minutes):
    /// every command estimates its work from its inputs and refuses more (exit 2). Global:
    /// before or after the subcommand (`vesicle --max-work 1e9 run S` or `vesicle run S
    /// --max-work 1e9`).
    #[arg(long, global = true)]
    max_work: Option<f64>,
}

#[derive(Subcommand)]
enum Command {
    /// Integrate one scene and write its trajectory as JSON.
    Run {
        /// Scene file (JSON).
        scene: PathBuf,
        #[command(flatten)]
        overrides: overrides::Overrides,
        /// Write to this file (atomically) instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Exit 1 (after writing the result) when the run gives a warning, e.g. its
        /// estimated global error exceeds 1e-2 rad of theta or 1 % of alpha.
        #[arg(long)]
        strict: bool,
        /// Skip the accuracy check (the same run at dt/2 or rtol/10, which costs 2-3x the run
        /// itself): the document's `accuracy` then says it was not run and gives no error
        /// estimate. Not with --strict, whose warnings come from that check.
        #[arg(long, conflicts_with = "strict")]
        no_check: bool,
    },
    /// Steady shear: phase (TT/TB/SW) and the TT fixed point.
    Steady {
        /// Viscosity contrast eta_in*.
        #[arg(long, allow_negative_numbers = true)]
        eta: f64,
        /// Reduced shear rate gamma*.
        #[arg(long, allow_negative_numbers = true)]
        shear: f64,
        /// Reduced volume (0.9: the paper's fits; other values in [0.6, 0.99]: the ellipsoid geometry).
        #[arg(long, default_value_t = 0.9, allow_negative_numbers = true)]
        v_star: f64,
    },
    /// Print the registry of models and integrators.
    List,
    /// Ellipsoid geometry of the shape family at a reduced volume.
    Geometry {
        /// Reduced volume V* (0.6 to 0.99).
        #[arg(long, allow_negative_numbers = true)]
        v_star: f64,
        /// A Taylor deformation on the family (0 <= alpha < alpha_max) to report axes, f2, F and S at.
        #[arg(long, allow_negative_numbers = true)]
        alpha: Option<f64>,
    },
    /// Run every golden scene with every integrator and compare with the golden data.
    Verify {
        /// Print the table as JSON instead of markdown.
        #[arg(long)]
        json: bool,
        /// Golden directory (default: this source tree's tests/golden).
        #[arg(long)]
        golden: Option<PathBuf>,
    },
    /// Golden snapshots (needs the `reference` feature and the Python environment).
    Golden {
        #[command(subcommand)]
        action: GoldenAction,
    },
    /// Benchmarks (work-precision against the peers; needs the `reference` feature).
    Bench {
        #[command(subcommand)]
        action: BenchAction,
    },
    /// Angular distribution of a noisy fixed-shape scene (ensemble or Fokker-Planck).
    Distribution(distribution::DistributionArgs),
    /// Parameter sweep into Parquet shards (resumable), or `sweep plot DIR`.
    Sweep(sweep::SweepArgs),
    /// Attractors of the stroboscopic map and their basins over initial angles (JSON).
    Attractors {
        #[command(flatten)]
        scene: analysis::SceneOverrides,
        /// Number of initial angles theta_int/pi = -0.5 + k/N.
        #[arg(long, default_value_t = 64)]
        initial_thetas: usize,
        /// Initial alpha (default: the scene's initial.alpha, else the rest shape).
        #[arg(long)]
        initial_alpha: Option<f64>,
        /// Cap on the shear periods per initial condition.
        #[arg(long, default_value_t = 4000)]
        periods: usize,
    },
    /// Fixed points of the stroboscopic map (stable and saddles) by Newton, with Floquet multipliers (JSON).
    StrobeFixedPoints {
        #[command(flatten)]
        scene: analysis::SceneOverrides,
        /// Number of seed angles for the multi-start Newton search.
        #[arg(long, default_value_t = 48)]
        seeds: usize,
    },
    /// Rotation number: pi-rotations of theta per shear period (negative = clockwise) (JSON).
    RotationNumber {
        #[command(flatten)]
        scene: analysis::SceneOverrides,
        /// Periods discarded as transient.
        #[arg(long, default_value_t = 200)]
        transient_periods: usize,
        /// Periods measured.
        #[arg(long, default_value_t = 1000)]
        periods: usize,
    },
    /// Where the second limit cycle (around theta = -pi/2, zero mean shear) stops being an attractor: the first destabilising bifurcation along its branch in decreasing f, with its type (JSON).
    Fold {
        /// Viscosity contrast eta_in*.
        #[arg(long)]
        eta: f64,
        /// Shear amplitude gamma_0*.
        #[arg(long)]
        amplitude: f64,
        /// Arclength bracket (in ln f*) to which each event is located.
        #[arg(long, default_value_t = 1e-5)]
        precision: f64,
    },
    /// Every bifurcation along the branches of the stable cycles found at --from, continued to --to (pseudo-arclength in ln f; JSON).
    Bifurcations {
        /// Viscosity contrast eta_in*.
        #[arg(long)]
        eta: f64,
        /// Shear amplitude gamma_0*.
        #[arg(long)]
        amplitude: f64,
        /// Mean shear rate gamma_m* (0: the symmetric half-period map is used for symmetric cycles).
        #[arg(long, default_value_t = 0.0)]
        mean: f64,
        /// Starting frequency (default: the first of 0.25, 0.5, 1, 2 with a second limit cycle at zero mean shear, else 0.25).
        #[arg(long)]
        from: Option<f64>,
        /// Final frequency.
        #[arg(long, default_value_t = 1e-3)]
        to: f64,
    },
    /// Compute one figure of the paper and write NAME.png, .svg and .json (see `vesicle reproduce`).
    Figure {
        /// Figure name: 2c, 3a, 3b, 4a, 4b, 4c, 5a, 5bc, 5de, 6, 7, 8, 9, 10, 11, 12, 13.
        name: String,
        /// Output folder.
        #[arg(long, default_value = "figures")]
        out: PathBuf,
        /// Figures 12-13: fewer trajectories and a shorter chi range (for a quick look).
        #[arg(long)]
        quick: bool,
    },
    /// Every figure of Secs. III-VII and report.md with the claims table.
    Reproduce {
        /// Output folder.
        #[arg(long, default_value = "reproduce")]
        out: PathBuf,
    },
    /// Steady-flow phase boundaries eta_TT-end and eta_TB-start at one shear rate, by bisection (JSON).
    SteadyBoundaries {
        /// Reduced shear rate gamma*.
        #[arg(long)]
        shear: f64,
        /// Bisection bracket half-width on eta_in*.
        #[arg(long, default_value_t = 1e-3)]
        precision: f64,
    },
}

#[derive(Subcommand)]
enum BenchAction {
    /// Error against time for ours and every peer on the benchmark scenes.
    WorkPrecision {
        /// One scene at three tolerances (for CI; checks the table is computed).
        #[arg(long)]
        quick: bool,
        /// Output directory.
        #[arg(long, default_value = "bench/results")]
        out: PathBuf,
    },
    /// Overhead of our explicit methods: wall time against RHS evaluations x one RHS on the
    /// run's own stage states, every configuration of the full ladder on the four bench scenes
    /// (no peers, no Python; writes overhead.md/.json).
    Overhead {
        /// Output directory.
        #[arg(long, default_value = "bench/results")]
        out: PathBuf,
    },
    /// The batch target: initial angles of the TT scene at dop853 rtol 1e-8, ours one by one
    /// and in lane groups on 1 and 2 threads against numbalsoda's DOP853 loop (needs the
    /// `reference` feature and `bash ci/setup-bench.sh`; writes batch.md/.json).
    Batch {
        /// Initial angles.
        #[arg(long, default_value_t = 1000)]
        starts: usize,
        /// Output directory.
        #[arg(long, default_value = "bench/results")]
        out: PathBuf,
    },
    /// Width at chi = 1000, f = 0.1 (Jeffery) to 3 digits: Fokker-Planck against the ensemble,
    /// side by side, and the ensemble's throughput on 1 and 2 threads (writes noise.md/.json).
    Noise {
        /// Ensemble size of the measured run (the 3-digit cost is extrapolated from it).
        #[arg(long, default_value_t = 4000)]
        trajectories: usize,
        /// Shear periods per path.
        #[arg(long, default_value_t = 100)]
        periods: usize,
        /// Output directory.
        #[arg(long, default_value = "bench/results")]
        out: PathBuf,
    },
}

#[derive(Subcommand)]
enum GoldenAction {
    /// Regenerate golden files from SciPy and diffrax (all golden scenes, or the given ones).
    Regenerate {
        /// Golden scene files (default: every file in tests/golden/scenes).
        scenes: Vec<PathBuf>,
        /// Golden directory (default: this source tree's tests/golden).
        #[arg(long)]
        golden: Option<PathBuf>,
    },
    /// Compute the extended-precision truth of every golden scene (or of the named ones) into
    /// tests/golden/truth/NAME.json: 128 and 192 bits, Gragg-Bulirsch-Stoer, self-checked;
    /// with the reference feature also grades diffrax Dopri8 against it.
    Truth {
        /// Scene names (default: every golden scene).
        scenes: Vec<String>,
        /// Golden directory (default: this source tree's tests/golden).
        #[arg(long)]
        golden: Option<PathBuf>,
    },
    /// Regenerate the analysis goldens (tests/golden/analysis/analysis.json) from the
    /// independent Python analysis reference, for the points of tests/golden/analysis/spec.json.
    RegenerateAnalysis {
        /// Golden directory (default: this source tree's tests/golden).
        #[arg(long)]
        golden: Option<PathBuf>,
    },
}

/// A failed command: its message and exit code.
pub struct Failure {
    code: i32,
    message: String,
}

impl From<SceneError> for Failure {
    fn from(e: SceneError) -> Self {
        Failure {
            code: 2,
            message: e.to_string(),
        }
    }
}

impl From<IntegrateError> for Failure {
    fn from(e: IntegrateError) -> Self {
        let code = if matches!(e, IntegrateError::InvalidSetting { .. }) {
            2
        } else {
            1
        };
        Failure {
            code,
            message: e.to_string(),
        }
    }
}

impl From<vesicle_harness::output::OutputError> for Failure {
    fn from(e: vesicle_harness::output::OutputError) -> Self {
        use vesicle_harness::output::OutputError;
        let code = match e {
            OutputError::Refused { .. } => 2,
            OutputError::Io { .. } => 1,
        };
        Failure {
            code,
            message: e.to_string(),
        }
    }
}

/// Work over the limit is refused before it starts (exit 2).
impl From<vesicle_ks::scene::work::WorkExceeded> for Failure {
    fn from(e: vesicle_ks::scene::work::WorkExceeded) -> Self {
        Failure::invalid(e.to_string())
    }
}

/// A golden directory or file that is missing, corrupt, tampered with or stale is invalid
/// input (exit 2); rows that fail the comparison are exit 1.
impl From<vesicle_harness::verify::golden::GoldenError> for Failure {
    fn from(e: vesicle_harness::verify::golden::GoldenError) -> Self {
        Failure::invalid(e.to_string())
    }
}

impl Failure {
    fn invalid(message: impl Into<String>) -> Self {
        Failure {
            code: 2,
            message: message.into(),
        }
    }
    fn io(message: impl std::fmt::Display) -> Self {
        Failure {
            code: 1,
            message: message.to_string(),
        }
    }
}

/// Every option that takes a value also takes a negative number, so `--amplitude -1` reaches
/// the option's own range check (one message style for every numeric flag) instead of
/// clap's "unexpected argument '-1'".
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| {
        if a.get_action().takes_values() {
            a.allow_negative_numbers(true)
        } else {
            a
        }
    })
    .mut_subcommands(negative_numbers)
}

/// Why [`parse_args`] refused an argument list; its `Display` is the message `vesicle` prints.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ArgsError {
    /// clap refused the arguments (or they ask for help or the version, which `vesicle`
    /// prints instead of running: [`clap::Error::use_stderr`] tells them apart).
    #[error("{0}")]
    Clap(#[from] clap::Error),
    /// The global `--max-work` is out of its range.
    #[error("{0}")]
    WorkLimit(String),
}

/// Parses an argument list (without the program name) as `vesicle` does, and checks the
/// global `--max-work`, without running anything: `Ok` for a command `vesicle` would start,
/// `Err` with the message it would print (help and version requests included). For the fuzz
/// target of the argument layer.
pub fn parse_args<I>(args: I) -> Result<(), ArgsError>
where
    I: IntoIterator<Item = std::ffi::OsString>,
{
    let argv = std::iter::once(std::ffi::OsString::from("vesicle")).chain(args);
    let cli = negative_numbers(Cli::command())
        .try_get_matches_from(argv)
        .and_then(|m| Cli::from_arg_matches(&m))?;
    work_limit(cli.max_work)
        .map(|_| ())
        .map_err(|f| ArgsError::WorkLimit(f.message))
}

/// Parses the command line, runs it, and returns the exit code.
pub fn main() -> i32 {
    vesicle_harness::output::install_signal_cleanup();
    let parsed = negative_numbers(Cli::command())
        .try_get_matches()
        .and_then(|m| Cli::from_arg_matches(&m));
    let cli = match parsed {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            // Help on a closed stdout is still a failure to do what was asked.
            let code = match (e.print(), code) {
                (Err(_), 0) => 1,
                _ => code,
            };
            return code;
        }
    };
    let limit = match work_limit(cli.max_work) {
        Ok(l) => l,
        Err(f) => {
            vesicle_harness::output::note(&format!("error: {}", f.message));
            return f.code;
        }
    };
    match dispatch(cli.command, limit) {
        Ok(()) => 0,
        Err(f) => {
            vesicle_harness::output::note(&format!("error: {}", f.message));
            f.code
        }
    }
}

#[cfg(feature = "reference")]
fn regenerate(scenes: Vec<PathBuf>, golden: Option<PathBuf>) -> Result<(), Failure> {
    use vesicle_harness::reference::ReferenceError;
    let dir = golden.unwrap_or_else(vesicle_harness::verify::golden::default_dir);
    let written =
        vesicle_harness::reference::regenerate::regenerate(&dir, &scenes).map_err(|e| match e {
            ReferenceError::MissingEnvironment { .. } => Failure::invalid(e.to_string()),
            other => Failure::io(other.to_string()),
        })?;
    for p in &written {
        vesicle_harness::output::note(&format!("wrote {}", p.display()));
    }
    // a regenerated golden makes its truth file stale: write the truth of the same scenes
    let names: Vec<String> = written
        .iter()
        .filter_map(|p| p.file_stem().and_then(|s| s.to_str()).map(String::from))
        .collect();
    golden_truth(names, Some(dir))
}

/// `vesicle golden truth`: the truth files, diffrax graded through the bridge when it is built.
fn golden_truth(scenes: Vec<String>, golden: Option<PathBuf>) -> Result<(), Failure> {
    use vesicle_harness::truth::{regenerate, TruthFileError};
    let dir = golden.unwrap_or_else(vesicle_harness::verify::golden::default_dir);
    let (written, skipped) =
        regenerate(&dir, &scenes, cross_check_grader().as_deref()).map_err(|e| match e {
            TruthFileError::Golden(g) => Failure::from(g),
            other => Failure::io(other.to_string()),
        })?;
    for p in written {
        vesicle_harness::output::note(&format!("wrote {}", p.display()));
    }
    for (name, why) in skipped {
        vesicle_harness::output::note(&format!("skipped {name}: {why}"));
    }
    Ok(())
}

type BoxedGrader = Box<
    dyn Fn(
            &vesicle_ks::scene::Scene,
            &vesicle_harness::verify::golden::Golden,
            &[f64],
        ) -> Result<(vesicle_ks::Samples, String, String, f64, f64), String>
        + Sync,
>;

/// The golden's cross-check solver (diffrax Dopri8 at the golden's tolerances) at the truth's
/// times, through the Python bridge.
#[cfg(feature = "reference")]
fn cross_check_grader() -> Option<BoxedGrader> {
    Some(Box::new(|scene, g, times| {
        let cc = &g.cross_check;
        vesicle_harness::reference::solve(
            scene.spec(),
            &g.name,
            &cc.library,
            &cc.solver,
            cc.rtol,
            cc.atol,
            times,
        )
        .map(|sol| {
            (
                sol.samples,
                cc.library.clone(),
                cc.solver.clone(),
                cc.rtol,
                cc.atol,
            )
        })
        .map_err(|e| e.to_string())
    }))
}

#[cfg(not(feature = "reference"))]
fn cross_check_grader() -> Option<BoxedGrader> {
    vesicle_harness::output::note(
        "golden truth: built without the reference feature, so diffrax is not graded (the golden's SciPy data are)",
    );
    None
}

#[cfg(feature = "reference")]
fn regenerate_analysis(golden: Option<PathBuf>) -> Result<(), Failure> {
    use vesicle_harness::reference::ReferenceError;
    let dir = golden.unwrap_or_else(vesicle_harness::verify::golden::default_dir);
    let written = vesicle_harness::reference::analysis::regenerate(&dir).map_err(|e| match e {
        ReferenceError::MissingEnvironment { .. } => Failure::invalid(e.to_string()),
        other => Failure::io(other.to_string()),
    })?;
    eprintln!("wrote {}", written.display());
    Ok(())
}

#[cfg(not(feature = "reference"))]
fn regenerate_analysis(_golden: Option<PathBuf>) -> Result<(), Failure> {
    Err(Failure::invalid("`golden regenerate-analysis` needs the Python bridge: build with `cargo run --release --features vesicle-cli/reference -- golden regenerate-analysis` after `bash ci/setup-python.sh`"))
}

#[cfg(feature = "reference")]
fn work_precision(quick: bool, out: PathBuf) -> Result<(), Failure> {
    bench::work_precision(bench::Options { quick, out })
}

#[cfg(not(feature = "reference"))]
fn work_precision(_quick: bool, _out: PathBuf) -> Result<(), Failure> {
    Err(Failure::invalid("`bench work-precision` runs the peers through the Python bridge: `bash ci/setup-bench.sh`, then `cargo run --release --features vesicle-cli/reference -- bench work-precision`"))
}

/// `vesicle bench overhead`: runs [`vesicle_harness::bench::overhead::run`] on the bench
/// scenes over the full ladder, prints the Markdown and writes `overhead.md` and
/// `overhead.json` into `out`.
fn bench_overhead(out: &std::path::Path) -> Result<(), Failure> {
    use vesicle_harness::bench::{self, overhead};
    let scenes = bench::scene_files(false)
        .map_err(Failure::io)?
        .iter()
        .map(|p| {
            let name = p.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
            Ok((name.to_string(), vesicle_ks::scene::SceneFile::read(p)?))
        })
        .collect::<Result<Vec<_>, Failure>>()?;
    let budget = bench::Budget {
        limit_s: 30.0,
        repeats_s: 2.0,
    };
    let r = overhead::run(&scenes, &vesicle_ks::integrate::Ladder::BENCH, budget)
        .map_err(Failure::io)?;
    write_report(out, "overhead", &r.markdown(), &r)
}

/// `vesicle bench batch`: [`bench::batch_report`] against numbalsoda's DOP853 loop; prints the
/// Markdown and writes `batch.md` and `batch.json` into `out`.
#[cfg(feature = "reference")]
fn bench_batch(starts: usize, out: &std::path::Path) -> Result<(), Failure> {
    if !(1..=1_000_000).contains(&starts) {
        return Err(Failure::invalid(format!(
            "invalid --starts {starts}: allowed 1 <= starts <= 1e6"
        )));
    }
    let r = bench::batch_report(starts, &["numbalsoda-DOP853"], true)?;
    write_report(out, "batch", &r.markdown(), &r)
}

#[cfg(not(feature = "reference"))]
fn bench_batch(_starts: usize, _out: &std::path::Path) -> Result<(), Failure> {
    Err(Failure::invalid("`bench batch` runs numbalsoda's loop through the Python bridge: `bash ci/setup-bench.sh`, then `cargo run --release --features vesicle-cli/reference -- bench batch`"))
}

/// `vesicle bench noise`: runs [`vesicle_harness::bench::noise::run`], prints the Markdown and
/// writes `noise.md` and `noise.json` into `out`.
fn bench_noise(trajectories: usize, periods: usize, out: &std::path::Path) -> Result<(), Failure> {
    if !(2..=10_000_000).contains(&trajectories) || !(1..=100_000).contains(&periods) {
        return Err(Failure::invalid(format!(
            "invalid --trajectories {trajectories} / --periods {periods}: allowed 2 <= trajectories <= 1e7, 1 <= periods <= 1e5"
        )));
    }
    let r = vesicle_harness::bench::noise::run(vesicle_harness::bench::noise::NoiseBenchOptions {
        trajectories,
        periods,
    })
    .map_err(Failure::io)?;
    write_report(out, "noise", &r.markdown(), &r)
}

/// A bench report: prints `md`, and writes `STEM.md` and `STEM.json` (`report`) into `out`.
fn write_report(
    out: &std::path::Path,
    stem: &str,
    md: &str,
    report: &impl serde::Serialize,
) -> Result<(), Failure> {
    output::write_stdout(md)?;
    std::fs::create_dir_all(out)
        .map_err(|e| Failure::io(format!("cannot create {}: {e}", out.display())))?;
    output::write_file(&out.join(format!("{stem}.md")), md.as_bytes())?;
    output::write_file(
        &out.join(format!("{stem}.json")),
        serde_json::to_string_pretty(report)
            .unwrap_or_default()
            .as_bytes(),
    )
}

#[cfg(not(feature = "reference"))]
fn regenerate(_scenes: Vec<PathBuf>, _golden: Option<PathBuf>) -> Result<(), Failure> {
    Err(Failure::invalid("`golden regenerate` needs the Python bridge: build with `cargo run --release --features vesicle-cli/reference -- golden regenerate` after `bash ci/setup-python.sh`"))
}

/// `--max-work` (at least one step, finite), or [`work::DEFAULT_MAX_WORK`].
fn work_limit(max_work: Option<f64>) -> Result<f64, Failure> {
    match max_work {
        None => Ok(work::DEFAULT_MAX_WORK),
        Some(w) if w.is_finite() && w >= 1.0 => Ok(w),
        Some(w) => Err(Failure::invalid(format!(
            "invalid --max-work = {}: allowed 1 <= max-work (finite, in integrator steps)",
            vesicle_ks::error::short(w)
        ))),
    }
}

fn dispatch(command: Command, limit: f64) -> Result<(), Failure> {
    match command {
        Command::Run {
            scene,
            overrides,
            out,
            strict,
            no_check,
        } => {
            output::check_out(out.as_deref())?;
            let scene = overrides.scene(&scene)?;
            // The run and its accuracy check (the same run at dt/2 or rtol/10).
            accuracy::check_work(&scene, limit, !no_check)?;
            let end = scene.times().last().copied().unwrap_or(0.0);
            let traj = vesicle_harness::progress::clocked(end, "run", |clock| {
                scene.run_clocked(scene.method(), clock)
            })
            .map_err(|e| {
                let hint = accuracy::instability_hint(&scene, &e);
                let mut f = Failure::from(e);
                if let Some(h) = hint {
                    f.message = format!("{}; {h}", f.message);
                }
                f
            })?;
            let acc = if no_check {
                accuracy::Accuracy::not_run()
            } else {
                vesicle_harness::progress::clocked(end, "accuracy check", |clock| {
                    accuracy::estimate_with(&scene, &traj, |m| scene.run_clocked(m, clock))
                })
            };
            for w in &acc.warnings {
                vesicle_harness::output::note(&format!("warning: {w}"));
            }
            let doc = output::run_document(&scene, &traj, &acc);
            output::write_json(&doc, out.as_deref())?;
            if strict && !acc.warnings.is_empty() {
                return Err(Failure::io(format!(
                    "--strict: the run gave {} warning(s) (the result was written)",
                    acc.warnings.len()
                )));
            }
            Ok(())
        }
        Command::Steady { eta, shear, v_star } => {
            // the document checks the ranges (one message for the CLI and Python) and the work
            let doc = vesicle_sweep::documents::steady(eta, shear, v_star, limit)?;
            output::write_json(&doc, None)
        }
        Command::Verify { json, golden } => {
            let dir = golden.unwrap_or_else(vesicle_harness::verify::golden::default_dir);
            let methods = vesicle_harness::verify::verify_methods();
            let rows = vesicle_harness::verify::verify(&dir, &methods)?;
            let dense = vesicle_harness::verify::verify_dense(&dir, &methods)?;
            let analysis = vesicle_harness::verify::analysis::rows(&dir)?;
            let truth_pairs: Vec<_> = vesicle_harness::verify::load_all(&dir)?
                .into_iter()
                .filter_map(|(scene, g, t)| t.map(|t| (scene, g, t)))
                .collect();
            let references = vesicle_harness::verify::truth::reference_rows(
                &truth_pairs
                    .iter()
                    .map(|(_, g, t)| (g.clone(), t.clone()))
                    .collect::<Vec<_>>(),
            );
            let order = truth_pairs
                .iter()
                .find(|(_, g, _)| g.name == "tt-f0.1")
                .map(|(scene, g, t)| vesicle_harness::verify::order::rows(scene, &g.name, t))
                .unwrap_or_default();
            let graded = rows.iter().filter(|r| r.truth.is_some()).count();
            let truth_failed = rows
                .iter()
                .filter_map(|r| r.truth.as_ref())
                .chain(references.iter().map(|r| &r.error))
                .filter(|e| !e.outcome.ok())
                .count();
            let order_failed =
                order.iter().filter(|r| !r.outcome.ok()).count() + usize::from(order.is_empty());
            let conformance = vesicle_harness::conformance::run_pack();
            // a budget exceeded fails verify; a method that cannot finish a problem (an explicit
            // pair on a stiff one, at its step limit) is reported with its numbers, not failed
            let conformance_failed = conformance
                .rows
                .iter()
                .filter(|r| r.verdict == vesicle_harness::conformance::Verdict::Fail)
                .count();
            let failed = rows.iter().filter(|r| !r.outcome.ok()).count();
            let dense_failed = dense.iter().filter(|r| !r.outcome.ok()).count();
            let analysis_failed = analysis.iter().filter(|r| !r.outcome.ok()).count();
            if json {
                output::write_json(
                    &serde_json::json!({"schema_version": SCHEMA_VERSION, "rows": rows, "failed": failed,
                        "truth_references": references, "truth_failed": truth_failed,
                        "order_rows": order, "order_failed": order_failed,
                        "conformance": conformance, "conformance_failed": conformance_failed,
                        "dense_rows": dense, "dense_failed": dense_failed,
                        "analysis_rows": analysis, "analysis_failed": analysis_failed}),
                    None,
                )?;
            } else {
                output::write_stdout(&format!(
                    "{}\n{} rows, {} failed\n\n## Dense output against the golden trajectories\n\nEvery sample evaluated on the continuous extension (`\"output\": {{\"mode\": \"dense\"}}`), not landed on.\n\n{}\n{} rows, {} failed\n\n## Analyses against the independent reference\n\n{}",
                    vesicle_harness::verify::markdown(&rows),
                    rows.len(),
                    failed,
                    vesicle_harness::verify::markdown(&dense),
                    dense.len(),
                    dense_failed,
                    vesicle_harness::verify::analysis::markdown(&analysis),
                ))?;
                output::write_stdout(&format!(
                    "\n## True errors against the extended-precision truth\n\nEvery integrator at the verify settings and both double-precision references, against tests/golden/truth (128 and 192 bits, Gragg-Bulirsch-Stoer; budget = the method's own tolerance budget + the truth's self-check, no reference error in it). {graded} integrator rows and {} reference rows graded; scenes without a truth file are not graded.\n\n{}\n{truth_failed} true-error rows failed\n\n## Convergence order against the truth\n\n{}\n{order_failed} order rows failed\n\n## Conformance: DETEST and stiff test problems\n\n{}\n{conformance_failed} conformance rows over budget\n",
                    references.len(),
                    vesicle_harness::verify::truth::markdown(&rows, &references),
                    vesicle_harness::verify::order::markdown(&order),
                    vesicle_harness::conformance::render_table(&conformance),
                ))?;
            }
            if failed
                + dense_failed
                + analysis_failed
                + truth_failed
                + order_failed
                + conformance_failed
                > 0
            {
                return Err(Failure::io(format!(
                    "{failed} trajectory, {dense_failed} dense-output, {analysis_failed} analysis, {truth_failed} true-error, {order_failed} convergence-order and {conformance_failed} conformance verify rows failed"
                )));
            }
            Ok(())
        }
        Command::Golden {
            action: GoldenAction::Regenerate { scenes, golden },
        } => regenerate(scenes, golden),
        Command::Golden {
            action: GoldenAction::RegenerateAnalysis { golden },
        } => regenerate_analysis(golden),
        Command::Golden {
            action: GoldenAction::Truth { scenes, golden },
        } => golden_truth(scenes, golden),
        Command::Geometry { v_star, alpha } => {
            let report = vesicle_ks::model::geometry::geometry_report(v_star, alpha)
                .map_err(|e| Failure::invalid(format!("invalid geometry request: {e}")))?;
            output::write_json(&serde_json::to_value(report).expect("serialisable"), None)
        }
        Command::Bench {
            action: BenchAction::WorkPrecision { quick, out },
        } => work_precision(quick, out),
        Command::Bench {
            action: BenchAction::Overhead { out },
        } => bench_overhead(&out),
        Command::Bench {
            action: BenchAction::Batch { starts, out },
        } => bench_batch(starts, &out),
        Command::Bench {
            action:
                BenchAction::Noise {
                    trajectories,
                    periods,
                    out,
                },
        } => bench_noise(trajectories, periods, &out),
        Command::Distribution(args) => distribution::run(args, limit),
        Command::Sweep(args) => sweep::run(args),
        Command::Attractors {
            scene,
            initial_thetas,
            initial_alpha,
            periods,
        } => analysis::attractors(&scene, initial_thetas, initial_alpha, periods, limit),
        Command::StrobeFixedPoints { scene, seeds } => analysis::fixed_points(&scene, seeds, limit),
        Command::RotationNumber {
            scene,
            transient_periods,
            periods,
        } => analysis::rotation(&scene, transient_periods, periods, limit),
        Command::Fold {
            eta,
            amplitude,
            precision,
        } => analysis::fold(eta, amplitude, precision, limit),
        Command::Bifurcations {
            eta,
            amplitude,
            mean,
            from,
            to,
        } => analysis::bifurcations(eta, amplitude, mean, from, to),
        Command::SteadyBoundaries { shear, precision } => {
            analysis::steady_boundaries(shear, precision, limit)
        }
        Command::Figure { name, out, quick } => figures::figure(&name, &out, quick),
        Command::Reproduce { out } => {
            figures::check_folder(&out)?;
            std::fs::create_dir_all(&out)
                .map_err(|e| Failure::io(format!("cannot create {}: {e}", out.display())))?;
            figures::reproduce(&out)
        }
        Command::List => {
            let doc = serde_json::json!({ "models": MODELS, "integrators": METHODS });
            output::write_json(&doc, None)
        }
    }
}
