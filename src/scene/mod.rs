//! Scenes: one JSON file describes one experiment (vesicle, flow, initial state, output
//! times, integrator). [`SceneFile`] is the schema (serde, unknown fields rejected);
//! [`Scene::from_file`] validates every field and builds the least model the scene needs.
//!
//! ```json
//! {"vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "eta_mb": 0.0, "shape": "deformable"},
//!  "flow": {"mean": 0.0, "amplitude": 1.0, "frequency": 0.1},
//!  "initial": {"alpha": 0.325, "theta": 0.0},
//!  "time": {"end": 100.0, "samples": 201},
//!  "integrator": {"method": "rk4", "dt": 0.0005}}
//! ```

pub mod accuracy;
mod noise;
pub mod registry;
mod validate;
pub mod work;

pub use noise::{InitialKind, NoiseSetup, NoiseSpec};

pub use registry::{ModelInfo, ShapeKind, MODELS};

use crate::error::{IntegrateError, SceneError};
use crate::integrate::{Direction, Event, EventKind, Method, Samples, Solution, Stats};
use crate::model::{
    Clock, Clocked, Deformable, EllipsoidFamily, FixedShape, LaneField, PaperFitV09,
    ShapeFunctions, ShearProtocol, VectorField, Viscosities,
};
use crate::parallel::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest number of output samples a scene may request.
pub const MAX_SAMPLES: usize = 10_000_000;
/// Largest scene file, in bytes (1 MiB): a scene is a few hundred bytes, so this only
/// stops a wrong path (`/dev/zero`, a trajectory file) from being read into memory.
pub const MAX_SCENE_BYTES: u64 = 1 << 20;

/// The `vesicle` block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VesicleSpec {
    /// Reduced volume `V*`.
    pub reduced_volume: f64,
    /// Viscosity contrast `eta_in*`.
    pub eta_in: f64,
    /// Membrane viscosity `eta_mb*` (default 0).
    #[serde(default)]
    pub eta_mb: f64,
    /// Which model: `deformable`, `rigid` or `jeffery`.
    pub shape: ShapeKind,
    /// Where `S(alpha)` and `f2(alpha)` come from: `paper-fit` (the paper's V* = 0.9 fits) or
    /// `ellipsoid` (computed from the ellipsoid family at any V* in [0.6, 0.99]). Default:
    /// `paper-fit` at V* = 0.9, `ellipsoid` elsewhere.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shape_functions: Option<ShapeSource>,
}

/// `vesicle.shape_functions`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum ShapeSource {
    /// The paper's fit functions (V* = 0.9 only).
    PaperFit,
    /// The ellipsoid geometry ([`crate::model::geometry`]).
    Ellipsoid,
}

/// The `flow` block: `gamma(t) = mean + amplitude sin(2 pi frequency t)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowSpec {
    /// `gamma_m` (default 0).
    #[serde(default)]
    pub mean: f64,
    /// `gamma_0` (default 0).
    #[serde(default)]
    pub amplitude: f64,
    /// `f` (default 0: steady).
    #[serde(default)]
    pub frequency: f64,
}

/// The `initial` block.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Initial Taylor deformation (deformable scenes only; fixed shapes use `alpha_0`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// Initial inclination angle in radians.
    pub theta: f64,
}

/// The `time` block: `samples` evenly spaced output times from 0 to `end` inclusive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// End time.
    pub end: f64,
    /// Number of output samples (>= 2 gives both ends; 1 gives only `end`).
    pub samples: usize,
}

/// The `integrator` block: `{"method": "rk4", "dt": ...}` or
/// `{"method": "bdf"|"esdirk34"|"tr_bdf2"|"tsit45"|"dop853", "rtol": ..., "atol": ...}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSpec {
    /// Registry name of the integrator.
    pub method: String,
    /// Step size (fixed-step methods).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Relative tolerance (adaptive methods).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// Absolute tolerance (adaptive methods).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// Bound on the number of steps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u64>,
}

/// How output samples are produced (`"output": {"mode": "exact" | "dense"}`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum OutputMode {
    /// The integrator lands on every sample time (the default; goldens and verify).
    #[default]
    Exact,
    /// Samples are evaluated on the integrator's dense output (one polynomial evaluation
    /// each, not a step); stroboscopic samples stay exact landings.
    Dense,
}

/// The `output` block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Exact landings or dense output.
    #[serde(default)]
    pub mode: OutputMode,
}

/// Which built-in event function (`events[].kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum EventKindSpec {
    /// theta crosses `angle` (mod pi).
    ThetaCrossing,
    /// d alpha/dt = 0 (rising: minimum, falling: maximum).
    AlphaExtremum,
    /// d theta/dt = 0.
    ThetaExtremum,
    /// alpha falls to within `distance` of 0.
    AlphaNearZero,
    /// alpha rises to within `distance` of alpha_max.
    AlphaNearMax,
}

/// One entry of the `events` list, e.g. `{"kind": "alpha_extremum", "direction": "falling"}`
/// or `{"kind": "alpha_near_max", "distance": 1e-3, "terminal": true}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EventSpec {
    /// The event function.
    pub kind: EventKindSpec,
    /// Angle in radians (`theta_crossing`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<f64>,
    /// Distance (`alpha_near_zero`, `alpha_near_max`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance: Option<f64>,
    /// Which crossings count (default: either; near-zero falling, near-max rising).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<Direction>,
    /// Whether the first occurrence ends the run (default false).
    #[serde(default)]
    pub terminal: bool,
}

/// One experiment as written in a scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Optional short name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Optional description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The vesicle.
    #[serde(deserialize_with = "object::one")]
    pub vesicle: VesicleSpec,
    /// The shear flow.
    #[serde(deserialize_with = "object::one")]
    pub flow: FlowSpec,
    /// The initial state.
    #[serde(deserialize_with = "object::one")]
    pub initial: InitialSpec,
    /// Output times.
    #[serde(deserialize_with = "object::one")]
    pub time: TimeSpec,
    /// The integrator.
    #[serde(deserialize_with = "object::one")]
    pub integrator: IntegratorSpec,
    /// Optional thermal noise (fixed shapes only; read by `vesicle distribution`).
    #[serde(
        default,
        deserialize_with = "object::optional",
        skip_serializing_if = "Option::is_none"
    )]
    pub noise: Option<NoiseSpec>,
    /// Optional output mode (default exact landings).
    #[serde(
        default,
        deserialize_with = "object::optional",
        skip_serializing_if = "Option::is_none"
    )]
    pub output: Option<OutputSpec>,
    /// Optional events to locate (results in the trajectory's `events`).
    #[serde(
        default,
        deserialize_with = "object::each",
        skip_serializing_if = "Vec::is_empty"
    )]
    pub events: Vec<EventSpec>,
}

/// The blocks of a scene are JSON objects, and only objects: serde's derived `Deserialize`
/// of a struct also takes a sequence and reads it by position (`"flow": [1, 2, 3]` would be
/// mean 1, amplitude 2, frequency 3), which these `deserialize_with` helpers refuse with
/// "expected an object, found an array" (the path, e.g. `flow`, is added by
/// `serde_path_to_error`). An object goes to the struct's own derived code unchanged, through
/// the same map access, so every valid scene parses exactly as before.
mod object {
    use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
    use std::fmt;
    use std::marker::PhantomData;

    /// `T` read from a JSON object only.
    struct Object<T>(T);

    impl<'de, T: Deserialize<'de>> Deserialize<'de> for Object<T> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct Only<T>(PhantomData<T>);
            impl<'de, T: Deserialize<'de>> Visitor<'de> for Only<T> {
                type Value = T;
                fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                    f.write_str("an object")
                }
                fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
                    T::deserialize(de::value::MapAccessDeserializer::new(map))
                }
                fn visit_seq<A: SeqAccess<'de>>(self, _seq: A) -> Result<T, A::Error> {
                    Err(de::Error::custom("expected an object, found an array"))
                }
            }
            d.deserialize_any(Only(PhantomData)).map(Object)
        }
    }

    /// A block that must be an object.
    pub(super) fn one<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<T, D::Error> {
        Object::deserialize(d).map(|o| o.0)
    }

    /// An optional block: an object, or `null` (absent is the field's default).
    pub(super) fn optional<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
        d: D,
    ) -> Result<Option<T>, D::Error> {
        Option::<Object<T>>::deserialize(d).map(|o| o.map(|o| o.0))
    }

    /// A list of blocks, each an object.
    pub(super) fn each<'de, D: Deserializer<'de>, T: Deserialize<'de>>(
        d: D,
    ) -> Result<Vec<T>, D::Error> {
        Vec::<Object<T>>::deserialize(d).map(|v| v.into_iter().map(|o| o.0).collect())
    }
}

/// The model a scene needs, built from its fields.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum SceneModel {
    /// Deformable KS with the paper's V* = 0.9 fits.
    Deformable(Deformable<PaperFitV09>),
    /// Deformable KS with the shape functions of the ellipsoid family at any V*.
    DeformableEllipsoid(Deformable<EllipsoidFamily>),
    /// Rigid KS or Jeffery (only theta).
    Fixed(FixedShape),
}

/// Evaluates `body` with the scene's concrete model and its initial state bound to the
/// given names: `with_model!(scene, |model, y0| body)`.
///
/// `model` is `&M` for the model type `M: VectorField<N>` the scene selects and `y0` is
/// [`Scene::initial_state`] as `[f64; N]`. The body is compiled once per model type
/// (monomorphised, like a generic function; a generic closure in effect), and the scene's
/// model is matched once per call, never per right-hand-side evaluation, so a run costs what
/// the same code written for one concrete model costs. This is the one way to run generic
/// code over a scene's model; the body may capture anything in scope.
///
/// ```
/// use vesicle_ks::model::VectorField;
/// use vesicle_ks::scene::{Scene, SceneFile};
///
/// let text = r#"{"vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "shape": "deformable"},
///   "flow": {"mean": 1.0, "amplitude": 0.0, "frequency": 0.0},
///   "initial": {"alpha": 0.3, "theta": 0.1},
///   "time": {"end": 1.0, "samples": 3},
///   "integrator": {"method": "rk4", "dt": 0.01}}"#;
/// let scene = Scene::new(SceneFile::parse(text, "example")?)?;
/// let (names, dtheta) = vesicle_ks::with_model!(&scene, |model, y0| {
///     (model.names().to_vec(), *model.rhs(0.0, &y0).last().unwrap())
/// });
/// assert_eq!(names, ["alpha", "theta"]);
/// assert!(dtheta.is_finite());
/// # Ok::<(), vesicle_ks::Error>(())
/// ```
#[macro_export]
macro_rules! with_model {
    ($scene:expr, |$model:ident, $y0:pat_param| $body:expr) => {{
        let scene: &$crate::scene::Scene = $scene;
        match scene.model() {
            $crate::scene::SceneModel::Deformable($model) => {
                let $y0: [f64; 2] = scene.initial_state();
                $body
            }
            $crate::scene::SceneModel::DeformableEllipsoid($model) => {
                let $y0: [f64; 2] = scene.initial_state();
                $body
            }
            $crate::scene::SceneModel::Fixed($model) => {
                let $y0: [f64; 1] = scene.initial_state();
                $body
            }
            // `SceneModel` is `#[non_exhaustive]`: outside the kernel a match needs this arm,
            // though the arms above are every variant of this version.
            #[allow(unreachable_patterns)]
            _ => unreachable!("with_model! has an arm for every SceneModel variant"),
        }
    }};
}

/// A validated scene, ready to run.
///
/// Immutable: its fields are private and were checked together by [`Scene::new`], so a
/// scene can never hold, say, output times the schema would reject or dense output with an
/// integrator that has none. To change a scene, either edit its [`SceneFile`] and validate
/// again (`Scene::new(spec)`), or use [`Scene::with_times`] / [`Scene::with_output`], which
/// re-check what they change and return a new scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The scene as parsed (with any command-line overrides applied).
    spec: SceneFile,
    /// The model.
    model: SceneModel,
    /// The integrator.
    method: Method,
    /// The output times.
    times: Vec<f64>,
    /// How samples are produced (from `output.mode`).
    output: OutputMode,
    /// The events to locate (from `events`).
    events: Vec<Event>,
}

/// Samples at `t = n/f`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Strobe {
    /// Period index `n` of each sample.
    pub n: Vec<u64>,
    /// The samples at `t = n / f`.
    #[serde(flatten)]
    pub samples: Samples,
}

/// The result of running a scene.
#[derive(Debug, Clone, Serialize)]
pub struct Trajectory {
    /// alpha and theta at each output time.
    #[serde(flatten)]
    pub samples: Samples,
    /// Stroboscopic samples at every whole period in `[0, end]`.
    pub strobe: Strobe,
    /// Events found (empty unless the scene asks for events).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub events: Vec<EventHit>,
    /// Work statistics.
    pub stats: Stats,
}

/// An event found in a run.
#[derive(Debug, Clone, Serialize)]
pub struct EventHit {
    /// Index into the scene's `events` list.
    pub event: usize,
    /// Its kind.
    pub kind: EventKindSpec,
    /// Time of the root.
    pub t: f64,
    /// alpha there.
    pub alpha: f64,
    /// theta there.
    pub theta: f64,
    /// The crossing's direction.
    pub direction: Direction,
    /// Whether it ended the run.
    pub terminal: bool,
}

impl SceneFile {
    /// Parses a scene from JSON text; `source_name` is used in messages.
    ///
    /// Strict: the text is exactly one JSON object (a leading UTF-8 byte-order mark and
    /// surrounding whitespace are allowed); an array, a comment or anything after the object
    /// (a second document, garbage) is a [`SceneError::Schema`] naming what was found.
    pub fn parse(text: &str, source_name: &str) -> Result<Self, SceneError> {
        let schema = |message: String| SceneError::Schema {
            source_name: source_name.into(),
            message,
        };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        match text.trim_start().chars().next() {
            Some('{') => {}
            Some('/') | Some('#') => {
                return Err(schema(
                    "JSON has no comments: remove the comment lines".into(),
                ))
            }
            Some('[') => {
                return Err(schema(
                    "a scene is one JSON object {...}, not an array".into(),
                ))
            }
            None => {
                return Err(schema(
                    "the file is empty: a scene is one JSON object {...}".into(),
                ))
            }
            Some(_) => {
                return Err(schema(
                    "a scene is one JSON object {...}; the text does not start with `{`".into(),
                ))
            }
        }
        let de = &mut serde_json::Deserializer::from_str(text);
        let spec: Self = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
            let path = e.path().to_string();
            let message = if path == "." {
                e.inner().to_string()
            } else {
                format!("field `{path}`: {}", e.inner())
            };
            schema(message)
        })?;
        de.end().map_err(|e| {
            schema(format!(
                "content after the scene object ({e}): a scene file holds exactly one JSON object"
            ))
        })?;
        Ok(spec)
    }

    /// Reads and parses a scene file of at most [`MAX_SCENE_BYTES`]: a larger input (or an
    /// endless one such as `/dev/zero`) fails after reading one byte past the cap.
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        use std::io::Read;
        let io = |message: String| SceneError::Io {
            path: path.display().to_string(),
            message,
        };
        let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
        let mut bytes = Vec::new();
        file.take(MAX_SCENE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| io(e.to_string()))?;
        if bytes.len() as u64 > MAX_SCENE_BYTES {
            return Err(io(format!(
                "larger than the cap on scene files, {MAX_SCENE_BYTES} bytes (1 MiB)"
            )));
        }
        let text = String::from_utf8(bytes).map_err(|e| io(format!("not UTF-8 text ({e})")))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// The scene's canonical JSON: fields in schema order, shortest round-trip floats. Two
    /// scenes that describe the same experiment give the same string; the harness hashes it
    /// (`vesicle_harness::provenance::SceneHash`) for the scene hash of golden files and
    /// outputs.
    pub fn canonical_json(&self) -> String {
        serde_json::to_string(self).expect("a scene always serialises")
    }

    /// The shear protocol of the `flow` block.
    pub fn shear(&self) -> ShearProtocol {
        ShearProtocol {
            mean: self.flow.mean,
            amplitude: self.flow.amplitude,
            frequency: self.flow.frequency,
        }
    }
}

impl Scene {
    /// Validates a parsed scene and builds its model and integrator.
    pub fn new(spec: SceneFile) -> Result<Self, SceneError> {
        let shape = validate::shape_functions(&spec.vesicle)?;
        let alpha_max = shape.alpha_max();
        validate::validate(&spec, shape.alpha_max(), shape.alpha_rest())?;
        let viscosities = Viscosities {
            eta_in: spec.vesicle.eta_in,
            eta_mb: spec.vesicle.eta_mb,
        };
        let shear = spec.shear();
        let model = match (spec.vesicle.shape, shape) {
            (ShapeKind::Deformable, Shape::Fit(s)) => {
                SceneModel::Deformable(Deformable::new(s, viscosities, shear))
            }
            (ShapeKind::Deformable, Shape::Ellipsoid(s)) => {
                SceneModel::DeformableEllipsoid(Deformable::new(s, viscosities, shear))
            }
            (ShapeKind::Rigid, s) => {
                SceneModel::Fixed(FixedShape::rigid(s.as_dyn(), viscosities, shear))
            }
            (ShapeKind::Jeffery, s) => SceneModel::Fixed(FixedShape::jeffery(s.as_dyn(), shear)),
        };
        let method = validate::method(&spec.integrator)?;
        let times = output_times(spec.time.end, spec.time.samples);
        let output = spec.output.unwrap_or_default().mode;
        let events = scene_events(&spec.events, alpha_max)?;
        check_dense(&spec, &method, output, &events)?;
        Ok(Self {
            spec,
            model,
            method,
            times,
            output,
            events,
        })
    }

    /// Reads, parses and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Self, SceneError> {
        Self::new(SceneFile::read(path)?)
    }

    /// The scene as parsed (with any command-line overrides applied).
    pub fn spec(&self) -> &SceneFile {
        &self.spec
    }

    /// The model the scene selects.
    pub fn model(&self) -> &SceneModel {
        &self.model
    }

    /// The scene's integrator.
    pub fn method(&self) -> &Method {
        &self.method
    }

    /// The output times: [`output_times`] of the `time` block, or those given to
    /// [`Scene::with_times`].
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// How samples are produced (from `output.mode`, or [`Scene::with_output`]).
    pub fn output(&self) -> OutputMode {
        self.output
    }

    /// The events to locate (from `events`).
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// The same scene sampled at `times` instead of the `time` block's even grid (e.g. the
    /// times stored in a golden file). The times are checked by the rule the schema applies
    /// to `time`: between 1 and [`MAX_SAMPLES`] of them, finite, strictly increasing from
    /// `t >= 0` up to a last time in the range of `time.end` (and at most `MAX_SAMPLES`
    /// shear periods). The `spec` is kept as parsed, so the scene hash is unchanged.
    pub fn with_times(&self, times: Vec<f64>) -> Result<Scene, SceneError> {
        validate::times(&self.spec, &times)?;
        Ok(Scene {
            times,
            ..self.clone()
        })
    }

    /// The same scene with output mode `mode`; dense output needs an integrator with a dense
    /// solution (as in [`Scene::new`]).
    pub fn with_output(&self, mode: OutputMode) -> Result<Scene, SceneError> {
        check_dense(&self.spec, &self.method, mode, &self.events)?;
        Ok(Scene {
            output: mode,
            ..self.clone()
        })
    }

    /// The initial state of the scene's model: `[alpha, theta]` for a deformable vesicle
    /// (`N = 2`; alpha is NaN if the scene gives none), `[theta]` for a fixed shape (`N = 1`).
    /// [`with_model!`](crate::with_model) binds it with the model's own `N`.
    pub fn initial_state<const N: usize>(&self) -> [f64; N] {
        self.state_of(&self.spec.initial)
    }

    /// The state `[alpha, theta]` (or `[theta]`) of an initial condition; a start without
    /// `alpha` takes the scene's.
    fn state_of<const N: usize>(&self, start: &InitialSpec) -> [f64; N] {
        let alpha = start.alpha.or(self.spec.initial.alpha).unwrap_or(f64::NAN);
        std::array::from_fn(|i| if i + 1 == N { start.theta } else { alpha })
    }

    /// Integrates the scene with its integrator: the output times and every `t = n/f`.
    pub fn run(&self) -> Result<Trajectory, IntegrateError> {
        self.run_with(&self.method)
    }

    /// Integrates the scene with `method` as [`Scene::run_with`] does, recording each
    /// right-hand-side evaluation time in `clock` for a progress display on another thread
    /// ([`crate::model::Clocked`]): the same steps and the same result, bit for bit.
    pub fn run_clocked(
        &self,
        method: &Method,
        clock: &Clock,
    ) -> Result<Trajectory, IntegrateError> {
        crate::with_model!(self, |model, y0| self.run_reduced(
            &Clocked {
                model,
                watch: clock
            },
            y0,
            method
        ))
    }

    /// Integrates the scene with another integrator.
    ///
    /// The run starts from the initial angle reduced toward zero modulo `pi`,
    /// `theta = r + k pi` ([`crate::model::trig::reduce_mod_pi`]), and adds `k pi` back to
    /// every output angle: the model is `pi`-periodic in `theta`, so this is the same
    /// trajectory, but a start such as `theta = -1e6` no longer carries `ulp(1e6) = 1.2e-10`
    /// of rounding into every stage (which no tolerance below about 1e-10 can pass). A start
    /// with `|theta| < pi` runs as given, bit for bit.
    pub fn run_with(&self, method: &Method) -> Result<Trajectory, IntegrateError> {
        crate::with_model!(self, |model, y0| self.run_reduced(model, y0, method))
    }

    /// [`Scene::run_on`] from `y0` with its angle reduced modulo `pi` and the whole turns
    /// added back to the result (see [`Scene::run_with`]).
    fn run_reduced<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        y0: [f64; N],
        method: &Method,
    ) -> Result<Trajectory, IntegrateError> {
        let (y0, turns) = reduced_start(y0);
        self.run_on(model, y0, method)
            .map(|traj| traj.with_turns(turns))
    }

    /// [`Scene::run_with`] from each of `starts` in place of the scene's initial condition,
    /// one result per start, in order, on the thread pool. Each is bit for bit the run of the
    /// scene with that initial condition; with one of our explicit pairs and exact output
    /// without events (the common case of an ensemble of starts) the starts run
    /// [`crate::model::lanes::LANES`] at a time ([`crate::integrate::batch`]). A start outside
    /// the model's domain is that start's error.
    pub fn run_batch(
        &self,
        method: &Method,
        starts: &[InitialSpec],
    ) -> Vec<Result<Trajectory, IntegrateError>> {
        crate::with_model!(self, |model, _y0| {
            let (states, turns): (Vec<_>, Vec<_>) = starts
                .iter()
                .map(|s| reduced_start(self.state_of(s)))
                .unzip();
            let runs = if self.spec.noise.is_none()
                && self.output == OutputMode::Exact
                && self.events.is_empty()
            {
                run_model_many(model, &states, method, &self.times, &self.spec.shear())
            } else {
                states
                    .par_iter()
                    .map(|y0| self.run_on(model, *y0, method))
                    .collect()
            };
            runs.into_iter()
                .zip(turns)
                .map(|(run, k)| run.map(|traj| traj.with_turns(k)))
                .collect()
        })
    }

    /// The run of [`Scene::run_with`] on `field` in place of the scene's model: for a wrapper
    /// of that model (a progress clock, a recorder of the evaluated states), which
    /// [`with_model!`](crate::with_model) hands out together with `y0`, the scene's initial
    /// state. Any other field is integrated over the scene's times and output as well; the
    /// result then describes that field, not the scene. `y0` is integrated as given (no
    /// reduction of the angle, as in [`Scene::run_with`]).
    pub fn run_on<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        y0: [f64; N],
        method: &Method,
    ) -> Result<Trajectory, IntegrateError> {
        if self.spec.noise.is_some() {
            return Err(IntegrateError::InvalidSetting {
                field: "noise",
                value: "given".into(),
                allowed: "absent for a deterministic run (a noisy scene is read by `vesicle distribution`)",
            });
        }
        let shear = self.spec.shear();
        if self.output == OutputMode::Exact && self.events.is_empty() {
            return run_model(model, y0, method, &self.times, &shear);
        }
        let mut traj = run_model_dense(
            model,
            y0,
            method,
            &self.times,
            &shear,
            self.output,
            &self.events,
        )?;
        for hit in &mut traj.events {
            hit.kind = self.spec.events[hit.event].kind;
        }
        Ok(traj)
    }

    /// `(alpha_max, alpha_rest)` of the scene's own shape functions (the paper's fits or the
    /// ellipsoid family at its V*), for a deformable vesicle; `None` for rigid and Jeffery
    /// vesicles, whose state has no alpha.
    pub fn shape_bounds(&self) -> Option<(f64, f64)> {
        match &self.model {
            SceneModel::Deformable(m) => Some((m.alpha_max(), m.shape.alpha_rest())),
            SceneModel::DeformableEllipsoid(m) => Some((m.alpha_max(), m.shape.alpha_rest())),
            SceneModel::Fixed(_) => None,
        }
    }

    /// Model facts for the output document.
    pub fn model_summary(&self) -> serde_json::Value {
        match &self.model {
            SceneModel::Deformable(m) => deformable_summary(m),
            SceneModel::DeformableEllipsoid(m) => deformable_summary(m),
            SceneModel::Fixed(m) => serde_json::json!({
                "name": m.kind,
                "state": ["theta"],
                "alpha": m.alpha,
                "B": m.b,
            }),
        }
    }
}

/// Dense output and events need an integrator with a dense solution (RK4 or an explicit
/// pair).
fn check_dense(
    spec: &SceneFile,
    method: &Method,
    output: OutputMode,
    events: &[Event],
) -> Result<(), SceneError> {
    if (output == OutputMode::Dense || !events.is_empty())
        && !matches!(method, Method::Rk4(_) | Method::Explicit(_))
    {
        return Err(SceneError::invalid(
            "integrator.method",
            spec.integrator.method.as_str(),
            "rk4, dop853, verner7 or verner9 for dense output and events (the diffsol methods have no continuous extension)",
        ));
    }
    Ok(())
}

fn deformable_summary<S: ShapeFunctions>(m: &Deformable<S>) -> serde_json::Value {
    serde_json::json!({
        "name": "deformable",
        "state": ["alpha", "theta"],
        "shape_functions": m.shape.name(),
        "reduced_volume": m.shape.reduced_volume(),
        "alpha_max": m.alpha_max(),
        "alpha_rest": m.shape.alpha_rest(),
        "relaxation_coefficient": crate::model::relaxation_coefficient(m.viscosities, m.shape.reduced_volume()),
        "shear_coupling": crate::model::shear_coupling(m.viscosities),
    })
}

/// The library events of a scene's `events` list (`alpha_max` of the scene's shape).
fn scene_events(specs: &[EventSpec], alpha_max: f64) -> Result<Vec<Event>, SceneError> {
    specs
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let need = |v: Option<f64>, name: &str, allowed: &str| {
                v.filter(|x| x.is_finite()).ok_or_else(|| {
                    SceneError::invalid(format!("events[{i}].{name}"), format!("{v:?}"), allowed)
                })
            };
            let base = match e.kind {
                EventKindSpec::ThetaCrossing => Event::new(EventKind::ThetaCrossing {
                    angle: need(e.angle, "angle", "a finite angle in radians")?,
                }),
                EventKindSpec::AlphaExtremum => Event::new(EventKind::AlphaExtremum),
                EventKindSpec::ThetaExtremum => Event::new(EventKind::ThetaExtremum),
                EventKindSpec::AlphaNearZero | EventKindSpec::AlphaNearMax => {
                    let d = need(e.distance, "distance", "0 < distance < alpha_max")?;
                    if !(d > 0.0 && d < alpha_max) {
                        return Err(SceneError::invalid(
                            format!("events[{i}].distance"),
                            d.to_string(),
                            "0 < distance < alpha_max",
                        ));
                    }
                    if e.kind == EventKindSpec::AlphaNearZero {
                        Event::alpha_near_zero(d)
                    } else {
                        Event::alpha_near_max(alpha_max, d)
                    }
                }
            };
            Ok(Event {
                direction: e.direction.unwrap_or(base.direction),
                terminal: e.terminal,
                ..base
            })
        })
        .collect()
}

/// The shape functions a scene selected.
pub(crate) enum Shape {
    /// The paper's fits.
    Fit(PaperFitV09),
    /// The ellipsoid family.
    Ellipsoid(EllipsoidFamily),
}

impl Shape {
    fn as_dyn(&self) -> &dyn ShapeFunctions {
        match self {
            Shape::Fit(s) => s,
            Shape::Ellipsoid(s) => s,
        }
    }
    pub(crate) fn alpha_max(&self) -> f64 {
        self.as_dyn().alpha_max()
    }
    pub(crate) fn alpha_rest(&self) -> f64 {
        self.as_dyn().alpha_rest()
    }
}

/// A start with its angle (the last component, as [`Scene::initial_state`] orders it)
/// reduced toward zero modulo `pi`, and the whole turns `k` to add back
/// ([`Trajectory::with_turns`]); see [`Scene::run_with`].
fn reduced_start<const N: usize>(mut y0: [f64; N]) -> ([f64; N], f64) {
    let (r, k) = crate::model::trig::reduce_mod_pi(y0[N - 1]);
    y0[N - 1] = r;
    (y0, k)
}

impl Trajectory {
    /// The trajectory with `k pi` added to every angle (samples, strobe, events), exactly as
    /// [`crate::model::trig::unreduce_mod_pi`] adds it: the run from `theta + k pi` of a
    /// model `pi`-periodic in `theta`. `k = 0` changes nothing.
    fn with_turns(mut self, k: f64) -> Self {
        if k != 0.0 {
            let add = |theta: &mut f64| *theta = crate::model::trig::unreduce_mod_pi(*theta, k);
            self.samples.theta_mut().iter_mut().for_each(add);
            self.strobe.samples.theta_mut().iter_mut().for_each(add);
            self.events.iter_mut().for_each(|hit| add(&mut hit.theta));
        }
        self
    }
}

/// `samples` evenly spaced times from 0 to `end` inclusive, each computed from its index.
pub fn output_times(end: f64, samples: usize) -> Vec<f64> {
    match samples {
        0 => Vec::new(),
        1 => vec![end],
        n => (0..n)
            .map(|i| {
                if i + 1 == n {
                    end
                } else {
                    end * i as f64 / (n - 1) as f64
                }
            })
            .collect(),
    }
}

/// One stop of a run: its time, and which output sample and which stroboscopic sample (if
/// any) it is.
pub type Stop = (f64, Option<usize>, Option<usize>);

/// Merges output times and stroboscopic times `(n, n/f)` into one sorted stop list, treating
/// times within a relative 1e-12 as one stop (the stroboscopic value wins, so strobe samples
/// are at `n/f` exactly).
pub fn merge_stops(times: &[f64], strobe_times: &[(u64, f64)]) -> Vec<Stop> {
    let mut stops = Vec::with_capacity(times.len() + strobe_times.len());
    let (mut i, mut j) = (0, 0);
    while i < times.len() || j < strobe_times.len() {
        let ts = times.get(i).copied().unwrap_or(f64::INFINITY);
        let tn = strobe_times.get(j).map(|s| s.1).unwrap_or(f64::INFINITY);
        if (ts - tn).abs() <= 1e-12 * ts.abs().max(1.0) {
            stops.push((tn, Some(i), Some(j)));
            i += 1;
            j += 1;
        } else if ts < tn {
            stops.push((ts, Some(i), None));
            i += 1;
        } else {
            stops.push((tn, None, Some(j)));
            j += 1;
        }
    }
    stops
}

/// Runs one model over the union of `times` and the stroboscopic times of `shear`, and
/// splits the result back into samples and strobe.
pub fn run_model<const N: usize, M: VectorField<N>>(
    model: &M,
    y0: [f64; N],
    method: &Method,
    times: &[f64],
    shear: &ShearProtocol,
) -> Result<Trajectory, IntegrateError> {
    let stops = StrobeStops::new(times, shear);
    let solution = method.integrate(model, 0.0, y0, &stops.times)?;
    Ok(stops.split(model, times, solution))
}

/// [`run_model`] from each of `starts`, one result per start in order
/// ([`Method::integrate_many`]: lane batches for our explicit pairs, bit for bit the same).
pub fn run_model_many<const N: usize, M: LaneField<N>>(
    model: &M,
    starts: &[[f64; N]],
    method: &Method,
    times: &[f64],
    shear: &ShearProtocol,
) -> Vec<Result<Trajectory, IntegrateError>> {
    let stops = StrobeStops::new(times, shear);
    method
        .integrate_many(model, 0.0, starts, &stops.times)
        .into_iter()
        .map(|r| r.map(|solution| stops.split(model, times, solution)))
        .collect()
}

/// The stops of [`run_model`]: the union of the output times and the stroboscopic times.
struct StrobeStops {
    strobe_times: Vec<(u64, f64)>,
    stops: Vec<Stop>,
    times: Vec<f64>,
}

impl StrobeStops {
    fn new(times: &[f64], shear: &ShearProtocol) -> Self {
        let end = times.last().copied().unwrap_or(0.0);
        let strobe_times = shear.stroboscopic_times(0.0, end);
        let stops = merge_stops(times, &strobe_times);
        let times = stops.iter().map(|s| s.0).collect();
        Self {
            strobe_times,
            stops,
            times,
        }
    }

    /// The solution at the stops split back into samples at `times` and the strobe.
    fn split<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        times: &[f64],
        solution: Solution<N>,
    ) -> Trajectory {
        let Solution { y, stats, .. } = solution;
        let (mut alphas, mut thetas) = (vec![0.0; times.len()], vec![0.0; times.len()]);
        let mut strobe = Strobe::default();
        for (state, &(t, si, sj)) in y.iter().zip(&self.stops) {
            let (alpha, theta) = model.observe(state);
            if let Some(si) = si {
                alphas[si] = alpha;
                thetas[si] = theta;
            }
            if let Some(sj) = sj {
                strobe.n.push(self.strobe_times[sj].0);
                strobe.samples.push(t, alpha, theta);
            }
        }
        Trajectory {
            samples: Samples::from_equal(times.to_vec(), alphas, thetas),
            strobe,
            events: Vec::new(),
            stats,
        }
    }
}

/// Runs one model with dense output and events: the integrator lands exactly on every
/// stroboscopic time (and, in [`OutputMode::Exact`], on every output time); in
/// [`OutputMode::Dense`] the other samples are evaluated on the dense solution. A terminal
/// event ends the trajectory at the last sample before it.
pub fn run_model_dense<const N: usize, M: VectorField<N>>(
    model: &M,
    y0: [f64; N],
    method: &Method,
    times: &[f64],
    shear: &ShearProtocol,
    mode: OutputMode,
    events: &[Event],
) -> Result<Trajectory, IntegrateError> {
    let end = times.last().copied().unwrap_or(0.0);
    let strobe_times = shear.stroboscopic_times(0.0, end);
    let landing: &[f64] = if mode == OutputMode::Exact {
        times
    } else {
        &[]
    };
    let mut stops = merge_stops(landing, &strobe_times);
    if mode == OutputMode::Dense && stops.last().is_none_or(|s| s.0 < end) {
        stops.push((end, None, None));
    }
    let stop_times: Vec<f64> = stops.iter().map(|s| s.0).collect();
    let dense = method.integrate_dense(model, 0.0, y0, &stop_times, events)?;
    let (_, t_reached) = dense.span();
    let mut traj = Trajectory {
        samples: Samples::with_capacity(times.len()),
        strobe: Strobe::default(),
        events: Vec::new(),
        stats: dense.stats,
    };
    for (state, &(t, _, sj)) in dense.stop_y.iter().zip(&stops) {
        if let Some(sj) = sj {
            let (alpha, theta) = model.observe(state);
            traj.strobe.n.push(strobe_times[sj].0);
            traj.strobe.samples.push(t, alpha, theta);
        }
    }
    let reached: Vec<f64> = times
        .iter()
        .copied()
        .take_while(|&t| t <= t_reached)
        .collect();
    let states: Vec<[f64; N]> = match mode {
        OutputMode::Exact => dense
            .stop_y
            .iter()
            .zip(&stops)
            .filter(|(_, s)| s.1.is_some())
            .map(|(y, _)| *y)
            .collect(),
        OutputMode::Dense => {
            let start = std::time::Instant::now();
            let mut ys = dense.eval_many(&reached)?;
            // Samples on a stroboscopic time (within merge_stops' relative 1e-12) take its
            // exact landing.
            for (y, s) in dense.stop_y.iter().zip(&stops) {
                let Some(j) = s.2 else { continue };
                let tn = strobe_times[j].1;
                let k = reached.partition_point(|&t| t < tn - 1e-12 * tn.abs().max(1.0));
                if reached
                    .get(k)
                    .is_some_and(|&t| (t - tn).abs() <= 1e-12 * t.abs().max(1.0))
                {
                    ys[k] = *y;
                }
            }
            traj.stats.wall_seconds += start.elapsed().as_secs_f64();
            ys
        }
    };
    for (t, y) in reached.iter().zip(&states) {
        let (alpha, theta) = model.observe(y);
        traj.samples.push(*t, alpha, theta);
    }
    for r in &dense.events {
        let (alpha, theta) = model.observe(&r.y);
        traj.events.push(EventHit {
            event: r.event,
            kind: EventKindSpec::AlphaExtremum,
            t: r.t,
            alpha,
            theta,
            direction: r.direction,
            terminal: events[r.event].terminal,
        });
    }
    Ok(traj)
}
