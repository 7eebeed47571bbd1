//! The analysis documents: attractors and their basins, fixed points of the stroboscopic map,
//! the rotation number, the fold frequency of the second cycle and the angular distribution.
//! Each is the JSON document the matching `vesicle` subcommand prints, with its provenance
//! (`scene_hash`, `integrator`). The kernel computes; this module only checks the arguments,
//! picks the kernel call for the scene's model and assembles the document.

use serde_json::{json, Value};
use vesicle_harness::progress::bar as progress;
use vesicle_harness::provenance::{integrator_doc, SceneHash};
use vesicle_ks::analysis::attractors::{
    find_attractors, find_attractors_each, initial_angles, initial_state, AttractorOptions,
};
use vesicle_ks::analysis::bifurcation::{cycle_options, second_cycle_bifurcation};
use vesicle_ks::analysis::continuation::ContinuationOptions;
use vesicle_ks::analysis::ensemble::{self, InitialDistribution};
use vesicle_ks::analysis::fixed_points::{find_fixed_points, SearchOptions};
use vesicle_ks::analysis::mean_shear;
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::analysis::{default_method, steady};
use vesicle_ks::analysis::{distribution as dist, fokker_planck};
use vesicle_ks::error::{IntegrateError, SceneError};
use vesicle_ks::integrate::Method;
use vesicle_ks::model::{EllipsoidFamily, PaperFitV09, ShapeFunctions, ShearProtocol, Viscosities};
use vesicle_ks::scene::work::{self, WorkExceeded};
use vesicle_ks::scene::Scene;
use vesicle_ks::settings::{ETA_IN, STEADY_SHEAR};

/// Version of the JSON documents (the `schema_version` field the CLI writes).
pub const SCHEMA_VERSION: u32 = 1;

/// Why a document could not be made.
#[derive(Debug, Clone, PartialEq)]
pub enum DocError {
    /// An argument out of its range, or a scene the analysis does not apply to (the CLI's
    /// exit code 2; the message names the option and the allowed range).
    Invalid(String),
    /// An invalid scene (its noise block, for the distribution).
    Scene(SceneError),
    /// A numerical failure (the CLI's exit code 1, unless an invalid integrator setting).
    Integrate(IntegrateError),
    /// The estimated work exceeds the caller's bound (the CLI's exit code 2): every document
    /// estimates its work from its inputs before it starts ([`vesicle_ks::scene::work`]).
    Work(WorkExceeded),
}

impl std::fmt::Display for DocError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DocError::Invalid(m) => f.write_str(m),
            DocError::Scene(e) => e.fmt(f),
            DocError::Integrate(e) => e.fmt(f),
            DocError::Work(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for DocError {}

impl From<SceneError> for DocError {
    fn from(e: SceneError) -> Self {
        DocError::Scene(e)
    }
}

impl From<WorkExceeded> for DocError {
    fn from(e: WorkExceeded) -> Self {
        DocError::Work(e)
    }
}

impl From<IntegrateError> for DocError {
    fn from(e: IntegrateError) -> Self {
        DocError::Integrate(e)
    }
}

fn invalid(message: String) -> DocError {
    DocError::Invalid(message)
}

/// Allowed shear periods of `attractor`, `attractors` and `rotation-number` (`--periods`).
pub const PERIODS: std::ops::RangeInclusive<usize> = 1..=10_000_000;
/// Allowed discarded periods of `rotation-number` (`--transient-periods`).
pub const TRANSIENT_PERIODS: std::ops::RangeInclusive<usize> = 0..=10_000_000;
/// Allowed initial angles of `attractors` (`--initial-thetas`).
pub const INITIAL_THETAS: std::ops::RangeInclusive<usize> = 1..=100_000;
/// Allowed location precision in ln f of `fold` (`--precision`).
pub const FOLD_PRECISION: std::ops::RangeInclusive<f64> = 1e-10..=0.1;
/// Allowed bins of `distribution` (`--bins`).
pub const DIST_BINS: std::ops::RangeInclusive<usize> = 2..=100_000;
/// Allowed whole periods of `distribution` (`--periods`; 0 only with phase 0.5).
pub const DIST_PERIODS: std::ops::RangeInclusive<u64> = 0..=1_000_000;

/// Fails unless the scene's shear is periodic (`flow.amplitude > 0` and `flow.frequency > 0`):
/// the stroboscopic analyses need a period.
pub fn require_periodic(scene: &Scene) -> Result<(), DocError> {
    match scene.spec().shear().period() {
        Some(_) => Ok(()),
        None => Err(invalid(
            "this analysis needs periodic shear: flow.amplitude > 0 and flow.frequency > 0".into(),
        )),
    }
}

/// Adds the provenance of a scene-based document: its scene hash and integrator block.
fn with_provenance(mut doc: Value, scene: &Scene) -> Value {
    if let Some(obj) = doc.as_object_mut() {
        obj.insert("scene_hash".into(), scene.spec().hash().into());
        obj.insert("integrator".into(), integrator_doc(scene.method()));
    }
    doc
}

/// `vesicle steady --eta ETA --shear SHEAR --v-star V`: the steady-shear phase and TT fixed
/// point ([`steady::report`]) of the paper-fit vesicle (`v_star` 0.9) or of the ellipsoid
/// family at `v_star` (0.6 to 0.99), refused when its estimated work (a transient of
/// `300/shear + 300`) exceeds `limit` integrator steps.
pub fn steady(eta: f64, shear: f64, v_star: f64, limit: f64) -> Result<Value, DocError> {
    if !ETA_IN.contains(eta) {
        return Err(invalid(format!(
            "invalid eta = {}: allowed 0 < eta <= 1e6",
            vesicle_ks::error::short(eta)
        )));
    }
    if !STEADY_SHEAR.contains(shear) {
        return Err(invalid(format!(
            "invalid shear = {}: allowed {}",
            vesicle_ks::error::short(shear),
            STEADY_SHEAR.allowed
        )));
    }
    let v = Viscosities {
        eta_in: eta,
        eta_mb: 0.0,
    };
    let what = format!(
        "`steady` at shear {} (a transient of 300/shear + 300)",
        vesicle_ks::error::short(shear)
    );
    if v_star == PaperFitV09::REDUCED_VOLUME {
        work::check(work::steady(&PaperFitV09, v, shear), limit, what)?;
        Ok(steady::report(&PaperFitV09, v, shear)?)
    } else {
        let shape = EllipsoidFamily::cached(v_star)
            .map_err(|e| invalid(format!("invalid v_star = {v_star}: {e}")))?;
        work::check(work::steady(&shape, v, shear), limit, what)?;
        Ok(steady::report(&shape, v, shear)?)
    }
}

/// Checks the inputs of [`attractors`] and returns the start alpha (NaN for a fixed shape):
/// the counts' ranges, periodic shear, and `initial_alpha` within the scene's own shape
/// bounds. Callers that bound the work first run this, so an invalid input is named as such.
pub fn attractor_inputs(
    scene: &Scene,
    initial_thetas: usize,
    initial_alpha: Option<f64>,
    periods: usize,
) -> Result<f64, DocError> {
    if !INITIAL_THETAS.contains(&initial_thetas) {
        return Err(invalid(format!(
            "invalid --initial-thetas = {initial_thetas}: allowed 1..=100000"
        )));
    }
    if !PERIODS.contains(&periods) {
        return Err(invalid(format!(
            "invalid --periods = {periods}: allowed 1..=10000000"
        )));
    }
    require_periodic(scene)?;
    // Bounds from the scene's own shape functions (a V* = 0.85 scene has alpha_max 0.437,
    // not the paper fit's 0.356); a rigid or Jeffery scene has no alpha to start from.
    Ok(match (scene.shape_bounds(), initial_alpha) {
        (None, Some(a)) => {
            return Err(invalid(format!(
                "invalid --initial-alpha = {}: allowed only for a deformable vesicle (this scene's shape fixes alpha)",
                vesicle_ks::error::short(a)
            )))
        }
        (None, None) => f64::NAN, // unused: the state is theta alone
        (Some((alpha_max, _)), Some(a)) => {
            if !(a.is_finite() && a > 0.0 && a < alpha_max) {
                return Err(invalid(format!(
                    "invalid --initial-alpha = {}: allowed 0 < alpha < alpha_max = {alpha_max}",
                    vesicle_ks::error::short(a)
                )));
            }
            a
        }
        (Some((_, rest)), None) => scene.spec().initial.alpha.unwrap_or(rest),
    })
}

/// `vesicle attractors`: the attractors of the stroboscopic map `P` reached from
/// `initial_thetas` evenly spaced initial angles `theta_int/pi = -0.5 + k/N` at the initial
/// deformation `initial_alpha` (default: the scene's `initial.alpha`, else the rest shape), each
/// followed for at most `periods` shear periods, with their basins (fractions of the initial
/// angles). Parallel (rayon); the document does not depend on the thread count. Refused when
/// the estimated work (every start followed for `periods` periods) exceeds `limit` steps.
pub fn attractors(
    scene: &Scene,
    initial_thetas: usize,
    initial_alpha: Option<f64>,
    periods: usize,
    limit: f64,
) -> Result<Value, DocError> {
    let alpha = attractor_inputs(scene, initial_thetas, initial_alpha, periods)?;
    work::check(
        work::scene_periods(scene, (initial_thetas * periods) as f64),
        limit,
        format!("`attractors`: {initial_thetas} initial angles x up to {periods} periods each (--periods)"),
    )?;
    let opts = attractor_options(periods);
    let mut doc = attractor_table(scene, initial_thetas, alpha, &opts);
    if let Some(obj) = doc.as_object_mut() {
        obj.remove("assignment");
        obj.insert("initial_alpha".into(), alpha.into());
        obj.insert(
            "convergence".into(),
            serde_json::to_value(opts.convergence).expect("serialisable"),
        );
    }
    Ok(with_provenance(doc, scene))
}

/// The attractor table ([`find_attractors`]) of the scene's stroboscopic map from `n` evenly
/// spaced angles `theta_int/pi = -0.5 + k/n` at deformation `alpha`, with a progress bar.
fn attractor_table(scene: &Scene, n: usize, alpha: f64, opts: &AttractorOptions) -> Value {
    let shear = scene.spec().shear();
    vesicle_ks::with_model!(scene, |model, _y0| {
        let map = StroboscopicMap::new(model, scene.method()).expect("checked periodic");
        let init: Vec<(f64, _)> = initial_angles(n)
            .into_iter()
            .map(|x| {
                (
                    x,
                    initial_state(map.theta_idx, alpha, x * std::f64::consts::PI),
                )
            })
            .collect();
        let pb = progress(init.len() as u64, "attractors");
        let table = find_attractors(&map, &shear, &init, opts, &|| pb.inc(1));
        pb.finish_and_clear();
        serde_json::to_value(table).expect("serialisable")
    })
}

/// The attractor reached from the scene's own initial state, followed for at most `periods`
/// shear periods (one initial condition: a sweep over `initial.theta` maps the basins):
/// `{"outcome": "attractor" | "unconverged" | "neutral", "attractor": {...} | null,
/// "initial_theta_over_pi": ..., ...}`. A trajectory that fails numerically is an error;
/// more estimated work than `limit` steps is refused.
pub fn attractor(scene: &Scene, periods: usize, limit: f64) -> Result<Value, DocError> {
    attractor_each(&[scene], periods, limit, &|| {})
        .pop()
        .expect("one document per scene")
}

/// [`attractor`] of each of `scenes`, which must differ only in their `initial` block (one
/// model, one integrator): each document the bits of its own [`attractor`], with the scenes'
/// starts converging together in lane batches ([`find_attractors_each`]); `tick` is called
/// as each start ends. A scene refused by the checks is that scene's error only.
pub fn attractor_each(
    scenes: &[&Scene],
    periods: usize,
    limit: f64,
    tick: &(dyn Fn() + Sync),
) -> Vec<Result<Value, DocError>> {
    let opts = attractor_options(periods);
    checked_together(
        scenes,
        |s| attractor_check(s, periods, limit),
        |model_scene, passed| {
            let shear = model_scene.spec().shear();
            let tables: Vec<Value> = vesicle_ks::with_model!(model_scene, |model, _y0| {
                let map =
                    StroboscopicMap::new(model, model_scene.method()).expect("checked periodic");
                let init: Vec<(f64, _)> = passed
                    .iter()
                    .map(|s| scene_start(s, map.theta_idx))
                    .collect();
                find_attractors_each(&map, &shear, &init, &opts, tick)
                    .into_iter()
                    .map(|t| serde_json::to_value(t).expect("serialisable"))
                    .collect()
            });
            passed
                .iter()
                .zip(tables)
                .map(|(s, table)| attractor_document(s, &table, &opts))
                .collect()
        },
    )
}

/// Each of `scenes` (differing only in their `initial` block) through `check`, and those that
/// pass evaluated together by `batch(model_scene, passed)`, one result per passed scene in
/// order (`model_scene` is the first that passed: their common model and integrator). A scene
/// refused by `check` is that scene's error only.
pub(crate) fn checked_together(
    scenes: &[&Scene],
    check: impl Fn(&Scene) -> Result<(), DocError>,
    batch: impl FnOnce(&Scene, &[&Scene]) -> Vec<Result<Value, DocError>>,
) -> Vec<Result<Value, DocError>> {
    let mut out: Vec<Result<Value, DocError>> = scenes
        .iter()
        .map(|s| check(s).map(|()| Value::Null))
        .collect();
    let ok: Vec<usize> = (0..scenes.len()).filter(|&i| out[i].is_ok()).collect();
    let passed: Vec<&Scene> = ok.iter().map(|&i| scenes[i]).collect();
    let Some(&model_scene) = passed.first() else {
        return out;
    };
    debug_assert!(passed.iter().all(|s| {
        let mut a = s.spec().clone();
        a.initial = model_scene.spec().initial;
        a == *model_scene.spec()
    }));
    for (i, result) in ok.into_iter().zip(batch(model_scene, &passed)) {
        out[i] = result;
    }
    out
}

/// The checks of [`attractor`]: `periods` in range, periodic shear, the work limit.
fn attractor_check(scene: &Scene, periods: usize, limit: f64) -> Result<(), DocError> {
    if !PERIODS.contains(&periods) {
        return Err(invalid(format!(
            "invalid periods = {periods}: allowed 1..=10000000"
        )));
    }
    require_periodic(scene)?;
    work::check(
        work::scene_periods(scene, periods as f64),
        limit,
        format!("`attractor`: up to {periods} periods"),
    )?;
    Ok(())
}

fn attractor_options(periods: usize) -> AttractorOptions {
    let mut opts = AttractorOptions::default();
    opts.convergence.max_periods = periods;
    opts
}

/// The start `(theta/pi, state)` of `scene`'s initial block in the model's state (`N`
/// components, `theta` at `theta_idx`), labelled by its `theta/pi`.
fn scene_start<const N: usize>(scene: &Scene, theta_idx: usize) -> (f64, [f64; N]) {
    let y: [f64; N] = scene.initial_state();
    (y[theta_idx] / std::f64::consts::PI, y)
}

/// [`attractor`]'s document from the one-start attractor table of `scene`.
fn attractor_document(
    scene: &Scene,
    table: &Value,
    opts: &AttractorOptions,
) -> Result<Value, DocError> {
    let (x, code) = table["assignment"][0]
        .as_array()
        .map(|a| (a[0].clone(), a[1].as_i64().unwrap_or(-2)))
        .unwrap_or((Value::Null, -2));
    let outcome = match code {
        c if c >= 0 => "attractor",
        -1 => "unconverged",
        -3 => "neutral",
        _ => {
            let reason = table
                .pointer("/failed/0/0")
                .and_then(Value::as_str)
                .unwrap_or("unknown reason");
            return Err(invalid(format!(
                "the trajectory from the initial state failed: {reason}"
            )));
        }
    };
    let doc = json!({
        "outcome": outcome,
        "attractor": table["attractors"].get(0),
        "initial_theta_over_pi": x,
        "convergence": serde_json::to_value(opts.convergence).expect("serialisable"),
    });
    Ok(with_provenance(doc, scene))
}

/// `vesicle strobe-fixed-points`: the fixed points of the stroboscopic map (stable ones and
/// saddles) by a multi-start Newton search from `seeds` angles, with their Floquet multipliers;
/// refused when its estimated work exceeds `limit` steps.
pub fn strobe_fixed_points(scene: &Scene, seeds: usize, limit: f64) -> Result<Value, DocError> {
    if !(1..=10_000).contains(&seeds) {
        return Err(invalid(format!(
            "invalid --seeds = {seeds}: allowed 1..=10000"
        )));
    }
    require_periodic(scene)?;
    let opts = SearchOptions {
        seeds_theta: seeds,
        ..SearchOptions::default()
    };
    let (starts, per_start) = search_periods(&opts);
    work::check(
        work::scene_periods(scene, (starts * per_start) as f64),
        limit,
        format!("`strobe-fixed-points`: {starts} Newton starts x up to {per_start} periods"),
    )?;
    let mut doc = vesicle_ks::with_model!(scene, |model, _y0| {
        let map = StroboscopicMap::new(model, scene.method()).expect("checked periodic");
        // Seeds and Newton bounds from the scene's own shape functions.
        let (alpha_max, rest) = scene.shape_bounds().unwrap_or((1.0, f64::NAN));
        let alpha0 = scene.spec().initial.alpha.unwrap_or(rest);
        let fps = find_fixed_points(&map, alpha0, (1e-6, alpha_max - 1e-6), &opts);
        json!({ "fixed_points": fps })
    });
    if let Some(obj) = doc.as_object_mut() {
        obj.insert(
            "newton".into(),
            serde_json::to_value(opts).expect("serialisable"),
        );
    }
    Ok(with_provenance(doc, scene))
}

/// The most shear periods a fixed-point search ([`find_fixed_points`]) integrates, as (starts,
/// periods per start): every seed (each alpha seed, on `P` and on the half-period map `Q`)
/// relaxed and then Newton to its iteration cap, each iteration the map and its N-column
/// Jacobian (3 maps for N = 2).
fn search_periods(opts: &SearchOptions) -> (usize, usize) {
    let starts = opts.seeds_theta * (1 + opts.extra_alpha_seeds) * 2;
    (starts, opts.relax_periods + opts.newton.max_iterations * 3)
}

/// `vesicle rotation-number`: pi-rotations of theta per shear period (negative = clockwise),
/// measured over `periods` periods after `transient` discarded ones, from the scene's initial
/// state; error bound `1/periods`. Refused when the estimated work exceeds `limit` steps.
pub fn rotation_number(
    scene: &Scene,
    transient: usize,
    periods: usize,
    limit: f64,
) -> Result<Value, DocError> {
    if !PERIODS.contains(&periods) || !TRANSIENT_PERIODS.contains(&transient) {
        return Err(invalid("invalid --periods / --transient-periods: allowed 1 <= periods <= 1e7, transient <= 1e7".into()));
    }
    require_periodic(scene)?;
    work::check(
        work::scene_periods(scene, (transient as f64) + (periods as f64)),
        limit,
        format!("`rotation-number`: {transient} + {periods} periods"),
    )?;
    let rho = vesicle_ks::with_model!(scene, |model, y0| {
        let map = StroboscopicMap::new(model, scene.method()).expect("checked periodic");
        mean_shear::rotation_number(&map, y0, transient, periods)
    })?;
    let doc = json!({
        "rotation_number": rho,
        "convention": "pi-rotations of theta per shear period; negative = clockwise (theta decreasing)",
        "transient_periods": transient,
        "periods": periods,
        "error_bound": 1.0 / periods as f64,
    });
    Ok(with_provenance(doc, scene))
}

/// Fails unless `0 < v <= hi` (finite); the message names the option `--name`.
pub fn check_positive(name: &str, v: f64, hi: f64) -> Result<(), DocError> {
    if v.is_finite() && v > 0.0 && v <= hi {
        Ok(())
    } else {
        Err(invalid(format!(
            "invalid --{name} = {}: allowed 0 < {name} <= {}",
            vesicle_ks::error::short(v),
            vesicle_ks::error::short(hi)
        )))
    }
}

/// `vesicle fold`: where the second limit cycle (around theta = -pi/2, zero mean shear) of the
/// paper-fit vesicle at `eta` and shear amplitude `amplitude` stops being an attractor: the
/// first destabilising bifurcation along its branch in decreasing f, located to `precision`
/// in ln f, with its type. Refused when its estimated work ([`fold_work`]) exceeds `limit`
/// integrator steps.
pub fn fold(eta: f64, amplitude: f64, precision: f64, limit: f64) -> Result<Value, DocError> {
    check_positive("eta", eta, 1e6)?;
    check_positive("amplitude", amplitude, 1e4)?;
    if !(precision.is_finite() && FOLD_PRECISION.contains(&precision)) {
        return Err(invalid(format!(
            "invalid --precision = {precision}: allowed 1e-10 <= precision <= 0.1"
        )));
    }
    let method = default_method();
    let opts = ContinuationOptions {
        locate_tol: precision,
        ..cycle_options()
    };
    work::check(
        fold_work(eta, amplitude, &method, &opts),
        limit,
        format!(
            "`fold` at eta = {}, amplitude = {}: the cycle searches at f = 0.25..2 and its continuation down to f = {}",
            vesicle_ks::error::short(eta),
            vesicle_ks::error::short(amplitude),
            FOLD_F_MIN
        ),
    )?;
    let found = second_cycle_bifurcation(eta, amplitude, &method, FOLD_F_MIN, &opts);
    // Nothing found is its own outcome (an answer about the parameters, not a failure): no
    // second cycle at f = 0.25..2, or no destabilising event along its branch down to f = 0.001.
    // A neutral stretch before the first destabilising event (or with none) means that the
    // cycle's stability is within the map's error there: nothing after it can be trusted.
    let neutral = found.branch.as_ref().and_then(|b| b.branch.first_neutral());
    let outcome = match (&found.branch, found.frequency(), neutral) {
        (_, Some(f), Some(n)) if n.parameter() > f => "neutral",
        (_, Some(_), _) => "found",
        (None, None, _) => "no_second_cycle",
        (Some(_), None, Some(_)) => "neutral",
        (Some(_), None, None) => "no_event_down_to_f_min",
    };
    let frequency = found.frequency().filter(|_| outcome == "found");
    Ok(json!({
        "outcome": outcome,
        "eta_in": eta,
        "amplitude": amplitude,
        "mean": 0.0,
        "frequency": frequency,
        "first_destabilising_event": found.first,
        "neutral": neutral,
        "start_frequency": found.branch.as_ref().map(|b| b.start_frequency),
        "map": found.branch.as_ref().map(|b| b.map),
        "events": found.branch.as_ref().map(|b| &b.branch.events),
        "branch_end": found.branch.as_ref().map(|b| b.branch.end),
        "convention": "outcome = found | no_second_cycle (none at f = 0.25..2) | no_event_down_to_f_min (no destabilising event down to f = 0.001) | neutral (before any destabilising event the cycle has a Floquet multiplier within 1e-6 of the unit circle, see `neutral`: its stability is within the map's error, as in the rigid limit, so no event can be trusted); frequency = the first bifurcation in decreasing f at which the second cycle stops being stable, null unless found",
        "integrator": integrator_doc(&method),
    }))
}

/// Estimated work of [`distribution`] to time `t`, in steps of one state variable: for the
/// ensemble, trajectories x `t / dt` ([`work::ensemble`]); for Fokker–Planck, the starting
/// mode count ([`fokker_planck::modes_for`], doubled by the solver only where the spectrum's
/// tail needs it) times the steps of a 4th-order method at the solver's tolerance 1e-9 over
/// `t` at the flow's rate ([`work::flow_rate`]; the diffusion is integrated implicitly and
/// does not limit the step).
pub fn distribution_work(setup: &vesicle_ks::scene::NoiseSetup, method: DistMethod, t: f64) -> f64 {
    match method {
        DistMethod::Ensemble => {
            work::ensemble(setup.ensemble.trajectories as f64, t, setup.ensemble.dt)
        }
        DistMethod::FokkerPlanck => {
            let rate = work::flow_rate(&setup.problem.model.shear);
            fokker_planck::modes_for(setup.peclet) as f64 * (1.0 + t * rate * 1e-9f64.powf(-0.25))
        }
    }
}

/// Lowest frequency the fold search follows the second cycle to.
const FOLD_F_MIN: f64 = 1e-3;

/// Estimated integrator steps of [`fold`]: a fixed-point search (`search_periods`) at each
/// of the four start frequencies, then the continuation in `ln f` from the highest start down
/// to `FOLD_F_MIN` (1e-3) with steps of `opts.max_step`, each corrector up to
/// `opts.max_corrector_iterations` Newton iterations of 4 one-period maps (the map, its two
/// Jacobian columns and `F_p`). A period at `f` costs [`work::periods`] of the model at `f`
/// (its duration `1/f` grows as the branch goes down in f). The located event adds a
/// bisection of about `log2(max_step / locate_tol)` correctors.
pub fn fold_work(eta: f64, amplitude: f64, method: &Method, opts: &ContinuationOptions) -> f64 {
    let y0 = [PaperFitV09.alpha_rest(), -std::f64::consts::FRAC_PI_2];
    let period = |f: f64| {
        let model = vesicle_ks::analysis::fold::deformable(eta, amplitude, f);
        let rates = work::rates(&model, &y0, &ShearProtocol::oscillatory(amplitude, f));
        work::periods(method, rates, f, 1.0)
    };
    let (starts, per_start) = search_periods(&SearchOptions::default());
    let searches: f64 = [0.25, 0.5, 1.0, 2.0]
        .iter()
        .map(|&f| (starts * per_start) as f64 * period(f))
        .sum();
    let corrector = (opts.max_corrector_iterations * 4) as f64;
    let nodes = ((2.0 / FOLD_F_MIN).ln() / opts.max_step).ceil() as usize;
    let branch: f64 = (0..=nodes)
        .map(|k| period(2.0 * (-(k as f64) * opts.max_step).exp()))
        .sum::<f64>()
        * corrector;
    let locate = (opts.max_step / opts.locate_tol).log2().max(1.0) * corrector * period(FOLD_F_MIN);
    searches + branch + locate
}

/// How the angular distribution is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DistMethod {
    /// N SDE trajectories (the scene's noise block), histogrammed.
    Ensemble,
    /// The Fokker–Planck equation in a Fourier basis (no sampling noise).
    FokkerPlanck,
}

impl DistMethod {
    /// The name in documents and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            DistMethod::Ensemble => "ensemble",
            DistMethod::FokkerPlanck => "fokker-planck",
        }
    }
}

/// `vesicle distribution`: the angular distribution of a noisy fixed-shape scene at
/// `t = (periods + phase)/f` (`phase` 0 or 0.5), as a histogram of `bins` bins (ensemble) or the
/// density on `bins` grid points (Fokker–Planck), with its maximum and width. Refused when the
/// estimated work ([`distribution_work`]) exceeds `limit`.
pub fn distribution(
    scene: &Scene,
    method: DistMethod,
    periods: u64,
    phase: f64,
    bins: usize,
    limit: f64,
) -> Result<Value, DocError> {
    let setup = scene.noise_setup()?;
    if phase != 0.0 && phase != 0.5 {
        return Err(invalid(format!(
            "invalid --phase = {phase}: allowed 0 or 0.5"
        )));
    }
    if !DIST_BINS.contains(&bins) {
        return Err(invalid(format!(
            "invalid --bins = {bins}: allowed 2 <= bins <= 100000"
        )));
    }
    let f = scene.spec().flow.frequency;
    if !(f > 0.0 && scene.spec().flow.amplitude > 0.0) {
        return Err(invalid("scene field `flow.frequency` = 0: `vesicle distribution` samples at t = (N + phase)/f and needs an oscillatory flow (frequency > 0, amplitude > 0)".to_string()));
    }
    if periods == 0 && phase == 0.0 || !DIST_PERIODS.contains(&periods) {
        return Err(invalid(format!(
            "invalid --periods = {periods}: allowed 1 <= periods <= 1e6 (or 0 with --phase 0.5)"
        )));
    }
    let t = (periods as f64 + phase) / f;
    work::check(
        distribution_work(&setup, method, t),
        limit,
        match method {
            DistMethod::Ensemble => format!(
                "`distribution --method ensemble`: {} trajectories to t = {} at dt = {}",
                setup.ensemble.trajectories,
                vesicle_ks::error::short(t),
                vesicle_ks::error::short(setup.ensemble.dt)
            ),
            DistMethod::FokkerPlanck => format!(
                "`distribution --method fokker-planck`: {} Fourier modes (at least) to t = {}",
                fokker_planck::modes_for(setup.peclet),
                vesicle_ks::error::short(t)
            ),
        },
    )?;
    let (d, extra) = match method {
        DistMethod::Ensemble => {
            let bar = progress(setup.ensemble.trajectories as u64, "trajectories");
            let ens = ensemble::run(&setup.problem, &setup.ensemble, &[t], &|k| bar.inc(k))?;
            bar.finish_and_clear();
            let d = dist::from_samples(&ens.theta[0], bins);
            let extra = json!({
                "trajectories": setup.ensemble.trajectories,
                "failed": ens.failed.len(),
                "sde_method": setup.ensemble.method.name(),
                "dt": setup.ensemble.dt,
                "seed": setup.ensemble.seed,
                "steps": ens.steps,
                "wall_seconds": ens.wall_seconds,
            });
            (d, extra)
        }
        DistMethod::FokkerPlanck => {
            let theta0 = match setup.ensemble.initial {
                InitialDistribution::Uniform => None,
                InitialDistribution::Point(t0) => Some(t0),
                _ => {
                    return Err(invalid(
                        "this initial distribution has no Fokker-Planck counterpart: use the ensemble method".into(),
                    ))
                }
            };
            let start = std::time::Instant::now();
            let (states, stats) = fokker_planck::evolve_converged(
                &setup.problem.model,
                setup.problem.diffusion,
                setup.peclet,
                theta0,
                &[t],
            )?;
            let d = dist::from_fourier(&states[0], bins);
            let extra = json!({"modes": stats.modes, "steps": stats.steps, "rejected": stats.rejected, "wall_seconds": start.elapsed().as_secs_f64()});
            (d, extra)
        }
    };
    Ok(json!({
        "schema_version": SCHEMA_VERSION,
        "scene_hash": scene.spec().hash(),
        "method": method.name(),
        "t": t,
        "peclet": setup.peclet,
        "diffusion": setup.problem.diffusion,
        "theta_max_over_pi": d.theta_max_over_pi,
        "width": d.width,
        "width_error": d.width_error,
        "histogram": {"theta_over_pi": d.histogram.theta_over_pi, "density": d.histogram.density},
        "details": extra,
    }))
}
