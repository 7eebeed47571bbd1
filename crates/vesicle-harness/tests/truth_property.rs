//! Every integrator's true error on random short scenes of every model the truth states (the
//! paper-fit deformable model, rigid KS, Jeffery), the truth computed in the test (issue 28,
//! item 8). Failing seeds are kept in `proptest-regressions/`.
//!
//! Budget of a case (as in `vesicle verify`'s true-error table, `verify::truth`): the method's
//! own budget from its settings (`verify::own_budget`: the accumulated local tolerance of the
//! adaptive methods, twice RK4's Richardson estimate), RK4's round-off `steps eps |y|_max`,
//! and the truth's self-check. The spans are short (0.5 to 3 time units) so that the truth
//! costs about a second per case.

use proptest::prelude::*;
use vesicle_harness::truth::problem_at;
use vesicle_harness::verify::{own_budget, truth::TrueError, verify_methods, Outcome};
use vesicle_ks::scene::{Scene, SceneFile};

/// A short scene: `(eta, mean, amplitude, frequency)` and `(alpha, theta, end)`.
fn scene(
    shape: &str,
    (eta, mean, amp, f): (f64, f64, f64, f64),
    (alpha, theta, end): (f64, f64, f64),
) -> Scene {
    let mut initial = serde_json::json!({ "theta": theta });
    if shape == "deformable" {
        initial["alpha"] = alpha.into();
    }
    let spec: SceneFile = serde_json::from_value(serde_json::json!({
        "vesicle": { "reduced_volume": 0.9, "eta_in": eta, "eta_mb": 0.0, "shape": shape },
        "flow": { "mean": mean, "amplitude": amp, "frequency": f },
        "initial": initial,
        "time": { "end": end, "samples": 5 },
        "integrator": { "method": "rk4", "dt": 0.0005 }
    }))
    .expect("a valid scene file");
    Scene::new(spec).expect("a valid scene")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn every_integrator_is_within_its_budget_against_the_truth(
        shape in prop::sample::select(vec!["deformable", "rigid", "jeffery"]),
        eta in 0.2f64..10.0,
        mean in -2.0f64..2.0,
        amp in 0.0f64..5.0,
        f in 0.01f64..1.0,
        alpha in 0.1f64..0.34,
        theta in -3.0f64..3.0,
        end in 0.5f64..3.0,
    ) {
        let scene = scene(shape, (eta, mean, amp, f), (alpha, theta, end));
        let (problem, _) = problem_at(&scene, "property", scene.times().to_vec()).unwrap();
        let truth = vesicle_truth::reference::truth(&problem).unwrap();
        let file = vesicle_harness::truth::TruthFile::from_truth("property", &problem, truth);
        for method in verify_methods() {
            let traj = match scene.run_with(&method) {
                Ok(t) => t,
                Err(e) => panic!("{}: {e}", method.name()),
            };
            let scale = traj.samples.alpha().iter().chain(traj.samples.theta()).fold(1.0f64, |m, v| m.max(v.abs()));
            let own = own_budget(&scene, &traj, &method, scale).unwrap();
            let graded = TrueError::grade(&file, &traj, &method, own, scale);
            prop_assert_eq!(
                &graded.outcome,
                &Outcome::Pass,
                "{} on {} eta {} mean {} amp {} f {} alpha {} theta {} end {}: {:?}",
                method.name(), shape, eta, mean, amp, f, alpha, theta, end, graded
            );
        }
    }
}
