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
//! step from `x` with a given noise increment `sigma dW` and the drift at its stage times;
//! the driver [`integrate_path`] lays the fixed grid (landing exactly on every stop time, as
//! [`crate::integrate::rk4`] does) and draws the increments from any source, so the same
//! Brownian path can be handed to several methods or step sizes (strong-order tests). The
//! step is generic over the value it advances ([`Lane`]): one path (`f64`), or four paths of
//! an ensemble at once ([`lanes::Lanes`], driven by [`lanes::integrate_lanes`] with one
//! random stream per path from [`rng::StreamRng`]).
//!
//! | name | file | strong order | weak order |
//! |---|---|---|---|
//! | `euler_maruyama` | [`euler_maruyama`] | 1 (additive noise) | 1 |
//! | `heun` | [`heun`] | 1 (additive noise) | 2 |

pub mod euler_maruyama;
pub mod heun;
pub mod lanes;
pub mod rng;

use crate::error::IntegrateError;
use crate::model::{FixedShape, ShearProtocol, VectorField};
use lanes::Lanes;
use serde::{Deserialize, Serialize};
use std::ops::{Add, Mul};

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

/// A drift linear in the shear rate, `v(t, theta) = gamma(t) w(theta)`: every fixed-shape
/// body in Stokes flow (the velocity field is linear in the applied shear; for Jeffery and
/// the rigid KS vesicle `w = (B cos 2 theta - 1)/2`, Eq. 3). The ensembles' lane kernel
/// ([`lanes::integrate_lanes`]) evaluates `gamma` once per step for all lanes.
pub trait ShearDrivenSde: ScalarSde {
    /// The shear protocol `gamma(t)`.
    fn shear(&self) -> ShearProtocol;
    /// `w(theta) = v(t, theta)/gamma(t)`, lane-wise.
    fn drift_per_shear(&self, theta: Lanes) -> Lanes;
}

impl ShearDrivenSde for AdditiveNoise<FixedShape> {
    #[inline(always)]
    fn shear(&self) -> ShearProtocol {
        self.model.shear
    }
    #[inline(always)]
    fn drift_per_shear(&self, theta: Lanes) -> Lanes {
        Lanes::splat(0.5)
            * (Lanes::splat(self.model.b) * lanes::cos(Lanes::splat(2.0) * theta)
                - Lanes::splat(1.0))
    }
}

/// A value an SDE step advances: one path (`f64`) or a group of lanes ([`Lanes`]), with the
/// lane-wise `+`, `*` and constants a step formula needs.
pub trait Lane: Copy + Add<Output = Self> + Mul<Output = Self> + From<f64> {}
impl<X: Copy + Add<Output = X> + Mul<Output = X> + From<f64>> Lane for X {}

/// The time at which a stage of a step evaluates the drift.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StageTime {
    /// The start of the step, `t_n`.
    Start,
    /// Its end, `t_n + h`.
    End,
}

/// One-step SDE method for additive scalar noise.
pub trait SdeIntegrator: Sync {
    /// Registry name.
    fn name(&self) -> &'static str;
    /// Strong order of convergence for additive noise.
    fn strong_order(&self) -> f64;
    /// Weak order of convergence for smooth observables.
    fn weak_order(&self) -> f64;
    /// One step of length `h` from `x`, with the noise increment `noise = sigma dW`
    /// (`dW ~ N(0, h)`) and `drift(stage, y)` the drift at the stage's time.
    fn step<X: Lane>(&self, h: f64, x: X, noise: X, drift: impl FnMut(StageTime, X) -> X) -> X;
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

/// Evaluates `$body` with `$m` bound to the integrator (a `&impl SdeIntegrator`) that the
/// [`SdeMethod`] `$method` names: one `match`, one arm per variant, each arm monomorphised
/// (static dispatch, as [`crate::with_model!`] does for models). Every method of
/// [`SdeMethod`] that needs the concrete integrator goes through it, so a new method is one
/// new arm here (and a file and a registry line).
macro_rules! with_sde_method {
    ($method:expr, |$m:ident| $body:expr) => {
        match $method {
            SdeMethod::EulerMaruyama => {
                let $m = &euler_maruyama::EulerMaruyama;
                $body
            }
            SdeMethod::Heun => {
                let $m = &heun::Heun;
                $body
            }
        }
    };
}

impl SdeMethod {
    /// Registry name.
    pub fn name(self) -> &'static str {
        with_sde_method!(self, |m| m.name())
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
        with_sde_method!(self, |m| integrate_path(
            m, problem, t0, x0, stops, dt, out, dw
        ))
    }
    /// Integrates one lane group with this method (static dispatch; see
    /// [`lanes::integrate_lanes`]).
    #[allow(clippy::too_many_arguments)] // the free function's arguments plus `self`
    pub fn integrate_lanes<P: ShearDrivenSde>(
        self,
        problem: &P,
        t0: f64,
        x0: Lanes,
        stops: &[f64],
        dt: f64,
        out: &mut [Lanes],
        rngs: &mut [rng::StreamRng; lanes::LANES],
    ) -> Result<lanes::LaneOutcome, IntegrateError> {
        with_sde_method!(self, |m| lanes::integrate_lanes(
            m, problem, t0, x0, stops, dt, out, rngs
        ))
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

/// Checks the arguments of a fixed-grid driver: `dt` positive and finite, one output slot
/// per stop, stops increasing from `t0`.
pub(crate) fn check_grid(
    t0: f64,
    stops: &[f64],
    dt: f64,
    slots: usize,
) -> Result<(), IntegrateError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(IntegrateError::InvalidSetting {
            field: "dt",
            value: dt.to_string(),
            allowed: "0 < dt, finite",
        });
    }
    if slots != stops.len() {
        return Err(IntegrateError::InvalidSetting {
            field: "out",
            value: slots.to_string(),
            allowed: "one slot per stop time",
        });
    }
    crate::integrate::check_stops(t0, stops)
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
    check_grid(t0, stops, dt, out.len())?;
    let (mut a, mut x, mut steps) = (t0, x0, 0u64);
    let sigma = problem.sigma();
    for (slot, &b) in out.iter_mut().zip(stops) {
        if b > a {
            let n = steps_for(b - a, dt);
            let h = (b - a) / n as f64;
            for k in 0..n {
                let t = if k == 0 { a } else { a + k as f64 * h };
                x = method.step(h, x, sigma * dw(h), |stage, y| match stage {
                    StageTime::Start => problem.drift(t, y),
                    StageTime::End => problem.drift(t + h, y),
                });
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
