//! Several states at once: the value type of the lane kernels (the SDE ensembles,
//! [`crate::integrate::sde::lanes`], and the batches of the explicit pairs,
//! [`crate::integrate::batch`]).
//!
//! A [`Lanes`] value is [`LANES`] independent `f64`s. Its arithmetic is lane-wise IEEE with no
//! fused operations (Rust never contracts `a * b + c` by itself), so each lane computes
//! exactly what the same expression on one `f64` computes, and a trajectory gives the same bits
//! in any lane, next to any neighbours, as it does alone. Loops over the lanes of a
//! branch-free expression are what the compiler vectorises (two lanes per SSE2 register, four
//! per AVX2 register where a kernel is compiled for it); eight lanes also give an out-of-order
//! core eight independent dependency chains to overlap.
//!
//! [`Real`] is what a formula written once needs to run on either value (one `f64` or a
//! [`Lanes`]), and [`LaneField`] is a model's right-hand side on lanes.

use super::{trig, ShearProtocol, VectorField};
use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Sub};

/// States per lane group.
pub const LANES: usize = 8;

/// One `f64` per state of a lane group (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes(pub [f64; LANES]);

impl Lanes {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self([v; LANES])
    }
    /// `f` applied to every lane. (A plain loop: `array::map` and `array::from_fn` are not
    /// always inlined into the AVX2 build of a kernel, and a call per lane costs more than the
    /// arithmetic.)
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut out = [0.0; LANES];
        for l in 0..LANES {
            out[l] = f(self.0[l]);
        }
        Self(out)
    }
    /// `f` applied lane by lane to two values.
    #[inline(always)]
    pub fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = [0.0; LANES];
        for l in 0..LANES {
            out[l] = f(self.0[l], o.0[l]);
        }
        Self(out)
    }
}

impl From<f64> for Lanes {
    #[inline(always)]
    fn from(v: f64) -> Self {
        Self::splat(v)
    }
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for Lanes {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

/// A value a formula written once runs on: one `f64`, or a group of [`Lanes`] (every operation
/// lane-wise, so each lane gets the bits of the `f64` formula).
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + From<f64>
{
    /// Per-lane flags (`bool` for one `f64`).
    type Mask: Copy;
    /// `|x|`.
    fn abs(self) -> Self;
    /// [`f64::max`] lane-wise.
    fn max(self, o: Self) -> Self;
    /// `sqrt x`.
    fn sqrt(self) -> Self;
    /// `exp x` (libm's, on every lane).
    fn exp(self) -> Self;
    /// A mask with no lane set.
    fn none() -> Self::Mask;
    /// Lane-wise `a | b`.
    fn either(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Whether every lane of the mask is set.
    fn all(m: Self::Mask) -> bool;
    /// `a` in the lanes where `m` is set, `b` in the others.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// `f(a, b, c)` lane by lane (for a formula with a branch).
    fn map3(a: Self, b: Self, c: Self, f: impl Fn(f64, f64, f64) -> f64) -> Self;
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        f64::max(self, o)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline(always)]
    fn none() -> bool {
        false
    }
    #[inline(always)]
    fn either(a: bool, b: bool) -> bool {
        a | b
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn map3(a: f64, b: f64, c: f64, f: impl Fn(f64, f64, f64) -> f64) -> f64 {
        f(a, b, c)
    }
}

impl Real for Lanes {
    type Mask = [bool; LANES];
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.zip(o, f64::max)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        exp(self)
    }
    #[inline(always)]
    fn none() -> [bool; LANES] {
        [false; LANES]
    }
    #[inline(always)]
    fn either(a: [bool; LANES], b: [bool; LANES]) -> [bool; LANES] {
        let mut out = a;
        for l in 0..LANES {
            out[l] |= b[l];
        }
        out
    }
    #[inline(always)]
    fn all(m: [bool; LANES]) -> bool {
        m.iter().all(|&b| b)
    }
    #[inline(always)]
    fn select(m: [bool; LANES], a: Self, b: Self) -> Self {
        let mut out = b.0;
        for l in 0..LANES {
            if m[l] {
                out[l] = a.0[l];
            }
        }
        Self(out)
    }
    #[inline(always)]
    fn map3(a: Self, b: Self, c: Self, f: impl Fn(f64, f64, f64) -> f64) -> Self {
        let mut out = [0.0; LANES];
        for l in 0..LANES {
            out[l] = f(a.0[l], b.0[l], c.0[l]);
        }
        Self(out)
    }
}

/// `(sin x, cos x)` lane-wise: [`trig::sin_cos_reduced`] on every lane (branch-free, so the
/// loop vectorises), then libm's value on a lane with `|x| > 1e8` or non-finite `x`; each lane
/// gets exactly the bits of the scalar [`trig::sin_cos`] (tested).
#[inline(always)]
pub fn sin_cos(x: Lanes) -> (Lanes, Lanes) {
    let mut s_out = [0.0; LANES];
    let mut c_out = [0.0; LANES];
    for l in 0..LANES {
        (s_out[l], c_out[l]) = trig::sin_cos_reduced(x.0[l]);
    }
    for l in 0..LANES {
        if trig::needs_libm(x.0[l]) {
            (s_out[l], c_out[l]) = x.0[l].sin_cos();
        }
    }
    (Lanes(s_out), Lanes(c_out))
}

/// `exp x` lane-wise: libm's `exp` per lane, the bits of the scalar right-hand side. (A
/// branch-free polynomial `exp` shared by both would vectorise, but the ones tried, degree 13
/// by Estrin's scheme and a degree-8 polynomial with a table of `2^(j/8)`, made the scalar
/// runs 5-7 % slower than glibc's FMA `exp`, while the lane batch did not gain measurably.)
#[inline(always)]
pub fn exp(x: Lanes) -> Lanes {
    let mut out = [0.0; LANES];
    for l in 0..LANES {
        out[l] = x.0[l].exp();
    }
    Lanes(out)
}

/// `cos x` lane-wise ([`sin_cos`]).
#[inline(always)]
pub fn cos(x: Lanes) -> Lanes {
    sin_cos(x).1
}

/// [`ShearProtocol::rate`] at [`LANES`] times, with the lane sine ([`sin_cos`]): the bits of
/// `rate` in every lane.
#[inline(always)]
pub fn shear_rate(shear: &ShearProtocol, t: Lanes) -> Lanes {
    if shear.is_steady() {
        Lanes::splat(shear.mean)
    } else {
        Lanes::splat(shear.mean)
            + Lanes::splat(shear.amplitude)
                * sin_cos(Lanes::splat(2.0 * PI * shear.frequency) * t).0
    }
}

/// A model's right-hand side on [`LANES`] states at once, for the batch kernel
/// ([`crate::integrate::batch`]). Each lane must give exactly the bits of
/// [`VectorField::rhs`] and [`VectorField::domain_violation`] on its own state: the defaults
/// do so by calling them lane by lane; a model overrides them with a loop the compiler can
/// vectorise (and a test that the bits agree).
pub trait LaneField<const N: usize>: VectorField<N> {
    /// `v(t_l, y_l)` in every lane `l`.
    #[inline(always)]
    fn rhs_lanes(&self, t: Lanes, y: &[Lanes; N]) -> [Lanes; N] {
        let mut out = [Lanes::splat(0.0); N];
        for l in 0..LANES {
            let v = self.rhs(t.0[l], &std::array::from_fn(|n| y[n].0[l]));
            for n in 0..N {
                out[n].0[l] = v[n];
            }
        }
        out
    }
    /// The Jacobian `J[i][j] = d v_i / d y_j` ([`VectorField::jacobian`]) in every lane (for
    /// the variational equations of the stroboscopic map on lanes).
    #[inline(always)]
    fn jacobian_lanes(&self, t: Lanes, y: &[Lanes; N]) -> [[Lanes; N]; N] {
        let mut out = [[Lanes::splat(0.0); N]; N];
        for l in 0..LANES {
            let j = self.jacobian(t.0[l], &std::array::from_fn(|n| y[n].0[l]));
            for r in 0..N {
                for c in 0..N {
                    out[r][c].0[l] = j[r][c];
                }
            }
        }
        out
    }
    /// Which lanes' states are outside the model's domain.
    #[inline(always)]
    fn outside_lanes(&self, y: &[Lanes; N]) -> [bool; LANES] {
        let mut out = [false; LANES];
        for l in 0..LANES {
            out[l] = self
                .domain_violation(&std::array::from_fn(|n| y[n].0[l]))
                .is_some();
        }
        out
    }
}

/// A right-hand side on one value type: [`VectorField`] on `f64`, [`LaneField`] on
/// [`Lanes`]. The explicit pairs' step ([`crate::integrate::explicit::EmbeddedPair::trial`])
/// is written once against it.
pub trait FieldOn<T: Real, const N: usize> {
    /// `v(t, y)`.
    fn eval(&self, t: T, y: &[T; N]) -> [T; N];
    /// Whether (per lane) `y` is outside the domain.
    fn outside(&self, y: &[T; N]) -> T::Mask;
}

impl<const N: usize, M: VectorField<N>> FieldOn<f64, N> for M {
    #[inline(always)]
    fn eval(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        self.rhs(t, y)
    }
    #[inline(always)]
    fn outside(&self, y: &[f64; N]) -> bool {
        self.domain_violation(y).is_some()
    }
}

impl<const N: usize, M: LaneField<N>> FieldOn<Lanes, N> for M {
    #[inline(always)]
    fn eval(&self, t: Lanes, y: &[Lanes; N]) -> [Lanes; N] {
        self.rhs_lanes(t, y)
    }
    #[inline(always)]
    fn outside(&self, y: &[Lanes; N]) -> [bool; LANES] {
        self.outside_lanes(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Deformable, EllipsoidFamily, FixedShape, PaperFitV09, Viscosities};

    /// Each lane gives the scalar `trig::sin_cos` bits (which is checked against libm in
    /// `model::trig`), near zero, over the scenes' range, and beyond the reduction range.
    #[test]
    fn sin_cos_is_the_scalar_kernel_per_lane() {
        for i in 0..20_000 {
            let base = -200.0 + 400.0 * (i as f64) / 20_000.0;
            let x = Lanes([
                base,
                base + 1e-3,
                -base * 0.37,
                base * 1e-4,
                1e12,
                f64::NAN,
                -1e9,
                PI,
            ]);
            let (s, c) = sin_cos(x);
            for l in 0..LANES {
                let (es, ec) = trig::sin_cos(x.0[l]);
                assert_eq!(s.0[l].to_bits(), es.to_bits(), "sin lane {l} at {}", x.0[l]);
                assert_eq!(c.0[l].to_bits(), ec.to_bits(), "cos lane {l} at {}", x.0[l]);
            }
        }
    }

    /// Every lane of `rhs_lanes` / `jacobian_lanes` / `outside_lanes` is the scalar `rhs` /
    /// `jacobian` / `domain_violation` bit for bit, for both shape families (the paper's fit,
    /// whose `f2` skips its `exp` at small alpha, and the ellipsoid family, also with membrane
    /// viscosity), inside and outside the domain, with steady and
    /// oscillatory shear, and for the fixed-shape defaults.
    #[test]
    fn lane_rhs_is_the_scalar_rhs_per_lane() {
        fn check<const N: usize, M: LaneField<N>>(m: &M, seed: u64) {
            let mut x = seed;
            let mut next = || {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (x >> 11) as f64 / (1u64 << 53) as f64
            };
            for _ in 0..2000 {
                let t = Lanes(std::array::from_fn(|_| 200.0 * next()));
                // alpha in (-0.05, 0.4): both sides of the domain of both families
                let y: [Lanes; N] = std::array::from_fn(|n| {
                    Lanes(std::array::from_fn(|_| {
                        if n + 1 == N {
                            20.0 * next() - 10.0
                        } else {
                            0.45 * next() - 0.05
                        }
                    }))
                });
                let v = m.rhs_lanes(t, &y);
                let jac = m.jacobian_lanes(t, &y);
                let out = m.outside_lanes(&y);
                for l in 0..LANES {
                    let yl: [f64; N] = std::array::from_fn(|n| y[n].0[l]);
                    let e = m.rhs(t.0[l], &yl);
                    let ej = m.jacobian(t.0[l], &yl);
                    for n in 0..N {
                        assert_eq!(v[n].0[l].to_bits(), e[n].to_bits(), "lane {l} at {yl:?}");
                        for c in 0..N {
                            let (got, want) = (jac[n][c].0[l], ej[n][c]);
                            assert_eq!(
                                got.to_bits(),
                                want.to_bits(),
                                "J[{n}][{c}] lane {l} at {yl:?}"
                            );
                        }
                    }
                    assert_eq!(out[l], m.domain_violation(&yl).is_some());
                }
            }
        }
        let v = Viscosities {
            eta_in: 7.0,
            eta_mb: 0.0,
        };
        for shear in [
            ShearProtocol::steady(1.3),
            ShearProtocol {
                mean: 0.4,
                amplitude: 1.0,
                frequency: 0.17,
            },
        ] {
            check(&Deformable::new(PaperFitV09, v, shear), 1);
            let family = EllipsoidFamily::new(0.9).unwrap();
            check(&Deformable::new(family.clone(), v, shear), 2);
            // membrane viscosity: the family's f3 enters B and its slope
            let with_mb = Viscosities { eta_mb: 0.4, ..v };
            check(&Deformable::new(family, with_mb, shear), 4);
            check(&FixedShape::jeffery(&PaperFitV09, shear), 3);
        }
    }
}
