//! Lebedev's control parameters `S`, `Lambda` (`vesicle_ks::model::quasi_spherical`) against
//! the paper's printed conversions and their own algebra.
//!
//! The perturbation theories' equations of motion are not implemented (their source could not
//! be established, see the module's documentation), so no limit of those theories is tested
//! here; these tests pin the mapping the paper uses to draw Fig. 2a.

use approx::{abs_diff_eq, assert_abs_diff_eq};
use std::f64::consts::PI;
use vesicle_ks::error::SceneError;
use vesicle_ks::model::quasi_spherical::{
    excess_area, reduced_volume_of_excess_area, LebedevParameters,
};
use vesicle_ks::model::Viscosities;

fn visc(eta_in: f64, eta_mb: f64) -> Viscosities {
    Viscosities { eta_in, eta_mb }
}

/// The paper's printed pairs (Sec. III): `0.2 <= Delta_S <= 2.2 (0.98 >= V* >= 0.79)` and
/// `V* >= 0.82 (Delta_S <= 1.8)`. Budget: the paper prints V* to two decimals, so each must
/// round to the printed value, |V* - printed| <= 0.005 (the conversion itself is exact to
/// round-off, ~1e-15).
#[test]
fn excess_area_matches_the_papers_printed_conversions() {
    for (delta, printed) in [(0.2, 0.98), (2.2, 0.79), (1.8, 0.82)] {
        let v = reduced_volume_of_excess_area(delta);
        assert!(
            abs_diff_eq!(v, printed, epsilon = 0.005),
            "Delta_S = {delta}: V* = {v}, printed {printed}"
        );
    }
}

/// `excess_area` and its inverse compose to the identity. Budget: a few correctly rounded
/// operations (~1e-16 each) amplified by the condition number of `x^(2/3) - 1` at
/// `x = 1/V*`, `4 pi x^(2/3)/Delta_S <= 4 pi (1 + 5/(4 pi))/0.1 ~ 176` for `Delta_S` in
/// [0.1, 5]: relative error below ~2e-13; 1e-12 is asserted.
#[test]
fn excess_area_inverts() {
    for k in 0..=49 {
        let delta = 0.1 + 0.1 * k as f64;
        let back = excess_area(reduced_volume_of_excess_area(delta));
        assert!(
            abs_diff_eq!(back, delta, epsilon = 1e-12 * delta),
            "{delta} -> {back}"
        );
    }
    // and the sphere has none
    assert_eq!(excess_area(1.0), 0.0);
}

/// `Lambda` depends on the viscosities only through `23 eta_in + 16 eta_mb` (paper, Sec. III,
/// the combination of A0 and A1 in Eq. (5)): adding 16 d to eta_in or 23 d to eta_mb gives
/// the same Lambda, and at eta_in = 1, eta_mb = 0 it is `sqrt(3 Delta_S/10 pi) 55/24`.
/// Budget: round-off of ~10 operations on numbers of order 1-100, 1e-13 relative.
#[test]
fn lambda_combines_the_viscosities_as_printed() {
    for v_star in [0.8, 0.85, 0.9, 0.95, 0.99] {
        let d = excess_area(v_star);
        for (ei, em) in [(1.0, 0.0), (5.3, 0.0), (1.0, 2.9), (10.0, 10.0)] {
            let a = LebedevParameters::lambda(d, visc(ei + 16.0 * 0.25, em));
            let b = LebedevParameters::lambda(d, visc(ei, em + 23.0 * 0.25));
            assert!(
                abs_diff_eq!(a, b, epsilon = 1e-13 * a),
                "V* {v_star}: {a} vs {b}"
            );
        }
        let l1 = LebedevParameters::lambda(d, visc(1.0, 0.0));
        let want = (3.0 * d / (10.0 * PI)).sqrt() * 55.0 / 24.0;
        assert_abs_diff_eq!(l1, want, epsilon = 1e-13 * want);
    }
}

/// `S` is linear in the shear rate and `shear_rate_of` is its inverse; in the KS time unit
/// `S = (7 pi/(3 sqrt 3)) gamma* V*/Delta_S`. Budget: round-off, 1e-13 relative.
#[test]
fn s_and_shear_rate_invert() {
    for v_star in [0.8, 0.9, 0.95] {
        for s in [0.1, 3f64.sqrt(), 10.0, 20.0] {
            let g = LebedevParameters::shear_rate_of(s, v_star);
            let p = LebedevParameters::new(v_star, visc(1.0, 0.0), g).unwrap();
            assert!(
                abs_diff_eq!(p.s, s, epsilon = 1e-13 * s),
                "V* {v_star}, S {s}: {}",
                p.s
            );
            let direct = 7.0 * PI / (3.0 * 3f64.sqrt()) * g * v_star / excess_area(v_star);
            assert_abs_diff_eq!(p.s, direct, epsilon = 1e-13 * s);
        }
    }
}

/// Bad input is an error naming the field and its allowed range, never a NaN.
#[test]
fn bad_input_names_the_field_and_range() {
    let msg = |r: Result<LebedevParameters, SceneError>| r.unwrap_err().to_string();
    for v_star in [1.0, 0.0, -0.5, 1.5, f64::NAN] {
        let m = msg(LebedevParameters::new(v_star, visc(1.0, 0.0), 1.0));
        assert!(
            m.contains("reduced_volume") && m.contains("0 < reduced_volume < 1"),
            "{m}"
        );
    }
    let m = msg(LebedevParameters::new(0.9, visc(-1.0, 0.0), 1.0));
    assert!(
        m.contains("vesicle.eta_in") && m.contains("0 < eta_in <= 1e6"),
        "{m}"
    );
    let m = msg(LebedevParameters::new(0.9, visc(1.0, -1.0), 1.0));
    assert!(
        m.contains("vesicle.eta_mb") && m.contains("0 <= eta_mb <= 1e6"),
        "{m}"
    );
    for g in [-1.0, f64::NAN, f64::INFINITY] {
        let m = msg(LebedevParameters::new(0.9, visc(1.0, 0.0), g));
        assert!(m.contains("`shear`") && m.contains("0 <= shear"), "{m}");
    }
}
