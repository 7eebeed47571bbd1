//! Many trajectories of one model at once: the batch kernel of our explicit pairs.
//!
//! An ensemble of starts, the initial angles of an attractor search, the seeds of a
//! fixed-point search: trajectories of the same model over the same stop times. The kernel
//! runs [`LANES`] of them per step attempt, one per lane of a [`Lanes`] value
//! ([`crate::model::lanes`]): the pair's step ([`EmbeddedPair::trial`]) and the model's
//! right-hand side ([`LaneField::rhs_lanes`]) are evaluated for all lanes together, while each
//! lane keeps its own time, step size, controller and stop (`Run`, the same per-trajectory
//! state machine the one-trajectory loop of [`super::explicit`] uses). After each attempt every
//! lane accepts or rejects on its own error; a lane whose trajectory reached its last stop (or
//! failed) takes the next start from the queue, and once the queue is empty an idle lane
//! repeats a busy neighbour's step and its result is discarded (masked).
//!
//! Every operation of the step is lane-wise and in the order of the scalar step, and the
//! decisions are the scalar loop's, so each trajectory gets exactly the bits (states, step and
//! evaluation counts) of [`super::explicit::solve`] on its own, in any lane, next to any
//! neighbours, on any thread (tested). [`solve_batch_parallel`] spreads chunks of starts over
//! the thread pool; the result does not depend on the thread count either.
//!
//! A trajectory's [`super::Stats::wall_seconds`] is the time from its start to its end in its
//! lane, which it shared with the other lanes (so the walls of a batch add up to more than
//! the batch took).
//!
//! On x86-64 CPUs with AVX2 the kernel is compiled a second time with AVX2 enabled and chosen
//! at run time (no FMA, so the same bits).

use super::explicit::{Control, EmbeddedPair, Proposal, Run, Stages, MAX_STAGES};
use super::{IntegrateError, Solution};
use crate::model::lanes::{LaneField, Lanes, LANES};
use crate::parallel::*;

/// Most starts per task of [`solve_batch_parallel`]: four lane groups, so that a task's lanes
/// stay busy while its trajectories end at different times.
pub const STARTS_PER_TASK: usize = 4 * LANES;

/// Fewer starts than this run one after another through [`super::explicit::solve`] rather than
/// in a lane group: an attempt on all [`LANES`] lanes costs about what four one-trajectory
/// attempts cost (the lane kernel is 1.4-2.4x faster than one by one on eight starts,
/// `vesicle bench batch`), so a group with fewer busy lanes loses. The result is the same.
pub const MIN_LANE_STARTS: usize = LANES / 2;

/// One result per start, in input order: what [`super::explicit::solve`] returns for it.
pub type BatchResult<const N: usize> = Vec<Result<Solution<N>, IntegrateError>>;

/// Integrates every start `y0 in starts` from `t0` onto every stop time with pair `P`,
/// [`LANES`] trajectories per step attempt, on the calling thread (module docs).
pub fn solve_batch<P: EmbeddedPair, const N: usize, M: LaneField<N>>(
    model: &M,
    t0: f64,
    starts: &[[f64; N]],
    stops: &[f64],
    c: &Control,
) -> BatchResult<N> {
    if starts.len() < MIN_LANE_STARTS {
        return starts
            .iter()
            .map(|y0| super::explicit::solve::<P, N, M>(model, t0, *y0, stops, c))
            .collect();
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above), the only requirement of `lanes_avx2`.
        return unsafe { lanes_avx2::<P, N, M>(model, t0, starts, stops, c) };
    }
    lanes::<P, N, M>(model, t0, starts, stops, c)
}

/// [`solve_batch`] over chunks of starts on the thread pool (in order): at most
/// [`STARTS_PER_TASK`] and at least one lane group per chunk, and about four chunks per thread
/// where the starts allow it, so that the pool has work to balance (32 starts on two threads:
/// four chunks of eight). The chunking does not change any result.
pub fn solve_batch_parallel<P: EmbeddedPair, const N: usize, M: LaneField<N>>(
    model: &M,
    t0: f64,
    starts: &[[f64; N]],
    stops: &[f64],
    c: &Control,
) -> BatchResult<N> {
    let per_task = starts
        .len()
        .div_ceil(4 * current_num_threads())
        .next_multiple_of(LANES)
        .clamp(LANES, STARTS_PER_TASK);
    let chunks: Vec<&[[f64; N]]> = starts.chunks(per_task).collect();
    let parts: Vec<BatchResult<N>> = chunks
        .into_par_iter()
        .map(|chunk| solve_batch::<P, N, M>(model, t0, chunk, stops, c))
        .collect();
    parts.into_iter().flatten().collect()
}

/// [`lanes`] compiled with AVX2 enabled (module docs).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn lanes_avx2<P: EmbeddedPair, const N: usize, M: LaneField<N>>(
    model: &M,
    t0: f64,
    starts: &[[f64; N]],
    stops: &[f64],
    c: &Control,
) -> BatchResult<N> {
    lanes::<P, N, M>(model, t0, starts, stops, c)
}

/// The body of [`solve_batch`].
#[inline(always)]
fn lanes<P: EmbeddedPair, const N: usize, M: LaneField<N>>(
    model: &M,
    t0: f64,
    starts: &[[f64; N]],
    stops: &[f64],
    c: &Control,
) -> BatchResult<N> {
    let mut results: Vec<Option<Result<Solution<N>, IntegrateError>>> =
        starts.iter().map(|_| None).collect();
    let mut busy: [Option<(usize, Run<'_, N>)>; LANES] = Default::default();
    let mut queue = 0;
    let mut k: Stages<N, Lanes> = [[Lanes::splat(0.0); N]; MAX_STAGES];
    loop {
        // Every lane to its next attempt, taking new starts as trajectories end.
        let mut proposals: [Option<Proposal>; LANES] = [None; LANES];
        for l in 0..LANES {
            while proposals[l].is_none() {
                let Some((_, run)) = busy[l].as_mut() else {
                    let Some(y0) = starts.get(queue) else { break };
                    match Run::start(model, P::ORDER, P::CONTROL_ORDER, t0, *y0, stops, c) {
                        Ok(run) => busy[l] = Some((queue, run)),
                        Err(e) => results[queue] = Some(Err(e)),
                    }
                    queue += 1;
                    continue;
                };
                match run.propose(P::EVALS_PER_STEP) {
                    Ok(Some(p)) => proposals[l] = Some(p),
                    Ok(None) => {
                        if let Some((j, run)) = busy[l].take() {
                            let (y, _, _, stats) = run.finish();
                            results[j] = Some(Ok(Solution {
                                t: stops.to_vec(),
                                y,
                                stats,
                            }));
                        }
                    }
                    Err(e) => {
                        if let Some((j, _)) = busy[l].take() {
                            results[j] = Some(Err(e));
                        }
                    }
                }
            }
        }
        let Some(any) = proposals.iter().position(Option::is_some) else {
            break;
        };
        // One step attempt for all lanes; an idle lane repeats lane `any`'s.
        let zero = Lanes::splat(0.0);
        let (mut t, mut h, mut y, mut f) = (zero, zero, [zero; N], [zero; N]);
        for l in 0..LANES {
            let from = if proposals[l].is_some() { l } else { any };
            if let (Some((_, run)), Some(p)) = (busy[from].as_ref(), proposals[from]) {
                t.0[l] = run.t;
                h.0[l] = p.h;
                for n in 0..N {
                    y[n].0[l] = run.y[n];
                    f[n].0[l] = run.f[n];
                }
            }
        }
        let trial = P::trial::<Lanes, N, M>(model, t, &y, &f, h, c.rtol, c.atol, &mut k);
        for l in 0..LANES {
            let (Some(p), Some((_, run))) = (proposals[l], busy[l].as_mut()) else {
                continue;
            };
            let err = trial.err.0[l];
            if trial.outside[l] {
                run.halve(p);
            } else if err <= 1.0 {
                let y_new = std::array::from_fn(|n| trial.y[n].0[l]);
                let f_new = std::array::from_fn(|n| trial.f[n].0[l]);
                run.accept(p, err, y_new, f_new);
            } else {
                run.reject(p, err);
            }
        }
    }
    results
        .into_iter()
        .map(|r| r.expect("the batch loop runs every start to an end"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::explicit::solve;
    use crate::integrate::{dop853::Dop853, verner7::Verner7, verner9::Verner9, Controller};
    use crate::model::{Deformable, FixedShape, PaperFitV09, ShearProtocol, Viscosities};

    fn control(rtol: f64, controller: Controller) -> Control {
        Control {
            rtol,
            atol: rtol * 1e-2,
            max_steps: 200_000,
            controller,
        }
    }

    /// Each trajectory of a batch is the one-trajectory solve bit for bit (states, step,
    /// rejection and evaluation counts), for every pair and controller, with starts that end
    /// at different times (a start outside the domain fails at once, a tiny step bound makes
    /// some fail on the way), so lanes refill, idle and mask; and the parallel split agrees.
    fn check<P: EmbeddedPair, const N: usize, M: LaneField<N>>(
        model: &M,
        starts: &[[f64; N]],
        stops: &[f64],
        c: &Control,
    ) {
        let batch = solve_batch::<P, N, M>(model, 0.0, starts, stops, c);
        let parallel = solve_batch_parallel::<P, N, M>(model, 0.0, starts, stops, c);
        assert_eq!(batch.len(), starts.len());
        for (i, y0) in starts.iter().enumerate() {
            let alone = solve::<P, N, M>(model, 0.0, *y0, stops, c);
            for got in [&batch[i], &parallel[i]] {
                match (&alone, got) {
                    (Ok(a), Ok(b)) => {
                        let bits = |s: &Solution<N>| {
                            s.y.iter().map(|y| y.map(f64::to_bits)).collect::<Vec<_>>()
                        };
                        assert_eq!(bits(a), bits(b), "start {i}: {y0:?}");
                        assert_eq!(
                            (a.stats.steps, a.stats.rejected, a.stats.rhs_evals),
                            (b.stats.steps, b.stats.rejected, b.stats.rhs_evals),
                            "start {i}"
                        );
                    }
                    (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "start {i}"),
                    (a, b) => panic!("start {i}: alone {a:?}, batch {b:?}"),
                }
            }
        }
    }

    #[test]
    fn batch_is_each_trajectory_alone_bit_for_bit() {
        let v = Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        };
        let shear = ShearProtocol {
            mean: 1.0,
            amplitude: 0.8,
            frequency: 0.1,
        };
        let model = Deformable::new(PaperFitV09, v, shear);
        // 37 starts (not a multiple of the lanes), one outside the domain, spread in theta
        // and alpha so that step sequences differ.
        let mut starts: Vec<[f64; 2]> = (0..36)
            .map(|i| [0.05 + 0.3 * (i as f64 / 36.0), -1.5 + 0.09 * i as f64])
            .collect();
        starts.insert(5, [0.4, 0.0]);
        let stops: Vec<f64> = (1..=12).map(|i| 2.5 * i as f64).collect();
        for controller in Controller::ALL {
            for rtol in [1e-5, 1e-9] {
                let c = control(rtol, controller);
                check::<Dop853, 2, _>(&model, &starts, &stops, &c);
                check::<Verner7, 2, _>(&model, &starts, &stops, &c);
                check::<Verner9, 2, _>(&model, &starts, &stops, &c);
            }
        }
        // A step bound that some trajectories reach and others do not.
        let tight = Control {
            max_steps: 60,
            ..control(1e-8, Controller::Pi)
        };
        check::<Dop853, 2, _>(&model, &starts, &stops, &tight);
        // The fixed-shape model (the lane defaults).
        let jeffery = FixedShape::jeffery(&PaperFitV09, shear);
        let thetas: Vec<[f64; 1]> = (0..19).map(|i| [0.3 * i as f64 - 2.0]).collect();
        check::<Dop853, 1, _>(&jeffery, &thetas, &stops, &control(1e-9, Controller::Pi));
    }

    /// The AVX2 build and the baseline build of the kernel give the same bits.
    #[test]
    fn dispatched_kernel_matches_the_baseline() {
        let v = Viscosities {
            eta_in: 7.0,
            eta_mb: 0.0,
        };
        let model = Deformable::new(PaperFitV09, v, ShearProtocol::oscillatory(1.0, 0.05));
        let starts: Vec<[f64; 2]> = (0..20).map(|i| [0.2, 0.15 * i as f64]).collect();
        let stops = [20.0, 40.0];
        let c = control(1e-8, Controller::Pi);
        let a = solve_batch::<Dop853, 2, _>(&model, 0.0, &starts, &stops, &c);
        let b = lanes::<Dop853, 2, _>(&model, 0.0, &starts, &stops, &c);
        for (a, b) in a.iter().zip(&b) {
            let (a, b) = (a.as_ref().unwrap(), b.as_ref().unwrap());
            assert_eq!(a.y, b.y);
            assert_eq!(a.stats.rhs_evals, b.stats.rhs_evals);
        }
    }
}
