//! Noise benchmark (`vesicle bench noise`, issue 6): the width of the angular distribution of
//! Jeffery's ellipsoid at chi = 1000, f = 0.1 (gamma_0 = 1, t = n/f) to three significant
//! digits, by the Fokker–Planck solver and by an ensemble of stochastic Heun paths, side by
//! side in one run; and the ensemble's throughput on 1 and 2 threads.
//!
//! * Fokker–Planck: the periodic state by [`FokkerPlanck::periodic_state`] at settings loose
//!   enough to be fast and tight enough for 3 digits, checked against a tight solve (twice the
//!   modes, tolerances 1e-11 / 1e-10).
//! * Ensemble: stochastic Heun (`dt = 5e-3`), uniform start, `periods` periods; the
//!   trajectories a 3-digit width needs (standard error <= 2.5e-4, a quarter of the last
//!   digit) and their time are extrapolated from the measured standard error (~ 1/sqrt(N))
//!   and the measured 2-thread throughput. The widths on 1 and 2 threads must be identical
//!   (one ChaCha8 stream per trajectory); the report says whether they are.
//!
//! Times are wall-clock minima of one run each (no repeats: the ensemble takes seconds); the
//! ratio is what the report is about. Nothing here asserts a time.

use super::BenchError;
use serde::Serialize;
use std::fmt::Write as _;
use std::time::Instant;
use vesicle_ks::analysis::distribution;
use vesicle_ks::analysis::ensemble::{self, EnsembleConfig, InitialDistribution};
use vesicle_ks::analysis::fokker_planck::{modes_for, FokkerPlanck};
use vesicle_ks::integrate::sde::{AdditiveNoise, SdeMethod};
use vesicle_ks::model::{FixedShape, PaperFitV09, ShearProtocol};

/// Settings of [`run`].
#[derive(Debug, Clone, Copy)]
pub struct NoiseBenchOptions {
    /// Ensemble size of the measured run.
    pub trajectories: usize,
    /// Shear periods each path is integrated.
    pub periods: usize,
}

/// One ensemble run.
#[derive(Debug, Clone, Serialize)]
pub struct EnsembleRun {
    /// Rayon threads.
    pub threads: usize,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Trajectory-steps per second.
    pub throughput: f64,
    /// Width of the distribution at the last stop.
    pub width: f64,
    /// Its standard error.
    pub width_error: f64,
}

/// The benchmark's result.
#[derive(Debug, Clone, Serialize)]
pub struct NoiseBench {
    /// Width from the tight Fokker–Planck solve.
    pub reference_width: f64,
    /// Fokker–Planck width after the ensemble's transient (uniform start, same periods).
    pub transient_width: f64,
    /// Width from the fast Fokker–Planck solve.
    pub fokker_planck_width: f64,
    /// Its seconds.
    pub fokker_planck_seconds: f64,
    /// Fourier modes of the fast solve.
    pub modes: usize,
    /// The ensemble on 1 and 2 threads.
    pub ensemble: Vec<EnsembleRun>,
    /// Trajectories of the measured ensemble.
    pub trajectories: usize,
    /// Steps per trajectory.
    pub steps_per_trajectory: u64,
    /// Trajectories a 3-digit width needs (standard error 2.5e-4).
    pub trajectories_for_three_digits: f64,
    /// Their extrapolated time on 2 threads.
    pub ensemble_seconds_for_three_digits: f64,
    /// That time over the Fokker–Planck time.
    pub speedup: f64,
    /// Whether the 1- and 2-thread ensembles gave bit-identical widths.
    pub thread_count_invariant: bool,
}

/// Runs the benchmark (module docs).
pub fn run(opts: NoiseBenchOptions) -> Result<NoiseBench, BenchError> {
    let chi = 1000.0;
    let f = 0.1;
    let model = FixedShape::jeffery(&PaperFitV09, ShearProtocol::oscillatory(1.0, f));
    let d = 1.0 / chi;
    let fail = BenchError::integrate;
    let mut tight = FokkerPlanck::new(&model, d, 2 * modes_for(chi)).map_err(fail("tight FP"))?;
    tight.tol = 1e-11;
    let (st, _, _) = tight
        .periodic_state(1e-10, 1000)
        .map_err(fail("tight FP"))?;
    let reference_width = distribution::from_fourier(&st, 100).width;
    let start = Instant::now();
    let mut fp = FokkerPlanck::new(&model, d, modes_for(chi)).map_err(fail("FP"))?;
    fp.tol = 1e-6;
    let (st, _, _) = fp.periodic_state(1e-5, 1000).map_err(fail("FP"))?;
    let fokker_planck_width = distribution::from_fourier(&st, 100).width;
    let fokker_planck_seconds = start.elapsed().as_secs_f64();

    // the same transient as the ensemble (uniform start, `periods` periods), for an
    // apples-to-apples check of the ensemble's width
    let stop = opts.periods.max(1) as f64 / f;
    let mut transient = vesicle_ks::analysis::fokker_planck::FpState::uniform(0.0, tight.modes);
    tight
        .advance(&mut transient, &[stop], |_, _| {})
        .map_err(fail("FP transient"))?;
    let transient_width = distribution::from_fourier(&transient, 100).width;

    let problem = AdditiveNoise {
        model,
        diffusion: d,
    };
    let cfg = EnsembleConfig {
        trajectories: opts.trajectories.max(2),
        seed: 1,
        initial: InitialDistribution::Uniform,
        method: SdeMethod::Heun,
        dt: 5e-3,
    };
    let mut runs = Vec::new();
    let mut steps = 0;
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(BenchError::pool(threads))?;
        let start = Instant::now();
        let ens = pool
            .install(|| ensemble::run(&problem, &cfg, &[stop], &|_| {}))
            .map_err(fail("ensemble"))?;
        let seconds = start.elapsed().as_secs_f64();
        let dist = distribution::from_samples(&ens.theta[0], 50);
        steps = ens.steps / cfg.trajectories as u64;
        runs.push(EnsembleRun {
            threads,
            seconds,
            throughput: ens.steps as f64 / seconds,
            width: dist.width,
            width_error: dist.width_error,
        });
    }
    let two = &runs[1];
    let needed = (cfg.trajectories as f64 * (two.width_error / 2.5e-4).powi(2)).ceil();
    let t_needed = two.seconds * needed / cfg.trajectories as f64;
    Ok(NoiseBench {
        reference_width,
        transient_width,
        fokker_planck_width,
        fokker_planck_seconds,
        modes: fp.modes,
        thread_count_invariant: runs[0].width.to_bits() == runs[1].width.to_bits(),
        ensemble: runs,
        trajectories: cfg.trajectories,
        steps_per_trajectory: steps,
        trajectories_for_three_digits: needed,
        ensemble_seconds_for_three_digits: t_needed,
        speedup: t_needed / fokker_planck_seconds,
    })
}

impl NoiseBench {
    /// The Markdown report.
    pub fn markdown(&self) -> String {
        let mut s =
            String::from("# Noise benchmark: width at chi = 1000, f = 0.1 (Jeffery, t = n/f)\n\n");
        let _ = writeln!(s, "Generated by `vesicle bench noise`; one run, side by side. Wall-clock times are noisy on these machines: read the ratios.\n");
        let _ = writeln!(s, "| route | width | error | seconds |\n|---|---|---|---|");
        let _ = writeln!(
            s,
            "| Fokker-Planck ({} modes) | {:.6} | {:.1e} (vs tight solve {:.8}) | {:.4} |",
            self.modes,
            self.fokker_planck_width,
            (self.fokker_planck_width - self.reference_width).abs(),
            self.reference_width,
            self.fokker_planck_seconds
        );
        for r in &self.ensemble {
            let _ = writeln!(
                s,
                "| ensemble, {} trajectories x {} steps, {} thread(s) | {:.4} | ± {:.4} (standard error) | {:.3} |",
                self.trajectories, self.steps_per_trajectory, r.threads, r.width, r.width_error, r.seconds
            );
        }
        let _ = writeln!(
            s,
            "| ensemble for 3 digits (standard error 2.5e-4), extrapolated, 2 threads | | | {:.0} |",
            self.ensemble_seconds_for_three_digits
        );
        let _ = writeln!(
            s,
            "\nThe ensemble starts uniform and runs {} periods; the Fokker-Planck density after the same transient has width {:.6}, which is what the ensemble estimates (up to its standard error and its time-step bias).",
            self.steps_per_trajectory as f64 * 5e-3 * 0.1,
            self.transient_width
        );
        let _ = writeln!(
            s,
            "\nEnsemble throughput: {:.3e} trajectory-steps/s on 1 thread, {:.3e} on 2 ({:.2}x). Widths on 1 and 2 threads bit-identical: {}.\n\nA 3-digit width needs ~{:.0} trajectories; at the measured throughput that is {:.0} s on 2 threads, **{:.0} times** the Fokker-Planck solve (target: >= 100).",
            self.ensemble[0].throughput,
            self.ensemble[1].throughput,
            self.ensemble[1].throughput / self.ensemble[0].throughput,
            if self.thread_count_invariant { "yes" } else { "**no**" },
            self.trajectories_for_three_digits,
            self.ensemble_seconds_for_three_digits,
            self.speedup
        );
        s
    }
}
