//! Fig. 3: (a) phase diagram at zero mean shear: the steady-flow boundaries (gamma* =
//! gamma_0*) as lines and the class of the oscillatory-flow attractor reached from
//! (0.325, 0) at f* = 0.02 as points; (b) the frequency below which the second limit cycle
//! is no longer an attractor: the first destabilising bifurcation along its branch (fold or
//! symmetry-breaking pitchfork, [`vesicle_ks::analysis::bifurcation`]), each point marked by type.

use super::{fx, model, Claim, FigureOutput};
use rayon::prelude::*;
use vesicle_ks::analysis::attractors::{
    classify_cycle, converge, ConvergenceOptions, CycleClass, Outcome,
};
use vesicle_ks::analysis::bifurcation::{cycle_options, second_cycle_bifurcation, SecondCycle};
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::analysis::{default_method, steady};
use vesicle_ks::model::PaperFitV09;
use vesicle_plot::{Figure, Panel, Series};

pub(super) fn fig3a(tick: &(dyn Fn() + Sync)) -> FigureOutput {
    let gammas: Vec<f64> = (0..=10)
        .map(|k| 10f64.powf(-1.0 + 2.3 * k as f64 / 10.0))
        .collect();
    let range_end = 40.0;
    let bounds: Vec<steady::SteadyBifurcations> = gammas
        .par_iter()
        .map(|&g| {
            let b = steady::bifurcation_boundaries(&PaperFitV09, g, 0.01);
            tick();
            b
        })
        .collect();
    let gx: Vec<f64> = gammas.clone();
    let tt: Vec<f64> = bounds.iter().map(|b| b.eta_tt_end(range_end)).collect();
    let tb: Vec<f64> = bounds.iter().map(|b| b.eta_tb_start(range_end)).collect();
    let by_kind = |hopf: bool| -> (Vec<f64>, Vec<f64>) {
        gx.iter()
            .zip(&bounds)
            .filter(|(_, b)| matches!(b.tt_end, steady::TtEnd::Hopf { .. }) == hopf)
            .map(|(g, b)| (*g, b.eta_tt_end(range_end)))
            .unzip()
    };
    let (hx, hy) = by_kind(true);
    let (sx, sy) = by_kind(false);
    let f = 0.02;
    let mut grid = Vec::new();
    for &g0 in &[0.1, 1.0, 3.0, 10.0] {
        for &eta in &[1.0, 2.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0] {
            grid.push((g0, eta));
        }
    }
    let method = default_method();
    let classes: Vec<Result<CycleClass, String>> = grid
        .par_iter()
        .map(|&(g0, eta)| {
            let m = model(eta, 0.0, g0, f);
            let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
            let conv = ConvergenceOptions {
                max_periods: 3000,
                ..ConvergenceOptions::default()
            };
            let out = match converge(&map, [0.325, 0.0], &conv) {
                Outcome::Converged(c) => {
                    let spp = 400;
                    map.dense(*c.points.last().expect("cycle"), c.period, spp)
                        .map(|d| classify_cycle(d.theta(), spp, c.period, c.winding, &m.shear))
                        .map_err(|e| format!("cycle sampling failed: {e}"))
                }
                Outcome::Unconverged { .. } => {
                    Err(format!("not converged in {} periods", conv.max_periods))
                }
                Outcome::Failed { reason } => Err(format!("failed: {reason}")),
            };
            tick();
            out
        })
        .collect();
    let mut panel = Panel::new(
        "(a) γ̇_m = 0; lines: steady flow at γ̇* = γ̇_0*; points: f_γ* = 0.02",
        "γ̇_0*",
        "η_in*",
    )
    .with(Series::dashed("steady TT end", gx.clone(), tt.clone()).color(0))
    .with(Series::points("TT end: Hopf", hx, hy).color(5))
    .with(Series::points("TT end = TB start: saddle-node on circle", sx, sy).color(6))
    .with(
        Series::line(
            "steady TB start (homoclinic / SNIC)",
            gx.clone(),
            tb.clone(),
        )
        .color(1),
    );
    panel.log_x = true;
    for (label, class, color) in [
        ("TT-based", CycleClass::TtBased, 2),
        ("TB-based", CycleClass::TbBased, 3),
        ("SW-based", CycleClass::SwBased, 4),
    ] {
        let pts: Vec<(f64, f64)> = grid
            .iter()
            .zip(&classes)
            .filter(|(_, c)| c.as_ref().ok() == Some(&class))
            .map(|(p, _)| *p)
            .collect();
        panel = panel.with(
            Series::points(
                label,
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
            )
            .color(color),
        );
    }
    // Grid points without a class: drawn as marked gaps, each reason in the figure's JSON
    // (one series per reason) and in the claims.
    let mut gaps: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for (p, c) in grid.iter().zip(&classes) {
        if let Err(why) = c {
            match gaps.iter_mut().find(|g| g.0 == *why) {
                Some(g) => g.1.push(*p),
                None => gaps.push((why.clone(), vec![*p])),
            }
        }
    }
    for (why, pts) in &gaps {
        panel = panel.with(
            Series::points(
                format!("no class: {why}"),
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
            )
            .color(7),
        );
    }
    let gap_text = gaps
        .iter()
        .map(|(why, pts)| {
            let at = pts
                .iter()
                .map(|p| format!("({}, {})", p.0, p.1))
                .collect::<Vec<_>>()
                .join(" ");
            format!("{why}: {at}")
        })
        .collect::<Vec<_>>()
        .join("; ");
    let fig = Figure::new(
        "fig3a",
        format!("Fig. 3a: phase diagram at V* = 0.9, eta_mb = 0, gamma_m = 0. Grid points (gamma_0, eta_in) without a class (drawn as 'no class'): {}", if gap_text.is_empty() { "none".into() } else { gap_text.clone() }),
        1,
    )
    .with(panel);
    let n_gaps: usize = gaps.iter().map(|g| g.1.len()).sum();
    let gap_claim = Claim::new(
        "Fig. 3a: the class of the oscillatory-flow attractor at every grid point (f = 0.02)",
        "a class at every point",
        format!("{} of {} classified", grid.len() - n_gaps, grid.len()),
        "f = 0.02, from (0.325, 0), gamma_0 = 0.1, 1, 3, 10, eta_in = 1..10",
        n_gaps == 0,
        format!("attractor search capped at 3000 periods, then the class of the cycle reached; unclassified (gamma_0, eta_in): {}", if gap_text.is_empty() { "none".into() } else { gap_text }),
    );
    // The gamma* = 0.1 claim at a precision that resolves a window of the size the old
    // bisection suggested (0.06): 1e-6 in eta.
    let low = &steady::bifurcation_boundaries(&PaperFitV09, gammas[0], 1e-6);
    let describe = |b: &steady::SteadyBifurcations, d: usize| {
        format!(
            "TT end {} ({}), TB start {} ({})",
            fx(b.eta_tt_end(range_end), d),
            match b.tt_end {
                steady::TtEnd::Hopf { criticality, .. } => format!("Hopf, {criticality:?}"),
                steady::TtEnd::SaddleNode { .. } => "saddle-node".into(),
                steady::TtEnd::Unresolved { at, end } => {
                    format!("unresolved: continuation {end:?} at {}", fx(at, 3))
                }
                _ => "beyond 40".into(),
            },
            fx(b.eta_tb_start(range_end), d),
            match b.tb_start {
                steady::TbStart::Homoclinic { .. } => "homoclinic",
                steady::TbStart::SaddleNodeOnCircle { .. } => "saddle-node on circle",
                _ => "beyond 40",
            }
        )
    };
    let mut claims = vec![Claim::new(
        "Sec. III: at low shear TT-TB at eta_c (no SW window)",
        "5.3",
        describe(low, 6),
        "gamma* = 0.1, steady",
        (low.eta_tt_end(range_end) - 5.3).abs() < 0.1
            && (low.eta_tb_start(range_end) - low.eta_tt_end(range_end)).abs() < 2e-6,
        "TT end = first destabilising event of the TT fixed point continued in eta_in (Hopf: tr J = 0 with det J > 0, first Lyapunov coefficient for the type; saddle-node: det J = 0); TB start = the same saddle-node on the invariant circle, or after a Hopf point the eta where the orbit leaving the unstable focus starts to rotate (the SW cycle meets the saddle); precision 1e-6 in eta; agree = TT end within 0.1 of the printed 5.3 and TB start equal to it within the two brackets (2e-6): no SW window",
    )];
    // Cross-check: the transient classification at the midpoints of each phase.
    let g = 3.0;
    let b3 = steady::bifurcation_boundaries(&PaperFitV09, g, 0.01);
    let probes = [
        b3.eta_tt_end(range_end) - 0.05,
        0.5 * (b3.eta_tt_end(range_end) + b3.eta_tb_start(range_end)),
        b3.eta_tb_start(range_end) + 0.05,
    ];
    let checks: Vec<(f64, Option<steady::Phase>, Option<steady::Phase>)> = probes
        .iter()
        .map(|&eta| {
            let v = vesicle_ks::model::Viscosities {
                eta_in: eta,
                eta_mb: 0.0,
            };
            let by_transient = steady::classify(&PaperFitV09, v, g).map(|s| s.phase);
            (eta, b3.phase(eta, range_end), by_transient.ok())
        })
        .collect();
    let listing: Vec<String> = checks
        .iter()
        .map(|(e, a, b)| format!("eta {}: {a:?} / {b:?}", fx(*e, 3)))
        .collect();
    claims.push(Claim::new(
        "Sec. III: SW window between TT and TB at gamma = 3",
        "SW between TT and TB",
        format!(
            "{}; probes (bifurcation / transient): {}",
            describe(&b3, 3),
            listing.join(", ")
        ),
        "gamma* = 3, steady",
        b3.eta_tb_start(range_end) > b3.eta_tt_end(range_end)
            && checks.iter().all(|(_, a, b)| a.is_some() && *a == *b),
        "boundaries from the bifurcations; agree = a window exists and the transient classification agrees with the bifurcation phase 0.05 inside each phase",
    ));
    claims.push(gap_claim);
    claims.push(lower_eta_claim(&grid, &classes, range_end));
    (fig, claims)
}

/// Sec. IV: SW and TB occur at lower eta_in in the oscillatory flow than in the steady flow
/// (transient motions of the steady flow stabilised): the grid points whose attractor is SW-
/// or TB-based while the steady flow at gamma* = gamma_0* is still TT there.
fn lower_eta_claim(
    grid: &[(f64, f64)],
    classes: &[Result<CycleClass, String>],
    range_end: f64,
) -> Claim {
    let mut g0s: Vec<f64> = grid.iter().map(|p| p.0).collect();
    g0s.dedup();
    let steady_at: Vec<(f64, f64)> = g0s
        .par_iter()
        .map(|&g| {
            let b = steady::bifurcation_boundaries(&PaperFitV09, g, 0.01);
            (g, b.eta_tt_end(range_end))
        })
        .collect();
    let tt_end = |g: f64| {
        steady_at
            .iter()
            .find(|s| s.0 == g)
            .map_or(f64::NAN, |s| s.1)
    };
    let below: Vec<String> = grid
        .iter()
        .zip(classes)
        .filter(|((g, eta), c)| {
            matches!(c, Ok(CycleClass::SwBased | CycleClass::TbBased)) && *eta < tt_end(*g)
        })
        .map(|((g, eta), c)| format!("({g}, {eta}) {:?}", c.as_ref().ok()))
        .collect();
    Claim::new(
        "Sec. IV: SW and TB occur at lower eta_in in the oscillatory flow than in the steady flow",
        "SW / TB below the steady TT end",
        if below.is_empty() {
            "none".to_string()
        } else {
            format!("{} grid points: {}", below.len(), below.join(", "))
        },
        "f = 0.02, from (0.325, 0), the grid of the figure",
        !below.is_empty(),
        format!(
            "the class of each grid point's attractor (the figure's points) against the steady TT end at gamma* = gamma_0* (bifurcations, precision 0.01): {}; agree = at least one SW- or TB-based point at eta_in below it",
            steady_at
                .iter()
                .map(|(g, e)| format!("gamma_0 = {g}: eta_TT-end {}", fx(*e, 3)))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    )
}

/// The type label of the first destabilising event of a second cycle.
fn event_label(s: &SecondCycle) -> &'static str {
    match &s.first {
        Some(e) => super::event_kind(e),
        None if s.branch.is_none() => "no cycle",
        None => "none",
    }
}

pub(super) fn fig3b(tick: &(dyn Fn() + Sync)) -> FigureOutput {
    let etas = [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
    let method = default_method();
    let opts = cycle_options();
    let f_min = 1e-3;
    let mut panel = Panel::new(
        "(b) second limit cycle: first destabilising bifurcation",
        "η_in*",
        "f_γ*",
    )
    // The data span 0.01..1.6; the decades above are left empty for the legend (upper
    // right), so it never covers the gamma_0 = 10 line.
    .y_range(5e-3, 100.0);
    panel.log_y = true;
    let mut claims = Vec::new();
    let mut marks: Vec<(&'static str, f64, f64)> = Vec::new();
    for (k, &g0) in [0.1, 1.0, 10.0].iter().enumerate() {
        let found: Vec<SecondCycle> = etas
            .par_iter()
            .map(|&eta| {
                let r = second_cycle_bifurcation(eta, g0, &method, f_min, &opts);
                tick();
                r
            })
            .collect();
        let fs: Vec<f64> = found
            .iter()
            .map(|s| s.frequency().unwrap_or(f64::NAN))
            .collect();
        for (s, f) in found.iter().zip(&fs) {
            if f.is_finite() {
                marks.push((event_label(s), s.eta_in, *f));
            }
        }
        let listing = etas
            .iter()
            .zip(found.iter().zip(&fs))
            .map(|(e, (s, f))| {
                if f.is_finite() {
                    format!("{e}: {} ({})", fx(*f, 4), event_label(s))
                } else {
                    format!("{e}: {}", event_label(s))
                }
            })
            .collect::<Vec<_>>()
            .join(", ");
        if g0 == 1.0 {
            let decreasing = fs
                .windows(2)
                .filter(|w| w[0].is_finite() && w[1].is_finite())
                .all(|w| w[1] <= w[0] * 1.05);
            claims.push(Claim::new(
                "Sec. IV: the bifurcation frequency decreases with increasing eta_in",
                "decreasing",
                format!("f_c (type) at eta = {listing}"),
                "gamma_0 = 1, eta = 0.5..8",
                decreasing,
                "pseudo-arclength continuation of the cycle around -pi/2 (as a fixed point of the symmetric half-period map Q when symmetric) down to f = 0.001; f_c = the first event where it stops being stable, with its type (fold: Q multiplier +1; pitchfork: Q multiplier -1, symmetry-breaking); agree = non-increasing (within 5%) over the etas with an event; none = stable down to f = 0.001; `vesicle bifurcations` lists every event",
            ));
        }
        let kinds: Vec<&str> = found.iter().map(event_label).collect();
        let all_folds = kinds
            .iter()
            .all(|k| *k == "fold" || *k == "none" || *k == "no cycle");
        claims.push(Claim::new(
            &format!("Fig. 3b: the lines are saddle-node bifurcations (gamma_0 = {g0})"),
            "saddle-node",
            listing,
            &format!("gamma_0 = {g0}, eta = 0.5..8"),
            all_folds,
            "type of the first destabilising event of the second cycle from the continuation's test functions; agree = every located event is a fold (reaches sphere: the stable cycle's orbit touches alpha = 0, the model's singular boundary, and the branch ends there without a multiplier on the unit circle; a pitchfork means the paper's saddle-node line is a symmetry-breaking pitchfork there, where two asymmetric saddles meet the symmetric node)",
        ));
        let label = format!("γ̇_0* = {g0}");
        let s = if k == 1 {
            Series::line(label, etas.to_vec(), fs)
        } else {
            Series::dashed(label, etas.to_vec(), fs)
        };
        // the paper's colours: green gamma_0 = 0.1, red 1, blue 10
        panel = panel.with(s.color([2, 1, 0][k]));
    }
    for (label, color) in [
        ("fold", 3),
        ("pitchfork", 4),
        ("Neimark-Sacker", 5),
        ("reaches sphere", 6),
    ] {
        let pts: Vec<&(&str, f64, f64)> = marks.iter().filter(|m| m.0 == label).collect();
        if !pts.is_empty() {
            panel = panel.with(
                Series::points(
                    format!("{label} (first destabilising event)"),
                    pts.iter().map(|m| m.1).collect(),
                    pts.iter().map(|m| m.2).collect(),
                )
                .color(color),
            );
        }
    }
    (
        Figure::new(
            "fig3b",
            "Fig. 3b: frequency below which the second limit cycle is no attractor, vs eta_in (marker = bifurcation type)",
            1,
        )
        .with(panel),
        claims,
    )
}
