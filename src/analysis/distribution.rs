//! Angular distributions of `theta` modulo pi and the paper's width measure (Sec. VII):
//! the standard deviation of `theta/pi` over `theta_max - pi/2 < theta < theta_max + pi/2`
//! around the distribution's maximum `theta_max` (a uniform distribution gives
//! `1/(2 sqrt 3) = 0.289`).
//!
//! Densities are per unit of `theta/pi` on `[-1/2, 1/2)`, so the uniform density is 1.

use super::fokker_planck::FpState;
use serde::Serialize;
use std::f64::consts::PI;

/// Width of the uniform distribution, `1/(2 sqrt 3)`.
pub const UNIFORM_WIDTH: f64 = 0.288_675_134_594_812_9;

/// A histogram or density on `theta/pi` in `[-1/2, 1/2)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Histogram {
    /// Bin centres (or grid points) in units of pi.
    pub theta_over_pi: Vec<f64>,
    /// Density per unit `theta/pi`.
    pub density: Vec<f64>,
    /// Statistical standard error of each density value (0 for Fokker–Planck).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub error: Vec<f64>,
}

/// A distribution summarised as in the paper.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Distribution {
    /// Position of the maximum, `theta_max / pi` in `[-1/2, 1/2)`.
    pub theta_max_over_pi: f64,
    /// The paper's width (std of `theta/pi` within `theta_max +- pi/2`).
    pub width: f64,
    /// Statistical standard error of the width (0 for Fokker–Planck).
    pub width_error: f64,
    /// The histogram.
    pub histogram: Histogram,
}

/// `x / pi` wrapped into `[-1/2, 1/2)`.
#[inline]
pub fn wrap_over_pi(theta: f64) -> f64 {
    let u = theta / PI;
    u - (u + 0.5).floor()
}

/// Histogram of samples of `theta` (radians, any branch) with `bins` bins.
pub fn histogram(theta: &[f64], bins: usize) -> Histogram {
    let bins = bins.max(1);
    let mut counts = vec![0u64; bins];
    for &t in theta {
        let u = wrap_over_pi(t) + 0.5;
        let i = ((u * bins as f64) as usize).min(bins - 1);
        counts[i] += 1;
    }
    let n = theta.len().max(1) as f64;
    let w = 1.0 / bins as f64;
    Histogram {
        theta_over_pi: (0..bins).map(|i| -0.5 + (i as f64 + 0.5) * w).collect(),
        density: counts.iter().map(|&c| c as f64 / (n * w)).collect(),
        error: counts
            .iter()
            .map(|&c| (c as f64 * (1.0 - c as f64 / n)).sqrt() / (n * w))
            .collect(),
    }
}

/// The paper's width of samples about `theta_max` (radians): returns `(width, standard
/// error)`, the error by the delta method `se(s) = sqrt((m4 - s^4)/N) / (2 s)` on `theta/pi`.
pub fn sample_width(theta: &[f64], theta_max: f64) -> (f64, f64) {
    let c = theta_max / PI;
    let n = theta.len() as f64;
    if theta.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let devs = || theta.iter().map(|&t| wrap_over_pi(t - theta_max) + c);
    let mean = devs().sum::<f64>() / n;
    let (mut m2, mut m4) = (0.0, 0.0);
    for u in devs() {
        let d = (u - mean) * (u - mean);
        m2 += d;
        m4 += d * d;
    }
    let (m2, m4) = (m2 / n, m4 / n);
    let s = m2.sqrt();
    (s, ((m4 - m2 * m2).max(0.0) / n).sqrt() / (2.0 * s))
}

/// The distribution of ensemble samples: histogram with `bins` bins; `theta_max` at the
/// peak of the histogram smoothed over 3 bins (circularly).
pub fn from_samples(theta: &[f64], bins: usize) -> Distribution {
    let histogram = histogram(theta, bins);
    let m = histogram.density.len();
    let smooth = |i: usize| {
        histogram.density[(i + m - 1) % m] + histogram.density[i] + histogram.density[(i + 1) % m]
    };
    let peak = (0..m)
        .max_by(|&a, &b| smooth(a).total_cmp(&smooth(b)))
        .unwrap_or(0);
    let theta_max = histogram.theta_over_pi[peak] * PI;
    let (width, width_error) = sample_width(theta, theta_max);
    Distribution {
        theta_max_over_pi: theta_max / PI,
        width,
        width_error,
        histogram,
    }
}

/// The distribution of a Fokker–Planck state, with its density on `points` grid points.
/// `theta_max` is the grid maximum refined by Newton steps on `dP/dtheta`; the width uses
/// the exact window moments of the Fourier series:
/// `int_a^{a+pi} theta e^{2ik theta} = pi e^{2ika}/(2ik)`,
/// `int_a^{a+pi} theta^2 e^{2ik theta} = e^{2ika} ((b^2-a^2)/(2ik) + 2 pi/(2k)^2)`.
pub fn from_fourier(state: &FpState, points: usize) -> Distribution {
    use num_complex::Complex64 as C;
    let points = points.max(8);
    let grid: Vec<f64> = (0..points)
        .map(|i| -0.5 + (i as f64 + 0.5) / points as f64)
        .collect();
    let density: Vec<f64> = grid.iter().map(|&u| PI * state.density(u * PI)).collect();
    // coarse maximum on a finer search grid, then Newton on P'
    let search = (8 * state.coeffs.len()).max(1024);
    let mut best = (f64::NEG_INFINITY, 0.0);
    for i in 0..search {
        let th = PI * (-0.5 + i as f64 / search as f64);
        let p = state.density(th);
        if p > best.0 {
            best = (p, th);
        }
    }
    let mut th = best.1;
    for _ in 0..20 {
        let z = C::from_polar(1.0, 2.0 * th);
        let (mut e, mut d1, mut d2) = (z, 0.0, 0.0);
        for (j, c) in state.coeffs.iter().enumerate() {
            let w = 2.0 * (j + 1) as f64;
            let ce = c * e;
            d1 += -2.0 * w * ce.im;
            d2 += -2.0 * w * w * ce.re;
            e *= z;
        }
        if d2 >= 0.0 || !d1.is_finite() {
            break;
        }
        let step = d1 / d2;
        th -= step.clamp(-0.01, 0.01);
        if step.abs() < 1e-15 {
            break;
        }
    }
    let th = PI * wrap_over_pi(th);
    let a = th - 0.5 * PI;
    let b = th + 0.5 * PI;
    let p0 = 1.0 / PI;
    let mut m1 = p0 * (b * b - a * a) / 2.0;
    let mut m2 = p0 * (b * b * b - a * a * a) / 3.0;
    for (j, c) in state.coeffs.iter().enumerate() {
        let w = 2.0 * (j + 1) as f64;
        let e = C::from_polar(1.0, w * a);
        let iw = C::new(0.0, w);
        m1 += 2.0 * (c * PI * e / iw).re;
        m2 += 2.0 * (c * e * ((b * b - a * a) / iw + 2.0 * PI / (w * w))).re;
    }
    let var = (m2 - m1 * m1).max(0.0);
    Distribution {
        theta_max_over_pi: th / PI,
        width: var.sqrt() / PI,
        width_error: 0.0,
        histogram: Histogram {
            theta_over_pi: grid,
            density,
            error: Vec::new(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::sde::rng::StreamRng;

    #[test]
    fn uniform_widths() {
        let fp = FpState::uniform(0.0, 16);
        let d = from_fourier(&fp, 100);
        assert!((d.width - UNIFORM_WIDTH).abs() < 1e-14, "{}", d.width);
        assert!(d.histogram.density.iter().all(|&p| (p - 1.0).abs() < 1e-14));
        // 1e6 uniform samples: width s.e. ~ sqrt((1/80 - 1/144)/N)/(2 s) = 1.3e-4; 5 s.e.
        let mut rng = StreamRng::new(5, 0);
        let theta: Vec<f64> = (0..1_000_000)
            .map(|_| PI * (rng.uniform() - 0.5) * 6.0)
            .collect();
        let d = from_samples(&theta, 50);
        assert!(
            (d.width - UNIFORM_WIDTH).abs() < 5.0 * d.width_error,
            "{} +- {}",
            d.width,
            d.width_error
        );
        assert!(d.width_error < 2e-4 && d.width_error > 1e-4);
    }

    /// A wrapped Gaussian of sigma = 0.05 pi centred at 0.3 pi: its Fourier coefficients are
    /// `p_k = e^{-2ik mu - 2 k^2 sigma^2}/pi`, and the window [mu - pi/2, mu + pi/2) holds all
    /// but ~1e-22 of it, so the width is sigma/pi = 0.05 to ~1e-12 (the exact window moments).
    /// The same distribution sampled 4e5 times must agree within 5 standard errors.
    #[test]
    fn wrapped_gaussian_width() {
        let (mu, sigma) = (0.3 * PI, 0.05 * PI);
        let state = FpState {
            t: 0.0,
            coeffs: (1..=200)
                .map(|k| {
                    num_complex::Complex64::from_polar(
                        (-2.0 * (k * k) as f64 * sigma * sigma).exp() / PI,
                        -2.0 * k as f64 * mu,
                    )
                })
                .collect(),
        };
        let d = from_fourier(&state, 200);
        assert!(
            (d.theta_max_over_pi - 0.3).abs() < 1e-10,
            "{}",
            d.theta_max_over_pi
        );
        assert!((d.width - 0.05).abs() < 1e-10, "{}", d.width);
        let mut rng = StreamRng::new(9, 1);
        let theta: Vec<f64> = (0..400_000).map(|_| mu + sigma * rng.normal()).collect();
        let s = from_samples(&theta, 100);
        assert!(
            (s.width - 0.05).abs() < 5.0 * s.width_error,
            "{} +- {}",
            s.width,
            s.width_error
        );
        assert!((s.theta_max_over_pi - 0.3).abs() < 0.02);
    }

    #[test]
    fn wrap_is_in_range() {
        for &t in &[-10.0, -PI / 2.0, 0.0, PI / 2.0, 3.0, 100.0] {
            let u = wrap_over_pi(t);
            assert!((-0.5..0.5).contains(&u), "{t} -> {u}");
            assert!(((t / PI - u) - (t / PI - u).round()).abs() < 1e-12);
        }
    }
}
