//! Figs. 7-9: TB- and SW-based cycles at gamma_0 = 10: time evolutions (Figs. 7, 9) and the
//! frequency response with increasing and decreasing f (hysteresis, Fig. 8).

use super::{fx, model, trace, Claim, FigureOutput};
use std::f64::consts::PI;
use vesicle_ks::analysis::attractors::{
    find_attractors, initial_angles, AttractorOptions, ConvergenceOptions,
};
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::response::{log_frequencies, sweep, CycleMeasures, Window};
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_plot::{Figure, Panel, Series};

pub(super) fn fig7() -> FigureOutput {
    let mut pa = Panel::new("(a) α_D, TB phase (γ̇_0*, η_in*) = (10, 8)", "t f_γ", "α_D");
    let mut pt = Panel::new("(b) θ", "t f_γ", "θ/π");
    for (k, &f) in [0.01, 0.021].iter().enumerate() {
        if let Some(c) = trace(&model(8.0, 0.0, 10.0, f), [0.325, 0.0], 1, 1000) {
            let l = format!("f_γ* = {f}");
            let (a, t) = if k == 0 {
                (
                    Series::line(l.clone(), c.tf.clone(), c.alpha),
                    Series::line(l, c.tf, c.theta),
                )
            } else {
                (
                    Series::dashed(l.clone(), c.tf.clone(), c.alpha),
                    Series::dashed(l, c.tf, c.theta),
                )
            };
            pa = pa.with(a.color(1 - k));
            pt = pt.with(t.color(1 - k));
        }
    }
    (
        Figure::new(
            "fig7",
            "Fig. 7: TB-based limit cycles at (10, 8), f = 0.01 (solid) and 0.021 (dashed)",
            2,
        )
        .with(pa)
        .with(pt),
        Vec::new(),
    )
}

pub(super) fn fig8(tick: &(dyn Fn() + Sync)) -> FigureOutput {
    // 80 frequencies: the windows where two cycles coexist are narrow (Sec. V)
    let freqs = log_frequencies(0.005, 0.3, 80);
    let method = default_method();
    let conv = ConvergenceOptions {
        max_periods: 3000,
        ..ConvergenceOptions::default()
    };
    let run = |eta: f64, up: bool| -> Vec<CycleMeasures> {
        let mut fs = freqs.clone();
        if !up {
            fs.reverse();
        }
        let mut out = sweep(
            &|f| model(eta, 0.0, 10.0, f),
            &method,
            &fs,
            [0.325, 0.0],
            true,
            &conv,
            400,
            Window::Full,
            tick,
        );
        if !up {
            out.reverse();
        }
        out
    };
    let ((sw_up, sw_down), (tb_up, tb_down)) = rayon::join(
        || rayon::join(|| run(6.0, true), || run(6.0, false)),
        || rayon::join(|| run(8.0, true), || run(8.0, false)),
    );
    let col =
        |ms: &[CycleMeasures], g: fn(&CycleMeasures) -> f64| ms.iter().map(g).collect::<Vec<f64>>();
    let mut pa = Panel::new("(a) SW (10, 6): max / min α_D", "f_γ*", "α_D");
    let mut pb = Panel::new("(b) SW (10, 6): peak-to-peak θ", "f_γ*", "Δθ/π");
    let mut pc = Panel::new("(c) TB (10, 8): max / min α_D", "f_γ*", "α_D");
    // the paper's inset of (c), as a panel of its own (log y: the half-turn steps show at
    // both ends, from ~50 pi at f = 0.005 to below pi)
    let mut pci = Panel::new("(c, inset) TB (10, 8): peak-to-peak θ", "f_γ*", "Δθ/π");
    for p in [&mut pa, &mut pb, &mut pc, &mut pci] {
        p.log_x = true;
    }
    pci.log_y = true;
    pa = pa
        .with(
            Series::line(
                "increasing f, max",
                freqs.clone(),
                col(&sw_up, |m| m.alpha_max),
            )
            .color(1),
        )
        .with(
            Series::line(
                "increasing f, min",
                freqs.clone(),
                col(&sw_up, |m| m.alpha_min),
            )
            .color(1),
        )
        .with(
            Series::dashed(
                "decreasing f, max",
                freqs.clone(),
                col(&sw_down, |m| m.alpha_max),
            )
            .color(0),
        )
        .with(
            Series::dashed(
                "decreasing f, min",
                freqs.clone(),
                col(&sw_down, |m| m.alpha_min),
            )
            .color(0),
        );
    pb = pb
        .with(Series::line("increasing f", freqs.clone(), col(&sw_up, |m| m.theta_ptp)).color(1))
        .with(
            Series::dashed(
                "decreasing f",
                freqs.clone(),
                col(&sw_down, |m| m.theta_ptp),
            )
            .color(0),
        );
    pc = pc
        .with(Series::line("max α_D", freqs.clone(), col(&tb_up, |m| m.alpha_max)).color(1))
        .with(Series::line("min α_D", freqs.clone(), col(&tb_up, |m| m.alpha_min)).color(0));
    // increasing f as a line, decreasing f as points on top of it: where the sweeps agree
    // the points sit on the line, where they differ both show
    pci = pci
        .with(Series::line("increasing f", freqs.clone(), col(&tb_up, |m| m.theta_ptp)).color(1))
        .with(
            Series::points(
                "decreasing f",
                freqs.clone(),
                col(&tb_down, |m| m.theta_ptp),
            )
            .color(0),
        );
    let differ = sw_up
        .iter()
        .zip(&sw_down)
        .filter(|(a, b)| {
            (a.theta_ptp - b.theta_ptp).abs() > 0.05 || (a.alpha_max - b.alpha_max).abs() > 0.005
        })
        .count();
    let tb_steps = tb_up
        .windows(2)
        .filter(|w| {
            w[0].theta_ptp.is_finite()
                && w[1].theta_ptp.is_finite()
                && w[1].theta_ptp < w[0].theta_ptp - 0.5
        })
        .count();
    let claims = vec![
        Claim::new(
            "Sec. V / Fig. 8a-b: SW at (10,6): increasing and decreasing f trap different cycles (hysteresis)",
            "different branches",
            format!("{differ} of {} frequencies differ between the sweeps", freqs.len()),
            "gamma_0 = 10, eta = 6, f = 0.005..0.3, continuation sweeps",
            differ > 0,
            "continuation from the previous frequency's attractor; differ = |dtheta_ptp| > 0.05 or |dalpha_max| > 0.005",
        ),
        Claim::new(
            "Sec. V / Fig. 8c: TB at (10,8): rotation amplitude decreases stepwise with f",
            "stepwise decrease",
            format!("{tb_steps} downward steps of > 0.5 pi in theta peak-to-peak"),
            "gamma_0 = 10, eta = 8",
            tb_steps >= 1,
            "increasing-f sweep",
        ),
    ];
    (Figure::new("fig8", "Fig. 8: frequency response of SW (10, 6) and TB (10, 8) cycles. (a), (b): increasing f (solid, red) and decreasing f (dashed, blue) sweeps; (c): max (red) and min (blue) of alpha_D on the increasing sweep; (c, inset): peak-to-peak theta, increasing f (red line) and decreasing f (blue points), log scale. Gaps: frequencies where a sweep's cycle did not converge or its trajectory failed", 2).with(pa).with(pb).with(pc).with(pci), claims)
}

pub(super) fn fig9(tick: &(dyn Fn() + Sync)) -> FigureOutput {
    let method = default_method();
    let mut panels = Vec::new();
    let mut claims = Vec::new();
    for &f in &[0.01, 0.02] {
        let m = model(6.0, 0.0, 10.0, f);
        let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
        // 48 angles: the second SW cycle at f = 0.01 has a basin of ~4% of the initial angles
        // (two of 48), which a coarser grid misses
        let init: Vec<(f64, [f64; 2])> = initial_angles(48)
            .into_iter()
            .map(|x| (x, [0.325, x * PI]))
            .collect();
        let mut opts = AttractorOptions::default();
        opts.convergence.max_periods = 3000;
        let t = find_attractors(&map, &m.shear, &init, &opts, tick);
        let mut pa = Panel::new(format!("α_D, SW (10, 6), f_γ* = {f}"), "t f_γ", "α_D");
        let mut pt = Panel::new(format!("θ, f_γ* = {f}"), "t f_γ", "θ/π");
        for (k, a) in t.attractors.iter().take(3).enumerate() {
            if let Ok(d) = map.dense([a.alpha, a.theta_over_pi * PI], a.period.max(1), 1000) {
                let tf: Vec<f64> = d.t().iter().map(|x| x * f).collect();
                let class = serde_json::to_value(a.class)
                    .ok()
                    .and_then(|v| v.as_str().map(String::from))
                    .unwrap_or_default();
                let l = format!("cycle {} ({class}, period {})", k + 1, a.period);
                let (sa, st) = if k == 0 {
                    (
                        Series::line(l.clone(), tf.clone(), d.alpha().to_vec()),
                        Series::line(l, tf, d.theta().iter().map(|th| th / PI).collect()),
                    )
                } else {
                    (
                        Series::dashed(l.clone(), tf.clone(), d.alpha().to_vec()),
                        Series::dashed(l, tf, d.theta().iter().map(|th| th / PI).collect()),
                    )
                };
                pa = pa.with(sa.color(1 - k.min(1) + 2 * (k / 2)));
                pt = pt.with(st.color(1 - k.min(1) + 2 * (k / 2)));
            }
        }
        if f == 0.01 {
            claims.push(Claim::new(
                "Fig. 9a-c: two coexisting limit cycles in the SW phase at (10, 6), f = 0.01",
                "2",
                format!(
                    "{} (basins {}; unconverged {}, failed {:?})",
                    t.attractors.len(),
                    t.attractors
                        .iter()
                        .map(|a| fx(a.basin_fraction, 3))
                        .collect::<Vec<_>>()
                        .join(", "),
                    t.unconverged,
                    t.failed
                ),
                "gamma_0 = 10, eta = 6, f = 0.01, 48 initial angles at alpha = 0.325",
                t.attractors.len() == 2,
                "attractor search, cap 3000 periods",
            ));
        }
        panels.push(pa);
        panels.push(pt);
    }
    let mut fig = Figure::new(
        "fig9",
        "Fig. 9: SW-based limit cycles at (10, 6), f = 0.01 (top) and 0.02 (bottom)",
        2,
    );
    for p in panels {
        fig = fig.with(p);
    }
    (fig, claims)
}
