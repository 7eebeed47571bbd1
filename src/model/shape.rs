//! Shape functions of the generalized KS model: the bending restoring force
//! `S(alpha) = -(1/kappa) dF/d alpha`, the dissipation factor `f2(alpha)`, and the
//! membrane-viscosity factor `f3(alpha)`, for one reduced volume `V*`.
//!
//! The equations of motion ([`super::Deformable`]) only see this trait, so the general-V*
//! ellipsoid geometry can replace the paper's V* = 0.9 fits without touching them.

use super::lanes::{self, Lanes, Real};
use std::fmt::Debug;

/// A value and its derivative with respect to `alpha`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WithSlope {
    /// The value.
    pub value: f64,
    /// Its derivative d/d alpha.
    pub slope: f64,
}

/// The shape-dependent inputs of paper Eqs. (2)-(4) at one reduced volume.
pub trait ShapeFunctions: Debug + Send + Sync {
    /// Short name for reports (for example `paper-fit-v0.9`).
    fn name(&self) -> String;
    /// The reduced volume `V* = (R_V/R_S)^3` these functions describe.
    fn reduced_volume(&self) -> f64;
    /// The largest Taylor deformation on the shape family, `alpha_max(V*)`.
    fn alpha_max(&self) -> f64;
    /// The rest shape `alpha_0`, the zero of `S` (the prolate spheroid).
    fn alpha_rest(&self) -> f64;
    /// `S(alpha) = -(1/kappa) dF/d alpha` and `dS/d alpha`, for `0 < alpha < alpha_max`.
    fn restoring_force(&self, alpha: f64) -> WithSlope;
    /// `f2(alpha) = 0.5 g (alpha_1^2 + alpha_2^2)` and its derivative.
    fn f2(&self, alpha: f64) -> WithSlope;
    /// `f2(alpha)` alone (the right-hand side needs no slope); an implementation may skip
    /// terms that cannot change the rounded value.
    #[inline(always)]
    fn f2_value(&self, alpha: f64) -> f64 {
        self.f2(alpha).value
    }
    /// [`ShapeFunctions::f2_value`] in every lane, bit for bit (the default: lane by lane).
    #[inline(always)]
    fn f2_value_lanes(&self, alpha: Lanes) -> Lanes {
        alpha.map(|a| self.f2_value(a))
    }
    /// `(S, dS/d alpha)` ([`ShapeFunctions::restoring_force`]) in every lane, bit for bit
    /// (the default: lane by lane).
    #[inline(always)]
    fn restoring_force_lanes(&self, alpha: Lanes) -> (Lanes, Lanes) {
        lane_by_lane(alpha, |a| self.restoring_force(a))
    }
    /// `(f2, df2/d alpha)` ([`ShapeFunctions::f2`]) in every lane, bit for bit (the default:
    /// lane by lane).
    #[inline(always)]
    fn f2_lanes(&self, alpha: Lanes) -> (Lanes, Lanes) {
        lane_by_lane(alpha, |a| self.f2(a))
    }
    /// `f3(alpha) = 0.5 E_s R_0 / (f1^2 V)` and its derivative, or `None` where this
    /// implementation has no membrane-viscosity factor (then `eta_mb` must be 0).
    fn f3(&self, alpha: f64) -> Option<WithSlope>;
}

/// `(value, slope)` of `f` in every lane, one lane after another.
#[inline(always)]
pub(crate) fn lane_by_lane(alpha: Lanes, f: impl Fn(f64) -> WithSlope) -> (Lanes, Lanes) {
    let (mut value, mut slope) = (alpha, alpha);
    for l in 0..lanes::LANES {
        let w = f(alpha.0[l]);
        (value.0[l], slope.0[l]) = (w.value, w.slope);
    }
    (value, slope)
}

/// The paper's fit functions for `V* = 0.9`, `eta_mb = 0` (Sec. II), with the sign of
/// MODEL.md: `S = 30 a - 820 a^5 - 1.7/sqrt(a_max - a) + 1.7/sqrt(a_max)`,
/// `f2 = 0.3185 + 0.6 a^2 + 14 a^6 + exp(124 (a - 0.39))`, `a_max = 0.356`.
#[derive(Debug, Clone, Copy, Default)]
pub struct PaperFitV09;

impl PaperFitV09 {
    /// `alpha_max` of the fit.
    pub const ALPHA_MAX: f64 = 0.356;
    /// The only reduced volume the fit describes.
    pub const REDUCED_VOLUME: f64 = 0.9;
}

impl PaperFitV09 {
    /// `(S, dS/d alpha)` on one `f64` or on lanes (the same operations, so the same bits).
    #[inline(always)]
    fn restoring_force_on<T: Real>(alpha: T) -> (T, T) {
        let c = T::from;
        let gap = c(Self::ALPHA_MAX) - alpha;
        let inv_sqrt_gap = c(1.0) / gap.sqrt();
        let a2 = alpha * alpha;
        let a4 = a2 * a2;
        // 1.7 / sqrt(0.356), folded at compile time is not possible for sqrt; this is cheap.
        let wall0 = c(1.7 / Self::ALPHA_MAX.sqrt());
        (
            c(30.0) * alpha - c(820.0) * a4 * alpha - c(1.7) * inv_sqrt_gap + wall0,
            c(30.0) - c(4100.0) * a4 - c(0.85) * inv_sqrt_gap / gap,
        )
    }

    /// `(f2, df2/d alpha)` on one `f64` or on lanes (libm's `exp` in every lane).
    #[inline(always)]
    fn f2_on<T: Real>(alpha: T) -> (T, T) {
        let c = T::from;
        let a2 = alpha * alpha;
        let a5 = a2 * a2 * alpha;
        let e = (c(124.0) * (alpha - c(0.39))).exp();
        (
            c(0.3185) + c(0.6) * a2 + c(14.0) * a5 * alpha + e,
            c(1.2) * alpha + c(84.0) * a5 + c(124.0) * e,
        )
    }
}

impl ShapeFunctions for PaperFitV09 {
    fn name(&self) -> String {
        "paper-fit-v0.9".into()
    }
    fn reduced_volume(&self) -> f64 {
        Self::REDUCED_VOLUME
    }
    fn alpha_max(&self) -> f64 {
        Self::ALPHA_MAX
    }
    fn alpha_rest(&self) -> f64 {
        rest_shape_root(self)
    }
    #[inline(always)]
    fn restoring_force(&self, alpha: f64) -> WithSlope {
        let (value, slope) = Self::restoring_force_on(alpha);
        WithSlope { value, slope }
    }
    #[inline(always)]
    fn restoring_force_lanes(&self, alpha: Lanes) -> (Lanes, Lanes) {
        Self::restoring_force_on(alpha)
    }
    #[inline(always)]
    fn f2(&self, alpha: f64) -> WithSlope {
        let (value, slope) = Self::f2_on(alpha);
        WithSlope { value, slope }
    }
    #[inline(always)]
    fn f2_lanes(&self, alpha: Lanes) -> (Lanes, Lanes) {
        Self::f2_on(alpha)
    }
    /// The fit's `f2` without the `exp` where it cannot matter: the terms are added left to
    /// right, `exp` last, onto a partial sum `>= 0.3185` (in `[0.25, 0.5)`, where half an ulp
    /// is `2^-55`), so a term `e < 2^-55` leaves the rounded sum unchanged: bit for bit the
    /// value of [`ShapeFunctions::f2`]. `exp(x) < 2^-55` for `x < -38.13`, i.e.
    /// `alpha < 0.39 - 38.13/124 = 0.0825`; we skip it below `x = -38.2` (a margin of
    /// `exp(-0.07)` over `exp`'s own 1-ulp error).
    #[inline(always)]
    fn f2_value(&self, alpha: f64) -> f64 {
        let a2 = alpha * alpha;
        let a5 = a2 * a2 * alpha;
        let poly = 0.3185 + 0.6 * a2 + 14.0 * a5 * alpha;
        let x = 124.0 * (alpha - 0.39);
        if x < -38.2 {
            poly
        } else {
            poly + x.exp()
        }
    }
    /// [`ShapeFunctions::f2_value`] of the fit in every lane: the same operations (the
    /// polynomial vectorised), with libm's `exp` of every lane ([`lanes::exp`]) and the
    /// skipped ones dropped.
    #[inline(always)]
    fn f2_value_lanes(&self, alpha: Lanes) -> Lanes {
        let a2 = alpha * alpha;
        let a5 = a2 * a2 * alpha;
        let poly = Lanes::splat(0.3185) + Lanes::splat(0.6) * a2 + Lanes::splat(14.0) * a5 * alpha;
        let x = Lanes::splat(124.0) * (alpha - Lanes::splat(0.39));
        let mut skip = [false; lanes::LANES];
        for l in 0..lanes::LANES {
            skip[l] = x.0[l] < -38.2;
        }
        Lanes::select(skip, poly, poly + lanes::exp(x))
    }
    fn f3(&self, _alpha: f64) -> Option<WithSlope> {
        None
    }
}

/// The zero of `S` on `(0, alpha_max)` by bisection refined with Newton steps; `S` is
/// positive below the rest shape and negative above it on every family we model.
pub fn rest_shape_root<S: ShapeFunctions + ?Sized>(shape: &S) -> f64 {
    let (mut lo, mut hi) = (1e-6, shape.alpha_max() * (1.0 - 1e-9));
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if shape.restoring_force(mid).value > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-15 {
            break;
        }
    }
    let mut a = 0.5 * (lo + hi);
    for _ in 0..3 {
        let s = shape.restoring_force(a);
        let next = a - s.value / s.slope;
        if next > lo - 1e-12 && next < hi + 1e-12 {
            a = next;
        }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rest_shape_of_the_fit() {
        // MODEL.md: alpha_0 = 0.32483 (5 digits printed).
        let a0 = PaperFitV09.alpha_rest();
        assert!((a0 - 0.32483).abs() < 5e-6, "alpha_0 = {a0}");
        assert!(PaperFitV09.restoring_force(a0).value.abs() < 1e-12);
    }

    #[test]
    fn slopes_match_central_differences() {
        let h = 1e-6;
        for &a in &[0.01, 0.1, 0.2, 0.3, 0.35] {
            let s = PaperFitV09.restoring_force(a);
            let fd = (PaperFitV09.restoring_force(a + h).value
                - PaperFitV09.restoring_force(a - h).value)
                / (2.0 * h);
            assert!((s.slope - fd).abs() < 1e-5 * (1.0 + fd.abs()), "S' at {a}");
            let f = PaperFitV09.f2(a);
            let fd = (PaperFitV09.f2(a + h).value - PaperFitV09.f2(a - h).value) / (2.0 * h);
            assert!((f.slope - fd).abs() < 1e-6 * (1.0 + fd.abs()), "f2' at {a}");
        }
    }
}
