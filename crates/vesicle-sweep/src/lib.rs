//! The per-point analyses of vesicle-ks as JSON documents: one implementation that the CLI
//! (`vesicle attractors`, `strobe-fixed-points`, `rotation-number`, `fold`, `distribution`),
//! the Python package `vesicle_ks` and parameter sweeps all call, so that the three give the
//! same document, to the last bit, for the same input.
//!
//! Each function validates its arguments (the CLI's messages, naming the option and its
//! allowed range), runs the kernel's analysis and returns the document with its provenance
//! (scene hash, integrator and tolerances). Failures are a [`DocError`].
//!
//! Parameter sweeps: a [`SweepSpec`] (JSON, [`spec`]) names a base scene, axes over scene
//! fields and the [`analysis::Analysis`] at each point; [`run_local`] evaluates it on this
//! machine (rayon) into a directory of Parquet shards written by the one writer of [`shard`];
//! [`run_shard`] is the unit of work a distributed engine (Dask, from the Python package)
//! runs. A finished shard is never recomputed.

pub mod analysis;
pub mod digest;
pub mod documents;
pub mod run;
pub mod shard;
pub mod spec;

pub use documents::{DocError, SCHEMA_VERSION};
pub use run::{plan, run_local, run_shard, RunSummary};
pub use spec::{Sweep, SweepSpec};
