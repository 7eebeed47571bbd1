//! The deformable model of Secs. III-VI as a family in the shear frequency, and its second
//! limit cycle. The saddle-node continuation that lived here is replaced by the
//! bifurcation-aware continuation of [`super::continuation`] and [`super::bifurcation`],
//! which tells a fold from a symmetry-breaking pitchfork and never accepts a corrector by a
//! distance modulo pi.

use super::bifurcation::second_cycle_point;
use crate::integrate::Integrator;
use crate::model::{Deformable, PaperFitV09, ShapeFunctions, ShearProtocol, Viscosities};

/// The stable fixed point of the second limit cycle (the cycle around `theta = -pi/2`) of the
/// deformable model at `(gamma_0, eta_in, f)`, zero mean shear, if it exists
/// ([`second_cycle_point`] without its multipliers).
pub fn second_cycle_node<I: Integrator + Sync>(
    eta_in: f64,
    amplitude: f64,
    f: f64,
    integrator: &I,
) -> Option<[f64; 2]> {
    second_cycle_point(eta_in, amplitude, f, integrator).map(|p| [p.state[0], p.state[1]])
}

/// The deformable model with the paper's V* = 0.9 fits under zero-mean oscillatory shear.
pub fn deformable(eta_in: f64, amplitude: f64, f: f64) -> Deformable<PaperFitV09> {
    Deformable::new(
        PaperFitV09,
        Viscosities {
            eta_in,
            eta_mb: 0.0,
        },
        ShearProtocol::oscillatory(amplitude, f),
    )
}

/// The alpha interval Newton may use: the open domain `(0, alpha_max)` shrunk by `1e-6`.
pub fn alpha_bounds() -> (f64, f64) {
    (1e-6, PaperFitV09.alpha_max() - 1e-6)
}
