//! The truth's own right-hand side of the generalized Keller–Skalak model, written from the
//! project's specification (`docs/model.md`) and not from the kernel's code: it shares no code
//! with `vesicle_ks::model`, so that it can disagree with it.
//!
//! ```text
//! gamma(t)     = gamma_m + gamma_0 sin(2 pi f t)
//! d theta/dt   = gamma(t)/2 (-1 + B(alpha) cos 2 theta)
//! d alpha/dt   = (1 - (alpha/alpha_max)^2) (c S(alpha) + gamma(t) A1 sin 2 theta)
//! B            = f0 (f1 + 1 / (f1 (1 + f2 (eta - 1) + f2 f3 eta_mb)))
//! f0           = (1 - alpha^2)/(1 + alpha^2),  f1 = 2 alpha/(1 - alpha^2)
//! A1           = 30 / (32 + 23 eta + 16 eta_mb)
//! c            = 45 / (8 pi (32 + 23 eta + 16 eta_mb) V*)
//! ```
//!
//! The paper's fit at `V* = 0.9`, `eta_mb = 0` (with the corrected sign):
//! `S = 30 a - 820 a^5 - 1.7/sqrt(a_max - a) + 1.7/sqrt(a_max)`,
//! `f2 = 0.3185 + 0.6 a^2 + 14 a^6 + exp(124 (a - 0.39))`, `a_max = 0.356`.
//! The fixed-shape limits: rigid KS (`B = B(alpha_0)`, a constant) and Jeffery (`B = f0 f1`
//! at `alpha_0`), with only `theta` evolving.
//!
//! Every number of the stated problem (scene parameters, the fit's constants, a rest shape
//! taken from the kernel) enters as an f64, exactly; everything computed from them (`pi`, `c`,
//! `A1`, square roots) is computed at the working precision.

use crate::real::Real;
use crate::TruthError;

/// The shear protocol `gamma(t) = gamma_m + gamma_0 sin(2 pi f t)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shear {
    /// `gamma_m`.
    pub mean: f64,
    /// `gamma_0`.
    pub amplitude: f64,
    /// `f` (0: steady).
    pub frequency: f64,
}

impl Shear {
    /// `gamma(t)`.
    pub fn rate<R: Real>(&self, t: &R) -> R {
        if self.amplitude == 0.0 || self.frequency == 0.0 {
            return R::of(self.mean);
        }
        let phase = R::of(2.0) * R::pi() * R::of(self.frequency) * t.clone();
        R::of(self.mean) + R::of(self.amplitude) * phase.sin()
    }

    /// `Gamma(t) = int_0^t gamma = gamma_m t + gamma_0 (1 - cos 2 pi f t)/(2 pi f)`: the
    /// fixed-shape models depend on time only through it (their exact solutions).
    pub fn integral<R: Real>(&self, t: &R) -> R {
        if self.amplitude == 0.0 || self.frequency == 0.0 {
            return R::of(self.mean) * t.clone();
        }
        let w = R::of(2.0) * R::pi() * R::of(self.frequency);
        R::of(self.mean) * t.clone()
            + R::of(self.amplitude) * (R::of(1.0) - (w.clone() * t.clone()).cos()) / w
    }
}

/// The paper's fit of the shape functions at `V* = 0.9`, `eta_mb = 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperFit;

impl PaperFit {
    /// `alpha_max = 0.356`.
    pub const ALPHA_MAX: f64 = 0.356;
    /// The fit's reduced volume.
    pub const REDUCED_VOLUME: f64 = 0.9;

    /// The restoring force `S(alpha) = -(1/kappa) dF/dalpha`.
    pub fn restoring_force<R: Real>(a: &R) -> R {
        let am = R::of(Self::ALPHA_MAX);
        R::of(30.0) * a.clone()
            - R::of(820.0) * a.powi(5)
            - R::of(1.7) / (am.clone() - a.clone()).sqrt()
            + R::of(1.7) / am.sqrt()
    }

    /// `f2(alpha)`.
    pub fn f2<R: Real>(a: &R) -> R {
        R::of(0.3185)
            + R::of(0.6) * a.powi(2)
            + R::of(14.0) * a.powi(6)
            + (R::of(124.0) * (a.clone() - R::of(0.39))).exp()
    }

    /// The rest shape `alpha_0`, the zero of `S` in `(0, alpha_max)`, by bisection then
    /// Newton at the working precision (independent of the kernel's f64 root).
    pub fn rest_shape<R: Real>() -> R {
        // S > 0 at 0.3, S < 0 at 0.34 (docs: alpha_0 = 0.32483)
        let (mut lo, mut hi) = (R::of(0.3), R::of(0.34));
        for _ in 0..60 {
            let mid = (lo.clone() + hi.clone()) / R::of(2.0);
            if Self::restoring_force(&mid) > R::of(0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let mut a = (lo + hi) / R::of(2.0);
        // Newton with the exact slope S' = 30 - 4100 a^4 - 0.85 (a_max - a)^(-3/2); from an
        // error of 1e-18 two steps reach 1e-72
        for _ in 0..3 {
            let gap = R::of(Self::ALPHA_MAX) - a.clone();
            let slope =
                R::of(30.0) - R::of(4100.0) * a.powi(4) - R::of(0.85) / (gap.clone() * gap.sqrt());
            a = a.clone() - Self::restoring_force(&a) / slope;
        }
        a
    }
}

/// Which model of `docs/model.md` a scene uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// Both equations with the paper's fit.
    Deformable,
    /// The shape frozen at `alpha_rest`; `B = B(alpha_rest)` at the scene's `eta_in`.
    Rigid,
    /// Solid ellipsoid at `alpha_rest`, `B = f0 f1`.
    Jeffery,
}

/// The stated problem's model: the kind, the viscosities, the shear, and (for the fixed-shape
/// models) the frozen shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    /// Deformable, rigid or Jeffery.
    pub kind: Kind,
    /// `eta_in`.
    pub eta_in: f64,
    /// `eta_mb` (must be 0 with the paper's fit).
    pub eta_mb: f64,
    /// `V*` (must be 0.9 with the paper's fit).
    pub reduced_volume: f64,
    /// The shear protocol.
    pub shear: Shear,
    /// The frozen shape of the fixed-shape models, as the f64 the kernel uses (`None`: the
    /// truth's own root of the fit, [`PaperFit::rest_shape`]).
    pub alpha_rest: Option<f64>,
}

impl Model {
    /// Checks that the truth can state this problem: the paper fit needs `V* = 0.9` and
    /// `eta_mb = 0`.
    pub fn check(&self) -> Result<(), TruthError> {
        if self.reduced_volume != PaperFit::REDUCED_VOLUME || self.eta_mb != 0.0 {
            return Err(TruthError::Unsupported(format!(
                "the truth's right-hand side has the paper's fit only (V* = 0.9, eta_mb = 0); \
                 this scene has V* = {}, eta_mb = {} (the ellipsoid family is not implemented \
                 in extended precision yet)",
                self.reduced_volume, self.eta_mb
            )));
        }
        if self.eta_in.is_nan() || self.eta_in <= 0.0 {
            return Err(TruthError::Unsupported(format!(
                "eta_in = {} must be > 0",
                self.eta_in
            )));
        }
        Ok(())
    }

    /// Number of state components: 2 (`[alpha, theta]`) or 1 (`[theta]`).
    pub fn dim(&self) -> usize {
        match self.kind {
            Kind::Deformable => 2,
            Kind::Rigid | Kind::Jeffery => 1,
        }
    }

    fn denominator<R: Real>(&self) -> R {
        R::of(32.0) + R::of(23.0) * R::of(self.eta_in) + R::of(16.0) * R::of(self.eta_mb)
    }

    /// `f0 f1` and `f0 / f1` at `alpha`.
    fn f0_f1<R: Real>(a: &R) -> (R, R) {
        let a2 = a.clone() * a.clone();
        let f0 = (R::of(1.0) - a2.clone()) / (R::of(1.0) + a2.clone());
        let f1 = R::of(2.0) * a.clone() / (R::of(1.0) - a2);
        (f0.clone() * f1.clone(), f0 / f1)
    }

    /// The tumbling factor `B(alpha)` of the deformable (and rigid) model.
    pub fn tumbling_factor<R: Real>(&self, a: &R) -> R {
        let (f0f1, f0_over_f1) = Self::f0_f1(a);
        let f2 = PaperFit::f2(a);
        // f3 is multiplied by eta_mb = 0 (the fit has no f3): the term is absent
        let viscous = R::of(1.0) + f2 * (R::of(self.eta_in) - R::of(1.0));
        f0f1 + f0_over_f1 / viscous
    }

    /// The frozen shape of the fixed-shape models.
    pub fn rest_shape<R: Real>(&self) -> R {
        match self.alpha_rest {
            Some(a) => R::of(a),
            None => PaperFit::rest_shape(),
        }
    }

    /// The constant `B` of a fixed-shape model.
    pub fn fixed_b<R: Real>(&self) -> R {
        let a = self.rest_shape::<R>();
        match self.kind {
            Kind::Jeffery => Self::f0_f1(&a).0,
            _ => self.tumbling_factor(&a),
        }
    }

    /// Precomputes what a run needs at the working precision.
    pub fn prepare<R: Real>(&self) -> Prepared<R> {
        let d = self.denominator::<R>();
        let pi = R::pi();
        Prepared {
            model: *self,
            coupling: R::of(30.0) / d.clone(),
            relax: R::of(45.0) / (R::of(8.0) * pi * d * R::of(self.reduced_volume)),
            alpha_max: R::of(PaperFit::ALPHA_MAX),
            b_fixed: match self.kind {
                Kind::Deformable => None,
                _ => Some(self.fixed_b()),
            },
        }
    }
}

/// A [`Model`] with its constants at the working precision: the right-hand side.
#[derive(Debug, Clone)]
pub struct Prepared<R: Real> {
    /// The model.
    pub model: Model,
    coupling: R,
    relax: R,
    alpha_max: R,
    b_fixed: Option<R>,
}

impl<R: Real> Prepared<R> {
    /// `dy/dt` at `(t, y)`, or why `y` is outside the domain `0 < alpha < alpha_max`.
    pub fn rhs(&self, t: &R, y: &[R], dy: &mut [R]) -> Result<(), String> {
        let gamma = self.model.shear.rate(t);
        let half = R::of(0.5);
        match &self.b_fixed {
            Some(b) => {
                let c2 = (R::of(2.0) * y[0].clone()).cos();
                dy[0] = gamma * half * (R::of(-1.0) + b.clone() * c2);
            }
            None => {
                let a = &y[0];
                if !(a.clone() > R::of(0.0) && a.clone() < self.alpha_max && a.is_finite()) {
                    return Err(format!("alpha = {} outside (0, alpha_max)", a.to_f64()));
                }
                let two_theta = R::of(2.0) * y[1].clone();
                let (s2, c2) = (two_theta.sin(), two_theta.cos());
                let b = self.model.tumbling_factor(a);
                let r = a.clone() / self.alpha_max.clone();
                let wall = R::of(1.0) - r.clone() * r;
                dy[0] = wall
                    * (self.relax.clone() * PaperFit::restoring_force(a)
                        + gamma.clone() * self.coupling.clone() * s2);
                dy[1] = gamma * half * (R::of(-1.0) + b * c2);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tt(kind: Kind) -> Model {
        Model {
            kind,
            eta_in: 1.0,
            eta_mb: 0.0,
            reduced_volume: 0.9,
            shear: Shear {
                mean: 0.0,
                amplitude: 1.0,
                frequency: 0.1,
            },
            alpha_rest: None,
        }
    }

    /// The checks of docs/model.md: alpha_0 = 0.32483, B(alpha_0) = 1.70 at eta = 1, the TT
    /// angle 0.150 pi, Jeffery's f0 f1 = 0.588, and B(alpha_0) = 1 near eta_c = 5.27.
    #[test]
    fn documented_values() {
        let a0: f64 = PaperFit::rest_shape();
        assert!((a0 - 0.32483).abs() < 5e-6, "{a0}");
        let b = tt(Kind::Rigid).fixed_b::<f64>();
        assert!((b - 1.70).abs() < 5e-3, "{b}");
        assert!((0.5 * (1.0 / b).acos() / std::f64::consts::PI - 0.150).abs() < 5e-4);
        let j = tt(Kind::Jeffery).fixed_b::<f64>();
        assert!((j - 0.588).abs() < 5e-4, "{j}");
        let at = |eta: f64| {
            Model {
                eta_in: eta,
                ..tt(Kind::Rigid)
            }
            .fixed_b::<f64>()
                - 1.0
        };
        assert!(at(5.26) > 0.0 && at(5.28) < 0.0);
    }

    /// At eta = 1 the viscous factor is 1 and B = (1 + a^2)/(2 a) (docs/model.md, Fig. 2b).
    #[test]
    fn eta_one_closed_form() {
        let m = tt(Kind::Deformable);
        for a in [0.01, 0.1, 0.2, 0.3, 0.35] {
            let b: f64 = m.tumbling_factor(&a);
            assert!((b - (1.0 + a * a) / (2.0 * a)).abs() < 1e-14 * b, "{a}");
        }
    }

    #[test]
    fn refuses_outside_the_domain() {
        let p = tt(Kind::Deformable).prepare::<f64>();
        let mut dy = [0.0; 2];
        assert!(p.rhs(&0.0, &[0.36, 0.0], &mut dy).is_err());
        assert!(p.rhs(&0.0, &[-1e-3, 0.0], &mut dy).is_err());
        assert!(p.rhs(&0.0, &[0.3, 0.0], &mut dy).is_ok());
    }
}
