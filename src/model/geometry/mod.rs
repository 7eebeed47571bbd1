//! The ellipsoid geometry of the generalized Keller–Skalak model for any reduced volume
//! `V* = (R_V/R_S)³` in `[0.6, 0.99]`: the shape family, the integrals along it, and the
//! shape functions `S(alpha)`, `f2(alpha)` that the paper (Noguchi 2010, Sec. II) computes
//! from the ellipsoid and fits only at `V* = 0.9`.
//!
//! * [`carlson`]: Carlson's `R_F`, `R_D`, `R_C`, `R_G` by duplication (Carlson 1995);
//! * [`ellipsoid`]: area (`R_G`), `g` (divided difference of `R_D`) and
//!   `f2 = 0.5 g (α1² + α2²)` of one ellipsoid (Keller & Skalak 1982);
//! * [`bending`]: `F/κ = 1/2 ∫ (C1 + C2)² dA` and the area by an exponentially convergent
//!   product quadrature on the sphere, with analytic gradients;
//! * [`family`]: the ellipsoids of one `V*` along the arc oblate → prolate → fold, the fold
//!   `alpha_max`, the rest shape, `S = -(1/κ) dF/dalpha` — and why `S` diverges like
//!   `1/√(alpha_max - alpha)`;
//! * [`membrane`]: the membrane-viscosity factor `f3 = 0.5 E_s R_S/(f1² V)` (its
//!   derivation from the KS dissipation, sphere limit 1.2);
//! * [`functions`]: [`EllipsoidFamily`], the [`ShapeFunctions`](crate::model::shape::ShapeFunctions)
//!   implementation (Chebyshev tables in `u = √(alpha_max - alpha)`, process-wide cache);
//! * [`geometry_report`]: the numbers `vesicle geometry` prints.
//!
//! ## What the computation establishes
//! At fixed `V*` (`a1 a2 a3 = 1`, area `4π V*^{-2/3}`) the ellipsoids form a closed curve
//! in the plane of log-axes with six-fold symmetry; [`family`] parametrises it by a polar
//! angle `ψ`. Along `ψ ∈ [0, ψ_f]`, `alpha_D = (a1 - a2)/(a1 + a2)` rises monotonically
//! from 0 at the oblate `a1 = a2 > a3`, passes the prolate `a2 = a3` (`ψ = π/3`, the
//! minimum of `F`, `S = 0`) and reaches its maximum `alpha_max` at a fold `ψ_f` before the
//! second oblate point `a1 = a3 > a2`. At the fold `dalpha_D/dψ = 0` while `dF/dψ > 0`, so
//! `S = -(dF/dψ)/(dalpha_D/dψ) ≈ -K/√(alpha_max - alpha_D)`; the tests check that
//! `√(alpha_max - alpha) S` tends to a finite negative limit `-K` (K = 1.637 at V* = 0.9,
//! against the fit's 1.7). `S > 0` below the rest shape and `S < 0` above it. Measured:
//!
//! | V*   | alpha_max | alpha_rest | K (fold) | F/κ oblate, rest, fold |
//! |------|-----------|------------|----------|------------------------|
//! | 0.60 | 0.718485  | 0.692000   | 18.66    | 78.35, 63.51, 66.71    |
//! | 0.70 | 0.622031  | 0.590711   | 9.814    | 55.47, 48.06, 49.92    |
//! | 0.80 | 0.506246  | 0.472488   | 4.705    | 41.04, 37.82, 38.77    |
//! | 0.85 | 0.437340  | 0.403940   | 2.975    | 35.81, 33.92, 34.53    |
//! | 0.90 | 0.356040  | 0.324821   | 1.637    | 31.53, 30.59, 30.93    |
//! | 0.95 | 0.250920  | 0.225323   | 0.6333   | 28.01, 27.71, 27.82    |
//! | 0.99 | 0.111888  | 0.098440   | 0.0796   | 25.66, 25.63, 25.64    |
//!
//! ## Accuracy (measured; the tests pin each)
//! `R_F`, `R_D`, `R_G`: ≤ 4e-16 relative on Carlson's test values and `K(k)`, `E(k)`.
//! `g`: ≤ 1e-14 relative against direct quadrature, including `a1 = a2`. Bending energy:
//! sphere `8π` to 1e-15; spheroids against an independent 1-D integral to 2.5e-15; the
//! quadrature error falls like `e^{-0.63 n}` on the most elongated shape (n nodes per
//! direction; 64 used). `S` from analytic derivatives agrees with a 7-point finite
//! difference to 1e-9 (the difference's own error). Interpolated `S`: ≤ 1e-12 relative
//! (≤ 3.3e-12 of its scale near its zero); `f2`: ≤ 3.5e-14 (see [`functions`]).
//!
//! ## The paper's V* = 0.9 fits
//! [`EllipsoidFamily`] at 0.9 against [`PaperFitV09`](crate::model::shape::PaperFitV09)
//! (test `comparison_with_the_paper_fits_v09`): `alpha_max` 0.356040 vs 0.356,
//! `alpha_rest` 0.324821 vs 0.324828; `f2` within 1.5e-3 (0.34 %) everywhere; `S` within
//! 1.23 in absolute value on (0, 0.35], relative differences up to 11 % (3 % at small
//! `alpha`, 8–11 % on 0.30–0.35, where the fit is weaker), and the fold coefficient 1.637
//! against the fit's 1.7. The paper calls its fits approximations; these are the sizes.
//!
//! References: B. C. Carlson, Numer. Algorithms 10, 13 (1995); S. R. Keller and R. Skalak,
//! J. Fluid Mech. 120, 27 (1982); H. Noguchi, "Dynamics of fluid vesicles in oscillatory
//! shear flow" (2010), `paper/noguchi-2010-oscillatory-shear.tex`, Sec. II.

pub mod bending;
pub mod carlson;
pub mod ellipsoid;
pub mod family;
pub mod functions;
pub mod interp;
pub mod membrane;

pub use family::{FamilyPoint, ShapeFamily, MAX_REDUCED_VOLUME, MIN_REDUCED_VOLUME};
pub use functions::EllipsoidFamily;

/// Why a geometry computation failed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum GeometryError {
    /// The reduced volume is outside the supported range.
    ReducedVolumeOutOfRange {
        /// The value asked for.
        reduced_volume: f64,
        /// Smallest supported value.
        min: f64,
        /// Largest supported value.
        max: f64,
    },
    /// A Taylor deformation outside the family (`[0, alpha_max]`, or `[0, alpha_max)`
    /// where the quantity diverges at the fold).
    AlphaOutOfRange {
        /// The value asked for.
        alpha: f64,
        /// `alpha_max` of the family.
        alpha_max: f64,
    },
    /// An internal root search failed (not expected inside the supported range).
    NoConvergence {
        /// What was being computed.
        what: &'static str,
        /// The family's reduced volume.
        reduced_volume: f64,
    },
}

impl std::fmt::Display for GeometryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::ReducedVolumeOutOfRange { reduced_volume, min, max } => write!(
                f,
                "reduced_volume = {reduced_volume} is outside the supported range [{min}, {max}]"
            ),
            Self::AlphaOutOfRange { alpha, alpha_max } => write!(
                f,
                "alpha = {alpha} is outside the shape family 0 <= alpha < alpha_max = {alpha_max}"
            ),
            Self::NoConvergence { what, reduced_volume } => write!(
                f,
                "the ellipsoid geometry did not converge ({what}) at reduced_volume = {reduced_volume}"
            ),
        }
    }
}

impl std::error::Error for GeometryError {}

/// What `vesicle geometry --v-star V [--alpha A]` reports (issue 7, item 6).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GeometryReport {
    /// `V*`.
    pub reduced_volume: f64,
    /// Largest Taylor deformation on the family (the fold).
    pub alpha_max: f64,
    /// The rest shape (prolate spheroid, zero of `S`).
    pub alpha_rest: f64,
    /// Jeffery's `B = f0 f1 = 2a/(1 + a²)` at `alpha_rest` (solid ellipsoid).
    pub jeffery_b: f64,
    /// Tank-treading angle `0.5 arccos(1/B)` at `alpha_rest` and `eta_in = 1`, where
    /// `B = f0 (f1 + 1/f1) = (1 + a²)/(2a)` (Eq. 4 with `f2 (eta - 1) = 0`).
    pub theta_tt_eta1: f64,
    /// The Taylor deformation asked for, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// Semi-axes `[a1, a2, a3]` with `a1 a2 a3 = 1` at `alpha`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axes: Option<[f64; 3]>,
    /// `f2` at `alpha`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f2: Option<f64>,
    /// The membrane-viscosity factor `f3 = 0.5 E_s R_S/(f1² V)` at `alpha` ([`membrane`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub f3: Option<f64>,
    /// `F/κ` at `alpha`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bending_energy_over_kappa: Option<f64>,
    /// `S = -(1/κ) dF/dalpha` at `alpha`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub restoring_force: Option<f64>,
}

/// The geometry of the family at `v_star` and, if `alpha` is given
/// (`0 <= alpha < alpha_max`), of that shape, by direct evaluation (no interpolation).
///
/// Errors: [`GeometryError::ReducedVolumeOutOfRange`] outside `[0.6, 0.99]`,
/// [`GeometryError::AlphaOutOfRange`] for `alpha` outside `[0, alpha_max)` or NaN.
pub fn geometry_report(v_star: f64, alpha: Option<f64>) -> Result<GeometryReport, GeometryError> {
    let family = ShapeFamily::new(v_star)?;
    let a0 = family.alpha_rest();
    let f0 = (1.0 - a0 * a0) / (1.0 + a0 * a0);
    let f1 = 2.0 * a0 / (1.0 - a0 * a0);
    let b_eta1 = f0 * (f1 + 1.0 / f1);
    let mut report = GeometryReport {
        reduced_volume: v_star,
        alpha_max: family.alpha_max(),
        alpha_rest: a0,
        jeffery_b: f0 * f1,
        theta_tt_eta1: 0.5 * (1.0 / b_eta1).acos(),
        alpha,
        axes: None,
        f2: None,
        f3: None,
        bending_energy_over_kappa: None,
        restoring_force: None,
    };
    if let Some(alpha) = alpha {
        if !(0.0..family.alpha_max()).contains(&alpha) {
            return Err(GeometryError::AlphaOutOfRange {
                alpha,
                alpha_max: family.alpha_max(),
            });
        }
        let point = family.at_alpha(alpha)?;
        report.axes = Some(point.axes);
        report.f2 = Some(point.f2);
        report.f3 = Some(membrane::f3(point.axes));
        report.bending_energy_over_kappa = Some(point.bending_energy);
        // S(0) = 0 exactly by symmetry; the quotient there is 0/0-prone.
        report.restoring_force = Some(if alpha == 0.0 {
            0.0
        } else {
            point.restoring_force
        });
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::shape::{PaperFitV09, ShapeFunctions};
    use std::f64::consts::PI;

    /// MODEL.md checks at V* = 0.9: alpha_0 = 0.32483 (we get 0.324821; MODEL.md's
    /// 0.32482 for the prolate spheroid), Jeffery B = 0.588, theta_0 = 0.150 pi at eta = 1.
    #[test]
    fn report_at_v09() {
        let r = geometry_report(0.9, None).unwrap();
        assert!((r.alpha_rest - 0.32482).abs() < 1e-5, "{}", r.alpha_rest);
        assert!((r.jeffery_b - 0.588).abs() < 5e-4, "{}", r.jeffery_b);
        assert!(
            (r.theta_tt_eta1 / PI - 0.150).abs() < 5e-4,
            "{}",
            r.theta_tt_eta1 / PI
        );
        assert!((r.alpha_max - 0.356).abs() < 5e-4, "{}", r.alpha_max);
        assert!(r.axes.is_none() && r.restoring_force.is_none());

        let r = geometry_report(0.9, Some(r.alpha_rest)).unwrap();
        let axes = r.axes.unwrap();
        assert!((axes[0] / axes[1] - 1.9622).abs() < 5e-5);
        assert!((axes[1] - axes[2]).abs() < 1e-12);
        assert!((r.f2.unwrap() - 0.39863).abs() < 5e-6);
        assert!(r.restoring_force.unwrap().abs() < 1e-10);
        // the rest shape is a prolate spheroid: F against the independent 1-D integral
        let f = r.bending_energy_over_kappa.unwrap();
        let want = bending::spheroid_bending_1d(axes[1], axes[0]);
        assert!(((f - want) / want).abs() < 5e-15, "{f} vs {want}");

        let r0 = geometry_report(0.9, Some(0.0)).unwrap();
        let ax = r0.axes.unwrap();
        assert!((ax[0] - ax[1]).abs() < 1e-15 && r0.restoring_force == Some(0.0));
    }

    #[test]
    fn report_rejects_bad_input() {
        let e = geometry_report(0.3, None).unwrap_err();
        assert!(matches!(e, GeometryError::ReducedVolumeOutOfRange { .. }));
        assert!(e.to_string().contains("reduced_volume = 0.3"), "{e}");
        let am = geometry_report(0.9, None).unwrap().alpha_max;
        for a in [am, 0.5, -0.01, f64::NAN] {
            let e = geometry_report(0.9, Some(a)).unwrap_err();
            assert!(matches!(e, GeometryError::AlphaOutOfRange { .. }), "{a}");
        }
    }

    /// Issue 7, item 5: the computed V* = 0.9 functions against the paper's fits
    /// (`cargo test comparison_with_the_paper_fits -- --nocapture` prints the numbers).
    ///
    /// Measured: alpha_max 0.356040 vs 0.356 (Δ 4.0e-5); alpha_rest 0.324821 vs 0.324828
    /// (Δ 7e-6); f2: max |Δ| 1.5e-3 (0.34 %) on (0, 0.356), largest near the fold;
    /// S: max |Δ| 1.23 on (0, 0.35], max |ΔS|/|S| 11 % on (0, 0.35] away from the zero
    /// (|alpha - alpha_rest| > 0.005; the fit is 3 % low at small alpha and 8-11 % low in
    /// magnitude on 0.30-0.35); the fold coefficient K of `S ≈ -K/√(alpha_max - alpha)` is
    /// 1.637 against the fit's 1.7 (3.7 %). Bounds: the measured values with ~30 % margin.
    #[test]
    fn comparison_with_the_paper_fits_v09() {
        let ours = EllipsoidFamily::new(0.9).unwrap();
        let fit = PaperFitV09;
        let (am, ar) = (ours.alpha_max(), ours.alpha_rest());
        println!(
            "alpha_max: ours {am:.6} fit {:.6}; alpha_rest: ours {ar:.6} fit {:.6}",
            fit.alpha_max(),
            fit.alpha_rest()
        );
        let top = am.min(fit.alpha_max());
        let (mut f2_abs, mut f2_rel, mut s_abs, mut s_rel) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let n = 4000;
        for i in 1..n {
            let a = top * i as f64 / n as f64;
            let (fo, ff) = (ours.f2(a).value, fit.f2(a).value);
            f2_abs = f2_abs.max((fo - ff).abs());
            f2_rel = f2_rel.max(((fo - ff) / fo).abs());
            if a <= 0.35 {
                let (so, sf) = (ours.restoring_force(a).value, fit.restoring_force(a).value);
                s_abs = s_abs.max((so - sf).abs());
                if (a - ar).abs() > 0.005 {
                    s_rel = s_rel.max(((so - sf) / so).abs());
                }
            }
        }
        let fam = ours.family();
        let near = fam.at_alpha(am * (1.0 - 1e-10)).unwrap();
        let k = -(am - near.alpha).sqrt() * near.restoring_force;
        println!("f2: max |diff| {f2_abs:.3e}, max rel {f2_rel:.3e} on (0, {top:.4})");
        println!("S on (0, 0.35]: max |diff| {s_abs:.3e}, max rel {s_rel:.3e} (|alpha - alpha_rest| > 0.005)");
        println!("fold: K = {k:.4} (fit 1.7)");
        assert!((am - fit.alpha_max()).abs() < 6e-5);
        assert!((ar - fit.alpha_rest()).abs() < 1e-5);
        assert!(f2_abs < 2e-3 && f2_rel < 4.5e-3, "f2 {f2_abs:e} {f2_rel:e}");
        assert!(s_abs < 1.6, "S abs {s_abs:e}");
        assert!(s_rel < 0.14, "S rel {s_rel:e}");
        assert!((k / 1.7 - 1.0).abs() < 0.05, "K = {k}");
    }
}
