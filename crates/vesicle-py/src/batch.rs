//! `run` and `run_many`: integrate scenes with the GIL released. A batch runs on a local rayon
//! pool; each scene's results (in input order) are the bits of its own run for any number of
//! threads, including the scenes that differ only in their initial condition, which run
//! together in lane groups ([`run_all`]). Both stop promptly on Ctrl-C
//! ([`crate::interrupt`]).

use crate::errors::{guard, integrate_error, work_error, work_limit, AccuracyWarning, Panic};
use crate::interrupt::{self, interruptible, Stop};
use crate::scene::PyScene;
use crate::trajectory::PyTrajectory;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyString};
use rayon::prelude::*;
use std::collections::HashMap;
use vesicle_ks::error::IntegrateError;
use vesicle_ks::integrate::batch::MIN_LANE_STARTS;
use vesicle_ks::scene::accuracy::{self, Accuracy};
use vesicle_ks::scene::{InitialSpec, Scene, Trajectory};
use vesicle_sweep::run::MAX_THREADS;

/// A run and its error estimate, or its failure with the advice of
/// [`accuracy::instability_hint`].
type Outcome =
    Result<Result<(Trajectory, Option<Accuracy>), (IntegrateError, Option<String>)>, Panic>;

/// Runs `scene` and, when `check`, its accuracy check ([`accuracy::estimate`]), exactly as
/// `vesicle run` does; a failure carries the instability advice the CLI appends. Both runs
/// stop (unwinding) once `stop` is set ([`interrupt::run_with`]: the same bits).
fn run_checked(scene: &Scene, check: bool, stop: &Stop) -> Outcome {
    guard(|| interrupt::run_with(scene, scene.method(), stop))
        .and_then(|run| checked(scene, run, check, stop))
}

/// Finishes a run as [`run_checked`] does: the accuracy check when `check`, the instability
/// advice on a failure.
fn checked(
    scene: &Scene,
    run: Result<Trajectory, IntegrateError>,
    check: bool,
    stop: &Stop,
) -> Outcome {
    guard(|| match run {
        Ok(traj) => {
            let acc = check.then(|| {
                accuracy::estimate_with(scene, &traj, |m| interrupt::run_with(scene, m, stop))
            });
            Ok((traj, acc))
        }
        Err(e) => {
            stop.check();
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
fn run_all(scenes: &[&Scene], check: bool, stop: &Stop) -> Vec<Outcome> {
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
            Task::One(i) => vec![(*i, run_checked(scenes[*i], check, stop))],
            Task::Starts(g) => {
                let template = scenes[g[0]];
                let starts: Vec<InitialSpec> =
                    g.iter().map(|&i| scenes[i].spec().initial).collect();
                match guard(|| interrupt::run_batch(template, template.method(), &starts, stop)) {
                    Ok(runs) => g
                        .par_iter()
                        .zip(runs)
                        .map(|(&i, run)| (i, checked(scenes[i], run, check, stop)))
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
/// `AccuracyWarning`), or the exception, its message after `prefix` (`scenes[3]: ` in
/// run_many, which names the scene).
fn to_python(
    py: Python<'_>,
    outcome: Outcome,
    scene: &Bound<'_, PyScene>,
    prefix: &str,
) -> PyResult<PyTrajectory> {
    let outcome = outcome.map_err(|p| Panic(format!("{prefix}{}", p.0)))?;
    match outcome {
        Ok((traj, acc)) => {
            if let Some(acc) = &acc {
                for w in &acc.warnings {
                    PyErr::warn(
                        py,
                        &py.get_type::<AccuracyWarning>(),
                        &std::ffi::CString::new(format!("{prefix}{w}")).unwrap_or_default(),
                        1,
                    )?;
                }
            }
            PyTrajectory::from_kernel(py, traj, acc, scene.clone().unbind())
        }
        Err((e, hint)) => Err(integrate_error(py, &e, hint.as_deref(), prefix)),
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
    let outcome = interruptible(py, |stop| run_checked(inner, accuracy, stop))?;
    to_python(py, outcome, scene, "")
}

/// `threads=` of run_many and sweep: None (one per available core) or an integer from 1 to
/// [`MAX_THREADS`] (the bound of `vesicle sweep --threads`); anything else is refused with
/// the range (ValueError), or as not an integer (TypeError).
pub fn threads_arg(threads: Option<&Bound<'_, PyAny>>) -> PyResult<usize> {
    let range = format!("allowed None or an integer from 1 to {MAX_THREADS}");
    let Some(obj) = threads.filter(|t| !t.is_none()) else {
        return Ok(std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
            .min(MAX_THREADS));
    };
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "invalid threads = {}: {range}, not a bool",
            obj.repr()?
        )));
    }
    match obj.extract::<i64>() {
        Ok(n) if (1..=MAX_THREADS as i64).contains(&n) => Ok(n as usize),
        Ok(n) => Err(PyValueError::new_err(format!(
            "invalid threads = {n}: {range}"
        ))),
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyOverflowError>(obj.py()) => Err(
            PyValueError::new_err(format!("invalid threads = {}: {range}", obj.repr()?)),
        ),
        Err(_) => Err(PyTypeError::new_err(format!(
            "invalid threads = {}: {range}, not {}",
            obj.repr()?,
            crate::convert::type_name(obj)
        ))),
    }
}

/// `err` with `prefix` (`scenes[3]: `) before its message, as the same kind of exception for
/// the ValueError and TypeError of an invalid scene; any other exception as it is.
fn indexed(py: Python<'_>, err: PyErr, prefix: &str) -> PyErr {
    if err.is_instance_of::<crate::errors::WorkLimitError>(py) {
        return err;
    }
    let message = format!("{prefix}{}", err.value(py));
    let new = if err.get_type(py).is(py.get_type::<PyValueError>()) {
        PyValueError::new_err(message)
    } else if err.get_type(py).is(py.get_type::<PyTypeError>()) {
        PyTypeError::new_err(message)
    } else {
        return err;
    };
    new.set_cause(py, Some(err));
    new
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
/// per available core; an integer from 1 to 1024, and never more threads than scenes: the
/// others would have nothing to do) with the GIL released. Results are in input order and bit-identical
/// for any thread count (each scene's numbers are those of its own run; only
/// stats['wall_seconds'] varies). Scenes that differ only in their initial condition (four
/// or more) are integrated together, several trajectories per step attempt, with the same
/// numbers to the last bit.
///
/// `scenes` is an iterable (list, tuple, generator) of scenes, each as for run(); a single
/// scene (a dict, str, bytes, path or Scene) raises TypeError: call run() for one scene.
/// Every scene is validated, and its work bounded by max_work (as for run()), before anything
/// runs: an invalid one raises ValueError naming its index (`scenes[3]: invalid scene field
/// ...`), something that is not a scene TypeError naming it, one over the bound
/// WorkLimitError naming it too. accuracy as for run(); an AccuracyWarning names its scene
/// too. A numerical failure raises the IntegrationError of the first failed scene in input
/// order (`scenes[3]: ...`; its `index` attribute says which) with errors="raise", or with
/// errors="return" takes that scene's place in the list as the exception object, so one bad
/// point does not lose the batch. Ctrl-C stops the batch within a fraction of a second and
/// raises KeyboardInterrupt (the results are dropped).
#[pyfunction]
#[pyo3(signature = (scenes, threads = None, errors = "raise", max_work = None, accuracy = true))]
pub fn run_many<'py>(
    py: Python<'py>,
    scenes: &Bound<'py, PyAny>,
    threads: Option<&Bound<'py, PyAny>>,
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
    let threads = threads_arg(threads)?;
    let single = scenes.is_instance_of::<PyString>()
        || scenes.is_instance_of::<PyBytes>()
        || scenes.is_instance_of::<PyDict>()
        || scenes.cast::<PyScene>().is_ok()
        || scenes.hasattr("__fspath__")?;
    if single {
        return Err(PyTypeError::new_err(format!(
            "run_many takes an iterable of scenes (a list, a tuple, ...), not one scene ({}): \
             use run() for one scene, or pass [scene]",
            crate::convert::type_name(scenes)
        )));
    }
    let items = scenes.try_iter().map_err(|_| {
        PyTypeError::new_err(format!(
            "run_many takes an iterable of scenes (a list, a tuple, ...), not {}",
            crate::convert::type_name(scenes)
        ))
    })?;
    let mut objects = Vec::new();
    for (i, item) in items.enumerate() {
        let prefix = format!("scenes[{i}]: ");
        let item = item?;
        let scene = PyScene::coerce(&item).map_err(|e| indexed(py, e, &prefix))?;
        accuracy::check_work(&scene.get().inner, limit, accuracy)
            .map_err(|e| work_error(py, &e, &prefix))?;
        objects.push(scene);
    }
    // No more threads than scenes (the others would have nothing to do; 10000 of them cost a
    // minute to start for 0.3 s of work).
    let threads = threads.min(objects.len()).max(1);
    let kernel: Vec<&vesicle_ks::scene::Scene> = objects.iter().map(|s| &s.get().inner).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {threads} threads: {e}")))?;
    let outcomes: Vec<Outcome> =
        interruptible(py, |stop| pool.install(|| run_all(&kernel, accuracy, stop)))?;
    let out = PyList::empty(py);
    for (i, (outcome, scene)) in outcomes.into_iter().zip(&objects).enumerate() {
        let prefix = format!("scenes[{i}]: ");
        // a panic in the kernel (a bug) raises at once
        let outcome = Ok(outcome.map_err(|p| Panic(format!("{prefix}{}", p.0)))?);
        match to_python(py, outcome, scene, &prefix) {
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
