//! Thin wrappers over the kernel's analyses, kept in this one file because the analysis API is
//! being reworked (generic over the integrator): when it changes, only this file follows.
//! Each returns the JSON document of the matching CLI command as Python objects (the scene
//! analyses through `vesicle_sweep::documents`, the very code the CLI calls), and runs with
//! the GIL released.

use crate::convert::{json_to_py, to_py};
use crate::errors::{
    geometry_error, guard, integrate_error, scene_error, work_error, work_limit, Panic,
};
use crate::scene::PyScene;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vesicle_ks::model::geometry::{geometry_report, GeometryError, GeometryReport};
use vesicle_sweep::documents::{self, DocError};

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
#[pyo3(signature = (eta, shear, v_star = 0.9, max_work = None))]
pub fn steady<'py>(
    py: Python<'py>,
    eta: f64,
    shear: f64,
    v_star: f64,
    max_work: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let limit = work_limit(max_work)?;
    document(py, || documents::steady(eta, shear, v_star, limit))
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

/// Runs a document of `vesicle_sweep::documents` with the GIL released and returns it as
/// Python objects; an invalid argument is `ValueError`, more estimated work than the bound
/// `WorkLimitError` (a `ValueError`), a numerical failure `IntegrationError`.
fn document<'py>(
    py: Python<'py>,
    make: impl FnOnce() -> Result<serde_json::Value, DocError> + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let outcome: Result<Result<serde_json::Value, DocError>, Panic> = py.detach(|| guard(make));
    match outcome? {
        Ok(doc) => json_to_py(py, &doc),
        Err(DocError::Invalid(m)) => Err(PyValueError::new_err(m)),
        Err(DocError::Scene(e)) => Err(scene_error(&e)),
        Err(DocError::Integrate(e)) => Err(integrate_error(py, &e, None, "")),
        Err(DocError::Work(e)) => Err(work_error(py, &e, "")),
    }
}

/// The attractors of the stroboscopic map reached from `initial_thetas` evenly spaced initial
/// angles theta_int/pi = -0.5 + k/N, and their basins: the document of
/// `vesicle attractors SCENE --initial-thetas N [--initial-alpha A] --periods P`
/// ({'attractors': [...], 'basins': ..., 'scene_hash': ..., 'integrator': {...}, ...}).
///
/// `scene` as for run() (its flow must be periodic: amplitude > 0, frequency > 0);
/// initial_alpha defaults to the scene's initial.alpha, else the rest shape; each initial
/// condition is followed for at most `periods` shear periods. Runs in parallel with the GIL
/// released; the result does not depend on the thread count. Raises ValueError for an
/// argument out of range (the CLI's message), IntegrationError for a numerical failure.
#[pyfunction]
#[pyo3(signature = (scene, initial_thetas = 64, initial_alpha = None, periods = 4000, max_work = None))]
pub fn attractors<'py>(
    scene: &Bound<'py, PyAny>,
    initial_thetas: usize,
    initial_alpha: Option<f64>,
    periods: usize,
    max_work: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let limit = work_limit(max_work)?;
    let scene = PyScene::coerce(scene)?;
    let inner = &scene.get().inner;
    document(scene.py(), || {
        documents::attractors(inner, initial_thetas, initial_alpha, periods, limit)
    })
}

/// The fixed points of the stroboscopic map (stable ones and saddles) by a multi-start Newton
/// search from `seeds` angles, with their Floquet multipliers: the document of
/// `vesicle strobe-fixed-points SCENE --seeds N` ({'fixed_points': [...], 'newton': {...},
/// 'scene_hash': ..., 'integrator': {...}}). GIL released.
#[pyfunction]
#[pyo3(signature = (scene, seeds = 48, max_work = None))]
pub fn strobe_fixed_points<'py>(
    scene: &Bound<'py, PyAny>,
    seeds: usize,
    max_work: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let limit = work_limit(max_work)?;
    let scene = PyScene::coerce(scene)?;
    let inner = &scene.get().inner;
    document(scene.py(), || {
        documents::strobe_fixed_points(inner, seeds, limit)
    })
}

/// The rotation number (pi-rotations of theta per shear period, negative = clockwise) from
/// the scene's initial state, over `periods` periods after `transient_periods` discarded ones:
/// the document of `vesicle rotation-number SCENE --transient-periods T --periods P`
/// ({'rotation_number': ..., 'error_bound': 1/P, ...}). GIL released.
#[pyfunction]
#[pyo3(signature = (scene, transient_periods = 200, periods = 1000, max_work = None))]
pub fn rotation_number<'py>(
    scene: &Bound<'py, PyAny>,
    transient_periods: usize,
    periods: usize,
    max_work: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let limit = work_limit(max_work)?;
    let scene = PyScene::coerce(scene)?;
    let inner = &scene.get().inner;
    document(scene.py(), || {
        documents::rotation_number(inner, transient_periods, periods, limit)
    })
}

/// Where the second limit cycle (around theta = -pi/2, zero mean shear) of the paper-fit
/// vesicle stops being an attractor: the first destabilising bifurcation along its branch in
/// decreasing f, located to `precision` in ln f. The document of
/// `vesicle fold --eta ETA --amplitude G0 --precision P` ({'frequency': ... or None,
/// 'first_destabilising_event': {...}, 'events': [...], ...}). GIL released.
#[pyfunction]
#[pyo3(signature = (eta, amplitude, precision = 1e-5, max_work = None))]
pub fn fold(
    py: Python<'_>,
    eta: f64,
    amplitude: f64,
    precision: f64,
    max_work: Option<f64>,
) -> PyResult<Bound<'_, PyAny>> {
    let limit = work_limit(max_work)?;
    document(py, || documents::fold(eta, amplitude, precision, limit))
}

/// The angular distribution of a noisy fixed-shape scene (a `noise` block, shape rigid or
/// jeffery) at t = (periods + phase)/f: the document of
/// `vesicle distribution SCENE --method M --periods N --phase PH --bins B`
/// ({'theta_max_over_pi': ..., 'width': ..., 'width_error': ..., 'histogram': {...},
/// 'details': {...}}). method is "fokker-planck" (default, no sampling noise) or "ensemble"
/// (the scene's SDE ensemble; its seed makes it reproducible). GIL released.
#[pyfunction]
#[pyo3(signature = (scene, method = "fokker-planck", periods = 10, phase = 0.0, bins = 100, max_work = None))]
pub fn distribution<'py>(
    scene: &Bound<'py, PyAny>,
    method: &str,
    periods: u64,
    phase: f64,
    bins: usize,
    max_work: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let limit = work_limit(max_work)?;
    let method = match method {
        "fokker-planck" => documents::DistMethod::FokkerPlanck,
        "ensemble" => documents::DistMethod::Ensemble,
        other => {
            return Err(PyValueError::new_err(format!(
                "invalid method = {other:?}: allowed \"fokker-planck\" or \"ensemble\""
            )))
        }
    };
    let scene = PyScene::coerce(scene)?;
    let inner = &scene.get().inner;
    document(scene.py(), || {
        documents::distribution(inner, method, periods, phase, bins, limit)
    })
}
