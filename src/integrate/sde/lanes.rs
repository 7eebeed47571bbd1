//! Eight SDE paths per step: the lane kernel of the ensembles (the value type, [`Lanes`], and
//! its sine are in [`crate::model::lanes`]).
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
pub use crate::model::lanes::{cos, shear_rate, sin_cos, Lanes, LANES};
use crate::model::DomainViolation;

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
                    // `inline(always)`: a closure does not inherit `advance_avx2`'s target
                    // features, so left to itself it stays a call compiled for the baseline
                    // (2-wide SSE2 `cos`): 31 ns per trajectory-step, 20 ns inlined (issue 14).
                    x = method.step(
                        h,
                        x,
                        noise,
                        #[inline(always)]
                        |stage, y| {
                            let g = match stage {
                                StageTime::Start => g0,
                                StageTime::End => g1,
                            };
                            Lanes::splat(g) * problem.drift_per_shear(y)
                        },
                    );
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
    use crate::model::{FixedShape, PaperFitV09, ShearProtocol};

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
}
