//! Integration tests of the general-V* ellipsoid geometry (issue 7) through the public API:
//! the report `vesicle geometry` prints, the shape functions behind the `ShapeFunctions`
//! trait over the whole supported range of `V*`, and the deformable KS model driven by them.

use approx::{abs_diff_eq, assert_abs_diff_eq};
use proptest::prelude::*;
use vesicle_ks::model::geometry::{
    geometry_report, EllipsoidFamily, GeometryError, ShapeFamily, MAX_REDUCED_VOLUME,
    MIN_REDUCED_VOLUME,
};
use vesicle_ks::model::shape::{rest_shape_root, ShapeFunctions};
use vesicle_ks::model::{tumbling_factor, Deformable, ShearProtocol, VectorField, Viscosities};

#[test]
fn report_has_every_field_of_the_cli_json() {
    let report = geometry_report(0.85, Some(0.2)).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    for key in [
        "alpha_max",
        "alpha_rest",
        "jeffery_b",
        "theta_tt_eta1",
        "axes",
        "f2",
        "f3",
        "bending_energy_over_kappa",
        "restoring_force",
    ] {
        assert!(
            json.get(key).is_some_and(|v| !v.is_null()),
            "missing {key}: {json}"
        );
    }
    let axes = report.axes.unwrap();
    assert_abs_diff_eq!(axes[0] * axes[1] * axes[2], 1.0, epsilon = 1e-14);
    assert_abs_diff_eq!(
        (axes[0] - axes[1]) / (axes[0] + axes[1]),
        0.2,
        epsilon = 1e-12
    );
    // below the rest shape the restoring force pushes towards it
    assert!(report.restoring_force.unwrap() > 0.0);
    // without alpha only the family's numbers are printed
    let json = serde_json::to_value(geometry_report(0.85, None).unwrap()).unwrap();
    assert!(json.get("axes").is_none() && json.get("alpha_rest").is_some());
}

#[test]
fn errors_name_the_bad_value() {
    let err = geometry_report(0.55, None).unwrap_err();
    assert!(matches!(err, GeometryError::ReducedVolumeOutOfRange { .. }));
    let msg = err.to_string();
    assert!(
        msg.contains("reduced_volume") && msg.contains("0.55"),
        "{msg}"
    );
    assert!(EllipsoidFamily::new(f64::NAN).is_err());
    let err = geometry_report(0.9, Some(0.4)).unwrap_err();
    assert!(err.to_string().contains("alpha = 0.4"), "{err}");
}

#[test]
fn end_points_of_the_supported_range_work() {
    for v in [MIN_REDUCED_VOLUME, MAX_REDUCED_VOLUME] {
        let shape = EllipsoidFamily::cached(v).unwrap();
        assert!(shape.alpha_max() > shape.alpha_rest() && shape.alpha_rest() > 0.0);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Over the supported range of V*: alpha_max > alpha_rest > 0; S > 0 below the rest
    /// shape and < 0 above it; f2 increasing and smooth (its slope agrees with a central
    /// difference to the 1e-6 the difference itself can resolve); the interpolated zero of
    /// S is the prolate spheroid; the interpolant agrees with direct evaluation.
    #[test]
    fn shape_functions_over_the_range(v in MIN_REDUCED_VOLUME..=MAX_REDUCED_VOLUME, frac in 0.02f64..0.98) {
        let shape = EllipsoidFamily::new(v).unwrap();
        let dynamic: &dyn ShapeFunctions = &shape;
        let (am, ar) = (dynamic.alpha_max(), dynamic.alpha_rest());
        prop_assert!(am > ar && ar > 0.0, "alpha_max {am}, alpha_rest {ar}");
        let n = 200;
        let mut last_f2 = 0.0;
        for i in 1..n {
            let a = am * i as f64 / n as f64;
            let s = dynamic.restoring_force(a).value;
            if a < ar * (1.0 - 1e-6) {
                prop_assert!(s > 0.0, "S({a}) = {s} below the rest shape {ar}");
            } else if a > ar * (1.0 + 1e-6) {
                prop_assert!(s < 0.0, "S({a}) = {s} above the rest shape {ar}");
            }
            let f = dynamic.f2(a);
            prop_assert!(f.value > last_f2 && f.slope > 0.0, "f2 not increasing at {a}");
            last_f2 = f.value;
        }
        let a = am * frac;
        let h = 1e-6 * a.min(am - a);
        let f = dynamic.f2(a);
        let fd = (dynamic.f2(a + h).value - dynamic.f2(a - h).value) / (2.0 * h);
        prop_assert!(abs_diff_eq!(f.slope, fd, epsilon = 1e-6 * (1.0 + fd.abs())), "f2' {} vs {fd}", f.slope);
        prop_assert!(abs_diff_eq!(rest_shape_root(dynamic), ar, epsilon = 1e-11));
        let direct = ShapeFamily::new(v).unwrap().at_alpha(a).unwrap();
        let s = dynamic.restoring_force(a).value;
        prop_assert!(abs_diff_eq!(s, direct.restoring_force, epsilon = 1e-10 * (1.0 + direct.restoring_force.abs())));
        prop_assert!(abs_diff_eq!(f.value, direct.f2, epsilon = 1e-12));
    }
}

/// The deformable model with the computed shape functions at V* = 0.85 and no shear: from
/// a near-spherical and from a near-maximal start, RK4 relaxes alpha to the prolate rest
/// shape (the restoring force alone; theta does not move at zero shear).
#[test]
fn deformable_model_relaxes_to_the_computed_rest_shape() {
    let shape = EllipsoidFamily::cached(0.85).unwrap();
    let rest = shape.alpha_rest();
    let top = shape.alpha_max();
    let model = Deformable::new(
        shape,
        Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        },
        ShearProtocol::steady(0.0),
    );
    for start in [0.05, top - 0.005] {
        let mut y = [start, 0.1];
        let (dt, steps) = (2e-3, 40_000);
        for k in 0..steps {
            let t = k as f64 * dt;
            let k1 = model.rhs(t, &y);
            let y2 = [y[0] + 0.5 * dt * k1[0], y[1] + 0.5 * dt * k1[1]];
            let k2 = model.rhs(t + 0.5 * dt, &y2);
            let y3 = [y[0] + 0.5 * dt * k2[0], y[1] + 0.5 * dt * k2[1]];
            let k3 = model.rhs(t + 0.5 * dt, &y3);
            let y4 = [y[0] + dt * k3[0], y[1] + dt * k3[1]];
            let k4 = model.rhs(t + dt, &y4);
            for i in 0..2 {
                y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            assert!(
                model.domain_violation(&y).is_none(),
                "left the domain at t = {t}: {y:?}"
            );
        }
        assert!(
            abs_diff_eq!(y[0], rest, epsilon = 1e-8),
            "from {start}: alpha = {} vs rest {rest}",
            y[0]
        );
        assert_eq!(y[1], 0.1);
    }
}

/// Membrane viscosity enters Eq. (4) only through `f2 (eta_in - 1) + f2 f3 eta_mb`, so
/// `B(eta_in, eta_mb) = B(eta_in + f3(alpha) eta_mb, 0)` at every alpha (the two sides differ
/// by the rounding of one product, ~1e-15), with the slope including `df3/dalpha`
/// (checked against a central difference, error O(h^2) ~ 1e-10 for h = 1e-6 plus rounding
/// eps/h ~ 1e-10); and a very viscous membrane freezes the tank-treading like a very viscous
/// interior: `B -> f0 f1` (Jeffery) from above, with the remainder `f0/(f1 D)`,
/// `D = 1 + f2 f3 eta_mb > f2 f3 eta_mb` at `eta_in = 1`.
#[test]
fn membrane_viscosity_acts_as_an_interior_viscosity_weighted_by_f3() {
    for v_star in [0.85, 0.95] {
        let shape = EllipsoidFamily::cached(v_star).unwrap();
        for frac in [0.2, 0.5, 0.9, 0.99] {
            let alpha = frac * shape.alpha_max();
            let f3 = shape.f3(alpha).expect("the ellipsoid family has f3").value;
            assert!(f3 > 0.0 && f3.is_finite(), "f3({alpha}) = {f3}");
            for (eta_in, eta_mb) in [(1.0, 0.5), (2.0, 3.0), (0.2, 10.0)] {
                let with = tumbling_factor(&shape, Viscosities { eta_in, eta_mb }, alpha);
                let folded = tumbling_factor(
                    &shape,
                    Viscosities {
                        eta_in: eta_in + f3 * eta_mb,
                        eta_mb: 0.0,
                    },
                    alpha,
                );
                assert!(
                    abs_diff_eq!(with.value, folded.value, epsilon = 1e-13),
                    "{with:?} vs {folded:?}"
                );
                let h = 1e-6;
                let b = |a: f64| tumbling_factor(&shape, Viscosities { eta_in, eta_mb }, a).value;
                let fd = (b(alpha + h) - b(alpha - h)) / (2.0 * h);
                assert!(
                    abs_diff_eq!(with.slope, fd, epsilon = 1e-7 * (1.0 + fd.abs())),
                    "dB/dalpha at {alpha}: {} vs {fd}",
                    with.slope
                );
            }
            let stiff = tumbling_factor(
                &shape,
                Viscosities {
                    eta_in: 1.0,
                    eta_mb: 1e6,
                },
                alpha,
            );
            let f0 = (1.0 - alpha * alpha) / (1.0 + alpha * alpha);
            let f1 = 2.0 * alpha / (1.0 - alpha * alpha);
            let f2 = shape.f2(alpha).value;
            let excess = stiff.value - f0 * f1;
            assert!(
                excess > 0.0 && excess < f0 / (f1 * f2 * f3 * 1e6),
                "{} vs {}",
                stiff.value,
                f0 * f1
            );
        }
    }
}
