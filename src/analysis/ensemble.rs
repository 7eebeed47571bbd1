//! Ensembles of noisy fixed-shape trajectories (paper Sec. VII): N independent solutions of
//! `d theta = v dt + sqrt(2 D) dW`, run in parallel with rayon. Trajectory `i` draws its
//! initial angle and Brownian increments from [`CounterRng::new(seed, i)`](CounterRng), a
//! counter-based stream, and writes into its own slot, so the result is bit-identical for
//! any number of threads and any scheduling.

use crate::error::IntegrateError;
use crate::integrate::sde::rng::CounterRng;
use crate::integrate::sde::{ScalarSde, SdeMethod};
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
    /// Seed of the counter-based streams.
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
pub fn run<P: ScalarSde>(
    problem: &P,
    config: &EnsembleConfig,
    stops: &[f64],
    tick: &(dyn Fn(u64) + Sync),
) -> Result<Ensemble, IntegrateError> {
    use crate::parallel::*;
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
    crate::integrate::check_stops(0.0, stops)?;
    let m = stops.len().max(1);
    let start = Instant::now();
    let mut flat = vec![0.0f64; config.trajectories * m];
    let pending = AtomicU64::new(0);
    let results: Vec<Result<u64, IntegrateError>> = flat
        .par_chunks_mut(m)
        .enumerate()
        .map(|(i, out)| {
            let mut rng = CounterRng::new(config.seed, i as u64);
            let x0 = match config.initial {
                InitialDistribution::Uniform => PI * (rng.uniform() - 0.5),
                InitialDistribution::Point(t) => t,
            };
            let r = if stops.is_empty() {
                Ok(0)
            } else {
                config
                    .method
                    .integrate_path(problem, 0.0, x0, stops, config.dt, out, |h| {
                        h.sqrt() * rng.normal()
                    })
            };
            if pending.fetch_add(1, Ordering::Relaxed) % 256 == 255 {
                tick(pending.swap(0, Ordering::Relaxed));
            }
            r
        })
        .collect();
    tick(pending.swap(0, Ordering::Relaxed));
    let mut failed = Vec::new();
    let mut steps = 0;
    let mut theta = vec![Vec::with_capacity(config.trajectories); stops.len()];
    for (i, r) in results.into_iter().enumerate() {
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
