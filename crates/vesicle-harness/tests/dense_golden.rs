//! Dense output against every committed golden trajectory (the interpolant checked as the
//! harness checks trajectories).

use vesicle_harness::verify::{self, golden};
use vesicle_ks::integrate::{Explicit, Method, Pair};
use vesicle_ks::scene::OutputMode;

/// The dense output at a golden's sample times (`"output": {"mode": "dense"}`, DOP853 at
/// rtol 1e-10, atol 1e-12) agrees with the golden. Budget per scene = the golden's own bound
/// (`agreement.bound`) + the propagated error, bounded by the accumulated local tolerance
/// `steps (rtol |y|_max + atol)` as in `vesicle verify`, + the interpolant's local error: of
/// order 7, O(h^8) on steps that the controller sizes for a local error of one tolerance; on
/// the TT scene it measures up to 7 local tolerances, so 20 local tolerances are allowed. On a
/// hard case a clear integrator error is accepted (as in verify).
#[test]
fn dense_output_matches_every_golden_trajectory() {
    let (rtol, atol) = (1e-10, 1e-12);
    let method = Method::Explicit(Explicit::new(Pair::Dop853, rtol, atol));
    let mut checked = 0;
    for (scene, g, _) in verify::load_all(&golden::default_dir()).unwrap() {
        let scene = scene.with_output(OutputMode::Dense).unwrap();
        let traj = match scene.run_with(&method) {
            Ok(t) => t,
            Err(e) if g.hard_case => {
                eprintln!("{}: clear error {e}", g.name);
                continue;
            }
            Err(e) => panic!("{}: {e}", g.name),
        };
        assert_eq!(traj.samples.t(), g.samples.t(), "{}", g.name);
        let scale = g
            .samples
            .alpha()
            .iter()
            .chain(g.samples.theta())
            .fold(1.0f64, |m, v| m.max(v.abs()));
        let local = rtol * scale + atol;
        let budget =
            g.agreement.bound + traj.stats.accumulated_tolerance(rtol, atol, scale) + 20.0 * local;
        let err = traj
            .samples
            .alpha()
            .iter()
            .zip(g.samples.alpha())
            .chain(traj.samples.theta().iter().zip(g.samples.theta()))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            err <= budget,
            "{}: dense error {err:e} > budget {budget:e}",
            g.name
        );
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} golden scenes checked");
}
