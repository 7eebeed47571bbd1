//! (c) Steady shear with B > 1: theta converges to the tank-treading angle.
//!
//! Rigid: from any start in `(-theta_0, pi - theta_0)` theta flows to `theta_0 =
//! 0.5 arccos(1/B)`, the linear rate being `gamma sqrt(B^2 - 1)`. Integrating for 40 time
//! constants leaves `e^-40 ~ 4e-18` of the initial offset, so the budget is the integrator's
//! own error: tsit45 at rtol 1e-11 gives < 1e-9.
//! Deformable (eta_in in [0.5, 3], gamma in [0.2, 3]: TT region of Fig. 3a): theta converges to
//! `0.5 arccos(1/B(alpha_ss))` with the sheared shape alpha_ss (MODEL.md), not alpha_0.

use approx::abs_diff_eq;
use proptest::prelude::*;
use vesicle_ks::integrate::diffsol::{Diffsol, Scheme};
use vesicle_ks::integrate::Integrator;
use vesicle_ks::model::{
    tank_treading_angle, Deformable, FixedShape, PaperFitV09, ShapeFunctions, ShearProtocol,
    VectorField, Viscosities,
};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn rigid_converges_to_tank_treading_angle(b in 1.05f64..3.0, gamma in 0.1f64..10.0, u in 0.05f64..0.95) {
        let theta_tt = tank_treading_angle(b).unwrap();
        let theta0 = -theta_tt + u * std::f64::consts::PI;
        let model = FixedShape::with_b(b, ShearProtocol::steady(gamma));
        let t_end = 40.0 / (gamma * (b * b - 1.0).sqrt()) + 20.0 / gamma;
        let sol = Diffsol::new(Scheme::Tsit45, 1e-11, 1e-13).integrate(&model, 0.0, [theta0], &[t_end]).unwrap();
        prop_assert!(abs_diff_eq!(sol.y[0][0], theta_tt, epsilon = 1e-9), "theta = {} vs {theta_tt}", sol.y[0][0]);
    }

    #[test]
    fn deformable_converges_to_sheared_tank_treading_angle(eta in 0.5f64..3.0, gamma in 0.2f64..3.0, theta0 in -0.3f64..0.6) {
        let model = Deformable::new(PaperFitV09, Viscosities { eta_in: eta, eta_mb: 0.0 }, ShearProtocol::steady(gamma));
        let y0 = [PaperFitV09.alpha_rest(), theta0];
        let sol = Diffsol::new(Scheme::Tsit45, 1e-11, 1e-13).integrate(&model, 0.0, y0, &[400.0 / gamma + 100.0]).unwrap();
        let [alpha, theta] = sol.y[0];
        let expected = tank_treading_angle(model.tumbling_factor(alpha)).unwrap();
        prop_assert!(abs_diff_eq!(theta, expected, epsilon = 1e-8), "theta = {theta} vs 0.5 acos(1/B(alpha_ss)) = {expected}");
        // And it is a fixed point: both rates vanish.
        let v = model.rhs(0.0, &[alpha, theta]);
        prop_assert!(v[0].abs() < 1e-8 && v[1].abs() < 1e-8, "rhs at the end = {v:?}");
        // The sheared shape differs from the rest shape (MODEL.md: not alpha_0).
        prop_assert!(alpha > PaperFitV09.alpha_rest());
    }
}
