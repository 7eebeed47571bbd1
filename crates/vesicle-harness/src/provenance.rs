//! Provenance of results: the scene hash that golden files, outputs and benchmark rows carry.

use sha2::{Digest, Sha256};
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
