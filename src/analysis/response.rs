//! Frequency response of the limit cycles (Figs. 6, 8, 11): extrema of alpha and theta on a
//! converged cycle and the times (fractions of a shear period) where they occur, swept over
//! the frequency, either from one initial state at every frequency (parallel) or continuing
//! from the previous frequency's attractor, upwards and downwards (hysteresis, Fig. 8).
//!
//! **Extrema are events.** With an integrator that has dense output (RK4, DOP853), the cycle
//! is integrated once with the events `d alpha/dt = 0` and `d theta/dt = 0`
//! ([`crate::integrate::events`]): every extremum is located on the continuous extension by
//! bracketed root finding, so its time and value carry the integrator's error only (the
//! interpolant's local error divided by `|d^2 x/dt^2|` for the time). The extreme value over the
//! window is the largest (smallest) of the events inside it and the window's two end points.
//! The `samples_per_period` samples (for the class, the peak-to-peak range and the phase
//! delays) are evaluated on the same dense solution, not stepped to.
//!
//! Without dense output (the diffsol methods) the cycle is stepped onto the samples and each
//! extremum is the extreme sample refined by a parabola through its neighbours (time error
//! `O(h^3)` for a smooth extremum, `h = 1/samples_per_period`).
//!
//! **Phase delays** are the phase of the first Fourier coefficient of the samples over one
//! period ([`super::mean_shear::phase_delay`]): the trapezoidal rule on a periodic smooth
//! function converges faster than any power of `h`, so no event is needed there.

use super::attractors::{classify_cycle, converge, ConvergenceOptions, CycleClass, Outcome};
use super::mean_shear::phase_delay;
use super::strobe::{reduce_theta_over_pi, StroboscopicMap};
use crate::error::IntegrateError;
use crate::integrate::events::{Event, EventKind};
use crate::integrate::Integrator;
use crate::model::VectorField;
use crate::parallel::*;
use serde::Serialize;
use std::f64::consts::PI;

/// Which part of the period the extrema are taken over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Window {
    /// The whole cycle.
    Full,
    /// `0 <= t <= T/2` (the zero-mean TT-based cycle repeats with theta -> -theta after T/2).
    FirstHalf,
}

/// How the measurement of one frequency ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum MeasureStatus {
    /// The cycle converged and was measured.
    Ok,
    /// The stroboscopic iteration did not converge within the budget.
    Unconverged,
    /// The integration failed (the reason).
    Failed(String),
}

impl std::fmt::Display for MeasureStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeasureStatus::Ok => f.write_str("ok"),
            MeasureStatus::Unconverged => f.write_str("unconverged"),
            MeasureStatus::Failed(reason) => f.write_str(reason),
        }
    }
}

/// How the extrema of a cycle were located.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ExtremaBy {
    /// Events on the dense output.
    Events,
    /// The extreme sample refined by a parabola (the integrator has no dense output).
    Samples,
}

/// Measures of one converged limit cycle.
#[derive(Debug, Clone, Serialize)]
pub struct CycleMeasures {
    /// Shear frequency.
    pub f: f64,
    /// Whether the cycle was measured.
    pub status: MeasureStatus,
    /// How the extrema were located (`None` when nothing was measured).
    pub extrema_by: Option<ExtremaBy>,
    /// Cycle period in shear periods.
    pub period: usize,
    /// Pi-rotations per cycle.
    pub winding: i64,
    /// Class of the cycle.
    pub class: Option<CycleClass>,
    /// Max of alpha over the window.
    pub alpha_max: f64,
    /// Min of alpha.
    pub alpha_min: f64,
    /// Time of the max of alpha, fraction of a shear period (`t f`).
    pub t_alpha_max: f64,
    /// Time of the min of alpha.
    pub t_alpha_min: f64,
    /// Max of theta/pi (theta shifted so the stroboscopic point lies in `[-pi/2, pi/2)`).
    pub theta_max: f64,
    /// Min of theta/pi.
    pub theta_min: f64,
    /// Time of the max of theta.
    pub t_theta_max: f64,
    /// Time of the min of theta.
    pub t_theta_min: f64,
    /// Peak-to-peak theta/pi over the whole cycle.
    pub theta_ptp: f64,
    /// Phase delay of alpha behind `sin(2 pi f t)` (fraction of a period; period-1 cycles).
    pub alpha_delay: f64,
    /// Phase delay of `-theta` behind `sin(2 pi f t)` (theta falls when the shear rises).
    pub theta_delay: f64,
    /// The stroboscopic state the cycle was measured from.
    #[serde(skip)]
    pub state: Vec<f64>,
}

impl CycleMeasures {
    fn failed(f: f64, status: MeasureStatus) -> Self {
        let nan = f64::NAN;
        Self {
            f,
            status,
            extrema_by: None,
            period: 0,
            winding: 0,
            class: None,
            alpha_max: nan,
            alpha_min: nan,
            t_alpha_max: nan,
            t_alpha_min: nan,
            theta_max: nan,
            theta_min: nan,
            t_theta_max: nan,
            t_theta_min: nan,
            theta_ptp: nan,
            alpha_delay: nan,
            theta_delay: nan,
            state: Vec::new(),
        }
    }
}

/// Index and refined (time fraction, value) of the extreme sample of `x` on `[0, n)`;
/// `sign = 1` for a max, `-1` for a min.
fn extremum(x: &[f64], n: usize, samples_per_period: usize, sign: f64) -> (f64, f64) {
    let n = n.min(x.len()).max(1);
    let (k, _) = x[..n]
        .iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |(bk, bv), (k, &v)| {
            if sign * v > bv {
                (k, sign * v)
            } else {
                (bk, bv)
            }
        });
    let h = 1.0 / samples_per_period as f64;
    if k > 0 && k + 1 < x.len() {
        let (a, b, c) = (x[k - 1], x[k], x[k + 1]);
        let den = a - 2.0 * b + c;
        if den != 0.0 {
            let s = (0.5 * (a - c) / den).clamp(-1.0, 1.0);
            return ((k as f64 + s) * h, b - 0.25 * (a - c) * s);
        }
    }
    (k as f64 * h, x[k])
}

/// `(time fraction, value)` of the max and min of alpha and of theta/pi over a window.
struct Extrema {
    alpha_max: (f64, f64),
    alpha_min: (f64, f64),
    theta_max: (f64, f64),
    theta_min: (f64, f64),
}

/// The samples of one cycle (alpha and theta/pi) and its extrema over the window.
struct Sampled {
    alpha: Vec<f64>,
    theta: Vec<f64>,
    extrema: Extrema,
}

/// The samples of one cycle (`alpha`, `theta/pi` at `k T / spp`, `k = 0 ..= periods spp`) and
/// its extrema over `[0, t_window]`, from one dense solve with extremum events (module docs).
/// `Ok(None)` when the integrator has no dense output.
fn by_events<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    start: [f64; N],
    periods: usize,
    spp: usize,
    t_window: f64,
) -> Result<Option<Sampled>, IntegrateError> {
    let has_alpha = map.model.names().contains(&"alpha");
    let mut events = vec![Event::new(EventKind::ThetaExtremum)];
    if has_alpha {
        events.push(Event::new(EventKind::AlphaExtremum));
    }
    let t_end = periods as f64 * map.period;
    if !map.method.has_dense_output() {
        return Ok(None);
    }
    let sol = map
        .method
        .integrate_dense(map.model, 0.0, start, &[t_end], &events)?;
    let dt = map.period / spp as f64;
    let ts: Vec<f64> = (0..=periods * spp)
        .map(|k| (k as f64 * dt).min(t_end))
        .collect();
    let ys = sol.eval_many(&ts)?;
    let alpha: Vec<f64> = ys.iter().map(|y| map.model.observe(y).0).collect();
    let theta: Vec<f64> = ys.iter().map(|y| map.model.observe(y).1 / PI).collect();
    // Candidates: the window's end points, then every extremum event inside it. A window of
    // whole cycles is periodic: its two ends are one point of the cycle (an extremum there,
    // e.g. theta's at gamma = 0, is no sign change inside a step), so only `t = 0` is kept and
    // times are taken modulo the window.
    let periodic = t_window >= t_end;
    let point = |t: f64, y: &[f64; N], which: usize| {
        let (a, th) = map.model.observe(y);
        let t = if periodic && t >= t_window { 0.0 } else { t };
        (t / map.period, if which == 0 { a } else { th / PI })
    };
    let mut cands: [Vec<(f64, f64)>; 2] = [Vec::new(), Vec::new()];
    let y_window = sol.eval(t_window)?;
    for (which, c) in cands.iter_mut().enumerate() {
        c.push(point(0.0, &start, which));
        if !periodic {
            c.push(point(t_window, &y_window, which));
        }
    }
    for r in sol.events.iter().filter(|r| r.t <= t_window) {
        let which = if matches!(events[r.event].kind, EventKind::AlphaExtremum) {
            0
        } else {
            1
        };
        cands[which].push(point(r.t, &r.y, which));
    }
    let best = |c: &[(f64, f64)], sign: f64| {
        c.iter()
            .copied()
            .fold((f64::NAN, f64::NEG_INFINITY), |b, p| {
                if sign * p.1 > sign * b.1 || b.0.is_nan() {
                    p
                } else {
                    b
                }
            })
    };
    let extrema = Extrema {
        alpha_max: best(&cands[0], 1.0),
        alpha_min: best(&cands[0], -1.0),
        theta_max: best(&cands[1], 1.0),
        theta_min: best(&cands[1], -1.0),
    };
    Ok(Some(Sampled {
        alpha,
        theta,
        extrema,
    }))
}

/// Converges from `y0` and measures the cycle reached (extrema by events where the
/// integrator has dense output; module docs). The shear protocol is the map's own.
pub fn measure<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    y0: [f64; N],
    conv: &ConvergenceOptions,
    samples_per_period: usize,
    window: Window,
) -> CycleMeasures {
    let f = 1.0 / map.period;
    let ti = map.theta_idx;
    let failed = |e: &IntegrateError| {
        CycleMeasures::failed(
            f,
            MeasureStatus::Failed(super::attractors::failure_reason(e)),
        )
    };
    let cycle = match converge(map, y0, conv) {
        Outcome::Converged(c) => c,
        Outcome::Unconverged { .. } => return CycleMeasures::failed(f, MeasureStatus::Unconverged),
        Outcome::Failed { reason } => {
            return CycleMeasures::failed(f, MeasureStatus::Failed(reason))
        }
    };
    let mut start = *cycle.points.last().expect("non-empty");
    start[ti] += PI * reduce_theta_over_pi(start[ti]) - start[ti];
    let spp = samples_per_period.max(8);
    let (n_win, t_window) = match window {
        Window::Full => (cycle.period * spp, cycle.period as f64 * map.period),
        Window::FirstHalf => (spp / 2 + 1, 0.5 * map.period),
    };
    let (alpha, theta, ex, extrema_by) = match by_events(map, start, cycle.period, spp, t_window) {
        Ok(Some(s)) => (s.alpha, s.theta, s.extrema, ExtremaBy::Events),
        Ok(None) => {
            let d = match map.dense(start, cycle.period, spp) {
                Ok(d) => d,
                Err(e) => return failed(&e),
            };
            let alpha = d.alpha().to_vec();
            let theta: Vec<f64> = d.theta().iter().map(|th| th / PI).collect();
            let ex = Extrema {
                alpha_max: extremum(&alpha, n_win, spp, 1.0),
                alpha_min: extremum(&alpha, n_win, spp, -1.0),
                theta_max: extremum(&theta, n_win, spp, 1.0),
                theta_min: extremum(&theta, n_win, spp, -1.0),
            };
            (alpha, theta, ex, ExtremaBy::Samples)
        }
        Err(e) => return failed(&e),
    };
    let (lo, hi) = theta
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let (alpha_delay, theta_delay) = if cycle.period == 1 {
        let minus_theta: Vec<f64> = theta[..spp].iter().map(|v| -v).collect();
        (phase_delay(&alpha[..spp]).0, phase_delay(&minus_theta).0)
    } else {
        (f64::NAN, f64::NAN)
    };
    let theta_rad: Vec<f64> = theta.iter().map(|v| v * PI).collect();
    CycleMeasures {
        f,
        status: MeasureStatus::Ok,
        extrema_by: Some(extrema_by),
        period: cycle.period,
        winding: cycle.winding,
        class: Some(classify_cycle(
            &theta_rad,
            spp,
            cycle.period,
            cycle.winding,
            &map.shear,
        )),
        alpha_max: ex.alpha_max.1,
        alpha_min: ex.alpha_min.1,
        t_alpha_max: ex.alpha_max.0,
        t_alpha_min: ex.alpha_min.0,
        theta_max: ex.theta_max.1,
        theta_min: ex.theta_min.1,
        t_theta_max: ex.theta_max.0,
        t_theta_min: ex.theta_min.0,
        theta_ptp: hi - lo,
        alpha_delay,
        theta_delay,
        state: start.to_vec(),
    }
}

/// A sweep over frequencies for the family `model_at(f)` (each model carries its own shear
/// protocol at `f`).
///
/// `continuation = false`: every frequency starts from `y0` (parallel, order kept).
/// `continuation = true`: the frequencies are visited in the given order and each starts
/// from the previous cycle's stroboscopic state (`y0` for the first, or after a failure).
#[allow(clippy::too_many_arguments)]
pub fn sweep<const N: usize, M: VectorField<N>, I: Integrator + Sync>(
    model_at: &(dyn Fn(f64) -> M + Sync),
    method: &I,
    frequencies: &[f64],
    y0: [f64; N],
    continuation: bool,
    conv: &ConvergenceOptions,
    samples_per_period: usize,
    window: Window,
    tick: &(dyn Fn() + Sync),
) -> Vec<CycleMeasures> {
    let one = |f: f64, y: [f64; N]| {
        let model = model_at(f);
        let m = match StroboscopicMap::new(&model, method) {
            Ok(map) => measure(&map, y, conv, samples_per_period, window),
            Err(e) => CycleMeasures::failed(f, MeasureStatus::Failed(e.to_string())),
        };
        tick();
        m
    };
    if continuation {
        let mut y = y0;
        let mut out = Vec::with_capacity(frequencies.len());
        for &f in frequencies {
            let m = one(f, y);
            y = if m.state.len() == N {
                std::array::from_fn(|i| m.state[i])
            } else {
                y0
            };
            out.push(m);
        }
        out
    } else {
        frequencies.par_iter().map(|&f| one(f, y0)).collect()
    }
}

/// `n` frequencies evenly spaced in `log10` from `lo` to `hi` inclusive.
pub fn log_frequencies(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|k| 10f64.powf(lo.log10() + (hi.log10() - lo.log10()) * k as f64 / (n - 1) as f64))
        .collect()
}
