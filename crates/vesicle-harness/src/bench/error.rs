//! Why a benchmark could not run: the typed error of [`super::batch`] and [`super::noise::run`].

use vesicle_ks::analysis::error::AnalysisError;
use vesicle_ks::error::{IntegrateError, SceneError};

/// A benchmark that could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BenchError {
    /// rayon could not build the thread pool the case runs on.
    #[error("thread pool of {threads} threads: {source}")]
    ThreadPool {
        /// The threads asked for.
        threads: usize,
        /// rayon's reason.
        source: rayon::ThreadPoolBuildError,
    },
    /// An analysis could not be set up on the benchmark's scene (its shear is not periodic).
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// A scene derived from the benchmark's scene (another start or end time) is invalid.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// An integration failed; `stage` names the part of the benchmark (e.g. `tight FP`).
    #[error("{stage}: {source}")]
    Integrate {
        /// The part of the benchmark that failed.
        stage: &'static str,
        /// The integrator's error.
        source: IntegrateError,
    },
}

impl BenchError {
    /// The [`BenchError::ThreadPool`] constructor for `threads` threads, for `map_err`.
    pub(crate) fn pool(threads: usize) -> impl Fn(rayon::ThreadPoolBuildError) -> Self {
        move |source| BenchError::ThreadPool { threads, source }
    }

    /// The [`BenchError::Integrate`] constructor for `stage`, for `map_err`.
    pub(crate) fn integrate(stage: &'static str) -> impl Fn(IntegrateError) -> Self {
        move |source| BenchError::Integrate { stage, source }
    }
}
