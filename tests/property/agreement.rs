//! (d) Every integrator agrees with every other on random scenes.
//!
//! Each integrator is compared with a reference RK4 at dt = 2e-4, whose global error
//! `C dt^4` is below 1e-12 on these scenes (see tests/convergence.rs for the measured
//! constant), at all 41 output times and the stroboscopic samples. Budgets: RK4 at dt = 2e-3
//! is `(2e-3/2e-4)^4 = 1e4` times the reference error, < 1e-8; the adaptive methods at
//! rtol = 1e-8, atol = 1e-10 keep each step's local error within rtol |y| + atol, so on this
//! contracting (stable-cycle) flow their global error is below the accumulated local
//! tolerance `steps (rtol |y|_max + atol)` ([`Stats::accumulated_tolerance`]). Two
//! integrators then agree within the sum of their budgets.
//!
//! Domain: deformable, eta_in in [0.5, 3], gamma_0 in [0.2, 2], gamma_m in [0, 1],
//! f in [0.05, 0.5], alpha0 in [0.25, 0.34], theta0 in [-0.3, 0.5], t in [0, 20]: the
//! TT-based regime, away from the near-sphere dips of MODEL.md's hard cases (those are
//! tested in tests/hard_cases.rs).

use proptest::prelude::*;
use vesicle_ks::integrate::rk4::Rk4;
use vesicle_ks::integrate::{registry, Method, Stats, Tolerances};
use vesicle_ks::model::{Deformable, PaperFitV09, ShearProtocol, Viscosities};
use vesicle_ks::scene::{output_times, run_model};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    #[test]
    fn integrators_agree(
        eta in 0.5f64..3.0, amp in 0.2f64..2.0, mean in 0.0f64..1.0, f in 0.05f64..0.5,
        alpha0 in 0.25f64..0.34, theta0 in -0.3f64..0.5,
    ) {
        let shear = ShearProtocol { mean, amplitude: amp, frequency: f };
        let model = Deformable::new(PaperFitV09, Viscosities { eta_in: eta, eta_mb: 0.0 }, shear);
        let times = output_times(20.0, 41);
        let run = |m: Method| run_model(&model, [alpha0, theta0], &m, &times, &shear).unwrap();
        let reference = run(Method::Rk4(Rk4::new(2e-4)));
        let y_scale = reference.samples.theta().iter().chain(reference.samples.alpha()).fold(0.0f64, |m, v| m.max(v.abs()));
        let cases = registry::all(Tolerances::new(1e-8, 1e-10), 2e-3);
        for method in cases {
            let traj = run(method);
            let budget = match method.tolerances() {
                None => 1e-8,
                Some((rtol, atol)) => Stats::accumulated_tolerance(&traj.stats, rtol, atol, y_scale),
            };
            let err = traj.samples.alpha().iter().zip(reference.samples.alpha())
                .chain(traj.samples.theta().iter().zip(reference.samples.theta()))
                .chain(traj.strobe.samples.theta().iter().zip(reference.strobe.samples.theta()))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            prop_assert!(err <= budget, "{}: max deviation {err:e} > budget {budget:e}", method.name());
            prop_assert_eq!(traj.strobe.samples.t().len(), reference.strobe.samples.t().len());
        }
    }
}
