//! Thin wrappers over the kernel's analyses, kept in this one file because the analysis API is
//! being reworked (generic over the integrator): when it changes, only this file follows.
//! Each returns the JSON document of the matching CLI command as Python objects, and runs with
//! the GIL released.

use crate::convert::to_py;
use crate::errors::{geometry_error, guard, integrate_error, Panic};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vesicle_ks::analysis::steady::report;
use vesicle_ks::error::IntegrateError;
use vesicle_ks::model::geometry::{geometry_report, GeometryError, GeometryReport};
use vesicle_ks::model::{EllipsoidFamily, PaperFitV09, Viscosities};
use vesicle_ks::settings::{ETA_IN, STEADY_SHEAR};

/// Why `steady` failed, before it is turned into a Python exception (with the GIL).
enum SteadyFailure {
    VStar(GeometryError),
    Integrate(IntegrateError),
}

/// The phase of a deformable vesicle in steady shear (TT, TB or SW) and, in TT, its fixed
/// point: the document of `vesicle steady --eta ETA --shear SHEAR --v-star V`, e.g.
/// {'phase': 'TT', 'B': ..., 'alpha_ss': ..., 'theta_ss': ..., 'period': None,
/// 'phase_by_transient': 'TT', 'agree': True, 'bifurcations': {...}} (the phase from the
/// bifurcations of the steady system, the transient classification as a cross-check).
///
/// eta is the viscosity contrast eta_in* (0 < eta <= 1e6), shear the reduced shear rate
/// (0 < shear <= 1e4), v_star the reduced volume (0.9: the paper's fits; else the ellipsoid
/// family, 0.6 to 0.99). Raises ValueError for a value out of range, IntegrationError if the
/// classifying integration fails.
#[pyfunction]
#[pyo3(signature = (eta, shear, v_star = 0.9))]
pub fn steady<'py>(
    py: Python<'py>,
    eta: f64,
    shear: f64,
    v_star: f64,
) -> PyResult<Bound<'py, PyAny>> {
    // The CLI's own checks (`vesicle steady`), with the Python argument names.
    if !ETA_IN.contains(eta) {
        return Err(PyValueError::new_err(format!(
            "invalid eta = {eta}: allowed 0 < eta <= 1e6"
        )));
    }
    if !STEADY_SHEAR.contains(shear) {
        return Err(PyValueError::new_err(format!(
            "invalid shear = {shear}: allowed {}",
            STEADY_SHEAR.allowed
        )));
    }
    let v = Viscosities {
        eta_in: eta,
        eta_mb: 0.0,
    };
    let outcome: Result<Result<serde_json::Value, SteadyFailure>, Panic> = py.detach(|| {
        guard(|| {
            if v_star == PaperFitV09::REDUCED_VOLUME {
                report(&PaperFitV09, v, shear).map_err(SteadyFailure::Integrate)
            } else {
                let shape = EllipsoidFamily::cached(v_star).map_err(SteadyFailure::VStar)?;
                report(&shape, v, shear).map_err(SteadyFailure::Integrate)
            }
        })
    });
    match outcome? {
        Ok(state) => to_py(py, &state),
        Err(SteadyFailure::VStar(e)) => Err(PyValueError::new_err(format!(
            "invalid v_star = {v_star}: {e}"
        ))),
        Err(SteadyFailure::Integrate(e)) => Err(integrate_error(py, &e)),
    }
}

/// The ellipsoid geometry of the shape family at reduced volume v_star (0.6 to 0.99): the
/// document of `vesicle geometry --v-star V [--alpha A]` (alpha_max, alpha_rest, jeffery_b,
/// theta_tt_eta1 and, at a Taylor deformation alpha, the semi-axes, f2, f3, F and S).
/// Raises ValueError for a value outside the family.
#[pyfunction]
#[pyo3(signature = (v_star, alpha = None))]
pub fn geometry(py: Python<'_>, v_star: f64, alpha: Option<f64>) -> PyResult<Bound<'_, PyAny>> {
    let outcome: Result<Result<GeometryReport, GeometryError>, Panic> =
        py.detach(|| guard(|| geometry_report(v_star, alpha)));
    match outcome? {
        Ok(report) => to_py(py, &report),
        Err(e) => Err(geometry_error(&e)),
    }
}
