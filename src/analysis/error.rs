//! Errors of the analyses (structured, no strings in public signatures).

use crate::error::IntegrateError;
use crate::model::ShearProtocol;
use thiserror::Error;

/// Why an analysis could not be set up or carried out.
#[derive(Debug, Clone, Error, PartialEq)]
#[non_exhaustive]
pub enum AnalysisError {
    /// The model has no shear protocol, or its shear does not depend on time, so there is no
    /// period for a stroboscopic map.
    #[error("the model's shear {shear:?} is not periodic (a stroboscopic map needs gamma_0 > 0 and f > 0)")]
    NotPeriodic {
        /// The model's shear protocol, if it has one.
        shear: Option<ShearProtocol>,
    },
    /// The half-period map `Q` (followed by `theta -> -theta`) is a symmetry of the flow only
    /// at zero mean shear.
    #[error("the symmetric half-period map needs zero mean shear (gamma_m = {mean})")]
    NotSymmetric {
        /// The mean shear rate.
        mean: f64,
    },
    /// The state dimension is not one the analysis is instantiated for.
    #[error("state dimension {found} not supported here (allowed: {allowed})")]
    Dimension {
        /// The dimension given.
        found: usize,
        /// What is supported.
        allowed: &'static str,
    },
    /// Newton's method found no fixed point (e.g. no locked cycle at the given frequency).
    #[error("no fixed point found near the start at f = {frequency}: {reason:?}")]
    NoFixedPoint {
        /// Frequency of the attempt.
        frequency: f64,
        /// Why Newton stopped.
        reason: Box<crate::analysis::fixed_points::NewtonFailure>,
    },
    /// An integration failed.
    #[error(transparent)]
    Integrate(#[from] IntegrateError),
}
