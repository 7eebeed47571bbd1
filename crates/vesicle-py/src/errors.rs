//! Every kernel error mapped to a Python exception, so nothing crosses the FFI boundary as a
//! panic or an opaque message:
//!
//! | kernel | Python |
//! |---|---|
//! | [`SceneError`] (bad field, schema, unreadable file) | `ValueError`, the CLI's message |
//! | [`IntegrateError::InvalidSetting`] (the CLI's exit code 2) | `ValueError` |
//! | any other [`IntegrateError`] (the CLI's exit code 1) | `vesicle_ks.IntegrationError` with `t`, `state`, `kind`, `reason` |
//! | [`GeometryError`] | `ValueError` |
//! | [`WorkExceeded`] (estimated work over `max_work`; the CLI's exit code 2) | `vesicle_ks.WorkLimitError` (a `ValueError`) with `estimate`, `limit` |
//! | a panic inside the kernel (a bug) | `RuntimeError` naming it as such |

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use vesicle_ks::error::{IntegrateError, SceneError};
use vesicle_ks::model::geometry::GeometryError;
use vesicle_ks::scene::work::{WorkExceeded, DEFAULT_MAX_WORK};

pyo3::create_exception!(
    vesicle_ks,
    IntegrationError,
    pyo3::exceptions::PyRuntimeError,
    "A numerical failure of an integrator (the CLI's exit code 1).\n\n\
     Attributes:\n\
     - t: time of the failure (float, or None where the integrator does not say)\n\
     - state: the state there as a tuple of floats ((alpha, theta) or (theta,)), or None\n\
     - kind: 'domain_exit', 'step_size_underflow', 'too_many_steps', 'backend' or 'other'\n\
     - reason: for 'domain_exit', which boundary of the model's domain was crossed, else None\n\
     - index: in run_many, the position of the failed scene in the input, else None"
);

pyo3::create_exception!(
    vesicle_ks,
    WorkLimitError,
    pyo3::exceptions::PyValueError,
    "The estimated work of a call exceeds its bound (the CLI's exit code 2): every call \
     estimates its work from its inputs, in integrator steps, before it starts, and refuses \
     more than max_work (default 1e8, a few minutes). Pass a larger max_work= to run it anyway.\n\n\
     Attributes:\n\
     - estimate: the estimated work (integrator steps)\n\
     - limit: the bound it exceeds"
);

pyo3::create_exception!(
    vesicle_ks,
    AccuracyWarning,
    pyo3::exceptions::PyUserWarning,
    "A run's estimated global error exceeds the documented fraction (theta error above 1e-2 \
     rad, or alpha error above 1e-2 of its largest value), or its accuracy check failed: the \
     result may be wrong. The same warnings are in Trajectory.warnings; the estimate is \
     Trajectory.accuracy."
);

/// `max_work` (at least one step, finite), or the default bound [`DEFAULT_MAX_WORK`].
pub fn work_limit(max_work: Option<f64>) -> PyResult<f64> {
    match max_work {
        None => Ok(DEFAULT_MAX_WORK),
        Some(w) if w.is_finite() && w >= 1.0 => Ok(w),
        Some(w) => Err(PyValueError::new_err(format!(
            "invalid max_work = {}: allowed 1 <= max_work (finite, in integrator steps)",
            vesicle_ks::error::short(w)
        ))),
    }
}

/// [`WorkExceeded`] as `WorkLimitError`, its message (after `prefix`, e.g. `scenes[3]: `)
/// naming the Python keyword.
pub fn work_error(py: Python<'_>, e: &WorkExceeded, prefix: &str) -> PyErr {
    let message = prefix.to_string()
        + &e.to_string()
            .replace("`--max-work STEPS` on the command line", "max_work=STEPS");
    let err = WorkLimitError::new_err(message);
    let value = err.value(py);
    match value
        .setattr("estimate", e.estimate)
        .and_then(|_| value.setattr("limit", e.limit))
    {
        Ok(()) => err,
        Err(other) => other,
    }
}

/// The `ValueError` of an invalid scene: the same text the CLI prints after `error: `.
pub fn scene_error(e: &SceneError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The `ValueError` of an invalid geometry request (the CLI's `vesicle geometry` wording).
pub fn geometry_error(e: &GeometryError) -> PyErr {
    PyValueError::new_err(format!("invalid geometry request: {e}"))
}

/// A numerical failure as `IntegrationError` (with `t`, `state`, `kind`, `reason` set), or an
/// invalid integrator setting as `ValueError`.
/// `hint` (the advice of [`vesicle_ks::scene::accuracy::instability_hint`]) is appended to the
/// message as the CLI appends it.
/// `prefix` (e.g. `scenes[3]: ` in run_many) goes before the message.
pub fn integrate_error(
    py: Python<'_>,
    e: &IntegrateError,
    hint: Option<&str>,
    prefix: &str,
) -> PyErr {
    if matches!(e, IntegrateError::InvalidSetting { .. }) {
        return PyValueError::new_err(format!("{prefix}{e}"));
    }
    let (t, state, kind, reason): (Option<f64>, Option<Vec<f64>>, &str, Option<String>) = match e {
        IntegrateError::DomainExit { t, state, reason } => (
            Some(*t),
            Some(state.clone()),
            "domain_exit",
            Some(reason.to_string()),
        ),
        IntegrateError::StepSizeUnderflow { t, state, .. } => {
            (Some(*t), Some(state.clone()), "step_size_underflow", None)
        }
        IntegrateError::TooManySteps { t, .. } => (Some(*t), None, "too_many_steps", None),
        IntegrateError::Backend { t, .. } => (Some(*t), None, "backend", None),
        _ => (None, None, "other", None),
    };
    let err = IntegrationError::new_err(match hint {
        Some(h) => format!("{prefix}{e}; {h}"),
        None => format!("{prefix}{e}"),
    });
    let set = || -> PyResult<()> {
        let value = err.value(py);
        value.setattr("t", t)?;
        value.setattr(
            "state",
            state
                .map(|s| pyo3::types::PyTuple::new(py, s))
                .transpose()?,
        )?;
        value.setattr("kind", kind)?;
        value.setattr("reason", reason)?;
        value.setattr("index", py.None())?;
        Ok(())
    };
    match set() {
        Ok(()) => err,
        Err(other) => other,
    }
}

/// Runs `f`, turning a panic (a kernel bug; user input never panics) into an error message,
/// so it becomes a Python `RuntimeError` instead of unwinding into the interpreter.
///
/// The unwinding of an interrupted call ([`crate::interrupt::Interrupted`]) is no panic: it
/// passes on to the top of the call's worker thread ([`crate::interrupt::interruptible`]).
pub fn guard<T>(f: impl FnOnce() -> T) -> Result<T, Panic> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(value) => Ok(value),
        Err(payload) => match crate::interrupt::payload_panic(payload) {
            Ok(panic) => Err(panic),
            Err(interrupted) => std::panic::resume_unwind(interrupted),
        },
    }
}

/// A caught panic's message.
#[derive(Debug, Clone)]
pub struct Panic(pub String);

impl From<Panic> for PyErr {
    fn from(p: Panic) -> Self {
        PyRuntimeError::new_err(format!(
            "internal error in the vesicle-ks kernel (a bug, please report it): {}",
            p.0
        ))
    }
}
