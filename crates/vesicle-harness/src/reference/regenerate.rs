//! `vesicle golden regenerate`: writes `tests/golden/NAME.json` for each golden scene from
//! two independent reference solvers, SciPy's DOP853 (stored) and diffrax's Dopri8 (the
//! cross-check), both at rtol 1e-12, atol 1e-14.
//!
//! Agreement bound: each reference keeps its local error per step within rtol |y| + atol, so
//! each one's global error is below its accumulated tolerance `steps (rtol |y|_max + atol)`;
//! the two must agree within the sum of the two, or regeneration fails naming the scene, the
//! variable and the time where they part, and that golden file is left as it was.
//! Output is deterministic (same solvers, same floats, shortest round-trip printing), so a
//! second regeneration gives byte-identical files.

use super::{solve, ReferenceError, ReferenceSolution};
use crate::provenance::SceneHash;
use crate::verify::golden::{self, Agreement, Golden, SolverRecord, FORMAT};
use std::path::{Path, PathBuf};
use vesicle_ks::scene::{merge_stops, output_times, SceneFile};
use vesicle_ks::Samples;

/// Reference tolerance: as tight as both libraries hold in double precision.
pub const RTOL: f64 = golden::REFERENCE_RTOL;
/// Absolute tolerance.
pub const ATOL: f64 = golden::REFERENCE_ATOL;

fn steps_of(sol: &ReferenceSolution) -> u64 {
    sol.stats.get("steps").and_then(|v| v.as_u64()).unwrap_or(0)
}

/// Regenerates the golden file of one scene file in `dir`; returns its path.
pub fn regenerate_one(dir: &Path, scene_file: &Path) -> Result<PathBuf, ReferenceError> {
    let label = scene_file.display().to_string();
    let regen = |message: String| ReferenceError::Regeneration {
        scene: label.clone(),
        message,
    };
    let spec = SceneFile::read(scene_file).map_err(|e| regen(e.to_string()))?;
    // Validate exactly as a run would.
    vesicle_ks::scene::Scene::new(spec.clone()).map_err(|e| regen(e.to_string()))?;
    let times = output_times(spec.time.end, spec.time.samples);
    let strobe_times = spec.shear().stroboscopic_times(0.0, spec.time.end);
    let stops = merge_stops(&times, &strobe_times);
    let t_eval: Vec<f64> = stops.iter().map(|s| s.0).collect();

    let primary = solve(&spec, &label, "scipy", "DOP853", RTOL, ATOL, &t_eval)?;
    let check = solve(&spec, &label, "diffrax", "Dopri8", RTOL, ATOL, &t_eval)?;

    let scale = primary
        .samples
        .alpha()
        .iter()
        .chain(primary.samples.theta())
        .fold(1.0f64, |m, v| m.max(v.abs()));
    let bound = golden::reference_bound(steps_of(&primary) + steps_of(&check), RTOL, ATOL, scale);
    let (mut max_a, mut max_t, mut worst_t, mut worst) = (0.0f64, 0.0f64, 0.0, 0.0f64);
    for k in 0..t_eval.len() {
        let (da, dt) = (
            (primary.samples.alpha()[k] - check.samples.alpha()[k]).abs(),
            (primary.samples.theta()[k] - check.samples.theta()[k]).abs(),
        );
        max_a = max_a.max(da);
        max_t = max_t.max(dt);
        if da.max(dt) > worst {
            worst = da.max(dt);
            worst_t = t_eval[k];
        }
        if da > bound || dt > bound {
            let var = if da > bound { "alpha" } else { "theta" };
            return Err(regen(format!(
                "SciPy DOP853 and diffrax Dopri8 part at t = {}: {var} differs by {:e} > bound {bound:e} (alpha {} vs {}, theta {} vs {})",
                t_eval[k],
                da.max(dt),
                primary.samples.alpha()[k],
                check.samples.alpha()[k],
                primary.samples.theta()[k],
                check.samples.theta()[k]
            )));
        }
    }

    // Split the reference back into the output times and the stroboscopic ones.
    let (mut alpha, mut theta) = (vec![0.0; times.len()], vec![0.0; times.len()]);
    let mut strobe = Samples::default();
    for ((&(t, si, sj), a), th) in stops
        .iter()
        .zip(primary.samples.alpha())
        .zip(primary.samples.theta())
    {
        if let Some(si) = si {
            alpha[si] = *a;
            theta[si] = *th;
        }
        if sj.is_some() {
            strobe.push(t, *a, *th);
        }
    }
    let samples = Samples::new(times, alpha, theta).map_err(|e| regen(e.to_string()))?;
    let mut g = Golden {
        format: FORMAT.into(),
        name: scene_file
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("scene")
            .into(),
        hard_case: golden::is_hard_case(scene_file),
        scene_hash: spec.hash(),
        content_hash: String::new(),
        scene: spec,
        provenance: serde_json::json!({
            "generator": "vesicle golden regenerate",
            "vesicle_ks": env!("CARGO_PKG_VERSION"),
            "script": super::SCRIPT,
            "versions": primary.versions,
        }),
        reference: SolverRecord {
            library: primary.library.clone(),
            solver: primary.solver.clone(),
            rtol: RTOL,
            atol: ATOL,
            stats: primary.stats.clone(),
        },
        cross_check: SolverRecord {
            library: check.library.clone(),
            solver: check.solver.clone(),
            rtol: RTOL,
            atol: ATOL,
            stats: check.stats.clone(),
        },
        agreement: Agreement {
            max_abs_alpha: max_a,
            max_abs_theta: max_t,
            bound,
            worst_t,
        },
        samples,
        strobe,
    };
    g.content_hash = g.compute_content_hash();
    let path = golden::golden_path(dir, scene_file);
    crate::output::write_file(&path, g.to_text().as_bytes()).map_err(|e| regen(e.to_string()))?;
    Ok(path)
}

/// Regenerates the given scene files (all golden scenes when empty).
pub fn regenerate(dir: &Path, scenes: &[PathBuf]) -> Result<Vec<PathBuf>, ReferenceError> {
    super::check_environment()?;
    let files = if scenes.is_empty() {
        golden::scene_files(dir).map_err(|e| ReferenceError::Regeneration {
            scene: dir.display().to_string(),
            message: e.to_string(),
        })?
    } else {
        scenes.to_vec()
    };
    let pb = crate::progress::bar(files.len() as u64, "golden");
    let mut out = Vec::new();
    for f in &files {
        pb.set_message(
            f.file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("")
                .to_string(),
        );
        out.push(regenerate_one(dir, f)?);
        pb.inc(1);
    }
    pb.finish_and_clear();
    Ok(out)
}
