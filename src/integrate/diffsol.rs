//! The adaptive integrators of the [`diffsol`](https://docs.rs/diffsol) crate (pinned
//! `=0.19.0`); this is the only file of the project that imports it.
//!
//! * `bdf`: variable-order (1–5) BDF in the fixed-leading-coefficient Nordsieck form
//!   (Byrne & Hindmarsh 1975; Shampine & Reichelt 1997), Newton with the analytic Jacobian.
//! * `esdirk34`: the 4-stage ESDIRK 3(4) of Kennedy & Carpenter (2016), L-stable.
//! * `tr_bdf2`: trapezoid + BDF2 as a 3-stage ESDIRK 2(3) (Bank et al. 1985; Hosea &
//!   Shampine 1996), L-stable.
//! * `tsit45`: Tsitouras' explicit 5(4) pair (Tsitouras 2011), FSAL.
//!
//! Each run lands exactly on every stop time via `set_stop_time` (no interpolation), so the
//! stroboscopic samples are the integrator's own states. Statistics are read from the
//! solver (`get_statistics`) and from the RHS operator's call counters.
//!
//! **Domain.** diffsol's RHS closures cannot fail, so a stage state outside the model's domain
//! gets a huge finite derivative (`DOMAIN_PENALTY`): the step's error estimate is then far
//! above 1 and the step is rejected and shrunk (a NaN would not do: `f64::max` discards NaN
//! in diffsol's error norm, which would let the step pass). If the true solution leaves the
//! domain the step size collapses and the run ends with [`IntegrateError::StepSizeUnderflow`]
//! or [`IntegrateError::DomainExit`]; an accepted state outside the domain (never seen, but
//! checked after every step) ends it with [`IntegrateError::DomainExit`].
//!
//! **Start and collapse.** The penalty can make diffsol's starting-step estimate zero (its
//! trial step leaves the domain, and the penalty's scaled square overflows); such a start is
//! replaced by ours (`start_step`). An accepted step that neither lands on a stop nor
//! advances `t` by more than `1e-14 max(1, |t|)` ends the run with
//! [`IntegrateError::StepSizeUnderflow`], the test of our own loop, since diffsol's explicit
//! schemes would otherwise go on at `h = 0` until `max_steps`.

use super::{
    check_start, check_tolerances, Integrator, Kind, MethodInfo, Solution, Stats, DEFAULT_MAX_STEPS,
};
use crate::error::IntegrateError;
use crate::model::VectorField;
use diffsol::error::{DiffsolError, OdeSolverError};
use diffsol::{
    NalgebraLU, NalgebraMat, OdeBuilder, OdeEquations, OdeSolverMethod, OdeSolverStopReason, Op,
};
use serde::Serialize;
use std::time::Instant;

/// Derivative returned for a stage state outside the domain (see the module docs).
const DOMAIN_PENALTY: f64 = 1e150;

/// The diffsol scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Scheme {
    /// Variable-order BDF.
    Bdf,
    /// ESDIRK 3(4).
    Esdirk34,
    /// TR-BDF2.
    TrBdf2,
    /// Tsitouras 5(4).
    Tsit45,
}

impl Scheme {
    /// Every scheme, in registry order.
    pub const ALL: [Scheme; 4] = [
        Scheme::Bdf,
        Scheme::Esdirk34,
        Scheme::TrBdf2,
        Scheme::Tsit45,
    ];

    /// Registry entry.
    pub const fn info(self) -> MethodInfo {
        const FIELDS: &[&str] = &["rtol", "atol", "max_steps"];
        match self {
            Scheme::Bdf => MethodInfo {
                name: "bdf",
                order: "1-5",
                kind: Kind::Implicit,
                adaptive: true,
                fields: FIELDS,
                description: "diffsol variable-order BDF (NDF form), analytic Jacobian",
            },
            Scheme::Esdirk34 => MethodInfo {
                name: "esdirk34",
                order: "3(4)",
                kind: Kind::Implicit,
                adaptive: true,
                fields: FIELDS,
                description: "diffsol ESDIRK 3(4) of Kennedy & Carpenter, L-stable",
            },
            Scheme::TrBdf2 => MethodInfo {
                name: "tr_bdf2",
                order: "2(3)",
                kind: Kind::Implicit,
                adaptive: true,
                fields: FIELDS,
                description: "diffsol TR-BDF2, L-stable",
            },
            Scheme::Tsit45 => MethodInfo {
                name: "tsit45",
                order: "5(4)",
                kind: Kind::Explicit,
                adaptive: true,
                fields: FIELDS,
                description: "diffsol Tsitouras 5(4) explicit pair",
            },
        }
    }

    /// Registry name.
    pub const fn name(self) -> &'static str {
        self.info().name
    }

    /// The order diffsol's starting-step estimate uses for the scheme (BDF starts at order
    /// 1; the Runge–Kutta schemes at their tableau's order).
    const fn start_order(self) -> u32 {
        match self {
            Scheme::Bdf => 1,
            Scheme::Esdirk34 => 3,
            Scheme::TrBdf2 => 2,
            Scheme::Tsit45 => 5,
        }
    }

    /// Looks a scheme up by registry name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// An adaptive diffsol integrator with its tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Diffsol {
    /// Which scheme.
    pub scheme: Scheme,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Bound on the number of accepted steps.
    pub max_steps: u64,
}

impl Diffsol {
    /// A scheme with tolerances and the default step bound.
    pub fn new(scheme: Scheme, rtol: f64, atol: f64) -> Self {
        Self {
            scheme,
            rtol,
            atol,
            max_steps: DEFAULT_MAX_STEPS,
        }
    }
}

/// Maps a diffsol failure to ours, with the state where it happened.
fn map_error(
    method: &'static str,
    e: DiffsolError,
    t: f64,
    y: Vec<f64>,
    h: f64,
    max_steps: u64,
    t_end: f64,
) -> IntegrateError {
    match e {
        DiffsolError::OdeSolverError(OdeSolverError::StepSizeTooSmall { time }) => {
            IntegrateError::StepSizeUnderflow {
                t: time,
                h,
                state: y,
            }
        }
        DiffsolError::OdeSolverError(OdeSolverError::TooManyTimesteps { time, .. }) => {
            IntegrateError::TooManySteps {
                max_steps,
                t: time,
                t_end,
            }
        }
        other => IntegrateError::Backend {
            method,
            t,
            message: other.to_string(),
        },
    }
}

impl Integrator for Diffsol {
    fn name(&self) -> &'static str {
        self.scheme.name()
    }

    fn integrate<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        t0: f64,
        y0: [f64; N],
        stops: &[f64],
    ) -> Result<Solution<N>, IntegrateError> {
        check_tolerances(self.rtol, self.atol)?;
        check_start(model, t0, &y0, stops)?;
        let rhs = |x: &[f64], _p: &[f64], t: f64, out: &mut [f64]| {
            let y: [f64; N] = std::array::from_fn(|i| x[i]);
            if model.domain_violation(&y).is_some() {
                out.fill(DOMAIN_PENALTY);
                return;
            }
            out.copy_from_slice(&model.rhs(t, &y));
        };
        let jac_vec = |x: &[f64], _p: &[f64], t: f64, v: &[f64], out: &mut [f64]| {
            let y: [f64; N] = std::array::from_fn(|i| x[i]);
            if model.domain_violation(&y).is_some() {
                out.fill(0.0);
                return;
            }
            let j = model.jacobian(t, &y);
            for (i, row) in j.iter().enumerate() {
                out[i] = row.iter().zip(v).map(|(a, b)| a * b).sum();
            }
        };
        let init = |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y0);
        let backend = |e: DiffsolError| IntegrateError::Backend {
            method: self.name(),
            t: t0,
            message: e.to_string(),
        };
        let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
            .t0(t0)
            .rtol(self.rtol)
            .atol([self.atol; N])
            .rhs_implicit(rhs, jac_vec)
            .init(init, N)
            .build()
            .map_err(backend)?;
        problem.ode_options.max_number_timesteps =
            usize::try_from(self.max_steps).unwrap_or(usize::MAX);
        let start = Instant::now();
        type Ls = NalgebraLU<f64>;
        let (y, steps, rejected, start_evals) = match self.scheme {
            Scheme::Bdf => drive(
                self,
                &mut problem.bdf::<Ls>().map_err(backend)?,
                stops,
                t0,
                model,
            )?,
            Scheme::Esdirk34 => drive(
                self,
                &mut problem.esdirk34::<Ls>().map_err(backend)?,
                stops,
                t0,
                model,
            )?,
            Scheme::TrBdf2 => drive(
                self,
                &mut problem.tr_bdf2::<Ls>().map_err(backend)?,
                stops,
                t0,
                model,
            )?,
            Scheme::Tsit45 => drive(
                self,
                &mut problem.tsit45().map_err(backend)?,
                stops,
                t0,
                model,
            )?,
        };
        let wall_seconds = start.elapsed().as_secs_f64();
        let op = problem.eqn.rhs().statistics();
        Ok(Solution {
            t: stops.to_vec(),
            y,
            stats: Stats {
                steps,
                rejected,
                rhs_evals: op.number_of_calls as u64 + start_evals,
                jac_evals: (op.number_of_matrix_evals as u64)
                    .max(op.number_of_jac_muls.div_ceil(N) as u64),
                wall_seconds,
            },
        })
    }
}

/// Replaces diffsol's starting step when it is unusable (zero, negative or not finite) by
/// ours ([`super::explicit::initial_step`]). diffsol's estimate (Hairer's, as ours) squares the
/// scaled difference of the derivatives at `y0` and after a trial Euler step; when that step
/// leaves the domain, [`DOMAIN_PENALTY`] over a tight `atol` overflows the square and the
/// estimate is `h = 0` (seen at `rtol = 1e-14`, `atol = 1e-10` on a V* = 0.99 vesicle), with
/// which BDF fails at once and Tsit45 would never advance. Ours shrinks the trial step
/// instead. Any usable estimate is kept, so every other run has diffsol's own bits. Returns
/// the right-hand-side evaluations it made (none when diffsol's estimate is kept).
fn start_step<'a, const N: usize, Eqn, S, M>(
    cfg: &Diffsol,
    solver: &mut S,
    model: &M,
    t0: f64,
    t_end: f64,
) -> u64
where
    Eqn: OdeEquations<T = f64, V = diffsol::NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
    M: VectorField<N>,
{
    let h = solver.state().h;
    if h.is_finite() && h > super::explicit::step_floor(t0) {
        return 0;
    }
    let y0: [f64; N] = std::array::from_fn(|i| solver.state().y[i]);
    let f0 = model.rhs(t0, &y0);
    let mut evals = 1;
    let h = super::explicit::initial_step(
        model,
        t0,
        &y0,
        &f0,
        cfg.scheme.start_order(),
        (cfg.rtol, cfg.atol),
        (t_end - t0).max(f64::MIN_POSITIVE),
        &mut evals,
    );
    *solver.state_mut().h = h;
    evals
}

/// What [`drive`] returns: the states at the stops, the accepted and rejected steps, and the
/// right-hand-side evaluations made outside diffsol.
type Driven<const N: usize> = (Vec<[f64; N]>, u64, u64, u64);

/// Steps `solver` onto every stop time in turn; returns the states, (steps, rejected) and the
/// right-hand-side evaluations made outside diffsol (by [`start_step`]).
fn drive<'a, const N: usize, Eqn, S, M>(
    cfg: &Diffsol,
    solver: &mut S,
    stops: &[f64],
    t0: f64,
    model: &M,
) -> Result<Driven<N>, IntegrateError>
where
    Eqn: OdeEquations<T = f64, V = diffsol::NalgebraVec<f64>> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
    M: VectorField<N>,
{
    let t_end = *stops.last().unwrap_or(&t0);
    let state_of = |s: &S| -> [f64; N] {
        let st = s.state();
        std::array::from_fn(|i| st.y[i])
    };
    let fail = |s: &S, e: DiffsolError| {
        let st = s.state();
        map_error(
            cfg.name(),
            e,
            st.t,
            (0..N).map(|i| st.y[i]).collect(),
            st.h,
            cfg.max_steps,
            t_end,
        )
    };
    let start_evals = start_step(cfg, solver, model, t0, t_end);
    let mut out = Vec::with_capacity(stops.len());
    for &stop in stops {
        if stop > solver.state().t {
            solver.set_stop_time(stop).map_err(|e| fail(solver, e))?;
            loop {
                let t_before = solver.state().t;
                let reason = solver.step().map_err(|e| fail(solver, e))?;
                let y = state_of(solver);
                let t = solver.state().t;
                // An accepted step that neither lands nor advances is the step size having
                // collapsed (diffsol's explicit schemes would go on at h = 0 until max_steps):
                // the same underflow test as our own loop's.
                if !matches!(reason, OdeSolverStopReason::TstopReached)
                    && t - t_before <= super::explicit::step_floor(t)
                {
                    return Err(IntegrateError::StepSizeUnderflow {
                        t,
                        h: solver.state().h,
                        state: y.to_vec(),
                    });
                }
                if let Some(reason) = model.domain_violation(&y) {
                    return Err(IntegrateError::DomainExit {
                        t: solver.state().t,
                        state: y.to_vec(),
                        reason,
                    });
                }
                if let OdeSolverStopReason::TstopReached = reason {
                    break;
                }
            }
        }
        out.push(state_of(solver));
    }
    let st = solver.get_statistics();
    let rejected = st.number_of_error_test_failures + st.number_of_nonlinear_solver_fails;
    Ok((out, st.number_of_steps as u64, rejected as u64, start_evals))
}
