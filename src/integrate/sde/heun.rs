//! The stochastic Heun method, which for additive noise is Honeycutt's stochastic
//! second-order Runge–Kutta method (R. L. Honeycutt, Phys. Rev. A 45, 600 (1992), Eq. (4.4);
//! the paper's Ref. \[hone92\]):
//!
//! ```text
//! x~      = x_n + h v(t_n, x_n) + sigma dW_n
//! x_{n+1} = x_n + h/2 ( v(t_n, x_n) + v(t_n + h, x~) ) + sigma dW_n,   dW_n ~ N(0, h)
//! ```
//! Both stages use the same increment. For additive noise the strong order is 1 (the local
//! error keeps the term `v' sigma (int_0^h W ds - h dW/2)`, of variance O(h^3)) and the weak
//! order is 2 (Kloeden & Platen 1992, Sec. 15.1; Honeycutt 1992).

use super::{Lane, SdeIntegrator, SdeMethodInfo, StageTime};

/// Registry entry.
pub const INFO: SdeMethodInfo = SdeMethodInfo {
    name: "heun",
    strong_order: 1.0,
    weak_order: 2.0,
    description: "stochastic Heun = Honeycutt's stochastic RK2 (the paper's); strong order 1, weak order 2 for additive noise",
};

/// Stochastic Heun / Honeycutt RK2.
#[derive(Debug, Clone, Copy, Default)]
pub struct Heun;

impl SdeIntegrator for Heun {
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
        let v0 = drift(StageTime::Start, x);
        let predictor = x + X::from(h) * v0 + noise;
        x + X::from(0.5 * h) * (v0 + drift(StageTime::End, predictor)) + noise
    }
}
