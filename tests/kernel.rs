//! Kernel checks: RK4 convergence order, zero-shear relaxation, exact landing on the
//! stroboscopic times, and the hard cases of MODEL.md (a clear error or a result within
//! budget, never NaN).

mod common;
use approx::abs_diff_eq;
use common::tt_model;
use vesicle_ks::error::IntegrateError;
use vesicle_ks::integrate::diffsol::{Diffsol, Scheme};
use vesicle_ks::integrate::rk4::Rk4;
use vesicle_ks::integrate::{Explicit, Integrator, Method, Pair};
use vesicle_ks::model::{
    Deformable, DomainViolation, PaperFitV09, ShapeFunctions, ShearProtocol, Viscosities,
};
use vesicle_ks::scene::{output_times, run_model, InitialSpec, Scene, SceneFile};

use vesicle_ks::integrate::convergence_order as slope;

/// RK4 shows order 4 on the deformable TT scene (t in [0, 10]): the error at t = 10 against
/// RK4 at dt = 1e-4 (whose own error is (1e-4/0.0125)^4 ~ 4e-9 times the coarsest one's, far
/// below every measured error) is fitted against dt = 0.1 ... 0.0125. Expected slope 4 ± 0.2.
#[test]
fn rk4_converges_with_order_four() {
    let model = tt_model();
    let y0 = [0.325, 0.0];
    let reference = Rk4::new(1e-4)
        .integrate(&model, 0.0, y0, &[10.0])
        .unwrap()
        .y[0];
    let dts = [0.1, 0.05, 0.025, 0.0125];
    let errs: Vec<f64> = dts
        .iter()
        .map(|&dt| {
            let y = Rk4::new(dt).integrate(&model, 0.0, y0, &[10.0]).unwrap().y[0];
            (y[0] - reference[0]).abs().max((y[1] - reference[1]).abs())
        })
        .collect();
    let p = slope(&dts, &errs);
    assert!(
        abs_diff_eq!(p, 4.0, epsilon = 0.2),
        "fitted order {p} from errors {errs:?}"
    );
}

/// Our DOP853 pair shows order 8 with fixed steps on the same scene (t in [0, 10]). The
/// reference is the same pair with 400 steps: its truncation error is (25/400... 100/400)^8 <
/// 1e-4 of the finest measured error, and its round-off (~400 eps) is ~1e-13 below it.
/// Steps 35 ... 100 (h = 0.29 ... 0.1) are in the asymptotic range (errors 2e-10 ... 5e-14;
/// coarser steps show the pre-asymptotic slope ~9.5). Expected slope 8 ± 0.4. (That the pair
/// converges to the right solution is checked against the golden files by `verify`.)
#[test]
fn dop853_converges_with_order_eight() {
    use vesicle_ks::integrate::dop853::Dop853;
    use vesicle_ks::integrate::explicit::fixed_steps;
    let model = tt_model();
    let y0 = [0.325, 0.0];
    let reference = fixed_steps::<Dop853, 2, _>(&model, 0.0, y0, 10.0, 400).unwrap();
    let steps = [35u32, 50, 70, 100];
    let errs: Vec<f64> = steps
        .iter()
        .map(|&n| {
            let y = fixed_steps::<Dop853, 2, _>(&model, 0.0, y0, 10.0, n).unwrap();
            (y[0] - reference[0]).abs().max((y[1] - reference[1]).abs())
        })
        .collect();
    let dts: Vec<f64> = steps.iter().map(|&n| 10.0 / n as f64).collect();
    let p = slope(&dts, &errs);
    assert!(
        abs_diff_eq!(p, 8.0, epsilon = 0.4),
        "fitted order {p} from errors {errs:?}"
    );
    eprintln!("dop853 fitted order {p:.3}, errors {errs:?}");
}

/// The RK4 grid lands exactly on the requested times and reports 4 RHS evaluations per step.
#[test]
fn rk4_lands_on_stops_and_counts_work() {
    let model = tt_model();
    let sol = Rk4::new(5e-4)
        .integrate(&model, 0.0, [0.325, 0.0], &[0.0, 10.0, 20.0, 20.3])
        .unwrap();
    assert_eq!(sol.t, vec![0.0, 10.0, 20.0, 20.3]);
    assert_eq!(sol.y[0], [0.325, 0.0]);
    assert_eq!(sol.stats.steps, 20000 + 20000 + 600);
    assert_eq!(sol.stats.rhs_evals, 4 * sol.stats.steps);
}

/// With no shear every start relaxes to the rest shape alpha_0 (MODEL.md, sign correction):
/// from below (0.05) and above (0.355, next to the wall). The relaxation rate at alpha_0 is
/// c |S'(alpha_0)| (1 - (alpha_0/alpha_max)^2) ~ 1, so t = 60 leaves < 1e-20 of the offset;
/// the budget 1e-10 is tsit45's error at rtol 1e-12.
#[test]
fn zero_shear_relaxes_to_rest_shape_from_both_sides() {
    let model = Deformable::new(
        PaperFitV09,
        Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        },
        ShearProtocol::steady(0.0),
    );
    let a0 = PaperFitV09.alpha_rest();
    for start in [0.05, 0.2, 0.355] {
        let sol = Diffsol::new(Scheme::Tsit45, 1e-12, 1e-14)
            .integrate(&model, 0.0, [start, 0.3], &[60.0])
            .unwrap();
        let [alpha, theta] = sol.y[0];
        assert!(
            abs_diff_eq!(alpha, a0, epsilon = 1e-10),
            "from {start}: alpha = {alpha}, alpha_0 = {a0}"
        );
        assert_eq!(theta, 0.3, "no shear, no rotation");
    }
}

/// Stroboscopic samples are states at t = n/f exactly, for every integrator.
#[test]
fn strobe_samples_are_exact_period_multiples() {
    let model = tt_model();
    let shear = ShearProtocol::oscillatory(1.0, 0.1);
    let times = output_times(100.0, 7); // not multiples of the period
    for method in methods() {
        let traj = run_model(&model, [0.325, 0.0], &method, &times, &shear).unwrap();
        assert_eq!(
            traj.strobe.n,
            (0..=10).collect::<Vec<u64>>(),
            "{}",
            method.name()
        );
        for (n, t) in traj.strobe.n.iter().zip(traj.strobe.samples.t()) {
            assert_eq!(*t, *n as f64 / 0.1);
        }
    }
}

fn methods() -> Vec<Method> {
    vesicle_ks::integrate::Ladder::VERIFY.methods()
}

/// Hard case: start next to the wall (alpha = 0.35, gamma_0 = 10, f = 0.25). Every integrator
/// stays inside (0, alpha_max) and agrees with RK4 at dt = 1e-4 within its budget: for the
/// adaptive methods at rtol 1e-8 the accumulated local tolerance
/// ([`vesicle_ks::integrate::Stats::accumulated_tolerance`]); for RK4 at dt = 5e-4 its
/// Richardson estimate `|y(dt) - y(dt/2)| 16/15`, times 2 for the pre-asymptotic regime, plus
/// the reference's own error (~ (1e-4/5e-4)^4 = 1/625 of it).
#[test]
fn near_wall_start_stays_in_domain() {
    let model = Deformable::new(
        PaperFitV09,
        Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        },
        ShearProtocol::oscillatory(10.0, 0.25),
    );
    let shear = model.shear;
    let times = output_times(40.0, 401);
    let run = |m: Method| run_model(&model, [0.35, 0.0], &m, &times, &shear).unwrap();
    let reference = run(Method::Rk4(Rk4::new(1e-4)));
    let max_dev = |a: &vesicle_ks::scene::Trajectory, b: &vesicle_ks::scene::Trajectory| {
        a.samples
            .alpha()
            .iter()
            .zip(b.samples.alpha())
            .chain(a.samples.theta().iter().zip(b.samples.theta()))
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    let theta_scale = reference
        .samples
        .theta()
        .iter()
        .fold(1.0f64, |m, t| m.max(t.abs()));
    for method in methods() {
        let traj = run(method);
        assert!(
            traj.samples
                .alpha()
                .iter()
                .all(|&a| a > 0.0 && a < PaperFitV09::ALPHA_MAX),
            "{}",
            method.name()
        );
        let budget = match (method, method.tolerances()) {
            (Method::Rk4(rk), _) => {
                2.0 * 16.0 / 15.0 * max_dev(&traj, &run(Method::Rk4(Rk4::new(rk.dt / 2.0)))) + 1e-12
            }
            (_, Some((rtol, atol))) => traj.stats.accumulated_tolerance(rtol, atol, theta_scale),
            (_, None) => unreachable!("only rk4 is fixed-step"),
        };
        let err = max_dev(&traj, &reference);
        assert!(
            err <= budget,
            "{}: error {err:e} > budget {budget:e}",
            method.name()
        );
    }
}

/// Hard case: a fixed step too coarse for a near-sphere dip (gamma_0 = 10, eta = 6, f = 0.02,
/// theta = 0.425 pi) jumps to alpha <= 0: the run must end with a domain error naming the
/// sphere, not continue with alpha < 0 or NaN.
#[test]
fn coarse_step_through_the_sphere_is_a_domain_error() {
    let model = Deformable::new(
        PaperFitV09,
        Viscosities {
            eta_in: 6.0,
            eta_mb: 0.0,
        },
        ShearProtocol::oscillatory(10.0, 0.02),
    );
    let err = Rk4::new(5e-4)
        .integrate(&model, 0.0, [0.325, 0.425 * std::f64::consts::PI], &[100.0])
        .unwrap_err();
    match err {
        IntegrateError::DomainExit {
            reason: DomainViolation::ThroughSphere,
            t,
            ref state,
        } => {
            assert!(t > 0.0 && t < 100.0 && state[0] > 0.0, "{err}");
            assert!(err.to_string().contains("sphere"), "{err}");
        }
        other => panic!("expected a through-sphere domain error, got {other}"),
    }
    // The converged solution passes close to the sphere but not through it: RK4 at dt = 1e-4
    // and tsit45 at rtol 1e-12 agree at t = 100.
    let fine = Rk4::new(1e-4)
        .integrate(&model, 0.0, [0.325, 0.425 * std::f64::consts::PI], &[100.0])
        .unwrap()
        .y[0];
    let adaptive = Diffsol::new(Scheme::Tsit45, 1e-12, 1e-14)
        .integrate(&model, 0.0, [0.325, 0.425 * std::f64::consts::PI], &[100.0])
        .unwrap()
        .y[0];
    assert!(
        abs_diff_eq!(fine[1], adaptive[1], epsilon = 1e-7),
        "{fine:?} vs {adaptive:?}"
    );
}

/// Tolerances outside their range are a named setting error for every adaptive method (the
/// scene validator is stricter; this guards library callers).
#[test]
fn bad_tolerances_are_named_setting_errors() {
    let model = tt_model();
    for method in methods().into_iter().skip(1) {
        let bad = match method {
            Method::Adaptive(d) => Method::Adaptive(Diffsol { atol: -1.0, ..d }),
            Method::Explicit(e) => Method::Explicit(Explicit { atol: -1.0, ..e }),
            other => panic!("{}: add its tolerance field to this test", other.name()),
        };
        let err = bad
            .integrate(&model, 0.0, [0.325, 0.0], &[1.0])
            .unwrap_err();
        assert!(
            matches!(err, IntegrateError::InvalidSetting { field: "atol", .. }),
            "{}: {err}",
            method.name()
        );
    }
}

/// A step bound that is too small ends the run before it starts (RK4) or when reached
/// (adaptive) with a message naming max_steps: no hang.
#[test]
fn max_steps_bound_is_enforced() {
    let model = tt_model();
    let rk4 = Rk4 {
        dt: 5e-4,
        max_steps: 1000,
    };
    assert!(matches!(
        rk4.integrate(&model, 0.0, [0.325, 0.0], &[100.0]),
        Err(IntegrateError::TooManySteps {
            max_steps: 1000,
            ..
        })
    ));
    let tsit = Diffsol {
        max_steps: 50,
        ..Diffsol::new(Scheme::Tsit45, 1e-10, 1e-12)
    };
    let err = tsit
        .integrate(&model, 0.0, [0.325, 0.0], &[100.0])
        .unwrap_err();
    assert!(err.to_string().contains("max_steps"), "{err}");
}

/// Issue 17's TT row (eta_in = 1, gamma_0 = 1, f = 0.1 from (0.325, 0), DOP853 at rtol 1e-9,
/// atol 1e-11, end 1000, 201 samples): the elementary I-controller still reproduces the
/// issue's measured baseline exactly (3799 steps, 1594 rejected, 64718 RHS evaluations), and
/// the default PI controller rejects under 10 % of its attempts (measured 8.3 %; 4.4 % before
/// issue 14's landing rule, see `controller.rs`, "Stops") and spends fewer RHS evaluations at
/// the same tolerance (measured 0.89x, was 0.85x; 0.68x at equal error, was 0.73x, see
/// `examples/controller_compare.rs`). Counts are deterministic, so the bounds are exact.
#[test]
fn pi_controller_wastes_less_than_the_i_controller() {
    use vesicle_ks::integrate::Controller;
    let model = tt_model();
    let times = output_times(1000.0, 201);
    let shear = ShearProtocol::oscillatory(1.0, 0.1);
    let run = |c| {
        let m = Method::Explicit(Explicit::new(Pair::Dop853, 1e-9, 1e-11).with_controller(c));
        run_model(&model, [0.325, 0.0], &m, &times, &shear)
            .unwrap()
            .stats
    };
    let i = run(Controller::I);
    assert_eq!((i.steps, i.rejected, i.rhs_evals), (3799, 1594, 64718));
    let pi = run(Controller::Pi);
    assert_eq!(Controller::default(), Controller::Pi);
    let rate = pi.rejected as f64 / (pi.steps + pi.rejected) as f64;
    assert!(rate < 0.10, "rejection rate {rate}");
    assert!(pi.rhs_evals < i.rhs_evals, "{pi:?} vs {i:?}");
}

/// A span shorter than the step-underflow threshold (`1e-14 max(1, |t|)`) is one landing step,
/// not an underflow (issue 13: `end = 1e-14` with dop853 failed with "step size underflow ...
/// too stiff or singular"). Over 1e-14 the state moves by |v| 1e-14 < 1e-13, far below the
/// 1e-12 allowed.
#[test]
fn a_tiny_span_is_landed_on_not_an_underflow() {
    let model = tt_model();
    for pair in Pair::ALL {
        let m = Method::Explicit(Explicit::new(pair, 1e-8, 1e-10));
        let sol = m
            .integrate(&model, 0.0, [0.325, 0.0], &[1e-14])
            .unwrap_or_else(|e| panic!("{pair:?}: {e}"));
        assert!((sol.y[0][0] - 0.325).abs() < 1e-12 && sol.y[0][1].abs() < 1e-12);
    }
}

/// A scene in which diffsol's own starting step is `h = 0` (a trial step that leaves the
/// domain gives the domain penalty, whose scaled square overflows at atol 1e-10): V* = 0.99,
/// `alpha_0 = 0.9 alpha_max`, `theta_0 = -2.784`, rtol 1e-14. Before the fix BDF, ESDIRK34 and
/// TR-BDF2 failed with "step size underflow at t = 0 (h = 0)" and Tsit45 ran 2e8 steps at
/// t = 0. Every scheme now runs to the end and agrees with DOP853 at rtol 1e-13. Budget: each
/// run's own accuracy check (the rerun at rtol/10) estimates its error at <= 1.5e-8 rad and
/// 1e-9 in alpha (TR-BDF2, the loosest); 1e-6 leaves 60x for that estimate being low.
#[test]
fn diffsol_starts_where_its_own_starting_step_is_zero() {
    let scene = |method: &str, rtol: f64, atol: f64| {
        let text = format!(
            r#"{{"vesicle": {{"reduced_volume": 0.99, "eta_in": 8.0, "eta_mb": 1.0, "shape": "deformable"}},
                "flow": {{"mean": 0.5, "amplitude": 1.0, "frequency": 0.0}},
                "initial": {{"alpha": 0.10069950633893615, "theta": -2.784}},
                "time": {{"end": 1.0, "samples": 1}},
                "integrator": {{"method": "{method}", "rtol": {rtol:e}, "atol": {atol:e}}}}}"#
        );
        Scene::new(SceneFile::parse(&text, "test").unwrap()).unwrap()
    };
    let reference = scene("dop853", 1e-13, 1e-15).run().unwrap();
    let (alpha, theta) = (reference.samples.alpha()[0], reference.samples.theta()[0]);
    for s in Scheme::ALL {
        let traj = scene(s.name(), 1e-14, 1e-10)
            .run()
            .unwrap_or_else(|e| panic!("{}: {e}", s.name()));
        let (a, th) = (traj.samples.alpha()[0], traj.samples.theta()[0]);
        assert!(
            (a - alpha).abs() < 1e-6 && (th - theta).abs() < 1e-6,
            "{}: ({a}, {th}) against ({alpha}, {theta})",
            s.name()
        );
        assert!(traj.stats.steps < 1000, "{}: {:?}", s.name(), traj.stats);
    }
}

/// A start far out in angle runs as its angle reduced modulo pi (`Scene::run_with`): the CI
/// failure of stop 25, dop853 at rtol 1e-14 from `theta_0 = -1e6`, took 112001 steps (the
/// stage values' rounding, `ulp(1e6) = 1.2e-10`, drove the error estimate) against 123 from
/// the reduced angle. The far run is the reduced run exactly (alpha bit for bit, theta with
/// `k pi` added), alone and in a batch, and its step count is the reduced run's.
#[test]
fn a_far_initial_angle_runs_as_its_reduced_angle() {
    use vesicle_ks::model::trig::{reduce_mod_pi, unreduce_mod_pi};
    let scene = |theta: f64| {
        let text = format!(
            r#"{{"vesicle": {{"reduced_volume": 0.9, "eta_in": 1.0, "shape": "deformable"}},
                "flow": {{"mean": 0.5, "amplitude": 1.0, "frequency": 0.1}},
                "initial": {{"alpha": 0.3204, "theta": {theta:e}}},
                "time": {{"end": 10.0, "samples": 2}},
                "integrator": {{"method": "dop853", "rtol": 1e-14, "atol": 1e-16}}}}"#
        );
        Scene::new(SceneFile::parse(&text, "test").unwrap()).unwrap()
    };
    let (r, k) = reduce_mod_pi(-1e6);
    assert_eq!(k, -318309.0);
    let far = scene(-1e6).run().unwrap();
    let near = scene(r).run().unwrap();
    assert_eq!(far.stats.steps, near.stats.steps);
    assert!(far.stats.steps < 200, "{:?}", far.stats);
    for (f, n) in [
        (&far.samples, &near.samples),
        (&far.strobe.samples, &near.strobe.samples),
    ] {
        assert_eq!(f.alpha(), n.alpha());
        let shifted: Vec<f64> = n.theta().iter().map(|&t| unreduce_mod_pi(t, k)).collect();
        assert_eq!(f.theta(), shifted.as_slice());
    }
    assert_eq!(far.samples.theta()[0], -1e6);
    let starts: Vec<InitialSpec> = [-1e6, r]
        .iter()
        .map(|&theta| InitialSpec {
            alpha: Some(0.3204),
            theta,
        })
        .collect();
    let base = scene(0.0);
    let batch = base.run_batch(base.method(), &starts);
    let batch: Vec<_> = batch.into_iter().map(Result::unwrap).collect();
    assert_eq!(batch[0].samples.theta(), far.samples.theta());
    assert_eq!(batch[1].samples.alpha(), near.samples.alpha());
}
