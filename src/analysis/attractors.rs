//! Attractors of the stroboscopic map and their basins (paper Sec. IV, Figs. 4 and 5).
//!
//! Each initial condition `(alpha_int, theta_int)` at `t = 0` is iterated with the
//! [`StroboscopicMap`] until its samples converge to a `p`-cycle of the map ([`converge`]),
//! the limit cycles are clustered modulo pi, each cluster's stability is checked with the
//! Floquet multipliers of `P^p` (variational equations), and each attractor gets its class
//! ([`CycleClass`]) from one period of its trajectory.
//!
//! **Convergence criterion** (a stated, testable rule). After every chunk of periods, for
//! `p = 1..=max_cycle` with `e_j = |y_j - y_{j-p}|` (max norm, theta modulo pi): the samples
//! have converged to a `p`-cycle when, at the last two samples `j = n, n - 1`, either
//! `e_j < stationary` (the map no longer moves them: the integrator's noise floor) or the
//! contraction ratio `r = e_j / e_{j-p} < 1` and the geometric estimate of the remaining
//! distance to the limit, `e_j r / (1 - r)`, is below `tol`. The smallest such `p` is the
//! cycle's period. Runs that hit `max_periods` are reported as unconverged; runs that leave
//! the model's domain (through the sphere, past `alpha_max`) are reported with the reason.

use super::strobe::{eigenvalues, reduce_theta_over_pi, state_distance, StroboscopicMap};
use crate::error::IntegrateError;
use crate::integrate::Integrator;
use crate::model::{LaneField, ShearProtocol, VectorField};
use crate::parallel::*;
use serde::Serialize;
use std::f64::consts::PI;

/// Convergence settings of [`converge`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConvergenceOptions {
    /// Cap on the number of periods per initial condition.
    pub max_periods: usize,
    /// Periods per integration chunk (the criterion is checked after each).
    pub chunk: usize,
    /// Longest cycle of the map looked for.
    pub max_cycle: usize,
    /// Bound on the estimated distance to the limit.
    pub tol: f64,
    /// Step below which the samples count as stationary.
    pub stationary: f64,
}

impl Default for ConvergenceOptions {
    /// `tol = 1e-7`, `stationary = 1e-8`. The adaptive integrator's step sequence depends
    /// discontinuously on the state, so the numerical map jitters at its noise floor, about
    /// `rtol` times the square root of the steps per period (1e-10 to 1e-9 at rtol = 1e-10
    /// over long periods): a floor of 1e-10 was observed never to be reached at f = 0.003,
    /// gamma_m = 2, so `stationary` sits above the noise and ten times below `tol`. Both are
    /// far below the separation of distinct attractors (> 1e-2).
    fn default() -> Self {
        Self {
            max_periods: 4000,
            chunk: 25,
            max_cycle: 8,
            tol: 1e-7,
            stationary: 1e-8,
        }
    }
}

/// A converged cycle of the stroboscopic map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapCycle<const N: usize> {
    /// The `p` points of the cycle, the first being the last sample of the run minus `p - 1`.
    #[serde(skip)]
    pub points: Vec<[f64; N]>,
    /// Its period `p` in shear periods.
    pub period: usize,
    /// Pi-rotations of theta per cycle: `round((theta_{n+p} - theta_n)/pi)`.
    pub winding: i64,
    /// Periods integrated until convergence.
    pub periods_used: usize,
}

/// The fate of one initial condition.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome<const N: usize> {
    /// Converged to a cycle of the map.
    Converged(MapCycle<N>),
    /// Not converged within `max_periods`.
    Unconverged {
        /// The last sample.
        last: [f64; N],
    },
    /// The trajectory failed (left the domain, or the integrator gave up).
    Failed {
        /// What happened.
        reason: String,
    },
}

/// Iterates the map from `y0` until its samples converge (module docs), in chunks that each
/// restart at `t = 0` (the map does not depend on `n`).
pub fn converge<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    y0: [f64; N],
    opts: &ConvergenceOptions,
) -> Outcome<N> {
    let mut ys: Vec<[f64; N]> = vec![y0];
    loop {
        let Some(chunk) = next_chunk(&ys, opts) else {
            return unconverged(&ys);
        };
        let last = *ys.last().expect("non-empty");
        if let Some(outcome) = advance(&mut ys, map.iterate(last, chunk), map.theta_idx, opts) {
            return outcome;
        }
    }
}

/// [`converge`] from each of `starts`, in order, bit for bit the same: the starts not yet
/// converged advance together, one chunk at a time, through
/// [`StroboscopicMap::iterate_many`] (lane batches for our explicit pairs, on the thread
/// pool); `tick` is called as each start ends.
pub fn converge_many<const N: usize, M: LaneField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    starts: &[[f64; N]],
    opts: &ConvergenceOptions,
    tick: &(dyn Fn() + Sync),
) -> Vec<Outcome<N>> {
    let mut ys: Vec<Vec<[f64; N]>> = starts.iter().map(|y0| vec![*y0]).collect();
    let mut outcomes: Vec<Option<Outcome<N>>> = vec![None; starts.len()];
    loop {
        let open: Vec<usize> = (0..starts.len())
            .filter(|&i| outcomes[i].is_none())
            .collect();
        // Every open start has taken the same chunks, so they all take the same next one.
        let Some(&first) = open.first() else { break };
        let Some(chunk) = next_chunk(&ys[first], opts) else {
            for &i in &open {
                outcomes[i] = Some(unconverged(&ys[i]));
                tick();
            }
            break;
        };
        let lasts: Vec<[f64; N]> = open
            .iter()
            .map(|&i| *ys[i].last().expect("non-empty"))
            .collect();
        for (&i, more) in open.iter().zip(map.iterate_many(&lasts, chunk)) {
            outcomes[i] = advance(&mut ys[i], more, map.theta_idx, opts);
            if outcomes[i].is_some() {
                tick();
            }
        }
    }
    outcomes
        .into_iter()
        .map(|o| o.expect("the loop ends every start"))
        .collect()
}

/// The number of periods of the next chunk, `None` once `max_periods` are integrated.
fn next_chunk<const N: usize>(ys: &[[f64; N]], opts: &ConvergenceOptions) -> Option<usize> {
    let done = ys.len() - 1;
    (done < opts.max_periods).then(|| opts.chunk.max(1).min(opts.max_periods - done))
}

/// The outcome of a start that reached `max_periods` without converging.
fn unconverged<const N: usize>(ys: &[[f64; N]]) -> Outcome<N> {
    Outcome::Unconverged {
        last: *ys.last().expect("non-empty"),
    }
}

/// Appends a chunk's samples `more` (the chunk's start first) to `ys` and tests for a cycle of
/// period `1..=max_cycle` (module docs): `Some(outcome)` once the start has ended (converged
/// or failed).
fn advance<const N: usize>(
    ys: &mut Vec<[f64; N]>,
    more: Result<Vec<[f64; N]>, IntegrateError>,
    ti: usize,
    opts: &ConvergenceOptions,
) -> Option<Outcome<N>> {
    match more {
        Ok(more) => ys.extend_from_slice(&more[1..]),
        Err(e) => {
            return Some(Outcome::Failed {
                reason: failure_reason(&e),
            })
        }
    }
    let n = ys.len() - 1;
    for p in 1..=opts.max_cycle {
        if n < 3 * p + 1 {
            break;
        }
        let ok = (0..2).all(|back| {
            let j = n - back;
            let e1 = state_distance(&ys[j], &ys[j - p], ti);
            let e0 = state_distance(&ys[j - p], &ys[j - 2 * p], ti);
            if e1 < opts.stationary {
                return true;
            }
            let r = if e0 > 0.0 { e1 / e0 } else { f64::INFINITY };
            r < 1.0 && e1 * r / (1.0 - r) < opts.tol
        });
        if ok {
            let winding = ((ys[n][ti] - ys[n - p][ti]) / PI).round() as i64;
            return Some(Outcome::Converged(MapCycle {
                points: ys[n + 1 - p..=n].to_vec(),
                period: p,
                winding,
                periods_used: n,
            }));
        }
    }
    None
}

/// A short machine-readable reason for a failed trajectory.
pub fn failure_reason(e: &IntegrateError) -> String {
    match e {
        IntegrateError::DomainExit { reason, .. } => match reason {
            crate::model::DomainViolation::ThroughSphere => "through-sphere".into(),
            crate::model::DomainViolation::PastMaximalExtension => "past-alpha-max".into(),
            crate::model::DomainViolation::NonFinite => "non-finite".into(),
        },
        IntegrateError::StepSizeUnderflow { .. } => "step-size-underflow".into(),
        IntegrateError::TooManySteps { .. } => "too-many-steps".into(),
        other => format!("integrator: {other}"),
    }
}

/// The kind of a limit cycle, named after the steady-flow motion it is based on (Sec. IV).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, PartialOrd, Ord)]
pub enum CycleClass {
    /// Theta swings with the shear like the TT angle: up towards `+theta_0` while the shear is
    /// positive, back while it is negative (or, when the shear never reverses, oscillates
    /// around the TT angle).
    #[serde(rename = "TT-based")]
    TtBased,
    /// Theta turns clockwise while the shear is positive and back while it is negative, or
    /// rotates by multiples of pi per cycle.
    #[serde(rename = "TB-based")]
    TbBased,
    /// Theta turns more than twice per shear period (its own oscillation on top of the
    /// shear's).
    #[serde(rename = "SW-based")]
    SwBased,
    /// The cycle around `theta = -pi/2` (between `-theta_0` and `theta_0 - pi`).
    #[serde(rename = "around-minus-half-pi")]
    AroundMinusHalfPi,
}

/// Number of turning points of a cyclic sequence, counted with hysteresis `delta` (a turn
/// counts once the sequence has moved back by more than `delta` from its extremum).
pub fn cyclic_turns(x: &[f64], delta: f64) -> usize {
    let n = x.len();
    if n < 3 {
        return 0;
    }
    // Two passes around the cycle; turns are counted in the second.
    let mut dir = 0i8;
    let mut ext = x[0];
    let mut turns = 0;
    for k in 1..2 * n {
        let v = x[k % n];
        let counting = k >= n;
        match dir {
            0 => {
                if v > ext + delta {
                    dir = 1;
                    ext = v;
                } else if v < ext - delta {
                    dir = -1;
                    ext = v;
                }
            }
            1 => {
                if v > ext {
                    ext = v;
                } else if v < ext - delta {
                    dir = -1;
                    ext = v;
                    turns += counting as usize;
                }
            }
            _ => {
                if v < ext {
                    ext = v;
                } else if v > ext + delta {
                    dir = 1;
                    ext = v;
                    turns += counting as usize;
                }
            }
        }
    }
    turns
}

/// Classifies a limit cycle from theta sampled over its `periods` shear periods, starting at a
/// stroboscopic time `t = n/f` (`samples_per_period` samples per period, the closing sample
/// included).
///
/// Rules, in order: (1) a nonzero winding is TB-based; (2) a centre `(max + min)/2` of theta
/// more than pi/4 away from 0 (mod pi) is the cycle around -pi/2; (3) more than two turns of
/// theta per period (hysteresis 5 % of its peak-to-peak range) is SW-based; (4) if the shear
/// reverses (`|gamma_m| < gamma_0`), theta rising over the first half period (positive shear)
/// is TT-based, falling is TB-based; if it never reverses, TT-based.
pub fn classify_cycle(
    theta: &[f64],
    samples_per_period: usize,
    periods: usize,
    winding: i64,
    shear: &ShearProtocol,
) -> CycleClass {
    if winding != 0 {
        return CycleClass::TbBased;
    }
    let (lo, hi) = theta
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let centre = reduce_theta_over_pi(0.5 * (lo + hi));
    if centre.abs() > 0.25 {
        return CycleClass::AroundMinusHalfPi;
    }
    let closed = &theta[..theta.len().saturating_sub(1).max(1)];
    let turns = cyclic_turns(closed, 0.05 * (hi - lo).max(1e-12));
    if turns > 2 * periods.max(1) {
        return CycleClass::SwBased;
    }
    if shear.mean.abs() >= shear.amplitude {
        return CycleClass::TtBased;
    }
    let half = samples_per_period / 2;
    let rise: f64 = (0..periods.max(1))
        .map(|k| {
            let i0 = k * samples_per_period;
            theta.get(i0 + half).copied().unwrap_or(0.0) - theta.get(i0).copied().unwrap_or(0.0)
        })
        .sum();
    let rise = rise * shear.amplitude.signum() * if shear.mean < 0.0 { -1.0 } else { 1.0 };
    if rise > 0.0 {
        CycleClass::TtBased
    } else {
        CycleClass::TbBased
    }
}

/// Settings of [`find_attractors`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AttractorOptions {
    /// Convergence of each initial condition.
    pub convergence: ConvergenceOptions,
    /// Two limit cycles are the same attractor when a point of one lies within this distance
    /// of a point of the other (max norm, theta mod pi).
    pub cluster_tol: f64,
    /// A converged cycle whose largest Floquet multiplier has modulus `>= 1 - neutral_tol` is
    /// neutral (a member of a family of periodic orbits, like the reversible fixed-shape
    /// model's), not an attractor.
    pub neutral_tol: f64,
    /// Samples per shear period used to classify each attractor.
    pub samples_per_period: usize,
}

impl Default for AttractorOptions {
    /// `cluster_tol = 1e-4` (1000 times the convergence tolerance, far below attractor
    /// separations); `neutral_tol = 1e-6`: an attracting cycle with a multiplier that close
    /// to 1 would need > 1e6 periods to converge, far beyond the cap, so a converged cycle with
    /// such a multiplier started on a neutral family.
    fn default() -> Self {
        Self {
            convergence: ConvergenceOptions::default(),
            cluster_tol: 1e-4,
            neutral_tol: 1e-6,
            samples_per_period: 400,
        }
    }
}

/// One attractor with its basin.
#[derive(Debug, Clone, Serialize)]
pub struct Attractor {
    /// Stroboscopic theta/pi of the cycle's representative point, in `[-0.5, 0.5)`.
    pub theta_over_pi: f64,
    /// Stroboscopic alpha of that point (the fixed shape for one-variable models).
    pub alpha: f64,
    /// Period of the cycle in shear periods.
    pub period: usize,
    /// Pi-rotations of theta per cycle.
    pub winding: i64,
    /// Its class.
    pub class: CycleClass,
    /// Fraction of the initial conditions that reach it.
    pub basin_fraction: f64,
    /// The initial angles theta_int/pi that reach it.
    pub basin: Vec<f64>,
    /// Moduli of the Floquet multipliers of `P^p` at the representative point.
    pub multipliers: Vec<f64>,
    /// Alpha range over the cycle.
    pub alpha_range: [f64; 2],
    /// Theta/pi range over the cycle (unwrapped, starting from the representative point).
    pub theta_over_pi_range: [f64; 2],
}

/// The attractor table of one scene.
#[derive(Debug, Clone, Serialize)]
pub struct AttractorTable {
    /// The attractors, ordered by decreasing basin, then by theta.
    pub attractors: Vec<Attractor>,
    /// Initial conditions not converged within the cap.
    pub unconverged: usize,
    /// Initial conditions whose trajectory failed, by reason.
    pub failed: Vec<(String, usize)>,
    /// Initial conditions that converged to neutral (non-attracting) cycles.
    pub neutral: usize,
    /// Number of initial conditions.
    pub initial_conditions: usize,
    /// Per initial condition: theta_int/pi and the index of its attractor, or `-1`
    /// unconverged, `-2` failed, `-3` neutral.
    pub assignment: Vec<(f64, i64)>,
}

/// Initial state `(alpha, theta)` in the model's component order.
pub fn initial_state<const N: usize>(theta_idx: usize, alpha: f64, theta: f64) -> [f64; N] {
    std::array::from_fn(|i| if i == theta_idx { theta } else { alpha })
}

/// The evenly spaced initial angles `theta_int/pi = -0.5 + k/n`, `k = 0..n`.
pub fn initial_angles(n: usize) -> Vec<f64> {
    (0..n).map(|k| -0.5 + k as f64 / n as f64).collect()
}

/// Finds the attractors reached from `initial` (pairs of `theta_int/pi` and state) and their
/// basins. The starts converge together ([`converge_many`]: lane batches for our explicit
/// pairs, in parallel); the result does not depend on the thread or lane count (each initial
/// condition is independent and results are collected in index order).
pub fn find_attractors<const N: usize, M: LaneField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    shear: &ShearProtocol,
    initial: &[(f64, [f64; N])],
    opts: &AttractorOptions,
    tick: &(dyn Fn() + Sync),
) -> AttractorTable {
    let starts: Vec<[f64; N]> = initial.iter().map(|(_, y0)| *y0).collect();
    let outcomes = converge_many(map, &starts, &opts.convergence, tick);
    cluster(map, shear, initial, &outcomes, opts)
}

/// [`find_attractors`] of each start alone: for every `k`, the table of
/// `find_attractors(map, shear, &initial[k..=k], opts, tick)`, bit for bit, with all the starts
/// converging together ([`converge_many`]: lane batches, in parallel). For many searches of one
/// start each on the same map (a sweep over initial conditions, one per point), each result
/// as if alone, at the price of one batch.
pub fn find_attractors_each<const N: usize, M: LaneField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    shear: &ShearProtocol,
    initial: &[(f64, [f64; N])],
    opts: &AttractorOptions,
    tick: &(dyn Fn() + Sync),
) -> Vec<AttractorTable> {
    let starts: Vec<[f64; N]> = initial.iter().map(|(_, y0)| *y0).collect();
    let outcomes = converge_many(map, &starts, &opts.convergence, tick);
    initial
        .par_iter()
        .zip(outcomes.par_iter())
        .map(|(start, outcome)| {
            cluster(
                map,
                shear,
                std::slice::from_ref(start),
                std::slice::from_ref(outcome),
                opts,
            )
        })
        .collect()
}

fn cluster<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    shear: &ShearProtocol,
    initial: &[(f64, [f64; N])],
    outcomes: &[Outcome<N>],
    opts: &AttractorOptions,
) -> AttractorTable {
    let ti = map.theta_idx;
    let mut reps: Vec<MapCycle<N>> = Vec::new();
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut assignment = Vec::with_capacity(outcomes.len());
    let mut unconverged = 0;
    let mut failed: Vec<(String, usize)> = Vec::new();
    for (k, o) in outcomes.iter().enumerate() {
        let label = initial[k].0;
        match o {
            Outcome::Converged(c) => {
                let found = reps.iter().position(|r| {
                    r.period == c.period
                        && r.winding == c.winding
                        && r.points
                            .iter()
                            .any(|q| state_distance(q, &c.points[0], ti) < opts.cluster_tol)
                });
                let id = match found {
                    Some(id) => id,
                    None => {
                        reps.push(c.clone());
                        members.push(Vec::new());
                        reps.len() - 1
                    }
                };
                members[id].push(k);
                assignment.push((label, id as i64));
            }
            Outcome::Unconverged { .. } => {
                unconverged += 1;
                assignment.push((label, -1));
            }
            Outcome::Failed { reason } => {
                match failed.iter_mut().find(|(r, _)| r == reason) {
                    Some(entry) => entry.1 += 1,
                    None => failed.push((reason.clone(), 1)),
                }
                assignment.push((label, -2));
            }
        }
    }
    // Describe each cluster (in parallel; order kept).
    let described: Vec<Option<Attractor>> = reps
        .par_iter()
        .zip(members.par_iter())
        .map(|(rep, mem)| describe(map, shear, rep, mem, initial, outcomes.len(), opts))
        .collect();
    let total = outcomes.len().max(1);
    let mut neutral = 0;
    let mut kept: Vec<(usize, Attractor)> = Vec::new();
    for (id, d) in described.into_iter().enumerate() {
        match d {
            Some(a) => kept.push((id, a)),
            None => neutral += members[id].len(),
        }
    }
    kept.sort_by(|a, b| {
        b.1.basin
            .len()
            .cmp(&a.1.basin.len())
            .then(a.1.theta_over_pi.total_cmp(&b.1.theta_over_pi))
    });
    let new_index: std::collections::HashMap<usize, i64> = kept
        .iter()
        .enumerate()
        .map(|(i, (id, _))| (*id, i as i64))
        .collect();
    for entry in assignment.iter_mut() {
        if entry.1 >= 0 {
            entry.1 = new_index.get(&(entry.1 as usize)).copied().unwrap_or(-3);
        }
    }
    let _ = total;
    AttractorTable {
        attractors: kept.into_iter().map(|(_, a)| a).collect(),
        unconverged,
        failed,
        neutral,
        initial_conditions: outcomes.len(),
        assignment,
    }
}

fn describe<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    shear: &ShearProtocol,
    rep: &MapCycle<N>,
    members: &[usize],
    initial: &[(f64, [f64; N])],
    total: usize,
    opts: &AttractorOptions,
) -> Option<Attractor> {
    let ti = map.theta_idx;
    // Representative: the cycle point with the smallest reduced theta/pi.
    let start = *rep
        .points
        .iter()
        .min_by(|a, b| reduce_theta_over_pi(a[ti]).total_cmp(&reduce_theta_over_pi(b[ti])))
        .expect("a cycle has points");
    let multipliers: Vec<f64> = match map.map_with_jacobian(start, rep.period) {
        Ok((_, jac)) => eigenvalues(&jac)
            .iter()
            .map(|(re, im)| re.hypot(*im))
            .collect(),
        Err(_) => vec![f64::NAN],
    };
    if multipliers
        .first()
        .is_some_and(|m| *m >= 1.0 - opts.neutral_tol)
    {
        return None;
    }
    // Shift theta into [-pi/2, pi/2) so the cycle is drawn around its reduced angle.
    let shift = PI * reduce_theta_over_pi(start[ti]) - start[ti];
    let mut y0 = start;
    y0[ti] += shift;
    let (alpha_range, theta_range, class) = match map.dense(y0, rep.period, opts.samples_per_period)
    {
        Ok(d) => {
            let (theta, alpha) = (d.theta(), d.alpha());
            let mm = |v: &[f64]| {
                v.iter()
                    .fold([f64::INFINITY, f64::NEG_INFINITY], |[l, h], &x| {
                        [l.min(x), h.max(x)]
                    })
            };
            let tr = mm(theta);
            (
                mm(alpha),
                [tr[0] / PI, tr[1] / PI],
                classify_cycle(
                    theta,
                    opts.samples_per_period,
                    rep.period,
                    rep.winding,
                    shear,
                ),
            )
        }
        Err(_) => ([f64::NAN; 2], [f64::NAN; 2], CycleClass::TbBased),
    };
    let (alpha, _) = map.model.observe(&start);
    Some(Attractor {
        theta_over_pi: reduce_theta_over_pi(start[ti]),
        alpha,
        period: rep.period,
        winding: rep.winding,
        class,
        basin_fraction: members.len() as f64 / total.max(1) as f64,
        basin: members.iter().map(|&k| initial[k].0).collect(),
        multipliers,
        alpha_range,
        theta_over_pi_range: theta_range,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turns_of_simple_cycles() {
        let n = 200;
        let sine: Vec<f64> = (0..n)
            .map(|k| (2.0 * PI * k as f64 / n as f64).sin())
            .collect();
        assert_eq!(cyclic_turns(&sine, 0.1), 2);
        let double: Vec<f64> = (0..n)
            .map(|k| (4.0 * PI * k as f64 / n as f64).sin())
            .collect();
        assert_eq!(cyclic_turns(&double, 0.1), 4);
        // Wiggles below the hysteresis do not count.
        let wiggly: Vec<f64> = (0..n)
            .map(|k| sine[k] + 0.01 * (40.0 * PI * k as f64 / n as f64).sin())
            .collect();
        assert_eq!(cyclic_turns(&wiggly, 0.1), 2);
    }
}
