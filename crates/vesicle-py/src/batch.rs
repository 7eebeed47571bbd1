//! `run` and `run_many`: integrate scenes with the GIL released. A batch runs on a local rayon
//! pool; each scene is integrated independently, so the results (in input order) are the same
//! bits for any number of threads.

use crate::errors::{guard, integrate_error, Panic};
use crate::scene::PyScene;
use crate::trajectory::PyTrajectory;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;
use rayon::prelude::*;
use vesicle_ks::error::IntegrateError;
use vesicle_ks::scene::Trajectory;

type Outcome = Result<Result<Trajectory, IntegrateError>, Panic>;

/// Runs one `Scene` object with the GIL released.
pub fn run_scene(scene: &Bound<'_, PyScene>) -> PyResult<PyTrajectory> {
    let py = scene.py();
    let inner = &scene.get().inner;
    let outcome: Outcome = py.detach(|| guard(|| inner.run()));
    match outcome? {
        Ok(traj) => PyTrajectory::from_kernel(py, traj, scene.clone().unbind()),
        Err(e) => Err(integrate_error(py, &e)),
    }
}

/// Integrate one scene, exactly as `vesicle run SCENE` does (same numbers to the last bit).
///
/// `scene` is a dict in the README's JSON schema, a JSON string, a path to a scene file
/// (os.PathLike) or a vesicle_ks.Scene. The GIL is released while the kernel integrates, so
/// Python threads calling run() proceed in parallel.
///
/// Raises ValueError for an invalid scene (the CLI's message, naming the field and its
/// allowed range), TypeError for something that is not a scene, and
/// vesicle_ks.IntegrationError (a RuntimeError with attributes t, state, kind, reason) when
/// the integration fails numerically.
#[pyfunction]
pub fn run(scene: &Bound<'_, PyAny>) -> PyResult<PyTrajectory> {
    run_scene(&PyScene::coerce(scene)?)
}

/// Integrate many scenes in parallel on a local pool of `threads` worker threads (None: one
/// per available core) with the GIL released. Results are in input order and bit-identical
/// for any thread count (each scene is integrated on its own; only stats['wall_seconds']
/// varies).
///
/// Every scene is validated before anything runs: an invalid one raises ValueError naming its
/// index (`scenes[3]: invalid scene field ...`). A numerical failure raises the
/// IntegrationError of the first failed scene in input order (its `index` attribute says
/// which) with errors="raise", or with errors="return" takes that scene's place in the list
/// as the exception object, so one bad point does not lose the batch.
#[pyfunction]
#[pyo3(signature = (scenes, threads = None, errors = "raise"))]
pub fn run_many<'py>(
    py: Python<'py>,
    scenes: &Bound<'py, PyAny>,
    threads: Option<usize>,
    errors: &str,
) -> PyResult<Bound<'py, PyList>> {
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
                .map(|scene| guard(|| scene.run()))
                .collect()
        })
    });
    let out = PyList::empty(py);
    for (i, (outcome, scene)) in outcomes.into_iter().zip(&objects).enumerate() {
        match outcome? {
            Ok(traj) => {
                out.append(PyTrajectory::from_kernel(py, traj, scene.clone().unbind())?)?;
            }
            Err(e) => {
                let err = integrate_error(py, &e);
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
