//! (e) A batch is each trajectory alone, bit for bit.
//!
//! [`run_model_many`] (lane groups of eight for our explicit pairs, each lane with its own
//! step size and controller, on the thread pool) against [`run_model`] per start, for every
//! method of the registry, on random deformable scenes and random starts (some of them
//! outside the model's domain, which must fail alone with the same error). No tolerance: the
//! lane kernel performs each lane's operations in the scalar order, so any difference is a bug.
//!
//! Domain: eta_in in [0.5, 12], gamma_0 in [0.2, 10], gamma_m in [0, 2], f in [0.02, 0.5],
//! starts alpha in [-0.02, 0.36] (the fit's domain is (0, 0.356)), theta in [-2, 2],
//! t in [0, 10], rtol in [1e-10, 1e-4].
//!
//! The same for the fixed-point search's Newton runs: [`newton_many`] (the variational
//! equations of the open starts in one batch per iteration) against [`newton_map`] per start,
//! on both maps (the half-period map fails alike for every start at non-zero mean shear),
//! for our pairs (lanes) and rk4 (the default one-by-one batch): the same roots, iteration
//! counts and multipliers, bit for bit, or the same failure.

use proptest::prelude::*;
use vesicle_ks::analysis::fixed_points::{newton_many, newton_map, MapKind, NewtonOptions};
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::integrate::{registry, Tolerances};
use vesicle_ks::model::{Deformable, PaperFitV09, ShearProtocol, Viscosities};
use vesicle_ks::scene::{output_times, run_model, run_model_many};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn batch_is_each_start_alone(
        eta in 0.5f64..12.0, amp in 0.2f64..10.0, mean in 0.0f64..2.0, f in 0.02f64..0.5,
        log_rtol in -10.0f64..-4.0,
        starts in prop::collection::vec((-0.02f64..0.36, -2.0f64..2.0), 1..30),
    ) {
        let shear = ShearProtocol { mean, amplitude: amp, frequency: f };
        let model = Deformable::new(PaperFitV09, Viscosities { eta_in: eta, eta_mb: 0.0 }, shear);
        let times = output_times(10.0, 11);
        let rtol = 10f64.powf(log_rtol);
        let starts: Vec<[f64; 2]> = starts.iter().map(|&(a, t)| [a, t]).collect();
        for method in registry::all(Tolerances::new(rtol, rtol * 1e-2), 1e-2) {
            let batch = run_model_many(&model, &starts, &method, &times, &shear);
            prop_assert_eq!(batch.len(), starts.len());
            for (y0, got) in starts.iter().zip(&batch) {
                let alone = run_model(&model, *y0, &method, &times, &shear);
                match (&alone, got) {
                    (Ok(a), Ok(b)) => {
                        let bits = |t: &vesicle_ks::scene::Trajectory| {
                            t.samples.alpha().iter().chain(t.samples.theta())
                                .chain(t.strobe.samples.theta())
                                .map(|v| v.to_bits()).collect::<Vec<_>>()
                        };
                        prop_assert_eq!(bits(a), bits(b), "{} from {:?}", method.name(), y0);
                        prop_assert_eq!(a.stats.rhs_evals, b.stats.rhs_evals);
                        prop_assert_eq!(a.stats.rejected, b.stats.rejected);
                    }
                    (Err(a), Err(b)) => prop_assert_eq!(a.to_string(), b.to_string()),
                    (a, b) => prop_assert!(false, "{} from {:?}: alone {:?}, batch {:?}", method.name(), y0, a.is_ok(), b.is_ok()),
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    #[test]
    fn newton_batch_is_each_start_alone(
        eta in 0.5f64..12.0, amp in 0.2f64..10.0, f in 0.05f64..0.5,
        mean in prop_oneof![Just(0.0), 0.0f64..1.0],
        log_rtol in -10.0f64..-6.0,
        starts in prop::collection::vec((0.05f64..0.34, -2.0f64..2.0), 1..12),
    ) {
        let shear = ShearProtocol { mean, amplitude: amp, frequency: f };
        let model = Deformable::new(PaperFitV09, Viscosities { eta_in: eta, eta_mb: 0.0 }, shear);
        let rtol = 10f64.powf(log_rtol);
        let starts: Vec<[f64; 2]> = starts.iter().map(|&(a, t)| [a, t]).collect();
        let opts = NewtonOptions { max_iterations: 12, ..NewtonOptions::default() };
        let bounds = (1e-6, model.alpha_max() - 1e-6);
        let methods = registry::all(Tolerances::new(rtol, rtol * 1e-2), 1e-2)
            .into_iter()
            .filter(|m| ["dop853", "verner7", "verner9", "rk4"].contains(&m.name()));
        for method in methods {
            let map = StroboscopicMap::new(&model, &method).unwrap();
            for kind in [MapKind::Period, MapKind::SymmetricHalf] {
                let batch = newton_many(&map, kind, &starts, None, bounds, &opts);
                prop_assert_eq!(batch.len(), starts.len());
                for (y0, got) in starts.iter().zip(&batch) {
                    let alone = newton_map(&map, kind, *y0, None, bounds, &opts);
                    match (&alone, got) {
                        (Ok(a), Ok(b)) => {
                            let bits = |p: &vesicle_ks::analysis::fixed_points::FixedPoint| {
                                p.state.iter().chain(&p.multipliers).chain(&p.multipliers_imag)
                                    .chain([&p.residual]).map(|v| v.to_bits()).collect::<Vec<_>>()
                            };
                            prop_assert_eq!(bits(a), bits(b), "{} {:?} from {:?}", method.name(), kind, y0);
                            prop_assert_eq!((a.iterations, a.winding), (b.iterations, b.winding));
                        }
                        (Err(a), Err(b)) => prop_assert_eq!(format!("{a:?}"), format!("{b:?}")),
                        (a, b) => prop_assert!(false, "{} {:?} from {:?}: alone {:?}, batch {:?}",
                            method.name(), kind, y0, a, b.is_ok()),
                    }
                }
            }
        }
    }
}
