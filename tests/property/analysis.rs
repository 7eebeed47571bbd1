//! Property tests of the analyses.

use approx::abs_diff_eq;
use proptest::prelude::*;
use std::f64::consts::PI;
use vesicle_ks::analysis::attractors::*;
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::fold::deformable;
use vesicle_ks::analysis::strobe::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    /// The shape is symmetric under theta -> theta + pi: an initial condition and its
    /// shifted copy reach the same attractor (same limit point mod pi to 1e-5, 100 times the
    /// convergence tolerance) of the same class.
    #[test]
    fn classification_invariant_under_pi_shift(theta_over_pi in -0.5f64..0.5, f in 0.08f64..0.3) {
        let model = deformable(1.0, 1.0, f);
        let method = default_method();
        let map = StroboscopicMap::new(&model, &method).expect("oscillatory shear");
        let init = vec![(theta_over_pi, [0.325, theta_over_pi * PI]), (theta_over_pi + 1.0, [0.325, (theta_over_pi + 1.0) * PI])];
        let t = find_attractors(&map, &model.shear, &init, &AttractorOptions::default(), &|| {});
        prop_assert_eq!(t.attractors.len(), 1, "{:?}", t.attractors);
        prop_assert_eq!(t.attractors[0].basin.len(), 2);
    }

    /// Basin fractions plus the unconverged, failed and neutral fractions sum to 1.
    #[test]
    fn fractions_sum_to_one(n in 2usize..10, f in 0.05f64..0.4, eta in 0.5f64..8.0) {
        let model = deformable(eta, 1.0, f);
        let method = default_method();
        let map = StroboscopicMap::new(&model, &method).expect("oscillatory shear");
        let init: Vec<(f64, [f64; 2])> = initial_angles(n).into_iter().map(|x| (x, [0.325, x * PI])).collect();
        let mut opts = AttractorOptions::default();
        opts.convergence.max_periods = 300;
        let t = find_attractors(&map, &model.shear, &init, &opts, &|| {});
        let failed: usize = t.failed.iter().map(|x| x.1).sum();
        let total: f64 = t.attractors.iter().map(|a| a.basin_fraction).sum::<f64>()
            + (t.unconverged + failed + t.neutral) as f64 / n as f64;
        prop_assert!(abs_diff_eq!(total, 1.0, epsilon = 1e-12), "{}", total);
        prop_assert_eq!(t.assignment.len(), n);
    }
}
