//! Eight SDE paths per step: the lane kernel of the ensembles.
//!
//! Every path of an ensemble takes the same fixed steps (same grid, same stop times), so
//! [`LANES`] of them advance together: one step of the method ([`SdeIntegrator::step`],
//! the same generic formula a single path runs) on a [`Lanes`] value, each lane with its own
//! random stream ([`StreamRng`]). For a drift linear in the shear rate,
//! `v(t, theta) = gamma(t) w(theta)` ([`ShearDrivenSde`]), the shear rate is evaluated once
//! per step for all lanes ([`LANES`] step times at a time), and `w` lane-wise with [`cos`],
//! a polynomial the compiler vectorises (libm's `cos` is one call per value); eight lanes
//! give the out-of-order core independent chains to overlap. On x86-64 CPUs with AVX2 the
//! kernel is compiled a second time with AVX2 enabled and chosen at run time (same bits). A
//! lane's arithmetic never reads another lane, so a path gives the same bits in any lane,
//! with any neighbours, on any thread.

use super::rng::StreamRng;
use super::{steps_for, SdeIntegrator, ShearDrivenSde, StageTime};
use crate::error::IntegrateError;
use crate::model::{DomainViolation, ShearProtocol};
use std::f64::consts::PI;
use std::ops::{Add, Mul, Sub};

/// Paths per lane group.
pub const LANES: usize = 8;

/// One `f64` per path of a lane group; arithmetic is lane-wise IEEE (no fused operations),
/// so each lane computes exactly what the same expression on one `f64` computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes(pub [f64; LANES]);

impl Lanes {
    /// Every lane `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self([v; LANES])
    }
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Self(std::array::from_fn(|l| f(self.0[l], o.0[l])))
    }
}

impl From<f64> for Lanes {
    #[inline(always)]
    fn from(v: f64) -> Self {
        Self::splat(v)
    }
}
impl Add for Lanes {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.zip(o, |a, b| a + b)
    }
}
impl Sub for Lanes {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self.zip(o, |a, b| a - b)
    }
}
impl Mul for Lanes {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self.zip(o, |a, b| a * b)
    }
}

/// Largest `|x|` for which [`sin_cos`]'s reduction is exact (`q DP1` exact for
/// `|q| < 2^26`, `q = round(2x/pi)`); beyond it a lane falls back to libm.
const REDUCTION_LIMIT: f64 = 1.0e8;

/// `(sin x, cos x)` lane-wise, to about 1 ulp (checked against libm in the tests).
///
/// Cody–Waite reduction by quadrants, `x = q pi/2 + r`, `|r| <= pi/4`, with `pi/2` split in
/// three parts (`DP1 + DP2 + DP3`, the first two with 26 significant bits so `q DP1`,
/// `q DP2` are exact), then the minimax polynomials of S. L. Moshier's Cephes library
/// (`sin.c`, "Cephes Mathematical Library", 1984–1992; also the coefficients of A. Fog's
/// vector class library) on `[0, pi/4]`:
///
/// ```text
/// sin r = r + r z P(z),   cos r = 1 - z/2 + z^2 Q(z),   z = r^2
/// sin x = (+s, +c, -s, -c)[q mod 4],   cos x = (+c, -s, -c, +s)[q mod 4]
/// ```
/// `q` is rounded with the `1.5 * 2^52` shift (no SSE4.1 `round` needed), and `q mod 4` read
/// from the low bits of the shifted value, so the whole body is branch-free and vectorises.
/// A lane with `|x| > 1e8` or non-finite `x` gets libm's value (NaN for NaN and infinities).
#[inline(always)]
pub fn sin_cos(x: Lanes) -> (Lanes, Lanes) {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    const DP1: f64 = 2.0 * 7.85398125648498535156e-1;
    const DP2: f64 = 2.0 * 3.77489470793079817668e-8;
    const DP3: f64 = 2.0 * 2.69515142907905952645e-15;
    const SIN: [f64; 6] = [
        1.58962301576546568060e-10,
        -2.50507477628578072866e-8,
        2.75573136213857245213e-6,
        -1.98412698295895385996e-4,
        8.33333333332211858878e-3,
        -1.66666666666666307295e-1,
    ];
    const COS: [f64; 6] = [
        -1.13585365213876817300e-11,
        2.08757008419747316778e-9,
        -2.75573141792967388112e-7,
        2.48015872888517045348e-5,
        -1.38888888888730564116e-3,
        4.16666666666665929218e-2,
    ];
    let mut s_out = [0.0; LANES];
    let mut c_out = [0.0; LANES];
    for l in 0..LANES {
        let shifted = x.0[l] * std::f64::consts::FRAC_2_PI + SHIFT;
        let q = shifted - SHIFT;
        let quadrant = shifted.to_bits();
        let r = ((x.0[l] - q * DP1) - q * DP2) - q * DP3;
        let z = r * r;
        let mut p = SIN[0];
        let mut c = COS[0];
        for k in 1..6 {
            p = p * z + SIN[k];
            c = c * z + COS[k];
        }
        let s = r + r * z * p;
        let c = (1.0 - 0.5 * z) + z * z * c;
        // odd quadrant: sin and cos swap
        let odd = 0u64.wrapping_sub(quadrant & 1);
        let (sb, cb) = (s.to_bits(), c.to_bits());
        let sin_bits = (cb & odd) | (sb & !odd);
        let cos_bits = (sb & odd) | (cb & !odd);
        s_out[l] = f64::from_bits(sin_bits ^ ((quadrant & 2) << 62));
        c_out[l] = f64::from_bits(cos_bits ^ ((quadrant.wrapping_add(1) & 2) << 62));
    }
    for l in 0..LANES {
        if x.0[l].is_nan() || x.0[l].abs() > REDUCTION_LIMIT {
            (s_out[l], c_out[l]) = x.0[l].sin_cos();
        }
    }
    (Lanes(s_out), Lanes(c_out))
}

/// `cos x` lane-wise ([`sin_cos`]).
#[inline(always)]
pub fn cos(x: Lanes) -> Lanes {
    sin_cos(x).1
}

/// [`ShearProtocol::rate`] at four times, with the lane sine ([`sin_cos`]).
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

/// Steps whose shear rates are computed together before they are taken.
const BLOCK: usize = 64;

/// How one lane group ended: its steps, and for each lane the first failure, if any.
#[derive(Debug)]
pub struct LaneOutcome {
    /// Steps taken (the same for every lane).
    pub steps: u64,
    /// `Some(error)` for a lane whose state stopped being finite (status of that path).
    pub failed: [Option<IntegrateError>; LANES],
}

/// Integrates [`LANES`] paths from `(t0, x0)` on the grid of [`super::integrate_path`]
/// (between stops `a < b`, `n = steps_for(b - a, dt)` steps of `h = (b - a)/n` at
/// `t = a + k h`) and writes each stop's state into `out` (`out.len() == stops.len()`).
/// Lane `l` draws one standard normal per step from `rngs[l]`; its increment is
/// `sigma sqrt(h) Z`. A lane whose state is not finite at a stop is reported in
/// [`LaneOutcome::failed`] (with the start of that interval, as a single path reports it)
/// and keeps running as NaN without touching the others.
#[allow(clippy::too_many_arguments)]
pub fn integrate_lanes<I: SdeIntegrator, P: ShearDrivenSde>(
    method: &I,
    problem: &P,
    t0: f64,
    x0: Lanes,
    stops: &[f64],
    dt: f64,
    out: &mut [Lanes],
    rngs: &mut [StreamRng; LANES],
) -> Result<LaneOutcome, IntegrateError> {
    super::check_grid(t0, stops, dt, out.len())?;
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above), the only requirement of `advance_avx2`.
        return Ok(unsafe { advance_avx2(method, problem, t0, x0, stops, dt, out, rngs) });
    }
    Ok(advance(method, problem, t0, x0, stops, dt, out, rngs))
}

/// [`advance`] compiled with AVX2 enabled, so the lane loops use 4-wide registers. Without
/// FMA (not enabled: Rust never contracts `a * b + c` by itself) every operation is the same
/// IEEE operation as in the baseline build, so the bits are those of [`advance`] (tested).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn advance_avx2<I: SdeIntegrator, P: ShearDrivenSde>(
    method: &I,
    problem: &P,
    t0: f64,
    x0: Lanes,
    stops: &[f64],
    dt: f64,
    out: &mut [Lanes],
    rngs: &mut [StreamRng; LANES],
) -> LaneOutcome {
    advance(method, problem, t0, x0, stops, dt, out, rngs)
}

/// The body of [`integrate_lanes`], on checked arguments.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn advance<I: SdeIntegrator, P: ShearDrivenSde>(
    method: &I,
    problem: &P,
    t0: f64,
    x0: Lanes,
    stops: &[f64],
    dt: f64,
    out: &mut [Lanes],
    rngs: &mut [StreamRng; LANES],
) -> LaneOutcome {
    let shear = problem.shear();
    let sigma = problem.sigma();
    let mut failed: [Option<IntegrateError>; LANES] = Default::default();
    let (mut a, mut x, mut steps) = (t0, x0, 0u64);
    let mut rate_start = [0.0; BLOCK];
    let mut rate_end = [0.0; BLOCK];
    for (slot, &b) in out.iter_mut().zip(stops) {
        if b > a {
            let n = steps_for(b - a, dt);
            let h = (b - a) / n as f64;
            let sqrt_h = h.sqrt();
            let mut k0 = 0u64;
            while k0 < n {
                let len = (n - k0).min(BLOCK as u64) as usize;
                for j in (0..len).step_by(LANES) {
                    let t = Lanes(std::array::from_fn(|l| {
                        a + (k0 + (j + l) as u64) as f64 * h
                    }));
                    let start = shear_rate(&shear, t);
                    let end = shear_rate(&shear, t + Lanes::splat(h));
                    rate_start[j..j + LANES].copy_from_slice(&start.0);
                    rate_end[j..j + LANES].copy_from_slice(&end.0);
                }
                for j in 0..len {
                    let z = Lanes(std::array::from_fn(|l| rngs[l].normal()));
                    let noise = Lanes::splat(sigma) * (Lanes::splat(sqrt_h) * z);
                    let (g0, g1) = (rate_start[j], rate_end[j]);
                    x = method.step(h, x, noise, |stage, y| {
                        let g = match stage {
                            StageTime::Start => g0,
                            StageTime::End => g1,
                        };
                        Lanes::splat(g) * problem.drift_per_shear(y)
                    });
                }
                k0 += len as u64;
            }
            steps += n;
            for l in 0..LANES {
                if failed[l].is_none() && !x.0[l].is_finite() {
                    failed[l] = Some(IntegrateError::DomainExit {
                        t: a,
                        state: vec![x.0[l]],
                        reason: DomainViolation::NonFinite,
                    });
                }
            }
            a = b;
        }
        *slot = x;
    }
    LaneOutcome { steps, failed }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::sde::{heun::Heun, AdditiveNoise};
    use crate::model::{FixedShape, PaperFitV09};

    /// The run-time chosen kernel (AVX2 where the CPU has it) and the baseline build of the
    /// same body give the same bits, over 2000 steps of noisy Jeffery paths in every lane.
    #[test]
    fn dispatched_kernel_matches_the_baseline() {
        let p = AdditiveNoise {
            model: FixedShape::jeffery(&PaperFitV09, ShearProtocol::oscillatory(1.0, 0.1)),
            diffusion: 0.05,
        };
        let x0 = Lanes(std::array::from_fn(|l| 0.1 * l as f64 - 0.3));
        let stops = [3.0, 10.0];
        let run = |dispatch: bool| {
            let mut rngs = std::array::from_fn(|l| StreamRng::new(4, l as u64));
            let mut out = [Lanes::splat(0.0); 2];
            if dispatch {
                integrate_lanes(&Heun, &p, 0.0, x0, &stops, 5e-3, &mut out, &mut rngs).unwrap();
            } else {
                advance(&Heun, &p, 0.0, x0, &stops, 5e-3, &mut out, &mut rngs);
            }
            out.map(|v| v.0.map(f64::to_bits))
        };
        assert_eq!(run(true), run(false));
    }

    /// The lane sine and cosine against libm on 2e5 points in [-200, 200] (the angles and
    /// shear phases of the ensembles) and on a few far ones: Cephes states a peak relative
    /// error of ~2.2e-16 on [-pi/4, pi/4]; after the exact reduction, |error| <= 2 ulp of 1
    /// (4.4e-16) is the budget (either side may be 1 ulp off the true value).
    #[test]
    fn sin_cos_matches_libm() {
        let mut worst: f64 = 0.0;
        let pad = |x: [f64; 4]| Lanes(std::array::from_fn(|l| x[l % 4]));
        let mut check = |x: [f64; 4]| {
            let (s, c) = sin_cos(pad(x));
            for l in 0..4 {
                let (es, ec) = x[l].sin_cos();
                worst = worst.max((s.0[l] - es).abs()).max((c.0[l] - ec).abs());
            }
        };
        for i in 0..50_000 {
            let base = -200.0 + 400.0 * (i as f64) / 50_000.0;
            check([base, base + 1e-3, -base * 0.37, base * 1e-4]);
        }
        check([1e7 + 0.3, -3e7, 9.9e7, 12345.678]);
        assert!(worst <= 4.5e-16, "worst |error| {worst:e}");
        // quadrant signs at exact multiples and the fallback beyond the reduction range
        let (s, c) = sin_cos(pad([0.0, PI / 2.0, PI, -PI / 2.0]));
        assert_eq!(
            s.0[..4].iter().map(|v| v.signum()).collect::<Vec<_>>(),
            [1.0, 1.0, 1.0, -1.0]
        );
        assert!((c.0[2] + 1.0).abs() < 1e-15 && (s.0[1] - 1.0).abs() < 1e-15);
        let (s, c) = sin_cos(pad([1e12, f64::NAN, f64::INFINITY, -1e9]));
        assert_eq!(s.0[0], 1e12f64.sin());
        assert_eq!(c.0[3], (-1e9f64).cos());
        assert!(s.0[1].is_nan() && c.0[2].is_nan());
    }
}
