//! # vesicle-ks
//!
//! The kernel of the generalized Keller–Skalak (KS) dynamics of a fluid vesicle in steady and
//! oscillatory shear flow, after H. Noguchi, *Dynamics of fluid vesicles in oscillatory shear
//! flow*. Two state variables, the Taylor deformation `alpha` and the inclination angle
//! `theta`, driven by the shear `gamma(t) = gamma_m + gamma_0 sin(2 pi f t)`:
//!
//! ```text
//! d theta/dt = gamma(t)/2 (-1 + B(alpha) cos 2 theta)
//! d alpha/dt = (1 - (alpha/alpha_max)^2) (c S(alpha) + gamma(t) A1 sin 2 theta)
//! ```
//!
//! The model, its units and the two corrections to the printed paper are in `docs/model.md`
//! of the repository. This crate is lean on purpose (no plotting, command line or Python);
//! the `vesicle` command line, the figures and the cross-validation harness are the member
//! crates `vesicle-cli`, `vesicle-plot` and `vesicle-harness` of the same workspace.
//!
//! ## Layers
//!
//! Each layer depends only on the ones above it:
//!
//! | module | what |
//! |---|---|
//! | [`model`] | the shear protocol, the shape functions (the paper's V* = 0.9 fits, the ellipsoid family at any V*), and the models behind [`model::VectorField`]: [`model::Deformable`] (alpha, theta), [`model::FixedShape`] (rigid KS or Jeffery: theta only) |
//! | [`integrate`] | the [`integrate::Integrator`] trait, RK4 (the paper's method), our DOP853, diffsol's BDF, ESDIRK34, TR-BDF2 and TSIT45, the SDE schemes; every integrator lands exactly on each requested time |
//! | [`analysis`] | steady phases, the stroboscopic map and its fixed points, attractors, continuation, frequency responses, mean-shear measures, ensembles and the Fokker–Planck solver |
//! | [`scene`] | one experiment as JSON, validated once (every field with its allowed range), and the registry of models and integrators |
//! | [`error`] | one error per layer and the umbrella [`Error`] |
//!
//! ## Run a scene
//!
//! A scene is the JSON a user writes (schema in the README); validation names any bad field
//! with its allowed range, and running it lands on every output time and on every
//! stroboscopic time `t = n/f`:
//!
//! ```
//! use vesicle_ks::scene::{Scene, SceneFile};
//!
//! let json = r#"{
//!     "vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "eta_mb": 0.0, "shape": "deformable"},
//!     "flow": {"mean": 0.0, "amplitude": 1.0, "frequency": 0.1},
//!     "initial": {"alpha": 0.325, "theta": 0.0},
//!     "time": {"end": 20.0, "samples": 3},
//!     "integrator": {"method": "dop853", "rtol": 1e-9, "atol": 1e-11}
//! }"#;
//! let scene = Scene::new(SceneFile::parse(json, "example")?)?;
//! let run = scene.run()?;
//! assert_eq!(run.samples.t(), [0.0, 10.0, 20.0]);
//! assert_eq!(run.strobe.n, vec![0, 1, 2]); // t = 0, 10, 20 are whole periods
//! assert!(run.samples.alpha().iter().all(|a| *a > 0.0 && *a < 0.356));
//!
//! // A bad field is an error that names it and its range.
//! let bad = json.replace("\"eta_in\": 1.0", "\"eta_in\": -1.0");
//! let err = Scene::new(SceneFile::parse(&bad, "bad")?).unwrap_err();
//! assert!(err.to_string().contains("vesicle.eta_in"));
//! # Ok::<(), vesicle_ks::Error>(())
//! ```
//!
//! ## Pick an integrator and integrate a model directly
//!
//! Models are plain values; any [`integrate::Integrator`] integrates any
//! [`model::VectorField`]. Here the paper's RK4 and our DOP853 agree on the rigid KS
//! vesicle, whose angle returns exactly to its start after each period (the accumulated
//! strain is periodic):
//!
//! ```
//! use vesicle_ks::integrate::{rk4::Rk4, Explicit, Integrator, Pair};
//! use vesicle_ks::model::{FixedShape, PaperFitV09, ShearProtocol, Viscosities};
//!
//! let shear = ShearProtocol::oscillatory(1.0, 0.1); // gamma_0 = 1, f = 0.1
//! let v = Viscosities { eta_in: 1.0, eta_mb: 0.0 };
//! let rigid = FixedShape::rigid(&PaperFitV09, v, shear);
//! let stops = [10.0, 20.0]; // two periods
//! let dop = Explicit::new(Pair::Dop853, 1e-10, 1e-12).integrate(&rigid, 0.0, [0.3], &stops)?;
//! let rk4 = Rk4::new(1e-3).integrate(&rigid, 0.0, [0.3], &stops)?;
//! assert!((dop.y[1][0] - 0.3).abs() < 1e-8);
//! assert!((rk4.y[1][0] - dop.y[1][0]).abs() < 1e-8);
//! # Ok::<(), vesicle_ks::Error>(())
//! ```
//!
//! ## Build a stroboscopic map and find its fixed points
//!
//! The stroboscopic map `P` advances a state by one shear period (taken from the model's own
//! shear protocol); its fixed points are the limit cycles, their Floquet multipliers say
//! which are stable. At `(gamma_0, eta_in, f) = (1, 1, 0.25)` two stable cycles coexist with a
//! strongly repelling saddle between them (the paper's Fig. 5a):
//!
//! ```
//! use vesicle_ks::analysis::default_method;
//! use vesicle_ks::analysis::fixed_points::{find_fixed_points, SearchOptions};
//! use vesicle_ks::analysis::fold::{alpha_bounds, deformable};
//! use vesicle_ks::analysis::strobe::StroboscopicMap;
//!
//! let model = deformable(1.0, 1.0, 0.25); // eta_in, gamma_0, f
//! let method = default_method();          // our DOP853 at rtol 1e-10
//! let map = StroboscopicMap::new(&model, &method)?;
//! let cycles = find_fixed_points(&map, 0.325, alpha_bounds(), &SearchOptions::default());
//! assert_eq!(cycles.iter().filter(|c| c.stable).count(), 2);
//! assert!(cycles.iter().any(|c| !c.stable && c.moduli()[0] > 10.0));
//! # Ok::<(), vesicle_ks::Error>(())
//! ```
//!
//! ## The integrator registry
//!
//! [`integrate::METHODS`] names every integrator; [`integrate::registry`] configures them by
//! name (`registry::all(tolerances, dt)` gives every one, [`integrate::Ladder`] the tolerance
//! ladders of `vesicle verify` and the benchmark).
//!
//! ## Features
//!
//! | feature | default | what |
//! |---|---|---|
//! | `parallel` | on | the analyses that run many independent integrations (attractor basins, fixed-point seeds, response sweeps, noisy ensembles) spread them over rayon's thread pool; without it (`default-features = false`, no rayon in the build) they run one after the other with the same results |
#![warn(missing_docs)]

pub mod analysis;
pub mod error;
pub mod integrate;
pub mod model;
mod parallel;
pub mod scene;
pub mod settings;

pub use error::{Error, Result};
pub use integrate::Samples;
