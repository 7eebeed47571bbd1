//! Step-size controllers for the adaptive explicit pairs (default [`Controller::Pi`]) (as in diffrax: the pair only
//! attempts a step and returns its scaled error `err`; the controller accepts (`err <= 1`)
//! or rejects and proposes the next step).
//!
//! All controllers are instances of Söderlind's general digital filter (G. Söderlind,
//! "Digital filters in adaptive time-stepping", ACM TOMS 29 (2003) 1–26, eq. (3.8), and
//! Söderlind & Wang, "Adaptive time-stepping and computational stability", J. Comput. Appl.
//! Math. 185 (2006) 225–243, Sec. 4):
//!
//! ```text
//! h_{n+1} = h_n * safety * err_n^(-beta1/k) * err_{n-1}^(-beta2/k) * (h_n / h_{n-1})^(-alpha2)
//! ```
//! with `k = q + 1` the controller order of the pair's error estimator
//! ([`super::explicit::EmbeddedPair::CONTROL_ORDER`]), and the ratio `h_{n+1}/h_n` limited
//! to `[fac_min, fac_max]`.
//!
//! | controller | `beta1` | `beta2` | `alpha2` | source |
//! |---|---|---|---|---|
//! | [`Controller::I`] | 1 | 0 | 0 | elementary control, HNW I Sec. II.4 eq. (4.13); Hairer's DOP853 defaults (safety 0.9, factors 1/3 ... 6) |
//! | [`Controller::Pi`] | 0.7 | -0.4 | 0 | Gustafsson's PI controller (K. Gustafsson, ACM TOMS 17 (1991) 533–554; HNW I Sec. IV.2 eq. (2.43c): `alpha = 0.7/k`, `beta = 0.4/k`) |
//! | [`Controller::H211b`] | 1/b | 1/b | 1/b | Söderlind (2003) Table III, `b = 4` recommended ("H211b": 2nd-order adaptivity, low-pass filter) |
//!
//! After a rejection every controller uses the elementary rule on the rejected step's error
//! (and forbids growth), and the filter history is left untouched, as in Hairer's codes.
//!
//! **Stops.** A step shortened to land on a stop time is not the controller's step: its error
//! and size say little about the next one. The filter state (last error and step ratio)
//! is not updated by such a step, and the next step keeps the unshortened proposal, unless
//! the shortened step's own error asks for a smaller one: its error predicts that of the
//! proposal, `err (h / h_try)^k`, and the next step is `min(h, h_try safety err^(-1/k))`, never
//! below `h_try`. The prediction is not limited to `fac_max h_try`: with that limit (before
//! issue 14) a sliver step (a stop just after another, e.g. a sample next to a stroboscopic
//! time) cut the proposal to at most `fac_max` slivers whatever its error, and the bench's TT
//! scene, whose stops include the stroboscopic times, took two steps per sample interval at
//! every rtol from 1e-3 to 1e-5 (4622 RHS evaluations of DOP853 at error 1e-6, now 2510;
//! the fewest RHS evaluations reaching errors 1e-6 and 1e-9 on the four bench scenes with the
//! three pairs over rtol 1e-3 ... 1e-13: 0.95x in the geometric mean, none more than 0.6 %
//! more).
//!
//! **Landing** ([`ControlState::landing`]). With the proposal `h` and the distance `d` to the
//! next stop, the I-controller keeps Hairer's rule (land when `d <= 1.01 h`, else step `h`),
//! which leaves a sliver step before a stop whenever `h < d < 2h`. The filtered controllers
//! instead count the steps needed at up to [`LANDING_STRETCH`] `h` each, `n = ceil(d / (s h))`,
//! and when `n <= 2` take `d / n`: the last two steps before a stop are equal, none is a
//! sliver, and a stop just beyond `h` is reached in one step. A stretch `s` raises the local
//! error by `s^(q+1)` (1.1^8 = 2.1 for DOP853's 7th-order estimate), which the safety factor's
//! margin `0.9^(-8) = 2.3` absorbs, so stretched steps are not rejected more often.

use serde::{Deserialize, Serialize};

/// Which step-size controller an explicit pair uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Controller {
    /// The elementary (integral) controller `h err^(-1/k)`, Hairer's DOP853 defaults: the
    /// controller before issue 17, kept for side-by-side comparison.
    I,
    /// Gustafsson's PI controller (`beta1 = 0.7`, `beta2 = -0.4`): the default (issue 17:
    /// rejections 30 % -> 4 % and 27 % fewer RHS evaluations at equal error on the TT scene,
    /// measured by `examples/controller_compare.rs`; with issue 14's landing rule 30 % -> 8 %
    /// and 32 % fewer).
    #[default]
    Pi,
    /// Söderlind's H211b digital filter with `b = 4`.
    H211b,
}

impl Controller {
    /// Every controller, in registry order.
    pub const ALL: [Controller; 3] = [Controller::I, Controller::Pi, Controller::H211b];

    /// Registry name.
    pub const fn name(self) -> &'static str {
        match self {
            Controller::I => "i",
            Controller::Pi => "pi",
            Controller::H211b => "h211b",
        }
    }

    /// Looks a controller up by name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The filter coefficients `(beta1, beta2, alpha2)` of the table above.
    pub const fn coefficients(self) -> (f64, f64, f64) {
        match self {
            Controller::I => (1.0, 0.0, 0.0),
            Controller::Pi => (0.7, -0.4, 0.0),
            Controller::H211b => (0.25, 0.25, 0.25),
        }
    }

    /// The largest growth factor per step: Hairer's 6 for the elementary and PI controllers
    /// (measured: a cap of 3 costs the PI controller 5-25 % more RHS evaluations on the bench
    /// scenes); 3 for H211b, whose step-ratio feedback otherwise overshoots after a slow phase
    /// (Söderlind & Wang 2006 limit the ratio smoothly to about 1/2 ... 3).
    pub const fn fac_max(self) -> f64 {
        match self {
            Controller::I | Controller::Pi => 6.0,
            Controller::H211b => 3.0,
        }
    }
}

/// Safety factor (Hairer: 0.9).
pub const SAFETY: f64 = 0.9;
/// Smallest step ratio (Hairer: 1/3, written 0.333 in DOP853).
pub const FAC_MIN: f64 = 0.333;
/// Floor on a stored error, so that a step with `err = 0` cannot blow the filter up (Hairer's
/// `facold` floor, 1e-4).
pub const ERR_FLOOR: f64 = 1e-4;

/// The largest factor by which the filtered controllers stretch a proposal to land on a stop
/// (module docs, "Landing").
pub const LANDING_STRETCH: f64 = 1.1;

/// The running state of a controller over one solve.
#[derive(Debug, Clone, Copy)]
pub struct ControlState {
    kind: Controller,
    inv_k: f64,
    /// `err_{n-1}` of the last accepted full step.
    err_prev: f64,
    /// The last accepted full step size.
    h_prev: f64,
    rejected_last: bool,
}

impl ControlState {
    /// A fresh controller for a pair of controller order `k`.
    pub fn new(kind: Controller, k: f64) -> Self {
        Self {
            kind,
            inv_k: 1.0 / k,
            err_prev: 1.0,
            h_prev: 0.0,
            rejected_last: false,
        }
    }

    /// The step to try towards a stop at distance `dist` with the proposal `h`, and whether it
    /// lands on the stop (module docs, "Landing").
    pub fn landing(&self, h: f64, dist: f64) -> (f64, bool) {
        if self.kind == Controller::I {
            return if dist <= 1.01 * h {
                (dist, true)
            } else {
                (h, false)
            };
        }
        let n = (dist / (LANDING_STRETCH * h)).ceil();
        if n <= 1.0 {
            (dist, true)
        } else if n <= 2.0 {
            (0.5 * dist, false)
        } else {
            (h, false)
        }
    }

    /// The elementary proposal ratio `safety err^(-1/k)` (limited).
    fn elementary(&self, err: f64) -> f64 {
        (SAFETY * err.max(1e-300).powf(-self.inv_k)).clamp(FAC_MIN, self.kind.fac_max())
    }

    /// The step after an accepted step of size `h_try` with error `err`, given the step `h`
    /// the controller had proposed; `shortened` when `h_try < h` only to land on a stop.
    pub fn accept(&mut self, h: f64, h_try: f64, err: f64, shortened: bool) -> f64 {
        if self.kind == Controller::I {
            // The controller before issue 17, unchanged (the comparison baseline).
            let factor = self.elementary(err);
            let proposed = if self.rejected_last {
                h_try * factor.min(1.0)
            } else {
                h_try * factor
            };
            self.rejected_last = false;
            return if shortened { h.max(proposed) } else { proposed };
        }
        if shortened {
            // Not the controller's step: keep the proposal and the history, unless this
            // step's error predicts too large an error at the proposal (module docs, "Stops").
            let own = h_try * SAFETY * err.max(1e-300).powf(-self.inv_k);
            self.rejected_last = false;
            return h.min(own).max(h_try);
        }
        let (b1, b2, a2) = self.kind.coefficients();
        let e = err.max(ERR_FLOOR);
        let mut ratio = SAFETY * e.powf(-b1 * self.inv_k);
        if b2 != 0.0 {
            ratio *= self.err_prev.powf(-b2 * self.inv_k);
        }
        if a2 != 0.0 && self.h_prev > 0.0 {
            ratio *= (h_try / self.h_prev).powf(-a2);
        }
        let mut ratio = ratio.clamp(FAC_MIN, self.kind.fac_max());
        if self.rejected_last {
            ratio = ratio.min(1.0);
        }
        self.err_prev = e;
        self.h_prev = h_try;
        self.rejected_last = false;
        h_try * ratio
    }

    /// The step after a rejected step of size `h_try` with error `err` (non-finite: quarter).
    pub fn reject(&mut self, h_try: f64, err: f64) -> f64 {
        self.rejected_last = true;
        if err.is_finite() {
            h_try * (SAFETY * err.powf(-self.inv_k)).clamp(FAC_MIN, 1.0)
        } else {
            0.25 * h_try
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// DOP853's controller order.
    const K: f64 = 8.0;

    /// A sliver step landing on a stop (here 1/20 of the proposal) with a tiny error keeps the
    /// proposal: its error predicts `err (h / h_try)^k = 1e-12 * 20^8 = 2.6e-2 < 1` at the
    /// proposal. Before issue 14 the prediction was limited to `fac_max h_try = 0.3 h`, so every
    /// sliver cut the step to 0.3 of the proposal.
    #[test]
    fn a_sliver_landing_keeps_the_proposal() {
        for kind in [Controller::Pi, Controller::H211b] {
            let mut c = ControlState::new(kind, K);
            assert_eq!(c.accept(1.0, 0.05, 1e-12, true), 1.0);
        }
    }

    /// A shortened step whose error predicts more than the tolerance at the proposal shrinks
    /// the next step to the elementary prediction `h_try safety err^(-1/k)`, but never below
    /// the step just accepted; and it never grows the proposal.
    #[test]
    fn a_shortened_step_shrinks_by_its_prediction_only() {
        let mut c = ControlState::new(Controller::Pi, K);
        // err = 0.5 at h_try = 0.5: predicted at h = 1: 0.5 * 2^8 = 128; the step for err
        // safety^k: 0.5 * 0.9 * 0.5^(-1/8) = 0.4907.
        let next = c.accept(1.0, 0.5, 0.5, true);
        assert!((next - 0.5).abs() < 1e-15, "{next}");
        // err = 0.1: 0.5 * 0.9 * 0.1^(-1/8) = 0.600, between h_try and h.
        let next = c.accept(1.0, 0.5, 0.1, true);
        let own = 0.5 * SAFETY * 0.1f64.powf(-1.0 / K);
        assert!(
            (next - own).abs() < 1e-15 && next > 0.5 && next < 1.0,
            "{next} vs {own}"
        );
        assert_eq!(c.accept(1.0, 0.9, 0.0, true), 1.0);
        // The filter state was not touched by the shortened steps.
        assert_eq!((c.err_prev, c.h_prev), (1.0, 0.0));
    }
}
