//! The analyses are open: a downstream crate plugs in its own integrator and its own model
//! (here a toy explicit-midpoint integrator and a linear toy model written in this file, with
//! nothing from the kernel but its traits) and gets the stroboscopic map, its fixed point and
//! its Floquet multiplier, checked against closed forms.

use approx::abs_diff_eq;
use std::f64::consts::PI;
use vesicle_ks::analysis::fixed_points::{newton, NewtonOptions};
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::integrate::{IntegrateError, Integrator, Solution, Stats};
use vesicle_ks::model::{DomainViolation, ShearProtocol, VectorField};

/// Explicit midpoint rule with a fixed maximal step, landing exactly on every stop
/// (`y_{n+1} = y_n + h v(t_n + h/2, y_n + h/2 v(t_n, y_n))`, order 2).
struct Midpoint {
    dt: f64,
}

impl Integrator for Midpoint {
    fn name(&self) -> &'static str {
        "toy-midpoint"
    }
    fn integrate<const N: usize, M: VectorField<N>>(
        &self,
        model: &M,
        t0: f64,
        y0: [f64; N],
        stops: &[f64],
    ) -> Result<Solution<N>, IntegrateError> {
        let (mut t, mut y) = (t0, y0);
        let mut stats = Stats::default();
        let mut out = Vec::with_capacity(stops.len());
        for &stop in stops {
            let n = ((stop - t) / self.dt).ceil().max(0.0) as u64;
            let h = if n > 0 { (stop - t) / n as f64 } else { 0.0 };
            for _ in 0..n {
                let k1 = model.rhs(t, &y);
                let mid: [f64; N] = std::array::from_fn(|i| y[i] + 0.5 * h * k1[i]);
                let k2 = model.rhs(t + 0.5 * h, &mid);
                y = std::array::from_fn(|i| y[i] + h * k2[i]);
                t += h;
                stats.steps += 1;
                stats.rhs_evals += 2;
            }
            t = stop;
            out.push(y);
        }
        Ok(Solution {
            t: stops.to_vec(),
            y: out,
            stats,
        })
    }
}

/// A linear toy model driven by the shear: `d theta/dt = -k theta + gamma(t)`.
struct Relaxing {
    k: f64,
    shear: ShearProtocol,
}

impl VectorField<1> for Relaxing {
    fn rhs(&self, t: f64, y: &[f64; 1]) -> [f64; 1] {
        [-self.k * y[0] + self.shear.rate(t)]
    }
    fn jacobian(&self, _t: f64, _y: &[f64; 1]) -> [[f64; 1]; 1] {
        [[-self.k]]
    }
    fn domain_violation(&self, y: &[f64; 1]) -> Option<DomainViolation> {
        (!y[0].is_finite()).then_some(DomainViolation::NonFinite)
    }
    fn observe(&self, y: &[f64; 1]) -> (f64, f64) {
        (0.0, y[0])
    }
    fn names(&self) -> [&'static str; 1] {
        ["theta"]
    }
    fn shear(&self) -> Option<ShearProtocol> {
        Some(self.shear)
    }
}

/// Over one period `T = 1/f` the map is affine, `P(theta) = e^{-kT} theta + c`, so its fixed
/// point is `theta* = gamma_m/k - gamma_0 w/(k^2 + w^2)` (`w = 2 pi f`; the integral of
/// `e^{-k(T-s)} sin(w s)` over a whole period) and its multiplier `e^{-kT}`.
///
/// Budget: the midpoint rule's global error over one period is about `T k^3 dt^2 / 6`
/// relative (its local error constant for this linear field), 2e-7 at `dt = 1e-3`; Newton's
/// multiplier comes from the variational equation integrated by the same rule, so both
/// numbers are allowed 1e-6 (relative for the multiplier, absolute for the angle of order 1).
#[test]
fn a_downstream_integrator_and_model_plug_into_the_stroboscopic_analyses() {
    let (k, f, mean, amplitude) = (0.5, 0.1, 0.2, 1.0);
    let model = Relaxing {
        k,
        shear: ShearProtocol {
            mean,
            amplitude,
            frequency: f,
        },
    };
    let integrator = Midpoint { dt: 1e-3 };
    let map = StroboscopicMap::new(&model, &integrator).expect("the shear is periodic");
    assert!(
        abs_diff_eq!(map.period, 1.0 / f, epsilon = 1e-15),
        "period from the model's shear"
    );

    let w = 2.0 * PI * f;
    let theta_star = mean / k - amplitude * w / (k * k + w * w);
    let lambda = (-k / f).exp();

    let fp = newton(&map, [0.0], Some(0), (0.0, 1.0), &NewtonOptions::default())
        .expect("Newton converges on an affine map");
    let theta = fp.theta_over_pi * PI;
    assert!(
        abs_diff_eq!(theta, theta_star, epsilon = 1e-6),
        "theta* = {theta}, closed form {theta_star}"
    );
    assert!(fp.stable);
    assert!(
        abs_diff_eq!(fp.multipliers[0], lambda, epsilon = 1e-6 * lambda),
        "multiplier {} vs e^(-kT) = {lambda}",
        fp.multipliers[0]
    );
}

/// A model without a periodic shear is refused by the stroboscopic map with an error, not a
/// panic or a made-up period.
#[test]
fn a_model_without_periodic_shear_has_no_stroboscopic_map() {
    let model = Relaxing {
        k: 1.0,
        shear: ShearProtocol::steady(1.0),
    };
    assert!(StroboscopicMap::new(&model, &Midpoint { dt: 1e-3 }).is_err());
}
