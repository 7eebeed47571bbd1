//! (issue 13) The whole valid schema: any scene the validator accepts either is refused by
//! the work bound ([`vesicle_ks::scene::work`], as `vesicle run` refuses it, exit 2), or runs
//! to a trajectory whose every number is finite and whose step count is within the
//! estimate's stated factor, or fails with a numerical error that has a message (exit 1).
//! Never a panic, never a NaN.
//!
//! Domain: every numeric field at both ends of its range in [`settings::ALL`] (closed bounds
//! at the bound, open ones just inside it), and at ordinary values; the three shapes; reduced
//! volumes 0.6, 0.9, 0.99; every integrator; for the integrators with a dense solution, no
//! event or one of each kind (terminal or not; angles 0, 1, 3 and -1e6; distances from 1e-12
//! to alpha_max/2) and exact or dense output. The work bound is [`WORK`] estimated steps, so a
//! case takes at most `ESTIMATE_FACTOR * WORK` steps (a few seconds at the slowest) and the
//! refused ones take none.

use proptest::prelude::*;
use vesicle_ks::integrate::diffsol::Scheme;
use vesicle_ks::integrate::METHODS;
use vesicle_ks::model::{EllipsoidFamily, PaperFitV09, ShapeFunctions};
use vesicle_ks::scene::work::{self, ESTIMATE_FACTOR};
use vesicle_ks::scene::{Scene, SceneFile};
use vesicle_ks::settings::{self, Bound};

/// Largest estimated work a case runs (steps); above it the case is refused, as the CLI
/// refuses work above its limit.
const WORK: f64 = 2e4;

/// The ends of a range: a closed bound itself, an open bound's nearest value inside (1e-300
/// above an open 0, else a relative 1e-12 inside).
fn ends(r: &settings::Range) -> [f64; 2] {
    let inside = |x: f64, up: bool| {
        if x == 0.0 {
            if up {
                1e-300
            } else {
                -1e-300
            }
        } else {
            x + if up { 1e-12 } else { -1e-12 } * x.abs()
        }
    };
    let lo = match r.lo {
        Bound::Closed(x) => x,
        Bound::Open(x) => inside(x, true),
    };
    let hi = match r.hi {
        Bound::Closed(x) => x,
        Bound::Open(x) => inside(x, false),
    };
    [lo, hi]
}

/// Ordinary values of each scene field (inside every range), then its two ends.
fn values(field: &str) -> Vec<f64> {
    let r = settings::ALL
        .iter()
        .find(|r| r.field == field)
        .unwrap_or_else(|| panic!("{field} is not in settings::ALL"));
    let mut v = match field {
        "vesicle.eta_in" => vec![1.0, 8.0],
        "vesicle.eta_mb" => vec![0.0, 1.0],
        "flow.mean" => vec![0.0, 0.5],
        "flow.amplitude" => vec![1.0, 0.0],
        "flow.frequency" => vec![0.1, 0.0],
        "initial.theta" => vec![0.0, 1.0],
        "time.end" => vec![10.0, 1.0],
        "integrator.rtol" => vec![1e-8, 1e-4],
        "integrator.atol" => vec![1e-10, 1e-6],
        "integrator.dt" => vec![1e-3, 0.05],
        _ => vec![],
    };
    v.extend(ends(r));
    v
}

/// One scene from indices into each field's [`values`] and the discrete choices.
#[derive(Debug, Clone)]
struct Case {
    picks: [usize; 10],
    shape: usize,
    volume: usize,
    method: usize,
    samples: usize,
    /// 0: no events; `1..=5`: one event of [`EVENT_KINDS`]`[events - 1]`, its angle or
    /// distance and `terminal` flag drawn from `picks` (only where the scene accepts it).
    events: usize,
    /// Dense output (for the integrators with a dense solution).
    dense: bool,
}

/// The event kinds of the schema, in `Case::events` order.
const EVENT_KINDS: [&str; 5] = [
    "theta_crossing",
    "alpha_extremum",
    "theta_extremum",
    "alpha_near_zero",
    "alpha_near_max",
];

const FIELDS: [&str; 10] = [
    "vesicle.eta_in",
    "vesicle.eta_mb",
    "flow.mean",
    "flow.amplitude",
    "flow.frequency",
    "initial.theta",
    "time.end",
    "integrator.rtol",
    "integrator.atol",
    "integrator.dt",
];

impl Case {
    fn scene(&self) -> serde_json::Value {
        let v = |i: usize| {
            let vals = values(FIELDS[i]);
            vals[self.picks[i] % vals.len()]
        };
        let shape = ["deformable", "rigid", "jeffery"][self.shape % 3];
        let volume = [0.9, 0.6, 0.99][self.volume % 3];
        let alpha_max = if volume == 0.9 && v(1) == 0.0 {
            PaperFitV09.alpha_max()
        } else {
            EllipsoidFamily::cached(volume).unwrap().alpha_max()
        };
        let method = METHODS[self.method % METHODS.len()];
        let mut integrator = serde_json::json!({"method": method.name});
        if method.adaptive {
            integrator["rtol"] = v(7).into();
            integrator["atol"] = v(8).into();
        } else {
            integrator["dt"] = v(9).into();
        }
        let mut initial = serde_json::json!({"theta": v(5)});
        if shape == "deformable" {
            initial["alpha"] = (0.9 * alpha_max).into();
        }
        let samples = [2, 11, 1][self.samples % 3];
        let mut scene = serde_json::json!({
            "vesicle": {"reduced_volume": volume, "eta_in": v(0), "eta_mb": v(1), "shape": shape},
            "flow": {"mean": v(2), "amplitude": v(3), "frequency": v(4)},
            "initial": initial,
            "time": {"end": v(6), "samples": samples},
            "integrator": integrator,
        });
        // Events and dense output need a dense solution, which every method but diffsol's
        // has (the validator refuses them otherwise; its own tests cover that).
        if Scheme::from_name(method.name).is_none() {
            if self.events > 0 {
                let kind = EVENT_KINDS[(self.events - 1) % EVENT_KINDS.len()];
                let mut event =
                    serde_json::json!({"kind": kind, "terminal": self.picks[9] % 2 == 1});
                if kind == "theta_crossing" {
                    event["angle"] = [0.0, 1.0, -1e6, 3.0][self.picks[2] % 4].into();
                }
                if kind.starts_with("alpha_near") {
                    event["distance"] =
                        [1e-3, 1e-12, 0.5 * alpha_max, 1e-6][self.picks[4] % 4].into();
                }
                scene["events"] = serde_json::json!([event]);
            }
            if self.dense {
                scene["output"] = serde_json::json!({"mode": "dense"});
            }
        }
        scene
    }
}

/// The property for one scene; `Err` describes a violation.
fn check(case: &Case) -> Result<(), String> {
    let text = case.scene().to_string();
    let spec = SceneFile::parse(&text, "case").map_err(|e| format!("parse: {e}"))?;
    let Ok(scene) = Scene::new(spec) else {
        return Ok(()); // rejected with a message: the validator's own tests cover those
    };
    let estimate = work::scene_run(&scene);
    if estimate.is_nan() || estimate > WORK {
        return Ok(()); // refused before any work (NaN estimates are refused too)
    }
    match scene.run() {
        Ok(traj) => {
            let numbers = traj
                .samples
                .t()
                .iter()
                .chain(traj.samples.alpha())
                .chain(traj.samples.theta())
                .chain(traj.strobe.samples.theta())
                .chain(traj.strobe.samples.alpha())
                .chain(traj.events.iter().flat_map(|e| [&e.t, &e.alpha, &e.theta]));
            if let Some(bad) = numbers.clone().find(|x| !x.is_finite()) {
                return Err(format!("{text}: non-finite output {bad}"));
            }
            let steps = traj.stats.steps as f64;
            if steps > ESTIMATE_FACTOR * estimate.max(1.0) {
                return Err(format!(
                    "{text}: {steps} steps, more than {ESTIMATE_FACTOR} x the estimate {estimate}"
                ));
            }
            Ok(())
        }
        Err(e) if !e.to_string().is_empty() => Ok(()),
        Err(e) => Err(format!("{text}: an error without a message: {e:?}")),
    }
}

/// Every end of every range, one field at a time, the others at ordinary values, for every
/// shape and integrator: the extremes are each visited, not left to chance.
#[test]
fn every_range_end_runs_or_fails_cleanly() {
    for (i, field) in FIELDS.iter().enumerate() {
        for end in [values(field).len() - 2, values(field).len() - 1] {
            for shape in 0..3 {
                for method in 0..METHODS.len() {
                    let mut picks = [0; 10];
                    picks[i] = end;
                    let case = Case {
                        picks,
                        shape,
                        volume: 0,
                        method,
                        samples: 1,
                        events: 0,
                        dense: false,
                    };
                    if let Err(e) = check(&case) {
                        panic!("{field} at its end: {e}");
                    }
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Random combinations of ordinary values and range ends.
    #[test]
    fn any_accepted_scene_runs_or_fails_cleanly(
        picks in prop::array::uniform10(0usize..4),
        shape in 0usize..3, volume in 0usize..3, method in 0usize..16, samples in 0usize..3,
        events in 0usize..6, dense in any::<bool>(),
    ) {
        let case = Case { picks, shape, volume, method, samples, events, dense };
        prop_assert!(check(&case).is_ok(), "{}", check(&case).unwrap_err());
    }
}
