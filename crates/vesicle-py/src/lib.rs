//! The Python package `vesicle_ks` (this crate is its extension module
//! `vesicle_ks._vesicle_ks`; maturin builds it, see pyproject.toml and README.md).
//!
//! It exposes the kernel's scene-level API: [`scene::PyScene`] (a validated scene),
//! [`batch::run`] and [`batch::run_many`] (integrate with the GIL released, a batch on a local
//! rayon pool), [`trajectory::PyTrajectory`] (numpy arrays, picklable), the analyses of
//! [`analyses`] (the CLI's JSON as Python objects), and the exception
//! [`errors::IntegrationError`]. Ctrl-C stops `run`, `run_many` and a local sweep promptly
//! ([`interrupt`]). Every kernel error is mapped to a Python exception
//! ([`errors`]); kernel panics are caught and raised as `RuntimeError`.

mod analyses;
mod batch;
mod convert;
mod errors;
mod interrupt;
mod scene;
mod sweep;
mod trajectory;

use pyo3::prelude::*;

/// Native part of vesicle_ks; import `vesicle_ks` instead.
#[pymodule]
fn _vesicle_ks(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add(
        "IntegrationError",
        m.py().get_type::<errors::IntegrationError>(),
    )?;
    m.add(
        "WorkLimitError",
        m.py().get_type::<errors::WorkLimitError>(),
    )?;
    m.add(
        "AccuracyWarning",
        m.py().get_type::<errors::AccuracyWarning>(),
    )?;
    m.add_class::<scene::PyScene>()?;
    m.add_class::<trajectory::PyTrajectory>()?;
    m.add_function(wrap_pyfunction!(batch::run, m)?)?;
    m.add_function(wrap_pyfunction!(batch::run_many, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::steady, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::geometry, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::attractors, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::strobe_fixed_points, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::rotation_number, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::fold, m)?)?;
    m.add_function(wrap_pyfunction!(analyses::distribution, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_shard, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_local, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_threads, m)?)?;
    Ok(())
}
