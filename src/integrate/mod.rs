//! Interchangeable integrators for the models of [`crate::model`].
//!
//! Every integrator implements [`Integrator`]: given a [`VectorField`], an initial state and
//! a sorted list of *stop times*, it returns the state at each stop time, landing on it
//! exactly (never interpolating), and its [`Stats`]. Landing exactly is what makes
//! stroboscopic samples at `t = n/f` exact.
//!
//! | name | file | order | kind |
//! |---|---|---|---|
//! | `rk4` | [`rk4`] | 4 | explicit, fixed step (the paper's method) |
//! | `bdf` | [`diffsol`] | 1–5 | implicit, variable order |
//! | `esdirk34` | [`diffsol`] | 3(4) | implicit, singly diagonal RK |
//! | `tr_bdf2` | [`diffsol`] | 2(3) | implicit |
//! | `tsit45` | [`diffsol`] | 5(4) | explicit, adaptive |
//! | `dop853` | [`dop853`] | 8(5,3) | explicit, adaptive (ours) |
//! | `verner7` | [`verner7`] | 7(6) | explicit, adaptive (ours) |
//! | `verner9` | [`verner9`] | 9(8) | explicit, adaptive (ours) |
//!
//! The SDE integrators of the noisy fixed-shape models (paper Sec. VII) have their own
//! trait, [`sde::SdeIntegrator`]; see [`sde`].
//!
//! **Dense output and events.** [`Integrator::integrate_dense`] returns a
//! [`dense::DenseSolution`] (the state at any `t` in the span, for one polynomial
//! evaluation) with the [`events`] found on the way; `rk4` (cubic Hermite), `dop853` (its
//! 7th-order extension) and `verner7`/`verner9` (cubic Hermite only: Verner's own
//! interpolants are not implemented) provide it, the diffsol methods do not.
//!
//! **Batches.** [`Integrator::integrate_many`] integrates many starts of one model over the
//! same stops, each bit for bit what [`Integrator::integrate`] gives it; our explicit pairs
//! run them eight per step attempt, each lane with its own step size and controller
//! ([`batch`]; the attractor search, the fixed-point search's Newton runs and
//! [`crate::scene::Scene::run_batch`] use it).
//!
//! Failures are [`IntegrateError`]s that say where and why; no integrator ever returns a
//! non-finite state or one outside the model's domain.

pub mod batch;
pub mod controller;
pub mod dense;
pub mod diffsol;
pub mod dop853;
pub mod events;
pub mod explicit;
pub mod registry;
pub mod rk4;
pub mod samples;
pub mod sde;
pub mod verner7;
pub mod verner9;

pub use crate::error::IntegrateError;
pub use controller::Controller;
pub use dense::DenseSolution;
pub use events::{Direction, Event, EventKind, EventRecord};
pub use registry::{Ladder, Tolerances};
pub use samples::{Samples, SamplesError};

use crate::model::{LaneField, VectorField};
use crate::parallel::*;
use serde::{Deserialize, Serialize};

/// Work statistics of one run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error test or nonlinear-solver failures).
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Jacobian evaluations.
    pub jac_evals: u64,
    /// Wall-clock seconds spent integrating.
    pub wall_seconds: f64,
}

impl Stats {
    /// The error budget implied by an adaptive method's tolerances: every accepted step keeps
    /// its local error estimate within `rtol |y| + atol`, and on a non-expansive flow local
    /// errors add at most linearly, so the global error is bounded by
    /// `steps * (rtol * y_scale + atol)` with `y_scale` the largest state magnitude. (The
    /// propagated solution is of higher order than the embedded estimate, so this is
    /// conservative where the flow contracts; where it expands, the bound can fail, and the
    /// test that uses it says so.)
    pub fn accumulated_tolerance(&self, rtol: f64, atol: f64, y_scale: f64) -> f64 {
        self.steps.max(1) as f64 * (rtol * y_scale + atol)
    }
}

/// States at the requested stop times.
#[derive(Debug, Clone)]
pub struct Solution<const N: usize> {
    /// The stop times, as requested.
    pub t: Vec<f64>,
    /// The state at each stop time.
    pub y: Vec<[f64; N]>,
    /// Work statistics.
    pub stats: Stats,
}

/// An ODE integrator. `stops` must be sorted, strictly increasing and `>= t0`; a stop equal
/// to `t0` returns the initial state. `Sync` so that the analyses can share one integrator
/// across threads.
pub trait Integrator: Sync {
    /// Registry name.
    fn name(&self) -> &'static str;
    /// Integrates `model` from `(t0, y0)` and returns the state at every stop time.
    fn integrate<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        t0: f64,
        y0: [f64; N],
        stops: &[f64],
    ) -> Result<Solution<N>, IntegrateError>;

    /// Integrates every start of `starts` from `t0` onto every stop time: one result per start,
    /// in order, each what [`Integrator::integrate`] returns for it, bit for bit. The default
    /// runs the starts one by one on the thread pool; our explicit pairs run them
    /// [`crate::model::lanes::LANES`] at a time ([`batch`]).
    fn integrate_many<const N: usize, M: LaneField<N>>(
        &self,
        model: &M,
        t0: f64,
        starts: &[[f64; N]],
        stops: &[f64],
    ) -> batch::BatchResult<N> {
        starts
            .par_iter()
            .map(|y0| self.integrate(model, t0, *y0, stops))
            .collect()
    }

    /// Whether [`Integrator::integrate_dense`] gives a continuous extension of the method's
    /// own order (so that its values between the nodes are as accurate as the steps). The
    /// analyses use the dense output and events only then, and step onto samples otherwise;
    /// `integrate_dense` may still exist with a lower-order interpolant (the cubic Hermite
    /// of the Verner pairs), which a scene's `"output": {"mode": "dense"}` can ask for.
    fn has_dense_output(&self) -> bool {
        false
    }

    /// Integrates onto every stop time (exact landings, as [`Integrator::integrate`]) and
    /// returns the continuous solution over `[t0, last stop]` with the `events` found; a
    /// terminal event ends the run there. The default says the method has no dense output.
    fn integrate_dense<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        t0: f64,
        y0: [f64; N],
        stops: &[f64],
        events: &[Event],
    ) -> Result<DenseSolution<N>, IntegrateError> {
        let _ = (model, t0, y0, stops, events);
        Err(IntegrateError::InvalidSetting {
            field: "output.mode",
            value: format!("dense with {}", self.name()),
            allowed: "dense output and events need rk4 or one of our explicit pairs (diffsol methods have no continuous extension here)",
        })
    }
}

/// The default bound on the number of steps of one run.
pub const DEFAULT_MAX_STEPS: u64 = 200_000_000;

/// A configured integrator, selected by name (see [`METHODS`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Method {
    /// Classical fixed-step RK4.
    Rk4(rk4::Rk4),
    /// An adaptive diffsol method.
    Adaptive(diffsol::Diffsol),
    /// One of our own embedded explicit pairs.
    Explicit(Explicit),
}

/// Our own embedded explicit pairs (see [`explicit`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Pair {
    /// Dormand–Prince 8(5,3).
    Dop853,
    /// Verner's most efficient 7(6).
    Verner7,
    /// Verner's most efficient 9(8).
    Verner9,
}

/// An explicit pair with its tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Explicit {
    /// Which pair.
    pub pair: Pair,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Bound on attempted steps.
    pub max_steps: u64,
    /// Step-size controller (default [`Controller::Pi`]).
    pub controller: Controller,
}

impl Explicit {
    /// A pair with tolerances, the default step bound and the default controller.
    pub fn new(pair: Pair, rtol: f64, atol: f64) -> Self {
        Self {
            pair,
            rtol,
            atol,
            max_steps: DEFAULT_MAX_STEPS,
            controller: Controller::default(),
        }
    }

    /// The same pair with another step-size controller.
    pub fn with_controller(self, controller: Controller) -> Self {
        Self { controller, ..self }
    }

    fn control(&self) -> Result<explicit::Control, IntegrateError> {
        check_tolerances(self.rtol, self.atol)?;
        Ok(explicit::Control {
            rtol: self.rtol,
            atol: self.atol,
            max_steps: self.max_steps,
            controller: self.controller,
        })
    }
}

impl Pair {
    /// Every pair, in registry order.
    pub const ALL: [Pair; 3] = [Pair::Dop853, Pair::Verner7, Pair::Verner9];
    /// Registry name.
    pub const fn name(self) -> &'static str {
        match self {
            Pair::Dop853 => dop853::INFO.name,
            Pair::Verner7 => verner7::INFO.name,
            Pair::Verner9 => verner9::INFO.name,
        }
    }
    /// Looks a pair up by name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

impl Integrator for Explicit {
    fn name(&self) -> &'static str {
        self.pair.name()
    }
    fn integrate<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        t0: f64,
        y0: [f64; N],
        stops: &[f64],
    ) -> Result<Solution<N>, IntegrateError> {
        let control = self.control()?;
        match self.pair {
            Pair::Dop853 => explicit::solve::<dop853::Dop853, N, M>(model, t0, y0, stops, &control),
            Pair::Verner7 => {
                explicit::solve::<verner7::Verner7, N, M>(model, t0, y0, stops, &control)
            }
            Pair::Verner9 => {
                explicit::solve::<verner9::Verner9, N, M>(model, t0, y0, stops, &control)
            }
        }
    }
    fn integrate_many<const N: usize, M: LaneField<N>>(
        &self,
        model: &M,
        t0: f64,
        starts: &[[f64; N]],
        stops: &[f64],
    ) -> batch::BatchResult<N> {
        let c = match self.control() {
            Ok(c) => c,
            Err(e) => return starts.iter().map(|_| Err(e.clone())).collect(),
        };
        match self.pair {
            Pair::Dop853 => {
                batch::solve_batch_parallel::<dop853::Dop853, N, M>(model, t0, starts, stops, &c)
            }
            Pair::Verner7 => {
                batch::solve_batch_parallel::<verner7::Verner7, N, M>(model, t0, starts, stops, &c)
            }
            Pair::Verner9 => {
                batch::solve_batch_parallel::<verner9::Verner9, N, M>(model, t0, starts, stops, &c)
            }
        }
    }
    fn has_dense_output(&self) -> bool {
        // DOP853's 7th-order extension; the Verner pairs have only the cubic Hermite.
        self.pair == Pair::Dop853
    }
    fn integrate_dense<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        t0: f64,
        y0: [f64; N],
        stops: &[f64],
        events: &[Event],
    ) -> Result<DenseSolution<N>, IntegrateError> {
        let control = self.control()?;
        match self.pair {
            Pair::Dop853 => explicit::solve_dense::<dop853::Dop853, N, M>(
                model, t0, y0, stops, events, &control,
            ),
            Pair::Verner7 => explicit::solve_dense::<verner7::Verner7, N, M>(
                model, t0, y0, stops, events, &control,
            ),
            Pair::Verner9 => explicit::solve_dense::<verner9::Verner9, N, M>(
                model, t0, y0, stops, events, &control,
            ),
        }
    }
}

impl Method {
    /// Registry name of the method.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Rk4(m) => m.name(),
            Method::Adaptive(m) => m.name(),
            Method::Explicit(m) => m.name(),
        }
    }

    /// `(rtol, atol)` of an adaptive method, `None` for a fixed-step one.
    pub fn tolerances(&self) -> Option<(f64, f64)> {
        match self {
            Method::Rk4(_) => None,
            Method::Adaptive(m) => Some((m.rtol, m.atol)),
            Method::Explicit(m) => Some((m.rtol, m.atol)),
        }
    }

    /// Runs the configured integrator (static dispatch into the monomorphised loop).
    pub fn integrate<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        t0: f64,
        y0: [f64; N],
        stops: &[f64],
    ) -> Result<Solution<N>, IntegrateError> {
        match self {
            Method::Rk4(m) => m.integrate(model, t0, y0, stops),
            Method::Adaptive(m) => m.integrate(model, t0, y0, stops),
            Method::Explicit(m) => m.integrate(model, t0, y0, stops),
        }
    }

    /// Runs the configured integrator from many starts ([`Integrator::integrate_many`]).
    pub fn integrate_many<const N: usize, M: LaneField<N>>(
        &self,
        model: &M,
        t0: f64,
        starts: &[[f64; N]],
        stops: &[f64],
    ) -> batch::BatchResult<N> {
        match self {
            Method::Rk4(m) => m.integrate_many(model, t0, starts, stops),
            Method::Adaptive(m) => m.integrate_many(model, t0, starts, stops),
            Method::Explicit(m) => m.integrate_many(model, t0, starts, stops),
        }
    }

    /// Whether the configured integrator has dense output ([`Integrator::has_dense_output`]).
    pub fn has_dense_output(&self) -> bool {
        match self {
            Method::Rk4(m) => m.has_dense_output(),
            Method::Adaptive(m) => m.has_dense_output(),
            Method::Explicit(m) => m.has_dense_output(),
        }
    }

    /// Runs the configured integrator with dense output and events
    /// ([`Integrator::integrate_dense`]).
    pub fn integrate_dense<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        t0: f64,
        y0: [f64; N],
        stops: &[f64],
        events: &[Event],
    ) -> Result<DenseSolution<N>, IntegrateError> {
        match self {
            Method::Rk4(m) => m.integrate_dense(model, t0, y0, stops, events),
            Method::Adaptive(m) => m.integrate_dense(model, t0, y0, stops, events),
            Method::Explicit(m) => m.integrate_dense(model, t0, y0, stops, events),
        }
    }
}

impl Integrator for Method {
    fn name(&self) -> &'static str {
        Method::name(self)
    }
    fn integrate<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        t0: f64,
        y0: [f64; N],
        stops: &[f64],
    ) -> Result<Solution<N>, IntegrateError> {
        Method::integrate(self, model, t0, y0, stops)
    }
    fn integrate_many<const N: usize, M: LaneField<N>>(
        &self,
        model: &M,
        t0: f64,
        starts: &[[f64; N]],
        stops: &[f64],
    ) -> batch::BatchResult<N> {
        Method::integrate_many(self, model, t0, starts, stops)
    }
    fn has_dense_output(&self) -> bool {
        Method::has_dense_output(self)
    }
    fn integrate_dense<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        t0: f64,
        y0: [f64; N],
        stops: &[f64],
        events: &[Event],
    ) -> Result<DenseSolution<N>, IntegrateError> {
        Method::integrate_dense(self, model, t0, y0, stops, events)
    }
}

/// Whether an integrator is explicit or implicit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    /// Explicit.
    Explicit,
    /// Implicit (uses the analytic Jacobian).
    Implicit,
}

/// One registry entry, printed by `vesicle list`.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct MethodInfo {
    /// Name used in scenes and on the command line.
    pub name: &'static str,
    /// Order of accuracy (of the propagated solution).
    pub order: &'static str,
    /// Explicit or implicit.
    pub kind: Kind,
    /// Fixed step or adaptive.
    pub adaptive: bool,
    /// The scene fields this method reads.
    pub fields: &'static [&'static str],
    /// One line on what it is.
    pub description: &'static str,
}

/// The registry of integrators. Adding one: a file, a line here, and its arm in
/// [`Pair`] / [`diffsol::Scheme`]; [`registry`] then configures it by name for scenes,
/// verify, the benchmark and the tests.
pub const METHODS: &[MethodInfo] = &[
    rk4::INFO,
    diffsol::Scheme::Bdf.info(),
    diffsol::Scheme::Esdirk34.info(),
    diffsol::Scheme::TrBdf2.info(),
    diffsol::Scheme::Tsit45.info(),
    dop853::INFO,
    verner7::INFO,
    verner9::INFO,
];

/// The convergence order seen in a test: the least-squares slope of `log(error)` against
/// `log(step)` (DiffEqDevTools' `test_convergence`, diffrax's fitted order).
pub fn convergence_order(steps: &[f64], errors: &[f64]) -> f64 {
    let xs: Vec<f64> = steps.iter().map(|v| v.ln()).collect();
    let ys: Vec<f64> = errors.iter().map(|v| v.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

/// Validates the tolerances shared by every adaptive integrator, against the one source of
/// their ranges ([`crate::settings::RTOL`], [`crate::settings::ATOL`]).
pub(crate) fn check_tolerances(rtol: f64, atol: f64) -> Result<(), IntegrateError> {
    for (range, value, field) in [
        (crate::settings::RTOL, rtol, "rtol"),
        (crate::settings::ATOL, atol, "atol"),
    ] {
        if !range.contains(value) {
            return Err(IntegrateError::InvalidSetting {
                field,
                value: crate::settings::short(value),
                allowed: range.allowed,
            });
        }
    }
    Ok(())
}

/// Validates the stop list shared by every integrator.
/// [`check_stops`], and that the initial state is inside the model's domain.
pub(crate) fn check_start<const N: usize, M: VectorField<N>>(
    model: &M,
    t0: f64,
    y0: &[f64; N],
    stops: &[f64],
) -> Result<(), IntegrateError> {
    check_stops(t0, stops)?;
    match model.domain_violation(y0) {
        Some(reason) => Err(IntegrateError::DomainExit {
            t: t0,
            state: y0.to_vec(),
            reason,
        }),
        None => Ok(()),
    }
}

pub(crate) fn check_stops(t0: f64, stops: &[f64]) -> Result<(), IntegrateError> {
    let bad = |value: f64| IntegrateError::InvalidSetting {
        field: "stops",
        value: value.to_string(),
        allowed: "finite, sorted, strictly increasing times >= t0",
    };
    let mut prev = t0;
    for (i, &t) in stops.iter().enumerate() {
        if !t.is_finite() || t < prev || (i > 0 && t == prev) {
            return Err(bad(t));
        }
        prev = t;
    }
    Ok(())
}
