//! The one place that maps names to types: models by `vesicle.shape`, integrators by
//! `integrator.method` (see [`crate::integrate::METHODS`]). `vesicle list` prints both.

use serde::{Deserialize, Serialize};

/// `vesicle.shape`: which model a scene needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum ShapeKind {
    /// Deformable KS: `(alpha, theta)`.
    Deformable,
    /// Rigid KS at the rest shape: `theta` only, `B = B(alpha_0)`.
    Rigid,
    /// Jeffery's solid ellipsoid: `theta` only, `B = f0 f1`.
    Jeffery,
}

/// One model registry entry.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ModelInfo {
    /// The `vesicle.shape` value.
    pub name: &'static str,
    /// State variables.
    pub state: &'static [&'static str],
    /// Scene fields the model reads.
    pub fields: &'static [&'static str],
    /// What it is.
    pub description: &'static str,
}

/// The model registry.
pub const MODELS: &[ModelInfo] = &[
    ModelInfo {
        name: "deformable",
        state: &["alpha", "theta"],
        fields: &[
            "vesicle.reduced_volume",
            "vesicle.eta_in",
            "vesicle.eta_mb",
            "flow.*",
            "initial.alpha",
            "initial.theta",
        ],
        description: "generalized Keller-Skalak: shape and angle (paper Eqs. 3-5)",
    },
    ModelInfo {
        name: "rigid",
        state: &["theta"],
        fields: &[
            "vesicle.reduced_volume",
            "vesicle.eta_in",
            "vesicle.eta_mb",
            "flow.*",
            "initial.theta",
        ],
        description:
            "Keller-Skalak with the shape fixed at the rest shape alpha_0; B = B(alpha_0) constant",
    },
    ModelInfo {
        name: "jeffery",
        state: &["theta"],
        fields: &["vesicle.reduced_volume", "flow.*", "initial.theta"],
        description: "Jeffery's solid ellipsoid (eta_in -> infinity), B = f0 f1 at alpha_0",
    },
];
