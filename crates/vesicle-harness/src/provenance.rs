//! Provenance of results: the scene hash and the integrator block that golden files, outputs,
//! sweep rows and benchmark rows carry.

use sha2::{Digest, Sha256};
use vesicle_ks::integrate::Method;
use vesicle_ks::scene::SceneFile;

/// SHA-256 of a scene's canonical JSON ([`SceneFile::canonical_json`]).
pub trait SceneHash {
    /// Lower-case hex SHA-256 of the canonical JSON.
    fn hash(&self) -> String;
}

impl SceneHash for SceneFile {
    fn hash(&self) -> String {
        let digest = Sha256::digest(self.canonical_json().as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// Lower-case hex SHA-256 of `text`.
pub fn sha256_hex(text: &str) -> String {
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The `integrator` block of an output document.
pub fn integrator_doc(method: &Method) -> serde_json::Value {
    match method {
        Method::Rk4(m) => {
            serde_json::json!({"method": "rk4", "dt": m.dt, "max_steps": m.max_steps})
        }
        Method::Adaptive(m) => {
            serde_json::json!({"method": m.scheme, "rtol": m.rtol, "atol": m.atol, "max_steps": m.max_steps})
        }
        Method::Explicit(m) => {
            serde_json::json!({"method": m.pair, "rtol": m.rtol, "atol": m.atol, "max_steps": m.max_steps})
        }
        other => serde_json::json!({"method": other.name(), "tolerances": other.tolerances()}),
    }
}
