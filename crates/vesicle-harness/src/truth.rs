//! Truth files: the extended-precision reference of every golden scene
//! (`tests/golden/truth/NAME.json`), written by `vesicle golden truth` (and by
//! `vesicle golden regenerate`), read by `vesicle verify` to give every integrator — and the
//! golden's own SciPy DOP853 data and diffrax Dopri8 — its *true* error.
//!
//! The stated problem is the one the f64 kernel solves: the scene's numbers, the paper fit's
//! constants and (for the fixed-shape models) the kernel's own f64 rest shape, each taken
//! exactly, solved by [`vesicle_truth`] (its own right-hand side, Gragg–Bulirsch–Stoer
//! extrapolation at 128 and 192 bits). So a true error here is the integrator's error and
//! nothing else. Each file carries its provenance (library and version, bits, method,
//! tolerances, the self-check difference between the two runs, wall times), the golden file
//! it belongs to (scene hash and content hash: a regenerated golden makes it stale), and the
//! grades of the two double-precision references measured when it was written.

use crate::verify::golden::{Golden, GoldenError};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use vesicle_ks::model::FixedShapeKind;
use vesicle_ks::scene::{Scene, SceneModel};
use vesicle_ks::Samples;
use vesicle_truth::reference::{self, TruthRun, SELF_CHECK_BOUND};
use vesicle_truth::{Kind, Model, Problem, Shear, TruthError};

/// Format tag of truth files.
pub const FORMAT: &str = "vesicle-ks truth v1";

/// The arbitrary-precision library and its version (pinned in `crates/vesicle-truth`).
pub const LIBRARY: &str = "astro-float 0.9.6";

/// The method, in words.
pub const METHOD: &str = "Gragg-Bulirsch-Stoer extrapolation (Gragg's midpoint rule, harmonic step numbers 2j, Aitken-Neville in h^2, order and step-size control, exact landing on every stop time)";

/// The stated problem as written in the file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatedProblem {
    /// What is solved, in words.
    pub statement: String,
    /// `deformable`, `rigid` or `jeffery`.
    pub model: String,
    /// `eta_in`.
    pub eta_in: f64,
    /// `eta_mb`.
    pub eta_mb: f64,
    /// `V*`.
    pub reduced_volume: f64,
    /// `gamma_m`.
    pub mean: f64,
    /// `gamma_0`.
    pub amplitude: f64,
    /// `f`.
    pub frequency: f64,
    /// The fixed shape as the kernel's f64 (fixed-shape models only).
    pub alpha_rest: Option<f64>,
    /// The truth's own root of the fit minus the kernel's f64 rest shape (an independence
    /// check of the constant, not part of the problem).
    pub alpha_rest_root_difference: Option<f64>,
    /// Start time.
    pub t0: f64,
    /// The start, `[alpha, theta]` or `[theta]`.
    pub initial: Vec<f64>,
}

/// A double-precision reference graded against the truth when the file was written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Graded {
    /// `scipy` or `diffrax`.
    pub library: String,
    /// Its solver.
    pub solver: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// max |alpha - truth| (deformable scenes).
    pub max_err_alpha: Option<f64>,
    /// max |theta - truth|.
    pub max_err_theta: f64,
}

/// Provenance of a truth file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TruthProvenance {
    /// The command that wrote it.
    pub generator: String,
    /// [`LIBRARY`].
    pub library: String,
    /// [`METHOD`].
    pub method: String,
    /// The `vesicle-truth` crate's version.
    pub vesicle_truth: String,
    /// Wall seconds of the whole computation (both runs, on two threads).
    pub wall_seconds: f64,
}

/// A truth file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TruthFile {
    /// [`FORMAT`].
    pub format: String,
    /// Scene name.
    pub name: String,
    /// The golden's scene hash.
    pub scene_hash: String,
    /// The golden's content hash (a regenerated golden makes this file stale).
    pub golden_content_hash: String,
    /// The problem solved.
    pub problem: StatedProblem,
    /// State components, in order: `["alpha", "theta"]` or `["theta"]`.
    pub components: Vec<String>,
    /// Every sample and stroboscopic time of the golden, sorted, once each.
    pub t: Vec<f64>,
    /// Per time, per component: decimal strings of [`DIGITS`] significant digits.
    pub values: Vec<Vec<String>>,
    /// Largest difference between the two runs (the truth's stated error).
    pub self_check: f64,
    /// The bound it had to meet.
    pub self_check_bound: f64,
    /// Both runs (bits, tolerance, counters, wall time).
    pub runs: Vec<TruthRun>,
    /// Provenance.
    pub provenance: TruthProvenance,
    /// The golden's SciPy DOP853 data and the diffrax Dopri8 solve, graded.
    pub graded: Vec<Graded>,
}

/// The truth folder of a golden folder.
pub fn truth_dir(golden_dir: &Path) -> PathBuf {
    golden_dir.join("truth")
}

/// The truth file of a golden scene.
pub fn truth_path(golden_dir: &Path, name: &str) -> PathBuf {
    truth_dir(golden_dir).join(format!("{name}.json"))
}

/// The stated problem of a golden scene (every sample and stroboscopic time of the golden),
/// or why the truth cannot state it.
pub fn problem_for(scene: &Scene, golden: &Golden) -> Result<(Problem, StatedProblem), TruthError> {
    let stops: Vec<f64> = golden
        .samples
        .t()
        .iter()
        .chain(golden.strobe.t())
        .copied()
        .collect();
    problem_at(scene, &golden.name, stops)
}

/// The stated problem of `scene` landing on `stops` (sorted and deduplicated here).
pub fn problem_at(
    scene: &Scene,
    name: &str,
    mut stops: Vec<f64>,
) -> Result<(Problem, StatedProblem), TruthError> {
    let spec = scene.spec();
    let v = &spec.vesicle;
    let shear = Shear {
        mean: spec.flow.mean,
        amplitude: spec.flow.amplitude,
        frequency: spec.flow.frequency,
    };
    let (kind, alpha_rest, initial) = match scene.model() {
        SceneModel::Deformable(_) => (
            Kind::Deformable,
            None,
            vec![spec.initial.alpha.unwrap_or(0.0), spec.initial.theta],
        ),
        SceneModel::Fixed(f) => (
            match f.kind {
                FixedShapeKind::Jeffery => Kind::Jeffery,
                _ => Kind::Rigid,
            },
            Some(f.alpha),
            vec![spec.initial.theta],
        ),
        _ => {
            return Err(TruthError::Unsupported(format!(
                "scene {}: the ellipsoid family (V* = {}, eta_mb = {}) is not implemented in the \
                 truth's right-hand side yet",
                name, v.reduced_volume, v.eta_mb
            )))
        }
    };
    let model = Model {
        kind,
        eta_in: v.eta_in,
        eta_mb: v.eta_mb,
        reduced_volume: v.reduced_volume,
        shear,
        alpha_rest,
    };
    model.check()?;
    stops.sort_by(f64::total_cmp);
    stops.dedup_by(|a, b| a.to_bits() == b.to_bits());
    let t0 = stops.first().copied().unwrap_or(0.0);
    let root_difference = alpha_rest.map(|a| {
        vesicle_truth::with_precision(192, || {
            use vesicle_truth::Real;
            (vesicle_truth::PaperFit::rest_shape::<vesicle_truth::Big>()
                - vesicle_truth::Big::of(a))
            .to_f64()
        })
    });
    let stated = StatedProblem {
        statement: "the problem the f64 kernel solves: the scene's numbers, the paper fit's constants and \
                    the kernel's f64 rest shape (fixed-shape models) taken exactly; pi, sin, cos, exp and \
                    sqrt exact; the truth's own right-hand side (crates/vesicle-truth, written from \
                    docs/model.md)"
            .into(),
        model: match kind {
            Kind::Deformable => "deformable",
            Kind::Rigid => "rigid",
            Kind::Jeffery => "jeffery",
        }
        .into(),
        eta_in: v.eta_in,
        eta_mb: v.eta_mb,
        reduced_volume: v.reduced_volume,
        mean: shear.mean,
        amplitude: shear.amplitude,
        frequency: shear.frequency,
        alpha_rest,
        alpha_rest_root_difference: root_difference,
        t0,
        initial: initial.clone(),
    };
    Ok((
        Problem {
            model,
            t0,
            initial,
            stops,
        },
        stated,
    ))
}

impl TruthFile {
    /// A truth file of `problem` (no golden behind it: empty hashes, nothing graded), for
    /// grading runs of scenes that have no golden, such as the property tests'.
    pub fn from_truth(name: &str, problem: &Problem, truth: vesicle_truth::Truth) -> TruthFile {
        TruthFile {
            format: FORMAT.into(),
            name: name.into(),
            scene_hash: String::new(),
            golden_content_hash: String::new(),
            problem: StatedProblem {
                statement: String::new(),
                model: format!("{:?}", problem.model.kind).to_lowercase(),
                eta_in: problem.model.eta_in,
                eta_mb: problem.model.eta_mb,
                reduced_volume: problem.model.reduced_volume,
                mean: problem.model.shear.mean,
                amplitude: problem.model.shear.amplitude,
                frequency: problem.model.shear.frequency,
                alpha_rest: problem.model.alpha_rest,
                alpha_rest_root_difference: None,
                t0: problem.t0,
                initial: problem.initial.clone(),
            },
            components: if problem.model.dim() == 2 {
                vec!["alpha".to_string(), "theta".to_string()]
            } else {
                vec!["theta".to_string()]
            },
            t: problem.stops.clone(),
            values: truth.values,
            self_check: truth.self_check,
            self_check_bound: SELF_CHECK_BOUND,
            runs: truth.runs,
            provenance: TruthProvenance {
                generator: "vesicle-harness".into(),
                library: LIBRARY.into(),
                method: METHOD.into(),
                vesicle_truth: env!("CARGO_PKG_VERSION").into(),
                wall_seconds: 0.0,
            },
            graded: Vec::new(),
        }
    }

    /// Computes the truth of a golden scene (both runs) and grades the golden's SciPy data.
    pub fn compute(scene: &Scene, golden: &Golden) -> Result<TruthFile, TruthError> {
        let start = std::time::Instant::now();
        let (problem, stated) = problem_for(scene, golden)?;
        let truth = reference::truth(&problem)?;
        let mut file = TruthFile::from_truth(&golden.name, &problem, truth);
        file.scene_hash = golden.scene_hash.clone();
        file.golden_content_hash = golden.content_hash.clone();
        file.problem = stated;
        file.provenance.generator = "vesicle golden truth".into();
        let (ea, et) = file.true_errors(&golden.samples, Some(&golden.strobe));
        file.graded.push(Graded {
            library: golden.reference.library.clone(),
            solver: golden.reference.solver.clone(),
            rtol: golden.reference.rtol,
            atol: golden.reference.atol,
            max_err_alpha: ea,
            max_err_theta: et.unwrap_or(f64::NAN),
        });
        file.provenance.wall_seconds = start.elapsed().as_secs_f64();
        Ok(file)
    }

    /// The truth at time `t` (bit-exact match of a stop time), per component.
    pub fn at(&self, t: f64) -> Option<&[String]> {
        self.t
            .binary_search_by(|x| x.total_cmp(&t))
            .ok()
            .map(|i| self.values[i].as_slice())
    }

    /// max |alpha - truth| and max |theta - truth| of `samples` (and `strobe`) over the times
    /// that the truth holds, computed at 256 bits; `None` for a component the truth does not
    /// have or when no time matches. A non-finite value counts as an infinite error.
    pub fn true_errors(
        &self,
        samples: &Samples,
        strobe: Option<&Samples>,
    ) -> (Option<f64>, Option<f64>) {
        let ia = self.components.iter().position(|c| c == "alpha");
        let it = self.components.iter().position(|c| c == "theta");
        let mut worst = [None::<f64>, None::<f64>];
        let mut add = |s: &Samples| {
            for k in 0..s.len() {
                let Some(v) = self.at(s.t()[k]) else { continue };
                for (slot, idx, value) in [(0, ia, s.alpha()[k]), (1, it, s.theta()[k])] {
                    let Some(i) = idx else { continue };
                    let e = reference::error_of(value, &v[i])
                        .map(f64::abs)
                        .unwrap_or(f64::INFINITY);
                    let e = if e.is_nan() { f64::INFINITY } else { e };
                    worst[slot] = Some(worst[slot].map_or(e, |w: f64| w.max(e)));
                }
            }
        };
        add(samples);
        if let Some(s) = strobe {
            add(s);
        }
        (worst[0], worst[1])
    }

    /// The file's canonical text.
    pub fn to_text(&self) -> String {
        serde_json::to_string_pretty(self).expect("truth files serialise") + "\n"
    }

    /// Loads the truth of `golden` from `golden_dir`: `Ok(None)` when there is no file,
    /// an error when it is unreadable, of another format, or stale (its golden's scene or
    /// content hash differs), or when its self-check exceeds its bound.
    pub fn load(golden_dir: &Path, golden: &Golden) -> Result<Option<TruthFile>, GoldenError> {
        let path = truth_path(golden_dir, &golden.name);
        let err = |message: String| GoldenError {
            path: path.display().to_string(),
            message,
        };
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(err(e.to_string())),
        };
        let file: TruthFile =
            serde_json::from_str(&text).map_err(|e| err(format!("not a truth file: {e}")))?;
        if file.format != FORMAT {
            return Err(err(format!(
                "format {:?}, expected {FORMAT:?}",
                file.format
            )));
        }
        if file.scene_hash != golden.scene_hash || file.golden_content_hash != golden.content_hash {
            return Err(err(format!(
                "stale: written for another version of golden {} (run `vesicle golden truth {}`)",
                golden.name, golden.name
            )));
        }
        if file.self_check.is_nan()
            || file.self_check > SELF_CHECK_BOUND
            || file.values.len() != file.t.len()
        {
            return Err(err(format!(
                "self-check {:e} exceeds {SELF_CHECK_BOUND:e}, or the values do not match the times",
                file.self_check
            )));
        }
        let digits = |v: &str| {
            v.split(['e', 'E'])
                .next()
                .unwrap_or("")
                .bytes()
                .filter(u8::is_ascii_digit)
                .count()
        };
        if file
            .values
            .iter()
            .flatten()
            .any(|v| v != "0.0" && digits(v) < 25)
        {
            return Err(err("a value with fewer than 25 significant digits".into()));
        }
        Ok(Some(file))
    }
}

/// Why `vesicle golden truth` failed.
#[derive(Debug, thiserror::Error)]
pub enum TruthFileError {
    /// A golden could not be loaded.
    #[error(transparent)]
    Golden(#[from] GoldenError),
    /// The truth could not be computed.
    #[error("{scene}: {source}")]
    Truth {
        /// Scene name.
        scene: String,
        /// Why.
        source: TruthError,
    },
    /// The file could not be written.
    #[error("{0}")]
    Write(String),
}

/// A grader of a double-precision reference at the truth's times (the diffrax solve, through
/// the Python bridge): returns its samples and the solver record's library and solver names.
pub type Grader<'a> = &'a (dyn Fn(&Scene, &Golden, &[f64]) -> Result<(Samples, String, String, f64, f64), String>
         + Sync);

/// What [`regenerate`] did: the files written, and the scenes skipped with the reason.
pub type Regenerated = (Vec<PathBuf>, Vec<(String, String)>);

/// Computes and writes the truth of every golden scene of `dir` (or of the scenes `names`),
/// skipping (and reporting) those the truth cannot state; `grade` adds a graded reference.
/// Returns (written paths, skipped scenes with the reason); a scene whose truth fails (its
/// self-check above the bound, a domain exit) is reported, the others are still written, and
/// the first failure is the error.
pub fn regenerate(
    dir: &Path,
    names: &[String],
    grade: Option<Grader<'_>>,
) -> Result<Regenerated, TruthFileError> {
    let pairs = crate::verify::load_all_without_truth(dir)?;
    let chosen: Vec<_> = pairs
        .into_iter()
        .filter(|(_, g)| names.is_empty() || names.iter().any(|n| n == &g.name))
        .collect();
    if let Some(missing) = names
        .iter()
        .find(|n| !chosen.iter().any(|(_, g)| &g.name == *n))
    {
        return Err(TruthFileError::Write(format!(
            "no golden scene named {missing:?} in {}",
            dir.display()
        )));
    }
    std::fs::create_dir_all(truth_dir(dir))
        .map_err(|e| TruthFileError::Write(format!("{}: {e}", truth_dir(dir).display())))?;
    let pb = crate::progress::bar(chosen.len() as u64, "truth");
    let mut written = Vec::new();
    let mut skipped = Vec::new();
    let mut failures = Vec::new();
    for (scene, g) in &chosen {
        let mut file = match TruthFile::compute(scene, g) {
            Ok(f) => f,
            Err(TruthError::Unsupported(why)) => {
                skipped.push((g.name.clone(), why));
                pb.inc(1);
                continue;
            }
            Err(source) => {
                // the others are still computed and written; the first failure is returned
                crate::output::note(&format!("{}: {source}", g.name));
                failures.push(TruthFileError::Truth {
                    scene: g.name.clone(),
                    source,
                });
                pb.inc(1);
                continue;
            }
        };
        if let Some(grade) = grade {
            match grade(scene, g, &file.t) {
                Ok((samples, library, solver, rtol, atol)) => {
                    let (ea, et) = file.true_errors(&samples, None);
                    file.graded.push(Graded {
                        library,
                        solver,
                        rtol,
                        atol,
                        max_err_alpha: ea,
                        max_err_theta: et.unwrap_or(f64::NAN),
                    });
                }
                Err(e) => {
                    return Err(TruthFileError::Write(format!(
                        "{}: grading the cross-check failed: {e}",
                        g.name
                    )))
                }
            }
        }
        let path = truth_path(dir, &g.name);
        crate::output::write_file(&path, file.to_text().as_bytes())
            .map_err(|e| TruthFileError::Write(e.to_string()))?;
        crate::output::note(&format!(
            "{}: self-check {:.1e}, {:.1} s ({} and {} steps)",
            g.name,
            file.self_check,
            file.provenance.wall_seconds,
            file.runs[0].stats.steps,
            file.runs[1].stats.steps
        ));
        written.push(path);
        pb.inc(1);
    }
    pb.finish_and_clear();
    match failures.into_iter().next() {
        Some(first) => Err(first),
        None => Ok((written, skipped)),
    }
}
