//! The truth of one stated problem, proven by computing it twice.
//!
//! Run A: 128 bits (38 digits), tolerance 1e-22 per step; run B: 192 bits (57 digits),
//! tolerance 1e-26. The two differ in precision, tolerance, and so in every step size and
//! column count; where both are right their difference is run A's error (run B's is about
//! 1e4 times smaller), so it is an upper estimate of run B's error, reported as the truth's
//! `self_check` and required to be at most [`SELF_CHECK_BOUND`]. The values given are run B's.

use crate::gbs::{self, Options, Stats};
use crate::model::Model;
use crate::real::{with_precision, Big, Real};
use crate::TruthError;
use std::time::Instant;

/// The largest difference between the two runs a truth may have (issue 28: 1e-20).
pub const SELF_CHECK_BOUND: f64 = 1e-20;

/// Significant digits of a truth value as written (run B is good to about 1e-24 absolute on
/// O(1) values; 32 digits keep every digit that means something and a few more).
pub const DIGITS: usize = 32;

/// A stated problem: the model, the start and the stop times, all as the f64 values the
/// kernel uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The model and its parameters.
    pub model: Model,
    /// Start time.
    pub t0: f64,
    /// The start: `[alpha, theta]` (deformable) or `[theta]` (fixed shape).
    pub initial: Vec<f64>,
    /// Times to land on, non-decreasing, `>= t0`.
    pub stops: Vec<f64>,
}

/// One of the two runs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TruthRun {
    /// Precision in bits.
    pub bits: usize,
    /// Tolerance per step.
    pub tol: f64,
    /// Counters.
    pub stats: Stats,
    /// Wall time of the run.
    pub seconds: f64,
}

/// A proven reference solution.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    /// Per stop time, per state component: the value as a decimal string of [`DIGITS`]
    /// significant digits.
    pub values: Vec<Vec<String>>,
    /// The largest difference between the two runs over every stop and component.
    pub self_check: f64,
    /// Both runs.
    pub runs: Vec<TruthRun>,
}

/// The two runs' settings: (bits, tolerance).
pub const RUNS: [(usize, f64); 2] = [(128, 1e-24), (192, 1e-28)];

fn run(
    problem: &Problem,
    bits: usize,
    tol: f64,
) -> Result<(Vec<Vec<String>>, TruthRun), TruthError> {
    with_precision(bits, || {
        let start = Instant::now();
        let rhs = problem.model.prepare::<Big>();
        let stops: Vec<Big> = problem.stops.iter().map(|&t| Big::of(t)).collect();
        let y0: Vec<Big> = problem.initial.iter().map(|&v| Big::of(v)).collect();
        let sol = gbs::solve(
            |t, y, dy| rhs.rhs(t, y, dy),
            Big::of(problem.t0),
            y0,
            &stops,
            Options::new(tol),
        )?;
        let values = sol
            .states
            .iter()
            .map(|s| s.iter().map(|v| v.to_decimal(DIGITS + 8)).collect())
            .collect();
        Ok((
            values,
            TruthRun {
                bits,
                tol,
                stats: sol.stats,
                seconds: start.elapsed().as_secs_f64(),
            },
        ))
    })
}

/// Computes the truth of `problem`: both runs (on two threads), their difference, and run B's
/// values. Fails if either run fails or the difference exceeds [`SELF_CHECK_BOUND`].
pub fn truth(problem: &Problem) -> Result<Truth, TruthError> {
    problem.model.check()?;
    if problem.initial.len() != problem.model.dim() {
        return Err(TruthError::Invalid(format!(
            "the start has {} components, the model {}",
            problem.initial.len(),
            problem.model.dim()
        )));
    }
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| run(problem, RUNS[0].0, RUNS[0].1));
        let b = run(problem, RUNS[1].0, RUNS[1].1);
        (a.join().expect("truth run A panicked"), b)
    });
    let (va, ra) = a?;
    let (vb, rb) = b?;
    let self_check = with_precision(256, || {
        let mut worst = 0.0f64;
        for (sa, sb) in va.iter().zip(&vb) {
            for (x, y) in sa.iter().zip(sb) {
                let d =
                    (Big::parse(x).expect("own output") - Big::parse(y).expect("own output")).abs();
                worst = worst.max(d.to_f64());
            }
        }
        worst
    });
    if self_check.is_nan() || self_check > SELF_CHECK_BOUND {
        return Err(TruthError::SelfCheck {
            difference: self_check,
            bound: SELF_CHECK_BOUND,
        });
    }
    let values = with_precision(256, || {
        vb.iter()
            .map(|s| {
                s.iter()
                    .map(|v| Big::parse(v).expect("own output").to_decimal(DIGITS))
                    .collect()
            })
            .collect()
    });
    Ok(Truth {
        values,
        self_check,
        runs: vec![ra, rb],
    })
}

/// `value - truth` as an f64, computed at 256 bits (the f64 is taken exactly), so that an
/// error of 1e-17 on a value of order one is resolved.
pub fn error_of(value: f64, truth: &str) -> Option<f64> {
    with_precision(256, || Some((Big::of(value) - Big::parse(truth)?).to_f64()))
}
