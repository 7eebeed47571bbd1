//! `run` and `run_many`: integrate scenes with the GIL released. A batch runs on a local rayon
//! pool; each scene's results (in input order) are the bits of its own run for any number of
//! threads, including the scenes that differ only in their initial condition, which run
//! together in lane groups ([`run_all`]).

use crate::errors::{guard, integrate_error, work_error, work_limit, AccuracyWarning, Panic};
use crate::scene::PyScene;
use crate::trajectory::PyTrajectory;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyList;
use rayon::prelude::*;
use std::collections::HashMap;
use vesicle_ks::error::IntegrateError;
use vesicle_ks::integrate::batch::MIN_LANE_STARTS;
use vesicle_ks::scene::accuracy::{self, Accuracy};
use vesicle_ks::scene::{InitialSpec, Scene, Trajectory};

/// A run and its error estimate, or its failure with the advice of
/// [`accuracy::instability_hint`].
type Outcome =
    Result<Result<(Trajectory, Option<Accuracy>), (IntegrateError, Option<String>)>, Panic>;

/// Runs `scene` and, when `check`, its accuracy check ([`accuracy::estimate`]), exactly as
/// `vesicle run` does; a failure carries the instability advice the CLI appends.
fn run_checked(scene: &Scene, check: bool) -> Outcome {
    guard(|| scene.run()).and_then(|run| checked(scene, run, check))
}

/// Finishes a run as [`run_checked`] does: the accuracy check when `check`, the instability
/// advice on a failure.
fn checked(scene: &Scene, run: Result<Trajectory, IntegrateError>, check: bool) -> Outcome {
    guard(|| match run {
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

/// One unit of [`run_all`]'s work: a scene alone, or scenes equal but for their initial
/// condition.
enum Task {
    One(usize),
    Starts(Vec<usize>),
}

/// [`run_checked`] for every scene, in input order (call it with the GIL released). Scenes
/// that differ only in their initial condition (an ensemble of starts made from one template)
/// run together, at least [`MIN_LANE_STARTS`] of them, through [`Scene::run_batch`]: lane
/// groups for our explicit pairs, and each scene exactly the trajectory of its own run
/// (the kernel's batch property test), so only `stats["wall_seconds"]` can tell. The accuracy
/// checks stay per scene.
fn run_all(scenes: &[&Scene], check: bool) -> Vec<Outcome> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut by_template: HashMap<String, usize> = HashMap::new();
    for (i, scene) in scenes.iter().enumerate() {
        let mut template = scene.spec().clone();
        template.initial = InitialSpec {
            alpha: None,
            theta: 0.0,
        };
        let g = *by_template
            .entry(template.canonical_json())
            .or_insert_with(|| {
                groups.push(Vec::new());
                groups.len() - 1
            });
        groups[g].push(i);
    }
    let tasks: Vec<Task> = groups
        .into_iter()
        .flat_map(|g| {
            if g.len() >= MIN_LANE_STARTS {
                vec![Task::Starts(g)]
            } else {
                g.into_iter().map(Task::One).collect()
            }
        })
        .collect();
    let mut out: Vec<Option<Outcome>> = scenes.iter().map(|_| None).collect();
    let done: Vec<Vec<(usize, Outcome)>> = tasks
        .par_iter()
        .map(|task| match task {
            Task::One(i) => vec![(*i, run_checked(scenes[*i], check))],
            Task::Starts(g) => {
                let template = scenes[g[0]];
                let starts: Vec<InitialSpec> =
                    g.iter().map(|&i| scenes[i].spec().initial).collect();
                match guard(|| template.run_batch(template.method(), &starts)) {
                    Ok(runs) => g
                        .par_iter()
                        .zip(runs)
                        .map(|(&i, run)| (i, checked(scenes[i], run, check)))
                        .collect(),
                    Err(panic) => g.iter().map(|&i| (i, Err(panic.clone()))).collect(),
                }
            }
        })
        .collect();
    for (i, outcome) in done.into_iter().flatten() {
        out[i] = Some(outcome);
    }
    // Every index is in exactly one task.
    out.into_iter().flatten().collect()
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
/// for any thread count (each scene's numbers are those of its own run; only
/// stats['wall_seconds'] varies). Scenes that differ only in their initial condition (four
/// or more) are integrated together, several trajectories per step attempt, with the same
/// numbers to the last bit.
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
    let outcomes: Vec<Outcome> = py.detach(|| pool.install(|| run_all(&kernel, accuracy)));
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
