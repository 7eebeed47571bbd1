//! Helpers shared by the integration tests (`mod common;` in each file that uses them).

use vesicle_ks::model::{Deformable, PaperFitV09};

/// The tank-treading scene of the kernel tests: the deformable model with the paper's
/// V* = 0.9 fits, `eta_in = 1`, `eta_mb = 0`, zero-mean oscillatory shear of amplitude 1 at
/// `f = 0.1` (the public constructor [`vesicle_ks::analysis::fold::deformable`]).
pub fn tt_model() -> Deformable<PaperFitV09> {
    vesicle_ks::analysis::fold::deformable(1.0, 1.0, 0.1)
}
