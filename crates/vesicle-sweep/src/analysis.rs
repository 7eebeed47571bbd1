//! The analysis run at each point of a sweep, and the row it gives: the point's full JSON
//! document (the matching CLI command's, [`crate::documents`]) and a few scalar columns taken
//! from it for tables and plots. A point whose analysis fails (numerically, or because the
//! analysis does not apply there) is a row with status `failed` and the message, never
//! dropped and never retried.

use crate::documents::{self, DistMethod, DocError};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use vesicle_harness::provenance::{integrator_doc, SceneHash};
use vesicle_ks::scene::{InitialSpec, Scene, Trajectory};

/// What to compute at each point (`"analysis": {"kind": ..., options}` in the spec).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Analysis {
    /// Integrate the scene (`vesicle run`): the final state and the step counts.
    Summary,
    /// Steady-shear phase at (`vesicle.eta_in`, shear `flow.mean`, `vesicle.reduced_volume`)
    /// (`vesicle steady`).
    Steady,
    /// The attractor of the stroboscopic map reached from the scene's initial state, followed
    /// for at most `periods` shear periods: its class, period, winding and point (one
    /// initial condition per point, so an `initial.theta` axis maps the basins).
    Attractor {
        /// Cap on the shear periods.
        #[serde(default = "default_periods")]
        periods: usize,
    },
    /// Every attractor reached from `initial_thetas` initial angles, with basins
    /// (`vesicle attractors`).
    Attractors {
        /// Number of initial angles.
        #[serde(default = "default_thetas")]
        initial_thetas: usize,
        /// Initial alpha (default: the scene's, else the rest shape).
        #[serde(default)]
        initial_alpha: Option<f64>,
        /// Cap on the shear periods per initial condition.
        #[serde(default = "default_periods")]
        periods: usize,
    },
    /// Where the second cycle at (`vesicle.eta_in`, `flow.amplitude`) stops being an
    /// attractor (`vesicle fold`).
    Fold {
        /// Location precision in ln f.
        #[serde(default = "default_precision")]
        precision: f64,
    },
    /// Pi-rotations of theta per shear period (`vesicle rotation-number`).
    RotationNumber {
        /// Periods discarded.
        #[serde(default = "default_transient")]
        transient_periods: usize,
        /// Periods measured.
        #[serde(default = "default_rotation_periods")]
        periods: usize,
    },
    /// Width of the angular distribution of a noisy scene (`vesicle distribution`).
    Distribution {
        /// `fokker-planck` (default) or `ensemble`.
        #[serde(default = "default_dist_method")]
        method: String,
        /// Whole shear periods.
        #[serde(default = "default_dist_periods")]
        periods: u64,
        /// 0 or 0.5.
        #[serde(default)]
        phase: f64,
        /// Bins / grid points.
        #[serde(default = "default_bins")]
        bins: usize,
    },
}

fn default_periods() -> usize {
    4000
}
fn default_thetas() -> usize {
    64
}
fn default_precision() -> f64 {
    1e-5
}
fn default_transient() -> usize {
    200
}
fn default_rotation_periods() -> usize {
    1000
}
fn default_dist_method() -> String {
    "fokker-planck".into()
}
fn default_dist_periods() -> u64 {
    10
}
fn default_bins() -> usize {
    100
}

/// The type of a result column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    /// 64-bit float (a non-finite value is stored as null).
    Float,
    /// 64-bit integer.
    Int,
    /// UTF-8 text.
    Text,
}

/// One cell of a row (None: null).
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A float.
    Float(Option<f64>),
    /// An integer.
    Int(Option<i64>),
    /// Text.
    Text(Option<String>),
}

/// One point's row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Point index.
    pub point: usize,
    /// Axis values.
    pub coordinates: Vec<f64>,
    /// `ok` or `failed`.
    pub status: &'static str,
    /// Why it failed (None when ok).
    pub message: Option<String>,
    /// The result columns ([`Analysis::columns`]); all null when failed.
    pub results: Vec<Cell>,
    /// The point's JSON document, measured wall times removed (None when failed).
    pub document: Option<String>,
    /// Provenance: scene hash, integrator method, rtol, atol, dt.
    pub scene_hash: String,
    /// Integrator method.
    pub method: String,
    /// Tolerances / step (null where the method has none).
    pub rtol: Option<f64>,
    /// Absolute tolerance.
    pub atol: Option<f64>,
    /// Fixed step.
    pub dt: Option<f64>,
}

impl Analysis {
    /// Checks the options (before any point runs); [`DocError::Invalid`] names the option and
    /// its allowed values.
    ///
    /// The ranges are those of the matching CLI command's options ([`documents`]'s constants);
    /// the message names the spec's field (`periods`, `initial_thetas`, ...).
    pub fn check(&self) -> Result<(), DocError> {
        fn count<T: PartialOrd + std::fmt::Display>(
            name: &str,
            v: T,
            range: std::ops::RangeInclusive<T>,
        ) -> Result<(), DocError> {
            if range.contains(&v) {
                Ok(())
            } else {
                Err(DocError::Invalid(format!(
                    "invalid {name} = {v}: allowed {} <= {name} <= {}",
                    range.start(),
                    range.end()
                )))
            }
        }
        match self {
            Analysis::Summary | Analysis::Steady => {}
            Analysis::Attractor { periods } => count("periods", *periods, documents::PERIODS)?,
            Analysis::Attractors {
                initial_thetas,
                initial_alpha,
                periods,
            } => {
                count("initial_thetas", *initial_thetas, documents::INITIAL_THETAS)?;
                count("periods", *periods, documents::PERIODS)?;
                if let Some(a) = initial_alpha {
                    // The upper bound is the shape's alpha_max (< 1 for every shape), checked
                    // per point ([`Analysis::check_point`]).
                    if !(a.is_finite() && *a > 0.0 && *a < 1.0) {
                        return Err(DocError::Invalid(format!(
                            "invalid initial_alpha = {a}: allowed 0 < initial_alpha < alpha_max of the scene's shape (below 1)"
                        )));
                    }
                }
            }
            Analysis::Fold { precision } => {
                if !(precision.is_finite() && documents::FOLD_PRECISION.contains(precision)) {
                    let r = documents::FOLD_PRECISION;
                    return Err(DocError::Invalid(format!(
                        "invalid precision = {precision}: allowed {:e} <= precision <= {}",
                        r.start(),
                        r.end()
                    )));
                }
            }
            Analysis::RotationNumber {
                transient_periods,
                periods,
            } => {
                count(
                    "transient_periods",
                    *transient_periods,
                    documents::TRANSIENT_PERIODS,
                )?;
                count("periods", *periods, documents::PERIODS)?;
            }
            Analysis::Distribution {
                method,
                periods,
                phase,
                bins,
            } => {
                dist_method(method)?;
                if *phase != 0.0 && *phase != 0.5 {
                    return Err(DocError::Invalid(format!(
                        "invalid phase = {phase}: allowed 0 or 0.5"
                    )));
                }
                count("bins", *bins, documents::DIST_BINS)?;
                let lo = if *phase == 0.5 { 0 } else { 1 };
                count("periods", *periods, lo..=*documents::DIST_PERIODS.end())?;
            }
        }
        Ok(())
    }

    /// Checks this analysis's inputs at one point's scene (before any point runs; no work is
    /// done): what the matching CLI command refuses as invalid input there (steady: eta_in and
    /// the shear `flow.mean` in range; the stroboscopic analyses: periodic shear; attractors:
    /// `initial_alpha` below the shape's alpha_max; fold: eta_in and `flow.amplitude` in
    /// range; distribution: a `noise` block and an oscillatory flow). What is beyond the work
    /// bound or fails numerically stays a failed row.
    pub fn check_point(&self, scene: &Scene) -> Result<(), DocError> {
        let s = scene.spec();
        let named = |e: DocError| match e {
            DocError::Invalid(m) => DocError::Invalid(
                m.replace("--initial-alpha", "initial_alpha")
                    .replace("invalid --eta =", "invalid vesicle.eta_in =")
                    .replace("invalid --amplitude =", "invalid flow.amplitude =")
                    .replace("invalid eta =", "invalid vesicle.eta_in =")
                    .replace("invalid shear =", "invalid flow.mean (the steady shear) ="),
            ),
            other => other,
        };
        match self {
            Analysis::Summary => Ok(()),
            Analysis::Steady => {
                use vesicle_ks::settings::{ETA_IN, STEADY_SHEAR};
                if !ETA_IN.contains(s.vesicle.eta_in) {
                    return Err(named(DocError::Invalid(format!(
                        "invalid eta = {}: allowed 0 < eta <= 1e6",
                        s.vesicle.eta_in
                    ))));
                }
                if !STEADY_SHEAR.contains(s.flow.mean) {
                    return Err(named(DocError::Invalid(format!(
                        "invalid shear = {}: allowed {}",
                        s.flow.mean, STEADY_SHEAR.allowed
                    ))));
                }
                Ok(())
            }
            Analysis::Attractor { .. } | Analysis::RotationNumber { .. } => {
                documents::require_periodic(scene)
            }
            Analysis::Attractors {
                initial_thetas,
                initial_alpha,
                periods,
            } => documents::attractor_inputs(scene, *initial_thetas, *initial_alpha, *periods)
                .map(|_| ())
                .map_err(named),
            Analysis::Fold { .. } => {
                documents::check_positive("eta", s.vesicle.eta_in, 1e6).map_err(named)?;
                documents::check_positive("amplitude", s.flow.amplitude, 1e4).map_err(named)
            }
            Analysis::Distribution { .. } => {
                scene.noise_setup()?;
                if !(s.flow.frequency > 0.0 && s.flow.amplitude > 0.0) {
                    return Err(DocError::Invalid(
                        "`distribution` samples at t = (N + phase)/f and needs an oscillatory flow: flow.frequency > 0 and flow.amplitude > 0".into(),
                    ));
                }
                Ok(())
            }
        }
    }

    /// The analysis's `kind` as written in a spec.
    pub fn kind(&self) -> &'static str {
        match self {
            Analysis::Summary => "summary",
            Analysis::Steady => "steady",
            Analysis::Attractor { .. } => "attractor",
            Analysis::Attractors { .. } => "attractors",
            Analysis::Fold { .. } => "fold",
            Analysis::RotationNumber { .. } => "rotation_number",
            Analysis::Distribution { .. } => "distribution",
        }
    }

    /// The option names of the analysis `kind` (besides `kind`), None for an unknown kind: a
    /// spec's `analysis` object with any other key is refused.
    pub fn option_names(kind: &str) -> Option<&'static [&'static str]> {
        Some(match kind {
            "summary" | "steady" => &[],
            "attractor" => &["periods"],
            "attractors" => &["initial_thetas", "initial_alpha", "periods"],
            "fold" => &["precision"],
            "rotation_number" => &["transient_periods", "periods"],
            "distribution" => &["method", "periods", "phase", "bins"],
            _ => return None,
        })
    }

    /// The result columns of this analysis, in order.
    pub fn columns(&self) -> Vec<(&'static str, ColumnType)> {
        use ColumnType::*;
        match self {
            Analysis::Summary => vec![
                ("alpha_end", Float),
                ("theta_end", Float),
                ("steps", Int),
                ("rejected", Int),
            ],
            Analysis::Steady => vec![
                ("phase", Text),
                ("alpha_ss", Float),
                ("theta_ss", Float),
                ("period", Float),
            ],
            Analysis::Attractor { .. } => vec![
                ("outcome", Text),
                ("class", Text),
                ("theta_over_pi", Float),
                ("alpha", Float),
                ("period", Int),
                ("winding", Int),
            ],
            Analysis::Attractors { .. } => vec![
                ("attractors", Int),
                ("classes", Text),
                ("largest_class", Text),
                ("largest_basin", Float),
                ("unconverged", Int),
            ],
            Analysis::Fold { .. } => vec![("fold_frequency", Float), ("fold_event", Text)],
            Analysis::RotationNumber { .. } => vec![("rotation_number", Float)],
            Analysis::Distribution { .. } => vec![
                ("width", Float),
                ("width_error", Float),
                ("theta_max_over_pi", Float),
            ],
        }
    }

    /// The column a plot colours by: the class, phase or event type where the analysis has
    /// one, else `status`.
    pub fn primary_column(&self) -> &'static str {
        match self {
            Analysis::Attractor { .. } => "class",
            Analysis::Attractors { .. } => "largest_class",
            Analysis::Steady => "phase",
            Analysis::Fold { .. } => "fold_event",
            _ => "status",
        }
    }

    /// The document of this analysis at one scene; more estimated work than `limit`
    /// integrator steps is refused ([`DocError::Work`]), so a sweep point beyond the bound is a
    /// failed row saying so, not hours of work.
    pub fn document(&self, scene: &Scene, limit: f64) -> Result<Value, DocError> {
        let s = scene.spec();
        match self {
            Analysis::Summary => {
                summary_check(scene, limit)?;
                summary_document(scene, scene.run()?)
            }
            Analysis::Steady => documents::steady(
                s.vesicle.eta_in,
                s.flow.mean,
                s.vesicle.reduced_volume,
                limit,
            ),
            Analysis::Attractor { periods } => documents::attractor(scene, *periods, limit),
            Analysis::Attractors {
                initial_thetas,
                initial_alpha,
                periods,
            } => documents::attractors(scene, *initial_thetas, *initial_alpha, *periods, limit),
            Analysis::Fold { precision } => {
                documents::fold(s.vesicle.eta_in, s.flow.amplitude, *precision, limit)
            }
            Analysis::RotationNumber {
                transient_periods,
                periods,
            } => documents::rotation_number(scene, *transient_periods, *periods, limit),
            Analysis::Distribution {
                method,
                periods,
                phase,
                bins,
            } => {
                documents::distribution(scene, dist_method(method)?, *periods, *phase, *bins, limit)
            }
        }
    }

    /// The result cells taken from a document.
    pub fn cells(&self, doc: &Value) -> Vec<Cell> {
        let f = |p: &str| {
            Cell::Float(
                doc.pointer(p)
                    .and_then(Value::as_f64)
                    .filter(|x| x.is_finite()),
            )
        };
        let i = |p: &str| Cell::Int(doc.pointer(p).and_then(Value::as_i64));
        let t = |p: &str| Cell::Text(doc.pointer(p).and_then(Value::as_str).map(String::from));
        match self {
            Analysis::Summary => vec![
                f("/alpha_end"),
                f("/theta_end"),
                i("/stats/steps"),
                i("/stats/rejected"),
            ],
            Analysis::Steady => vec![t("/phase"), f("/alpha_ss"), f("/theta_ss"), f("/period")],
            Analysis::Attractor { .. } => vec![
                t("/outcome"),
                t("/attractor/class"),
                f("/attractor/theta_over_pi"),
                f("/attractor/alpha"),
                i("/attractor/period"),
                i("/attractor/winding"),
            ],
            Analysis::Attractors { .. } => {
                let list = doc
                    .get("attractors")
                    .and_then(Value::as_array)
                    .cloned()
                    .unwrap_or_default();
                let classes: Vec<&str> = list
                    .iter()
                    .filter_map(|a| a.get("class").and_then(Value::as_str))
                    .collect();
                vec![
                    Cell::Int(Some(list.len() as i64)),
                    Cell::Text(Some(classes.join(";"))),
                    t("/attractors/0/class"),
                    f("/attractors/0/basin_fraction"),
                    i("/unconverged"),
                ]
            }
            Analysis::Fold { .. } => vec![f("/frequency"), t("/first_destabilising_event/kind")],
            Analysis::RotationNumber { .. } => vec![f("/rotation_number")],
            Analysis::Distribution { .. } => {
                vec![f("/width"), f("/width_error"), f("/theta_max_over_pi")]
            }
        }
    }

    /// All-null result cells (a failed point).
    fn nulls(&self) -> Vec<Cell> {
        self.columns()
            .iter()
            .map(|(_, ty)| match ty {
                ColumnType::Float => Cell::Float(None),
                ColumnType::Int => Cell::Int(None),
                ColumnType::Text => Cell::Text(None),
            })
            .collect()
    }

    /// The failed row of a point whose scene is invalid (no provenance to give).
    pub fn invalid_row(&self, index: usize, coordinates: Vec<f64>, message: String) -> Row {
        Row {
            point: index,
            coordinates,
            status: "failed",
            message: Some(message),
            results: self.nulls(),
            document: None,
            scene_hash: String::new(),
            method: String::new(),
            rtol: None,
            atol: None,
            dt: None,
        }
    }

    /// Evaluates point `index` (scene `scene`, axis values `coordinates`) into its row, each
    /// point bounded by the default work limit ([`vesicle_ks::scene::work::DEFAULT_MAX_WORK`]).
    /// A failure, or a panic in the kernel (a bug), is a failed row with its message.
    pub fn row(&self, index: usize, coordinates: Vec<f64>, scene: &Scene) -> Row {
        let limit = vesicle_ks::scene::work::DEFAULT_MAX_WORK;
        let outcome = caught(|| self.document(scene, limit)).unwrap_or_else(Err);
        self.row_of(index, coordinates, scene, outcome)
    }

    /// Whether [`Analysis::rows_together`] evaluates points that differ only in their initial
    /// condition together (in lane batches), rather than one by one.
    pub fn runs_together(&self) -> bool {
        matches!(self, Analysis::Attractor { .. } | Analysis::Summary)
    }

    /// The rows of `points` (index, axis values, scene), whose scenes differ only in their
    /// `initial` block, evaluated together: each row the bits of [`Analysis::row`] on that
    /// point ([`documents::attractor_each`] for `attractor`, [`Scene::run_batch`] for
    /// `summary`); `tick` is called per point. `None` when this
    /// analysis does not run points together, or when the batch panicked (a bug): the caller
    /// then evaluates the points one by one, each with its own failed row if it panics again.
    pub fn rows_together(
        &self,
        points: &[(usize, Vec<f64>, Scene)],
        tick: &(dyn Fn() + Sync),
    ) -> Option<Vec<Row>> {
        let limit = vesicle_ks::scene::work::DEFAULT_MAX_WORK;
        let scenes: Vec<&Scene> = points.iter().map(|p| &p.2).collect();
        let docs = match self {
            Analysis::Attractor { periods } => {
                caught(|| documents::attractor_each(&scenes, *periods, limit, tick)).ok()?
            }
            Analysis::Summary => {
                let docs = caught(|| summary_each(&scenes, limit)).ok()?;
                scenes.iter().for_each(|_| tick());
                docs
            }
            _ => return None,
        };
        Some(
            points
                .iter()
                .zip(docs)
                .map(|((i, coords, scene), doc)| self.row_of(*i, coords.clone(), scene, doc))
                .collect(),
        )
    }

    /// The row of point `index` from its analysis `outcome`.
    fn row_of(
        &self,
        index: usize,
        coordinates: Vec<f64>,
        scene: &Scene,
        outcome: Result<Value, DocError>,
    ) -> Row {
        let integ = integrator_doc(scene.method());
        let num = |k: &str| integ.get(k).and_then(Value::as_f64);
        let (status, message, results, document) = match outcome {
            Ok(mut doc) => {
                strip_wall_seconds(&mut doc);
                let cells = self.cells(&doc);
                ("ok", None, cells, Some(doc.to_string()))
            }
            Err(e) => ("failed", Some(e.to_string()), self.nulls(), None),
        };
        Row {
            point: index,
            coordinates,
            status,
            message,
            results,
            document,
            scene_hash: scene.spec().hash(),
            method: integ
                .get("method")
                .and_then(Value::as_str)
                .unwrap_or_default()
                .to_string(),
            rtol: num("rtol"),
            atol: num("atol"),
            dt: num("dt"),
        }
    }
}

/// The work check of [`Analysis::Summary`].
fn summary_check(scene: &Scene, limit: f64) -> Result<(), DocError> {
    vesicle_ks::scene::work::check(
        vesicle_ks::scene::work::scene_run(scene),
        limit,
        "the trajectory summary",
    )?;
    Ok(())
}

/// The document of [`Analysis::Summary`] from the scene's trajectory.
fn summary_document(scene: &Scene, traj: Trajectory) -> Result<Value, DocError> {
    let last = traj.samples.last();
    Ok(json!({
        "alpha_end": last.map(|(_, alpha, _)| alpha),
        "theta_end": last.map(|(_, _, theta)| theta),
        "stats": traj.stats,
        "scene_hash": scene.spec().hash(),
        "integrator": integrator_doc(scene.method()),
    }))
}

/// [`Analysis::Summary`] of each of `scenes` (differing only in `initial`), the runs in lane
/// batches ([`Scene::run_batch`], each run the bits of its own [`Scene::run`]).
fn summary_each(scenes: &[&Scene], limit: f64) -> Vec<Result<Value, DocError>> {
    documents::checked_together(
        scenes,
        |s| summary_check(s, limit),
        |model_scene, passed| {
            let starts: Vec<InitialSpec> = passed.iter().map(|s| s.spec().initial).collect();
            let runs = model_scene.run_batch(model_scene.method(), &starts);
            passed
                .iter()
                .zip(runs)
                .map(|(s, run)| {
                    run.map_err(DocError::from)
                        .and_then(|traj| summary_document(s, traj))
                })
                .collect()
        },
    )
}

/// Runs `f`, returning a panic in it (a kernel bug; user input never panics) as its message.
pub fn catch_panic<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic payload".into())
    })
}

/// `f()`, or a panic in it as an error naming it.
fn caught<T>(f: impl FnOnce() -> T) -> Result<T, DocError> {
    catch_panic(f).map_err(|what| {
        DocError::Invalid(format!("internal error (a bug, please report it): {what}"))
    })
}

fn dist_method(name: &str) -> Result<DistMethod, DocError> {
    match name {
        "fokker-planck" => Ok(DistMethod::FokkerPlanck),
        "ensemble" => Ok(DistMethod::Ensemble),
        other => Err(DocError::Invalid(format!(
            "invalid method = {other:?}: allowed \"fokker-planck\" or \"ensemble\""
        ))),
    }
}

/// Measured wall times differ between runs; the dataset holds only what the computation
/// determines, so that a resumed sweep equals an uninterrupted one in every bit.
fn strip_wall_seconds(v: &mut Value) {
    match v {
        Value::Object(map) => {
            map.remove("wall_seconds");
            map.values_mut().for_each(strip_wall_seconds);
        }
        Value::Array(items) => items.iter_mut().for_each(strip_wall_seconds),
        _ => {}
    }
}
