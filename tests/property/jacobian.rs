//! (e) The analytic Jacobians match central differences, and the RHS is pi-periodic in theta.
//!
//! Domain: alpha in [0.01, 0.35] (up to 0.006 from the wall at 0.356), theta in [-pi, pi],
//! eta_in in [0.1, 20], gamma in [-10, 10]. Budget: a central difference with step h has
//! truncation error h^2/6 |f'''| and round-off eps |f| / h; with h = 1e-6 relative that is
//! about 1e-10 relative, and near the wall f''' grows like (a_max - a)^(-7/2) ~ 1e7, so we
//! allow 1e-6 relative to the largest entry of the row (plus 1e-9 absolute).

use approx::abs_diff_eq;
use proptest::prelude::*;
use std::f64::consts::PI;
use vesicle_ks::model::{
    Deformable, FixedShape, PaperFitV09, ShearProtocol, VectorField, Viscosities,
};

fn deformable(eta: f64, mean: f64, amp: f64, f: f64) -> Deformable<PaperFitV09> {
    Deformable::new(
        PaperFitV09,
        Viscosities {
            eta_in: eta,
            eta_mb: 0.0,
        },
        ShearProtocol {
            mean,
            amplitude: amp,
            frequency: f,
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn deformable_jacobian_matches_central_differences(
        alpha in 0.01f64..0.35, theta in -PI..PI, eta in 0.1f64..20.0,
        mean in -10.0f64..10.0, amp in 0.0f64..10.0, f in 0.0f64..1.0, t in 0.0f64..100.0,
    ) {
        let m = deformable(eta, mean, amp, f);
        let y = [alpha, theta];
        let j = m.jacobian(t, &y);
        for col in 0..2 {
            let h = 1e-6 * y[col].abs().max(1e-2);
            let (mut yp, mut ym) = (y, y);
            yp[col] += h;
            ym[col] -= h;
            let (fp, fm) = (m.rhs(t, &yp), m.rhs(t, &ym));
            for row in 0..2 {
                let fd = (fp[row] - fm[row]) / (2.0 * h);
                let scale = j[row][0].abs().max(j[row][1].abs());
                prop_assert!(abs_diff_eq!(j[row][col], fd, epsilon = 1e-6 * scale + 1e-9), "J[{row}][{col}] = {} vs central difference {fd}", j[row][col]);
            }
        }
    }

    #[test]
    fn fixed_shape_jacobian_matches_central_differences(
        b in 0.1f64..5.0, theta in -PI..PI, mean in -10.0f64..10.0, amp in 0.0f64..10.0, t in 0.0f64..50.0,
    ) {
        let m = FixedShape::with_b(b, ShearProtocol { mean, amplitude: amp, frequency: 0.1 });
        let h = 1e-6;
        let fd = (m.rhs(t, &[theta + h])[0] - m.rhs(t, &[theta - h])[0]) / (2.0 * h);
        let an = m.jacobian(t, &[theta])[0][0];
        prop_assert!(abs_diff_eq!(an, fd, epsilon = 1e-7 * (1.0 + an.abs())), "{an} vs {fd}");
    }

    #[test]
    fn rhs_is_pi_periodic_in_theta(
        alpha in 0.01f64..0.35, theta in -PI..PI, k in -5i32..5, eta in 0.1f64..20.0, t in 0.0f64..100.0,
    ) {
        let m = deformable(eta, 0.5, 2.0, 0.3);
        let a = m.rhs(t, &[alpha, theta]);
        let b = m.rhs(t, &[alpha, theta + k as f64 * PI]);
        // sin/cos of 2 theta + 2 k pi differ from those of 2 theta by rounding of the argument:
        // |2 k pi| eps ~ 1e-14 relative, times the largest coefficient.
        for i in 0..2 {
            prop_assert!(abs_diff_eq!(a[i], b[i], epsilon = 1e-12 * (1.0 + a[i].abs())), "{a:?} vs {b:?}");
        }
    }
}
