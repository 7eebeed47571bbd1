//! Sweeps from Python: the plan (resolve the spec, write the manifest, list the pending
//! shards) and one shard's computation, both the Rust code `vesicle sweep` runs
//! ([`vesicle_sweep`]); `vesicle_ks.sweep` (python/vesicle_ks/_sweep.py) runs the shards
//! locally or as Dask tasks.

use crate::batch::threads_arg;
use crate::convert::py_to_json;
use crate::errors::{guard, Panic};
use crate::interrupt::{interruptible, Stopped};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyString;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use vesicle_sweep::shard::ShardError;
use vesicle_sweep::{plan, run_shard, Sweep, SweepSpec};

fn spec_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn shard_error(e: ShardError) -> PyErr {
    PyOSError::new_err(e.0)
}

/// A pool of `threads` (as [`threads_arg`] reads them), never more than `points`.
fn pool(threads: Option<&Bound<'_, PyAny>>, points: usize) -> PyResult<rayon::ThreadPool> {
    let n = threads_arg(threads)?.min(points).max(1);
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start {n} threads: {e}")))
}

/// Resolves a sweep spec (a dict, JSON text, or the path of a spec file as str or
/// os.PathLike: its base path is relative to the file; a dict's or a text's to the current
/// directory), prepares `out` and
/// returns (canonical sweep JSON, spec hash, pending shard indices, shards, points).
#[pyfunction]
pub fn _sweep_plan(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    out: PathBuf,
) -> PyResult<(String, String, Vec<usize>, usize, usize)> {
    let is_text = match spec.cast::<PyString>() {
        Ok(s) => s.to_cow()?.trim_start().starts_with('{'),
        Err(_) => false,
    };
    let (parsed, dir) = if is_text {
        let text: String = spec.extract()?;
        let parsed = SweepSpec::parse(&text, "<spec>").map_err(spec_error)?;
        (parsed, PathBuf::from("."))
    } else if spec.hasattr("__fspath__")? || spec.is_instance_of::<PyString>() {
        let path: PathBuf = spec.extract()?;
        let parsed = SweepSpec::read(&path).map_err(spec_error)?;
        (
            parsed,
            path.parent().map(Path::to_path_buf).unwrap_or_default(),
        )
    } else {
        let value = py_to_json(spec, "").map_err(|e| {
            PyValueError::new_err(format!(
                "invalid sweep spec: field `{}`: {}",
                e.path, e.message
            ))
        })?;
        let parsed = SweepSpec::parse(&value.to_string(), "<dict>").map_err(spec_error)?;
        (parsed, PathBuf::from("."))
    };
    let outcome: Result<Result<_, PyErr>, Panic> = py.detach(|| {
        guard(|| {
            let sweep = parsed.resolve(&dir).map_err(spec_error)?;
            let pending = vesicle_sweep::plan(&sweep, &out).map_err(shard_error)?;
            Ok((
                sweep.canonical_json(),
                sweep.hash(),
                pending,
                sweep.shards(),
                sweep.points(),
            ))
        })
    });
    outcome?
}

fn sweep_from(canonical: &str) -> PyResult<Sweep> {
    Sweep::from_canonical(canonical).map_err(spec_error)
}

/// Computes shard `k` of the sweep (canonical JSON from _sweep_plan) into `out`, on `threads`
/// threads with the GIL released, unless its file is already there; returns whether it
/// computed. The body of a Dask task.
#[pyfunction]
#[pyo3(signature = (canonical, out, k, threads = None))]
pub fn _sweep_shard(
    py: Python<'_>,
    canonical: &str,
    out: PathBuf,
    k: usize,
    threads: Option<&Bound<'_, PyAny>>,
) -> PyResult<bool> {
    let sweep = sweep_from(canonical)?;
    let one = 1usize.into_pyobject(py)?.into_any();
    let pool = pool(Some(threads.unwrap_or(&one)), sweep.points())?;
    let outcome = py.detach(|| guard(|| pool.install(|| run_shard(&sweep, &out, k, &|| {}))));
    outcome?.map_err(shard_error)
}

/// Checks `threads=` of a sweep (None or 1 to 1024) before anything is created.
#[pyfunction]
#[pyo3(signature = (threads = None))]
pub fn _sweep_threads(threads: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
    threads_arg(threads).map(|_| ())
}

/// Runs every pending shard on this machine, one after the other (the code of `vesicle
/// sweep`: [`vesicle_sweep::run_local`]), GIL released; returns (shards computed, None), or
/// on Ctrl-C (checked between points; the shard in flight is dropped, every shard written
/// before stays) (shards computed before it, the KeyboardInterrupt).
#[pyfunction]
#[pyo3(signature = (canonical, out, threads = None))]
pub fn _sweep_local(
    py: Python<'_>,
    canonical: &str,
    out: PathBuf,
    threads: Option<&Bound<'_, PyAny>>,
) -> PyResult<(usize, Option<Py<PyAny>>)> {
    let sweep = sweep_from(canonical)?;
    let pool = pool(threads, sweep.points())?;
    let computed = AtomicUsize::new(0);
    let outcome = interruptible(py, |stop| {
        guard(|| {
            pool.install(|| -> Result<(), ShardError> {
                for k in plan(&sweep, &out)? {
                    stop.check();
                    if run_shard(&sweep, &out, k, &|| stop.check())? {
                        computed.fetch_add(1, Ordering::Relaxed);
                    }
                }
                Ok(())
            })
        })
    });
    let computed = computed.into_inner();
    match outcome {
        Ok(done) => {
            done?.map_err(shard_error)?;
            Ok((computed, None))
        }
        Err(Stopped::Signal(e)) => Ok((computed, Some(e.into_value(py).into_any()))),
        Err(Stopped::Panic(p)) => Err(p.into()),
    }
}
