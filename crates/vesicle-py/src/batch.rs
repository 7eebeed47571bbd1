//! `run` and `run_many`: integrate scenes with the GIL released. A batch runs on a local rayon
//! pool; each scene is integrated independently, so the results (in input order) are the same
//! bits for any number of threads.

use crate::errors::{guard, integrate_error, work_error, work_limit, AccuracyWarning, Panic};
use crate::scene::PyScene;
use crate::trajectory::PyTrajectory;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;
use rayon::prelude::*;
use vesicle_ks::error::IntegrateError;
use vesicle_ks::scene::accuracy::{self, Accuracy};
use vesicle_ks::scene::{Scene, Trajectory};

/// A run and its error estimate, or its failure with the advice of
/// [`accuracy::instability_hint`].
type Outcome =
    Result<Result<(Trajectory, Option<Accuracy>), (IntegrateError, Option<String>)>, Panic>;

/// Runs `scene` and, when `check`, its accuracy check ([`accuracy::estimate`]), exactly as
/// `vesicle run` does; a failure carries the instability advice the CLI appends.
fn run_checked(scene: &Scene, check: bool) -> Outcome {
    guard(|| match scene.run() {
        Ok(traj) => {
            let acc = check.then(|| accuracy::estimate(scene, &traj));
            Ok((traj, acc))
        }
        Err(e) => {
            let hint = accuracy::instability_hint(scene, &e);
            Err((e, hint))
        }
    })
}

/// The Python result of an [`Outcome`]: the trajectory (its accuracy warnings issued as
/// `AccuracyWarning`), or the exception.
fn to_python(
    py: Python<'_>,
    outcome: Outcome,
    scene: &Bound<'_, PyScene>,
) -> PyResult<PyTrajectory> {
    match outcome? {
        Ok((traj, acc)) => {
            if let Some(acc) = &acc {
                for w in &acc.warnings {
                    PyErr::warn(
                        py,
                        &py.get_type::<AccuracyWarning>(),
                        &std::ffi::CString::new(w.as_str()).unwrap_or_default(),
                        1,
                    )?;
                }
            }
            PyTrajectory::from_kernel(py, traj, acc, scene.clone().unbind())
        }
        Err((e, hint)) => Err(integrate_error(py, &e, hint.as_deref())),
    }
}

/// Runs one `Scene` object with the GIL released.
pub fn run_scene(
    scene: &Bound<'_, PyScene>,
    max_work: Option<f64>,
    accuracy: bool,
) -> PyResult<PyTrajectory> {
    let py = scene.py();
    let inner = &scene.get().inner;
    accuracy::check_work(inner, work_limit(max_work)?, accuracy)
        .map_err(|e| work_error(py, &e, ""))?;
    let outcome = py.detach(|| run_checked(inner, accuracy));
    to_python(py, outcome, scene)
}

/// Integrate one scene, exactly as `vesicle run SCENE` does (same numbers to the last bit),
/// and, with accuracy=True (the default), estimate its global error as the CLI does: the
/// same scene again at dt/2 (rk4, Richardson) or rtol/10 (adaptive) on the same stops. The
/// estimate is Trajectory.accuracy and its warnings Trajectory.warnings, each also issued as
/// vesicle_ks.AccuracyWarning. accuracy=False skips the check (half to a third of the
/// work) and leaves accuracy None.
///
/// `scene` is a dict in the README's JSON schema, a JSON string, a path to a scene file
/// (os.PathLike) or a vesicle_ks.Scene. The GIL is released while the kernel integrates, so
/// Python threads calling run() proceed in parallel.
///
/// Raises ValueError for an invalid scene (the CLI's message, naming the field and its
/// allowed range), vesicle_ks.WorkLimitError (a ValueError) when the estimated work exceeds
/// max_work integrator steps (default 1e8, a few minutes), TypeError for something that is
/// not a scene, and vesicle_ks.IntegrationError (a RuntimeError with attributes t, state,
/// kind, reason) when the integration fails numerically.
#[pyfunction]
#[pyo3(signature = (scene, max_work = None, accuracy = true))]
pub fn run(
    scene: &Bound<'_, PyAny>,
    max_work: Option<f64>,
    accuracy: bool,
) -> PyResult<PyTrajectory> {
    run_scene(&PyScene::coerce(scene)?, max_work, accuracy)
}

/// Integrate many scenes in parallel on a local pool of `threads` worker threads (None: one
/// per available core) with the GIL released. Results are in input order and bit-identical
/// for any thread count (each scene is integrated on its own; only stats['wall_seconds']
/// varies).
///
/// Every scene is validated, and its work bounded by max_work (as for run()), before anything
/// runs: an invalid one raises ValueError naming its index (`scenes[3]: invalid scene field
/// ...`), one over the bound WorkLimitError naming it too. accuracy as for run(). A numerical failure raises the
/// IntegrationError of the first failed scene in input order (its `index` attribute says
/// which) with errors="raise", or with errors="return" takes that scene's place in the list
/// as the exception object, so one bad point does not lose the batch.
#[pyfunction]
#[pyo3(signature = (scenes, threads = None, errors = "raise", max_work = None, accuracy = true))]
pub fn run_many<'py>(
    py: Python<'py>,
    scenes: &Bound<'py, PyAny>,
    threads: Option<usize>,
    errors: &str,
    max_work: Option<f64>,
    accuracy: bool,
) -> PyResult<Bound<'py, PyList>> {
    let limit = work_limit(max_work)?;
    let raise = match errors {
        "raise" => true,
        "return" => false,
        other => {
            return Err(PyValueError::new_err(format!(
                "invalid errors = {other:?}: allowed \"raise\" or \"return\""
            )))
        }
    };
    let threads = match threads {
        Some(0) => {
            return Err(PyValueError::new_err(
                "invalid threads = 0: allowed None or threads >= 1",
            ))
        }
        Some(n) => n,
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    };
    let mut objects = Vec::new();
    for (i, item) in scenes.try_iter()?.enumerate() {
        let item = item?;
        let scene = PyScene::coerce(&item).map_err(|e| {
            if e.is_instance_of::<PyValueError>(py) {
                PyValueError::new_err(format!("scenes[{i}]: {}", e.value(py)))
            } else {
                e
            }
        })?;
        accuracy::check_work(&scene.get().inner, limit, accuracy)
            .map_err(|e| work_error(py, &e, &format!("scenes[{i}]: ")))?;
        objects.push(scene);
    }
    let kernel: Vec<&vesicle_ks::scene::Scene> = objects.iter().map(|s| &s.get().inner).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {threads} threads: {e}")))?;
    let outcomes: Vec<Outcome> = py.detach(|| {
        pool.install(|| {
            kernel
                .par_iter()
                .map(|scene| run_checked(scene, accuracy))
                .collect()
        })
    });
    let out = PyList::empty(py);
    for (i, (outcome, scene)) in outcomes.into_iter().zip(&objects).enumerate() {
        let outcome = Ok(outcome?); // a panic in the kernel (a bug) raises at once
        match to_python(py, outcome, scene) {
            Ok(traj) => out.append(traj)?,
            // an AccuracyWarning turned into an error by the warnings filter
            Err(err) if err.is_instance_of::<AccuracyWarning>(py) => return Err(err),
            Err(err) => {
                if err
                    .get_type(py)
                    .is(py.get_type::<crate::errors::IntegrationError>())
                {
                    err.value(py).setattr("index", i)?;
                }
                if raise {
                    return Err(err);
                }
                out.append(err.value(py))?;
            }
        }
    }
    Ok(out)
}
