//! [`EllipsoidFamily`]: the shape functions `S(alpha)`, `f2(alpha)` and `f3(alpha)` (membrane
//! viscosity, [`super::membrane`]) of the KS model for
//! any reduced volume in `[0.6, 0.99]`, computed once from the ellipsoid family and then
//! interpolated, behind the same [`ShapeFunctions`] trait as the paper's V* = 0.9 fits.
//!
//! ## Interpolation variable
//! `S` diverges like `1/√(alpha_max - alpha)` at the fold and `f2` has a square-root
//! branch point there (`f2` is smooth in the curve parameter `ψ`, and `ψ_f - ψ ∝
//! √(alpha_max - alpha)`). In `u = √(alpha_max - alpha) ∈ [0, √alpha_max]` both are
//! analytic: `u` is an analytic coordinate along the family through the fold, so
//!
//! ```text
//! P(u) = u S(alpha) / alpha,      f2(u)      and      f3(u)
//! ```
//!
//! are analytic on the closed interval (the factor `1/alpha` uses `S(0) = 0`, `S` odd in
//! `alpha`, so `S` keeps its relative accuracy as `alpha -> 0`). Each is a piecewise
//! Chebyshev series, [`PANELS`] equal panels in `u` of [`COEFFICIENTS`] coefficients,
//! fitted at the Chebyshev points of each panel from the direct evaluation of
//! [`ShapeFamily::point`] (analytic derivatives of the spectrally converged quadrature).
//! Then
//!
//! ```text
//! S = alpha P(u)/u,   dS/dalpha = P/u - alpha (u P'(u) - P)/(2 u³),
//! f2 = f2(u),         df2/dalpha = -f2'(u)/(2u)      (f3 alike).
//! ```
//!
//! ## Accuracy and cost (measured, release build, 2-core shared machine)
//! Against direct evaluation at 199 shapes per `V*` (test
//! `interpolant_matches_direct_evaluation`, `V*` = 0.6 … 0.99): `|ΔS|/|S| <= 1e-12` where
//! `|S|` is at least a tenth of its scale (near the sign change the error is at most
//! 3.3e-12 of that scale), `|Δf2|/f2 <= 3.5e-14`; the slopes agree with central differences
//! of the tables to the 1e-6 such differences resolve (the slope of an interpolant of
//! degree 11 per panel loses about two digits against the value). The direct evaluation
//! itself is accurate to ~1e-13 (`S`, analytic derivatives of the quadrature) and ~1e-15
//! (`f2`).
//!
//! Cost: one `restoring_force` or `f2` call is a square root, a division and two Estrin
//! evaluations of degree 11. Measured side by side with
//! [`PaperFitV09`](crate::model::shape::PaperFitV09) in one run on a shared 2-core 2.1 GHz
//! Xeon (load ~4.5): 20–32 ns per call against 5–9 ns for the fit in a throughput loop,
//! 57–60 ns against 26–27 ns in a dependent chain (latency); about 4x the fit in throughput
//! and 2.2x in latency (under heavier load every figure doubled, the ratios held).
//! Construction: 10–30 ms depending on load: 72 shapes, each a 4096-point quadrature with
//! gradients (60–90 µs) plus root solves.
//! [`EllipsoidFamily::cached`] keeps one table per `V*` for the life of the process (a hit
//! costs ~50 ns).
//!
//! Outside `(0, alpha_max)`: `S` is odd and `f2` even in `alpha` (the mirror image
//! `a1 <-> a2`), so negative `alpha` is answered by symmetry; at and beyond `±alpha_max`
//! the values are the fold limits (`S = ∓∞`, slopes `±∞`), never NaN. A NaN input gives NaN.

use super::family::ShapeFamily;
use super::interp::PiecewiseChebyshev;
use super::membrane;
use super::GeometryError;
use crate::model::shape::{ShapeFunctions, WithSlope};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

/// Coefficients per Chebyshev panel (degree + 1).
pub const COEFFICIENTS: usize = 12;
/// Equal panels in `u = √(alpha_max - alpha)`.
pub const PANELS: usize = 6;

type Series = PiecewiseChebyshev<COEFFICIENTS>;

#[derive(Debug)]
struct Tables {
    family: ShapeFamily,
    alpha_max: f64,
    alpha_rest: f64,
    u_max: f64,
    /// `P(u) = u S / alpha`.
    force: Series,
    f2: Series,
    /// `f3(u)` ([`super::membrane`]).
    f3: Series,
    build_time: Duration,
}

/// The generalized-KS shape functions of the ellipsoid family at one reduced volume
/// (module docs). Cheap to clone (shared tables).
#[derive(Debug, Clone)]
pub struct EllipsoidFamily {
    tables: Arc<Tables>,
}

impl EllipsoidFamily {
    /// Builds the tables for `reduced_volume` in `[0.6, 0.99]` (about 10 ms); prefer
    /// [`Self::cached`] where the same `V*` recurs.
    pub fn new(reduced_volume: f64) -> Result<Self, GeometryError> {
        let start = Instant::now();
        let family = ShapeFamily::new(reduced_volume)?;
        let alpha_max = family.alpha_max();
        let u_max = alpha_max.sqrt();
        let nodes = Series::points(PANELS, 0.0, u_max);
        let mut force = Vec::with_capacity(nodes.len());
        let mut f2 = Vec::with_capacity(nodes.len());
        let mut f3 = Vec::with_capacity(nodes.len());
        let fail = GeometryError::NoConvergence {
            what: "shape-function tables",
            reduced_volume,
        };
        for &u in &nodes {
            let point = family.point(family.psi_of_gap(u * u)?)?;
            let p = u * point.restoring_force / point.alpha;
            let membrane = membrane::f3(point.axes);
            if !(p.is_finite() && point.f2.is_finite() && membrane.is_finite()) {
                return Err(fail);
            }
            force.push(p);
            f2.push(point.f2);
            f3.push(membrane);
        }
        let force = Series::from_values(&force, 0.0, u_max).ok_or(fail)?;
        let f2 = Series::from_values(&f2, 0.0, u_max).ok_or(fail)?;
        let f3 = Series::from_values(&f3, 0.0, u_max).ok_or(fail)?;
        let alpha_rest = family.alpha_rest();
        Ok(Self {
            tables: Arc::new(Tables {
                family,
                alpha_max,
                alpha_rest,
                u_max,
                force,
                f2,
                f3,
                build_time: start.elapsed(),
            }),
        })
    }

    /// The family of `reduced_volume` from a process-wide cache keyed by the bits of
    /// `reduced_volume`: built on first use, shared afterwards.
    pub fn cached(reduced_volume: f64) -> Result<Self, GeometryError> {
        static CACHE: OnceLock<Mutex<HashMap<u64, Arc<Tables>>>> = OnceLock::new();
        let cache = CACHE.get_or_init(Default::default);
        let key = reduced_volume.to_bits();
        if let Some(tables) = cache.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
            return Ok(Self {
                tables: Arc::clone(tables),
            });
        }
        // Build outside the lock; if two threads race, the first insertion wins.
        let built = Self::new(reduced_volume)?;
        let mut map = cache.lock().unwrap_or_else(|e| e.into_inner());
        let tables = map.entry(key).or_insert(built.tables);
        Ok(Self {
            tables: Arc::clone(tables),
        })
    }

    /// The underlying family, for direct (uninterpolated) evaluation.
    pub fn family(&self) -> &ShapeFamily {
        &self.tables.family
    }

    /// Wall time the tables took to build.
    pub fn build_time(&self) -> Duration {
        self.tables.build_time
    }

    /// Whether two handles share the same tables (for cache tests).
    pub fn shares_tables_with(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.tables, &other.tables)
    }
}

impl ShapeFunctions for EllipsoidFamily {
    fn name(&self) -> String {
        format!("ellipsoid-v{}", self.tables.family.reduced_volume())
    }

    fn reduced_volume(&self) -> f64 {
        self.tables.family.reduced_volume()
    }

    fn alpha_max(&self) -> f64 {
        self.tables.alpha_max
    }

    fn alpha_rest(&self) -> f64 {
        self.tables.alpha_rest
    }

    #[inline]
    fn restoring_force(&self, alpha: f64) -> WithSlope {
        let t = &*self.tables;
        let a = alpha.abs();
        let sign = if alpha < 0.0 { -1.0 } else { 1.0 };
        if a >= t.alpha_max {
            return WithSlope {
                value: -sign * f64::INFINITY,
                slope: f64::NEG_INFINITY,
            };
        }
        if alpha.is_nan() {
            return WithSlope {
                value: f64::NAN,
                slope: f64::NAN,
            };
        }
        let u = (t.alpha_max - a).sqrt().min(t.u_max);
        let (p, dp) = t.force.eval(u);
        let inv_u = 1.0 / u;
        let value = a * p * inv_u;
        let slope = p * inv_u - 0.5 * a * (u * dp - p) * inv_u * inv_u * inv_u;
        WithSlope {
            value: sign * value,
            slope,
        }
    }

    #[inline]
    fn f2(&self, alpha: f64) -> WithSlope {
        self.even_function(&self.tables.f2, alpha)
    }

    /// `f3 = 0.5 E_s R_S/(f1² V)` ([`super::membrane`]), tabulated like `f2`.
    #[inline]
    fn f3(&self, alpha: f64) -> Option<WithSlope> {
        Some(self.even_function(&self.tables.f3, alpha))
    }
}

impl EllipsoidFamily {
    /// A tabulated function even in `alpha` (`f2`, `f3`: the mirror image `a1 <-> a2` leaves
    /// them unchanged): value and `d/dalpha = -f'(u)/(2u)` at `u = √(alpha_max - |alpha|)`;
    /// at the fold the slope is the infinite limit, a NaN input gives NaN.
    #[inline]
    fn even_function(&self, series: &Series, alpha: f64) -> WithSlope {
        let t = &*self.tables;
        let a = alpha.abs();
        let sign = if alpha < 0.0 { -1.0 } else { 1.0 };
        if alpha.is_nan() {
            return WithSlope {
                value: f64::NAN,
                slope: f64::NAN,
            };
        }
        let u = (t.alpha_max - a).max(0.0).sqrt().min(t.u_max);
        let (f, df) = series.eval(u);
        let slope = if u > 0.0 {
            -0.5 * df / u
        } else {
            -df.signum() * f64::INFINITY
        };
        WithSlope {
            value: f,
            slope: sign * slope,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::shape::rest_shape_root;

    /// The tables against direct evaluation at 199 irregular shapes per V*. `S` changes sign
    /// at the rest shape, so its error is judged relative to `|S|` where `|S|` is at least a
    /// tenth of its scale (the largest `|S|` below the rest shape), and relative to that
    /// scale elsewhere. Measured (V* = 0.6, 0.75, 0.9, 0.99): relative 9.9e-13, 6.0e-14,
    /// 1.8e-13, 9.6e-13; scaled 1.2e-12, 2.1e-13, 7.9e-13, 3.3e-12; f2 relative
    /// 1.4e-14 … 3.5e-14. Bounds: 3 to 5 times those.
    #[test]
    fn interpolant_matches_direct_evaluation() {
        for v in [0.6, 0.75, 0.9, 0.99] {
            let shape = EllipsoidFamily::new(v).unwrap();
            let fam = shape.family();
            let am = fam.alpha_max();
            let mut rows = Vec::new();
            let mut f3_rel = 0.0f64;
            for i in 1..200 {
                // irregular sample, away from the panel points
                let a =
                    am * (i as f64 / 200.0 + 1.3e-3 * (7.0 * i as f64).sin()).clamp(1e-3, 0.999);
                let direct = fam.at_alpha(a).unwrap();
                rows.push((a, direct, shape.restoring_force(a).value, shape.f2(a).value));
                let want = membrane::f3(direct.axes);
                let got = shape.f3(a).unwrap().value;
                f3_rel = f3_rel.max(((got - want) / want).abs());
            }
            let scale = rows
                .iter()
                .filter(|r| r.0 < fam.alpha_rest())
                .fold(0.0f64, |m, r| m.max(r.1.restoring_force.abs()));
            let (mut rel, mut scaled, mut f2_rel) = (0.0f64, 0.0f64, 0.0f64);
            for (_, direct, s, f) in &rows {
                let err = (s - direct.restoring_force).abs();
                scaled = scaled.max(err / scale);
                if direct.restoring_force.abs() >= 0.1 * scale {
                    rel = rel.max(err / direct.restoring_force.abs());
                }
                f2_rel = f2_rel.max(((f - direct.f2) / direct.f2).abs());
            }
            println!("V* = {v}: S rel {rel:.1e}, S scaled {scaled:.1e}, f2 rel {f2_rel:.1e}, f3 rel {f3_rel:.1e}");
            assert!(f3_rel < 1e-13, "V* = {v}: f3 rel err {f3_rel:e}");
            assert!(rel < 5e-12, "V* = {v}: S rel err {rel:e}");
            assert!(scaled < 1e-11, "V* = {v}: S scaled err {scaled:e}");
            assert!(f2_rel < 1e-13, "V* = {v}: f2 rel err {f2_rel:e}");
        }
    }

    /// Over V* = 0.60, 0.63, …, 0.99: alpha_max > alpha_rest > 0, S > 0 below the rest
    /// shape and S < 0 above it (on 400 points), f2 positive and increasing.
    #[test]
    fn signs_of_s_and_monotone_f2_over_the_range() {
        for k in 0..=13 {
            let v = (0.6 + 0.03 * k as f64).min(0.99);
            let shape = EllipsoidFamily::new(v).unwrap();
            let (am, ar) = (shape.alpha_max(), shape.alpha_rest());
            assert!(am > ar && ar > 0.0, "V* = {v}");
            let mut last = 0.0;
            for i in 1..400 {
                let a = am * i as f64 / 400.0;
                let s = shape.restoring_force(a).value;
                let expect_positive = a < ar;
                if (a - ar).abs() > 1e-9 {
                    assert_eq!(
                        s > 0.0,
                        expect_positive,
                        "V* = {v}: S({a}) = {s}, rest {ar}"
                    );
                }
                let f = shape.f2(a).value;
                assert!(f > last, "V* = {v}: f2 not increasing at {a}");
                last = f;
            }
        }
    }

    #[test]
    fn slopes_match_central_differences() {
        let shape = EllipsoidFamily::new(0.85).unwrap();
        let am = shape.alpha_max();
        for frac in [0.01, 0.2, 0.5, 0.8, 0.95, 0.999] {
            let a = am * frac;
            let h = 1e-6 * a.min(am - a);
            let s = shape.restoring_force(a);
            let fd = (shape.restoring_force(a + h).value - shape.restoring_force(a - h).value)
                / (2.0 * h);
            assert!(
                (s.slope - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "S' at {a}: {} vs {fd}",
                s.slope
            );
            for (name, func) in [
                ("f2", &(|x: f64| shape.f2(x)) as &dyn Fn(f64) -> WithSlope),
                ("f3", &|x: f64| shape.f3(x).unwrap()),
            ] {
                let f = func(a);
                let fd = (func(a + h).value - func(a - h).value) / (2.0 * h);
                assert!(
                    (f.slope - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{name}' at {a}: {} vs {fd}",
                    f.slope
                );
            }
        }
    }

    #[test]
    fn rest_shape_is_the_zero_of_the_interpolant() {
        for v in [0.6, 0.9, 0.99] {
            let shape = EllipsoidFamily::new(v).unwrap();
            let root = rest_shape_root(&shape);
            assert!(
                (root - shape.alpha_rest()).abs() < 1e-12,
                "V* = {v}: {root} vs {}",
                shape.alpha_rest()
            );
        }
    }

    #[test]
    fn ends_of_the_domain_give_no_nan() {
        let shape = EllipsoidFamily::new(0.9).unwrap();
        let am = shape.alpha_max();
        for a in [
            1e-300,
            1e-12,
            1e-6,
            am * (1.0 - 1e-15),
            f64::from_bits(am.to_bits() - 1),
        ] {
            let s = shape.restoring_force(a);
            let f = shape.f2(a);
            assert!(
                s.value.is_finite() && s.slope.is_finite(),
                "S at {a}: {s:?}"
            );
            assert!(
                f.value.is_finite() && f.slope.is_finite(),
                "f2 at {a}: {f:?}"
            );
        }
        let s = shape.restoring_force(0.0);
        assert_eq!(s.value, 0.0);
        assert!(shape.restoring_force(1e-12).value > 0.0);
        assert!(
            shape
                .restoring_force(f64::from_bits(am.to_bits() - 1))
                .value
                < -1e3
        );
        assert_eq!(shape.restoring_force(am).value, f64::NEG_INFINITY);
        assert_eq!(shape.restoring_force(1.0).value, f64::NEG_INFINITY);
        assert!(shape.f2(am).value.is_finite());
        // symmetry for negative alpha
        let (p, m) = (shape.restoring_force(0.1), shape.restoring_force(-0.1));
        assert_eq!(p.value, -m.value);
        assert_eq!(p.slope, m.slope);
        assert_eq!(shape.f2(0.1).value, shape.f2(-0.1).value);
        assert!(shape.restoring_force(f64::NAN).value.is_nan());
    }

    #[test]
    fn cache_shares_tables_and_rejects_bad_volumes() {
        let a = EllipsoidFamily::cached(0.93).unwrap();
        let b = EllipsoidFamily::cached(0.93).unwrap();
        assert!(a.shares_tables_with(&b));
        let c = EllipsoidFamily::cached(0.94).unwrap();
        assert!(!a.shares_tables_with(&c));
        let err = EllipsoidFamily::cached(0.5).unwrap_err().to_string();
        assert!(
            err.contains("reduced_volume") && err.contains("0.5") && err.contains("0.6"),
            "{err}"
        );
        assert!(EllipsoidFamily::new(1.0).is_err());
    }
}
