//! Analyses on cases with known answers, and the paper's Sec. IV numbers as checks.

use approx::{abs_diff_eq, assert_abs_diff_eq};
use std::f64::consts::PI;
use vesicle_ks::analysis::attractors::*;
use vesicle_ks::analysis::bifurcation::*;
use vesicle_ks::analysis::continuation::*;
use vesicle_ks::analysis::fixed_points::*;
use vesicle_ks::analysis::fold::*;
use vesicle_ks::analysis::mean_shear::rotation_number;
use vesicle_ks::analysis::strobe::*;
use vesicle_ks::analysis::{default_method, steady};
use vesicle_ks::integrate::rk4::Rk4;
use vesicle_ks::integrate::Method;
use vesicle_ks::model::*;

fn table(g0: f64, eta: f64, f: f64, n: usize) -> AttractorTable {
    let model = deformable(eta, g0, f);
    let method = default_method();
    let map = StroboscopicMap::new(&model, &method).expect("oscillatory shear");
    let init: Vec<(f64, [f64; 2])> = initial_angles(n)
        .into_iter()
        .map(|x| (x, [0.325, x * PI]))
        .collect();
    find_attractors(
        &map,
        &model.shear,
        &init,
        &AttractorOptions::default(),
        &|| {},
    )
}

/// Rounds for snapshots: 4 decimals are far above the convergence tolerance (1e-7) and the
/// integrator error, so the snapshot only changes when the physics changes.
fn rounded(t: &AttractorTable) -> serde_json::Value {
    let r = |x: f64| (x * 1e4).round() / 1e4;
    serde_json::json!({
        "attractors": t.attractors.iter().map(|a| serde_json::json!({
            "theta_over_pi": r(a.theta_over_pi), "alpha": r(a.alpha), "period": a.period,
            "winding": a.winding, "class": a.class, "basin_fraction": a.basin_fraction,
        })).collect::<Vec<_>>(),
        "unconverged": t.unconverged, "neutral": t.neutral, "failed": t.failed,
    })
}

/// `find_attractors_each` gives, for every start, the table of `find_attractors` on that start
/// alone, to the bit (serialised JSON equal): starts in both basins of the two attractors at
/// (1, 1, f = 0.25), more than a lane group (so the lane kernel runs), and rk4 (one by one).
#[test]
fn find_attractors_each_is_each_start_alone() {
    let model = deformable(1.0, 1.0, 0.25);
    let init: Vec<(f64, [f64; 2])> = initial_angles(11)
        .into_iter()
        .map(|x| (x, [0.325, x * PI]))
        .collect();
    let mut opts = AttractorOptions::default();
    opts.convergence.max_periods = 400;
    for method in [default_method(), Method::Rk4(Rk4::new(2e-3))] {
        let map = StroboscopicMap::new(&model, &method).expect("oscillatory shear");
        let each = find_attractors_each(&map, &model.shear, &init, &opts, &|| {});
        assert_eq!(each.len(), init.len());
        let mut classes = Vec::new();
        for (start, table) in init.iter().zip(&each) {
            let alone = find_attractors(
                &map,
                &model.shear,
                std::slice::from_ref(start),
                &opts,
                &|| {},
            );
            assert_eq!(
                serde_json::to_string(table).unwrap(),
                serde_json::to_string(&alone).unwrap()
            );
            classes.extend(table.attractors.iter().map(|a| a.class));
        }
        assert!(classes.contains(&CycleClass::TtBased));
        assert!(classes.contains(&CycleClass::AroundMinusHalfPi));
    }
}

#[test]
fn tt_scene_high_frequency_has_two_attractors() {
    let t = table(1.0, 1.0, 0.25, 32);
    insta::assert_json_snapshot!("attractors_g1_eta1_f0.25", rounded(&t));
    let classes: Vec<CycleClass> = t.attractors.iter().map(|a| a.class).collect();
    assert_eq!(classes.len(), 2);
    assert!(
        classes.contains(&CycleClass::TtBased) && classes.contains(&CycleClass::AroundMinusHalfPi)
    );
    let sum: f64 = t.attractors.iter().map(|a| a.basin_fraction).sum();
    assert_abs_diff_eq!(sum, 1.0, epsilon = 1e-12);
}

#[test]
fn tt_scene_low_frequency_has_one_attractor() {
    let t = table(1.0, 1.0, 0.05, 16);
    insta::assert_json_snapshot!("attractors_g1_eta1_f0.05", rounded(&t));
    assert_eq!(t.attractors.len(), 1);
    assert_eq!(t.attractors[0].class, CycleClass::TtBased);
    // Low frequency: theta swings between -theta_0 and +theta_0 (Sec. IV); at f = 0.05 the
    // vesicle almost relaxes, so the swing is close to theta_0/pi = 0.150 (within 5 %).
    let hi = t.attractors[0].theta_over_pi_range[1];
    assert!(
        abs_diff_eq!(hi, 0.150, epsilon = 0.0075),
        "theta max/pi = {hi}"
    );
}

/// The fixed-shape model with zero mean shear is time reversible: the period map is the
/// identity, so no initial condition is attracted (Sec. VII: "no attractor").
#[test]
fn rigid_model_with_zero_mean_has_no_attractor() {
    let model = FixedShape::rigid(
        &PaperFitV09,
        Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        },
        ShearProtocol::oscillatory(1.0, 0.1),
    );
    let method = default_method();
    let map = StroboscopicMap::new(&model, &method).expect("oscillatory shear");
    let init: Vec<(f64, [f64; 1])> = initial_angles(12)
        .into_iter()
        .map(|x| (x, [x * PI]))
        .collect();
    let t = find_attractors(
        &map,
        &model.shear,
        &init,
        &AttractorOptions::default(),
        &|| {},
    );
    assert!(t.attractors.is_empty(), "{:?}", t.attractors);
    assert_eq!(t.neutral + t.unconverged, 12);
}

/// Steady tumbling of a fixed shape: theta falls by pi in `T = 2 pi / (gamma sqrt(1 - B^2))`
/// (from `int_0^pi d theta / (1 - B cos 2 theta) = pi / sqrt(1 - B^2)`; the issue's
/// `pi / (gamma sqrt(1 - B^2))` is half of it). Integrated to rtol 1e-12: error ~1e-10.
#[test]
fn rigid_tumbling_period_is_exact() {
    let (b, gamma) = (0.59, 2.0);
    let model = FixedShape::with_b(b, ShearProtocol::steady(gamma));
    let period = 2.0 * PI / (gamma * (1.0 - b * b).sqrt());
    let method = Method::Adaptive(vesicle_ks::integrate::diffsol::Diffsol::new(
        vesicle_ks::integrate::diffsol::Scheme::Tsit45,
        1e-12,
        1e-14,
    ));
    let y = method.integrate(&model, 0.0, [0.0], &[period]).unwrap().y[0][0];
    assert!(abs_diff_eq!(y, -PI, epsilon = 1e-8), "theta(T) = {y}");
}

/// Rigid model with mean shear: theta depends on time only through the strain
/// `int gamma dt`, which grows by `gamma_m / f` per period, so the rotation number is
/// `-gamma_m sqrt(1 - B^2) / (2 pi f)` exactly; a run of M periods is within 1/M of it.
#[test]
fn rigid_rotation_number_is_exact() {
    let (b, gm, f) = (0.59, 1.0, 0.1);
    let model = FixedShape::with_b(
        b,
        ShearProtocol {
            mean: gm,
            amplitude: 0.7,
            frequency: f,
        },
    );
    let method = default_method();
    let map = StroboscopicMap::new(&model, &method).expect("oscillatory shear");
    let m = 400;
    let rho = rotation_number(&map, [0.1], 10, m).unwrap();
    let exact = -gm * (1.0 - b * b).sqrt() / (2.0 * PI * f);
    assert!(
        abs_diff_eq!(rho, exact, epsilon = 1.0 / m as f64),
        "rho = {rho}, exact {exact}"
    );
}

/// Fig. 5a: at (gamma_0, eta) = (1, 1), f = 0.25, two nodes and two saddles; the paper
/// prints the saddles at theta/pi = -0.18 and 0.38 (two digits: we allow 0.005). The search
/// of the half map Q also finds a third, strongly repelling symmetric saddle off the slow
/// curve of Fig. 5a (|lambda| = 19.7, alpha = 0.240, theta/pi = -0.187), which the paper
/// does not draw: the Fig. 5a saddles are the ones with |lambda| < 10.
#[test]
fn strobe_fixed_points_match_fig5a_and_attractors() {
    let model = deformable(1.0, 1.0, 0.25);
    let method = default_method();
    let map = StroboscopicMap::new(&model, &method).expect("oscillatory shear");
    let fps = find_fixed_points(&map, 0.325, alpha_bounds(), &SearchOptions::default());
    let saddles: Vec<f64> = fps
        .iter()
        .filter(|p| !p.stable && p.moduli()[0] < 10.0)
        .map(|p| p.theta_over_pi)
        .collect();
    let repellers: Vec<&FixedPoint> = fps.iter().filter(|p| p.moduli()[0] >= 10.0).collect();
    assert_eq!(repellers.len(), 1, "{fps:?}");
    assert_eq!(repellers[0].found_as, MapKind::SymmetricHalf);
    let nodes: Vec<&FixedPoint> = fps.iter().filter(|p| p.stable).collect();
    assert_eq!(saddles.len(), 2, "{fps:?}");
    assert_eq!(nodes.len(), 2);
    assert!(
        (saddles[0] + 0.18).abs() < 0.005 && (saddles[1] - 0.38).abs() < 0.005,
        "{saddles:?}"
    );
    // The nodes are the attractors found by iteration (to the convergence tolerance 1e-7
    // plus Newton's 1e-9 / (1 - lambda)).
    let t = table(1.0, 1.0, 0.25, 16);
    for a in &t.attractors {
        assert!(nodes
            .iter()
            .any(|n| (n.theta_over_pi - a.theta_over_pi).abs() < 1e-6
                && (n.alpha - a.alpha).abs() < 1e-6));
    }
}

/// The fold of the second cycle at (gamma_0, eta) = (1, 1): the first destabilising event
/// is a fold (Q multiplier +1), located to 1e-7 in ln f; the cycle exists 2 % above it and
/// not 2 % below (far outside the precision), and the paper's f = 0.11 (two digits).
#[test]
fn fold_of_second_cycle() {
    let method = default_method();
    let s = second_cycle_bifurcation(1.0, 1.0, &method, 1e-3, &cycle_options());
    let Some(Event::Bifurcation(b)) = &s.first else {
        panic!("{:?}", s.first)
    };
    assert_eq!(b.kind, BifurcationKind::Fold);
    let fc = b.parameter;
    assert!(b.precision < 1e-6, "{b:?}");
    assert!(abs_diff_eq!(b.spectrum[0].0, 1.0, epsilon = 1e-6), "{b:?}");
    assert!(abs_diff_eq!(fc, 0.11, epsilon = 0.005), "f_c = {fc}");
    assert!(second_cycle_node(1.0, 1.0, fc * 1.02, &method).is_some());
    assert!(second_cycle_node(1.0, 1.0, fc * 0.98, &method).is_none());
}

/// The analyses' DOP853 (rtol 1e-10) against the paper's RK4 at dt = 5e-4 on 10 periods at
/// f = 0.1: RK4's global error is ~ C dt^4 and DOP853's ~ rtol * steps; both below 1e-8.
#[test]
fn default_method_agrees_with_paper_rk4() {
    let model = deformable(1.0, 1.0, 0.1);
    let fast = default_method();
    let rk4 = Method::Rk4(Rk4::new(5e-4));
    let a = StroboscopicMap::new(&model, &fast)
        .expect("oscillatory shear")
        .iterate([0.325, -0.3], 10)
        .unwrap();
    let b = StroboscopicMap::new(&model, &rk4)
        .expect("oscillatory shear")
        .iterate([0.325, -0.3], 10)
        .unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert!(state_distance(x, y, 1) < 1e-8, "{x:?} vs {y:?}");
    }
}

/// MODEL.md's "through a sphere" start: recorded as a failed initial condition, never a
/// panic or an abort of the sweep.
#[test]
fn through_sphere_start_is_a_status() {
    let model = deformable(6.0, 10.0, 0.02);
    let method = Method::Rk4(Rk4::new(5e-4));
    let map = StroboscopicMap::new(&model, &method).expect("oscillatory shear");
    let init = vec![(0.425, [0.325, 0.425 * PI]), (0.0, [0.325, 0.0])];
    let mut opts = AttractorOptions::default();
    opts.convergence.max_periods = 50;
    let t = find_attractors(&map, &model.shear, &init, &opts, &|| {});
    assert_eq!(t.initial_conditions, 2);
    let failed: usize = t.failed.iter().map(|f| f.1).sum();
    assert!(failed >= 1, "{t:?}");
    assert!(
        t.failed.iter().any(|(r, _)| r == "through-sphere"),
        "{:?}",
        t.failed
    );
}

/// Low shear: the TT-TB transition is at B(alpha_0) = 1, eta_c = 5.27 (MODEL.md). At
/// gamma = 0.05 the sheared shape differs from alpha_0 by O(gamma) and shifts eta_c by
/// a comparable relative amount; we allow 2 %.
#[test]
fn steady_boundaries_low_shear_limit() {
    let b = steady::boundaries(&PaperFitV09, 0.05, 1e-3).unwrap();
    assert!(abs_diff_eq!(b.eta_tt_end, 5.27, epsilon = 0.1), "{b:?}");
    assert!(b.eta_tb_start >= b.eta_tt_end - 2e-3);
}

/// The locking window rho = -1 of Sec. VI (eta = 8, gamma_m = 10, gamma_0 = 5) located by
/// `locking_window` (Newton on the period map, folds by continuation) is checked against the
/// independent rotation number of long runs (M = 2000 periods after 1500). Inside, 5% of the
/// width from each edge, the state locks: the only error is the residual approach to the
/// cycle, delta/(pi M) with delta < 0.1 rad after the transient, so |rho + 1| < 1e-4.
/// Outside, 20% of the width beyond each edge, theta slips: near a saddle-node the slip rate
/// grows like sqrt(distance), measured ~6e-3 there (a sweep of rho, examples/rotation_sweep),
/// and a run of M periods resolves rho to 1/M = 5e-4, so |rho + 1| > 1.5e-3. The folds are
/// bracketed to 1e-6 in f, far inside both margins (width ~ 1e-2 in f).
#[test]
fn locking_window_edges_bound_the_locked_plateau() {
    use vesicle_ks::analysis::mean_shear::locking_window;
    let fam = |f: f64| {
        Deformable::new(
            PaperFitV09,
            Viscosities {
                eta_in: 8.0,
                eta_mb: 0.0,
            },
            ShearProtocol {
                mean: 10.0,
                amplitude: 5.0,
                frequency: f,
            },
        )
    };
    let method = default_method();
    let bounds = (0.05, alpha_bounds().1);
    let w = locking_window(&fam, &method, 0.766, [0.3, 0.0], (-1, 1), 600, bounds, 1e-6).unwrap();
    let (lo, hi) = (w.low.frequency.unwrap(), w.high.frequency.unwrap());
    assert!(lo < 0.766 && 0.766 < hi, "{lo} {hi}");
    assert!(
        w.multipliers.iter().all(|m| *m < 1.0),
        "{:?}",
        w.multipliers
    );
    let rho = |f: f64| {
        let m = fam(f);
        let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
        rotation_number(&map, [0.3, 0.0], 1500, 2000).unwrap()
    };
    let width = hi - lo;
    for f in [lo + 0.05 * width, hi - 0.05 * width] {
        let r = rho(f);
        assert!(
            abs_diff_eq!(r, -1.0, epsilon = 1e-4),
            "inside at f = {f}: rho = {r}"
        );
    }
    for f in [lo - 0.2 * width, hi + 0.2 * width] {
        let r = rho(f);
        assert!((r + 1.0).abs() > 1.5e-3, "outside at f = {f}: rho = {r}");
    }
}

/// The false fold of the old continuation: at (gamma_0, eta) = (0.1, 1) the second cycle
/// (symmetric: a fixed point of Q) is destabilised by a Q multiplier through -1, a
/// symmetry-breaking pitchfork of P, near f = 0.016 (attractor counting: two attractors at
/// f = 0.017, one at 0.0158), not by a fold at f = 0.004. The multiplier at the located point
/// is -1 to 1e-6 (the secant stops at an arclength bracket of 1e-7, where the test function
/// 1 + tr + det is below 1e-6).
#[test]
fn second_cycle_at_low_amplitude_ends_in_a_pitchfork() {
    let method = default_method();
    let s = second_cycle_bifurcation(1.0, 0.1, &method, 1e-3, &cycle_options());
    assert_eq!(s.branch.as_ref().unwrap().map, MapKind::SymmetricHalf);
    let Some(Event::Bifurcation(b)) = &s.first else {
        panic!("{:?}", s.first)
    };
    assert_eq!(b.kind, BifurcationKind::SymmetryBreakingPitchfork);
    assert!(abs_diff_eq!(b.spectrum[0].0, -1.0, epsilon = 1e-6), "{b:?}");
    assert!(b.parameter > 0.0158 && b.parameter < 0.017, "{b:?}");
}

/// Ground truth by counting (issue 12, part 4): at the first destabilising event the
/// continuation reports for the second cycle, attractors are counted with many starts (60
/// angles x 2 shapes, as the independent check: 120 starts) 6 % above and 6 % below it. Both events here take the stable node
/// away (a fold: it meets a saddle; a symmetry-breaking pitchfork with `stable_after =
/// false`: two asymmetric saddles meet it), so the count must drop by exactly one and the
/// attractor lost is the cycle around -pi/2; no new attractor may appear (which a
/// supercritical pitchfork would give). 6 % is far outside the location precision (1e-7) and
/// close enough that no other event of the continued branch lies between (the next ones are
/// more than 10 % away). The reverse check is the same pair: counting (issue 12) found the change
/// between f = 0.017 and 0.0158 at (0.1, 1), and the continuation reports its event there.
#[test]
fn attractor_count_changes_as_the_event_type_predicts() {
    let method = default_method();
    for (g0, eta, kind) in [
        (1.0, 1.0, BifurcationKind::Fold),
        (0.1, 1.0, BifurcationKind::SymmetryBreakingPitchfork),
    ] {
        let s = second_cycle_bifurcation(eta, g0, &method, 1e-3, &cycle_options());
        let Some(Event::Bifurcation(b)) = &s.first else {
            panic!("{:?}", s.first)
        };
        assert_eq!(b.kind, kind);
        assert!(b.stable_before && !b.stable_after);
        let count = |f: f64| {
            let model = deformable(eta, g0, f);
            let map = StroboscopicMap::new(&model, &method).expect("oscillatory shear");
            let init: Vec<(f64, [f64; 2])> = initial_angles(60)
                .into_iter()
                .flat_map(|x| [(x, [0.325, x * PI]), (x, [0.3, x * PI])])
                .collect();
            let mut opts = AttractorOptions::default();
            opts.convergence.max_periods = 1500;
            let t = find_attractors(&map, &model.shear, &init, &opts, &|| {});
            t.attractors.iter().map(|a| a.class).collect::<Vec<_>>()
        };
        let above = count(1.06 * b.parameter);
        let below = count(0.94 * b.parameter);
        assert_eq!(
            above.len(),
            below.len() + 1,
            "{g0} {eta}: {above:?} -> {below:?}"
        );
        assert!(above.contains(&CycleClass::AroundMinusHalfPi), "{above:?}");
        assert!(!below.contains(&CycleClass::AroundMinusHalfPi), "{below:?}");
    }
}

/// Issue 12: the repelling symmetric saddle at (gamma_0, eta, f) = (0.1, 1, 0.005), |lambda|
/// about 4, is found (as a fixed point of the half map Q, whose multiplier is then about
/// -2, |mu|^2 = |lambda|), and its P multiplier is the square of its Q multiplier (to 1e-6:
/// both from one variational integration; the product rounds at 1e-15).
#[test]
fn fixed_point_search_finds_repelling_symmetric_saddles() {
    let method = default_method();
    let model = deformable(1.0, 0.1, 0.005);
    let map = StroboscopicMap::new(&model, &method).expect("oscillatory shear");
    let fps = find_fixed_points(&map, 0.325, alpha_bounds(), &SearchOptions::default());
    let strong: Vec<&FixedPoint> = fps.iter().filter(|p| p.moduli()[0] > 3.0).collect();
    assert!(!strong.is_empty(), "{fps:?}");
    for p in strong {
        let q = p.half_map_multipliers.as_ref().expect("symmetric");
        let mu = q[0];
        assert_abs_diff_eq!(
            mu.0 * mu.0 - mu.1 * mu.1,
            p.multipliers[0],
            epsilon = 1e-6 * p.multipliers[0].abs()
        );
    }
}

/// The steady TT end at gamma = 3 is a Hopf point (issue 12: the old transient criterion put
/// it at eta 5.632, inside the stable-focus region): at eta = 5.65 the TT fixed point is a
/// stable focus, both the bifurcation answer and the convergence-checking transient
/// classification say TT, and theta_ss is the Newton angle, negative for eta > eta_c
/// (|theta_ss| = 0.5 arccos(1/B) to 1e-9, Newton's precision on the RHS). Just above the Hopf
/// point (0.05) the classification finds SW: the Hopf point is supercritical (l1 < 0).
#[test]
fn steady_tt_end_is_the_hopf_point() {
    let b = steady::bifurcation_boundaries(&PaperFitV09, 3.0, 1e-3);
    let steady::TtEnd::Hopf {
        at, criticality, ..
    } = b.tt_end
    else {
        panic!("{b:?}")
    };
    assert_eq!(criticality, steady::Criticality::Supercritical);
    assert!(at > 5.65, "{b:?}");
    assert_eq!(b.phase(5.65, 40.0), Some(steady::Phase::TT));
    let v = |eta_in| Viscosities {
        eta_in,
        eta_mb: 0.0,
    };
    let s = steady::classify(&PaperFitV09, v(5.65), 3.0).unwrap();
    assert_eq!(s.phase, steady::Phase::TT);
    let theta = s.theta_ss.unwrap();
    assert!(theta < 0.0 && (theta.abs() - 0.5 * (1.0 / s.b.unwrap()).acos()).abs() < 1e-9);
    let above = steady::classify(&PaperFitV09, v(at + 0.05), 3.0).unwrap();
    assert_eq!(above.phase, steady::Phase::SW);
}
