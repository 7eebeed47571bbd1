//! The cost of one right-hand-side evaluation, measured on the states the step loop itself
//! evaluates, so that `wall / (RHS evaluations x cost)` compares a run with the work it
//! cannot avoid (issue 14: the explicit pairs' overhead target).
//!
//! The scene is run once with its model watched ([`Watched`]) by a record that stores
//! `(t, y)` of every evaluation: every stage of every step, rejected steps included, in the
//! order the integrator asked for them. The model is then timed on exactly that sequence, two
//! ways:
//!
//! - **chained:** each evaluation's input depends on the previous result
//!   (`y[0] + 0 * v_prev[0]`, exact for finite `v`), as consecutive stages of a step do, so
//!   the CPU cannot overlap them; this is the latency the step loop pays, plus one
//!   multiply-add;
//! - **independent:** the inputs do not depend on each other, so the CPU overlaps successive
//!   evaluations (throughput); a lower bound on the loop's cost per evaluation.
//!
//! Each way is timed in chunks of [`CHUNK`] states; a chunk's time is the fastest of many
//! passes (tens of microseconds each, so a pass the scheduler interrupted is discarded as a
//! slow run is), and the cost is the sum of the chunks' times over the number of states.
//! The earlier measurement, on the 200 output samples with independent evaluations only,
//! read 46-67 ns for the same function on different scenes and put some rows' wall time
//! below their limit.

use serde::Serialize;
use std::sync::Mutex;
use std::time::Instant;
use vesicle_ks::integrate::{IntegrateError, Method};
use vesicle_ks::model::{VectorField, Watch, Watched};
use vesicle_ks::scene::Scene;

/// States per timed chunk.
pub const CHUNK: usize = 256;
/// Evaluations per way, over all passes (about 0.05 s at 50 ns).
const EVALUATIONS: usize = 1_000_000;

/// One RHS evaluation's cost, in seconds (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RhsCost {
    /// Each input depending on the previous result (the step loop's latency).
    pub chained: f64,
    /// Independent inputs (throughput; a lower bound).
    pub independent: f64,
    /// States recorded from the run (its RHS evaluations).
    pub states: usize,
}

/// Stores the time and state of every evaluation of a [`Watched`] model.
struct Record<const N: usize>(Mutex<Vec<(f64, [f64; N])>>);

impl<const N: usize> Watch<N> for Record<N> {
    fn evaluated(&self, t: f64, y: &[f64; N]) {
        if let Ok(mut s) = self.0.lock() {
            s.push((t, *y));
        }
    }
}

/// The cost of one RHS evaluation of `scene`'s model on the states `method`'s run of the
/// scene evaluates (module docs).
pub fn rhs_cost(scene: &Scene, method: &Method) -> Result<RhsCost, IntegrateError> {
    vesicle_ks::with_model!(scene, |model, y0| {
        let record = Record(Mutex::new(Vec::new()));
        let watched = Watched {
            model,
            watch: &record,
        };
        scene.run_on(&watched, y0, method)?;
        let states = record.0.into_inner().unwrap_or_default();
        Ok(RhsCost {
            chained: per_evaluation(&states, |chunk| {
                let mut carry = 0.0;
                for (t, y) in chunk {
                    let mut y = *y;
                    y[0] += carry;
                    let v = model.rhs(std::hint::black_box(*t), &y);
                    carry = 0.0 * v[0];
                }
                carry
            }),
            independent: per_evaluation(&states, |chunk| {
                let mut acc = 0.0;
                for (t, y) in chunk {
                    acc += model.rhs(std::hint::black_box(*t), std::hint::black_box(y))[0];
                }
                acc
            }),
            states: states.len(),
        })
    })
}

/// Seconds per state of `pass` over `states` (module docs: chunks, fastest pass each).
fn per_evaluation<S>(states: &[S], pass: impl Fn(&[S]) -> f64) -> f64 {
    if states.is_empty() {
        return f64::NAN;
    }
    let passes = (EVALUATIONS / states.len()).clamp(10, 2000);
    let mut total = 0.0;
    for chunk in states.chunks(CHUNK) {
        let mut best = f64::INFINITY;
        for _ in 0..passes {
            let start = Instant::now();
            std::hint::black_box(pass(std::hint::black_box(chunk)));
            best = best.min(start.elapsed().as_secs_f64());
        }
        total += best;
    }
    total / states.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use vesicle_ks::integrate::{Explicit, Pair};
    use vesicle_ks::scene::SceneFile;

    /// The record sees every evaluation: as many states as the run's own RHS count
    /// (an exact count, no timing), and both costs are positive and finite.
    #[test]
    fn records_every_stage_state() {
        let path = crate::repo_root()
            .join("bench")
            .join("scenes")
            .join("tt.json");
        let scene = Scene::new(SceneFile::read(&path).expect("scene")).expect("valid");
        let method = Method::Explicit(Explicit::new(Pair::Dop853, 1e-8, 1e-10));
        let traj = scene.run_with(&method).expect("run");
        let cost = rhs_cost(&scene, &method).expect("cost");
        assert_eq!(cost.states, traj.stats.rhs_evals as usize);
        assert!(cost.chained.is_finite() && cost.chained > 0.0);
        assert!(cost.independent.is_finite() && cost.independent > 0.0);
    }
}
