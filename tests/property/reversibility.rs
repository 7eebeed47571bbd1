//! (a) Time reversal of the rigid KS model: with gamma_m = 0, `d theta/dt = gamma(t) g(theta)`
//! is separable, so theta depends on t only through `Gamma(t) = int_0^t gamma`, which vanishes
//! at every whole period: theta(nT) = theta(0) exactly.
//!
//! Where it is numerically meaningful: for B > 1, theta contracts towards the fixed point by
//! `c = exp(-sqrt(B^2 - 1) gamma_0 / (pi f))` over half a period and expands back by 1/c; an
//! integration error e made during the contraction returns amplified by up to 1/c. With RK4
//! at step h the error over one period is about `K h^4` (K a few times |v''''| ~ (gamma_0 B)^5
//! over the period), so the return holds to `budget = 1e-9 / c` as long as the RHS is resolved.
//! The domain is restricted to `c >= 1e-4` (below that, round-off eps/c ~ 1e-12 still holds,
//! but at c < 1e-16 the return is lost in round-off: that is not a bug).

use approx::abs_diff_eq;
use proptest::prelude::*;
use std::f64::consts::PI;
use vesicle_ks::integrate::rk4::Rk4;
use vesicle_ks::integrate::Integrator;
use vesicle_ks::model::{FixedShape, ShearProtocol};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn rigid_theta_returns_after_every_period(
        b in 0.2f64..3.0, amp in 0.1f64..5.0, f in 0.05f64..1.0, theta0 in -1.5f64..1.5,
    ) {
        let contraction = if b > 1.0 { (-(b * b - 1.0).sqrt() * amp / (PI * f)).exp() } else { 1.0 };
        prop_assume!(contraction >= 1e-4);
        let model = FixedShape::with_b(b, ShearProtocol::oscillatory(amp, f));
        let periods = 5;
        let stops: Vec<f64> = (1..=periods).map(|n| n as f64 / f).collect();
        // dt resolves both the period (>= 400 steps) and the rotation rate gamma_0 B.
        let dt = (0.0025 / f).min(0.01 / (amp * b.max(1.0)));
        let sol = Rk4::new(dt).integrate(&model, 0.0, [theta0], &stops).unwrap();
        let budget = 1e-9 / contraction;
        for (n, y) in sol.y.iter().enumerate() {
            prop_assert!(abs_diff_eq!(y[0], theta0, epsilon = budget), "period {}: theta = {} vs theta0 = {theta0} (budget {budget:e}, B = {b})", n + 1, y[0]);
        }
    }
}
