//! The shear protocol `gamma(t) = gamma_m + gamma_0 sin(2 pi f t)` (paper Sec. I; MODEL.md).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Reduced shear rate as a function of reduced time.
///
/// `gamma(t) = mean + amplitude * sin(2 pi frequency t)`; steady flow has `amplitude = 0`
/// (or `frequency = 0`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShearProtocol {
    /// Mean shear rate `gamma_m*`.
    pub mean: f64,
    /// Oscillation amplitude `gamma_0*`.
    pub amplitude: f64,
    /// Reduced shear frequency `f*` (0 for steady flow).
    pub frequency: f64,
}

impl ShearProtocol {
    /// Steady shear at rate `gamma`.
    pub fn steady(gamma: f64) -> Self {
        Self {
            mean: gamma,
            amplitude: 0.0,
            frequency: 0.0,
        }
    }

    /// Oscillatory shear with zero mean.
    pub fn oscillatory(amplitude: f64, frequency: f64) -> Self {
        Self {
            mean: 0.0,
            amplitude,
            frequency,
        }
    }

    /// `gamma(t)`.
    #[inline(always)]
    pub fn rate(&self, t: f64) -> f64 {
        if self.frequency == 0.0 || self.amplitude == 0.0 {
            self.mean
        } else {
            self.mean + self.amplitude * super::trig::sin(2.0 * PI * self.frequency * t)
        }
    }

    /// True when the shear does not depend on time.
    pub fn is_steady(&self) -> bool {
        self.frequency == 0.0 || self.amplitude == 0.0
    }

    /// Shear period `1/f`, `None` for steady flow.
    pub fn period(&self) -> Option<f64> {
        (!self.is_steady()).then(|| 1.0 / self.frequency)
    }

    /// The stroboscopic times `t_n = n / f` in `[t0, t_end]` (inclusive), each computed
    /// from `n` so that no rounding accumulates. Empty for steady flow.
    pub fn stroboscopic_times(&self, t0: f64, t_end: f64) -> Vec<(u64, f64)> {
        let Some(period) = self.period() else {
            return Vec::new();
        };
        let n_first = (t0 * self.frequency).ceil().max(0.0) as u64;
        let mut out = Vec::new();
        let mut n = n_first;
        loop {
            let t = n as f64 / self.frequency;
            if t > t_end * (1.0 + 1e-14) + 1e-300 {
                break;
            }
            out.push((n, t.min(t_end.max(t))));
            n += 1;
            if out.len() as f64 > (t_end - t0) / period + 2.0 {
                break;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strobe_times_are_multiples_of_period() {
        let s = ShearProtocol::oscillatory(1.0, 0.1);
        let times = s.stroboscopic_times(0.0, 100.0);
        assert_eq!(times.len(), 11);
        assert_eq!(times[10], (10, 100.0));
        assert!(ShearProtocol::steady(1.0)
            .stroboscopic_times(0.0, 10.0)
            .is_empty());
    }

    #[test]
    fn rate_matches_formula() {
        let s = ShearProtocol {
            mean: 2.0,
            amplitude: 1.0,
            frequency: 0.25,
        };
        assert!((s.rate(1.0) - 3.0).abs() < 1e-15);
        assert!((s.rate(3.0) - 1.0).abs() < 1e-15);
    }
}
