//! The Euler–Maruyama method for `dx = v(t, x) dt + sigma dW`:
//!
//! ```text
//! x_{n+1} = x_n + h v(t_n, x_n) + sigma dW_n,    dW_n ~ N(0, h)
//! ```
//! Strong order 1/2 in general, **1 for additive noise** (the Milstein correction
//! vanishes when sigma is constant); weak order 1 (Kloeden & Platen, *Numerical Solution of
//! Stochastic Differential Equations*, Springer 1992, Secs. 10.2 and 14.1).

use super::{Lane, SdeIntegrator, SdeMethodInfo, StageTime};

/// Registry entry.
pub const INFO: SdeMethodInfo = SdeMethodInfo {
    name: "euler_maruyama",
    strong_order: 1.0,
    weak_order: 1.0,
    description: "Euler-Maruyama; strong order 1 for additive noise, weak order 1",
};

/// Euler–Maruyama.
#[derive(Debug, Clone, Copy, Default)]
pub struct EulerMaruyama;

impl SdeIntegrator for EulerMaruyama {
    fn name(&self) -> &'static str {
        INFO.name
    }
    fn strong_order(&self) -> f64 {
        INFO.strong_order
    }
    fn weak_order(&self) -> f64 {
        INFO.weak_order
    }
    #[inline(always)]
    fn step<X: Lane>(&self, h: f64, x: X, noise: X, mut drift: impl FnMut(StageTime, X) -> X) -> X {
        x + X::from(h) * drift(StageTime::Start, x) + noise
    }
}
