//! Finite mean shear (Sec. VI, Figs. 10-11): rotation number, phase delays behind the shear,
//! locking windows and the stroboscopic return map.
//!
//! * **Rotation number** `rho = (theta(t_0 + M T) - theta(t_0)) / (pi M)`: pi-rotations of
//!   theta per shear period after `transient` periods. Negative for clockwise tumbling
//!   (theta decreasing), which is the direction of TB in positive shear. With `|theta|`
//!   bounded on a non-rotating attractor `rho -> 0`; the error of a finite run is at most
//!   `1 / M` (theta differs from its mean drift by less than one rotation), exact for a
//!   locked state.
//! * **Phase delay** of a periodic signal `x(t)` behind the shear `sin(2 pi f t)`: from the
//!   fundamental Fourier coefficient `c = (2/T) int_0^T x e^{-2 pi i f t} dt`,
//!   `x ~ |c| sin(2 pi f t + arg(c) + pi/2)`, so the delay is `-(arg c + pi/2)` reduced to
//!   `[0, 2 pi)` (reported as a fraction of the period).
//! * **Locking**: `rho = n/m` is locked when the map `P^m` has a fixed point with winding
//!   `n` (Newton); the windows' edges are the folds of that fixed point, located by the
//!   pseudo-arclength continuation of [`super::bifurcation::follow_cycle`] in f (an edge is
//!   the first fold on each side; any other event first is reported instead).

use super::bifurcation::follow_cycle;
use super::continuation::{BifurcationKind, BranchEnd, ContinuationOptions, Event};
use super::error::AnalysisError;
use super::fixed_points::{newton, NewtonOptions};
use super::strobe::StroboscopicMap;
use crate::error::IntegrateError;
use crate::integrate::Integrator;
use crate::model::VectorField;
use serde::Serialize;
use std::f64::consts::PI;

/// Rotation number from `y0` after `transient` periods over `periods` periods.
pub fn rotation_number<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    y0: [f64; N],
    transient: usize,
    periods: usize,
) -> Result<f64, IntegrateError> {
    let ti = map.theta_idx;
    let start = if transient > 0 {
        *map.iterate(y0, transient)?.last().expect("non-empty")
    } else {
        y0
    };
    let end = *map
        .iterate(start, periods.max(1))?
        .last()
        .expect("non-empty");
    Ok((end[ti] - start[ti]) / (PI * periods.max(1) as f64))
}

/// The stroboscopic return map: `(theta_n/pi, theta_{n+1}/pi)` for `n = transient ..
/// transient + count`, theta unwrapped from the first sample reduced into `[-pi/2, pi/2)`.
pub fn return_map<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    y0: [f64; N],
    transient: usize,
    count: usize,
) -> Result<Vec<(f64, f64)>, IntegrateError> {
    let ti = map.theta_idx;
    let start = if transient > 0 {
        *map.iterate(y0, transient)?.last().expect("non-empty")
    } else {
        y0
    };
    let ys = map.iterate(start, count)?;
    Ok(ys
        .windows(2)
        .map(|w| (w[0][ti] / PI, w[1][ti] / PI))
        .collect())
}

/// Phase delay (fraction of a period in `[0, 1)`) of `x` sampled at `samples_per_period`
/// evenly spaced times over one period `[0, T)` (no closing sample), behind `sin(2 pi f t)`,
/// and the fundamental amplitude `|c|`.
pub fn phase_delay(x: &[f64]) -> (f64, f64) {
    let n = x.len().max(1) as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let ph = 2.0 * PI * k as f64 / n;
        re += v * ph.cos();
        im -= v * ph.sin();
    }
    let (re, im) = (2.0 * re / n, 2.0 * im / n);
    let arg = im.atan2(re);
    let delay = (-(arg + 0.5 * PI)).rem_euclid(2.0 * PI) / (2.0 * PI);
    (if delay >= 1.0 { 0.0 } else { delay }, re.hypot(im))
}

/// A small rational `n/m` (`m <= max_den`) within `tol` of `x`, if any.
pub fn nearby_rational(x: f64, max_den: i64, tol: f64) -> Option<(i64, i64)> {
    (1..=max_den).find_map(|m| {
        let n = (x * m as f64).round();
        ((x - n / m as f64).abs() < tol).then_some((n as i64, m))
    })
}

/// One edge of a locking window.
#[derive(Debug, Clone, Serialize)]
pub struct Edge {
    /// The edge frequency (a fold of the locked cycle), `None` when not found.
    pub frequency: Option<f64>,
    /// Half the width of the final bracket in f.
    pub precision: f64,
    /// What ended the search on this side.
    pub status: EdgeStatus,
}

/// How the search for one edge ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
#[non_exhaustive]
pub enum EdgeStatus {
    /// A fold of the locked cycle: the edge.
    Fold,
    /// The locked cycle lost stability through another bifurcation first (no fold edge).
    OtherBifurcation {
        /// Its type.
        kind: BifurcationKind,
        /// Its frequency.
        frequency: f64,
    },
    /// The branch was lost (the continuation could not go on) at this frequency.
    Lost {
        /// Last frequency reached.
        frequency: f64,
    },
    /// The locked cycle is neutral (a multiplier within `neutral_tol` of the unit circle)
    /// from this frequency on: no edge can be located within the map's error.
    Neutral {
        /// First frequency of the neutral stretch.
        frequency: f64,
    },
    /// The branch went on to the end of the search interval without an event.
    NoEvent {
        /// How it ended.
        end: BranchEnd,
    },
}

impl std::fmt::Display for EdgeStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EdgeStatus::Fold => write!(f, "fold"),
            EdgeStatus::OtherBifurcation { kind, frequency } => {
                write!(f, "{kind:?} at f = {frequency:.6} before any fold")
            }
            EdgeStatus::Lost { frequency } => write!(f, "branch lost at f = {frequency:.6}"),
            EdgeStatus::Neutral { frequency } => {
                write!(
                    f,
                    "neutral (a multiplier on the unit circle) from f = {frequency:.6}"
                )
            }
            EdgeStatus::NoEvent { end } => write!(f, "no event before {end:?}"),
        }
    }
}

/// A locking window `rho = winding/periods` in the shear frequency, with both edges.
#[derive(Debug, Clone, Serialize)]
pub struct LockingWindow {
    /// `(n, m)`: theta turns by `n pi` every `m` shear periods.
    pub rotation: (i64, usize),
    /// The locked state found at the starting frequency (stroboscopic, `t = 0 mod m/f`).
    pub state: Vec<f64>,
    /// Its Floquet multipliers' moduli (both < 1: the locked cycle is the attractor).
    pub multipliers: Vec<f64>,
    /// The lower edge (a fold of the locked cycle).
    pub low: Edge,
    /// The upper edge.
    pub high: Edge,
}

/// The locking window `rho = winding/periods` containing `f_inside`: relax `y0` under the
/// `periods`-th iterate `P^m` of the stroboscopic map for `relax` iterations, refine the
/// locked cycle as a fixed point of `P^m` with winding `n` (Newton), and follow it in `f`
/// both ways within 5% of `f_inside` ([`follow_cycle`], first step `1e-4` in `ln f`, largest
/// `2e-3`, events located to `precision` in f) to the first event on each side, which is the
/// edge when it is a fold. Fails when there is no locked cycle at `f_inside` (the frequency
/// lies outside the window).
#[allow(clippy::too_many_arguments)]
pub fn locking_window<M: VectorField<2>, I: Integrator + Sync>(
    model_at: &(dyn Fn(f64) -> M + Sync),
    method: &I,
    f_inside: f64,
    y0: [f64; 2],
    (winding, periods): (i64, usize),
    relax: usize,
    alpha_bounds: (f64, f64),
    precision: f64,
) -> Result<LockingWindow, AnalysisError> {
    let m = model_at(f_inside);
    let map = StroboscopicMap::new(&m, method)?.iterated(periods);
    let y = *map.iterate(y0, relax)?.last().expect("non-empty");
    let fp = newton(
        &map,
        y,
        Some(winding),
        alpha_bounds,
        &NewtonOptions {
            max_iterations: 15,
            ..NewtonOptions::default()
        },
    )
    .map_err(|reason| AnalysisError::NoFixedPoint {
        frequency: f_inside,
        reason: Box::new(reason),
    })?;
    let opts = ContinuationOptions {
        initial_step: 1e-4,
        max_step: 2e-3,
        alpha_bounds,
        locate_tol: precision / f_inside,
        ..ContinuationOptions::default()
    };
    let family = |f: f64| model_at(f);
    let edge = |f_end: f64| {
        let b = follow_cycle(&family, method, &fp, periods, (f_inside, f_end), &opts);
        let first = b.branch.events.first();
        let (frequency, precision, status) = match first {
            Some(Event::Bifurcation(e)) if e.kind == BifurcationKind::Fold => {
                (Some(e.parameter), e.precision, EdgeStatus::Fold)
            }
            Some(Event::Bifurcation(e)) => (
                None,
                e.precision,
                EdgeStatus::OtherBifurcation {
                    kind: e.kind,
                    frequency: e.parameter,
                },
            ),
            Some(Event::Neutral { from, .. }) => {
                (None, f64::NAN, EdgeStatus::Neutral { frequency: *from })
            }
            Some(ev) => (
                None,
                f64::NAN,
                EdgeStatus::Lost {
                    frequency: ev.parameter(),
                },
            ),
            None => (None, f64::NAN, EdgeStatus::NoEvent { end: b.branch.end }),
        };
        Edge {
            frequency,
            precision,
            status,
        }
    };
    let (low, high) = crate::parallel::join(|| edge(0.95 * f_inside), || edge(1.05 * f_inside));
    Ok(LockingWindow {
        rotation: (winding, periods),
        state: fp.state.clone(),
        multipliers: fp.moduli(),
        low,
        high,
    })
}

#[derive(Debug, Clone, Serialize)]
/// One point of a rotation-number sweep.
pub struct RotationPoint {
    /// Frequency.
    pub f: f64,
    /// Rotation number (NaN when failed).
    pub rho: f64,
    /// A rational `n/m` it is locked to (when it lies within `1/M` of one with `m <= 4`).
    pub locked: Option<(i64, i64)>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_delay_of_shifted_sines() {
        let n = 400;
        for &d in &[0.0, 0.1, 0.25, 0.6] {
            let x: Vec<f64> = (0..n)
                .map(|k| 3.0 + 2.0 * (2.0 * PI * (k as f64 / n as f64 - d)).sin())
                .collect();
            let (delay, amp) = phase_delay(&x);
            assert!(
                (delay - d).abs() < 1e-12 || (delay - d).abs() > 1.0 - 1e-12,
                "{delay} vs {d}"
            );
            assert!((amp - 2.0).abs() < 1e-12);
        }
    }

    #[test]
    fn rationals() {
        assert_eq!(nearby_rational(-0.5002, 4, 1e-3), Some((-1, 2)));
        assert_eq!(nearby_rational(0.3, 4, 1e-3), None);
    }
}
