//! A run's estimate of its own global error, and the warnings it gives (issue 13: a Jeffery
//! scene at shear amplitude 1e6 returned theta(10) = 53.93 rad, exactly 0, with exit 0 and
//! no warning).
//!
//! The scene is run a second time on the same stops with a more accurate integrator and the
//! largest difference over every output and stroboscopic sample is the estimate:
//!
//! - fixed step (RK4, order 4): the same method at `dt/2`; Richardson extrapolation gives
//!   the error of the `dt` run as `|y_dt - y_dt/2| * 2^4 / (2^4 - 1)`;
//! - adaptive: the same method at `rtol/10`, `atol/10`; the tighter run's error is about
//!   ten times smaller, so `|y - y_tight|` estimates the error of `y` (to about 10 %). At
//!   the floor of the tolerance range ([`crate::settings::RTOL`]) the second run is at
//!   `10 rtol` instead, and the difference is then an upper bound of the run's error.
//!
//! A warning is given when the estimate exceeds [`THETA_WARNING`] radians of theta, or
//! [`ALPHA_WARNING`] of the largest `|alpha|` of the run, or when the check run fails or
//! ends elsewhere (the result then cannot be trusted either).

use super::{Scene, Trajectory};
use crate::integrate::rk4::Rk4;
use crate::integrate::Method;
use crate::settings;
use serde::Serialize;

/// Largest estimated global error of theta, in radians, given without a warning.
pub const THETA_WARNING: f64 = 1e-2;
/// Largest estimated global error of alpha, as a fraction of the run's largest `|alpha|`,
/// given without a warning.
pub const ALPHA_WARNING: f64 = 1e-2;

/// The error estimate of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Accuracy {
    /// How the estimate was obtained.
    pub check: String,
    /// Estimated global error of theta (radians, max over the samples); `None` if the check
    /// run failed.
    pub theta_error: Option<f64>,
    /// Estimated global error of alpha (max over the samples; 0 for a fixed shape).
    pub alpha_error: Option<f64>,
    /// Whether the estimate is an upper bound (the check run is the less accurate one).
    pub upper_bound: bool,
    /// Warnings (empty when the estimate is within [`THETA_WARNING`] and [`ALPHA_WARNING`]);
    /// the `run` document carries them at its top level, as `warnings`.
    #[serde(skip_serializing)]
    pub warnings: Vec<String>,
}

impl Accuracy {
    /// No check was run (the caller skipped it): no estimate, no warning.
    pub fn not_run() -> Self {
        Self {
            check: "not run: the result's error is not estimated".into(),
            theta_error: None,
            alpha_error: None,
            upper_bound: false,
            warnings: Vec::new(),
        }
    }
}

/// The integrator of the check run, what it is, and the factor from the difference of the
/// two runs to the error estimate of the first; `true` when it is an upper bound.
pub fn check_method(method: &Method) -> (Method, String, f64, bool) {
    let lo = match settings::RTOL.lo {
        settings::Bound::Closed(x) | settings::Bound::Open(x) => x,
    };
    let atol_lo = match settings::ATOL.lo {
        settings::Bound::Closed(x) | settings::Bound::Open(x) => x,
    };
    let scale = |rtol: f64, atol: f64| {
        if rtol / 10.0 >= lo {
            (rtol / 10.0, (atol / 10.0).max(atol_lo), false)
        } else {
            ((rtol * 10.0).min(0.1), (atol * 10.0).min(0.1), true)
        }
    };
    let steps = |n: u64| n.saturating_mul(4);
    match method {
        Method::Rk4(m) => (
            Method::Rk4(Rk4 {
                dt: m.dt / 2.0,
                max_steps: steps(m.max_steps),
            }),
            format!(
                "richardson: rk4 at dt/2 = {}, error = |y(dt) - y(dt/2)| * 16/15",
                crate::error::short(m.dt / 2.0)
            ),
            16.0 / 15.0,
            false,
        ),
        Method::Explicit(m) => {
            let (rtol, atol, up) = scale(m.rtol, m.atol);
            let check = Method::Explicit(crate::integrate::Explicit {
                rtol,
                atol,
                max_steps: steps(m.max_steps),
                ..*m
            });
            (check, describe(method, rtol, atol, up), 1.0, up)
        }
        Method::Adaptive(m) => {
            let (rtol, atol, up) = scale(m.rtol, m.atol);
            let check = Method::Adaptive(crate::integrate::diffsol::Diffsol {
                rtol,
                atol,
                max_steps: steps(m.max_steps),
                ..*m
            });
            (check, describe(method, rtol, atol, up), 1.0, up)
        }
    }
}

fn describe(method: &Method, rtol: f64, atol: f64, upper: bool) -> String {
    // rtol/10 in binary is not the decimal the user thinks of (1e-10/10 prints as
    // 1.0000000000000001e-11): echo it to 12 significant digits.
    let short = |x: f64| crate::error::short(format!("{x:.11e}").parse().unwrap_or(x));
    if upper {
        format!(
            "rerun: {} at rtol = {}, atol = {} (looser: rtol is at its floor, so the difference is an upper bound)",
            method.name(),
            short(rtol),
            short(atol)
        )
    } else {
        format!(
            "rerun: {} at rtol/10 = {}, atol/10 = {}, error = |y - y(rtol/10)|",
            method.name(),
            short(rtol),
            short(atol)
        )
    }
}

/// The work bound of `scene.run()`, followed by [`estimate`] when `with_check` (its check
/// run, at `dt/2` or `rtol/10`, on the same stops): `Err` when the estimated steps exceed
/// `limit` ([`super::work::check`]). One message for `vesicle run` and the Python `run`.
pub fn check_work(
    scene: &Scene,
    limit: f64,
    with_check: bool,
) -> Result<(), super::work::WorkExceeded> {
    let spec = scene.spec();
    let mut estimate = super::work::scene_run(scene);
    if with_check {
        let (check, ..) = check_method(scene.method());
        estimate +=
            super::work::integration(&check, super::work::scene_rate(scene), spec.time.end, 0.0);
    }
    super::work::check(
        estimate,
        limit,
        format!(
            "`run` to t = {} with {} {}",
            crate::error::short(spec.time.end),
            scene.method().name(),
            if with_check {
                "and its accuracy check"
            } else {
                "without its accuracy check"
            }
        ),
    )
}

/// Runs the check of `scene` (whose run gave `traj`) and compares.
pub fn estimate(scene: &Scene, traj: &Trajectory) -> Accuracy {
    estimate_with(scene, traj, |m| scene.run_with(m))
}

/// [`estimate`] with the check run made by `run` (given the check's integrator), e.g.
/// [`Scene::run_clocked`] for a progress display.
pub fn estimate_with(
    scene: &Scene,
    traj: &Trajectory,
    run: impl FnOnce(&Method) -> Result<Trajectory, crate::error::IntegrateError>,
) -> Accuracy {
    let (method, check, factor, upper_bound) = check_method(scene.method());
    let mut acc = Accuracy {
        check,
        theta_error: None,
        alpha_error: None,
        upper_bound,
        warnings: Vec::new(),
    };
    let other = match run(&method) {
        Ok(t) => t,
        Err(e) => {
            acc.warnings.push(format!(
                "the accuracy check ({}) failed: {e}; the result's error is unknown",
                acc.check
            ));
            return acc;
        }
    };
    compare(traj, &other, factor, &mut acc);
    acc
}

/// Fills the estimate and the warnings of `acc` from a run and its check run.
fn compare(traj: &Trajectory, other: &Trajectory, factor: f64, acc: &mut Accuracy) {
    if traj.samples.len() != other.samples.len()
        || traj.strobe.samples.len() != other.strobe.samples.len()
    {
        acc.warnings.push(format!(
            "the accuracy check ({}) ended with {} samples where the run has {}: a terminal event moved, the result cannot be trusted",
            acc.check,
            other.samples.len(),
            traj.samples.len()
        ));
    }
    let max_diff = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let theta = factor
        * max_diff(traj.samples.theta(), other.samples.theta()).max(max_diff(
            traj.strobe.samples.theta(),
            other.strobe.samples.theta(),
        ));
    let alpha = factor
        * max_diff(traj.samples.alpha(), other.samples.alpha()).max(max_diff(
            traj.strobe.samples.alpha(),
            other.strobe.samples.alpha(),
        ));
    // Estimates to 3 significant digits (10533.043568620458 rad says no more than 1.05e4).
    let short = |x: f64| crate::error::short(format!("{x:.2e}").parse().unwrap_or(x));
    // A non-finite difference (overflowed check) is itself a reason to warn, never a NaN in
    // the document.
    acc.theta_error = theta.is_finite().then_some(theta);
    acc.alpha_error = alpha.is_finite().then_some(alpha);
    if !theta.is_finite() || theta > THETA_WARNING {
        acc.warnings.push(format!(
            "estimated global error of theta = {} rad exceeds {} rad ({}): the result may be wrong; use a smaller dt or a tighter rtol",
            if theta.is_finite() { short(theta) } else { "unbounded".into() },
            short(THETA_WARNING),
            acc.check
        ));
    }
    let alpha_scale = traj
        .samples
        .alpha()
        .iter()
        .map(|a| a.abs())
        .fold(0.0, f64::max);
    if !alpha.is_finite() || alpha > ALPHA_WARNING * alpha_scale {
        acc.warnings.push(format!(
            "estimated global error of alpha = {} exceeds {} of its largest value {} ({}): the result may be wrong; use a smaller dt or a tighter rtol",
            if alpha.is_finite() { short(alpha) } else { "unbounded".into() },
            short(ALPHA_WARNING),
            short(alpha_scale),
            acc.check
        ));
    }
}

/// For a run of a fixed-step method that failed with `error`: whether the same run at
/// `dt/2` gets further (passes the time of the failure, or succeeds), i.e. whether the
/// failure is likely step instability rather than the model's dynamics; returns the
/// advice to append to the error message.
pub fn instability_hint(scene: &Scene, error: &crate::error::IntegrateError) -> Option<String> {
    let Method::Rk4(m) = scene.method() else {
        return None;
    };
    let crate::error::IntegrateError::DomainExit { t, .. } = error else {
        return None;
    };
    let half = Method::Rk4(Rk4 {
        dt: m.dt / 2.0,
        max_steps: m.max_steps.saturating_mul(2),
    });
    let short = crate::error::short;
    let further = match scene.run_with(&half) {
        Ok(_) => "succeeds".to_string(),
        Err(crate::error::IntegrateError::DomainExit { t: t2, .. }) if t2 > *t + m.dt => {
            format!("gets to t = {}", short(t2))
        }
        Err(_) => return None,
    };
    Some(format!(
        "the same run at dt/2 = {} {further}: this is likely step instability of rk4 at dt = {}, not the dynamics; use a smaller dt (e.g. {}) or an adaptive method",
        short(m.dt / 2.0),
        short(m.dt),
        short(m.dt / 4.0)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SceneFile;

    fn jeffery(amplitude: f64, integrator: &str) -> Scene {
        let text = format!(
            r#"{{"vesicle": {{"reduced_volume": 0.9, "eta_in": 1.0, "shape": "jeffery"}},
                "flow": {{"mean": 0.0, "amplitude": {amplitude}, "frequency": 0.1}},
                "initial": {{"theta": 0.0}},
                "time": {{"end": 10.0, "samples": 11}},
                "integrator": {integrator}}}"#
        );
        Scene::new(SceneFile::parse(&text, "test").unwrap()).unwrap()
    }

    /// An accurate run gets no warning and an estimate of the size its tolerance implies;
    /// the issue's rk4 at dt = 1 on amplitude 1e6 (theta = -79062 where the exact value is
    /// 0) gets one. Budget: rk4 at dt = 1e-3 on rate ~1 has a global error ~dt^4 = 1e-12
    /// times the run's length, far below 1e-2; at dt = 1 and rate 1e6 the scheme is unstable.
    #[test]
    fn warns_exactly_when_the_estimate_is_large() {
        let good = jeffery(1.0, r#"{"method": "rk4", "dt": 0.001}"#);
        let acc = estimate(&good, &good.run().unwrap());
        assert!(acc.warnings.is_empty(), "{:?}", acc.warnings);
        assert!(acc.theta_error.unwrap() < 1e-9, "{acc:?}");
        let bad = jeffery(1e6, r#"{"method": "rk4", "dt": 1.0}"#);
        let acc = estimate(&bad, &bad.run().unwrap());
        assert!(!acc.warnings.is_empty(), "{acc:?}");
        let tight = jeffery(1.0, r#"{"method": "dop853", "rtol": 1e-14, "atol": 1e-16}"#);
        let acc = estimate(&tight, &tight.run().unwrap());
        assert!(acc.upper_bound && acc.warnings.is_empty(), "{acc:?}");
    }

    /// The progress clock changes nothing: [`Scene::run_clocked`] gives the run's and the
    /// check's trajectories bit for bit (adaptive dop853 and fixed-step rk4, on the deformable
    /// model through the JSON of a scene), and the clock ends at the last output time (the
    /// last stage of the last step lands on it).
    #[test]
    fn a_clocked_run_is_the_run() {
        use crate::model::Clock;
        for integrator in [
            r#"{"method": "dop853", "rtol": 1e-8, "atol": 1e-10}"#,
            r#"{"method": "rk4", "dt": 0.01}"#,
        ] {
            let text = format!(
                r#"{{"vesicle": {{"reduced_volume": 0.9, "eta_in": 5.0, "shape": "deformable"}},
                    "flow": {{"mean": 0.0, "amplitude": 2.0, "frequency": 0.1}},
                    "initial": {{"alpha": 0.3, "theta": 0.1}},
                    "time": {{"end": 25.0, "samples": 26}},
                    "integrator": {integrator}}}"#
            );
            let scene = Scene::new(SceneFile::parse(&text, "test").unwrap()).unwrap();
            let plain = scene.run().unwrap();
            let clock = Clock::new();
            let clocked = scene.run_clocked(scene.method(), &clock).unwrap();
            // Everything but the wall time.
            let bits = |t: &Trajectory| {
                let mut v = serde_json::to_value(t).unwrap();
                v["stats"]["wall_seconds"] = serde_json::Value::Null;
                v.to_string()
            };
            assert_eq!(bits(&plain), bits(&clocked));
            assert_eq!(clock.time(), 25.0);
            let acc = estimate(&scene, &plain);
            let acc_clocked = estimate_with(&scene, &plain, |m| scene.run_clocked(m, &clock));
            assert_eq!(format!("{acc:?}"), format!("{acc_clocked:?}"));
        }
    }
}
