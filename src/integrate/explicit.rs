//! The solve loop shared by our adaptive explicit Runge–Kutta pairs (as in diffrax: a pair
//! only *attempts* a step and returns its error estimate; this loop accepts or rejects, picks
//! the next step size, and lands exactly on every stop time).
//!
//! Step-size control: a [`Controller`] (module [`super::controller`]; default Gustafsson's
//! PI controller, the elementary I-controller of Hairer's DOP853 selectable for comparison).
//! The initial step is Hairer's `hinit` estimate. A trial stage outside the model's domain is
//! a rejection (the step is halved), so a pair never evaluates the RHS outside
//! `0 < alpha < alpha_max`; a step size below `1e-14 max(1, |t|)` ends the run with
//! [`IntegrateError::StepSizeUnderflow`].
//!
//! Dense output ([`solve_dense`]): the same loop, with the pair's continuous extension
//! ([`EmbeddedPair::dense`]) built for every accepted step and scanned for events.

use super::controller::{ControlState, Controller};
use super::dense::{DenseBuilder, DenseSolution, Segment};
use super::events::Event;
use super::{check_start, Solution, Stats};
use crate::error::IntegrateError;
use crate::model::lanes::{FieldOn, Real};
use crate::model::VectorField;
use std::ops::ControlFlow;
use std::time::Instant;

/// Most stages of any pair (DOP853 with its three dense-output stages: 16).
pub const MAX_STAGES: usize = 16;
/// The stage buffer of one step, owned by the solve loop (no allocation per step); `T` is
/// `f64`, or [`crate::model::Lanes`] in the batch kernel.
pub type Stages<const N: usize, T = f64> = [[T; N]; MAX_STAGES];

/// One attempted step on a value type `T` ([`Real`]: one state, or a group of lanes, each lane
/// its own `t`, `h` and state), from [`EmbeddedPair::trial`].
#[derive(Debug, Clone, Copy)]
pub struct Trial<T: Real, const N: usize> {
    /// The propagated solution at `t + h`.
    pub y: [T; N],
    /// `v(t + h, y)` (first stage of the next step, FSAL).
    pub f: [T; N],
    /// Scaled error norm (accept when `<= 1`).
    pub err: T,
    /// The lanes in which a stage (or the new state) left the domain: their other fields mean
    /// nothing. Once every lane is outside, the step stops there.
    pub outside: T::Mask,
}

impl<T: Real, const N: usize> Trial<T, N> {
    /// The trial of a step whose every lane left the domain.
    #[inline(always)]
    pub fn outside(outside: T::Mask) -> Self {
        let zero = T::from(0.0);
        Self {
            y: [zero; N],
            f: [zero; N],
            err: zero,
            outside,
        }
    }

    /// The stage state `yi` to evaluate: in a lane already outside the domain its start state
    /// `y` instead (so the model is never evaluated outside its domain; that lane's result is
    /// discarded anyway). On one `f64` this is always `yi` (a step outside has returned).
    #[inline(always)]
    pub fn guard(outside: T::Mask, y: &[T; N], yi: &[T; N]) -> [T; N] {
        let mut out = *yi;
        for n in 0..N {
            out[n] = T::select(outside, y[n], yi[n]);
        }
        out
    }
}

/// The result of one attempted step.
pub enum Attempt<const N: usize> {
    /// All stages were inside the domain.
    Done {
        /// The propagated solution at `t + h`.
        y: [f64; N],
        /// `v(t + h, y)` (first stage of the next step, FSAL).
        f: [f64; N],
        /// Scaled error norm (accept when `<= 1`).
        err: f64,
    },
    /// A stage left the domain: reject and shrink.
    OutOfDomain,
}

/// An embedded explicit Runge–Kutta pair.
pub trait EmbeddedPair: Sync {
    /// Order of the propagated solution.
    const ORDER: u32;
    /// Exponent denominator of the controller: `err^(-1/CONTROL_ORDER)`.
    const CONTROL_ORDER: f64;
    /// RHS evaluations per attempted step (with FSAL: the stages after the first).
    const EVALS_PER_STEP: u64;
    /// Order of the continuous extension (DOP853: 7; the Hermite default: 3).
    const DENSE_ORDER: u32 = 3;
    /// Extra RHS evaluations of the continuous extension per accepted step.
    const DENSE_EVALS: u64 = 0;
    /// Attempts a step of size `h` from `(t, y)` with `f0 = v(t, y)`, error scaled by
    /// `atol + rtol max(|y|, |y_new|)`; the stages are left in `k`. Written once for one state
    /// (`T = f64`) and for a group of lanes (`T = Lanes`, each lane with its own `t`, `h`, `y`),
    /// lane-wise in the same operations, so each lane gets the bits of the scalar step.
    #[allow(clippy::too_many_arguments)]
    fn trial<T: Real, const N: usize, M: FieldOn<T, N>>(
        model: &M,
        t: T,
        y: &[T; N],
        f0: &[T; N],
        h: T,
        rtol: f64,
        atol: f64,
        k: &mut Stages<N, T>,
    ) -> Trial<T, N>;

    /// [`EmbeddedPair::trial`] on one state.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn attempt<const N: usize, M: VectorField<N>>(
        model: &M,
        t: f64,
        y: &[f64; N],
        f0: &[f64; N],
        h: f64,
        rtol: f64,
        atol: f64,
        k: &mut Stages<N>,
    ) -> Attempt<N> {
        let r = Self::trial::<f64, N, M>(model, t, y, f0, h, rtol, atol, k);
        if r.outside {
            Attempt::OutOfDomain
        } else {
            Attempt::Done {
                y: r.y,
                f: r.f,
                err: r.err,
            }
        }
    }
    /// The dense output of the step just accepted from `(t, y)` to `(t + h, y1)` with
    /// `f1 = v(t + h, y1)` and the step's stages in `k`; `None` if an extra stage would leave
    /// the model's domain (the loop then rejects the step and halves it). Default: the cubic
    /// Hermite interpolant of the end values and slopes ([`Segment::hermite`]).
    #[allow(clippy::too_many_arguments)]
    fn dense<const N: usize, M: VectorField<N>>(
        _model: &M,
        t: f64,
        h: f64,
        y: &[f64; N],
        y1: &[f64; N],
        f1: &[f64; N],
        k: &mut Stages<N>,
    ) -> Option<Segment<N>> {
        Some(Segment::hermite(t, h, y, y1, &k[0], f1))
    }
}

/// The Butcher tableau of an embedded explicit pair with `S` stages, for the pairs that need
/// nothing beyond the textbook step (Verner's: [`super::verner7`], [`super::verner9`]):
///
/// ```text
/// k_i = v(t + c_i h, y + h sum_{j<i} a_ij k_j),   i = 1..S   (k_1 = v(t, y), given)
/// y_{n+1} = y_n + h sum_i b_i k_i
/// err = || h sum_i e_i k_i ||,   e_i = b_i - bhat_i,  RMS norm scaled by atol + rtol max(|y_n|, |y_{n+1}|)
/// ```
/// and `v(t + h, y_{n+1})` evaluated for the next step (for a pair that is not FSAL this is one
/// more evaluation than its stages: `EVALS_PER_STEP = S`).
#[derive(Debug, Clone, Copy)]
pub struct Tableau<const S: usize> {
    /// Nodes `c_i`.
    pub c: [f64; S],
    /// Strictly lower triangular `a_ij`.
    pub a: [[f64; S]; S],
    /// Weights of the propagated solution.
    pub b: [f64; S],
    /// Error weights `b_i - bhat_i`.
    pub e: [f64; S],
}

/// A dense row of `S` coefficients from its nonzero entries `(j, a_j)`, `j` counted from 1 as
/// in the published tables (so that a tableau reads like its source).
pub const fn sparse_row<const S: usize>(entries: &[(usize, f64)]) -> [f64; S] {
    let mut row = [0.0; S];
    let mut i = 0;
    while i < entries.len() {
        row[entries[i].0 - 1] = entries[i].1;
        i += 1;
    }
    row
}

impl<const S: usize> Tableau<S> {
    /// One attempted step (see the type's equations) on one state or a group of lanes
    /// ([`EmbeddedPair::trial`]); the stages are left in `k[..S]`. Called on a `const` tableau
    /// and inlined, so the zero coefficients are folded away.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn trial<T: Real, const N: usize, M: FieldOn<T, N>>(
        &self,
        model: &M,
        t: T,
        y: &[T; N],
        f0: &[T; N],
        h: T,
        rtol: f64,
        atol: f64,
        k: &mut Stages<N, T>,
    ) -> Trial<T, N> {
        k[0] = *f0;
        let mut outside = T::none();
        for i in 1..S {
            let mut yi = *y;
            for (kj, &a) in k.iter().zip(&self.a[i]).take(i) {
                if a != 0.0 {
                    for n in 0..N {
                        yi[n] = yi[n] + h * T::from(a) * kj[n];
                    }
                }
            }
            outside = T::either(outside, model.outside(&yi));
            if T::all(outside) {
                return Trial::outside(outside);
            }
            k[i] = model.eval(t + T::from(self.c[i]) * h, &Trial::guard(outside, y, &yi));
        }
        let mut y_new = *y;
        let mut e = [T::from(0.0); N];
        for (ki, (&b, &w)) in k.iter().zip(self.b.iter().zip(&self.e)) {
            for n in 0..N {
                if b != 0.0 {
                    y_new[n] = y_new[n] + h * T::from(b) * ki[n];
                }
                if w != 0.0 {
                    e[n] = e[n] + h * T::from(w) * ki[n];
                }
            }
        }
        outside = T::either(outside, model.outside(&y_new));
        if T::all(outside) {
            return Trial::outside(outside);
        }
        let mut s = T::from(0.0);
        for n in 0..N {
            let sk = T::from(atol) + T::from(rtol) * y[n].abs().max(y_new[n].abs());
            s = s + (e[n] / sk) * (e[n] / sk);
        }
        Trial {
            f: model.eval(t + h, &Trial::guard(outside, y, &y_new)),
            y: y_new,
            err: (s / T::from(N as f64)).sqrt(),
            outside,
        }
    }

    /// The consistency and order conditions of the tableau up to order 4, each as
    /// `(name, residual, scale)`, `scale` being the same sum evaluated on the magnitudes of
    /// every coefficient (so that a residual of a few `f64::EPSILON * scale` is round-off of
    /// the coefficients as stored): row sums `sum_j a_ij = c_i`, and for both weight vectors,
    /// `w = b` and the embedded `w = b - e`, the eight trees up to order 4 (HNW I, Sec. II.2,
    /// Table 2.2): `sum w = 1`, `sum w c = 1/2`, `sum w c^2 = 1/3`, `sum w a c = 1/6`,
    /// `sum w c^3 = 1/4`, `sum w c (a c) = 1/8`, `sum w a c^2 = 1/12`, `sum w a a c = 1/24`.
    pub fn conditions(&self) -> Vec<(String, f64, f64)> {
        let mut out = Vec::new();
        for i in 0..S {
            let sum: f64 = self.a[i].iter().sum();
            let scale: f64 = self.a[i].iter().map(|a| a.abs()).sum::<f64>() + self.c[i].abs();
            out.push((format!("row sum {}", i + 1), sum - self.c[i], scale));
        }
        // The elementary weights Phi of the eight trees, for one (a, c).
        let trees = |a: &[[f64; S]; S], c: &[f64; S]| -> [[f64; S]; 8] {
            let mul = |v: &[f64; S]| -> [f64; S] {
                std::array::from_fn(|i| (0..S).map(|j| a[i][j] * v[j]).sum())
            };
            let ac = mul(c);
            let c2 = c.map(|x| x * x);
            [
                [1.0; S],
                *c,
                c2,
                ac,
                c.map(|x| x * x * x),
                std::array::from_fn(|i| c[i] * ac[i]),
                mul(&c2),
                mul(&ac),
            ]
        };
        let expected = [
            1.0,
            0.5,
            1.0 / 3.0,
            1.0 / 6.0,
            0.25,
            0.125,
            1.0 / 12.0,
            1.0 / 24.0,
        ];
        let names = ["1", "c", "c^2", "ac", "c^3", "c ac", "ac^2", "aac"];
        let phi = trees(&self.a, &self.c);
        let phi_abs = trees(&self.a.map(|r| r.map(f64::abs)), &self.c.map(f64::abs));
        let bhat: [f64; S] = std::array::from_fn(|i| self.b[i] - self.e[i]);
        for (label, w) in [("b", self.b), ("bhat", bhat)] {
            for m in 0..8 {
                let sum: f64 = (0..S).map(|i| w[i] * phi[m][i]).sum();
                let scale: f64 = (0..S).map(|i| w[i].abs() * phi_abs[m][i]).sum();
                out.push((
                    format!("sum {label} {}", names[m]),
                    sum - expected[m],
                    scale,
                ));
            }
        }
        out
    }
}

/// Implements [`EmbeddedPair`] for a pair whose step is a plain [`Tableau`] step:
/// `tableau_pair!(Type, TABLEAU, order p, control k, evals e)`.
macro_rules! tableau_pair {
    ($pair:ty, $tableau:expr, order $p:expr, control $k:expr, evals $e:expr) => {
        impl $crate::integrate::explicit::EmbeddedPair for $pair {
            const ORDER: u32 = $p;
            const CONTROL_ORDER: f64 = $k;
            const EVALS_PER_STEP: u64 = $e;

            #[inline(always)]
            fn trial<
                T: $crate::model::lanes::Real,
                const N: usize,
                M: $crate::model::lanes::FieldOn<T, N>,
            >(
                model: &M,
                t: T,
                y: &[T; N],
                f0: &[T; N],
                h: T,
                rtol: f64,
                atol: f64,
                k: &mut $crate::integrate::explicit::Stages<N, T>,
            ) -> $crate::integrate::explicit::Trial<T, N> {
                $tableau.trial(model, t, y, f0, h, rtol, atol, k)
            }
        }
    };
}
pub(crate) use tableau_pair;

/// Tolerances and bounds of a run.
#[derive(Debug, Clone, Copy)]
pub struct Control {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Bound on attempted steps.
    pub max_steps: u64,
    /// The step-size controller.
    pub controller: Controller,
}

#[inline(always)]
fn rms<const N: usize>(v: &[f64; N], y: &[f64; N], rtol: f64, atol: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..N {
        let sk = atol + rtol * y[i].abs();
        s += (v[i] / sk) * (v[i] / sk);
    }
    (s / N as f64).sqrt()
}

/// The smallest step size at time `t` that is still a step, `1e-14 max(1, |t|)` (about 45
/// ulp of `t`): a step at or below it is the step size having collapsed
/// ([`IntegrateError::StepSizeUnderflow`]), here and in the diffsol drivers.
pub(crate) fn step_floor(t: f64) -> f64 {
    1e-14 * t.abs().max(1.0)
}

/// Hairer's initial step estimate (*Solving ODEs I*, Sec. II.4, "starting step size") for a
/// method of order `order` at tolerances `(rtol, atol)`: a trial Euler step that leaves the
/// model's domain gives a hundredth of the trial step instead of its second-derivative
/// estimate. Also the diffsol drivers' start when diffsol's own estimate is unusable
/// ([`super::diffsol`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn initial_step<const N: usize, M: VectorField<N>>(
    model: &M,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    order: u32,
    (rtol, atol): (f64, f64),
    span: f64,
    evals: &mut u64,
) -> f64 {
    let d0 = rms(y, y, rtol, atol);
    let d1 = rms(f0, y, rtol, atol);
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(span);
    let mut y1 = *y;
    for i in 0..N {
        y1[i] += h0 * f0[i];
    }
    if model.domain_violation(&y1).is_some() {
        return h0 * 1e-2;
    }
    let f1 = model.rhs(t + h0, &y1);
    *evals += 1;
    let mut df = [0.0; N];
    for i in 0..N {
        df[i] = f1[i] - f0[i];
    }
    let d2 = rms(&df, y, rtol, atol) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / (order as f64 + 1.0))
    };
    (100.0 * h0).min(h1).min(span)
}

/// What the solve loop does after an accepted step.
enum Hook {
    /// Go on.
    Continue,
    /// Reject the step after all (a dense-output stage left the domain): halve it.
    Reject,
    /// End the run here (a terminal event).
    Stop,
}

/// One trajectory of the adaptive loop, advanced one attempted step at a time by
/// [`drive`] (one trajectory) and by the batch kernel ([`super::batch`], a trajectory per
/// lane): both take exactly the same decisions, so a trajectory's steps and bits do not depend
/// on which of them runs it.
pub(crate) struct Run<'s, const N: usize> {
    stops: &'s [f64],
    /// Index of the next stop to reach.
    next: usize,
    max_steps: u64,
    t_end: f64,
    /// The current time, state and `v(t, y)`.
    pub(crate) t: f64,
    pub(crate) y: [f64; N],
    pub(crate) f: [f64; N],
    /// The controller's proposal for the next step.
    h: f64,
    control: ControlState,
    stats: Stats,
    out: Vec<[f64; N]>,
    start: Instant,
}

/// The step a [`Run`] asks to attempt next.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Proposal {
    /// The step size.
    pub(crate) h: f64,
    /// Whether it lands on the next stop.
    pub(crate) last: bool,
}

impl<'s, const N: usize> Run<'s, N> {
    /// Checks the start and the stops, evaluates `v(t0, y0)` and Hairer's initial step.
    pub(crate) fn start<M: VectorField<N>>(
        model: &M,
        order: u32,
        control_order: f64,
        t0: f64,
        y0: [f64; N],
        stops: &'s [f64],
        c: &Control,
    ) -> Result<Self, IntegrateError> {
        check_start(model, t0, &y0, stops)?;
        let start = Instant::now();
        let t_end = *stops.last().unwrap_or(&t0);
        let mut stats = Stats::default();
        let f = model.rhs(t0, &y0);
        stats.rhs_evals = 1;
        let h = initial_step(
            model,
            t0,
            &y0,
            &f,
            order,
            (c.rtol, c.atol),
            (t_end - t0).max(f64::MIN_POSITIVE),
            &mut stats.rhs_evals,
        );
        Ok(Self {
            stops,
            next: 0,
            max_steps: c.max_steps,
            t_end,
            t: t0,
            y: y0,
            f,
            h,
            control: ControlState::new(c.controller, control_order),
            stats,
            out: Vec::with_capacity(stops.len()),
            start,
        })
    }

    /// Records the stops reached, then proposes the next step (`None` once the last stop is
    /// reached), counting its `evals` RHS evaluations; an error when the step bound is reached
    /// or the step size collapsed.
    #[inline(always)]
    pub(crate) fn propose(&mut self, evals: u64) -> Result<Option<Proposal>, IntegrateError> {
        while self.next < self.stops.len() && self.t >= self.stops[self.next] {
            self.out.push(self.y);
            self.next += 1;
        }
        let Some(&stop) = self.stops.get(self.next) else {
            return Ok(None);
        };
        if self.stats.steps + self.stats.rejected >= self.max_steps {
            return Err(IntegrateError::TooManySteps {
                max_steps: self.max_steps,
                t: self.t,
                t_end: self.t_end,
            });
        }
        let (h, last) = self.control.landing(self.h, stop - self.t);
        // Underflow is the controller's step collapsing. A short step that only lands on a
        // stop close by (a span of 1e-14, say) is not one: it is taken.
        if h.is_nan() || (!last && h <= step_floor(self.t)) {
            return Err(IntegrateError::StepSizeUnderflow {
                t: self.t,
                h,
                state: self.y.to_vec(),
            });
        }
        self.stats.rhs_evals += evals;
        Ok(Some(Proposal { h, last }))
    }

    /// The time after the accepted step `p`.
    #[inline(always)]
    fn t_after(&self, p: Proposal) -> f64 {
        if p.last {
            self.stops[self.next]
        } else {
            self.t + p.h
        }
    }

    /// Accepts step `p` with scaled error `err`, ending at `y` with `v = f` there.
    #[inline(always)]
    pub(crate) fn accept(&mut self, p: Proposal, err: f64, y: [f64; N], f: [f64; N]) {
        self.h = self
            .control
            .accept(self.h, p.h, err, p.last && p.h < self.h);
        self.t = self.t_after(p);
        self.y = y;
        self.f = f;
        self.stats.steps += 1;
    }

    /// Rejects step `p` on its scaled error `err > 1`: the controller shrinks it.
    #[inline(always)]
    pub(crate) fn reject(&mut self, p: Proposal, err: f64) {
        self.h = self.control.reject(p.h, err);
        self.stats.rejected += 1;
    }

    /// Rejects step `p` because a stage (or its dense output) left the domain: it is halved.
    #[inline(always)]
    pub(crate) fn halve(&mut self, p: Proposal) {
        self.control.reject(p.h, f64::INFINITY);
        self.h = 0.5 * p.h;
        self.stats.rejected += 1;
    }

    /// Accepts step `p` and ends the run after it (a terminal event); the stop it was heading
    /// for is not recorded.
    fn end_after(&mut self, p: Proposal, y: [f64; N]) {
        self.stats.steps += 1;
        self.t = self.t_after(p);
        self.y = y;
        self.next = self.stops.len();
    }

    /// The states at the stops reached, the final `(t, y)`, and the statistics.
    pub(crate) fn finish(mut self) -> (Vec<[f64; N]>, f64, [f64; N], Stats) {
        self.stats.wall_seconds = self.start.elapsed().as_secs_f64();
        (self.out, self.t, self.y, self.stats)
    }
}

/// The adaptive loop shared by [`solve`] and [`solve_dense`]: lands on every stop time, calls
/// `on_accept(t, h, y, y_new, f_new, k, evals)` after each accepted step, and returns the
/// states at the stops reached, the final `(t, y)`, and the statistics.
#[allow(clippy::type_complexity)]
fn drive<P: EmbeddedPair, const N: usize, M: VectorField<N>, H>(
    model: &M,
    t0: f64,
    y0: [f64; N],
    stops: &[f64],
    c: &Control,
    mut on_accept: H,
) -> Result<(Vec<[f64; N]>, f64, [f64; N], Stats), IntegrateError>
where
    H: FnMut(f64, f64, &[f64; N], &[f64; N], &[f64; N], &mut Stages<N>, &mut u64) -> Hook,
{
    let mut run = Run::start(model, P::ORDER, P::CONTROL_ORDER, t0, y0, stops, c)?;
    let mut k: Stages<N> = [[0.0; N]; MAX_STAGES];
    while let Some(p) = run.propose(P::EVALS_PER_STEP)? {
        match P::attempt(model, run.t, &run.y, &run.f, p.h, c.rtol, c.atol, &mut k) {
            Attempt::Done {
                y: y_new,
                f: f_new,
                err,
            } if err <= 1.0 => {
                match on_accept(
                    run.t,
                    p.h,
                    &run.y,
                    &y_new,
                    &f_new,
                    &mut k,
                    &mut run.stats.rhs_evals,
                ) {
                    Hook::Reject => run.halve(p),
                    Hook::Continue => run.accept(p, err, y_new, f_new),
                    Hook::Stop => {
                        run.end_after(p, y_new);
                        break;
                    }
                }
            }
            Attempt::Done { err, .. } => run.reject(p, err),
            Attempt::OutOfDomain => run.halve(p),
        }
    }
    Ok(run.finish())
}

/// Integrates with pair `P` onto every stop time.
pub fn solve<P: EmbeddedPair, const N: usize, M: VectorField<N>>(
    model: &M,
    t0: f64,
    y0: [f64; N],
    stops: &[f64],
    c: &Control,
) -> Result<Solution<N>, IntegrateError> {
    let (y, _, _, stats) = drive::<P, N, M, _>(model, t0, y0, stops, c, |_, _, _, _, _, _, _| {
        Hook::Continue
    })?;
    Ok(Solution {
        t: stops.to_vec(),
        y,
        stats,
    })
}

/// Integrates with pair `P` onto every stop time (exact landings) and returns the continuous
/// solution over `[t0, last stop]` with the `events` found (a terminal one ends the run).
/// Costs [`EmbeddedPair::DENSE_EVALS`] extra RHS evaluations per step, plus those of event
/// location.
pub fn solve_dense<P: EmbeddedPair, const N: usize, M: VectorField<N>>(
    model: &M,
    t0: f64,
    y0: [f64; N],
    stops: &[f64],
    events: &[Event],
    c: &Control,
) -> Result<DenseSolution<N>, IntegrateError> {
    check_start(model, t0, &y0, stops)?;
    let f0 = model.rhs(t0, &y0);
    let mut builder = DenseBuilder::new(model, t0, y0, &f0, P::DENSE_ORDER, events, 1024)?;
    let (stop_y, t_end, y_end, mut stats) = drive::<P, N, M, _>(
        model,
        t0,
        y0,
        stops,
        c,
        |t, h, y, y1, f1, k, evals| match P::dense(model, t, h, y, y1, f1, k) {
            None => {
                *evals += P::DENSE_EVALS;
                Hook::Reject
            }
            Some(seg) => {
                *evals += P::DENSE_EVALS;
                match builder.push(model, seg, y1, f1, evals) {
                    ControlFlow::Continue(()) => Hook::Continue,
                    ControlFlow::Break(()) => Hook::Stop,
                }
            }
        },
    )?;
    stats.rhs_evals += 1;
    let start = Instant::now();
    let n_reached = stop_y.len();
    let mut sol = builder.finish(t_end, y_end, stops[..n_reached].to_vec(), stop_y, stats);
    sol.stats.wall_seconds += start.elapsed().as_secs_f64();
    Ok(sol)
}

/// Takes `steps` equal steps of pair `P` from `(t0, y0)` to `t_end` with no error control
/// (for convergence-order tests of a pair's propagated solution). `None` if a stage leaves
/// the domain.
pub fn fixed_steps<P: EmbeddedPair, const N: usize, M: VectorField<N>>(
    model: &M,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    steps: u32,
) -> Option<[f64; N]> {
    let h = (t_end - t0) / steps as f64;
    let mut y = y0;
    let mut f = model.rhs(t0, &y);
    let mut stages: Stages<N> = [[0.0; N]; MAX_STAGES];
    for k in 0..steps {
        match P::attempt(model, t0 + k as f64 * h, &y, &f, h, 1.0, 1.0, &mut stages) {
            Attempt::Done {
                y: y_new, f: f_new, ..
            } => {
                y = y_new;
                f = f_new;
            }
            Attempt::OutOfDomain => return None,
        }
    }
    Some(y)
}
