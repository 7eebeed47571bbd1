//! The cheaper right-hand side (issue 14) gives the old values to round-off: `B` on one
//! fraction against Eq. (4) as printed, and the fit's `f2` without its negligible `exp` bit
//! for bit.

use approx::abs_diff_eq;
use vesicle_ks::model::geometry::EllipsoidFamily;
use vesicle_ks::model::{
    tumbling_factor, tumbling_value, PaperFitV09, ShapeFunctions, Viscosities,
};

/// `f2_value` equals `f2(..).value` bit for bit on a fine grid of (0, alpha_max), densest
/// around the alpha = 0.0825 where the `exp` starts to be skipped.
#[test]
fn f2_value_is_bit_identical() {
    let fine = (1..=20_000).map(|i| 0.07 + 0.025 * i as f64 / 20_000.0);
    let coarse = (1..3560).map(|i| i as f64 * 1e-4);
    for a in fine.chain(coarse) {
        let old = PaperFitV09.f2(a).value;
        let new = PaperFitV09.f2_value(a);
        assert_eq!(
            old.to_bits(),
            new.to_bits(),
            "alpha {a}: {old:e} vs {new:e}"
        );
    }
}

/// Budget: Eq. (4) as printed takes 3 divisions, 2 sums and 4 products after f2, the one
/// fraction 1 division, 3 sums and 6 products: each rounding is <= eps/2 relative, and no
/// step cancels (every term is positive for 0 < alpha < 1 and D >= 1), so the two differ by
/// at most (9 + 10) eps/2 relative; we allow 10 eps.
#[test]
fn tumbling_value_matches_eq4_to_round_off() {
    let family = EllipsoidFamily::new(0.85).unwrap();
    for (eta_in, eta_mb) in [(1.0, 0.0), (8.0, 0.0), (0.2, 0.0), (3.0, 2.0)] {
        let v = Viscosities { eta_in, eta_mb };
        for i in 1..1000 {
            let fit = (eta_mb == 0.0).then_some(PaperFitV09.alpha_max() * i as f64 / 1000.0);
            if let Some(a) = fit {
                let old = tumbling_factor(&PaperFitV09, v, a).value;
                let new = tumbling_value(&PaperFitV09, v, a);
                assert!(
                    abs_diff_eq!(old, new, epsilon = 10.0 * f64::EPSILON * old.abs()),
                    "fit, eta_in {eta_in}, alpha {a}: {old:e} vs {new:e}"
                );
            }
            let a = family.alpha_max() * i as f64 / 1000.0;
            let old = tumbling_factor(&family, v, a).value;
            let new = tumbling_value(&family, v, a);
            assert!(
                abs_diff_eq!(old, new, epsilon = 10.0 * f64::EPSILON * old.abs()),
                "family, eta ({eta_in}, {eta_mb}), alpha {a}: {old:e} vs {new:e}"
            );
        }
    }
}
