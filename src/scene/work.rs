//! Work estimates: how many integrator steps a computation will take, from its inputs alone,
//! so that a front end can refuse work that would not finish in reasonable time before it
//! starts (issue 13: `steady --shear 1e-300` ran for ever, silently).
//!
//! The unit is one integrator step (a fixed number of right-hand-side evaluations: 4 for
//! RK4, 12 for DOP853, about 6 for the others). The estimate of an integration over a time
//! `T` with `n` stops is
//!
//! `steps = n + T * s`, with `s = 1/dt` for a fixed-step method and, for an adaptive method
//! of order `p`,
//!
//! `s = lambda_flow * rtol^(-1/p) + lambda_stiff / 3` (the second term for explicit methods only),
//!
//! where `lambda_flow` is the rate at which the flow keeps changing the state (the peak shear
//! rate `|gamma_m| + gamma_0` and the forcing's angular frequency `2 pi f`, [`flow_rate`])
//! and `lambda_stiff` the max-norm of the Jacobian at the initial state ([`stiff_rate`], the
//! shape's relaxation). An error per unit time of order `rtol` needs `h ~ rtol^(1/p) /
//! lambda_flow` for a method whose local error is `(lambda h)^(p+1)`; an explicit method
//! is moreover held to `h lambda_stiff` below its stability radius (about 3 for the
//! explicit methods here) even once the shape has relaxed. The estimate drops the methods'
//! error constants, which are of order one. It is an order-of-magnitude estimate: the tests
//! check it within a factor [`ESTIMATE_FACTOR`] of the steps actually taken on
//! representative scenes, so [`DEFAULT_MAX_WORK`] refuses only work far beyond minutes.

use crate::error::short;
use crate::integrate::{Kind, Method, METHODS};
use crate::model::{ShearProtocol, VectorField};
use serde::Serialize;

/// Default bound on the estimated work of one command: `1e8` integrator steps, about six
/// minutes on one core at the slowest (DOP853 on the deformable model, 3.6 microseconds per
/// step; RK4 on it is about five times faster per step).
pub const DEFAULT_MAX_WORK: f64 = 1e8;

/// How far the estimate may be from the steps actually taken (either way) on the scenes the
/// tests check: an order-of-magnitude estimate, good enough to tell minutes from days.
pub const ESTIMATE_FACTOR: f64 = 30.0;

/// Estimated work over the limit: names the computation, the estimate and the limit.
#[derive(Debug, Clone, PartialEq, Serialize, thiserror::Error)]
#[error(
    "estimated work of {what}: {} integrator steps, over the limit of {} (default {} steps, a few minutes); raise the limit (`--max-work STEPS` on the command line) to run it anyway",
    short_steps(*estimate), short_steps(*limit), short_steps(DEFAULT_MAX_WORK)
)]
pub struct WorkExceeded {
    /// What was estimated (e.g. "64 initial angles x 4000 periods").
    pub what: String,
    /// The estimate, in integrator steps.
    pub estimate: f64,
    /// The limit it exceeds.
    pub limit: f64,
}

/// A step count in the short form of [`short`], rounded to 2 significant digits.
fn short_steps(v: f64) -> String {
    if !v.is_finite() {
        return "more than 1e308".into();
    }
    let rounded: f64 = format!("{v:.1e}").parse().unwrap_or(v);
    short(rounded)
}

/// `Ok(())` if `estimate <= limit`, else [`WorkExceeded`] naming `what`.
pub fn check(estimate: f64, limit: f64, what: impl Into<String>) -> Result<(), WorkExceeded> {
    if estimate <= limit {
        Ok(())
    } else {
        Err(WorkExceeded {
            what: what.into(),
            estimate,
            limit,
        })
    }
}

/// The rates of a model's dynamics (module docs): how fast the flow drives the state and
/// how stiff its relaxation is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rates {
    /// `lambda_flow = max(|gamma_m| + gamma_0, 2 pi f)`.
    pub flow: f64,
    /// `lambda_stiff`: the max-norm of the Jacobian at the initial state, at the start and
    /// at the peaks of the shear.
    pub stiff: f64,
}

/// `lambda_flow` of a shear protocol.
pub fn flow_rate(shear: &ShearProtocol) -> f64 {
    let omega = 2.0 * std::f64::consts::PI * shear.frequency;
    (shear.mean.abs() + shear.amplitude).max(omega)
}

/// `lambda_stiff` of a model at `y0`: the max-norm of its Jacobian at `t = 0` and at the
/// peaks of the shear.
pub fn stiff_rate<const N: usize, M: VectorField<N>>(
    model: &M,
    y0: &[f64; N],
    shear: &ShearProtocol,
) -> f64 {
    let mut times = vec![0.0];
    if shear.frequency > 0.0 {
        times.extend([0.25 / shear.frequency, 0.75 / shear.frequency]);
    }
    times
        .iter()
        .map(|&t| {
            let j = model.jacobian(t, y0);
            j.iter()
                .map(|row| row.iter().map(|x| x.abs()).sum::<f64>())
                .fold(0.0, f64::max)
        })
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max)
}

/// Both rates of a model at `y0`.
pub fn rates<const N: usize, M: VectorField<N>>(
    model: &M,
    y0: &[f64; N],
    shear: &ShearProtocol,
) -> Rates {
    Rates {
        flow: flow_rate(shear),
        stiff: stiff_rate(model, y0, shear),
    }
}

/// The order `p` of an adaptive method as the registry states it (`"8(5,3)"` -> 8,
/// `"1-5"` -> 5: a variable-order method at its highest order), 4 when unknown.
fn order(method: &Method) -> f64 {
    let Some(info) = METHODS.iter().find(|m| m.name == method.name()) else {
        return 4.0;
    };
    let text = info.order.rsplit('-').next().unwrap_or(info.order);
    let digits: String = text.chars().take_while(|c| c.is_ascii_digit()).collect();
    digits.parse().unwrap_or(4.0)
}

/// Stability radius of the explicit methods along the negative real axis, rounded down
/// (RK4 2.8, Tsit5 3.5, DOP853 about 6).
const STABILITY_RADIUS: f64 = 3.0;

/// Steps per unit time of `method` on dynamics of rates `rates` (module docs).
pub fn steps_per_time(method: &Method, rates: Rates) -> f64 {
    match method {
        Method::Rk4(m) => 1.0 / m.dt,
        _ => {
            let (rtol, _) = method.tolerances().unwrap_or((1e-6, 1e-9));
            let explicit = METHODS
                .iter()
                .find(|m| m.name == method.name())
                .is_none_or(|m| m.kind == Kind::Explicit);
            let stiff = if explicit {
                rates.stiff / STABILITY_RADIUS
            } else {
                0.0
            };
            rates.flow * rtol.powf(-1.0 / order(method)) + stiff
        }
    }
}

/// Steps an adaptive method takes to start however slow the dynamics: from its initial
/// step it grows the step by a bounded factor per step (about 5-10), so reaching a step of
/// the order of the run takes some tens of steps (the property test over the schema found a
/// run of zero shear taking 41 steps where the rates alone estimate one).
const STARTUP_STEPS: f64 = 50.0;

/// Steps an adaptive method of order `p` takes to resolve the relaxation of the initial shape,
/// whatever the shear: the deviation `d(t) = d0 e^(-lambda t)` is followed to `rtol`, with a
/// local error `(lambda h)^(p+1) d` per step, so `h ~ (rtol/d)^(1/(p+1)) / lambda` grows as `d`
/// decays, and the steps `∫ lambda (d/rtol)^(1/(p+1)) dt` sum to `(p+1) (d0/rtol)^(1/(p+1))`,
/// independent of `lambda`; with `d0 <= 1`, `(p+1) rtol^(-1/(p+1))`. (The property test over
/// the schema found esdirk34 at rtol 1e-14 taking 2388 steps for zero shear, where the rates
/// alone estimate 52: this term gives 12649.)
fn transient_steps(method: &Method) -> f64 {
    match method.tolerances() {
        Some((rtol, _)) if rtol > 0.0 => {
            let p1 = order(method) + 1.0;
            p1 * rtol.powf(-1.0 / p1)
        }
        _ => 0.0,
    }
}

/// Estimated steps of one integration over `duration` with `stops` output stops.
pub fn integration(method: &Method, rates: Rates, duration: f64, stops: f64) -> f64 {
    let startup = if matches!(method, Method::Rk4(_)) {
        0.0
    } else {
        STARTUP_STEPS + transient_steps(method)
    };
    startup + stops + duration.abs() * steps_per_time(method, rates)
}

/// Estimated steps of `periods` shear periods of frequency `frequency` (one stop each).
pub fn periods(method: &Method, rates: Rates, frequency: f64, periods: f64) -> f64 {
    integration(method, rates, periods / frequency, periods)
}

/// Estimated steps of [`crate::scene::Scene::run`]: the output times and the stroboscopic
/// times up to `time.end`.
pub fn scene_run(scene: &super::Scene) -> f64 {
    let spec = scene.spec();
    let shear = spec.shear();
    let strobes = if shear.period().is_some() {
        spec.time.end * spec.flow.frequency
    } else {
        0.0
    };
    let rate = scene_rate(scene);
    integration(
        scene.method(),
        rate,
        spec.time.end,
        spec.time.samples as f64 + strobes,
    )
}

/// [`rates`] of a scene's model at its initial state.
pub fn scene_rate(scene: &super::Scene) -> Rates {
    let shear = scene.spec().shear();
    crate::with_model!(scene, |model, y0| rates(model, &y0, &shear))
}

/// Estimated steps of `n` shear periods of a scene's model with its integrator (the
/// stroboscopic analyses: attractors, fixed points, rotation numbers).
pub fn scene_periods(scene: &super::Scene, n: f64) -> f64 {
    let f = scene.spec().flow.frequency;
    if f > 0.0 {
        periods(scene.method(), scene_rate(scene), f, n)
    } else {
        f64::INFINITY
    }
}

/// Estimated steps of an SDE ensemble: `trajectories` paths of `duration / dt` steps each.
pub fn ensemble(trajectories: f64, duration: f64, dt: f64) -> f64 {
    trajectories * (duration / dt).ceil().max(1.0)
}

/// The transient classification of steady shear
/// ([`crate::analysis::steady::classify`]): a transient of `200/gamma + 200` and a window of
/// `100/gamma + 100` with 4001 stops, at the analyses' tolerance
/// ([`crate::analysis::default_method`]), for a model of rate `rate`.
pub fn steady_classify(rate: Rates, gamma: f64) -> f64 {
    let duration = 300.0 / gamma + 300.0;
    integration(&crate::analysis::default_method(), rate, duration, 4001.0)
}

/// [`rates`] of the deformable model with shape functions `shape` in steady shear `gamma`,
/// at its rest shape and `theta = 0` (where [`crate::analysis::steady::classify`] starts).
pub fn steady_rate<S: crate::model::ShapeFunctions + Clone>(
    shape: &S,
    v: crate::model::Viscosities,
    gamma: f64,
) -> Rates {
    let shear = ShearProtocol::steady(gamma);
    let model = crate::model::Deformable::new(shape.clone(), v, shear);
    rates(&model, &[shape.alpha_rest(), 0.0], &shear)
}

/// `vesicle steady`: one transient classification at `eta_in`.
pub fn steady<S: crate::model::ShapeFunctions + Clone>(
    shape: &S,
    v: crate::model::Viscosities,
    gamma: f64,
) -> f64 {
    steady_classify(steady_rate(shape, v, gamma), gamma)
}

/// `vesicle steady-boundaries`: two bisections on `0.5 <= eta_in <= 40` to the half-width
/// `precision` ([`crate::analysis::steady::boundaries`]), each `2 + log2(39.5 / (2
/// precision))` classifications, at the rate of the fastest relaxation (`eta_in = 0.5`).
pub fn steady_boundaries<S: crate::model::ShapeFunctions + Clone>(
    shape: &S,
    gamma: f64,
    precision: f64,
) -> f64 {
    let v = crate::model::Viscosities {
        eta_in: 0.5,
        eta_mb: 0.0,
    };
    let bisections = (39.5 / (2.0 * precision)).log2().ceil().max(0.0) + 2.0;
    2.0 * bisections * steady(shape, v, gamma)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Scene, SceneFile};

    fn scene(shape: &str, method: &str, amplitude: f64, frequency: f64, end: f64) -> Scene {
        let flow = if frequency > 0.0 {
            format!(r#"{{"mean": 0.0, "amplitude": {amplitude}, "frequency": {frequency}}}"#)
        } else {
            format!(r#"{{"mean": {amplitude}}}"#)
        };
        let integrator = if method == "rk4" {
            r#"{"method": "rk4", "dt": 0.001}"#.to_string()
        } else {
            format!(r#"{{"method": "{method}", "rtol": 1e-8, "atol": 1e-10}}"#)
        };
        let alpha = if shape == "deformable" {
            r#""alpha": 0.3, "#
        } else {
            ""
        };
        let text = format!(
            r#"{{"vesicle": {{"reduced_volume": 0.9, "eta_in": 1.0, "shape": "{shape}"}},
                "flow": {flow},
                "initial": {{{alpha}"theta": 0.2}},
                "time": {{"end": {end}, "samples": 11}},
                "integrator": {integrator}}}"#
        );
        Scene::new(SceneFile::parse(&text, "test").unwrap()).unwrap()
    }

    /// The estimate is within [`ESTIMATE_FACTOR`] of the steps taken, for fixed-step and
    /// adaptive methods, fixed and deformable shapes, slow and fast shear. Budget: RK4's
    /// count is exact up to the stops (`end/dt` steps plus at most one short step per stop),
    /// so its ratio is 1 to within `stops / steps`; the adaptive counts depend on the
    /// method's error constant and on how much of the time the dynamics run at the peak
    /// rate, which the module docs bound by an order of magnitude either way.
    #[test]
    fn estimate_tracks_the_steps_taken() {
        for (shape, method, amplitude, frequency, end) in [
            ("jeffery", "rk4", 1.0, 0.1, 100.0),
            ("deformable", "rk4", 5.0, 0.1, 20.0),
            ("jeffery", "dop853", 100.0, 1.0, 20.0),
            ("deformable", "dop853", 10.0, 0.25, 40.0),
            ("deformable", "tsit45", 1.0, 0.1, 100.0),
            ("deformable", "bdf", 1.0, 0.1, 100.0),
            ("deformable", "dop853", 1e-4, 0.0, 3e6),
            ("jeffery", "dop853", 1e4, 0.0, 1.0),
        ] {
            let s = scene(shape, method, amplitude, frequency, end);
            let taken = s.run().unwrap().stats.steps as f64;
            let estimate = scene_run(&s);
            let ratio = estimate / taken;
            eprintln!("{shape} {method} {amplitude} {frequency} {end}: estimate {estimate:.3e}, taken {taken:.3e}, ratio {ratio:.2}");
            assert!(
                (1.0 / ESTIMATE_FACTOR..=ESTIMATE_FACTOR).contains(&ratio),
                "{shape} {method} gamma0 {amplitude} f {frequency}: estimate {estimate}, taken {taken}"
            );
        }
    }

    #[test]
    fn over_the_limit_names_estimate_and_limit() {
        let e = check(f64::MAX, 1e9, "steady at shear 1e-300").unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("steady at shear 1e-300")
                && text.contains("1e9")
                && text.contains("--max-work"),
            "{text}"
        );
        assert!(check(1e8, 1e9, "x").is_ok());
        assert_eq!(short_steps(123456789.0), "1.2e8");
    }
}
