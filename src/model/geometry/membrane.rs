//! The membrane-viscosity factor `f3 = 0.5 E_s R_S/(f1² V)` of Eq. (4) (Noguchi 2010,
//! Sec. II; Tran-Son-Tay et al. 1984) for one ellipsoid, by the spectral sphere rule of
//! [`super::bending`].
//!
//! ## Derivation
//! The Keller–Skalak membrane velocity (Eq. 2) `v = ω(-(a1/a2) x2, (a2/a1) x1, 0)` is linear
//! in `x`, with the constant rate of strain `e = sym(∇v)`, `e12 = e21 = (ω/2)(a2/a1 - a1/a2)
//! = -ω f1`, all other components 0, i.e. `e = -ω f1 M` with `M = ê1 ê2ᵀ + ê2 ê1ᵀ`.
//!
//! * Inside (volume `V`): the dissipation is `2 η_in e:e V = 4 η_in ω² f1² V`.
//! * On the membrane, a 2-D Newtonian fluid with shear viscosity `η_mb` only (Evans–Skalak;
//!   the membrane is area-incompressible, so the dilatational part is dropped): the
//!   dissipation is `2 η_mb ∫ d:d dA`, with `d = e_s - ½ tr(e_s) P` the deviatoric part of the
//!   surface rate of strain `e_s = P e P`, `P = I - n nᵀ` (for the tangential, linear field
//!   `v` this is `P sym(∇_s v) P`).
//!
//! Writing `E_s = (1/ω²) ∫ d:d dA`, the sum is `4 ω² f1² V [η_in + η_mb E_s/(2 f1² V)]`, so
//! the membrane enters Eq. (4) wherever `η_in` does: `f2 η_in -> f2 (η_in + η_mb* f3)` with
//! `η_mb* = η_mb/(η_0 R_S)` (paper, Sec. I) and
//!
//! ```text
//! f3 = 0.5 E_s R_S / (f1² V)        (R_S = √(A/4π), the paper's R_0).
//! ```
//!
//! ## The integrand, and why `alpha -> 0` is harmless
//! Since `e = -ω f1 M` exactly, `E_s = f1² ∫ |dev(P M P)|² dA` and `f1` cancels from `f3`:
//! there is no 0/0 at the oblate end (`a1 = a2`, `f1 = 0`, where `v` is a rigid rotation and
//! dissipates nothing, but the ratio `f3` is the finite limit of the same integral). With
//! `tr(M) = 0`, `M² = diag(1, 1, 0)`, `nᵀ M n = 2 n1 n2`:
//!
//! ```text
//! |P M P|²       = tr(M²) - 2 nᵀM²n + (nᵀMn)² = 2 - 2(n1² + n2²) + 4 n1² n2²,
//! tr(P M P)      = -nᵀ M n = -2 n1 n2,
//! |dev(P M P)|²  = |P M P|² - ½ tr(P M P)² = 2 (1 - n1²)(1 - n2²).
//! ```
//!
//! On the ellipsoid `x_i = a_i u_i` (`u` on the unit sphere), `n_i² = (u_i²/a_i²)/Q` with
//! `Q = Σ u_j²/a_j²`, and `dA = a1 a2 a3 Q^{1/2} dΩ`; the integrand depends on `u_i²` only
//! and is analytic, so the octant product rule converges exponentially, like the area.
//!
//! ## Sphere limit
//! On the unit sphere `⟨n1²⟩ = 1/3` and `⟨n1² n2²⟩ = 1/15` (`⟨n1⁴⟩ = 1/5`, and
//! `⟨(n1² + n2² + n3²)²⟩ = 1 = 3/5 + 6 ⟨n1² n2²⟩`). Hence `⟨|dev(PMP)|²⟩ = 2 (1 - 2/3 + 1/15)
//! = 4/5` and `⟨|PMP|²⟩ = 2 - 4/3 + 4/15 = 14/15`; with `A = 4π R²`, `V = 4π R³/3`,
//! `R_S = R`: `f3 = 0.5 · (4/5) · 3 = 1.2` (deviatoric) and `0.5 · (14/15) · 3 = 1.4` (full
//! `e_s`, [`RateOfStrain::Full`], kept only to measure the difference).

use super::bending::SphereRule;
use super::ellipsoid;
use std::f64::consts::PI;

/// Which part of the surface rate of strain dissipates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RateOfStrain {
    /// The traceless part `d = e_s - ½ tr(e_s) P` (shear viscosity only; the model's choice).
    Deviatoric,
    /// The full `e_s` (shear and an equal dilatational viscosity); for comparison only.
    Full,
}

/// `E_s/(ω² f1²) = ∫ |dev(P M P)|² dA` (or `∫ |P M P|² dA` for [`RateOfStrain::Full`]) of the
/// ellipsoid with these semi-axes, `a1` and `a2` in the shear plane (module docs).
pub fn strain_integral(axes: [f64; 3], part: RateOfStrain) -> f64 {
    let inv_a2 = axes.map(|a| 1.0 / (a * a));
    let p = axes[0] * axes[1] * axes[2];
    SphereRule::default_rule().integrate_even(|u2| {
        let r = [u2[0] * inv_a2[0], u2[1] * inv_a2[1], u2[2] * inv_a2[2]];
        let q = r[0] + r[1] + r[2];
        let (n1, n2) = (r[0] / q, r[1] / q);
        let density = match part {
            RateOfStrain::Deviatoric => 2.0 * (1.0 - n1) * (1.0 - n2),
            RateOfStrain::Full => 2.0 - 2.0 * (n1 + n2) + 4.0 * n1 * n2,
        };
        density * p * q.sqrt()
    })
}

/// `f3 = 0.5 E_s R_S/(f1² V)` for the given part of the rate of strain (module docs); scale
/// invariant, finite for every ellipsoid including `a1 = a2`.
pub fn f3_with(axes: [f64; 3], part: RateOfStrain) -> f64 {
    let rs = (ellipsoid::area(axes) / (4.0 * PI)).sqrt();
    let volume = 4.0 * PI / 3.0 * axes[0] * axes[1] * axes[2];
    0.5 * strain_integral(axes, part) * rs / volume
}

/// The model's `f3` (deviatoric rate of strain, [`RateOfStrain::Deviatoric`]).
pub fn f3(axes: [f64; 3]) -> f64 {
    f3_with(axes, RateOfStrain::Deviatoric)
}

#[cfg(test)]
/// Independent 1-D references for spheroids, from the azimuthal average of the integrand
/// about the symmetry axis (`n_axis = a t/D`, `D² = a² t² + c² (1 - t²)`, `dA = 2π a D dt`,
/// `a` the equal axes, `c` the symmetry axis), Gauss–Legendre of order 400 in `t`:
/// * symmetry axis `x1` (prolate family shapes, `a2 = a3`): with `n2² -> s²/2`,
///   `s² = 1 - n1²`, the deviatoric density averages to `1 - n1⁴`, the full one to
///   `1 + n1² - 2 n1⁴`;
/// * symmetry axis `x3` (oblate end `a1 = a2`): `n1² n2² -> s⁴/8`, so the deviatoric density
///   averages to `2 (1 - s² + s⁴/8)` with `s² = 1 - n3²`, the full one to `2 - 2 s² + s⁴/2`.
pub(crate) fn spheroid_f3_1d(a: f64, c: f64, axis: usize, part: RateOfStrain) -> f64 {
    let (t, w) = super::bending::gauss_legendre(400);
    let mut sum = 0.0;
    let mut area = 0.0;
    for (t, w) in t.iter().zip(&w) {
        let d = (a * a * t * t + c * c * (1.0 - t * t)).sqrt();
        let na2 = (a * t / d).powi(2);
        let s2 = 1.0 - na2;
        let density = match (axis, part) {
            (1, RateOfStrain::Deviatoric) => 1.0 - na2 * na2,
            (1, RateOfStrain::Full) => 1.0 + na2 - 2.0 * na2 * na2,
            (3, RateOfStrain::Deviatoric) => 2.0 * (1.0 - s2 + s2 * s2 / 8.0),
            (3, RateOfStrain::Full) => 2.0 - 2.0 * s2 + 0.5 * s2 * s2,
            _ => panic!("symmetry axis must be 1 or 3"),
        };
        let da = w * 2.0 * PI * a * d;
        sum += density * da;
        area += da;
    }
    let rs = (area / (4.0 * PI)).sqrt();
    0.5 * sum * rs / (4.0 * PI / 3.0 * a * a * c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sphere: f3 = 1.2 (deviatoric) and 1.4 (full e_s) from ⟨n1² n2²⟩ = 1/15 (module docs),
    /// for any radius. The integrand is then a polynomial of degree 4 in the u_i, integrated
    /// exactly by the rule, so only rounding of the 4096-term sum remains (~1e-15).
    #[test]
    fn sphere_limit() {
        for r in [0.7, 1.0, 2.5] {
            let dev = f3([r; 3]);
            let full = f3_with([r; 3], RateOfStrain::Full);
            assert!((dev - 1.2).abs() < 4e-15, "deviatoric {dev}");
            assert!((full - 1.4).abs() < 4e-15, "full {full}");
        }
        // near the sphere the family's shapes approach it: f3 -> 1.2 as the axes -> 1
        for eps in [1e-2, 1e-3] {
            let axes = [
                1.0 + eps,
                1.0 - 0.4 * eps,
                1.0 / ((1.0 + eps) * (1.0 - 0.4 * eps)),
            ];
            let d = f3(axes) - 1.2;
            // first order in eps (no symmetry forces a zero linear term): |d| <= ~eps
            assert!(d.abs() < 2.0 * eps, "eps {eps}: {d}");
        }
    }

    /// Spheroids (prolate about x1, as the family's rest shape; oblate about x3, as its
    /// alpha = 0 end; and x1-axis oblate) against the independent 1-D integrals: both sides
    /// converge exponentially, so the difference is rounding (measured <= 3e-15 relative).
    #[test]
    fn spheroids_match_the_one_dimensional_integral() {
        for part in [RateOfStrain::Deviatoric, RateOfStrain::Full] {
            for (a, c) in [(1.0, 2.2), (0.8, 1.3), (1.5, 0.45)] {
                for (axis, axes) in [(1, [c, a, a]), (3, [a, a, c])] {
                    let got = f3_with(axes, part);
                    let want = spheroid_f3_1d(a, c, axis, part);
                    assert!(
                        ((got - want) / want).abs() < 1e-14,
                        "{part:?} {axes:?}: {got} vs {want}"
                    );
                }
            }
        }
    }

    /// The convention matters: the part of the axes in the shear plane. A spheroid about x1
    /// and the same spheroid about x3 give different f3 (an independent check that the
    /// integrand is not symmetric in the axes, as the area is).
    #[test]
    fn depends_on_the_orientation_in_the_shear_plane() {
        let (a, c) = (1.0, 2.2);
        let x1 = f3([c, a, a]);
        let x3 = f3([a, a, c]);
        assert!((x1 - x3).abs() > 0.05, "{x1} vs {x3}");
    }
}
