//! Dense output: a continuous solution over the whole span, built step by step by an
//! integrator ([`super::Integrator::integrate_dense`]), evaluated at any `t` in the span for
//! the cost of one polynomial evaluation (no RHS evaluation, no step).
//!
//! Every step `[t_n, t_n + h]` stores one [`Segment`] in Hairer's nested form (HNW I,
//! Sec. II.6, the `CONTD8` representation of DOP853), with `s = (t - t_n)/h` and `s1 = 1 - s`:
//!
//! ```text
//! u(s) = r1 + s (r2 + s1 (r3 + s (r4 + s1 (r5 + s (r6 + s1 (r7 + s r8))))))
//! ```
//! * DOP853 ([`super::dop853`]): all eight rows, the 7th-order continuous extension of
//!   Dormand & Prince (three extra stages per step), local error O(h^8).
//! * RK4 ([`super::rk4`]) and any pair without its own extension: `r5 = ... = r8 = 0` and
//!   `r1 = y_n`, `r2 = y_{n+1} - y_n`, `r3 = h f_n - r2`, `r4 = r2 - h f_{n+1} - r3`: the cubic
//!   Hermite interpolant of the step's end values and slopes (local error O(h^4)).
//!
//! At `s = 0` the form gives `r1 = y_n` exactly, so the dense solution reproduces the stepped
//! solution at every step node bit for bit (the evaluator picks the segment that *starts* at a
//! node; the final state is stored separately).
//!
//! Evaluation outside `[t0, t_end]`, including any `t < t0` (backward), is an
//! [`IntegrateError::OutsideSpan`] error, never an extrapolation.

use super::events::{Event, EventRecord, EventScanner};
use super::Stats;
use crate::error::IntegrateError;
use crate::model::VectorField;
use std::ops::ControlFlow;

/// The dense output of one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment<const N: usize> {
    /// Start of the step.
    pub t: f64,
    /// Step size.
    pub h: f64,
    /// The rows `r1 ... r8` of the nested form (module docs).
    pub r: [[f64; N]; 8],
}

impl<const N: usize> Segment<N> {
    /// The cubic Hermite segment of a step from `(t, y0, f0)` to `(t + h, y1, f1)`.
    pub fn hermite(
        t: f64,
        h: f64,
        y0: &[f64; N],
        y1: &[f64; N],
        f0: &[f64; N],
        f1: &[f64; N],
    ) -> Self {
        let mut r = [[0.0; N]; 8];
        for i in 0..N {
            let ydiff = y1[i] - y0[i];
            let bspl = h * f0[i] - ydiff;
            r[0][i] = y0[i];
            r[1][i] = ydiff;
            r[2][i] = bspl;
            r[3][i] = ydiff - h * f1[i] - bspl;
        }
        Self { t, h, r }
    }

    /// The state at `t` (meant for `t` in `[self.t, self.t + self.h]`).
    #[inline]
    pub fn eval(&self, t: f64) -> [f64; N] {
        let s = (t - self.t) / self.h;
        let s1 = 1.0 - s;
        let r = &self.r;
        let mut out = [0.0; N];
        for (i, o) in out.iter_mut().enumerate() {
            let inner = r[4][i] + s * (r[5][i] + s1 * (r[6][i] + s * r[7][i]));
            *o = r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * inner)));
        }
        out
    }
}

/// A continuous solution on `[t0, t_end]`, with the states at the requested stop times (exact
/// landings) and the events found on the way.
#[derive(Debug, Clone)]
pub struct DenseSolution<const N: usize> {
    segments: Vec<Segment<N>>,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    y_end: [f64; N],
    order: u32,
    /// The stop times reached (all requested ones unless a terminal event ended the run).
    pub stop_t: Vec<f64>,
    /// The state at each reached stop time (landed on exactly, as by `integrate`).
    pub stop_y: Vec<[f64; N]>,
    /// The events found, in time order.
    pub events: Vec<EventRecord<N>>,
    /// Index (into the event list given) of the terminal event that ended the run, if any.
    pub terminated_by: Option<usize>,
    /// Work statistics (including the extra stages of the continuous extension and the RHS
    /// evaluations of event location).
    pub stats: Stats,
}

impl<const N: usize> DenseSolution<N> {
    /// `(t0, t_end)`; `t_end` is the terminal event's time when one ended the run.
    pub fn span(&self) -> (f64, f64) {
        (self.t0, self.t_end)
    }

    /// Order of the interpolant's local error minus one (7 for DOP853, 3 for Hermite).
    pub fn order(&self) -> u32 {
        self.order
    }

    /// Number of steps (segments).
    pub fn steps(&self) -> usize {
        self.segments.len()
    }

    /// The step nodes `t_0 < t_1 < ... < t_end` with the stepped states there.
    pub fn nodes(&self) -> Vec<(f64, [f64; N])> {
        let mut v: Vec<(f64, [f64; N])> = self.segments.iter().map(|s| (s.t, s.r[0])).collect();
        v.push((self.t_end, self.y_end));
        v
    }

    /// The segments.
    pub fn segments(&self) -> &[Segment<N>] {
        &self.segments
    }

    fn outside(&self, t: f64) -> IntegrateError {
        IntegrateError::OutsideSpan {
            t,
            t0: self.t0,
            t_end: self.t_end,
        }
    }

    /// Index of the segment that contains `t` (the one that starts at `t` on a node).
    fn locate(&self, t: f64) -> usize {
        // First segment whose start is > t, minus one.
        let k = self.segments.partition_point(|s| s.t <= t);
        k.saturating_sub(1)
    }

    /// The state at `t`. Errors for `t` outside `[t0, t_end]` (or NaN).
    pub fn eval(&self, t: f64) -> Result<[f64; N], IntegrateError> {
        if !(t >= self.t0 && t <= self.t_end) {
            return Err(self.outside(t));
        }
        if t == self.t_end {
            return Ok(self.y_end);
        }
        if self.segments.is_empty() {
            return Ok(self.y0);
        }
        Ok(self.segments[self.locate(t)].eval(t))
    }

    /// The states at many times (any order; a sorted list is walked in one pass).
    pub fn eval_many(&self, ts: &[f64]) -> Result<Vec<[f64; N]>, IntegrateError> {
        let mut out = Vec::with_capacity(ts.len());
        let mut k = 0usize;
        let mut last = f64::NEG_INFINITY;
        for &t in ts {
            if !(t >= self.t0 && t <= self.t_end) {
                return Err(self.outside(t));
            }
            if t == self.t_end || self.segments.is_empty() {
                out.push(if t == self.t_end { self.y_end } else { self.y0 });
                continue;
            }
            if t < last {
                k = self.locate(t);
            } else {
                while k + 1 < self.segments.len() && self.segments[k + 1].t <= t {
                    k += 1;
                }
            }
            last = t;
            out.push(self.segments[k].eval(t));
        }
        Ok(out)
    }
}

/// Collects segments during a solve, scans them for events and stops the run at a terminal
/// event. Used by every integrator that offers dense output.
pub(crate) struct DenseBuilder<'e, const N: usize> {
    segments: Vec<Segment<N>>,
    t0: f64,
    y0: [f64; N],
    order: u32,
    scanner: EventScanner<'e, N>,
    events: Vec<EventRecord<N>>,
    terminal: Option<(usize, f64, [f64; N])>,
}

impl<'e, const N: usize> DenseBuilder<'e, N> {
    /// A builder for a run from `(t0, y0)` with `f0 = v(t0, y0)`; `capacity` is the expected
    /// number of steps (reserved up front so that the step loop rarely allocates).
    pub fn new<M: VectorField<N>>(
        model: &M,
        t0: f64,
        y0: [f64; N],
        f0: &[f64; N],
        order: u32,
        events: &'e [Event],
        capacity: usize,
    ) -> Result<Self, IntegrateError> {
        Ok(Self {
            segments: Vec::with_capacity(capacity),
            t0,
            y0,
            order,
            scanner: EventScanner::new(model, events, t0, &y0, f0)?,
            events: Vec::new(),
            terminal: None,
        })
    }

    /// Adds an accepted step ending in `(y1, f1)`; `Break` when a terminal event fired.
    pub fn push<M: VectorField<N>>(
        &mut self,
        model: &M,
        seg: Segment<N>,
        y1: &[f64; N],
        f1: &[f64; N],
        evals: &mut u64,
    ) -> ControlFlow<()> {
        self.segments.push(seg);
        if let Some(hit) = self
            .scanner
            .scan(model, &seg, y1, f1, &mut self.events, evals)
        {
            self.terminal = Some(hit);
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }

    /// The solution, ending at `(t_end, y_end)` unless a terminal event cut it short.
    pub fn finish(
        self,
        t_end: f64,
        y_end: [f64; N],
        stop_t: Vec<f64>,
        stop_y: Vec<[f64; N]>,
        stats: Stats,
    ) -> DenseSolution<N> {
        let (terminated_by, t_end, y_end) = match self.terminal {
            Some((i, t, y)) => (Some(i), t, y),
            None => (None, t_end, y_end),
        };
        let mut segments = self.segments;
        // A terminal event ends the span inside the last segment.
        while segments
            .last()
            .is_some_and(|s| s.t >= t_end && s.t > self.t0)
        {
            segments.pop();
        }
        DenseSolution {
            segments,
            t0: self.t0,
            y0: self.y0,
            t_end,
            y_end,
            order: self.order,
            stop_t,
            stop_y,
            events: self.events,
            terminated_by,
            stats,
        }
    }
}
