//! A model that reports its right-hand-side evaluations, for progress displays and for
//! measurements of the step loop.
//!
//! [`Watched`] forwards every method of the wrapped model unchanged and tells a [`Watch`]
//! of each right-hand-side evaluation `(t, y)` before it is made; on lanes
//! ([`LaneField::rhs_lanes`]) of each lane's evaluation, in lane order. The integrator, its
//! steps and its result are those of the unwrapped model, bit for bit.
//!
//! [`Clocked`] is the progress display's watch: a [`Clock`] keeps the latest evaluation time
//! (one relaxed atomic store, a plain move on x86-64, beside an RHS of tens of nanoseconds),
//! and a watcher on another thread reads it to draw a bar. Stage times of a rejected step may
//! lie ahead of the accepted solution, so the clock is a progress hint, not the solution's
//! time.

use super::lanes::{LaneField, Lanes, LANES};
use super::{DomainViolation, ShearProtocol, VectorField};
use std::sync::atomic::{AtomicU64, Ordering};

/// Told of every right-hand-side evaluation of a [`Watched`] model.
pub trait Watch<const N: usize>: Sync {
    /// The model is about to be evaluated at `(t, y)`.
    fn evaluated(&self, t: f64, y: &[f64; N]);
}

/// `model`, telling `watch` of each right-hand-side evaluation (module docs).
#[derive(Debug)]
pub struct Watched<'a, M, W: ?Sized> {
    /// The model.
    pub model: &'a M,
    /// Told of every evaluation.
    pub watch: &'a W,
}

impl<M, W: ?Sized> Clone for Watched<'_, M, W> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<M, W: ?Sized> Copy for Watched<'_, M, W> {}

/// `model`, recording each evaluation time in a [`Clock`] (module docs).
pub type Clocked<'a, M> = Watched<'a, M, Clock>;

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
}

impl<const N: usize> Watch<N> for Clock {
    #[inline]
    fn evaluated(&self, t: f64, _y: &[f64; N]) {
        self.0.store(t.to_bits(), Ordering::Relaxed);
    }
}

impl<const N: usize, M: VectorField<N>, W: Watch<N> + ?Sized> VectorField<N> for Watched<'_, M, W> {
    #[inline]
    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        self.watch.evaluated(t, y);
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

/// The wrapped model's own lane methods, with the watch told of each lane's evaluation.
impl<const N: usize, M: LaneField<N>, W: Watch<N> + ?Sized> LaneField<N> for Watched<'_, M, W> {
    #[inline(always)]
    fn rhs_lanes(&self, t: Lanes, y: &[Lanes; N]) -> [Lanes; N] {
        for l in 0..LANES {
            self.watch
                .evaluated(t.0[l], &std::array::from_fn(|n| y[n].0[l]));
        }
        self.model.rhs_lanes(t, y)
    }
    #[inline(always)]
    fn jacobian_lanes(&self, t: Lanes, y: &[Lanes; N]) -> [[Lanes; N]; N] {
        self.model.jacobian_lanes(t, y)
    }
    #[inline(always)]
    fn outside_lanes(&self, y: &[Lanes; N]) -> [bool; LANES] {
        self.model.outside_lanes(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{FixedShape, FixedShapeKind};
    use std::sync::Mutex;

    struct Log(Mutex<Vec<(f64, [f64; 1])>>);

    impl Watch<1> for Log {
        fn evaluated(&self, t: f64, y: &[f64; 1]) {
            self.0.lock().unwrap().push((t, *y));
        }
    }

    /// The wrapper returns the model's own bits, scalar and on lanes, and its watch sees each
    /// evaluation (every lane, in lane order); the clock keeps the latest time.
    #[test]
    fn watched_model_is_the_model_and_tells_every_evaluation() {
        let model = FixedShape {
            kind: FixedShapeKind::Jeffery,
            alpha: 0.3,
            b: 1.2,
            shear: ShearProtocol {
                mean: 1.0,
                amplitude: 0.5,
                frequency: 0.3,
            },
        };
        let log = Log(Mutex::new(Vec::new()));
        let watched = Watched {
            model: &model,
            watch: &log,
        };
        assert_eq!(watched.rhs(0.7, &[0.4]), model.rhs(0.7, &[0.4]));
        let t = Lanes(std::array::from_fn(|l| 0.1 * l as f64));
        let y = [Lanes(std::array::from_fn(|l| 1.0 - 0.2 * l as f64))];
        assert_eq!(watched.rhs_lanes(t, &y)[0].0, model.rhs_lanes(t, &y)[0].0);
        let seen = log.0.into_inner().unwrap();
        assert_eq!(seen.len(), 1 + LANES);
        assert_eq!(seen[0], (0.7, [0.4]));
        for l in 0..LANES {
            assert_eq!(seen[1 + l], (t.0[l], [y[0].0[l]]));
        }
        let clock = Clock::new();
        let clocked: Clocked<'_, FixedShape> = Watched {
            model: &model,
            watch: &clock,
        };
        clocked.rhs(2.5, &[0.1]);
        assert_eq!(clock.time(), 2.5);
    }
}
