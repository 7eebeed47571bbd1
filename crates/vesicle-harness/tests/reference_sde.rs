//! Path-by-path cross-check of our SDE integrators against diffrax (issue 6, item 5; feature
//! `reference` and the Python environment of `ci/setup-python.sh`).
//!
//! For the fixed-shape models, `d theta = v(theta, t) dt + sqrt(2 D) dW` with
//! `v = gamma(t)/2 (-1 + B cos 2 theta)`, `gamma(t) = gamma_0 sin(2 pi f t)`, the Brownian
//! increments `dW_k = sqrt(dt) Z_k` are drawn here from [`StreamRng`], integrated with our
//! Euler–Maruyama and stochastic Heun through [`SdeMethod::integrate_path`], and the same
//! increments are integrated by diffrax's `Euler` and `Heun`
//! (`reference/python/vesicle_ref/sde.py`, drift from the Python reference models).
#![cfg(feature = "reference")]

use std::path::Path;
use std::process::Command;
use std::time::Instant;
use vesicle_harness::reference::sde::{solve_sde_path, SdePath};
use vesicle_harness::reference::ReferenceError;
use vesicle_ks::integrate::sde::rng::StreamRng;
use vesicle_ks::integrate::sde::{AdditiveNoise, SdeMethod};
use vesicle_ks::model::FixedShape;
use vesicle_ks::scene::{Scene, SceneFile, SceneModel};

const DT: f64 = 1e-3;
/// Two shear periods at f = 0.1.
const T_END: f64 = 20.0;
/// Stops every 50 steps.
const STOP_SPACING: f64 = 0.05;
const THETA_0: f64 = 0.3;
const SEED: u64 = 2010;
/// Unit roundoff of f64, 2^-53.
const U: f64 = f64::EPSILON / 2.0;

/// The committed golden scene `name` (eta_in = 1, V* = 0.9 paper fit, gamma_0 = 1,
/// f = 0.1) started from theta_0 = 0.3.
fn scene(name: &str) -> (SceneFile, FixedShape) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/scenes");
    let mut spec = SceneFile::read(&dir.join(format!("{name}.json"))).unwrap();
    spec.initial.theta = THETA_0;
    assert_eq!(
        (spec.flow.mean, spec.flow.amplitude, spec.flow.frequency),
        (0.0, 1.0, 0.1)
    );
    let model = match Scene::new(spec.clone()).unwrap().model().clone() {
        SceneModel::Fixed(m) => m,
        other => panic!("{name} is not a fixed-shape scene: {other:?}"),
    };
    (spec, model)
}

/// Max |a - b| over the stops, `a` ours at the stops, `b` a diffrax path.
fn max_diff(ours: &[f64], stops: &[f64], theirs: &SdePath) -> f64 {
    ours.iter()
        .zip(stops)
        .map(|(x, &t)| (x - theirs.at(t).expect("stop is a grid point")).abs())
        .fold(0.0, f64::max)
}

/// Worst-case first-order bound on |ours - diffrax| for one path (u = 2^-53, n steps to
/// T, v_max = gamma_0 (1 + |B|)/2). Both sides run the same finite recursion; the
/// discrepancy obeys e_{k+1} = (1 + h v'_k) e_k + r_k, v' = -gamma B sin 2 theta, so
/// e_N = sum_k P_{k+1..N} r_k with P the product of the (1 + h v'), bounded by `growth`
/// G, the largest product over any window of steps along the path. The local terms r_k:
///
/// 1. Step sizes. diffrax steps by t'_{k+1} - t'_k with t'_k = t0 + k dt (<= 2 roundings
///    of size u T, within 4 u T of k dt); we step by h = (b - a)/m between stops, whose running sum
///    C_k is within 4 u T of k dt too. So dh_k = d_{k+1} - d_k with |d_k| <= 8 u T, and
///    r_k = dh_k w_k (w the step's drift). Summing by parts, sum_k P dh_k w_k
///    <= 8 u T G (2 v_max + TV(w) + T gamma_0 |B| v_max), TV the total variation of the
///    drift along the path (bounded by 2 TV of v at the grid points, measured along the
///    diffrax path; the noise moves v every step).
/// 2. Order of the additions (x + h v + sigma dW is associated differently; Heun has one
///    more addition): <= 4 roundings of |theta| per side, 8 u |theta|_max per step.
/// 3. cos and sin of XLA and of Rust's libm (a few ulp) and the time offsets in gamma's
///    argument (<= 8 u T): T v_max (8 u + 16 pi f u T) over the whole path.
/// 4. B, computed independently on both sides: T gamma_0/2 |dB| over the whole path.
///
/// ```text
/// tol = G [ 8uT (2 v_max + 2 TV(v) + T gamma_0 |B| v_max) + 8 n u |theta|_max
///           + T v_max (8u + 16 pi f u T) + T gamma_0 |dB| / 2 ]
/// ```
/// With n = 2e4, T = 20 and, measured on these paths, G = 2-5, TV(v) = 18-135 and
/// |theta| up to a few, this is 6e-11 - 3e-10, mostly term 2: a worst case where every
/// rounding has the same sign. Independent roundings add up to ~sqrt(n) times one step's;
/// the measured differences are 2e-15 - 3e-14. The two methods differ by O(h), 3e-4 - 7e-4
/// here, on the same path: about 1e6 tolerances.
///
/// Returns (tol, G, TV(v)).
fn tolerance(n: usize, b: f64, d_b: f64, path: &SdePath) -> (f64, f64, f64) {
    let (gamma_0, f) = (1.0, 0.1);
    let v_max = 0.5 * gamma_0 * (1.0 + b.abs());
    let theta_max = path.theta.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let gamma = |t: f64| gamma_0 * (2.0 * std::f64::consts::PI * f * t).sin();
    let v = |t: f64, x: f64| 0.5 * gamma(t) * (-1.0 + b * (2.0 * x).cos());
    // log G: the max draw-up of the running sum of log|1 + h v'|.
    let (mut run, mut low, mut log_growth, mut tv) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for k in 0..n {
        let (t, x) = (path.t[k], path.theta[k]);
        run += (1.0 - DT * gamma(t) * b * (2.0 * x).sin()).abs().ln();
        low = low.min(run);
        log_growth = log_growth.max(run - low);
        tv += (v(path.t[k + 1], path.theta[k + 1]) - v(t, x)).abs();
    }
    let growth = log_growth.exp();
    let steps = 8.0 * U * T_END * (2.0 * v_max + 2.0 * tv + T_END * gamma_0 * b.abs() * v_max);
    let additions = 8.0 * n as f64 * U * theta_max;
    let transcendental = T_END * v_max * (8.0 * U + 16.0 * std::f64::consts::PI * f * U * T_END);
    let model = T_END * gamma_0 * 0.5 * d_b.abs();
    (
        growth * (steps + additions + transcendental + model),
        growth,
        tv,
    )
}

/// Our EM against diffrax Euler and our Heun against diffrax Heun on the same increments,
/// for rigid KS (eta_in = 1, V* = 0.9 paper fit, B = 1.70) and Jeffery (B = 0.588),
/// gamma_0 = 1, f = 0.1, chi = gamma_0/D = 10 and 100, dt = 1e-3, two periods from
/// theta_0 = 0.3, compared at the 400 stops t = 0.05 j. Tolerance: see [`tolerance`].
/// The methods must also differ from each other by more than 1e3 tolerances, so a swap of
/// the solvers (on either side) fails.
#[test]
fn sde_paths_match_diffrax_on_the_same_increments() {
    let started = Instant::now();
    let n_stops = (T_END / STOP_SPACING).round() as usize;
    let stops: Vec<f64> = (1..=n_stops).map(|j| j as f64 * STOP_SPACING).collect();
    let n = (T_END / DT).round() as usize;
    let mut stream = 0u64;
    for name in ["rigid-f0.1", "jeffery-f0.1"] {
        let (spec, model) = scene(name);
        for chi in [10.0, 100.0] {
            stream += 1;
            let diffusion = 1.0 / chi;
            let problem = AdditiveNoise { model, diffusion };
            let mut rng = StreamRng::new(SEED, stream);
            let dws: Vec<f64> = (0..n).map(|_| rng.normal() * DT.sqrt()).collect();
            let mut ours = Vec::new();
            let mut theirs = Vec::new();
            for method in [SdeMethod::EulerMaruyama, SdeMethod::Heun] {
                let mut out = vec![0.0; stops.len()];
                let mut next = dws.iter();
                let steps = method
                    .integrate_path(&problem, 0.0, THETA_0, &stops, DT, &mut out, |h| {
                        assert!((h - DT).abs() <= 1e-12 * DT, "step {h} is not dt");
                        *next.next().expect("more steps than increments")
                    })
                    .unwrap();
                assert_eq!(steps as usize, n, "{name}: steps");
                let label = format!("{name} chi={chi}");
                let path = solve_sde_path(&spec, &label, method, DT, &dws, 0.0, diffusion).unwrap();
                assert_eq!(path.theta[0], THETA_0);
                assert!(
                    (path.t[n] - T_END).abs() <= 4.0 * U * T_END,
                    "{}",
                    path.t[n]
                );
                ours.push(out);
                theirs.push(path);
            }
            let d_b = model.b - theirs[0].b;
            assert!(
                d_b.abs() <= 1e-13 * model.b.abs(),
                "{name}: B = {} here, {} in Python",
                model.b,
                theirs[0].b
            );
            for (i, method) in ["euler_maruyama/Euler", "heun/Heun"].iter().enumerate() {
                let (tol, growth, tv) = tolerance(n, model.b, d_b, &theirs[i]);
                let diff = max_diff(&ours[i], &stops, &theirs[i]);
                // The swap check: the other method of either side on the same increments.
                let other = 1 - i;
                let swapped = max_diff(&ours[i], &stops, &theirs[other]).min(max_diff(
                    &ours[other],
                    &stops,
                    &theirs[i],
                ));
                eprintln!(
                    "{name} chi={chi} {method}: max|diff| = {diff:.3e}, tol = {tol:.3e} \
                     (G {growth:.2}, TV {tv:.0}), other method {swapped:.3e}, theta(T) = {:.4}, dB = {d_b:.1e}",
                    ours[i][stops.len() - 1]
                );
                assert!(
                    diff <= tol,
                    "{name} chi={chi} {method}: max|ours - diffrax| = {diff:e} > {tol:e}"
                );
                assert!(
                    swapped > 1e3 * tol,
                    "{name} chi={chi} {method}: Euler and Heun differ by only {swapped:e}"
                );
            }
        }
    }
    eprintln!("cross-check took {:.2} s", started.elapsed().as_secs_f64());
}

#[test]
fn a_python_exception_names_script_scene_and_field() {
    let (spec, _) = scene("rigid-f0.1");
    let dws = [0.01, -0.02];
    let err =
        solve_sde_path(&spec, "edited-scene", SdeMethod::Heun, DT, &dws, 0.0, -1.0).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("sde.py")
            && msg.contains("edited-scene")
            && msg.contains("Heun")
            && msg.contains("diffusion"),
        "{msg}"
    );
    let mut deformable = spec.clone();
    deformable.vesicle.shape = vesicle_ks::scene::ShapeKind::Deformable;
    deformable.initial.alpha = Some(0.3);
    let msg = solve_sde_path(
        &deformable,
        "deformable-scene",
        SdeMethod::EulerMaruyama,
        DT,
        &dws,
        0.0,
        0.1,
    )
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("sde.py") && msg.contains("deformable-scene") && msg.contains("vesicle.shape"),
        "{msg}"
    );
}

/// Without the environment the bridge fails before touching Python, naming where it looked
/// and how to make it. Run in a child process, since `VESICLE_VENV` is process-wide and the
/// other tests of this binary need the real environment.
#[test]
fn a_missing_environment_is_a_clear_error() {
    if std::env::var_os("VESICLE_SDE_CHILD").is_some() {
        let (spec, _) = scene("rigid-f0.1");
        let err = solve_sde_path(&spec, "x", SdeMethod::Heun, DT, &[0.0], 0.0, 0.1).unwrap_err();
        assert!(
            matches!(err, ReferenceError::MissingEnvironment { .. }),
            "{err:?}"
        );
        let msg = err.to_string();
        assert!(
            msg.contains("/nonexistent/venv") && msg.contains("setup-python.sh"),
            "{msg}"
        );
        return;
    }
    let out = Command::new(std::env::current_exe().unwrap())
        .args([
            "a_missing_environment_is_a_clear_error",
            "--exact",
            "--nocapture",
        ])
        .env("VESICLE_VENV", "/nonexistent/venv")
        .env("VESICLE_SDE_CHILD", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("1 passed"),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
