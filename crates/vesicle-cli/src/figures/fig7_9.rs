//! Figs. 7-9: TB- and SW-based cycles at gamma_0 = 10: time evolutions (Figs. 7, 9) and the
//! frequency response with increasing and decreasing f (hysteresis, Fig. 8).

use super::{fx, model, rest_starts, trace, Claim, FigureOutput};
use std::f64::consts::PI;
use vesicle_ks::analysis::attractors::{find_attractors, AttractorOptions, ConvergenceOptions};
use vesicle_ks::analysis::bifurcation::{cycle_options, follow_cycle};
use vesicle_ks::analysis::continuation::{BifurcationKind, ContinuationOptions, Event};
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::fixed_points::{newton, NewtonOptions};
use vesicle_ks::analysis::fold::alpha_bounds;
use vesicle_ks::analysis::response::{
    log_frequencies, sweep, CycleMeasures, MeasureStatus, Window,
};
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::integrate::Integrator;
use vesicle_plot::{Figure, Panel, Series};

pub(super) fn fig7() -> FigureOutput {
    let mut pa = Panel::new("(a) α_D, TB phase (γ̇_0*, η_in*) = (10, 8)", "t f_γ", "α_D");
    let mut pt = Panel::new("(b) θ", "t f_γ", "θ/π");
    // per f: (period, max |alpha(t + T/2) - alpha(t)|, distance of the mirror image's
    // stroboscopic point from the cycle's)
    let mut sym: Vec<(f64, (usize, f64, f64))> = Vec::new();
    for (k, &f) in [0.01, 0.021].iter().enumerate() {
        if let Some(c) = trace(&model(8.0, 0.0, 10.0, f), [0.325, 0.0], 1, 1000) {
            sym.push((f, half_period_asymmetry(&c, 1000)));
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
        vec![asymmetry_claim(&sym, &search_asymmetric(0.021))],
    )
}

/// The attractors at (10, 8) and `f` from 16 initial angles (alpha 0.325), each with its
/// [`half_period_asymmetry`] over its period (attractors whose sampling fails are left out).
fn search_asymmetric(f: f64) -> Vec<(usize, f64, f64)> {
    let m = model(8.0, 0.0, 10.0, f);
    let method = default_method();
    let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
    let init = rest_starts(16);
    let mut opts = AttractorOptions::default();
    opts.convergence.max_periods = 3000;
    let t = find_attractors(&map, &m.shear, &init, &opts, &|| {});
    t.attractors
        .iter()
        .filter_map(|a| {
            let d = map
                .dense([a.alpha, a.theta_over_pi * PI], a.period.max(1), 1000)
                .ok()?;
            let c = super::CycleTrace {
                tf: d.t().iter().map(|x| x * f).collect(),
                alpha: d.alpha().to_vec(),
                theta: d.theta().iter().map(|th| th / PI).collect(),
            };
            Some(half_period_asymmetry(&c, 1000))
        })
        .collect()
}

/// The half-period symmetry of a traced cycle (`spp` samples per period, its first sample a
/// stroboscopic point): `(period, max |alpha(t + T/2) - alpha(t)|, d)`, with `d` the
/// distance (max norm, theta/pi mod 1) from the mirror image's stroboscopic point
/// `(alpha(T/2), -theta(T/2))` to the nearest stroboscopic point of the cycle. The mirror
/// `(alpha, theta, t) -> (alpha, -theta, t + T/2)` maps solutions onto solutions at zero mean
/// shear, so an asymmetric attracting cycle has a distinct attracting partner: `d > 0` means
/// two coexisting cycles.
fn half_period_asymmetry(c: &super::CycleTrace, spp: usize) -> (usize, f64, f64) {
    let h = spp / 2;
    let n = c.alpha.len().saturating_sub(h);
    let da = (0..n)
        .map(|i| (c.alpha[i + h] - c.alpha[i]).abs())
        .fold(0.0f64, f64::max);
    let period = (c.alpha.len().saturating_sub(1) / spp).max(1);
    let mirror = (c.alpha[h], -c.theta[h]);
    let d = (0..period)
        .map(|k| {
            let i = k * spp;
            let dt = mirror.1 - c.theta[i];
            (mirror.0 - c.alpha[i]).abs().max((dt - dt.round()).abs())
        })
        .fold(f64::INFINITY, f64::min);
    (period, da, d)
}

/// Sec. IV: TB-based cycles are typically symmetric, but asymmetric ones (the dashed lines of
/// Fig. 7) and two coexisting cycles occur even at low f.
fn asymmetry_claim(sym: &[(f64, (usize, f64, f64))], search: &[(usize, f64, f64)]) -> Claim {
    let asymmetric = search.iter().filter(|a| a.1 > 1e-3).count();
    let text = sym
        .iter()
        .map(|(f, (p, da, d))| {
            format!("f = {f}: period {p}, max |alpha(t + T/2) - alpha(t)| {da:.1e}, mirror cycle {d:.1e} away")
        })
        .collect::<Vec<_>>()
        .join("; ")
        + &format!(
            ". Attractor search at f = 0.021 (16 angles): {} attractors, {asymmetric} asymmetric ({})",
            search.len(),
            search
                .iter()
                .map(|(p, da, d)| format!("period {p}: {da:.1e}, mirror {d:.1e} away"))
                .collect::<Vec<_>>()
                .join("; ")
        );
    // 1e-6: the symmetric cycle's start is converged to 1e-7 (plus the integrator's 1e-10),
    // as in the Fig. 5b-c symmetry row; 1e-3: far above that, a visible asymmetry
    let agree = sym.len() == 2 && sym[0].1 .1 < 1e-6 && (sym[1].1 .1 > 1e-3 || asymmetric > 0);
    Claim::new(
        "Sec. IV / Fig. 7: TB-based cycles are typically symmetric, but asymmetric cycles (dashed, f = 0.021) and two coexisting cycles occur even at low f",
        "f = 0.01 symmetric; f = 0.021 asymmetric; two cycles",
        text,
        "gamma_0 = 10, eta = 8, cycles from (0.325, 0)",
        agree,
        "the cycles of Fig. 7 sampled at 1000 points per period; the mirror (alpha, theta, t) -> (alpha, -theta, t + T/2) maps solutions onto solutions at gamma_m = 0, so an asymmetric attracting cycle has a distinct attracting mirror partner (two coexisting cycles); agree = the f = 0.01 cycle symmetric to 1e-6 (the start's convergence 1e-7 plus the integrator's error) and an asymmetric cycle (max |d alpha| > 1e-3) at f = 0.021, from (0.325, 0) or among the attractors of the search",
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
        .filter(|(a, b)| sweeps_differ(a, b))
        .count();
    let tb_steps = tb_up
        .windows(2)
        .filter(|w| {
            w[0].theta_ptp.is_finite()
                && w[1].theta_ptp.is_finite()
                && w[1].theta_ptp < w[0].theta_ptp - 0.5
        })
        .count();
    let mut claims = vec![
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
    claims.push(sw_peaks_claim(&freqs, &sw_up, &sw_down));
    claims.push(tb_regions_claim(&freqs, &tb_up, &tb_down));
    claims.push(sw_transitions_claim(&freqs, &sw_up, &sw_down, &method));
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
        let init = rest_starts(48);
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
        // Figs. 9a-c (f = 0.01) and 9d (f = 0.02) each show two coexisting cycles
        let panel_names = if f == 0.01 { "9a-c" } else { "9d" };
        claims.push(Claim::new(
            &format!("Fig. {panel_names}: two coexisting limit cycles in the SW phase at (10, 6), f = {f}"),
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
            &format!("gamma_0 = 10, eta = 6, f = {f}, 48 initial angles at alpha = 0.325"),
            t.attractors.len() == 2,
            "attractor search, cap 3000 periods",
        ));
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

/// Two sweeps' cycles at one frequency are different cycles: `|d theta_ptp| > 0.05` (theta/pi)
/// or `|d alpha_max| > 0.005`, far above the measuring error of a converged cycle (1e-7).
fn sweeps_differ(a: &CycleMeasures, b: &CycleMeasures) -> bool {
    (a.theta_ptp - b.theta_ptp).abs() > 0.05 || (a.alpha_max - b.alpha_max).abs() > 0.005
}

/// The local maxima of a sweep's peak-to-peak theta that stand out from both neighbours by
/// more than 0.1 (theta/pi; a tenth of a half-turn, a clearly visible peak in Fig. 8b):
/// their indices.
fn prominent_peaks(ms: &[CycleMeasures]) -> Vec<usize> {
    (1..ms.len().saturating_sub(1))
        .filter(|&i| {
            let (a, b, c) = (ms[i - 1].theta_ptp, ms[i].theta_ptp, ms[i + 1].theta_ptp);
            a.is_finite() && b.is_finite() && c.is_finite() && b > a + 0.1 && b > c + 0.1
        })
        .collect()
}

/// Sec. V: the peaks of Fig. 8b are TB rotations coexisting with the SW oscillation.
fn sw_peaks_claim(freqs: &[f64], up: &[CycleMeasures], down: &[CycleMeasures]) -> Claim {
    use vesicle_ks::analysis::attractors::CycleClass;
    // (f, sweep, class, other sweep's class, ptp, other sweep's ptp, the two cycles differ)
    type Peak<'a> = (
        f64,
        &'a str,
        Option<CycleClass>,
        Option<CycleClass>,
        f64,
        f64,
        bool,
    );
    let mut peaks: Vec<Peak> = Vec::new();
    for (name, this, other) in [("increasing", up, down), ("decreasing", down, up)] {
        for i in prominent_peaks(this) {
            peaks.push((
                freqs[i],
                name,
                this[i].class,
                other[i].class,
                this[i].theta_ptp,
                other[i].theta_ptp,
                sweeps_differ(&this[i], &other[i]),
            ));
        }
    }
    peaks.sort_by(|a, b| a.0.total_cmp(&b.0));
    // a TB rotation: theta swings through at least a half-turn (pi); the SW oscillation
    // swings less (the classes of classify_cycle do not tell them apart here: a small swing
    // that falls while the shear is positive is labelled TB-based too, so both are listed)
    let tb = peaks.iter().filter(|p| p.4 >= 1.0).count();
    let coexist = peaks
        .iter()
        .filter(|p| p.4 >= 1.0 && p.5 < 1.0 && p.6)
        .count();
    let name = |c: Option<CycleClass>| {
        c.and_then(|c| serde_json::to_value(c).ok())
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_else(|| "none".into())
    };
    Claim::new(
        "Sec. V / Fig. 8b: the peaks of the SW peak-to-peak theta are TB rotations, which coexist with the SW oscillation",
        "peaks = TB, coexisting with SW",
        format!(
            "{} peaks, {tb} TB rotations (swing >= pi), {coexist} with a different, non-rotating cycle on the other sweep at the same f",
            peaks.len()
        ),
        "gamma_0 = 10, eta = 6, the sweeps of Fig. 8a-b",
        !peaks.is_empty() && tb == peaks.len() && coexist >= 1,
        format!(
            "peaks = local maxima of a sweep's peak-to-peak theta/pi more than 0.1 above both neighbours; TB rotation = a swing of at least pi; per peak the peak-to-peak theta/pi and class (classify_cycle) of this sweep's / the other sweep's cycle at the same f: {}. agree = every peak a TB rotation and at least one with a different cycle swinging less than pi (the SW oscillation) on the other sweep (the sweeps show a coexisting cycle only where the other sweep was trapped in it; elsewhere they neither show nor exclude one)",
            peaks
                .iter()
                .map(|p| format!("f = {} ({}): ptp {} / {}, {} / {}", fx(p.0, 4), p.1, fx(p.4, 2), fx(p.5, 2), name(p.2), name(p.3)))
                .collect::<Vec<_>>()
                .join("; ")
        ),
    )
}

/// Sec. IV: at (10, 8) narrow regions of two limit cycles repeatedly appear at f <~ 0.1 (the
/// increasing and decreasing sweeps trap different cycles there).
fn tb_regions_claim(freqs: &[f64], up: &[CycleMeasures], down: &[CycleMeasures]) -> Claim {
    // runs of consecutive grid frequencies where the sweeps differ (as in the SW row)
    let differ: Vec<bool> = up
        .iter()
        .zip(down)
        .map(|(a, b)| sweeps_differ(a, b))
        .collect();
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for (i, &d) in differ.iter().enumerate() {
        if d {
            if runs.last().is_some_and(|r| r.1 + 1 == i) {
                if let Some(r) = runs.last_mut() {
                    r.1 = i;
                }
            } else {
                runs.push((i, i));
            }
        }
    }
    let low: Vec<&(usize, usize)> = runs.iter().filter(|r| freqs[r.1] <= 0.1).collect();
    let widest = low.iter().map(|r| r.1 - r.0 + 1).max().unwrap_or(0);
    let step = (freqs[freqs.len() - 1] / freqs[0]).ln() / (freqs.len() - 1) as f64;
    Claim::new(
        "Sec. IV / Fig. 8c: at (10, 8) narrow regions of two limit cycles repeatedly appear at f <~ 0.1",
        "repeated narrow regions at f <~ 0.1",
        format!(
            "{} separate regions at f <= 0.1 (widest {widest} grid points), {} above",
            low.len(),
            runs.len() - low.len()
        ),
        "gamma_0 = 10, eta = 8, the sweeps of Fig. 8c (80 log-spaced f, 0.005..0.3)",
        low.len() >= 2 && widest <= 3,
        format!(
            "regions = runs of consecutive grid frequencies where the increasing and decreasing sweeps differ (|d theta_ptp| > 0.05 or |d alpha_max| > 0.005): {}. Grid step {:.1}% in f. agree = at least two separate regions at f <= 0.1, none wider than 3 grid points (~{:.0}% in f)",
            runs.iter()
                .map(|r| format!("{}..{}", fx(freqs[r.0], 4), fx(freqs[r.1], 4)))
                .collect::<Vec<_>>()
                .join(", "),
            100.0 * (step.exp() - 1.0),
            100.0 * ((3.0 * step).exp() - 1.0)
        ),
    )
}

/// What following one sweep's cycle over one grid step found.
enum StepEnd {
    /// The sweep's cycle there is not a converged period-1 cycle, or Newton did not refine it
    /// into a stable fixed point of `P` (the reason).
    Skipped(&'static str),
    /// It stays an attractor over the whole step.
    Stable,
    /// It stops being an attractor at `f` by an event of this type.
    Ends(f64, &'static str),
}

/// Sec. V, at (10, 6): "the domains of multiple limit cycles ... appear or disappear via
/// saddle-node and Hopf bifurcations". A sweep of Fig. 8a-b stays on its cycle until that cycle
/// stops being an attractor, so every domain edge a sweep crosses is the end of the cycle it
/// was on. Each converged period-1 cycle of both sweeps is refined by Newton and followed over
/// one grid step in the sweep's direction ([`follow_cycle`], stopping at the first
/// destabilising event), which locates the end between grid points and gives its type. Under
/// the stroboscopic map a saddle-node of cycles is a fold (a multiplier through +1) and the
/// Hopf bifurcation of a cycle is a Neimark-Sacker bifurcation (a complex pair through the
/// unit circle, where the quasi-periodic oscillation is born).
fn sw_transitions_claim<I: Integrator + Sync>(
    freqs: &[f64],
    up: &[CycleMeasures],
    down: &[CycleMeasures],
    method: &I,
) -> Claim {
    use rayon::prelude::*;
    let opts = ContinuationOptions {
        stop_when_destabilised: true,
        ..cycle_options()
    };
    let family = |f: f64| model(6.0, 0.0, 10.0, f);
    // (sweep, its cycle at the step's start, start f, end f)
    let mut steps: Vec<(&str, &CycleMeasures, f64, f64)> = Vec::new();
    for i in 0..freqs.len().saturating_sub(1) {
        steps.push(("increasing", &up[i], freqs[i], freqs[i + 1]));
        steps.push(("decreasing", &down[i + 1], freqs[i + 1], freqs[i]));
    }
    let ends: Vec<StepEnd> = steps
        .par_iter()
        .map(|&(_, m, fa, fb)| {
            if !matches!(m.status, MeasureStatus::Ok) || m.period != 1 || m.state.len() != 2 {
                return StepEnd::Skipped("not a converged period-1 cycle");
            }
            let at = family(fa);
            let Ok(map) = StroboscopicMap::new(&at, method) else {
                return StepEnd::Skipped("no map");
            };
            let y = [m.state[0], m.state[1]];
            let fp = match newton(
                &map,
                y,
                Some(m.winding),
                alpha_bounds(),
                &NewtonOptions::default(),
            ) {
                Ok(p) if p.stable => p,
                Ok(_) => return StepEnd::Skipped("Newton found an unstable point"),
                Err(_) => return StepEnd::Skipped("Newton did not converge"),
            };
            let branch = follow_cycle(&family, method, &fp, 1, (fa, fb), &opts);
            // the last continuation step may cross the step's end and locate an event just
            // beyond it: that event belongs to the next grid step (whose own continuation
            // locates it), so it is not counted twice
            let (lo, hi) = (fa.min(fb), fa.max(fb));
            match branch.first_destabilising() {
                Some(e) if (lo..=hi).contains(&e.parameter()) => {
                    // event_kind calls both "pitchfork"; here they are counted apart
                    let kind = match e {
                        Event::Bifurcation(b) if b.kind == BifurcationKind::BranchPoint => {
                            "branch point"
                        }
                        _ => super::event_kind(e),
                    };
                    StepEnd::Ends(e.parameter(), kind)
                }
                _ => StepEnd::Stable,
            }
        })
        .collect();
    let mut located: Vec<String> = Vec::new();
    let (mut folds, mut hopf, mut pitchforks, mut branch_points, mut doublings) = (0, 0, 0, 0, 0);
    let (mut other, mut stable) = (0, 0);
    let mut skipped: std::collections::BTreeMap<&str, usize> = Default::default();
    for ((sweep, ..), end) in steps.iter().zip(&ends) {
        match end {
            StepEnd::Skipped(why) => *skipped.entry(why).or_default() += 1,
            StepEnd::Stable => stable += 1,
            StepEnd::Ends(f, kind) => {
                match *kind {
                    "fold" => folds += 1,
                    "Neimark-Sacker" => hopf += 1,
                    "pitchfork" => pitchforks += 1,
                    "branch point" => branch_points += 1,
                    "period doubling" => doublings += 1,
                    _ => other += 1,
                }
                located.push(format!("f = {} ({sweep} sweep): {kind}", fx(*f, 5)));
            }
        }
    }
    Claim::new(
        "Sec. V / Fig. 4c: at (10, 6) the domains of multiple limit cycles appear or disappear via saddle-node and Hopf bifurcations",
        "saddle-node and Hopf",
        format!(
            "{} cycle ends located: {folds} folds (saddle-node), {hopf} Neimark-Sacker (Hopf of the cycle), {pitchforks} symmetry-breaking pitchforks, {branch_points} branch points, {doublings} period doublings, {other} other",
            folds + hopf + pitchforks + branch_points + doublings + other
        ),
        "gamma_0 = 10, eta = 6, the sweeps of Fig. 8a-b (80 log-spaced f, 0.005..0.3)",
        folds > 0 && hopf > 0 && pitchforks + branch_points + doublings + other == 0,
        format!(
            "every converged period-1 cycle of both sweeps, refined by Newton, followed over one grid step in the sweep's direction by pseudo-arclength continuation in ln f to its first destabilising event (type from the multipliers of P, or of Q for a symmetric cycle). Ends: {}. {stable} steps stay stable; skipped: {}. agree = at least one fold and one Neimark-Sacker, and no end of another type (a symmetry-breaking pitchfork: a multiplier of Q through -1; a branch point: a multiplier of P through +1 where the branch does not turn). Read by the multipliers of P alone, both are a multiplier through +1 like a saddle-node, so that reading counts {} saddle-nodes, {hopf} Hopf and {doublings} period doublings (a multiplier through -1), which neither reading calls a saddle-node or Hopf bifurcation",
            if located.is_empty() { "none".to_string() } else { located.join("; ") },
            skipped.iter().map(|(k, v)| format!("{v} ({k})")).collect::<Vec<_>>().join(", "),
            folds + pitchforks + branch_points
        ),
    )
}
