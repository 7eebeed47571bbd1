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
//!   `n` (Newton), the windows' edges are folds of that fixed point (continuation in f).

use super::fixed_points::{newton, NewtonOptions};
use super::fold::{continue_to_fold, Fold, FoldOptions};
use super::strobe::StroboscopicMap;
use crate::error::IntegrateError;
use crate::integrate::Method;
use crate::model::VectorField;
use serde::Serialize;
use std::f64::consts::PI;

/// Rotation number from `y0` after `transient` periods over `periods` periods.
pub fn rotation_number<const N: usize, M: VectorField<N>>(
    map: &StroboscopicMap<'_, N, M>,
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
pub fn return_map<const N: usize, M: VectorField<N>>(
    map: &StroboscopicMap<'_, N, M>,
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
    pub low: Fold,
    /// The upper edge.
    pub high: Fold,
}

/// The locking window `rho = winding/periods` containing `f_inside`: relax `y0` under the
/// `periods`-th iterate `P^m` of the stroboscopic map for `relax` iterations, refine the
/// locked cycle as a fixed point of `P^m` with winding `n` (Newton), and follow it in `f`
/// both ways to its saddle-node folds ([`continue_to_fold`], first step `1e-4 f`, bracket
/// half-width `precision`, within 5% of `f_inside`). Errors say which step failed (e.g. no
/// locked cycle at `f_inside`: the frequency lies outside the window).
#[allow(clippy::too_many_arguments)]
pub fn locking_window<const N: usize, M: VectorField<N>>(
    model_at: &(dyn Fn(f64) -> M + Sync),
    method: &Method,
    f_inside: f64,
    y0: [f64; N],
    (winding, periods): (i64, usize),
    relax: usize,
    alpha_bounds: (f64, f64),
    precision: f64,
) -> Result<LockingWindow, String> {
    let m = model_at(f_inside);
    let map = StroboscopicMap::new(&m, method, periods.max(1) as f64 / f_inside);
    let y = *map
        .iterate(y0, relax)
        .map_err(|e| format!("relaxing at f = {f_inside}: {e}"))?
        .last()
        .ok_or("no iterate")?;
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
    .map_err(|e| format!("no locked cycle rho = {winding}/{periods} at f = {f_inside}: {e:?}"))?;
    let start: [f64; N] = std::array::from_fn(|i| fp.state[i]);
    let opts = |step: f64| FoldOptions {
        first_step: step,
        precision,
        f_bounds: (0.95 * f_inside, 1.05 * f_inside),
        periods,
        ..FoldOptions::default()
    };
    let (low, high) = rayon::join(
        || {
            continue_to_fold(
                model_at,
                method,
                f_inside,
                start,
                winding,
                alpha_bounds,
                &opts(-1e-4),
            )
        },
        || {
            continue_to_fold(
                model_at,
                method,
                f_inside,
                start,
                winding,
                alpha_bounds,
                &opts(1e-4),
            )
        },
    );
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
