//! Every kernel error mapped to a Python exception, so nothing crosses the FFI boundary as a
//! panic or an opaque message:
//!
//! | kernel | Python |
//! |---|---|
//! | [`SceneError`] (bad field, schema, unreadable file) | `ValueError`, the CLI's message |
//! | [`IntegrateError::InvalidSetting`] (the CLI's exit code 2) | `ValueError` |
//! | any other [`IntegrateError`] (the CLI's exit code 1) | `vesicle_ks.IntegrationError` with `t`, `state`, `kind`, `reason` |
//! | [`GeometryError`] | `ValueError` |
//! | a panic inside the kernel (a bug) | `RuntimeError` naming it as such |

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use vesicle_ks::error::{IntegrateError, SceneError};
use vesicle_ks::model::geometry::GeometryError;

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
pub fn integrate_error(py: Python<'_>, e: &IntegrateError) -> PyErr {
    if matches!(e, IntegrateError::InvalidSetting { .. }) {
        return PyValueError::new_err(e.to_string());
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
    let err = IntegrationError::new_err(e.to_string());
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
pub fn guard<T>(f: impl FnOnce() -> T) -> Result<T, Panic> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic payload".into());
        Panic(message)
    })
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
