//! Verner's 7(6) and 9(8) pairs: the tableaus satisfy their consistency and order conditions,
//! the propagated solutions converge with orders 7 and 9 (fitted slope, fixed steps, as for
//! DOP853 in `tests/kernel.rs`), and the adaptive runs agree with DOP853 within the budget
//! their tolerances imply.

mod common;
use common::tt_model;
use vesicle_ks::integrate::convergence_order as slope;
use vesicle_ks::integrate::explicit::{fixed_steps, EmbeddedPair, Tableau};
use vesicle_ks::integrate::verner7::{self, Verner7};
use vesicle_ks::integrate::verner9::{self, Verner9};
use vesicle_ks::integrate::{Explicit, Integrator, Pair};

/// Every condition holds to round-off. Budget: each coefficient is its exact value rounded
/// once to f64 (relative error eps/2) and each condition is a sum of at most S products of
/// up to 4 factors, each rounded, plus the nested sums of `a` (depth 2): an error of at most
/// about (S + 6) eps times the same sum on magnitudes (`scale`). We allow 2 (S + 6) eps scale,
/// floored at scale 1. A transcription error in one coefficient (any digit beyond the 3rd)
/// moves some residual by >= 1e-4 scale, far above this.
fn check_conditions<const S: usize>(name: &str, tab: &Tableau<S>) {
    let conditions = tab.conditions();
    assert_eq!(conditions.len(), S + 16);
    for (cond, residual, scale) in conditions {
        let budget = 2.0 * (S as f64 + 6.0) * f64::EPSILON * scale.max(1.0);
        assert!(
            residual.abs() <= budget,
            "{name}: {cond} residual {residual:e} > budget {budget:e}"
        );
    }
}

#[test]
fn verner7_tableau_satisfies_its_conditions() {
    check_conditions("verner7", &verner7::TABLEAU);
}

#[test]
fn verner9_tableau_satisfies_its_conditions() {
    check_conditions("verner9", &verner9::TABLEAU);
}

/// The check above can fail: one coefficient changed in its 6th digit breaks a condition.
#[test]
fn a_perturbed_tableau_fails_its_conditions() {
    let mut tab = verner9::TABLEAU;
    tab.a[12][7] *= 1.0 + 1e-6;
    let worst = tab
        .conditions()
        .into_iter()
        .map(|(_, r, s)| r.abs() / s.max(1.0))
        .fold(0.0, f64::max);
    assert!(worst > 1e-9, "worst relative residual {worst:e}");
}

/// Errors at t = 10 of `steps` fixed steps of pair `P` against `reference_steps` steps.
fn fixed_errors<P: EmbeddedPair>(steps: &[u32], reference_steps: u32) -> Vec<f64> {
    let model = tt_model();
    let y0 = [0.325, 0.0];
    let reference = fixed_steps::<P, 2, _>(&model, 0.0, y0, 10.0, reference_steps).unwrap();
    steps
        .iter()
        .map(|&n| {
            let y = fixed_steps::<P, 2, _>(&model, 0.0, y0, 10.0, n).unwrap();
            (y[0] - reference[0]).abs().max((y[1] - reference[1]).abs())
        })
        .collect()
}

/// Fitted orders on the deformable TT scene (t in [0, 10]), errors at t = 10 against 800
/// steps of the same pair (its truncation error is (160/800)^7 ~ 1e-5 of the finest error
/// used; its round-off is at the 1e-16 level: runs of 80 ... 160 steps of the 9(8) pair
/// agree with it to <= 6e-16, 100x below the finest error used).
///
/// Verner's "most efficient" pairs are those with the smallest principal error coefficients
/// (the order p+1 terms), so in the range where errors are measurable (1e-6 ... 1e-12) the
/// next term still weighs in: measured slopes are 8.1 for the 7(6) pair (n = 40 ... 160) and
/// 9.6 for the 9(8) pair (n = 28 ... 50; 10.9 on the coarser n = 20 ... 40), up to one
/// order above p; one step's local error shows
/// p + 1 = 8 for the 7(6) pair at t0 = 2.7, as it should. The test asks for at least order p
/// (slope >= p - 0.3) and at most p + 1.8 (a wrong coefficient drops the order to 4 or below).
fn check_order<P: EmbeddedPair>(name: &str, steps: &[u32]) {
    let errs = fixed_errors::<P>(steps, 800);
    let dts: Vec<f64> = steps.iter().map(|&n| 10.0 / n as f64).collect();
    let p = slope(&dts, &errs);
    let order = P::ORDER as f64;
    eprintln!("{name} fitted order {p:.3}, errors {errs:?}");
    assert!(
        p >= order - 0.3 && p <= order + 1.8,
        "{name}: fitted order {p} from errors {errs:?}"
    );
}

#[test]
fn verner7_converges_with_order_seven() {
    check_order::<Verner7>("verner7", &[40, 56, 80, 113, 160]);
}

#[test]
fn verner9_converges_with_order_nine() {
    check_order::<Verner9>("verner9", &[28, 35, 40, 50]);
}

/// The adaptive pairs land on the stroboscopic times and agree with DOP853 at rtol 1e-13 on
/// the TT scene over 10 periods of the shear. Budget: each run's accumulated tolerance
/// ([`vesicle_ks::integrate::Stats::accumulated_tolerance`], |y| <= 1 here) plus the
/// reference's own; the TT flow is contracting in alpha and neutral in the phase, so local
/// errors add at most linearly.
#[test]
fn adaptive_verner_pairs_agree_with_dop853() {
    let model = tt_model();
    let y0 = [0.325, 0.0];
    let stops: Vec<f64> = (1..=10).map(|k| k as f64 * 10.0).collect();
    let reference = Explicit::new(Pair::Dop853, 1e-13, 1e-15)
        .integrate(&model, 0.0, y0, &stops)
        .unwrap();
    let ref_budget = reference.stats.accumulated_tolerance(1e-13, 1e-15, 1.0);
    for pair in [Pair::Verner7, Pair::Verner9] {
        let (rtol, atol) = (1e-10, 1e-12);
        let sol = Explicit::new(pair, rtol, atol)
            .integrate(&model, 0.0, y0, &stops)
            .unwrap();
        assert_eq!(sol.t, stops);
        let budget = sol.stats.accumulated_tolerance(rtol, atol, 1.0) + ref_budget;
        let dev = sol
            .y
            .iter()
            .zip(&reference.y)
            .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
            .fold(0.0, f64::max);
        eprintln!(
            "{}: max deviation {dev:e} (budget {budget:e}), {} steps, {} rejected, {} RHS",
            pair.name(),
            sol.stats.steps,
            sol.stats.rejected,
            sol.stats.rhs_evals
        );
        assert!(
            dev <= budget,
            "{}: deviation {dev:e} > {budget:e}",
            pair.name()
        );
    }
}
