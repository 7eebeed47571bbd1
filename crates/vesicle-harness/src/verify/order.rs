//! The convergence-order gate of `vesicle verify`, measured against the truth.
//!
//! * RK4: the scene run at `dt = 0.05, 0.025, 0.0125, 0.00625` (each divides the sample
//!   spacing 0.5, so every sample is a node); the observed order of each halving is
//!   `log2(e(dt) / e(dt/2))`. The gate takes the last halving (the most asymptotic one whose
//!   error, about 1e-10, is still 1e5 times the round-off) and requires `|p - 4| <= 0.1`.
//! * Adaptive methods: rtol `1e-5 ... 1e-9` (atol = rtol / 100), landing only on the start,
//!   the end and the stroboscopic times (a dense sample grid would cap the steps and hide the
//!   tolerance); the least-squares slope of `log error` against `log rtol`. A method of order
//!   `p` whose controller holds the local error per step to the tolerance has a global error
//!   of about `tol^(p/(p+1))` (slope 0.67 for TR-BDF2's `p = 2`, 0.75 for `p = 3`, 0.89 for
//!   DOP853), and the pairs that propagate the higher order do better (slopes near 1). The
//!   gate ([`min_slope`]) requires `min(0.6, p/(p+1) - 0.1)` with `p` the lowest order the
//!   registry states (BDF's variable order starts at 1): 0.1 is the jitter of a five-point fit
//!   seen on this scene. A drop below it — a method that stops converging with its tolerance —
//!   fails `verify`.
//!
//! The scene is `tt-f0.1` (deformable, smooth, ten periods), whose truth is in its file.

use super::Outcome;
use crate::truth::TruthFile;
use serde::Serialize;
use vesicle_ks::integrate::registry::{adaptive, fixed, Tolerances};
use vesicle_ks::integrate::METHODS;
use vesicle_ks::scene::Scene;

/// RK4's step sizes.
pub const RK4_DTS: [f64; 4] = [0.05, 0.025, 0.0125, 0.00625];
/// The adaptive methods' tolerances.
pub const RTOLS: [f64; 5] = [1e-5, 1e-6, 1e-7, 1e-8, 1e-9];
/// Least slope of an adaptive method that propagates order `p` or more.
pub const MIN_SLOPE: f64 = 0.6;

/// The least slope the gate accepts of a method whose registry order reads `order` (`"2(3)"`,
/// `"1-5"`, `"8(5,3)"`): `min(MIN_SLOPE, p/(p+1) - 0.1)` with `p` its first number.
pub fn min_slope(order: &str) -> f64 {
    let p: f64 = order
        .chars()
        .take_while(char::is_ascii_digit)
        .collect::<String>()
        .parse()
        .unwrap_or(1.0);
    MIN_SLOPE.min(p / (p + 1.0) - 0.1)
}
/// Largest deviation of RK4's observed order from 4.
pub const RK4_ORDER_TOLERANCE: f64 = 0.1;

/// One method's convergence.
#[derive(Debug, Clone, Serialize)]
pub struct OrderRow {
    /// Scene.
    pub scene: String,
    /// Integrator.
    pub integrator: String,
    /// `dt` (RK4) or `rtol` of each run.
    pub settings: Vec<f64>,
    /// True error of each run (`None`: the run failed).
    pub errors: Vec<Option<f64>>,
    /// Observed orders (RK4) or the slope (adaptive, one value).
    pub observed: Vec<f64>,
    /// The gate's value: RK4's last order, or the slope.
    pub gate_value: Option<f64>,
    /// What it must reach (RK4: 4 within the tolerance; adaptive: the least slope).
    pub gate: String,
    /// Pass or fail.
    pub outcome: Outcome,
}

fn error_of(
    scene: &Scene,
    method: &vesicle_ks::integrate::Method,
    truth: &TruthFile,
) -> Option<f64> {
    let traj = scene.run_with(method).ok()?;
    let (ea, et) = truth.true_errors(&traj.samples, Some(&traj.strobe.samples));
    Some(ea.unwrap_or(0.0).max(et?))
}

/// The gate's rows on one scene with its truth.
pub fn rows(scene: &Scene, name: &str, truth: &TruthFile) -> Vec<OrderRow> {
    use rayon::prelude::*;
    // the adaptive methods land only on the start and the end (and the stroboscopic times),
    // so that their steps are set by the tolerance, not capped by the dense sample grid
    let times = scene.times();
    let sparse = match (times.first(), times.last()) {
        (Some(&a), Some(&b)) => scene
            .with_times(vec![a, b])
            .unwrap_or_else(|_| scene.clone()),
        _ => scene.clone(),
    };
    METHODS
        .par_iter()
        .map(|info| {
            if info.adaptive {
                let method = |r: f64| {
                    adaptive(info.name, Tolerances::new(r, r * 1e-2)).expect("registry name")
                };
                let errors: Vec<Option<f64>> = RTOLS
                    .iter()
                    .map(|&r| error_of(&sparse, &method(r), truth))
                    .collect();
                let pts: Vec<(f64, f64)> = RTOLS
                    .iter()
                    .zip(&errors)
                    .filter_map(|(r, e)| e.filter(|e| *e > 0.0).map(|e| (r.log10(), e.log10())))
                    .collect();
                let slope = (pts.len() >= 3).then(|| {
                    let n = pts.len() as f64;
                    let (mx, my) = (
                        pts.iter().map(|p| p.0).sum::<f64>() / n,
                        pts.iter().map(|p| p.1).sum::<f64>() / n,
                    );
                    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
                    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
                    sxy / sxx
                });
                OrderRow {
                    scene: name.into(),
                    integrator: info.name.into(),
                    settings: RTOLS.to_vec(),
                    errors,
                    observed: slope.into_iter().collect(),
                    gate_value: slope,
                    gate: format!("slope >= {:.3}", min_slope(info.order)),
                    outcome: match slope {
                        Some(s) if s >= min_slope(info.order) => Outcome::Pass,
                        _ => Outcome::Fail,
                    },
                }
            } else {
                let errors: Vec<Option<f64>> = RK4_DTS
                    .iter()
                    .map(|&dt| {
                        error_of(scene, &fixed(info.name, dt).expect("registry name"), truth)
                    })
                    .collect();
                let observed: Vec<f64> = errors
                    .windows(2)
                    .filter_map(|w| match (w[0], w[1]) {
                        (Some(a), Some(b)) if b > 0.0 => Some((a / b).log2()),
                        _ => None,
                    })
                    .collect();
                let last = (observed.len() == RK4_DTS.len() - 1)
                    .then(|| *observed.last().expect("three orders"));
                OrderRow {
                    scene: name.into(),
                    integrator: info.name.into(),
                    settings: RK4_DTS.to_vec(),
                    errors,
                    observed,
                    gate_value: last,
                    gate: format!("order within {RK4_ORDER_TOLERANCE} of 4"),
                    outcome: match last {
                        Some(p) if (p - 4.0).abs() <= RK4_ORDER_TOLERANCE => Outcome::Pass,
                        _ => Outcome::Fail,
                    },
                }
            }
        })
        .collect()
}

/// The gate as markdown.
pub fn markdown(rows: &[OrderRow]) -> String {
    let mut s = String::from("| scene | integrator | settings | true errors | observed order / slope | gate | outcome |\n|---|---|---|---|---|---|---|\n");
    for r in rows {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let errs = r
            .errors
            .iter()
            .map(|e| {
                e.map(|e| format!("{e:.2e}"))
                    .unwrap_or_else(|| "failed".into())
            })
            .collect::<Vec<_>>()
            .join(", ");
        let settings = r
            .settings
            .iter()
            .map(|x| format!("{x:e}"))
            .collect::<Vec<_>>()
            .join(", ");
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {:?} |\n",
            r.scene,
            r.integrator,
            settings,
            errs,
            list(&r.observed),
            r.gate,
            r.outcome
        );
    }
    s
}
