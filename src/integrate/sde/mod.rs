//! Integrators for the scalar SDE with additive noise of the fixed-shape models (paper
//! Sec. VII; MODEL.md "Thermal noise"):
//!
//! ```text
//! d theta = v(theta, t) dt + sigma dW,   sigma = sqrt(2 D),   D = gamma_0 / chi
//! ```
//! with `v` the deterministic fixed-shape drift `gamma(t)/2 (-1 + B cos 2 theta)`. The noise
//! is additive and scalar, so Ito and Stratonovich readings coincide.
//!
//! The SDE integrators have their own trait, [`SdeIntegrator`]: a method only takes one
//! step from `(t, x)` with a given Brownian increment `dW`; the driver [`integrate_path`]
//! lays the fixed grid (landing exactly on every stop time, as [`crate::integrate::rk4`]
//! does) and draws the increments from any source, so the same Brownian path can be handed
//! to several methods or step sizes (strong-order tests).
//!
//! | name | file | strong order | weak order |
//! |---|---|---|---|
//! | `euler_maruyama` | [`euler_maruyama`] | 1 (additive noise) | 1 |
//! | `heun` | [`heun`] | 1 (additive noise) | 2 |

pub mod euler_maruyama;
pub mod heun;
pub mod rng;

use crate::error::IntegrateError;
use crate::model::VectorField;
use serde::{Deserialize, Serialize};

/// A scalar SDE `dx = v(t, x) dt + sigma dW` with constant (additive) `sigma`.
pub trait ScalarSde: Sync {
    /// The drift `v(t, x)`.
    fn drift(&self, t: f64, x: f64) -> f64;
    /// The constant noise amplitude `sigma = sqrt(2 D)`.
    fn sigma(&self) -> f64;
}

/// A one-variable deterministic model (e.g. [`crate::model::FixedShape`]) with additive
/// white noise of diffusion constant `diffusion` (`sigma = sqrt(2 D)`).
#[derive(Debug, Clone, Copy)]
pub struct AdditiveNoise<M> {
    /// The deterministic model whose right-hand side is the drift.
    pub model: M,
    /// The diffusion constant `D >= 0`.
    pub diffusion: f64,
}

impl<M: VectorField<1>> ScalarSde for AdditiveNoise<M> {
    #[inline(always)]
    fn drift(&self, t: f64, x: f64) -> f64 {
        self.model.rhs(t, &[x])[0]
    }
    #[inline(always)]
    fn sigma(&self) -> f64 {
        (2.0 * self.diffusion).sqrt()
    }
}

/// One-step SDE method for additive scalar noise.
pub trait SdeIntegrator: Sync {
    /// Registry name.
    fn name(&self) -> &'static str;
    /// Strong order of convergence for additive noise.
    fn strong_order(&self) -> f64;
    /// Weak order of convergence for smooth observables.
    fn weak_order(&self) -> f64;
    /// One step of length `h` from `(t, x)` with Brownian increment `dw ~ N(0, h)`.
    fn step<P: ScalarSde>(&self, problem: &P, t: f64, h: f64, x: f64, dw: f64) -> f64;
}

/// A configured SDE method, selected by name (see [`SDE_METHODS`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SdeMethod {
    /// Euler–Maruyama.
    EulerMaruyama,
    /// Stochastic Heun = Honeycutt's stochastic RK2 for additive noise (the paper's method).
    Heun,
}

impl SdeMethod {
    /// Registry name.
    pub fn name(self) -> &'static str {
        match self {
            Self::EulerMaruyama => euler_maruyama::EulerMaruyama.name(),
            Self::Heun => heun::Heun.name(),
        }
    }
    /// The method with this registry name.
    pub fn from_name(name: &str) -> Option<Self> {
        SDE_METHODS
            .iter()
            .position(|m| m.name == name)
            .map(|i| [Self::EulerMaruyama, Self::Heun][i])
    }
    /// Integrates one path with this method (static dispatch; see [`integrate_path`]).
    #[allow(clippy::too_many_arguments)] // the free function's arguments plus `self`
    pub fn integrate_path<P: ScalarSde, W: FnMut(f64) -> f64>(
        self,
        problem: &P,
        t0: f64,
        x0: f64,
        stops: &[f64],
        dt: f64,
        out: &mut [f64],
        dw: W,
    ) -> Result<u64, IntegrateError> {
        match self {
            Self::EulerMaruyama => integrate_path(
                &euler_maruyama::EulerMaruyama,
                problem,
                t0,
                x0,
                stops,
                dt,
                out,
                dw,
            ),
            Self::Heun => integrate_path(&heun::Heun, problem, t0, x0, stops, dt, out, dw),
        }
    }
}

/// One registry entry of an SDE method.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SdeMethodInfo {
    /// Name used in scenes (`noise.method`).
    pub name: &'static str,
    /// Strong order (additive noise).
    pub strong_order: f64,
    /// Weak order.
    pub weak_order: f64,
    /// One line on what it is.
    pub description: &'static str,
}

/// The registry of SDE methods, in the order of [`SdeMethod`]'s variants.
pub const SDE_METHODS: &[SdeMethodInfo] = &[euler_maruyama::INFO, heun::INFO];

/// Number of equal steps `<= dt` covering `gap`; a gap that is a whole multiple of `dt` up
/// to rounding gets exactly that many (same rule as [`crate::integrate::rk4`]).
#[inline]
pub fn steps_for(gap: f64, dt: f64) -> u64 {
    let ratio = gap / dt;
    let nearest = ratio.round();
    let n = if (ratio - nearest).abs() <= 1e-9 * nearest.max(1.0) {
        nearest
    } else {
        ratio.ceil()
    };
    (n as u64).max(1)
}

/// Integrates one path from `(t0, x0)` and writes the state at each stop time into `out`
/// (`out.len() == stops.len()`); returns the number of steps.
///
/// Between consecutive stops `a < b` the driver takes `n = steps_for(b - a, dt)` equal steps
/// `h = (b - a)/n` at times `a + k h` (computed from `k`), so every stop, in particular
/// `t = n/f` and `(n + 1/2)/f`, is a grid point. `dw(h)` must return an increment
/// `~ N(0, h)`; it is called once per step, in order. A stop equal to `t0` gives `x0`.
#[allow(clippy::too_many_arguments)]
pub fn integrate_path<I: SdeIntegrator, P: ScalarSde, W: FnMut(f64) -> f64>(
    method: &I,
    problem: &P,
    t0: f64,
    x0: f64,
    stops: &[f64],
    dt: f64,
    out: &mut [f64],
    mut dw: W,
) -> Result<u64, IntegrateError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(IntegrateError::InvalidSetting {
            field: "dt",
            value: dt.to_string(),
            allowed: "0 < dt, finite",
        });
    }
    if out.len() != stops.len() {
        return Err(IntegrateError::InvalidSetting {
            field: "out",
            value: out.len().to_string(),
            allowed: "one slot per stop time",
        });
    }
    crate::integrate::check_stops(t0, stops)?;
    let (mut a, mut x, mut steps) = (t0, x0, 0u64);
    for (slot, &b) in out.iter_mut().zip(stops) {
        if b > a {
            let n = steps_for(b - a, dt);
            let h = (b - a) / n as f64;
            for k in 0..n {
                let t = if k == 0 { a } else { a + k as f64 * h };
                x = method.step(problem, t, h, x, dw(h));
            }
            steps += n;
            if !x.is_finite() {
                return Err(IntegrateError::DomainExit {
                    t: a,
                    state: vec![x],
                    reason: crate::model::DomainViolation::NonFinite,
                });
            }
            a = b;
        }
        *slot = x;
    }
    Ok(steps)
}

#[cfg(test)]
mod tests;
