//! `vesicle distribution SCENE`: the angular distribution of a noisy fixed-shape scene at
//! `t = (N + phase)/f`, by an SDE ensemble or by the Fokker–Planck solver
//! ([`documents::distribution`]).

use super::{output, Failure};
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use vesicle_ks::scene::Scene;
use vesicle_sweep::documents;

/// How to compute the distribution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DistMethod {
    /// N SDE trajectories (the scene's noise block), histogrammed.
    Ensemble,
    /// The Fokker–Planck equation in a Fourier basis (no sampling noise).
    FokkerPlanck,
}

/// Arguments of `vesicle distribution`.
#[derive(Debug, Args)]
pub struct DistributionArgs {
    /// Scene file (JSON) with a `noise` block and shape rigid or jeffery.
    pub scene: PathBuf,
    /// Method.
    #[arg(long, value_enum, default_value_t = DistMethod::FokkerPlanck)]
    pub method: DistMethod,
    /// Number of whole shear periods N.
    #[arg(long, default_value_t = 10)]
    pub periods: u64,
    /// Phase within the period: 0 (t = N/f) or 0.5 (t = (N + 1/2)/f).
    #[arg(long, default_value_t = 0.0)]
    pub phase: f64,
    /// Histogram bins (ensemble) or density grid points (Fokker–Planck).
    #[arg(long, default_value_t = 100)]
    pub bins: usize,
    /// Write to this file (atomically) instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `vesicle distribution`.
pub fn run(args: DistributionArgs, limit: f64) -> Result<(), Failure> {
    output::check_out(args.out.as_deref())?;
    let scene = Scene::from_file(&args.scene)?;
    let method = match args.method {
        DistMethod::Ensemble => documents::DistMethod::Ensemble,
        DistMethod::FokkerPlanck => documents::DistMethod::FokkerPlanck,
    };
    let doc = documents::distribution(&scene, method, args.periods, args.phase, args.bins, limit)?;
    output::write_json(&doc, args.out.as_deref())
}
