//! Data parallelism behind the default feature `parallel`.
//!
//! With the feature (the default) this is rayon: the analyses that run many independent
//! integrations (attractor basins, fixed-point seeds, response sweeps, noisy ensembles, the
//! two edges of a locking window) spread them over a thread pool. Without it
//! (`default-features = false`, e.g. for a downstream tool that brings its own scheduling or
//! targets a platform without threads) the same calls run one after the other, through the
//! sequential stand-ins below, with the same results: every parallel loop in the kernel keeps
//! its order and seeds each item by its index, so its result does not depend on the thread
//! count.

#[cfg(feature = "parallel")]
pub(crate) use rayon::{current_num_threads, join, prelude::*};

#[cfg(not(feature = "parallel"))]
pub(crate) use serial::*;

/// Sequential stand-ins with rayon's names, for builds without the `parallel` feature.
#[cfg(not(feature = "parallel"))]
mod serial {
    /// `into_par_iter()`: the ordinary `into_iter()`.
    pub(crate) trait IntoParallelIterator: IntoIterator + Sized {
        fn into_par_iter(self) -> Self::IntoIter {
            self.into_iter()
        }
    }
    impl<I: IntoIterator> IntoParallelIterator for I {}

    /// `par_iter()`: the ordinary `iter()`.
    pub(crate) trait IntoParallelRefIterator<'a> {
        type Iter: Iterator;
        fn par_iter(&'a self) -> Self::Iter;
    }
    impl<'a, T: 'a + ?Sized> IntoParallelRefIterator<'a> for T
    where
        &'a T: IntoIterator,
    {
        type Iter = <&'a T as IntoIterator>::IntoIter;
        fn par_iter(&'a self) -> Self::Iter {
            self.into_iter()
        }
    }

    /// `par_chunks_mut(n)`: the ordinary `chunks_mut(n)`.
    pub(crate) trait ParallelSliceMut<T> {
        fn par_chunks_mut(&mut self, n: usize) -> std::slice::ChunksMut<'_, T>;
    }
    impl<T> ParallelSliceMut<T> for [T] {
        fn par_chunks_mut(&mut self, n: usize) -> std::slice::ChunksMut<'_, T> {
            self.chunks_mut(n)
        }
    }

    /// `current_num_threads()`: one.
    pub(crate) fn current_num_threads() -> usize {
        1
    }

    /// `join(a, b)`: `a` then `b`.
    pub(crate) fn join<A, B, RA, RB>(a: A, b: B) -> (RA, RB)
    where
        A: FnOnce() -> RA,
        B: FnOnce() -> RB,
    {
        (a(), b())
    }
}
