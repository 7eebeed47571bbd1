//! Fig. 5: the TT phase at zero mean shear. (a) the stroboscopic map with its nodes and
//! saddles; (b), (c) alpha(t) and theta(t) on the limit cycles; (d), (e) the two limit
//! cycles at f = 0.25 for three parameter sets.

use super::{fx, model, rest_starts, trace, Claim, FigureOutput};
use std::f64::consts::PI;
use vesicle_ks::analysis::attractors::{
    find_attractors, initial_angles, AttractorOptions, CycleClass,
};
use vesicle_ks::analysis::bifurcation::{
    cycle_options, second_cycle_bifurcation, second_cycle_point,
};
use vesicle_ks::analysis::continuation::Event;
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::fixed_points::{find_fixed_points, SearchOptions};
use vesicle_ks::analysis::fold::alpha_bounds;
use vesicle_ks::analysis::steady;
use vesicle_ks::analysis::strobe::{reduce_theta_over_pi, StroboscopicMap};
use vesicle_ks::model::{PaperFitV09, Viscosities};
use vesicle_plot::{Figure, Panel, Series};

pub(super) fn fig5a() -> FigureOutput {
    let f = 0.25;
    let m = model(1.0, 0.0, 1.0, f);
    let method = default_method();
    let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
    let mut panel = Panel::new(
        "(a) (γ̇_0*, η_in*) = (1, 1), f_γ* = 0.25, t = n/f_γ",
        "θ/π",
        "α_D",
    )
    .x_range(-0.5, 0.5);
    let starts = [
        (0.05, -0.45),
        (0.05, -0.1),
        (0.05, 0.2),
        (0.05, 0.45),
        (0.35, -0.4),
        (0.35, -0.05),
        (0.35, 0.25),
        (0.2, 0.0),
    ];
    for (k, &(a, t)) in starts.iter().enumerate() {
        if let Ok(ys) = map.iterate([a, t * PI], 80) {
            let x: Vec<f64> = ys.iter().map(|y| reduce_theta_over_pi(y[1])).collect();
            let y: Vec<f64> = ys.iter().map(|y| y[0]).collect();
            panel = panel
                .with(Series::points(if k == 0 { "strobe samples" } else { "" }, x, y).color(7));
        }
    }
    let fps = find_fixed_points(&map, 0.325, alpha_bounds(), &SearchOptions::default());
    let (st, un): (Vec<_>, Vec<_>) = fps.iter().partition(|p| p.stable);
    panel = panel
        .with(
            Series::points(
                "stable fixed points",
                st.iter().map(|p| p.theta_over_pi).collect(),
                st.iter().map(|p| p.alpha).collect(),
            )
            .color(1),
        )
        .with(
            Series::points(
                "saddles",
                un.iter().map(|p| p.theta_over_pi).collect(),
                un.iter().map(|p| p.alpha).collect(),
            )
            .color(0),
        );
    let saddles: Vec<f64> = un.iter().map(|p| p.theta_over_pi).collect();
    let agree = saddles.len() == 2
        && (saddles[0] + 0.18).abs() < 0.005
        && (saddles[1] - 0.38).abs() < 0.005;
    let independence = initial_shape_claim(&map, &m.shear);
    let claims = vec![
        independence,
        Claim::new(
            "Sec. IV / Fig. 5a: saddle points of the stroboscopic map",
            "theta/pi = -0.18 and 0.38",
            format!(
                "{:?}",
                saddles.iter().map(|s| fx(*s, 4)).collect::<Vec<_>>()
            ),
            "gamma_0 = 1, eta = 1, f = 0.25 (f not printed; 0.25 as in Figs. 5d-e)",
            agree,
            format!(
                "Newton on P(y) - y with variational Jacobian; multipliers {:?}",
                un.iter()
                    .map(|p| fx(p.multipliers[0], 3))
                    .collect::<Vec<_>>()
            ),
        ),
    ];
    (
        Figure::new(
            "fig5a",
            "Fig. 5a: stroboscopic map at (gamma_0, eta) = (1, 1), f = 0.25",
            1,
        )
        .with(panel),
        claims,
    )
}

/// Sec. IV: the limit cycle reached is chosen by the initial angle and almost independent of
/// the initial shape. The attractors from 24 initial angles at each of four initial alphas,
/// clustered together (one identity per cycle); an angle whose cycle changes with alpha
/// counts as a domain boundary's neighbour when its cycle at the reference alpha 0.325 (the
/// paper's Fig. 4) differs from that of an adjacent angle.
fn initial_shape_claim<M, I>(
    map: &StroboscopicMap<'_, 2, M, I>,
    shear: &vesicle_ks::model::ShearProtocol,
) -> Claim
where
    M: vesicle_ks::model::LaneField<2>,
    I: vesicle_ks::integrate::Integrator,
{
    const ALPHAS: [f64; 4] = [0.15, 0.25, 0.325, 0.35];
    const REFERENCE: usize = 2;
    let thetas = initial_angles(24);
    let n = thetas.len();
    let init: Vec<(f64, [f64; 2])> = ALPHAS
        .iter()
        .flat_map(|&a| thetas.iter().map(move |&x| (x, [a, x * PI])))
        .collect();
    let t = find_attractors(map, shear, &init, &AttractorOptions::default(), &|| {});
    let id = |k: usize, i: usize| t.assignment[k * n + i].1;
    let reference: Vec<i64> = (0..n).map(|i| id(REFERENCE, i)).collect();
    let at_boundary = |i: usize| {
        reference[(i + n - 1) % n] != reference[i] || reference[(i + 1) % n] != reference[i]
    };
    let differing: Vec<usize> = (0..n)
        .filter(|&i| (0..ALPHAS.len()).any(|k| id(k, i) != reference[i]))
        .collect();
    let inside = differing.iter().filter(|&&i| !at_boundary(i)).count();
    let bad = t.assignment.iter().filter(|a| a.1 < 0).count();
    let rows = ALPHAS
        .iter()
        .enumerate()
        .map(|(k, a)| {
            format!(
                "alpha_int = {a}: {}",
                (0..n)
                    .map(|i| id(k, i).to_string())
                    .collect::<Vec<_>>()
                    .join("")
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    Claim::new(
        "Sec. IV: the limit cycle approached is chosen by the initial angle and almost independent of the initial shape alpha_D",
        "almost independent of alpha_D",
        format!(
            "{} attractors; {} of {n} initial angles change cycle with alpha_int, {inside} of them away from a domain boundary",
            t.attractors.len(),
            differing.len()
        ),
        "gamma_0 = 1, eta = 1, f = 0.25, alpha_int = 0.15, 0.25, 0.325, 0.35",
        t.attractors.len() >= 2 && inside == 0 && bad == 0,
        format!(
            "attractor search from 24 initial angles theta_int/pi = -0.5..0.46 at each alpha_int, clustered together; the attractor index per angle: {rows} ({bad} unconverged or failed). agree = two or more cycles, every start converged, and every angle whose cycle depends on alpha_int next to a domain boundary of the alpha_int = 0.325 row (the boundary moves by at most one grid step, 1/24 pi)"
        ),
    )
}

pub(super) fn fig5bc() -> FigureOutput {
    let mut pa = Panel::new(
        "(b) α_D on the limit cycles, (γ̇_0*, η_in*) = (1, 1)",
        "t f_γ",
        "α_D",
    );
    let mut pt = Panel::new("(c) θ on the limit cycles", "t f_γ", "θ/π");
    let cases = [
        (0.25, -0.05, "f_γ* = 0.25, around 0"),
        (0.25, -0.4, "f_γ* = 0.25, around −π/2"),
        (0.05, 0.0, "f_γ* = 0.05"),
        (0.01, 0.0, "f_γ* = 0.01"),
    ];
    let mut max01 = f64::NAN;
    let mut max025 = f64::NAN;
    // theta/pi range of the cycle around -pi/2 at f = 0.25
    let mut second: Option<(f64, f64)> = None;
    let mut sym = Vec::new();
    for (k, &(f, th, label)) in cases.iter().enumerate() {
        if let Some(c) = trace(&model(1.0, 0.0, 1.0, f), [0.325, th * PI], 2, 400) {
            // half-period symmetry: sample i + 200 is t + T/2 (400 samples per period)
            let n = c.alpha.len().saturating_sub(200);
            let da = (0..n)
                .map(|i| (c.alpha[i + 200] - c.alpha[i]).abs())
                .fold(0.0f64, f64::max);
            let dt = (0..n)
                .map(|i| {
                    let s = c.theta[i + 200] + c.theta[i];
                    (s - s.round()).abs()
                })
                .fold(0.0f64, f64::max);
            sym.push((label, da, dt, n > 0));
            if f == 0.25 && th > -0.25 {
                max025 = c.theta.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            }
            if f == 0.01 {
                max01 = c.theta.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            }
            if th < -0.25 {
                let lo = c.theta.iter().cloned().fold(f64::INFINITY, f64::min);
                let hi = c.theta.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                // the cycle's turn of pi multiples: centre it on -1/2
                let shift = (0.5 * (lo + hi) + 0.5).round();
                second = Some((lo - shift, hi - shift));
            }
            pa = pa.with(Series::line(label, c.tf.clone(), c.alpha).color(k));
            pt = pt.with(Series::line(label, c.tf, c.theta).color(k));
        }
    }
    let ss = steady::classify(
        &PaperFitV09,
        Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        },
        1.0,
    )
    .ok()
    .and_then(|s| s.theta_ss)
    .unwrap_or(f64::NAN)
        / PI;
    let (lo2, hi2) = second.unwrap_or((f64::NAN, f64::NAN));
    let second_claim = Claim::new(
        "Sec. IV: the second limit cycle at high f oscillates between -theta_0 and theta_0 - pi",
        "between -theta_0 and theta_0 - pi (centre -pi/2)",
        format!(
            "theta/pi from {} to {} (centre {}); -theta_0/pi = {}, (theta_0 - pi)/pi = {}; the cycle around 0 at the same f swings to {}",
            fx(lo2, 4),
            fx(hi2, 4),
            fx(0.5 * (lo2 + hi2), 4),
            fx(-ss, 4),
            fx(ss - 1.0, 4),
            fx(max025, 4)
        ),
        "gamma_0 = 1, eta = 1, f = 0.25",
        (0.5 * (lo2 + hi2) + 0.5).abs() < 0.01 && (hi2 + ss).abs() < 0.05 && (lo2 - ss + 1.0).abs() < 0.05,
        "the cycle of panels (b)-(c) from (0.325, -0.4 pi), its range over a period; theta_0 = the steady TT angle at gamma = gamma_0 by Newton; agree = centred on -pi/2 within 0.01 pi and both ends within 0.05 pi (the paper's reading precision) of -theta_0 and theta_0 - pi",
    );
    let sym_ok = sym.len() == cases.len() && sym.iter().all(|s| s.3 && s.1 < 1e-6 && s.2 < 1e-6);
    let claims = vec![Claim::new(
        "Sec. IV: on the limit cycles alpha(t + T/2) = alpha(t) and theta(t + T/2) = -theta(t)",
        "exact symmetry",
        sym.iter()
            .map(|(l, a, t, _)| format!("{l}: max |d alpha| {a:.1e}, max |d theta|/pi {t:.1e}"))
            .collect::<Vec<_>>()
            .join("; "),
        "gamma_0 = 1, eta = 1, the four cycles of panels (b)-(c)",
        sym_ok,
        "the cycles sampled at 400 points per period over two periods from their converged stroboscopic point; theta compared modulo pi; agree = both below 1e-6 (the convergence tolerance 1e-7 of the start, grown by at most the cycle's transient amplification, plus the integrator's 1e-10)",
    ), Claim::new(
        "Sec. IV: at low f theta oscillates between +-theta_0 (steady TT angle)",
        "max theta = theta_0",
        format!(
            "max theta/pi = {} at f = 0.01; steady theta_0/pi = {} at gamma = 1",
            fx(max01, 4),
            fx(ss, 4)
        ),
        "gamma_0 = 1, eta = 1",
        (max01 - ss).abs() < 0.01,
        "limit cycle from (0.325, 0); steady TT fixed point by Newton",
    ), second_claim];
    (
        Figure::new(
            "fig5bc",
            "Fig. 5b-c: alpha(t) and theta(t) on the limit cycles at (1, 1)",
            2,
        )
        .with(pa)
        .with(pt),
        claims,
    )
}

pub(super) fn fig5de() -> FigureOutput {
    let f = 0.25;
    let method = default_method();
    let mut pd = Panel::new("(d) cycles around θ = 0, f_γ* = 0.25", "θ/π", "α_D");
    let mut pe = Panel::new("(e) cycles around θ = −π/2", "θ/π", "α_D");
    let mut counts = Vec::new();
    let mut fixed = Vec::new();
    let mut elsewhere = Vec::new();
    // the cycles around theta = 0: (gamma_0, eta, class, bulge)
    let mut convexity = Vec::new();
    for (k, &(g0, eta)) in [(3.0, 1.0), (6.0, 10.0), (8.0, 1.0)].iter().enumerate() {
        let m = model(eta, 0.0, g0, f);
        let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
        let init = rest_starts(16);
        let t = find_attractors(&map, &m.shear, &init, &AttractorOptions::default(), &|| {});
        counts.push(format!("({g0},{eta}): {}", t.attractors.len()));
        // evidence: every period-1 fixed point (stable or not) with its leading multiplier
        let fps = find_fixed_points(&map, 0.325, alpha_bounds(), &SearchOptions::default());
        fixed.push(format!(
            "({g0},{eta}): {}",
            fps.iter()
                .map(|p| format!(
                    "theta/pi {} |lambda| {}",
                    fx(p.theta_over_pi, 3),
                    fx(p.moduli()[0], 4)
                ))
                .collect::<Vec<_>>()
                .join("; ")
        ));
        let mut around = false;
        for a in &t.attractors {
            let y0 = [a.alpha, a.theta_over_pi * PI];
            if let Ok(d) = map.dense(y0, a.period, 400) {
                let x: Vec<f64> = d.theta().iter().map(|th| th / PI).collect();
                let y: Vec<f64> = d.alpha().to_vec();
                let label = format!("({g0}, {eta}), f_γ* = 0.25");
                let centre = 0.5 * (a.theta_over_pi_range[0] + a.theta_over_pi_range[1]);
                if reduce_theta_over_pi(centre * PI).abs() > 0.25 {
                    around = true;
                    pe = pe.with(Series::line(label, x, y).color(k));
                } else {
                    convexity.push((g0, eta, a.class, bulge(&x, &y, centre.round())));
                    pd = pd.with(Series::line(label.replace(", f_γ* = 0.25", ""), x, y).color(k));
                }
            }
        }
        if !around {
            // Panel (e) shows the cycle where this model has it: at the first of f = 0.5, 1, 2
            // with a stable cycle around -pi/2, and the evidence gives its first
            // destabilising bifurcation in decreasing f (the end of the second cycle).
            let fc = second_cycle_bifurcation(eta, g0, &method, 0.01, &cycle_options());
            let end = fc.first.as_ref().map_or_else(
                || "no destabilising event found".to_string(),
                |e| {
                    let kind = match e {
                        Event::Bifurcation(b) => format!("{:?}", b.kind),
                        Event::Lost { reason, .. } => format!("lost: {reason:?}"),
                        _ => "event".to_string(),
                    };
                    format!("{kind} at f = {}", fx(e.parameter(), 3))
                },
            );
            let shown = [0.5, 1.0, 2.0].into_iter().find_map(|fe| {
                let p = second_cycle_point(eta, g0, fe, &method)?;
                let me = model(eta, 0.0, g0, fe);
                let mape = StroboscopicMap::new(&me, &method).ok()?;
                let d = mape.dense([p.state[0], p.state[1]], 1, 400).ok()?;
                Some((fe, d))
            });
            match shown {
                Some((fe, d)) => {
                    pe = pe.with(
                        Series::line(
                            format!("({g0}, {eta}), f_γ* = {fe}"),
                            d.theta().iter().map(|th| th / PI).collect(),
                            d.alpha().to_vec(),
                        )
                        .color(k),
                    );
                    elsewhere.push(format!("({g0},{eta}): none stable at f = 0.25; drawn at f = {fe}; the branch from there ends ({end})"));
                }
                None => elsewhere.push(format!(
                    "({g0},{eta}): no stable cycle around -pi/2 at f = 0.25, 0.5, 1, 2"
                )),
            }
        }
    }
    for n in &elsewhere {
        pe = pe.note(n.clone());
    }
    let claims = vec![convexity_claim(&convexity), Claim::new(
        "Fig. 5d-e: two limit cycles coexist at f = 0.25 for (gamma_0, eta) = (3,1), (6,10), (8,1)",
        "2, 2, 2",
        counts.join(", "),
        "f = 0.25, 16 initial angles at alpha = 0.325",
        counts.iter().all(|c| c.ends_with(": 2")),
        format!("attractor search; the period-1 fixed points by multi-start Newton: {}. The second cycle (around -pi/2) in this model, continued down in f from where it is stable (panel e draws it there): {}. At (6,10) a second fixed point at 0.25 is marginally unstable (|lambda| ~ 1: the dynamics at eta = 10 is nearly time-reversible)", fixed.join(" / "), elsewhere.join("; ")),
    )];
    (
        Figure::new(
            "fig5de",
            "Fig. 5d-e: trajectories of the limit cycles at f = 0.25; panel (e) draws a cycle around -pi/2 at f = 0.25 where this model has one, else at the first of f = 0.5, 1, 2 where it is stable (labels give f; the figure JSON's panel notes say where each branch ends)",
            2,
        )
        .with(pd)
        .with(pe),
        claims,
    )
}

/// How a trajectory around theta = 0 bends in the (theta, alpha) plane: alpha where theta
/// crosses `offset` (theta/pi; the mean over the crossings, linearly interpolated) minus the
/// mean of alpha at the largest and the smallest theta. Positive: convex upward (a cap, alpha
/// largest at theta = 0); negative: convex downward (a cup).
fn bulge(theta_over_pi: &[f64], alpha: &[f64], offset: f64) -> f64 {
    let x: Vec<f64> = theta_over_pi.iter().map(|t| t - offset).collect();
    let crossings: Vec<f64> = x
        .windows(2)
        .zip(alpha.windows(2))
        .filter(|(w, _)| w[0] * w[1] <= 0.0 && w[0] != w[1])
        .map(|(w, a)| a[0] + (a[1] - a[0]) * w[0] / (w[0] - w[1]))
        .collect();
    let at = |better: fn(f64, f64) -> bool| {
        let i = (0..x.len()).fold(0, |b, i| if better(x[i], x[b]) { i } else { b });
        alpha[i]
    };
    let ends = 0.5 * (at(|a, b| a > b) + at(|a, b| a < b));
    if crossings.is_empty() {
        return f64::NAN;
    }
    crossings.iter().sum::<f64>() / crossings.len() as f64 - ends
}

/// Sec. IV / Fig. 5d: the trajectories around theta = 0 are convex upward for the TB-based
/// and convex downward for the TT-based oscillation.
fn convexity_claim(c: &[(f64, f64, CycleClass, f64)]) -> Claim {
    let name = |k: CycleClass| match k {
        CycleClass::TtBased => "TT-based",
        CycleClass::TbBased => "TB-based",
        CycleClass::SwBased => "SW-based",
        _ => "other",
    };
    let ok = |&(_, _, k, b): &(f64, f64, CycleClass, f64)| match k {
        CycleClass::TbBased => b > 0.0,
        CycleClass::TtBased => b < 0.0,
        _ => false,
    };
    let has = |k: CycleClass| c.iter().any(|x| x.2 == k);
    Claim::new(
        "Sec. IV / Fig. 5d: around theta = 0 the trajectories are convex upward for the TB-based and convex downward for the TT-based oscillation",
        "TB: convex upward; TT: convex downward",
        c.iter()
            .map(|(g0, eta, k, b)| format!("({g0}, {eta}) {}: alpha(theta = 0) - alpha(theta ends) = {b:+.4}", name(*k)))
            .collect::<Vec<_>>()
            .join("; "),
        "f = 0.25, the cycles around theta = 0 of panel (d)",
        has(CycleClass::TbBased) && has(CycleClass::TtBased) && c.iter().all(ok),
        "alpha at the theta = 0 crossings (mean, interpolated) minus the mean of alpha at the extremes of theta, on the cycle sampled at 400 points per period: positive = convex upward (cap), negative = convex downward (cup); the class from the attractor search (classify_cycle); agree = both classes present and every TB-based cycle positive, every TT-based one negative",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed loop alpha = 0.3 +- 0.05 (theta/0.15)^2 traced forth and back: a cup (convex
    /// downward) gives -0.05, a cap +0.05, exactly (the crossing is a sample, the ends are
    /// the extremes); shifted by a whole turn, the same.
    #[test]
    fn bulge_is_signed_by_convexity() {
        let theta: Vec<f64> = (0..=200)
            .map(|i| 0.15 * (2.0 * PI * i as f64 / 200.0).sin())
            .collect();
        for (sign, offset) in [(1.0, 0.0), (-1.0, 0.0), (1.0, -1.0)] {
            let alpha: Vec<f64> = theta
                .iter()
                .map(|t| 0.3 - sign * 0.05 * (t / 0.15).powi(2))
                .collect();
            let x: Vec<f64> = theta.iter().map(|t| t + offset).collect();
            let b = bulge(&x, &alpha, offset);
            assert!((b - sign * 0.05).abs() < 1e-12, "{b}");
        }
    }
}
