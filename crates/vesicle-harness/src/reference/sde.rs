//! diffrax reference for one path of the fixed-shape SDE on given Brownian increments
//! (`reference/python/vesicle_ref/sde.py`), to cross-check [`vesicle_ks::integrate::sde`] path by
//! path.
//!
//! The equation (MODEL.md "Thermal noise"; rigid and Jeffery models, state `theta`):
//!
//! ```text
//! d theta = v(theta, t) dt + sqrt(2 D) dW,   v = gamma(t)/2 (-1 + B cos 2 theta)
//! ```
//! Why: the SDE methods are our own (diffsol has none), so the only independent check of
//! their recursion is another library fed the same noise. The caller draws the increments
//! `dW_k ~ N(0, dt)` (e.g. from [`vesicle_ks::integrate::sde::rng::StreamRng`]), integrates them
//! with [`vesicle_ks::integrate::sde::integrate_path`], and passes the same slice here; diffrax
//! integrates `MultiTerm(ODETerm(v), ControlTerm(sqrt(2 D), W))` with `Euler`
//! (= Euler–Maruyama) or `Heun` (= stochastic Heun, the same finite recursion as ours for
//! additive noise), one step per increment on the grid `t0 + k dt` (`StepTo`; diffrax's
//! `ConstantStepSize` can take one step more than there are increments, see `sde.py`).
//! The drift there comes from the Python reference models, not from the Rust kernel.

use super::{check_environment, describe, import, to_json, ReferenceError};
use pyo3::prelude::*;
use serde::Deserialize;
use vesicle_ks::integrate::sde::SdeMethod;
use vesicle_ks::scene::SceneFile;

/// The script module this bridge calls.
pub const SCRIPT: &str = "reference/python/vesicle_ref/sde.py";

/// One diffrax path, as returned by `vesicle_ref.sde.solve_sde_path`.
#[derive(Debug, Clone, Deserialize)]
pub struct SdePath {
    /// diffrax's grid `t_k = t0 + k dt`, `k = 0..=n` (ours, `a + k h` between stops, up to
    /// a few ulp).
    pub t: Vec<f64>,
    /// `theta` at every grid point, `theta[0]` the scene's initial angle.
    pub theta: Vec<f64>,
    /// Number of steps (= number of increments).
    pub steps: usize,
    /// diffrax solver name.
    pub solver: String,
    /// `sqrt(2 D)` as the Python side computed it.
    pub sigma: f64,
    /// The constant `B` of the Python reference model.
    pub b: f64,
    /// Versions of Python and the libraries.
    pub versions: serde_json::Value,
}

impl SdePath {
    /// `theta` at the grid point nearest to `t`, if one lies within `1e-6 dt` of it.
    pub fn at(&self, t: f64) -> Option<f64> {
        let (t0, tn) = (*self.t.first()?, *self.t.last()?);
        let dt = (tn - t0) / self.steps.max(1) as f64;
        let k = ((t - t0) / dt).round();
        if !(0.0..=self.steps as f64).contains(&k) {
            return None;
        }
        let k = k as usize;
        ((self.t[k] - t).abs() <= 1e-6 * dt).then(|| self.theta[k])
    }
}

/// The diffrax solver implementing the same recursion as `method`; `None` for a method
/// with no counterpart there.
pub fn diffrax_solver(method: SdeMethod) -> Option<&'static str> {
    match method {
        SdeMethod::EulerMaruyama => Some("Euler"),
        SdeMethod::Heun => Some("Heun"),
        _ => None,
    }
}

/// Integrates `scene` (rigid or Jeffery, from its `initial.theta`) with diffrax's
/// counterpart of `method` on the given increments: step `k` goes from `t0 + k dt` to
/// `t0 + (k + 1) dt` with Brownian increment `increments[k]` (not scaled by `sqrt(2 D)`).
/// `scene_label` names the scene in errors; a Python exception becomes
/// [`ReferenceError::Python`] naming [`SCRIPT`], the scene and the solver.
pub fn solve_sde_path(
    scene: &SceneFile,
    scene_label: &str,
    method: SdeMethod,
    dt: f64,
    increments: &[f64],
    t0: f64,
    diffusion: f64,
) -> Result<SdePath, ReferenceError> {
    check_environment()?;
    let solver = diffrax_solver(method).ok_or_else(|| ReferenceError::Regeneration {
        scene: scene_label.into(),
        message: format!("{method:?} has no diffrax counterpart to cross-check it with"),
    })?;
    let scene_json = serde_json::to_string(scene).expect("scenes serialise");
    let fail = ReferenceError::python(SCRIPT, scene_label, "diffrax", solver);
    let text: Result<String, String> = Python::attach(|py| {
        let m = import(py, "vesicle_ref.sde").map_err(|(what, e)| describe(py, &what, e))?;
        let result = m
            .getattr("solve_sde_path")
            .and_then(|f| {
                f.call1((
                    scene_json.as_str(),
                    solver,
                    dt,
                    increments.to_vec(),
                    t0,
                    diffusion,
                ))
            })
            .map_err(|e| describe(py, "solve_sde_path()", e))?;
        to_json(py, result)
    });
    let path: SdePath = serde_json::from_str(&text.map_err(&fail)?)
        .map_err(|e| fail(format!("unexpected result shape: {e}")))?;
    let n = increments.len() + 1;
    if path.t.len() != n || path.theta.len() != n || path.steps != increments.len() {
        return Err(fail(format!(
            "returned {} times and {} values for {} increments",
            path.t.len(),
            path.theta.len(),
            increments.len()
        )));
    }
    if path.theta.iter().chain(&path.t).any(|v| !v.is_finite()) {
        return Err(fail("returned a non-finite value".into()));
    }
    Ok(path)
}
