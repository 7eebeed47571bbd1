//! Ensembles of noisy fixed-shape trajectories (paper Sec. VII): N independent solutions of
//! `d theta = v dt + sqrt(2 D) dW`, [`LANES`] per SIMD lane group
//! ([`crate::integrate::sde::lanes`]), the groups in parallel with rayon. Trajectory `i`
//! draws its initial angle and Brownian increments from its own ChaCha8 stream,
//! [`StreamRng::new(seed, i)`](StreamRng), runs in lane `i mod LANES` of group `i / LANES`, and
//! writes into its own slot; no lane reads another, so the result is bit-identical for any
//! number of threads, any scheduling and any lane position ([`trajectory`] runs one path
//! alone and gives the same bits).

use crate::error::IntegrateError;
use crate::integrate::sde::lanes::{Lanes, LANES};
use crate::integrate::sde::rng::StreamRng;
use crate::integrate::sde::{SdeMethod, ShearDrivenSde};
use serde::Serialize;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// The initial distribution of the angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum InitialDistribution {
    /// Uniform on `[-pi/2, pi/2)`.
    Uniform,
    /// Every trajectory starts at this angle (radians).
    Point(f64),
}

/// How to run an ensemble.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EnsembleConfig {
    /// Number of trajectories.
    pub trajectories: usize,
    /// Seed of the per-trajectory ChaCha8 streams (trajectory `i` reads stream `i`).
    pub seed: u64,
    /// Initial distribution.
    pub initial: InitialDistribution,
    /// SDE method.
    pub method: SdeMethod,
    /// Largest step.
    pub dt: f64,
}

/// Angles of every trajectory at every stop time.
#[derive(Debug, Clone, Serialize)]
pub struct Ensemble {
    /// Stop times.
    pub times: Vec<f64>,
    /// `theta[s][i]`: trajectory `i` at stop `s` (radians, unwrapped); failed trajectories
    /// are left out (see `failed`).
    pub theta: Vec<Vec<f64>>,
    /// Trajectories that failed, with the reason (their status).
    pub failed: Vec<(usize, String)>,
    /// Total SDE steps over all trajectories.
    pub steps: u64,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
}

/// Runs `config.trajectories` paths of `problem` from `t = 0` and records them at `stops`.
/// `tick(k)` is called with the number of trajectories finished since the last call (for
/// progress bars); it must be cheap.
pub fn run<P: ShearDrivenSde>(
    problem: &P,
    config: &EnsembleConfig,
    stops: &[f64],
    tick: &(dyn Fn(u64) + Sync),
) -> Result<Ensemble, IntegrateError> {
    use crate::parallel::*;
    check(config, stops)?;
    let n = config.trajectories;
    let m = stops.len().max(1);
    let start = Instant::now();
    let groups = n.div_ceil(LANES);
    let mut flat = vec![0.0f64; groups * LANES * m];
    let pending = AtomicU64::new(0);
    let results: Vec<Vec<Result<u64, IntegrateError>>> = flat
        .par_chunks_mut(LANES * m)
        .enumerate()
        .map(|(g, out)| {
            let first = g * LANES;
            let live = LANES.min(n - first);
            let r = run_group(
                problem,
                config,
                stops,
                std::array::from_fn(|l| first + l),
                out,
            );
            if pending.fetch_add(live as u64, Ordering::Relaxed) + live as u64 >= 256 {
                tick(pending.swap(0, Ordering::Relaxed));
            }
            r.into_iter().take(live).collect()
        })
        .collect();
    tick(pending.swap(0, Ordering::Relaxed));
    let mut failed = Vec::new();
    let mut steps = 0;
    let mut theta = vec![Vec::with_capacity(n); stops.len()];
    for (i, r) in results.into_iter().flatten().enumerate() {
        match r {
            Ok(s) => {
                steps += s;
                for (s, col) in theta.iter_mut().enumerate() {
                    col.push(flat[i * m + s]);
                }
            }
            Err(e) => failed.push((i, e.to_string())),
        }
    }
    Ok(Ensemble {
        times: stops.to_vec(),
        theta,
        failed,
        steps,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Trajectory `index` of the ensemble `config`, run alone (in lane 0 of a group whose other
/// lanes repeat it): its angles at `stops`, the same bits as [`run`] gives it.
pub fn trajectory<P: ShearDrivenSde>(
    problem: &P,
    config: &EnsembleConfig,
    index: usize,
    stops: &[f64],
) -> Result<Vec<f64>, IntegrateError> {
    check(config, stops)?;
    let m = stops.len().max(1);
    let mut out = vec![0.0; LANES * m];
    let [first, ..] = run_group(problem, config, stops, [index; LANES], &mut out);
    first.map(|_| out[..stops.len()].to_vec())
}

fn check(config: &EnsembleConfig, stops: &[f64]) -> Result<(), IntegrateError> {
    if config.trajectories == 0 {
        return Err(IntegrateError::InvalidSetting {
            field: "trajectories",
            value: "0".into(),
            allowed: ">= 1",
        });
    }
    if !(config.dt.is_finite() && config.dt > 0.0) {
        return Err(IntegrateError::InvalidSetting {
            field: "dt",
            value: config.dt.to_string(),
            allowed: "0 < dt, finite",
        });
    }
    crate::integrate::check_stops(0.0, stops)
}

/// The trajectories `indices` in the lanes of one group; writes lane `l`'s angle at stop `s`
/// into `out[l * m + s]` (`m = max(1, stops.len())`) and returns each lane's step count or
/// failure.
fn run_group<P: ShearDrivenSde>(
    problem: &P,
    config: &EnsembleConfig,
    stops: &[f64],
    indices: [usize; LANES],
    out: &mut [f64],
) -> [Result<u64, IntegrateError>; LANES] {
    let m = stops.len().max(1);
    let mut rngs = indices.map(|i| StreamRng::new(config.seed, i as u64));
    let x0 = Lanes(std::array::from_fn(|l| match config.initial {
        InitialDistribution::Uniform => PI * (rngs[l].uniform() - 0.5),
        InitialDistribution::Point(t) => t,
    }));
    if stops.is_empty() {
        return std::array::from_fn(|_| Ok(0));
    }
    let mut states = vec![x0; stops.len()];
    match config
        .method
        .integrate_lanes(problem, 0.0, x0, stops, config.dt, &mut states, &mut rngs)
    {
        Ok(outcome) => {
            for (s, st) in states.iter().enumerate() {
                for l in 0..LANES {
                    out[l * m + s] = st.0[l];
                }
            }
            let mut failed = outcome.failed;
            std::array::from_fn(|l| match failed[l].take() {
                Some(e) => Err(e),
                None => Ok(outcome.steps),
            })
        }
        Err(e) => std::array::from_fn(|_| Err(e.clone())),
    }
}
