//! The bending energy `F/κ = 1/2 ∫ (C1 + C2)² dA` of an ellipsoid (paper Sec. II,
//! Helfrich energy without spontaneous curvature), its area, and their gradients with
//! respect to `ln a_i`, by a spectrally convergent quadrature on the unit sphere.
//!
//! ## Integrand
//! Map the unit sphere onto the ellipsoid by `x_i = a_i u_i`. With
//! `Q = Σ u_i²/a_i²` (so the support distance is `h = Q^{-1/2}`), `P = a1 a2 a3` and
//! `W = Σ a_i² (1 - u_i²) = a1² + a2² + a3² - |x|²`, the classical formulas
//! `C1 + C2 = h³ W / P²` (twice the mean curvature) and `dA = P Q^{1/2} dΩ` give
//!
//! ```text
//! A   = ∫_{S²} P Q^{1/2} dΩ,
//! F/κ = 1/2 ∫_{S²} Q^{-5/2} W² P^{-3} dΩ.
//! ```
//!
//! Sphere of radius `R`: `Q = R^{-2}`, `W = 2R²`, `P = R³`, so `F/κ = 8π` for every `R`.
//! The gradients follow by differentiating under the integral (`∂/∂ ln a_i`):
//! `∂A: P Q^{1/2} [1 - u_i²/(a_i² Q)]` and
//! `∂F: f [5 u_i²/(a_i² Q) + 4 a_i² (1 - u_i²)/W - 3]` with `f` the `F` integrand; they sum
//! to `2A` and `0` (scale invariance of `F`), which the tests check.
//!
//! ## Quadrature
//! The integrands depend on `u_i²` only, so one octant suffices. In `t = u3 = cos θ` they
//! are analytic on `[0, 1]` (polynomials in `t²` inside square roots that do not vanish
//! on the real sphere): Gauss–Legendre (the positive nodes of the `2n`-point rule, which is
//! exact for the even extension). In longitude they are analytic and `π`-periodic, even
//! about `0` and `π/2`: the midpoint rule on `[0, π/2]`, i.e. the trapezoid rule on the
//! whole circle with a half-step offset, which converges geometrically for periodic
//! analytic functions. Both directions therefore converge exponentially, `err ~ e^{-c n}`,
//! with `c` set by the distance of the nearest complex zero of `Q` (it shrinks as the axes
//! become unequal). Measured (test `quadrature_converges_exponentially`): on the most
//! elongated ellipsoid we model (the fold of `V* = 0.6`, axes ≈ 2.90 : 0.47 : 0.73) the
//! relative error is 8e-3, 6e-5, 2.5e-9, 9e-14 for `n` = 8, 16, 32, 48 nodes per direction,
//! i.e. `err ≈ 10^{-0.27 n}`, and rounding (~1e-15) from `n ≈ 56`; [`DEFAULT_ORDER`] is
//! 64 nodes per direction (4096 integrand evaluations) for a margin.

use std::sync::OnceLock;

/// Nodes per direction (latitude and longitude, one octant) of the default rule.
pub const DEFAULT_ORDER: usize = 64;

/// The `n`-point Gauss–Legendre rule on `[-1, 1]` (nodes ascending, weights), by Newton's
/// method on the three-term recurrence of `P_n` (Golub–Welsch accuracy, ~1e-16 for n ≤ 200).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        // Tricomi's initial guess for the i-th largest root.
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            dp = nf * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / dp;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        nodes[n - 1 - i] = x;
        nodes[i] = -x;
        weights[n - 1 - i] = w;
        weights[i] = w;
    }
    (nodes, weights)
}

/// A product rule on one octant of the unit sphere: points `(u1², u2², u3², weight)` with
/// the weights multiplied by 8, so that `Σ w f = ∫_{S²} f dΩ` for `f` even in every `u_i`.
#[derive(Debug, Clone)]
pub struct SphereRule {
    points: Vec<[f64; 4]>,
    order: usize,
}

impl SphereRule {
    /// `n` Gauss–Legendre nodes in `u3 ∈ (0, 1)` times `n` midpoints in longitude on
    /// `(0, π/2)` (module docs).
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        let (t, w) = gauss_legendre(2 * n);
        let dphi = std::f64::consts::FRAC_PI_2 / n as f64;
        let mut points = Vec::with_capacity(n * n);
        for (ti, wi) in t.iter().zip(&w).skip(n) {
            let s2 = 1.0 - ti * ti;
            for j in 0..n {
                let phi = (j as f64 + 0.5) * dphi;
                let (sp, cp) = phi.sin_cos();
                points.push([s2 * cp * cp, s2 * sp * sp, ti * ti, 8.0 * wi * dphi]);
            }
        }
        Self { points, order: n }
    }

    /// The shared rule of [`DEFAULT_ORDER`].
    pub fn default_rule() -> &'static SphereRule {
        static RULE: OnceLock<SphereRule> = OnceLock::new();
        RULE.get_or_init(|| SphereRule::new(DEFAULT_ORDER))
    }

    /// Nodes per direction.
    pub fn order(&self) -> usize {
        self.order
    }

    /// `∫_{S²} f(u1², u2², u3²) dΩ` for an integrand even in every `u_i` (the symmetry
    /// the octant rule needs), with the same compensated row sums as [`Self::integrate`]:
    /// the rule for the other surface integrals of the ellipsoid (e.g.
    /// [`super::membrane`]), which converge exponentially for the same reason.
    pub fn integrate_even(&self, f: impl Fn([f64; 3]) -> f64) -> f64 {
        let mut total = Neumaier::default();
        for row in self.points.chunks(self.order) {
            let acc: f64 = row.iter().map(|&[s1, s2, s3, w]| w * f([s1, s2, s3])).sum();
            total.add(acc);
        }
        total.sum()
    }

    /// Area, bending energy and their `ln a_i` gradients of the ellipsoid with these
    /// semi-axes (all axes must be positive and finite; otherwise the result is NaN).
    pub fn integrate(&self, axes: [f64; 3]) -> EllipsoidIntegrals {
        let a2 = axes.map(|a| a * a);
        let inv_a2 = a2.map(|v| 1.0 / v);
        let p = axes[0] * axes[1] * axes[2];
        let inv_p3 = 1.0 / (p * p * p);
        let sum_a2 = a2[0] + a2[1] + a2[2];
        // Row sums (one latitude at a time) added into compensated totals keep the
        // rounding error of the 4096-term sums near a few ulps.
        let mut total = [Neumaier::default(); 8];
        for row in self.points.chunks(self.order) {
            let mut acc = [0.0; 8];
            for &[s1, s2, s3, w] in row {
                let r = [s1 * inv_a2[0], s2 * inv_a2[1], s3 * inv_a2[2]];
                let q = r[0] + r[1] + r[2];
                let inv_q = 1.0 / q;
                let sq = q.sqrt();
                let wv = sum_a2 - (a2[0] * s1 + a2[1] * s2 + a2[2] * s3);
                let da = w * p * sq;
                let df = w * 0.5 * wv * wv * inv_p3 * inv_q * inv_q / sq;
                let inv_w = 1.0 / wv;
                acc[0] += da;
                acc[1] += df;
                let u2 = [s1, s2, s3];
                for i in 0..3 {
                    let ri = r[i] * inv_q;
                    acc[2 + i] += da * (1.0 - ri);
                    acc[5 + i] += df * (5.0 * ri + 4.0 * a2[i] * (1.0 - u2[i]) * inv_w - 3.0);
                }
            }
            for (t, a) in total.iter_mut().zip(acc) {
                t.add(a);
            }
        }
        let v = total.map(|t| t.sum());
        EllipsoidIntegrals {
            area: v[0],
            bending: v[1],
            area_gradient: [v[2], v[3], v[4]],
            bending_gradient: [v[5], v[6], v[7]],
        }
    }
}

/// Neumaier's compensated sum.
#[derive(Debug, Clone, Copy, Default)]
struct Neumaier {
    sum: f64,
    carry: f64,
}

impl Neumaier {
    fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.carry += (self.sum - t) + x;
        } else {
            self.carry += (x - t) + self.sum;
        }
        self.sum = t;
    }
    fn sum(self) -> f64 {
        self.sum + self.carry
    }
}

/// Integrals over one ellipsoid (module docs for the formulas).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EllipsoidIntegrals {
    /// Surface area `A`.
    pub area: f64,
    /// Bending energy over the bending rigidity, `F/κ = 1/2 ∫ (C1 + C2)² dA`.
    pub bending: f64,
    /// `∂A/∂ ln a_i`.
    pub area_gradient: [f64; 3],
    /// `∂(F/κ)/∂ ln a_i`.
    pub bending_gradient: [f64; 3],
}

/// `F/κ` of the ellipsoid with these semi-axes by the default rule (module docs).
pub fn bending_energy(axes: [f64; 3]) -> f64 {
    SphereRule::default_rule().integrate(axes).bending
}

#[cfg(test)]
/// Independent 1-D reference for a spheroid with equal axes `a` (two of them) and
/// polar axis `c`: as a surface of revolution with meridian `(a sin θ, c cos θ)`,
/// `D² = a² t² + c² (1 - t²)` (`t = cos θ`), meridional curvature `a c / D³`, parallel
/// curvature `c / (a D)`, `dA = 2π a D dt`; Gauss–Legendre of order 400 in `t`.
pub(crate) fn spheroid_bending_1d(a: f64, c: f64) -> f64 {
    use std::f64::consts::PI;
    let (t, w) = gauss_legendre(400);
    let mut sum = Neumaier::default();
    for (t, w) in t.iter().zip(&w) {
        let d = (a * a * t * t + c * c * (1.0 - t * t)).sqrt();
        let h = a * c / (d * d * d) + c / (a * d);
        sum.add(w * 0.5 * h * h * 2.0 * PI * a * d);
    }
    sum.sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn gauss_legendre_is_exact_for_polynomials() {
        let (x, w) = gauss_legendre(7);
        // exact up to degree 13: ∫ x^12 = 2/13
        let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(12)).sum();
        assert!((s - 2.0 / 13.0).abs() < 1e-15, "{s}");
        let total: f64 = w.iter().sum();
        assert!((total - 2.0).abs() < 1e-15);
        let (x, w) = gauss_legendre(128);
        let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.cos()).sum();
        assert!((s - 2.0 * 1f64.sin()).abs() < 2e-15, "{s}");
    }

    #[test]
    fn sphere_to_machine_precision() {
        for &r in &[0.5, 1.0, 3.0] {
            let i = SphereRule::default_rule().integrate([r, r, r]);
            assert!(
                (i.bending - 8.0 * PI).abs() < 8.0 * PI * 1e-15,
                "F = {}",
                i.bending
            );
            assert!((i.area - 4.0 * PI * r * r).abs() < 4.0 * PI * r * r * 1e-15);
        }
    }

    #[test]
    fn spheroids_match_the_one_dimensional_integral() {
        // prolate (long axis in the plane, not along the quadrature's pole), and oblate
        for (a, c) in [(1.0, 2.2), (1.5, 0.45), (1.0, 3.0)] {
            let want = spheroid_bending_1d(a, c);
            for axes in [[c, a, a], [a, c, a], [a, a, c]] {
                let got = bending_energy(axes);
                // rounding of the 4096- and 400-term sums: measured <= 2.5e-15
                assert!(
                    ((got - want) / want).abs() < 5e-15,
                    "{axes:?}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn area_matches_carlson() {
        let axes = [2.3, 0.9, 0.55];
        let i = SphereRule::default_rule().integrate(axes);
        let want = super::super::ellipsoid::area(axes);
        assert!(
            ((i.area - want) / want).abs() < 1e-15,
            "{} vs {want}",
            i.area
        );
    }

    /// Gradients: scale invariance (Σ ∂F = 0, Σ ∂A = 2A) and central differences.
    #[test]
    fn gradients_match_finite_differences() {
        let rule = SphereRule::default_rule();
        let axes = [1.9, 0.8, 0.62];
        let i = rule.integrate(axes);
        let sum_f: f64 = i.bending_gradient.iter().sum();
        let sum_a: f64 = i.area_gradient.iter().sum();
        assert!(sum_f.abs() < 1e-12 * i.bending, "{sum_f}");
        assert!((sum_a - 2.0 * i.area).abs() < 1e-13 * i.area);
        let h: f64 = 1e-5;
        for k in 0..3 {
            let mut up = axes;
            let mut dn = axes;
            up[k] *= h.exp();
            dn[k] *= (-h).exp();
            let (iu, id) = (rule.integrate(up), rule.integrate(dn));
            let fd_f = (iu.bending - id.bending) / (2.0 * h);
            let fd_a = (iu.area - id.area) / (2.0 * h);
            // central difference error ~ h² F''' ~ 1e-10, rounding ~ 1e-16 F / h ~ 1e-11.
            assert!((fd_f - i.bending_gradient[k]).abs() < 1e-8, "dF/dln a{k}");
            assert!((fd_a - i.area_gradient[k]).abs() < 1e-8, "dA/dln a{k}");
        }
    }

    /// Exponential convergence on the fold shape of V* = 0.6 (axes 2.90 : 0.47 : 0.73,
    /// the most elongated shape we model), against n = 96. Measured: n = 8: 7.8e-3,
    /// 16: 5.8e-5, 32: 2.5e-9, 48: 8.9e-14, 64: rounding; i.e. log10(err) falls by 0.27 per
    /// node (err ~ e^{-0.63 n}). An algebraic rate (e.g. trapezoid in latitude, O(n^-2)) fails the
    /// slope check by far.
    #[test]
    fn quadrature_converges_exponentially() {
        let axes = [2.8977, 0.4747, 1.0 / (2.8977 * 0.4747)];
        let reference = SphereRule::new(96).integrate(axes).bending;
        let err =
            |n: usize| ((SphereRule::new(n).integrate(axes).bending - reference) / reference).abs();
        let (e8, e16, e32, e48) = (err(8), err(16), err(32), err(48));
        assert!(
            e16 < 2e-4 && e32 < 1e-8 && e48 < 1e-12,
            "{e16:e} {e32:e} {e48:e}"
        );
        let decades_per_node = (e8.log10() - e48.log10()) / 40.0;
        assert!(decades_per_node > 0.25, "rate {decades_per_node}");
        let e64 = err(DEFAULT_ORDER);
        assert!(e64 < 3e-15, "e64 = {e64:e}");
    }
}
