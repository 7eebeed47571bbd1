//! Fig. 6: frequency response of the TT-based cycle at eta_in = 1 (gamma_0 = 1 and 10),
//! over the half period `0 <= t <= 0.5/f` (the cycle repeats with theta -> -theta).

use super::{fx, model, Claim, FigureOutput};
use vesicle_ks::analysis::attractors::ConvergenceOptions;
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::response::{log_frequencies, sweep, MeasureStatus, Window};
use vesicle_plot::{Figure, Panel, Series};

pub(super) fn fig6(tick: &(dyn Fn() + Sync)) -> FigureOutput {
    let freqs = log_frequencies(0.002, 1.0, 28);
    let method = default_method();
    // at high f the TT-based cycle attracts slowly (leading multiplier near 1): at gamma_0 = 1,
    // f = 1 the samples need ~10^4 periods to settle to the convergence tolerance
    let conv = ConvergenceOptions {
        max_periods: 20000,
        ..ConvergenceOptions::default()
    };
    let mut pa = Panel::new("(a) max and min of α_D, η_in* = 1", "f_γ*", "α_D");
    let mut pb = Panel::new("(b) max of θ", "f_γ*", "θ_max/π");
    let mut pc = Panel::new("(c) time of max / min of α_D", "f_γ*", "t f_γ");
    for p in [&mut pa, &mut pb, &mut pc] {
        p.log_x = true;
    }
    let mut claims = Vec::new();
    for (k, &g0) in [1.0, 10.0].iter().enumerate() {
        let ms = sweep(
            &|f| model(1.0, 0.0, g0, f),
            &method,
            &freqs,
            [0.325, 0.0],
            false,
            &conv,
            400,
            Window::FirstHalf,
            tick,
        );
        let col = |g: &dyn Fn(&vesicle_ks::analysis::response::CycleMeasures) -> f64| {
            ms.iter().map(g).collect::<Vec<f64>>()
        };
        let label = format!("γ̇_0* = {g0}");
        let mk = |l: String, y: Vec<f64>| {
            if k == 0 {
                Series::dashed(l, freqs.clone(), y)
            } else {
                Series::line(l, freqs.clone(), y)
            }
        };
        pa = pa
            .with(mk(format!("{label} max"), col(&|m| m.alpha_max)).color(2 * k))
            .with(mk(format!("{label} min"), col(&|m| m.alpha_min)).color(2 * k + 1));
        pb = pb.with(mk(label.clone(), col(&|m| m.theta_max)).color(2 * k));
        pc = pc
            .with(mk(format!("{label} t(α max)"), col(&|m| m.t_alpha_max)).color(2 * k))
            .with(mk(format!("{label} t(α min)"), col(&|m| m.t_alpha_min)).color(2 * k + 1));
        let (lo, hi) = (&ms[0], &ms[ms.len() - 1]);
        claims.push(Claim::new(
            "Sec. IV: low f, alpha max/min at t = 0.25/f and 0; high f, delayed towards 0.5/f and 0.25/f",
            "0.25, 0 -> 0.5, 0.25",
            format!("f = {:.4}: {}, {}; f = {:.4}: {}, {}", lo.f, fx(lo.t_alpha_max, 3), fx(lo.t_alpha_min, 3), hi.f, fx(hi.t_alpha_max, 3), fx(hi.t_alpha_min, 3)),
            &format!("gamma_0 = {g0}, eta = 1, TT-based cycle from (0.325, 0)"),
            (lo.t_alpha_max - 0.25).abs() < 0.05 && lo.t_alpha_min.min(0.5 - lo.t_alpha_min) < 0.05 && (hi.t_alpha_max - 0.5).abs() < 0.07 && (hi.t_alpha_min - 0.25).abs() < 0.07,
            "extrema on 400 samples per period with parabolic refinement, window 0 <= t f <= 0.5",
        ));
        // amplitudes above f ~ 0.1: peak-to-peak alpha and theta_max over the half period at
        // the grid points from f = 0.1 up, against their value at f = 0.1
        let above: Vec<&vesicle_ks::analysis::response::CycleMeasures> = ms
            .iter()
            .filter(|m| m.f >= 0.1 * (1.0 - 1e-9) && m.status == MeasureStatus::Ok)
            .collect();
        let amp_a = |m: &vesicle_ks::analysis::response::CycleMeasures| m.alpha_max - m.alpha_min;
        let amp_t = |m: &vesicle_ks::analysis::response::CycleMeasures| m.theta_max;
        let below: Vec<&vesicle_ks::analysis::response::CycleMeasures> = ms
            .iter()
            .filter(|m| m.f <= 0.01 * (1.0 + 1e-9) && m.status == MeasureStatus::Ok)
            .collect();
        if let (Some(first), Some(last), Some(low)) = (above.first(), above.last(), below.last()) {
            let falls = above
                .windows(2)
                .all(|w| amp_a(w[1]) <= amp_a(w[0]) + 1e-6 && amp_t(w[1]) <= amp_t(w[0]) + 1e-6);
            let (ra, rt) = (amp_a(last) / amp_a(first), amp_t(last) / amp_t(first));
            let (la, lt) = (amp_a(first) / amp_a(low), amp_t(first) / amp_t(low));
            claims.push(Claim::new(
                "Sec. IV: the amplitudes of alpha and theta drop rapidly with increasing f at f >~ 0.1",
                "rapid decrease at f >~ 0.1",
                format!(
                    "f = {} -> {}: alpha peak-to-peak x {}, theta_max x {}; from f = {} to {}: x {}, x {}",
                    fx(first.f, 3), fx(last.f, 3), fx(ra, 3), fx(rt, 3), fx(low.f, 4), fx(first.f, 3), fx(la, 3), fx(lt, 3)
                ),
                &format!("gamma_0 = {g0}, eta = 1, TT-based cycle"),
                falls && ra < 0.5 && rt < 0.5,
                "the cycles of panels (a)-(b); agree = both amplitudes non-increasing (within 1e-6) on the grid from f = 0.1 up and below half their f = 0.1 value at the top of the grid (the factors over the decade below f = 0.1 show the contrast)",
            ));
        }
        let tmax_ok = ms
            .iter()
            .filter(|m| m.status == MeasureStatus::Ok)
            .all(|m| (m.t_theta_max - 0.5).abs() < 0.01 && m.t_theta_min < 0.01);
        claims.push(Claim::new(
            "Sec. IV: theta always has its max at t = 0.5/f and its min at t = 0",
            "0.5, 0",
            format!("all f: {}", if tmax_ok { "yes" } else { "no" }),
            &format!("gamma_0 = {g0}, eta = 1"),
            tmax_ok,
            "times of the theta extrema over the half period (tolerance 0.01 period)",
        ));
    }
    (Figure::new("fig6", "Fig. 6: TT-based cycle at eta_in = 1 vs frequency (dashed gamma_0 = 1, solid gamma_0 = 10)", 3).with(pa).with(pb).with(pc), claims)
}
