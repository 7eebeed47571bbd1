//! Extended-precision reference solutions ("the truth") for vesicle-ks.
//!
//! The kernel's integrators and the double-precision references (SciPy DOP853, diffrax Dopri8)
//! can only be compared with each other; this crate knows the true error. It solves the
//! problem the f64 kernel solves — the scene's numbers and the model's constants as the f64
//! values the kernel uses, taken exactly — in 128- to 256-bit arithmetic, with a method of a
//! family none of them uses, and proves its own accuracy:
//!
//! * [`real`]: the number types (`f64`, and [`real::Big`], correctly rounded at any precision);
//! * [`model`]: its own right-hand side of the Keller–Skalak model, written from the project's
//!   specification, not from the kernel's code;
//! * [`gbs`]: Gragg–Bulirsch–Stoer extrapolation with order and step control, landing exactly
//!   on every stop time;
//! * [`exact`]: closed-form solutions (the fixed-shape models, DETEST A1–A4 and D1–D5) that
//!   the integrator must meet to 1e-25;
//! * [`reference`]: the truth of one stated problem, computed twice (128 bits at 1e-22 and
//!   192 bits at 1e-26), whose difference is the truth's stated error.
//!
//! The kernel never depends on this crate: the harness and the benchmark do.

pub mod exact;
pub mod gbs;
pub mod model;
pub mod real;
pub mod reference;

pub use model::{Kind, Model, PaperFit, Shear};
pub use real::{with_precision, Big, Real};
pub use reference::{Problem, Truth, TruthRun};

/// Why a truth could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TruthError {
    /// The problem is outside what the truth's right-hand side implements.
    #[error("truth: unsupported problem: {0}")]
    Unsupported(String),
    /// A malformed problem (stop times out of order, wrong state size).
    #[error("truth: invalid problem: {0}")]
    Invalid(String),
    /// The solution left the model's domain (a step halved below 1e-18 still failed).
    #[error("truth: the solution leaves the model's domain at t = {t}: {why}")]
    Domain {
        /// Time of the step that failed.
        t: f64,
        /// What left the domain.
        why: String,
    },
    /// The step size fell below 1e-18 (1 + |t|) without meeting the tolerance.
    #[error("truth: step size underflow at t = {t}")]
    StepUnderflow {
        /// Time reached.
        t: f64,
    },
    /// More than the step limit.
    #[error("truth: step limit reached at t = {t} after {steps} steps")]
    TooMuchWork {
        /// Time reached.
        t: f64,
        /// Steps taken.
        steps: u64,
    },
    /// The two runs of the self-check differ by more than the bound.
    #[error("truth: the self-check failed: the two runs differ by {difference:e} > {bound:e}")]
    SelfCheck {
        /// Largest difference.
        difference: f64,
        /// Bound.
        bound: f64,
    },
}
