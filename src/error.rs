//! Error types, one per layer, with structured fields. Nothing in the library panics on user
//! input; the CLI maps [`SceneError`] to exit code 2 and [`IntegrateError`] to exit code 1.

use crate::model::DomainViolation;
use thiserror::Error;

/// A numerical failure of an integrator. Each variant says where (time and state) and why.
#[derive(Debug, Clone, Error, PartialEq)]
#[non_exhaustive]
pub enum IntegrateError {
    /// A step (or a stage of one) left the model's domain.
    #[error("state left the model's domain at t = {t}: {reason} (state {state:?})")]
    DomainExit {
        /// Time of the offending step's start (fixed step) or of the rejected state.
        t: f64,
        /// The offending state.
        state: Vec<f64>,
        /// Which boundary was crossed.
        reason: DomainViolation,
    },
    /// The adaptive step size fell below what the floating-point time axis resolves.
    #[error("step size underflow at t = {t} (h = {h:e}) with state {state:?}: the problem is too stiff or singular here")]
    StepSizeUnderflow {
        /// Time where the step size collapsed.
        t: f64,
        /// The last attempted step size.
        h: f64,
        /// State at that time.
        state: Vec<f64>,
    },
    /// The run needs more steps than the bound `max_steps`.
    #[error("more than max_steps = {max_steps} steps needed (stopped at t = {t} of {t_end}); raise integrator.max_steps or loosen the tolerance")]
    TooManySteps {
        /// The bound.
        max_steps: u64,
        /// Where the run stopped.
        t: f64,
        /// Where it should have ended.
        t_end: f64,
    },
    /// The integrator was configured with values it cannot use.
    #[error("invalid integrator setting `{field}` = {value}: {allowed}")]
    InvalidSetting {
        /// Name of the setting.
        field: &'static str,
        /// Its value.
        value: String,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A dense solution was evaluated outside its span (dense output never extrapolates,
    /// forward or backward).
    #[error("t = {t} is outside the dense solution's span [{t0}, {t_end}]")]
    OutsideSpan {
        /// The requested time.
        t: f64,
        /// Start of the span.
        t0: f64,
        /// End of the span.
        t_end: f64,
    },
    /// A failure reported by the diffsol backend that has no structured counterpart above.
    #[error("{method} failed at t = {t}: {message}")]
    Backend {
        /// Integrator name.
        method: &'static str,
        /// Time reached.
        t: f64,
        /// diffsol's message.
        message: String,
    },
}

/// An invalid scene: names the field, the value and the allowed range.
#[derive(Debug, Clone, Error, PartialEq)]
#[non_exhaustive]
pub enum SceneError {
    /// A field is outside its allowed range.
    #[error("invalid scene field `{field}` = {value}: allowed {allowed}")]
    Invalid {
        /// Dotted path of the field, e.g. `vesicle.eta_in`.
        field: String,
        /// The value given.
        value: String,
        /// The allowed range or set.
        allowed: String,
    },
    /// The JSON does not parse into the schema (unknown field, wrong type, missing field).
    #[error("scene {source_name} does not match the schema: {message}")]
    Schema {
        /// File name or `<string>`.
        source_name: String,
        /// serde's message, which names the field and position.
        message: String,
    },
    /// The scene file cannot be read.
    #[error("cannot read scene {path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        message: String,
    },
}

impl SceneError {
    /// Shorthand for [`SceneError::Invalid`].
    pub fn invalid(
        field: impl Into<String>,
        value: impl FieldValue,
        allowed: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            field: field.into(),
            value: value.echo(),
            allowed: allowed.into(),
        }
    }
}

/// How a value is echoed in a message: numbers in their shortest round-trip form, with an
/// exponent when large or small (`1e300`, `-1e-300`, not 300 digits), text as given.
pub trait FieldValue {
    /// The value as the message shows it.
    fn echo(&self) -> String;
}

impl FieldValue for f64 {
    fn echo(&self) -> String {
        short(*self)
    }
}

macro_rules! field_value_display {
    ($($t:ty),*) => {$(
        impl FieldValue for $t {
            fn echo(&self) -> String {
                self.to_string()
            }
        }
    )*};
}
field_value_display!(&str, String, u64, usize, u32, i32, i64);

/// The shorter of the plain (`{}`) and the scientific (`{:e}`) form of `v`; both read back as
/// `v`. So `1e300` is echoed as `1e300`, `1e6` as `1e6`, `0.5` as `0.5` and `-1` as `-1`.
pub fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let plain = format!("{v}");
    let exp = format!("{v:e}");
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

/// Every failure of the kernel, one variant per layer: what a downstream tool matches on when
/// it does not care which layer failed. Each layer's own error converts into it with `?`.
#[derive(Debug, Clone, Error, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// An invalid scene or setting (the CLI's exit code 2).
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// A numerical failure of an integrator (the CLI's exit code 1).
    #[error(transparent)]
    Integrate(#[from] IntegrateError),
    /// A failure of the shape geometry (ellipsoid family) at a reduced volume.
    #[error(transparent)]
    Geometry(#[from] crate::model::geometry::GeometryError),
    /// An analysis that cannot run on its input (no periodic shear, wrong dimension, ...).
    #[error(transparent)]
    Analysis(#[from] crate::analysis::error::AnalysisError),
    /// Sample arrays of unequal lengths ([`crate::Samples::new`]).
    #[error(transparent)]
    Samples(#[from] crate::integrate::SamplesError),
}

/// `Result` with the umbrella [`enum@Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
