//! Fig. 3: (a) phase diagram at zero mean shear: the steady-flow boundaries (gamma* =
//! gamma_0*) as lines and the class of the oscillatory-flow attractor reached from
//! (0.325, 0) at f* = 0.02 as points; (b) the saddle-node lines of the second limit cycle.

use super::{fx, model, Claim, FigureOutput};
use rayon::prelude::*;
use vesicle_ks::analysis::attractors::{
    classify_cycle, converge, ConvergenceOptions, CycleClass, Outcome,
};
use vesicle_ks::analysis::fold::{second_cycle_fold, FoldOptions};
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::analysis::{default_method, steady};
use vesicle_ks::model::PaperFitV09;
use vesicle_plot::{Figure, Panel, Series};

pub(super) fn fig3a(tick: &(dyn Fn() + Sync)) -> FigureOutput {
    let gammas: Vec<f64> = (0..=10)
        .map(|k| 10f64.powf(-1.0 + 2.3 * k as f64 / 10.0))
        .collect();
    let bounds: Vec<Option<steady::Boundaries>> = gammas
        .par_iter()
        .map(|&g| {
            let b = steady::boundaries(&PaperFitV09, g, 0.01).ok();
            tick();
            b
        })
        .collect();
    let gx: Vec<f64> = gammas.clone();
    let tt: Vec<f64> = bounds
        .iter()
        .map(|b| b.map_or(f64::NAN, |b| b.eta_tt_end))
        .collect();
    let tb: Vec<f64> = bounds
        .iter()
        .map(|b| b.map_or(f64::NAN, |b| b.eta_tb_start))
        .collect();
    let f = 0.02;
    let mut grid = Vec::new();
    for &g0 in &[0.1, 1.0, 3.0, 10.0] {
        for &eta in &[1.0, 2.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0] {
            grid.push((g0, eta));
        }
    }
    let method = default_method();
    let classes: Vec<Option<CycleClass>> = grid
        .par_iter()
        .map(|&(g0, eta)| {
            let m = model(eta, 0.0, g0, f);
            let map = StroboscopicMap::new(&m, &method, 1.0 / f);
            let conv = ConvergenceOptions {
                max_periods: 600,
                ..ConvergenceOptions::default()
            };
            let out = match converge(&map, [0.325, 0.0], &conv) {
                Outcome::Converged(c) => {
                    let spp = 400;
                    map.dense(*c.points.last().expect("cycle"), c.period, spp)
                        .ok()
                        .map(|d| {
                            let th: Vec<f64> = d.y.iter().map(|y| y[1]).collect();
                            classify_cycle(&th, spp, c.period, c.winding, &m.shear)
                        })
                }
                _ => None,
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
    .with(Series::line("steady TB start", gx, tb.clone()).color(1))
    .y_range(0.0, 11.0);
    panel.log_x = true;
    for (label, class, color) in [
        ("TT-based", CycleClass::TtBased, 2),
        ("TB-based", CycleClass::TbBased, 3),
        ("SW-based", CycleClass::SwBased, 4),
    ] {
        let pts: Vec<(f64, f64)> = grid
            .iter()
            .zip(&classes)
            .filter(|(_, c)| **c == Some(class))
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
    let fig = Figure::new(
        "fig3a",
        "Fig. 3a: phase diagram at V* = 0.9, eta_mb = 0, gamma_m = 0",
        1,
    )
    .with(panel);
    let low = bounds[0];
    let claims = vec![Claim::new(
        "Sec. III: at low shear TT-TB at eta_c (no SW window)",
        "5.3",
        low.map_or("failed".into(), |b| {
            format!(
                "eta_TT-end = {}, eta_TB-start = {}",
                fx(b.eta_tt_end, 3),
                fx(b.eta_tb_start, 3)
            )
        }),
        "gamma* = 0.1, steady",
        low.is_some_and(|b| {
            (b.eta_tt_end - 5.3).abs() < 0.1 && (b.eta_tb_start - b.eta_tt_end).abs() < 0.1
        }),
        "bisection on the steady classification (precision 0.01)",
    )];
    (fig, claims)
}

pub(super) fn fig3b(tick: &(dyn Fn() + Sync)) -> FigureOutput {
    let etas = [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
    let method = default_method();
    // precision 1e-6 (absolute): the folds reach f ~ 0.01, where a coarser bracket lets the
    // continuation stall on a failed corrector and report a spurious fold (at 1e-4 it did for
    // eta >= 6, gamma_0 = 1, whose branch in fact continues below f = 0.001). A branch whose
    // node lost stability before it ended gives no frequency (gamma_0 = 10, eta = 6).
    let opts = FoldOptions {
        precision: 1e-6,
        ..FoldOptions::default()
    };
    let mut panel = Panel::new("(b) bifurcation to two limit cycles", "η_in*", "f_γ*");
    panel.log_y = true;
    let mut claims = Vec::new();
    for (k, &g0) in [0.1, 1.0, 10.0].iter().enumerate() {
        let folds: Vec<Option<f64>> = etas
            .par_iter()
            .map(|&eta| {
                let r = second_cycle_fold(eta, g0, &method, &opts).frequency;
                tick();
                r
            })
            .collect();
        let fs: Vec<f64> = folds.iter().map(|f| f.unwrap_or(f64::NAN)).collect();
        let decreasing = fs
            .windows(2)
            .filter(|w| w[0].is_finite() && w[1].is_finite())
            .all(|w| w[1] <= w[0] * 1.05);
        if g0 == 1.0 {
            claims.push(Claim::new(
                "Sec. IV: the bifurcation frequency decreases with increasing eta_in",
                "decreasing",
                format!(
                    "f_c(eta = {}) = {}",
                    etas.iter().map(|e| e.to_string()).collect::<Vec<_>>().join(", "),
                    fs.iter()
                        .map(|f| if f.is_finite() { fx(*f, 4) } else { "none".into() })
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                "gamma_0 = 1, eta = 0.5..8",
                decreasing,
                "fold continuation of the node around -pi/2 (bracket 1e-6); agree = non-increasing (within 5%) over the etas with a fold; none = no saddle-node of a stable node above f = 0.001 (the branch continues below it, or the node followed has lost stability on the way: `vesicle fold` says which)",
            ));
        }
        let label = format!("γ̇_0* = {g0}");
        let s = if k == 1 {
            Series::line(label, etas.to_vec(), fs)
        } else {
            Series::dashed(label, etas.to_vec(), fs)
        };
        // the paper's colours: green gamma_0 = 0.1, red 1, blue 10
        panel = panel.with(s.color([2, 1, 0][k]));
    }
    (
        Figure::new(
            "fig3b",
            "Fig. 3b: saddle-node frequency of the second limit cycle vs eta_in",
            1,
        )
        .with(panel),
        claims,
    )
}
