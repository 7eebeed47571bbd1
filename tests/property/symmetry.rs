//! (b) Half-period symmetry of the TT-based limit cycle (gamma_m = 0): the equations are
//! invariant under `(t, alpha, theta) -> (t + T/2, alpha, -theta)` because gamma(t + T/2) =
//! -gamma(t); the TT-based cycle is mapped onto itself, so once transients have decayed
//! `theta(t + T/2) = -theta(t)` and `alpha(t + T/2) = alpha(t)`.
//!
//! Domain: eta_in = 1 and 2, gamma_0 in [0.5, 2], f in [0.02, 0.1] (below the saddle-node at
//! f ~ 0.11 only the TT-based cycle exists), started from the rest shape at theta = 0.
//! The angle's transient decays only through the shape coupling (the rigid model has no
//! attractor at all), slowly at small gamma_0, so instead of a fixed transient the stroboscopic
//! map is iterated until successive samples differ by less than 1e-10 (cap 600 periods; not
//! converging is a failure). With a contraction r <= 0.9 per period the distance to the cycle
//! is then below 1e-10 r/(1 - r) <= 1e-9; tsit45 at rtol 1e-12 adds < 1e-9. We allow 1e-7.

use approx::abs_diff_eq;
use proptest::prelude::*;
use vesicle_ks::integrate::diffsol::{Diffsol, Scheme};
use vesicle_ks::integrate::Integrator;
use vesicle_ks::model::{Deformable, PaperFitV09, ShapeFunctions, ShearProtocol, Viscosities};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn tt_cycle_is_half_period_symmetric(eta in prop::sample::select(vec![1.0, 2.0]), amp in 0.5f64..2.0, f in 0.02f64..0.1) {
        let model = Deformable::new(PaperFitV09, Viscosities { eta_in: eta, eta_mb: 0.0 }, ShearProtocol::oscillatory(amp, f));
        let solver = Diffsol::new(Scheme::Tsit45, 1e-12, 1e-14);
        let period = 1.0 / f;
        let mut y = [PaperFitV09.alpha_rest(), 0.0];
        let mut n = 0u32;
        loop {
            let t0 = n as f64 * period;
            let next = solver.integrate(&model, t0, y, &[(n + 1) as f64 * period]).unwrap().y[0];
            let step = (next[0] - y[0]).abs().max((next[1] - y[1]).abs());
            y = next;
            n += 1;
            if step < 1e-10 {
                break;
            }
            prop_assert!(n < 600, "stroboscopic map not converged after 600 periods (last step {step:e})");
        }
        let t_start = n as f64 * period;
        let stops: Vec<f64> = (1..=32).map(|k| t_start + period * k as f64 / 32.0).collect();
        let sol = solver.integrate(&model, t_start, y, &stops).unwrap();
        for k in 0..16 {
            let (a, b) = (sol.y[k], sol.y[k + 16]);
            prop_assert!(abs_diff_eq!(a[0], b[0], epsilon = 1e-7), "alpha at phase {}/32: {} vs {}", k + 1, a[0], b[0]);
            prop_assert!(abs_diff_eq!(a[1], -b[1], epsilon = 1e-7), "theta at phase {}/32: {} vs {}", k + 1, a[1], b[1]);
        }
    }
}
