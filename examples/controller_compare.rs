//! Side-by-side step-size controllers of our DOP853 pair (issue 17): steps, rejected steps,
//! RHS evaluations, wall time (minimum over repeats) and the maximum error against a tight
//! reference (DOP853 at rtol 1e-13, atol 1e-15, I-controller), for the four bench scenes and
//! the TT rows; then the cost of dense output (`"output": {"mode": "dense"}`).
//!
//! `cargo run --release --example controller_compare [-- REPEATS]`

use std::path::Path;
use vesicle_ks::integrate::{Controller, Explicit, Method, Pair};
use vesicle_ks::scene::{OutputMode, Scene, SceneFile, Trajectory};

fn max_err(a: &Trajectory, r: &Trajectory) -> f64 {
    let dev = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    dev(a.samples.alpha(), r.samples.alpha())
        .max(dev(a.samples.theta(), r.samples.theta()))
        .max(dev(a.strobe.samples.alpha(), r.strobe.samples.alpha()))
        .max(dev(a.strobe.samples.theta(), r.strobe.samples.theta()))
}

fn timed(scene: &Scene, method: &Method, repeats: usize) -> Trajectory {
    let mut best: Option<Trajectory> = None;
    for _ in 0..repeats {
        let t = scene.run_with(method).expect("bench scenes run");
        if best
            .as_ref()
            .is_none_or(|b| t.stats.wall_seconds < b.stats.wall_seconds)
        {
            best = Some(t);
        }
    }
    best.expect("at least one repeat")
}

/// RHS evaluations of `controller` at the error `target`, interpolated (log-log, piecewise
/// linear) on a tolerance sweep rtol = 1e-5 ... 1e-11 (atol = rtol / 100).
fn rhs_at_error(
    scene: &Scene,
    reference: &Trajectory,
    controller: Controller,
    target: f64,
) -> Option<f64> {
    let mut pts: Vec<(f64, f64)> = (0..13)
        .map(|i| {
            let rtol = 1e-5 * 10f64.powf(-0.5 * i as f64);
            let m = Method::Explicit(
                Explicit::new(Pair::Dop853, rtol, rtol * 1e-2).with_controller(controller),
            );
            let t = scene.run_with(&m).expect("bench scenes run");
            (
                max_err(&t, reference).max(1e-16).ln(),
                (t.stats.rhs_evals as f64).ln(),
            )
        })
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let x = target.ln();
    pts.windows(2).find_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        (x >= x0 && x <= x1 && x1 > x0).then(|| (y0 + (y1 - y0) * (x - x0) / (x1 - x0)).exp())
    })
}

/// The bench TT scene run to `end` with `samples` output samples.
fn tt_scene(root: &Path, end: f64, samples: usize) -> Scene {
    let mut spec = SceneFile::read(&root.join("bench/scenes/tt.json")).expect("bench scene tt");
    spec.time.end = end;
    spec.time.samples = samples;
    Scene::new(spec).expect("valid end and samples")
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut rows: Vec<(String, Scene)> = Vec::new();
    for name in ["tt", "sw", "biased-tb", "hard"] {
        let scene = Scene::from_file(&root.join("bench/scenes").join(format!("{name}.json")))
            .expect("bench scene");
        rows.push((format!("bench {name}"), scene));
    }
    for (end, samples) in [
        (1000.0, 201),
        (1000.0, 2001),
        (1000.0, 20001),
        (1000.0, 200001),
        (100000.0, 201),
    ] {
        let scene = tt_scene(root, end, samples);
        rows.push((format!("issue TT end {end}, {samples}"), scene));
    }
    let (rtol, atol) = (1e-9, 1e-11);
    println!("DOP853 rtol {rtol:e} atol {atol:e}; wall = min over {repeats} runs; error = max |state - reference| (rtol 1e-13)");
    println!("RHS @ I's err: RHS evaluations this controller needs for the I-controller's error at rtol 1e-9 (interpolated on a sweep rtol 1e-5 ... 1e-11), relative to the I-controller's");
    println!("| scene | controller | steps | rejected | rej % | RHS evals | RHS / I | wall ms | wall / I | max err | RHS @ I's err / I |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (label, scene) in &rows {
        let reference = scene
            .run_with(&Method::Explicit(
                Explicit::new(Pair::Dop853, 1e-13, 1e-15).with_controller(Controller::I),
            ))
            .expect("reference run");
        let reps = if scene.spec().time.end > 10000.0 {
            1.max(repeats / 3)
        } else {
            repeats
        };
        let mut base: Option<(u64, f64, f64)> = None;
        let sweep = scene.spec().time.end <= 10000.0;
        for c in Controller::ALL {
            let m = Method::Explicit(Explicit::new(Pair::Dop853, rtol, atol).with_controller(c));
            let t = timed(scene, &m, reps);
            let s = t.stats;
            let err = max_err(&t, &reference);
            let (rhs0, wall0, err0) = *base.get_or_insert((s.rhs_evals, s.wall_seconds, err));
            let equal = if c == Controller::I || !sweep {
                "-".to_string()
            } else {
                rhs_at_error(scene, &reference, c, err0)
                    .map(|r| format!("{:.3}", r / rhs0 as f64))
                    .unwrap_or_else(|| "out of sweep".into())
            };
            println!(
                "| {label} | {} | {} | {} | {:.1} | {} | {:.3} | {:.3} | {:.2} | {:.1e} | {equal} |",
                c.name(),
                s.steps,
                s.rejected,
                100.0 * s.rejected as f64 / (s.steps + s.rejected).max(1) as f64,
                s.rhs_evals,
                s.rhs_evals as f64 / rhs0 as f64,
                1e3 * s.wall_seconds,
                s.wall_seconds / wall0,
                err
            );
        }
    }
    println!();
    println!("Dense output (default controller), TT end 1000: cost of the sample count");
    println!("| samples | mode | steps | RHS evals | wall ms | max err |");
    println!("|---|---|---|---|---|---|");
    for samples in [201usize, 200001] {
        let scene = tt_scene(root, 1000.0, samples);
        let reference = scene
            .run_with(&Method::Explicit(
                Explicit::new(Pair::Dop853, 1e-13, 1e-15).with_controller(Controller::I),
            ))
            .expect("reference run");
        for mode in [OutputMode::Exact, OutputMode::Dense] {
            let scene = scene.with_output(mode).expect("dop853 has dense output");
            let m = Method::Explicit(Explicit::new(Pair::Dop853, rtol, atol));
            let t = timed(&scene, &m, repeats);
            println!(
                "| {samples} | {mode:?} | {} | {} | {:.3} | {:.1e} |",
                t.stats.steps,
                t.stats.rhs_evals,
                1e3 * t.stats.wall_seconds,
                max_err(&t, &reference)
            );
        }
    }
}
