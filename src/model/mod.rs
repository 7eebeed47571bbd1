//! The generalized Keller–Skalak model (paper Sec. II, corrected by MODEL.md).
//!
//! State `(alpha, theta)`: the Taylor deformation `alpha = (a1 - a2)/(a1 + a2)` and the
//! inclination angle. Three models, each with the least state it needs:
//!
//! * [`Deformable`]: both equations, Eqs. (3) and (5),
//!   `d theta/dt = gamma/2 (-1 + B(alpha) cos 2 theta)`,
//!   `d alpha/dt = (1 - (alpha/alpha_max)^2) (c S(alpha) + gamma A1 sin 2 theta)`;
//! * [`FixedShape::rigid`]: the KS vesicle with its shape frozen at the rest shape `alpha_0`,
//!   `B = B(alpha_0)` constant, only `theta` evolves;
//! * [`FixedShape::jeffery`]: the solid ellipsoid, `B = f0 f1` (`eta_in -> infinity`).

pub mod clock;
pub mod geometry;
pub mod lanes;
pub mod quasi_spherical;
pub mod shape;
pub mod shear;
pub mod trig;

pub use clock::{Clock, Clocked, Watch, Watched};
pub use geometry::EllipsoidFamily;
use lanes::Real;
pub use lanes::{LaneField, Lanes};
pub use shape::{PaperFitV09, ShapeFunctions, WithSlope};
pub use shear::ShearProtocol;

use serde::Serialize;
use std::f64::consts::PI;

/// Material parameters of one vesicle (reduced units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Viscosities {
    /// Viscosity contrast `eta_in* = eta_in / eta_0`.
    pub eta_in: f64,
    /// Reduced membrane viscosity `eta_mb* = eta_mb / (eta_0 R_S)`.
    pub eta_mb: f64,
}

/// `f0 = (1 - alpha^2)/(1 + alpha^2)` and its derivative.
#[inline(always)]
pub fn f0(alpha: f64) -> WithSlope {
    let (value, slope) = f0_on(alpha);
    WithSlope { value, slope }
}

/// [`f0`] on one `f64` or on lanes.
#[inline(always)]
fn f0_on<T: Real>(alpha: T) -> (T, T) {
    let a2 = alpha * alpha;
    let den = T::from(1.0) + a2;
    (
        (T::from(1.0) - a2) / den,
        T::from(-4.0) * alpha / (den * den),
    )
}

/// `f1 = 2 alpha/(1 - alpha^2)` and its derivative.
#[inline(always)]
pub fn f1(alpha: f64) -> WithSlope {
    let (value, slope) = f1_on(alpha);
    WithSlope { value, slope }
}

/// [`f1`] on one `f64` or on lanes.
#[inline(always)]
fn f1_on<T: Real>(alpha: T) -> (T, T) {
    let a2 = alpha * alpha;
    let den = T::from(1.0) - a2;
    (
        T::from(2.0) * alpha / den,
        T::from(2.0) * (T::from(1.0) + a2) / (den * den),
    )
}

/// `A1 = 30 / (32 + 23 eta_in + 16 eta_mb)`, the shear coupling of Eq. (5).
pub fn shear_coupling(v: Viscosities) -> f64 {
    30.0 / (32.0 + 23.0 * v.eta_in + 16.0 * v.eta_mb)
}

/// The relaxation coefficient `c = A0 / V*` with `A0 = 45 / (8 pi (32 + 23 eta_in + 16 eta_mb))`.
///
/// MODEL.md, correction 2: the paper prints `A0 = 45/8 pi (...) V*` and divides by `V*` again
/// in Eq. (5); we read `A0` without the first `V*`. This is the one place that choice lives.
pub fn relaxation_coefficient(v: Viscosities, reduced_volume: f64) -> f64 {
    45.0 / (8.0 * PI * (32.0 + 23.0 * v.eta_in + 16.0 * v.eta_mb) * reduced_volume)
}

/// `B(alpha) = f0 (f1 + 1/(f1 (1 + f2 (eta_in - 1) + f2 f3 eta_mb)))` (Eq. 4) and dB/d alpha.
///
/// `f3` is only evaluated when `eta_mb > 0`.
#[inline(always)]
pub fn tumbling_factor<S: ShapeFunctions + ?Sized>(
    shape: &S,
    v: Viscosities,
    alpha: f64,
) -> WithSlope {
    let f2 = shape.f2(alpha);
    let f3 = (v.eta_mb != 0.0).then(|| {
        let f = f3_or_nan(shape, alpha);
        (f.value, f.slope)
    });
    let (value, slope) = tumbling_on(v, f0_on(alpha), f1_on(alpha), (f2.value, f2.slope), f3);
    WithSlope { value, slope }
}

/// [`tumbling_factor`] in every lane, bit for bit: `f0`, `f1` and (for the paper's fit) `f2`
/// on lanes, `f3` lane by lane.
#[inline(always)]
pub fn tumbling_factor_lanes<S: ShapeFunctions + ?Sized>(
    shape: &S,
    v: Viscosities,
    alpha: Lanes,
) -> (Lanes, Lanes) {
    let f3 = (v.eta_mb != 0.0).then(|| shape::lane_by_lane(alpha, |a| f3_or_nan(shape, a)));
    tumbling_on(v, f0_on(alpha), f1_on(alpha), shape.f2_lanes(alpha), f3)
}

/// `f3` at `alpha`, NaN where the shape functions have none (their `eta_mb` must then be 0,
/// which scene validation enforces).
#[inline(always)]
fn f3_or_nan<S: ShapeFunctions + ?Sized>(shape: &S, alpha: f64) -> WithSlope {
    shape.f3(alpha).unwrap_or(WithSlope {
        value: f64::NAN,
        slope: f64::NAN,
    })
}

/// Eq. (4) and its slope from `(value, slope)` of `f0`, `f1`, `f2` and (when `eta_mb > 0`)
/// `f3`: `D = 1 + f2 (eta_in - 1) + f2 f3 eta_mb`, `B = f0 (f1 + 1/(f1 D))`.
#[inline(always)]
fn tumbling_on<T: Real>(
    v: Viscosities,
    f0: (T, T),
    f1: (T, T),
    f2: (T, T),
    f3: Option<(T, T)>,
) -> (T, T) {
    let eta_in1 = T::from(v.eta_in - 1.0);
    let (d, dd) = match f3 {
        None => (T::from(1.0) + f2.0 * eta_in1, f2.1 * eta_in1),
        Some(f3) => {
            let eta_mb = T::from(v.eta_mb);
            (
                T::from(1.0) + f2.0 * eta_in1 + f2.0 * f3.0 * eta_mb,
                f2.1 * eta_in1 + (f2.1 * f3.0 + f2.0 * f3.1) * eta_mb,
            )
        }
    };
    let inv = T::from(1.0) / (f1.0 * d);
    let inner = f1.0 + inv;
    let d_inner = f1.1 - inv * inv * (f1.1 * d + f1.0 * dd);
    (f0.0 * inner, f0.1 * inner + f0.0 * d_inner)
}

/// `B(alpha)` alone, for the right-hand side: Eq. (4) brought onto one fraction,
///
/// ```text
/// B = f0 (f1 + 1/(f1 D)) = (4 alpha^2 D + (1 - alpha^2)^2) / (2 alpha (1 + alpha^2) D),
/// D = 1 + f2 (eta_in - 1) + f2 f3 eta_mb
/// ```
/// (with `f0 = (1 - a^2)/(1 + a^2)`, `f1 = 2a/(1 - a^2)`): one division instead of three,
/// equal to [`tumbling_factor`]'s value to round-off (a few ulp; tested). `f2` comes from
/// [`ShapeFunctions::f2_value`], which may skip work that cannot change the result.
#[inline(always)]
pub fn tumbling_value<S: ShapeFunctions + ?Sized>(shape: &S, v: Viscosities, alpha: f64) -> f64 {
    tumbling_value_from(shape, v, alpha, shape.f2_value(alpha))
}

/// [`tumbling_value`] with `f2(alpha)` given (the lane kernel computes it for all lanes
/// first, [`ShapeFunctions::f2_value_lanes`]).
#[inline(always)]
pub fn tumbling_value_from<S: ShapeFunctions + ?Sized>(
    shape: &S,
    v: Viscosities,
    alpha: f64,
    f2: f64,
) -> f64 {
    let d = if v.eta_mb == 0.0 {
        1.0 + f2 * (v.eta_in - 1.0)
    } else {
        let f3 = shape.f3(alpha).map_or(f64::NAN, |f| f.value);
        1.0 + f2 * (v.eta_in - 1.0) + f2 * f3 * v.eta_mb
    };
    let a2 = alpha * alpha;
    let m = 1.0 - a2;
    (4.0 * a2 * d + m * m) / (2.0 * alpha * (1.0 + a2) * d)
}

/// Why a state is outside the model's domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[non_exhaustive]
pub enum DomainViolation {
    /// `alpha <= 0`: the vesicle reached or crossed the sphere, where `B ~ 1/alpha` is singular
    /// and `theta` is undefined.
    ThroughSphere,
    /// `alpha >= alpha_max`: past the fold of the shape family (the `1/sqrt` wall).
    PastMaximalExtension,
    /// A component is NaN or infinite.
    NonFinite,
}

impl std::fmt::Display for DomainViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::ThroughSphere => {
                "alpha <= 0: the shape reached the sphere, where B ~ 1/alpha is singular"
            }
            Self::PastMaximalExtension => {
                "alpha >= alpha_max: the step left the shape family past its fold"
            }
            Self::NonFinite => "the state is not finite",
        })
    }
}

/// An ODE `dy/dt = v(t, y)` on `N` state variables with an analytic Jacobian.
///
/// Implemented by the three models; every integrator is generic over it so that the hot
/// loop is monomorphised (no dynamic dispatch per RHS evaluation).
pub trait VectorField<const N: usize>: Sync {
    /// The right-hand side `v(t, y)`.
    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N];
    /// The Jacobian `J[i][j] = d v_i / d y_j`.
    fn jacobian(&self, t: f64, y: &[f64; N]) -> [[f64; N]; N];
    /// `Some(reason)` when `y` is outside the model's domain.
    fn domain_violation(&self, y: &[f64; N]) -> Option<DomainViolation>;
    /// `(alpha, theta)` of a state (alpha is the fixed shape for one-variable models).
    fn observe(&self, y: &[f64; N]) -> (f64, f64);
    /// Names of the state components, in order.
    fn names(&self) -> [&'static str; N];
    /// The shear protocol `gamma(t)` driving the model, if it has one. The stroboscopic
    /// analyses take their period `1/f` from it (one home for the frequency), so a model
    /// that returns `None` (the default) cannot be given to
    /// [`crate::analysis::strobe::StroboscopicMap::new`].
    fn shear(&self) -> Option<ShearProtocol> {
        None
    }
}

/// The deformable KS model on `(alpha, theta)` (state order `[alpha, theta]`).
#[derive(Debug, Clone)]
pub struct Deformable<S: ShapeFunctions> {
    /// Shape functions at the vesicle's reduced volume.
    pub shape: S,
    /// Viscosities.
    pub viscosities: Viscosities,
    /// Shear protocol.
    pub shear: ShearProtocol,
    alpha_max: f64,
    inv_alpha_max2: f64,
    relax: f64,
    coupling: f64,
}

impl<S: ShapeFunctions> Deformable<S> {
    /// Builds the model; the coefficients `c` and `A1` are computed once here.
    pub fn new(shape: S, viscosities: Viscosities, shear: ShearProtocol) -> Self {
        let alpha_max = shape.alpha_max();
        let relax = relaxation_coefficient(viscosities, shape.reduced_volume());
        Self {
            alpha_max,
            inv_alpha_max2: 1.0 / (alpha_max * alpha_max),
            relax,
            coupling: shear_coupling(viscosities),
            shape,
            viscosities,
            shear,
        }
    }

    /// `alpha_max` of the shape family.
    pub fn alpha_max(&self) -> f64 {
        self.alpha_max
    }

    /// `B(alpha)` at this vesicle's viscosities.
    pub fn tumbling_factor(&self, alpha: f64) -> f64 {
        tumbling_factor(&self.shape, self.viscosities, alpha).value
    }
}

impl<S: ShapeFunctions> Deformable<S> {
    /// Eq. (5) and Eq. (3) from the shear rate `gamma`, `(sin 2theta, cos 2theta)`, `B` and the
    /// restoring force `S`, on one `f64` or on lanes (the same operations in the same order, so
    /// the same bits in every lane):
    /// `d alpha/dt = wall (c S + gamma A1 sin 2theta)` with `wall = 1 - alpha^2/alpha_max^2`,
    /// `d theta/dt = gamma/2 (B cos 2theta - 1)`.
    #[inline(always)]
    fn rhs_from<T: Real>(&self, alpha: T, gamma: T, (sin2, cos2): (T, T), b: T, s: T) -> [T; 2] {
        let c = T::from;
        let wall = c(1.0) - alpha * alpha * c(self.inv_alpha_max2);
        [
            wall * (c(self.relax) * s + gamma * c(self.coupling) * sin2),
            c(0.5) * gamma * (b * cos2 - c(1.0)),
        ]
    }

    /// The Jacobian of Eq. (5) and Eq. (3) from the shear rate `gamma`, `(sin 2theta,
    /// cos 2theta)`, and `(value, slope)` of `B` and of the restoring force `S`, on one `f64`
    /// or on lanes (the same operations, so the same bits):
    /// `d/d alpha [wall (c S + gamma A1 sin 2theta)]` with `wall = 1 - alpha^2/alpha_max^2`,
    /// `d/d theta` of it, and the two derivatives of `gamma/2 (B cos 2theta - 1)`.
    #[inline(always)]
    fn jacobian_from<T: Real>(
        &self,
        alpha: T,
        gamma: T,
        (sin2, cos2): (T, T),
        (b, db): (T, T),
        (s, ds): (T, T),
    ) -> [[T; 2]; 2] {
        let c = T::from;
        let inv = c(self.inv_alpha_max2);
        let wall = c(1.0) - alpha * alpha * inv;
        let dwall = c(-2.0) * alpha * inv;
        let (relax, coupling) = (c(self.relax), c(self.coupling));
        let drive = relax * s + gamma * coupling * sin2;
        [
            [
                dwall * drive + wall * relax * ds,
                wall * c(2.0) * gamma * coupling * cos2,
            ],
            // -1 * gamma is exactly -gamma (sign of zero included)
            [c(0.5) * gamma * db * cos2, c(-1.0) * gamma * b * sin2],
        ]
    }
}

impl<S: ShapeFunctions> VectorField<2> for Deformable<S> {
    #[inline(always)]
    fn rhs(&self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let [alpha, theta] = *y;
        let gamma = self.shear.rate(t);
        let (sin2, cos2) = trig::sin_cos(2.0 * theta);
        let b = tumbling_value(&self.shape, self.viscosities, alpha);
        let s = self.shape.restoring_force(alpha).value;
        self.rhs_from(alpha, gamma, (sin2, cos2), b, s)
    }

    fn jacobian(&self, t: f64, y: &[f64; 2]) -> [[f64; 2]; 2] {
        let [alpha, theta] = *y;
        let gamma = self.shear.rate(t);
        let (sin2, cos2) = trig::sin_cos(2.0 * theta);
        let b = tumbling_factor(&self.shape, self.viscosities, alpha);
        let s = self.shape.restoring_force(alpha);
        self.jacobian_from(
            alpha,
            gamma,
            (sin2, cos2),
            (b.value, b.slope),
            (s.value, s.slope),
        )
    }

    #[inline(always)]
    fn domain_violation(&self, y: &[f64; 2]) -> Option<DomainViolation> {
        let [alpha, theta] = *y;
        if !alpha.is_finite() || !theta.is_finite() {
            Some(DomainViolation::NonFinite)
        } else if alpha <= 0.0 {
            Some(DomainViolation::ThroughSphere)
        } else if alpha >= self.alpha_max {
            Some(DomainViolation::PastMaximalExtension)
        } else {
            None
        }
    }

    fn observe(&self, y: &[f64; 2]) -> (f64, f64) {
        (y[0], y[1])
    }

    fn names(&self) -> [&'static str; 2] {
        ["alpha", "theta"]
    }

    fn shear(&self) -> Option<ShearProtocol> {
        Some(self.shear)
    }
}

/// The right-hand side of [`VectorField::rhs`] on [`Lanes`]: the shear rate and
/// `sin 2theta`, `cos 2theta` with the lane sine, `f2` by [`ShapeFunctions::f2_value_lanes`]
/// (the paper's fit: with the lane `exp`), the rest of the shape functions lane by lane, and
/// the combination by the scalar code's own `rhs_from` (so the bits of `rhs` per lane; tested).
impl<S: ShapeFunctions> LaneField<2> for Deformable<S> {
    #[inline(always)]
    fn rhs_lanes(&self, t: Lanes, y: &[Lanes; 2]) -> [Lanes; 2] {
        let [alpha, theta] = *y;
        let gamma = lanes::shear_rate(&self.shear, t);
        let (sin2, cos2) = lanes::sin_cos(Lanes::splat(2.0) * theta);
        let f2 = self.shape.f2_value_lanes(alpha);
        let b = alpha.zip(f2, |a, f2| {
            tumbling_value_from(&self.shape, self.viscosities, a, f2)
        });
        let s = alpha.map(|a| self.shape.restoring_force(a).value);
        self.rhs_from(alpha, gamma, (sin2, cos2), b, s)
    }

    /// [`VectorField::jacobian`] on lanes: the shear rate and `sin 2theta`, `cos 2theta` on
    /// lanes, `B` and the restoring force with their slopes by [`tumbling_factor_lanes`] and
    /// [`ShapeFunctions::restoring_force_lanes`], the rest lane-wise in the scalar order.
    #[inline(always)]
    fn jacobian_lanes(&self, t: Lanes, y: &[Lanes; 2]) -> [[Lanes; 2]; 2] {
        let [alpha, theta] = *y;
        let gamma = lanes::shear_rate(&self.shear, t);
        let (sin2, cos2) = lanes::sin_cos(Lanes::splat(2.0) * theta);
        let b = tumbling_factor_lanes(&self.shape, self.viscosities, alpha);
        let s = self.shape.restoring_force_lanes(alpha);
        self.jacobian_from(alpha, gamma, (sin2, cos2), b, s)
    }
}

/// Which fixed-shape limit a [`FixedShape`] model is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum FixedShapeKind {
    /// KS vesicle frozen at its rest shape: `B = B(alpha_0; eta_in, eta_mb)`.
    Rigid,
    /// Jeffery's solid ellipsoid: `B = f0 f1`.
    Jeffery,
}

/// A vesicle of fixed shape: only `theta` evolves, `d theta/dt = gamma/2 (-1 + B cos 2 theta)`
/// with `B` constant (Jeffery / Keller–Skalak).
#[derive(Debug, Clone, Copy)]
pub struct FixedShape {
    /// Which limit.
    pub kind: FixedShapeKind,
    /// The frozen Taylor deformation.
    pub alpha: f64,
    /// The constant `B`.
    pub b: f64,
    /// Shear protocol.
    pub shear: ShearProtocol,
}

impl FixedShape {
    /// The rigid KS vesicle at its rest shape `alpha_0`.
    pub fn rigid<S: ShapeFunctions + ?Sized>(
        shape: &S,
        v: Viscosities,
        shear: ShearProtocol,
    ) -> Self {
        let alpha = shape.alpha_rest();
        Self {
            kind: FixedShapeKind::Rigid,
            alpha,
            b: tumbling_factor(shape, v, alpha).value,
            shear,
        }
    }

    /// Jeffery's ellipsoid with the rest shape's axes: `B = f0 f1`.
    pub fn jeffery<S: ShapeFunctions + ?Sized>(shape: &S, shear: ShearProtocol) -> Self {
        let alpha = shape.alpha_rest();
        Self {
            kind: FixedShapeKind::Jeffery,
            alpha,
            b: f0(alpha).value * f1(alpha).value,
            shear,
        }
    }

    /// A fixed-shape model with a given constant `B` (for analyses with known answers).
    pub fn with_b(b: f64, shear: ShearProtocol) -> Self {
        Self {
            kind: FixedShapeKind::Rigid,
            alpha: f64::NAN,
            b,
            shear,
        }
    }
}

impl VectorField<1> for FixedShape {
    #[inline(always)]
    fn rhs(&self, t: f64, y: &[f64; 1]) -> [f64; 1] {
        [0.5 * self.shear.rate(t) * (self.b * (2.0 * y[0]).cos() - 1.0)]
    }
    fn jacobian(&self, t: f64, y: &[f64; 1]) -> [[f64; 1]; 1] {
        [[-self.shear.rate(t) * self.b * (2.0 * y[0]).sin()]]
    }
    fn domain_violation(&self, y: &[f64; 1]) -> Option<DomainViolation> {
        (!y[0].is_finite()).then_some(DomainViolation::NonFinite)
    }
    fn observe(&self, y: &[f64; 1]) -> (f64, f64) {
        (self.alpha, y[0])
    }
    fn names(&self) -> [&'static str; 1] {
        ["theta"]
    }
    fn shear(&self) -> Option<ShearProtocol> {
        Some(self.shear)
    }
}

/// Lane by lane (the defaults): its `cos` is libm's.
impl LaneField<1> for FixedShape {}

/// The steady tank-treading angle `theta_0 = 0.5 arccos(1/B)` for `B >= 1`, `None` otherwise
/// (Eq. 3 with `d theta/dt = 0`).
pub fn tank_treading_angle(b: f64) -> Option<f64> {
    (b >= 1.0).then(|| 0.5 * (1.0 / b).acos())
}

/// The low-shear TT-TB transition: the interior viscosity `eta_c` with `B(alpha_0; eta_c,
/// eta_mb) = 1` at the rest shape (B decreases with eta_in), by bisection on `[0, 1e4]` to
/// rounding; `None` when the rest shape tumbles already at `eta_in = 0` or still
/// tank-treads at `1e4`.
pub fn critical_viscosity<S: ShapeFunctions + ?Sized>(shape: &S, eta_mb: f64) -> Option<f64> {
    let a0 = shape.alpha_rest();
    let b = |eta_in: f64| tumbling_factor(shape, Viscosities { eta_in, eta_mb }, a0).value;
    let (mut lo, mut hi) = (0.0, 1e4);
    if !(b(lo) > 1.0 && b(hi) < 1.0) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if b(mid) > 1.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eta(eta_in: f64) -> Viscosities {
        Viscosities {
            eta_in,
            eta_mb: 0.0,
        }
    }

    #[test]
    fn model_md_checks() {
        let a0 = PaperFitV09.alpha_rest();
        let b = tumbling_factor(&PaperFitV09, eta(1.0), a0).value;
        // MODEL.md: B(alpha_0) = 1.70 at eta = 1 (three digits printed).
        assert!((b - 1.70).abs() < 5e-3, "B = {b}");
        let theta0 = tank_treading_angle(b).unwrap() / PI;
        assert!((theta0 - 0.150).abs() < 5e-4, "theta0/pi = {theta0}");
        let jeff = FixedShape::jeffery(&PaperFitV09, ShearProtocol::steady(1.0)).b;
        assert!((jeff - 0.588).abs() < 5e-4, "Jeffery B = {jeff}");
        // eta_c: B(alpha_0; eta_c) = 1 (MODEL.md: 5.27)
        let eta_c = critical_viscosity(&PaperFitV09, 0.0).unwrap();
        assert!((eta_c - 5.27).abs() < 5e-3, "eta_c = {eta_c}");
        assert!((tumbling_factor(&PaperFitV09, eta(eta_c), a0).value - 1.0).abs() < 1e-12);
    }

    #[test]
    fn b_slope_matches_central_difference() {
        let v = Viscosities {
            eta_in: 3.0,
            eta_mb: 0.0,
        };
        for &a in &[0.05, 0.2, 0.33] {
            let h = 1e-6;
            let fd = (tumbling_factor(&PaperFitV09, v, a + h).value
                - tumbling_factor(&PaperFitV09, v, a - h).value)
                / (2.0 * h);
            let an = tumbling_factor(&PaperFitV09, v, a).slope;
            assert!((an - fd).abs() < 1e-6 * (1.0 + fd.abs()), "{an} vs {fd}");
        }
    }
}
