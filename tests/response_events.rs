//! Extrema of a limit cycle located as events on the dense output (`response::measure` with
//! DOP853) against an independent path: the same cycle stepped onto 4000 samples per period by
//! diffsol's TSIT45 (no dense output) and refined by a parabola.

use approx::abs_diff_eq;
use vesicle_ks::analysis::attractors::ConvergenceOptions;
use vesicle_ks::analysis::fold::deformable;
use vesicle_ks::analysis::response::{measure, CycleMeasures, ExtremaBy, MeasureStatus, Window};
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::integrate::diffsol::{Diffsol, Scheme};
use vesicle_ks::integrate::{Explicit, Integrator, Method, Pair};

fn cycle<I: Integrator>(method: &I, spp: usize, window: Window) -> CycleMeasures {
    let model = deformable(1.0, 1.0, 0.1);
    let map = StroboscopicMap::new(&model, method).expect("oscillatory shear");
    measure(
        &map,
        [0.325, 0.0],
        &ConvergenceOptions::default(),
        spp,
        window,
    )
}

/// Budget. Both runs converge the stroboscopic point to `tol = 1e-7` (ConvergenceOptions), so
/// the two cycles differ by up to ~1e-7 in state: the extreme values may differ by that much
/// plus the integrators' errors (rtol 1e-10 / 1e-10 here, negligible), so 5e-7 (5 tol) is
/// allowed on values. An extremum time moves by `dx / |x''|` under a state error `dx` along the
/// cycle's phase, and the parabola's vertex error at `h = 1/4000` of a period is
/// `O(h^2 |x'''/x''|) ~ 1e-7` of a period: 1e-4 of a period covers both with a wide margin on
/// this smooth TT cycle (`|x''| T^2` is of order the amplitude, 1e-2 to 1).
#[test]
fn extremum_events_agree_with_fine_samples() {
    for window in [Window::Full, Window::FirstHalf] {
        let ev = cycle(
            &Method::Explicit(Explicit::new(Pair::Dop853, 1e-10, 1e-12)),
            400,
            window,
        );
        let fine = cycle(
            &Method::Adaptive(Diffsol::new(Scheme::Tsit45, 1e-10, 1e-12)),
            4000,
            window,
        );
        assert_eq!(ev.status, MeasureStatus::Ok);
        assert_eq!(fine.status, MeasureStatus::Ok);
        assert_eq!(ev.extrema_by, Some(ExtremaBy::Events));
        assert_eq!(fine.extrema_by, Some(ExtremaBy::Samples));
        let pairs = [
            ("alpha_max", ev.alpha_max, fine.alpha_max, 5e-7),
            ("alpha_min", ev.alpha_min, fine.alpha_min, 5e-7),
            ("theta_max", ev.theta_max, fine.theta_max, 5e-7),
            ("theta_min", ev.theta_min, fine.theta_min, 5e-7),
            ("t_alpha_max", ev.t_alpha_max, fine.t_alpha_max, 1e-4),
            ("t_alpha_min", ev.t_alpha_min, fine.t_alpha_min, 1e-4),
            ("t_theta_max", ev.t_theta_max, fine.t_theta_max, 1e-4),
            ("t_theta_min", ev.t_theta_min, fine.t_theta_min, 1e-4),
        ];
        for (name, a, b, budget) in pairs {
            assert!(
                abs_diff_eq!(a, b, epsilon = budget),
                "{window:?} {name}: events {a} vs samples {b} (budget {budget:e})"
            );
        }
    }
}

/// On the zero-mean TT cycle alpha peaks twice per period (alpha(t + T/2) = alpha(t)), so the
/// first-half window must find an interior maximum, not an end point: its time lies strictly
/// inside `(0, 1/2)` and the event's value is not below either end point.
#[test]
fn first_half_window_finds_the_interior_maximum() {
    let m = cycle(
        &Method::Explicit(Explicit::new(Pair::Dop853, 1e-10, 1e-12)),
        64,
        Window::FirstHalf,
    );
    assert!(
        m.t_alpha_max > 0.0 && m.t_alpha_max < 0.5,
        "{}",
        m.t_alpha_max
    );
    assert!(
        m.t_alpha_min >= 0.0 && m.t_alpha_min <= 0.5,
        "{}",
        m.t_alpha_min
    );
    assert!(m.alpha_max > m.alpha_min);
}
