//! A model that reports how far its integration has gone, for progress displays.
//!
//! [`Clocked`] forwards every method of the wrapped [`VectorField`] unchanged and records,
//! at each right-hand-side evaluation, the time `t` it was asked for in a [`Clock`] (one
//! relaxed atomic store, a plain move on x86-64, beside an RHS of tens of nanoseconds). A
//! watcher on another thread reads the clock to draw a bar: the integrator, its steps and
//! its result are those of the unwrapped model, bit for bit. Stage times of a rejected
//! step may lie ahead of the accepted solution, so the clock is a progress hint, not the
//! solution's time.

use super::{DomainViolation, ShearProtocol, VectorField};
use std::sync::atomic::{AtomicU64, Ordering};

/// The latest time at which a [`Clocked`] model's right-hand side was evaluated.
#[derive(Debug)]
pub struct Clock(AtomicU64);

impl Default for Clock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock {
    /// A clock at `t = 0`.
    pub fn new() -> Self {
        Self(AtomicU64::new(0f64.to_bits()))
    }
    /// The last recorded time.
    pub fn time(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Relaxed))
    }
    fn set(&self, t: f64) {
        self.0.store(t.to_bits(), Ordering::Relaxed);
    }
}

/// `model`, recording each evaluation time in `clock` (module docs).
#[derive(Debug, Clone, Copy)]
pub struct Clocked<'a, M> {
    /// The model.
    pub model: &'a M,
    /// Where the evaluation times go.
    pub clock: &'a Clock,
}

impl<const N: usize, M: VectorField<N>> VectorField<N> for Clocked<'_, M> {
    #[inline]
    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        self.clock.set(t);
        self.model.rhs(t, y)
    }
    #[inline]
    fn jacobian(&self, t: f64, y: &[f64; N]) -> [[f64; N]; N] {
        self.model.jacobian(t, y)
    }
    #[inline]
    fn domain_violation(&self, y: &[f64; N]) -> Option<DomainViolation> {
        self.model.domain_violation(y)
    }
    #[inline]
    fn observe(&self, y: &[f64; N]) -> (f64, f64) {
        self.model.observe(y)
    }
    fn names(&self) -> [&'static str; N] {
        self.model.names()
    }
    fn shear(&self) -> Option<ShearProtocol> {
        self.model.shear()
    }
}
