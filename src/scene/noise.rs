//! The optional `noise` block of a scene (paper Sec. VII): thermal noise on a fixed-shape
//! angle, `d theta = v dt + sqrt(2 D) dW` with `D = gamma_0 / chi` (steady flow:
//! `D = |gamma_m| / chi`), and how the ensemble is drawn.
//!
//! ```json
//! "noise": {"peclet": 100.0, "trajectories": 20000, "seed": 1,
//!           "initial": "uniform", "method": "heun", "dt": 0.001}
//! ```
//! `initial` is `"uniform"` (default: uniform on `[-pi/2, pi/2)`) or `"point"` (every
//! trajectory starts at `initial.theta`); `method` is an SDE method of
//! [`SDE_METHODS`] (default `heun`); `dt` the SDE step (default 0.001).
//! Only `vesicle distribution` reads this block; `vesicle run` rejects a scene with it.

use super::{Scene, SceneFile, SceneModel, ShapeKind};
use crate::analysis::ensemble::{EnsembleConfig, InitialDistribution};
use crate::error::SceneError;
use crate::integrate::sde::{AdditiveNoise, SdeMethod, SDE_METHODS};
use crate::model::FixedShape;
use serde::{Deserialize, Serialize};

/// Default SDE step.
pub const DEFAULT_SDE_DT: f64 = 1e-3;
/// Largest ensemble a scene may request.
pub const MAX_TRAJECTORIES: usize = 100_000_000;

/// `noise.initial`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum InitialKind {
    /// Uniform on `[-pi/2, pi/2)`.
    #[default]
    Uniform,
    /// All at `initial.theta`.
    Point,
}

/// The `noise` block.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Rotational Peclet number `chi = gamma_0 / D`.
    pub peclet: f64,
    /// Ensemble size.
    pub trajectories: usize,
    /// Seed of the per-trajectory ChaCha8 streams (trajectory `i` reads stream `i`).
    pub seed: u64,
    /// Initial distribution.
    #[serde(default)]
    pub initial: InitialKind,
    /// SDE method name (default `heun`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// SDE step (default 0.001).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
}

/// Everything a noisy scene needs, built from a validated scene.
#[derive(Debug, Clone, Copy)]
pub struct NoiseSetup {
    /// The noisy fixed-shape model.
    pub problem: AdditiveNoise<FixedShape>,
    /// Peclet number.
    pub peclet: f64,
    /// The ensemble settings.
    pub ensemble: EnsembleConfig,
}

/// Validates the `noise` block (called from the scene validation when it is present).
pub(super) fn validate(s: &SceneFile, n: &NoiseSpec) -> Result<(), SceneError> {
    if !(n.peclet.is_finite() && (1e-6..=1e8).contains(&n.peclet)) {
        return Err(SceneError::invalid(
            "noise.peclet",
            n.peclet,
            "1e-6 <= peclet <= 1e8",
        ));
    }
    if n.trajectories == 0 || n.trajectories > MAX_TRAJECTORIES {
        return Err(SceneError::invalid(
            "noise.trajectories",
            n.trajectories,
            format!("1 <= trajectories <= {MAX_TRAJECTORIES}"),
        ));
    }
    if let Some(m) = &n.method {
        if SdeMethod::from_name(m).is_none() {
            let names: Vec<&str> = SDE_METHODS.iter().map(|m| m.name).collect();
            return Err(SceneError::invalid(
                "noise.method",
                format!("{m:?}"),
                format!("one of {}", names.join(", ")),
            ));
        }
    }
    if let Some(dt) = n.dt {
        if !(dt.is_finite() && dt > 0.0 && dt <= 0.1) {
            return Err(SceneError::invalid("noise.dt", dt, "0 < dt <= 0.1"));
        }
    }
    if s.vesicle.shape == ShapeKind::Deformable {
        return Err(SceneError::invalid(
            "vesicle.shape",
            "\"deformable\"",
            "\"rigid\" or \"jeffery\" when a noise block is given (thermal noise is modelled for a fixed shape only, paper Sec. VII)",
        ));
    }
    if s.flow.amplitude == 0.0 && s.flow.mean == 0.0 {
        return Err(SceneError::invalid(
            "flow.amplitude",
            0,
            "> 0 (or flow.mean != 0) with a noise block: D = gamma_0 / peclet needs a shear rate",
        ));
    }
    Ok(())
}

impl Scene {
    /// The noisy model and ensemble settings of a scene with a `noise` block.
    pub fn noise_setup(&self) -> Result<NoiseSetup, SceneError> {
        let n = self.spec.noise.as_ref().ok_or_else(|| {
            SceneError::invalid("noise", "missing", "a block {\"peclet\": chi, \"trajectories\": N, \"seed\": S} (needed for a distribution)")
        })?;
        let SceneModel::Fixed(model) = &self.model else {
            return Err(SceneError::invalid(
                "vesicle.shape",
                "\"deformable\"",
                "\"rigid\" or \"jeffery\"",
            ));
        };
        let f = &self.spec.flow;
        let scale = if f.amplitude > 0.0 && f.frequency > 0.0 {
            f.amplitude
        } else {
            (f.mean + f.amplitude).abs()
        };
        let method = n
            .method
            .as_deref()
            .map_or(Some(SdeMethod::Heun), SdeMethod::from_name)
            .unwrap_or(SdeMethod::Heun);
        Ok(NoiseSetup {
            problem: AdditiveNoise {
                model: *model,
                diffusion: scale / n.peclet,
            },
            peclet: n.peclet,
            ensemble: EnsembleConfig {
                trajectories: n.trajectories,
                seed: n.seed,
                initial: match n.initial {
                    InitialKind::Uniform => InitialDistribution::Uniform,
                    InitialKind::Point => InitialDistribution::Point(self.spec.initial.theta),
                },
                method,
                dt: n.dt.unwrap_or(DEFAULT_SDE_DT),
            },
        })
    }
}
