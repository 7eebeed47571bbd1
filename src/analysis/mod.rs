//! Analyses built on the integrators: steady-flow phases, the stroboscopic map, its
//! attractors and fixed points, saddle-node continuation, frequency responses and the
//! finite-mean-shear measures of Sec. VI.
//!
//! Every analysis is generic over any [`crate::integrate::Integrator`] (a [`Method`] is one);
//! [`default_method`] is the one the figures and `vesicle reproduce` use, with its accuracy
//! stated there. The stroboscopic period is always the model's own shear period.

pub mod attractors;
pub mod bifurcation;
pub mod continuation;
pub mod distribution;
pub mod ensemble;
pub mod error;
pub mod fixed_points;
pub mod fokker_planck;
pub mod fold;
pub mod mean_shear;
pub mod response;
pub mod steady;
pub mod strobe;

use crate::integrate::Method;

/// The analyses' default integrator: our DOP853 (Hairer's 8(5,3) pair) at `rtol = 1e-10`,
/// `atol = 1e-12`.
///
/// Why: on these smooth, mostly non-stiff problems it is the fastest method of the registry
/// at equal error (bench/results/work-precision.md: 1.4 to 4.6 times faster than diffsol's
/// tsit45 at 1e-6 and 1e-9, which the analyses used before, and 50 to 600 times faster than
/// the paper's RK4 at `dt = 5e-4`), and at this tolerance its stroboscopic samples agree with
/// RK4 at `dt = 5e-4` to below `1e-8` (checked in `tests/analysis.rs`), far below every
/// tolerance of the analyses (`>= 1e-7`).
pub fn default_method() -> Method {
    crate::integrate::registry::analysis()
}
