//! Dense output and events (issue 17): the interpolant's order, node reproduction, the dense
//! output against every golden trajectory and against exact landing, event times against
//! exact landing (bisection on stop times), events with direction and termination, and
//! errors outside the span (backward included). Each test states its error budget.

mod common;
use approx::{abs_diff_eq, assert_abs_diff_eq};
use common::tt_model;
use vesicle_ks::error::IntegrateError;
use vesicle_ks::integrate::diffsol::{Diffsol, Scheme};
use vesicle_ks::integrate::dop853::Dop853;
use vesicle_ks::integrate::explicit::{Attempt, EmbeddedPair, Stages, MAX_STAGES};
use vesicle_ks::integrate::rk4::Rk4;
use vesicle_ks::integrate::{
    convergence_order, Direction, Event, EventKind, Explicit, Integrator, Method, Pair,
};
use vesicle_ks::model::{Deformable, PaperFitV09, ShearProtocol, VectorField, Viscosities};
use vesicle_ks::scene::OutputMode;

const Y0: [f64; 2] = [0.325, 0.0];

fn dop853(rtol: f64) -> Explicit {
    Explicit::new(Pair::Dop853, rtol, rtol * 1e-2)
}

fn max_dev(a: &[f64; 2], b: &[f64; 2]) -> f64 {
    (a[0] - b[0]).abs().max((a[1] - b[1]).abs())
}

/// DOP853's continuous extension is of order 7: its error inside one step is O(h^8). One step
/// from (0.325, 0.3) at t = 3, h = 0.4, 0.2, 0.1, error at s = 0.1 ... 0.9 against DOP853 at
/// rtol 1e-14 (its own error ~1e-15, below the smallest measured error 6e-13). Expected
/// slope 8; the pre-asymptotic range of h lowers it (7.6 measured), so the budget is 8 ± 0.8.
#[test]
fn dop853_interpolant_has_local_order_eight() {
    let model = tt_model();
    let (t0, y0) = (3.0, [0.325, 0.3]);
    let hs = [0.4, 0.2, 0.1];
    let errs: Vec<f64> = hs
        .iter()
        .map(|&h| {
            let mut k: Stages<2> = [[0.0; 2]; MAX_STAGES];
            let f0 = model.rhs(t0, &y0);
            let Attempt::Done { y, f, .. } =
                Dop853::attempt(&model, t0, &y0, &f0, h, 1.0, 1.0, &mut k)
            else {
                panic!("step left the domain")
            };
            let seg = Dop853::dense(&model, t0, h, &y0, &y, &f, &mut k).unwrap();
            [0.1, 0.3, 0.5, 0.7, 0.9]
                .iter()
                .map(|s| {
                    let t = t0 + s * h;
                    let r = dop853(1e-14).integrate(&model, t0, y0, &[t]).unwrap().y[0];
                    max_dev(&seg.eval(t), &r)
                })
                .fold(0.0, f64::max)
        })
        .collect();
    let p = convergence_order(&hs, &errs);
    assert!(
        abs_diff_eq!(p, 8.0, epsilon = 0.8),
        "fitted order {p} from {errs:?}"
    );
}

/// At every step node the dense solution returns the stepped state bit for bit (the segment
/// that starts there evaluates to its first row at s = 0), and the stop states equal those of
/// `integrate` on the same stops bit for bit (same loop, same controller). Budget: 0.
#[test]
fn dense_solution_equals_stepped_solution_at_nodes() {
    let model = tt_model();
    let stops: Vec<f64> = (1..=20).map(|i| 5.0 * i as f64).collect();
    for method in [Method::Explicit(dop853(1e-9)), Method::Rk4(Rk4::new(1e-2))] {
        let dense = method
            .integrate_dense(&model, 0.0, Y0, &stops, &[])
            .unwrap();
        let stepped = method.integrate(&model, 0.0, Y0, &stops).unwrap();
        assert_eq!(dense.stop_y, stepped.y, "{}", method.name());
        assert_eq!(dense.stats.steps, stepped.stats.steps);
        for (t, y) in dense.nodes() {
            assert_eq!(dense.eval(t).unwrap(), y, "{} node t = {t}", method.name());
        }
        for (t, y) in stops.iter().zip(&dense.stop_y) {
            assert_eq!(dense.eval(*t).unwrap(), *y);
        }
    }
}

/// RK4's dense output (cubic Hermite) on the paper's grid: with `dt` dividing both the sample
/// spacing and the period, the dense grid between stroboscopic stops is the exact-landing grid,
/// so every sample is a node and dense = exact to round-off. Budget 1e-13 (a few ulps of the
/// node value through the s = 0 evaluation, which is exact: 0 would also do).
#[test]
fn rk4_dense_equals_exact_landing_on_the_paper_grid() {
    let model = tt_model();
    let times = vesicle_ks::scene::output_times(20.0, 41);
    let shear = ShearProtocol::oscillatory(1.0, 0.1);
    let m = Method::Rk4(Rk4::new(5e-4));
    let exact = vesicle_ks::scene::run_model(&model, Y0, &m, &times, &shear).unwrap();
    let dense =
        vesicle_ks::scene::run_model_dense(&model, Y0, &m, &times, &shear, OutputMode::Dense, &[])
            .unwrap();
    for k in 0..times.len() {
        assert_abs_diff_eq!(
            exact.samples.alpha()[k],
            dense.samples.alpha()[k],
            epsilon = 1e-13
        );
        assert_abs_diff_eq!(
            exact.samples.theta()[k],
            dense.samples.theta()[k],
            epsilon = 1e-13
        );
    }
    assert_eq!(exact.strobe.samples.alpha(), dense.strobe.samples.alpha());
}

/// With dense output the number of samples costs no steps: 201 and 200001 samples over
/// t in [0, 1000] take the same steps and RHS evaluations (exactly: the stops are the
/// stroboscopic times and the end in both runs).
#[test]
fn dense_samples_cost_no_steps() {
    let model = tt_model();
    let shear = ShearProtocol::oscillatory(1.0, 0.1);
    let m = Method::Explicit(dop853(1e-9));
    let run = |samples| {
        vesicle_ks::scene::run_model_dense(
            &model,
            Y0,
            &m,
            &vesicle_ks::scene::output_times(1000.0, samples),
            &shear,
            OutputMode::Dense,
            &[],
        )
        .unwrap()
    };
    let (few, many) = (run(201), run(200_001));
    assert_eq!(few.stats.steps, many.stats.steps);
    assert_eq!(few.stats.rhs_evals, many.stats.rhs_evals);
    assert_eq!(many.samples.t().len(), 200_001);
    assert_eq!(few.strobe.samples.alpha(), many.strobe.samples.alpha());
}

/// Exact landing's answer to "when is d alpha/dt = 0": bisection on the stop time, each trial
/// an exact-landing run of DOP853 at rtol 1e-12 followed by one RHS evaluation at the landed
/// state, 60 halvings of the bracket.
fn bisect_extremum(model: &Deformable<PaperFitV09>, mut a: f64, mut b: f64) -> f64 {
    let m = dop853(1e-12);
    let g = |t: f64| {
        let y = m.integrate(model, 0.0, Y0, &[t]).unwrap().y[0];
        model.rhs(t, &y)[0]
    };
    let ga = g(a);
    assert!(ga * g(b) < 0.0, "no bracket");
    for _ in 0..60 {
        let c = 0.5 * (a + b);
        if (g(c) < 0.0) == (ga < 0.0) {
            a = c;
        } else {
            b = c;
        }
    }
    0.5 * (a + b)
}

/// Event times located on the dense output agree with the times found by exact landing. The
/// first three alpha extrema of the TT scene at rtol 1e-10: the event's state is off by at
/// most the dense error `e` (accumulated tolerance, as above, ~1e-9 here), so
/// `g = d alpha/dt` is off by `|dv/dy| e` and the time by `|dv/dy| e / |dg/dt|`; with
/// `|dv/dy| <= 5` on this scene and `|dg/dt|` measured at the event, the budget is 10x that
/// (plus the bisection reference's own error, of the same form at rtol 1e-12, inside it).
#[test]
fn event_times_agree_with_exact_landing() {
    let model = tt_model();
    let rtol = 1e-10;
    let m = dop853(rtol);
    let sol = m
        .integrate_dense(
            &model,
            0.0,
            Y0,
            &[40.0],
            &[Event::new(EventKind::AlphaExtremum)],
        )
        .unwrap();
    assert!(sol.events.len() >= 3, "{:?}", sol.events);
    let e = sol.stats.accumulated_tolerance(rtol, rtol * 1e-2, 1.0);
    for ev in sol.events.iter().take(3) {
        let dt = 1e-4;
        let g = |t: f64| model.rhs(t, &sol.eval(t).unwrap())[0];
        let slope = ((g(ev.t + dt) - g(ev.t - dt)) / (2.0 * dt)).abs();
        let budget = 10.0 * 5.0 * e / slope;
        let reference = bisect_extremum(&model, (ev.t - 0.05).max(1e-3), ev.t + 0.05);
        assert!(
            abs_diff_eq!(ev.t, reference, epsilon = budget),
            "event at {} vs exact landing {reference}: {:e} > {budget:e}",
            ev.t,
            (ev.t - reference).abs()
        );
    }
}

/// Direction filters: the rising and falling alpha extrema (minima and maxima) partition the
/// extrema of either direction, alternate, and each sits where d alpha/dt = 0 (budget: the
/// Illinois iteration stops at a 4-ulp time bracket, so |g| <= |dg/dt| 4 eps t + round-off of
/// the RHS, 1e-12). Theta crossings of theta(55) (mod pi) are located on that level to 1e-12
/// (the level is evaluated on the interpolant itself) and alternate in direction.
#[test]
fn events_respect_direction() {
    let model = tt_model();
    let m = dop853(1e-10);
    let run = |kind, direction| {
        m.integrate_dense(
            &model,
            0.0,
            Y0,
            &[100.0],
            &[Event::new(kind).direction(direction)],
        )
        .unwrap()
        .events
    };
    let either = run(EventKind::AlphaExtremum, Direction::Either);
    let minima = run(EventKind::AlphaExtremum, Direction::Rising);
    let maxima = run(EventKind::AlphaExtremum, Direction::Falling);
    assert!(either.len() >= 10);
    assert_eq!(either.len(), minima.len() + maxima.len());
    for w in either.windows(2) {
        assert_ne!(w[0].direction, w[1].direction, "extrema alternate");
    }
    for ev in &either {
        assert!(model.rhs(ev.t, &ev.y)[0].abs() <= 1e-12, "{ev:?}");
    }
    for ev in &maxima {
        assert_eq!(ev.direction, Direction::Falling);
        assert!(minima.iter().all(|mn| (mn.t - ev.t).abs() > 1e-3));
    }
    // An angle the oscillating theta passes through: its value at t = 55.
    let angle = m
        .integrate_dense(&model, 0.0, Y0, &[55.0], &[])
        .unwrap()
        .eval(55.0)
        .unwrap()[1];
    let crossings = run(EventKind::ThetaCrossing { angle }, Direction::Either);
    assert!(crossings.len() >= 2, "{crossings:?}");
    for w in crossings.windows(2) {
        assert_ne!(w[0].direction, w[1].direction);
    }
    for ev in &crossings {
        let off = (ev.y[1] - angle) / std::f64::consts::PI;
        assert!(
            (off - off.round()).abs() * std::f64::consts::PI <= 1e-12,
            "{ev:?}"
        );
    }
}

/// A terminal event ends the run at its first occurrence: the span ends there, the state
/// there is on the level (alpha = 0.33, budget 1e-12 as above), later stops are not reached,
/// evaluation beyond the event errors, and no event after it is recorded.
#[test]
fn terminal_event_ends_the_run() {
    let model = tt_model();
    let stops = [10.0, 20.0, 30.0, 40.0];
    let ev = Event::new(EventKind::AlphaLevel { level: 0.33 })
        .direction(Direction::Rising)
        .terminal();
    let sol = dop853(1e-10)
        .integrate_dense(
            &model,
            0.0,
            Y0,
            &stops,
            &[ev, Event::new(EventKind::AlphaExtremum)],
        )
        .unwrap();
    assert_eq!(sol.terminated_by, Some(0));
    let (_, t_end) = sol.span();
    let last = sol.events.last().unwrap();
    assert_eq!((last.event, last.t), (0, t_end));
    assert_abs_diff_eq!(last.y[0], 0.33, epsilon = 1e-12);
    assert!(sol.events.iter().all(|e| e.t <= t_end));
    assert!(t_end < 40.0);
    assert_eq!(
        sol.stop_t.len(),
        stops.iter().filter(|&&s| s <= t_end).count()
    );
    assert_eq!(sol.eval(t_end).unwrap(), last.y);
    assert!(matches!(
        sol.eval(t_end + 1e-9),
        Err(IntegrateError::OutsideSpan { .. })
    ));
}

/// Dense output never extrapolates: a time before t0 (backward), after the end, or NaN is an
/// `OutsideSpan` error (no panic), on both interpolants; unsorted evaluation lists work; a
/// method without dense output says so with a setting error; an event on alpha with a model
/// that has none is a setting error.
#[test]
fn evaluation_outside_the_span_is_an_error() {
    let model = tt_model();
    for method in [Method::Explicit(dop853(1e-9)), Method::Rk4(Rk4::new(1e-2))] {
        let sol = method
            .integrate_dense(&model, 2.0, Y0, &[5.0], &[])
            .unwrap();
        assert_eq!(sol.span(), (2.0, 5.0));
        for t in [1.999, -1.0, 5.0 + 1e-12, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(sol.eval(t), Err(IntegrateError::OutsideSpan { .. })),
                "{} at {t}",
                method.name()
            );
        }
        assert!(sol.eval_many(&[3.0, 1.0]).is_err());
        let ys = sol.eval_many(&[4.0, 2.5, 5.0, 2.0]).unwrap();
        assert_eq!(ys[1], sol.eval(2.5).unwrap());
        assert_eq!(ys[3], Y0);
    }
    let bdf = Method::Adaptive(Diffsol::new(Scheme::Bdf, 1e-8, 1e-10));
    assert!(matches!(
        bdf.integrate_dense(&model, 0.0, Y0, &[1.0], &[]),
        Err(IntegrateError::InvalidSetting { .. })
    ));
    let rigid = vesicle_ks::model::FixedShape::rigid(
        &PaperFitV09,
        Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        },
        ShearProtocol::oscillatory(1.0, 0.1),
    );
    assert!(matches!(
        dop853(1e-9).integrate_dense(
            &rigid,
            0.0,
            [0.0],
            &[1.0],
            &[Event::new(EventKind::AlphaExtremum)]
        ),
        Err(IntegrateError::InvalidSetting { .. })
    ));
}
