//! Peer solvers for the work-precision benchmark, run in the same process through the bridge
//! (`reference/python/vesicle_ref/peers.py`): SciPy, diffrax, SUNDIALS CVODE (scikit-sundae)
//! and numbalsoda, each with its RHS in the library's fastest form. A peer that fails, or is
//! not installed, comes back as a row that says so.

use super::{check_environment, describe, import, solve, to_json, ReferenceError};
use crate::bench::{errors, Budget, Reference, Row};
use pyo3::prelude::*;
use vesicle_ks::scene::SceneFile;

/// The peer script.
pub const SCRIPT: &str = "reference/python/vesicle_ref/peers.py";

/// Every peer `peers.py` knows (its `PEERS` list, the one place they are named).
pub fn peer_names() -> Result<Vec<String>, ReferenceError> {
    check_environment()?;
    Python::attach(|py| -> Result<Vec<String>, String> {
        let m = import(py, "vesicle_ref.peers").map_err(|(what, e)| describe(py, &what, e))?;
        m.getattr("PEERS")
            .and_then(|p| p.extract::<Vec<String>>())
            .map_err(|e| describe(py, "PEERS", e))
    })
    .map_err(ReferenceError::python(SCRIPT, "-", "-", "-"))
}

fn call(
    function: &str,
    build: impl for<'py> FnOnce(Python<'py>, &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>>,
) -> Result<serde_json::Value, String> {
    Python::attach(|py| {
        let m = import(py, "vesicle_ref.peers").map_err(|(what, e)| describe(py, &what, e))?;
        let f = m.getattr(function).map_err(|e| describe(py, function, e))?;
        let result = build(py, &f).map_err(|e| describe(py, function, e))?;
        let text = to_json(py, result)?;
        serde_json::from_str(&text).map_err(|e| format!("{function}: unexpected result: {e}"))
    })
}

/// Versions of the peer libraries.
pub fn versions() -> Result<serde_json::Value, ReferenceError> {
    check_environment()?;
    call("versions", |_, f| f.call0()).map_err(ReferenceError::python(SCRIPT, "-", "-", "-"))
}

/// The reference of a benchmark scene: SciPy DOP853 and diffrax Dopri8 at rtol 1e-13,
/// atol 1e-15, which must agree within `1e-9` (two independent solves whose own errors are
/// ~1e-11 on these scenes; the benchmark resolves errors down to ~1e-10).
pub fn reference(
    scene: &SceneFile,
    label: &str,
    t_eval: &[f64],
) -> Result<Reference, ReferenceError> {
    let a = solve(scene, label, "scipy", "DOP853", 1e-13, 1e-15, t_eval)?;
    let b = solve(scene, label, "diffrax", "Dopri8", 1e-13, 1e-15, t_eval)?;
    let agreement = a
        .samples
        .alpha()
        .iter()
        .zip(b.samples.alpha())
        .chain(a.samples.theta().iter().zip(b.samples.theta()))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    if agreement > 1e-9 {
        return Err(ReferenceError::Regeneration {
            scene: label.into(),
            message: format!("benchmark references disagree by {agreement:e} > 1e-9"),
        });
    }
    Ok(Reference {
        source: "scipy DOP853 rtol 1e-13 (checked against diffrax Dopri8 rtol 1e-13)".into(),
        samples: a.samples,
        agreement,
    })
}

/// One peer at one tolerance on one scene: `repeats` timed runs after a warm-up, fewer
/// where they exceed `budget.repeats_s`; a warm-up slower than `budget.limit_s` is a
/// failure row.
pub fn peer_row(
    scene: &SceneFile,
    name: &str,
    peer: &str,
    rtol: f64,
    reference: &Reference,
    repeats: usize,
    budget: Budget,
) -> Row {
    let (library, solver) = peer.split_once('-').unwrap_or((peer, peer));
    let mut row = Row {
        scene: name.into(),
        library: library.into(),
        solver: solver.into(),
        rtol: Some(rtol),
        ..Row::default()
    };
    let scene_json = serde_json::to_string(scene).expect("scenes serialise");
    let t_eval = reference.samples.t().to_vec();
    let res = call("run_peer", |_, f| {
        f.call1((
            scene_json.as_str(),
            peer,
            rtol,
            rtol * 1e-2,
            t_eval,
            repeats,
            budget.limit_s,
            budget.repeats_s,
        ))
    });
    match res {
        Err(e) => row.failure = Some(e),
        Ok(v) if !v["error"].is_null() => {
            row.failure = Some(v["error"].as_str().unwrap_or("failed").to_string());
            row.timed_out = v["timed_out"].as_bool().unwrap_or(false);
        }
        Ok(v) => {
            let arr = |k: &str| -> Vec<f64> {
                v[k].as_array()
                    .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
                    .unwrap_or_default()
            };
            let (alpha, theta) = (arr("alpha"), arr("theta"));
            if alpha.len() != reference.samples.t().len()
                || theta.len() != reference.samples.t().len()
            {
                row.failure = Some(format!(
                    "returned {} samples for {}",
                    alpha.len(),
                    reference.samples.t().len()
                ));
                return row;
            }
            let (e, ef) = errors(reference, &alpha, &theta);
            row.error = Some(e);
            row.error_final = Some(ef);
            row.wall_min = v["wall_min"].as_f64();
            row.wall_median = v["wall_median"].as_f64();
            row.wall_max = v["wall_max"].as_f64();
            row.repeats = v["repeats"].as_u64().map(|n| n as usize);
            row.compile_seconds = v["compile_seconds"].as_f64();
            row.steps = v["stats"]["steps"].as_u64();
            row.rejected = v["stats"]["rejected"].as_u64();
            row.rhs_evals = v["stats"]["nfev"].as_u64();
        }
    }
    row
}

/// A peer on the batch case: (min wall seconds, compile seconds, final thetas) or why not.
pub fn peer_batch(
    scene: &SceneFile,
    peer: &str,
    rtol: f64,
    thetas: &[f64],
    t_end: f64,
) -> Result<(f64, Option<f64>, Vec<f64>), ReferenceError> {
    check_environment()?;
    let fail = ReferenceError::python(SCRIPT, "batch", peer, &format!("rtol {rtol:e}"));
    let scene_json = serde_json::to_string(scene).expect("scenes serialise");
    let v = call("run_peer_batch", |_, f| {
        f.call1((
            scene_json.as_str(),
            peer,
            rtol,
            rtol * 1e-2,
            thetas.to_vec(),
            vec![0.0, t_end],
            3,
        ))
    })
    .map_err(&fail)?;
    if !v["error"].is_null() {
        return Err(fail(v["error"].as_str().unwrap_or("failed").to_string()));
    }
    let th: Vec<f64> = v["theta_final"]
        .as_array()
        .map(|a| a.iter().filter_map(|x| x.as_f64()).collect())
        .unwrap_or_default();
    let wall = v["wall_min"]
        .as_f64()
        .ok_or_else(|| fail("the result has no wall_min".into()))?;
    Ok((wall, v["compile_seconds"].as_f64(), th))
}
