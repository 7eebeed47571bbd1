//! Figs. 12 and 13 (Sec. VII): angular distributions of a fixed-shape vesicle with thermal
//! noise in oscillatory shear (`gamma_m = 0`, `gamma_0 = 1`): the rigid KS vesicle
//! (V* = 0.9, eta_in = 1, B = 1.70) and Jeffery's solid ellipsoid (B = f0 f1 = 0.588).
//!
//! Distributions and widths come from the Fokker–Planck solver
//! ([`vesicle_ks::analysis::fokker_planck`]; no sampling noise); ensembles of stochastic Heun paths
//! check them at a few points, and each check is a [`Claim`] (agreement within three standard
//! errors of the ensemble width). The paper's qualitative statements of Sec. VII are claims
//! too, each with the numbers behind it.

use super::{fx, Claim, FigureOutput};
use rayon::prelude::*;
use std::f64::consts::PI;
use vesicle_ks::analysis::distribution::{self, Distribution};
use vesicle_ks::analysis::ensemble::{self, EnsembleConfig, InitialDistribution};
use vesicle_ks::analysis::fokker_planck::{FokkerPlanck, FpState};
use vesicle_ks::integrate::rk4::Rk4;
use vesicle_ks::integrate::sde::{AdditiveNoise, SdeMethod};
use vesicle_ks::integrate::Integrator;
use vesicle_ks::model::{FixedShape, PaperFitV09, ShearProtocol, Viscosities};
use vesicle_plot::{Figure, Panel, Series};

/// A failure of one of the solvers, as a message naming the point.
type Fallible<T> = Result<T, String>;

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Rigid,
    Jeffery,
}

fn model(kind: Kind, shear: ShearProtocol) -> FixedShape {
    match kind {
        Kind::Rigid => FixedShape::rigid(
            &PaperFitV09,
            Viscosities {
                eta_in: 1.0,
                eta_mb: 0.0,
            },
            shear,
        ),
        Kind::Jeffery => FixedShape::jeffery(&PaperFitV09, shear),
    }
}

/// `gamma_0 = 1` oscillatory shear at `f`, or steady shear `gamma = 1` when `f = 0`.
fn shear(f: f64) -> ShearProtocol {
    if f > 0.0 {
        ShearProtocol::oscillatory(1.0, f)
    } else {
        ShearProtocol::steady(1.0)
    }
}

/// The periodic state at `t = n/f` (the stationary state for steady shear), with the number
/// of Fourier modes chosen and checked by [`FokkerPlanck::with_converged_modes`] (change of
/// the density below `1e-8` when the modes are doubled, at most 3000 periods).
fn periodic(kind: Kind, peclet: f64, f: f64) -> Fallible<(FokkerPlanck, FpState)> {
    let (fp, state, _, _) = FokkerPlanck::with_converged_modes(
        &model(kind, shear(f)),
        1.0 / peclet,
        peclet,
        1e-8,
        3000,
    )
    .map_err(|e| format!("Fokker-Planck at chi = {peclet}, f = {f}: {e}"))?;
    Ok((fp, state))
}

/// The periodic distribution at `t = n/f` and at `t = (n + 1/2)/f`.
fn both_phases(kind: Kind, peclet: f64, f: f64) -> Fallible<[Distribution; 2]> {
    let (fp, s) = periodic(kind, peclet, f)?;
    let mut half = s.clone();
    fp.advance(&mut half, &[0.5 / f], |_, _| {})
        .map_err(|e| format!("Fokker-Planck at chi = {peclet}, f = {f}: {e}"))?;
    Ok([
        distribution::from_fourier(&s, 200),
        distribution::from_fourier(&half, 200),
    ])
}

fn curve(d: &Distribution) -> (Vec<f64>, Vec<f64>) {
    (
        d.histogram.theta_over_pi.clone(),
        d.histogram.density.clone(),
    )
}

/// Deterministic theta(t) over two periods from ten starts, RK4 at `dt = 1e-3`.
fn deterministic_panel(kind: Kind, f: f64) -> Fallible<Panel> {
    let m = model(kind, ShearProtocol::oscillatory(1.0, f));
    let times: Vec<f64> = (1..=400).map(|i| i as f64 * 2.0 / f / 400.0).collect();
    let mut panel = Panel::new(format!("(a) no noise, f = {f}"), "t f", "θ/π");
    for (i, start) in [
        -0.45, -0.35, -0.25, -0.15, -0.05, 0.05, 0.15, 0.25, 0.35, 0.45,
    ]
    .iter()
    .enumerate()
    {
        let sol = Rk4::new(1e-3)
            .integrate(&m, 0.0, [start * PI], &times)
            .map_err(|e| e.to_string())?;
        let mut x = vec![0.0];
        let mut y = vec![*start];
        x.extend(times.iter().map(|t| t * f));
        y.extend(sol.y.iter().map(|s| s[0] / PI));
        panel = panel.with(Series::line("", x, y).color(i % 8));
    }
    Ok(panel)
}

/// The deterministic map from `t = (n + 1/2)/f` to `t = (n + 1)/f` of the rigid vesicle,
/// applied to the angles `lo..hi` (in units of pi): the range of the images (theta/pi).
fn half_period_image(f: f64, lo: f64, hi: f64) -> Fallible<(f64, f64)> {
    let m = model(Kind::Rigid, ShearProtocol::oscillatory(1.0, f));
    let (t0, t1) = (0.5 / f, 1.0 / f);
    let mut range = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..=200 {
        let start = lo + (hi - lo) * i as f64 / 200.0;
        let sol = Rk4::new(1e-3)
            .integrate(&m, t0, [start * PI], &[t1])
            .map_err(|e| e.to_string())?;
        let end = sol.y[0][0] / PI;
        range = (range.0.min(end), range.1.max(end));
    }
    Ok(range)
}

/// The periodic state over half a period: its distributions at t = (n + j/8)/f, j = 0..4.
fn evolution(kind: Kind, peclet: f64, f: f64) -> Fallible<Vec<Distribution>> {
    let (fp, mut state) = periodic(kind, peclet, f)?;
    let stops: Vec<f64> = (1..=4).map(|j| j as f64 / 8.0 / f).collect();
    let mut states = vec![state.clone()];
    fp.advance(&mut state, &stops, |_, s| states.push(s.clone()))
        .map_err(|e| e.to_string())?;
    Ok(states
        .iter()
        .map(|s| distribution::from_fourier(s, 200))
        .collect())
}

/// The panel of [`evolution`]'s distributions.
fn evolution_panel(dists: &[Distribution], peclet: f64, f: f64, title: &str) -> Panel {
    let mut panel =
        Panel::new(format!("{title} χ = {peclet}, f = {f}"), "θ/π", "P(θ/π)").x_range(-0.5, 0.5);
    for (j, d) in dists.iter().enumerate() {
        let (x, y) = curve(d);
        panel = panel.with(Series::line(format!("t f = n + {j}/8"), x, y).color(j));
    }
    panel
}

/// Ensemble histogram points drawn over the Fokker-Planck line of the same distribution, in
/// that line's palette colour: as crosses (two thin strokes), so the line stays visible
/// between and through them; filled circles of the line's colour hid it.
fn ensemble_points(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: usize) -> Series {
    Series::points(label, x, y)
        .color(color)
        .marker(vesicle_plot::Marker::Cross)
}

/// Ensemble of `trajectories` stochastic Heun paths (seed 2010, uniform start) at
/// `t = (periods + phase)/f` for each phase; histograms of 50 bins.
#[allow(clippy::too_many_arguments)]
fn ensemble_at(
    kind: Kind,
    peclet: f64,
    f: f64,
    trajectories: usize,
    periods: u64,
    dt: f64,
    phases: &[f64],
    tick: &(dyn Fn() + Sync),
) -> Fallible<Vec<Distribution>> {
    let problem = AdditiveNoise {
        model: model(kind, ShearProtocol::oscillatory(1.0, f)),
        diffusion: 1.0 / peclet,
    };
    let config = EnsembleConfig {
        trajectories,
        seed: 2010,
        initial: InitialDistribution::Uniform,
        method: SdeMethod::Heun,
        dt,
    };
    let stops: Vec<f64> = phases.iter().map(|p| (periods as f64 + p) / f).collect();
    let ens = ensemble::run(&problem, &config, &stops, &|_| tick())
        .map_err(|e| format!("ensemble at chi = {peclet}, f = {f}: {e}"))?;
    Ok(ens
        .theta
        .iter()
        .map(|th| distribution::from_samples(th, 50))
        .collect())
}

/// The Péclet numbers of the width panels: 10^(-0.5) to 10^top in quarter decades.
fn peclet_grid(quick: bool) -> Vec<f64> {
    let top = if quick { 3.0 } else { 4.0 };
    (0..)
        .map(|i| 10f64.powf(-0.5 + 0.25 * i as f64))
        .take_while(|c| c.log10() <= top + 1e-9)
        .collect()
}

/// Periodic widths at `t = n/f` over the Péclet grid, one curve per frequency (`f = 0`:
/// steady shear), on both cores.
fn widths(
    kind: Kind,
    freqs: &[f64],
    chis: &[f64],
    tick: &(dyn Fn() + Sync),
) -> Fallible<Vec<Vec<f64>>> {
    freqs
        .iter()
        .map(|&f| {
            chis.par_iter()
                .map(|&chi| {
                    let r = periodic(kind, chi, f)
                        .map(|(_, s)| distribution::from_fourier(&s, 100).width);
                    tick();
                    r
                })
                .collect()
        })
        .collect()
}

/// One ensemble check: the Fokker–Planck width within three standard errors of the
/// ensemble's (the ensemble's error is statistical; the FP solution is converged to 1e-8 and
/// the SDE's weak error at these steps is below 1e-3 of the width, tested in tests/noise.rs).
fn check_claim(label: &str, fp: &Distribution, ens: &Distribution, n: usize, dt: f64) -> Claim {
    let dev = (ens.width - fp.width) / ens.width_error;
    Claim::new(
        &format!("Sec. VII (ours): ensemble of stochastic Heun paths vs Fokker-Planck, {label}"),
        "widths from Monte Carlo (stochastic RK2, dt <= 5e-5)",
        format!(
            "FP {:.4}, ensemble {:.4} ± {:.4} ({dev:+.1} σ)",
            fp.width, ens.width, ens.width_error
        ),
        &format!("{label}, {n} paths, dt = {dt}"),
        dev.abs() < 3.0,
        "agree = within 3 standard errors of the ensemble width",
    )
}

fn increasing(x: &[f64]) -> bool {
    x.windows(2).all(|w| w[1] > w[0])
}

fn decreasing(x: &[f64]) -> bool {
    x.windows(2).all(|w| w[1] < w[0])
}

/// The peaks of a density on the periodic grid of `theta/pi` in `[-1/2, 1/2)`: the local
/// maxima (cyclic neighbours) above a tenth of the largest value, as `theta/pi`. A tenth
/// leaves out the ripples of the tail, keeps every peak a reader sees in Fig. 12b.
fn peaks(d: &Distribution) -> Vec<f64> {
    let (x, y) = (&d.histogram.theta_over_pi, &d.histogram.density);
    let n = y.len();
    let top = y.iter().cloned().fold(0.0f64, f64::max);
    (0..n)
        .filter(|&i| {
            let (a, b) = (y[(i + n - 1) % n], y[(i + 1) % n]);
            y[i] > a && y[i] >= b && y[i] > 0.1 * top
        })
        .map(|i| x[i])
        .collect()
}

/// Sec. VII: between t = n/f and (n + 1/2)/f the peak at -theta_0 splits in two (half the
/// vesicles turn to theta_0, half to theta_0 - pi) and they merge into a new peak at theta_0.
fn splitting_claim(evo: &[Distribution], theta0: f64) -> Claim {
    let p: Vec<Vec<f64>> = evo.iter().map(peaks).collect();
    let counts: Vec<usize> = p.iter().map(Vec::len).collect();
    let last = p.len().saturating_sub(1);
    let near = |v: &[f64], x: f64| v.len() == 1 && (v[0] - x).abs() < 0.05;
    let agree = p.len() == 5
        && near(p[0].as_slice(), -theta0)
        && near(p[last].as_slice(), theta0)
        && counts[1..last].contains(&2);
    Claim::new(
        "Sec. VII: between t = n/f and (n+1/2)/f the peak at -theta_0 splits in two, which merge into a new peak at +theta_0",
        "1 peak (-theta_0) -> 2 -> 1 peak (+theta_0)",
        p.iter()
            .enumerate()
            .map(|(j, v)| {
                format!(
                    "t f = n + {j}/8: {} peak(s) at theta/pi {}",
                    v.len(),
                    v.iter().map(|x| fx(*x, 3)).collect::<Vec<_>>().join(", ")
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
        "rigid KS, chi = 100, f = 0.1 (the distributions of Fig. 12b)",
        agree,
        "local maxima of the Fokker-Planck density (200 points, cyclic in theta) above a tenth of its largest value; agree = a single peak within 0.05 of -theta_0 at n/f and of +theta_0 at (n+1/2)/f, and two peaks at one of the intermediate times",
    )
}

/// Sec. VII: over the first half period most solid ellipsoids rotate clockwise from about
/// -pi/4 to -3pi/4 while the peak of the distribution moves from -pi/4 to +pi/4 (the same
/// orientation mod pi as -3pi/4). `d` holds the periodic distributions at t = n/f and
/// (n + 1/2)/f; the rotation is the deterministic one (the noise at chi = 1000 moves an angle
/// by about sqrt(2 D t) = 0.1 rad over the half period, 0.03 pi).
fn jeffery_rotation_claim(d: &[Distribution; 2], f: f64) -> Fallible<Claim> {
    let m = model(Kind::Jeffery, ShearProtocol::oscillatory(1.0, f));
    let turn = |theta_over_pi: f64| -> Fallible<f64> {
        let sol = Rk4::new(1e-3)
            .integrate(&m, 0.0, [theta_over_pi * PI], &[0.5 / f])
            .map_err(|e| e.to_string())?;
        Ok(sol.y[0][0] / PI - theta_over_pi)
    };
    let (p0, p1) = (d[0].theta_max_over_pi, d[1].theta_max_over_pi);
    let peak_turn = turn(p0)?;
    // the density-weighted share of the angles at t = n/f that turn clockwise, and their mean
    // turn (the density on a uniform grid: weights proportional to it)
    let h = &d[0].histogram;
    let (mut cw, mut total, mut mean) = (0.0, 0.0, 0.0);
    for (x, w) in h.theta_over_pi.iter().zip(&h.density) {
        let dt = turn(*x)?;
        total += w;
        mean += w * dt;
        if dt < 0.0 {
            cw += w;
        }
    }
    let (cw, mean) = (cw / total, mean / total);
    Ok(Claim::new(
        "Sec. VII: for n/f < t < (n+1/2)/f most solid ellipsoids rotate clockwise from ~ -pi/4 to -3pi/4 while the peak moves from -pi/4 to pi/4",
        "rotation -0.25 -> -0.75; peak -0.25 -> +0.25 (theta/pi)",
        format!(
            "peak {} -> {}; the peak's angle turns by {} to {}; {:.0}% of the density turns clockwise (mean turn {})",
            fx(p0, 3),
            fx(p1, 3),
            fx(peak_turn, 3),
            fx(p0 + peak_turn, 3),
            100.0 * cw,
            fx(mean, 3)
        ),
        &format!("Jeffery (B = 0.588), chi = 1000, f = {f}"),
        (p0 + 0.25).abs() < 0.05
            && (p1 - 0.25).abs() < 0.05
            && (p0 + peak_turn + 0.75).abs() < 0.05
            && cw > 0.5,
        "peaks of the Fokker-Planck periodic densities at n/f and (n+1/2)/f; the deterministic half-period turn of each grid angle of the n/f density (RK4, dt = 1e-3), weighted by the density; agree = both peaks and the peak angle's image within 0.05 (the paper's reading precision) of -0.25, +0.25 and -0.75, and more than half of the density turning clockwise",
    ))
}

/// Fig. 12: the rigid KS vesicle.
pub(super) fn fig12(quick: bool, tick: &(dyn Fn() + Sync)) -> Fallible<FigureOutput> {
    let n_ens = if quick { 4000 } else { 20000 };
    let mut claims = Vec::new();
    let a = deterministic_panel(Kind::Rigid, 0.1)?;
    let evo = evolution(Kind::Rigid, 100.0, 0.1)?;
    let mut b = evolution_panel(&evo, 100.0, 0.1, "(b)");
    tick();

    // (c): distributions at t = n/f for several chi; FP lines, one ensemble
    let mut c = Panel::new("(c) t = n/f, f = 0.1", "θ/π", "P(θ/π)").x_range(-0.5, 0.5);
    let chis_c = [1.0, 10.0, 100.0, 1000.0];
    let dists: Vec<[Distribution; 2]> = chis_c
        .par_iter()
        .map(|&chi| both_phases(Kind::Rigid, chi, 0.1))
        .collect::<Fallible<_>>()?;
    for (i, (chi, d)) in chis_c.iter().zip(&dists).enumerate() {
        let (x, y) = curve(&d[0]);
        c = c.with(Series::line(format!("χ = {chi}"), x, y).color(i));
    }
    tick();
    let uniform = 0.5 / 3f64.sqrt();
    claims.push(Claim::new(
        "Sec. VII: at chi <~ 1 the distribution is uniform (width 1/(2 sqrt 3) = 0.289)",
        "uniform, 0.29",
        format!("width {:.4}", dists[0][0].width),
        "rigid KS, eta_in = 1, chi = 1, f = 0.1, t = n/f",
        (dists[0][0].width - uniform).abs() < 0.01,
        "Fokker-Planck; agree = within 0.01 (a symbol of Fig. 12d) of the uniform width",
    ));
    let theta0 = 0.5 * (1.0 / 1.70f64).acos() / PI;
    let (p0, p1) = (dists[2][0].theta_max_over_pi, dists[2][1].theta_max_over_pi);
    claims.push(Claim::new(
        "Sec. VII: as chi grows a peak forms at theta ~ -theta_0 at t = n/f and at ~ +theta_0 at t = (n+1/2)/f (theta_0 = 0.15 pi)",
        "-0.15, +0.15",
        format!("{}, {}", fx(p0, 3), fx(p1, 3)),
        "rigid KS, chi = 100, f = 0.1",
        (p0 + theta0).abs() < 0.05 && (p1 - theta0).abs() < 0.05,
        "position of the maximum of the Fokker-Planck density (theta/pi); agree = within 0.05 (a third of theta_0) of -+theta_0",
    ));
    claims.push(splitting_claim(&evo, theta0));
    let (lo, hi) = half_period_image(0.1, -0.8, 0.15)?;
    claims.push(Claim::new(
        "Sec. VII: without noise the angles -0.8 < theta/pi < 0.15 at t = (n+1/2)/f accumulate in -0.2 < theta/pi < 0.1 at t = (n+1)/f",
        "(-0.2, 0.1)",
        format!("({}, {})", fx(lo, 3), fx(hi, 3)),
        "rigid KS, f = 0.1, no noise",
        lo > -0.25 && hi < 0.15,
        "image of 201 angles under the deterministic half-period map (RK4, dt = 1e-3); agree = within 0.05 (the paper's reading precision) of the printed interval",
    ));

    claims.extend(reversibility_claims()?);

    // ensemble checks of (b), (c) and (d); at chi = 100 over the half period of (b)
    let mut ex = Vec::new();
    let mut ey = Vec::new();
    for (i, &chi) in [10.0, 100.0, 1000.0].iter().enumerate() {
        let phases: &[f64] = if chi == 100.0 {
            &[0.0, 0.125, 0.25, 0.375, 0.5]
        } else {
            &[0.0]
        };
        let ds = ensemble_at(Kind::Rigid, chi, 0.1, n_ens, 8, 2e-3, phases, tick)?;
        for j in 1..ds.len() {
            claims.push(check_claim(
                &format!("rigid KS, chi = {chi}, f = 0.1, t = (n + {j}/8)/f (Fig. 12b)"),
                &evo[j],
                &ds[j],
                n_ens,
                2e-3,
            ));
            if j == 2 {
                let (x, y) = curve(&ds[j]);
                b = b.with(ensemble_points("ensemble t f = n + 2/8", x, y, j));
            }
        }
        let d = &ds[0];
        claims.push(check_claim(
            &format!("rigid KS, chi = {chi}, f = 0.1, t = n/f"),
            &dists[i + 1][0],
            d,
            n_ens,
            2e-3,
        ));
        ex.push(chi);
        ey.push(d.width);
        if chi == 100.0 {
            let (x, y) = curve(d);
            c = c.with(ensemble_points("ensemble χ = 100", x, y, 2));
        }
    }

    // (d): width against chi
    let freqs = [0.02, 0.05, 0.1, 0.2, 0.5];
    let chis = peclet_grid(quick);
    let w = widths(Kind::Rigid, &freqs, &chis, tick)?;
    let mut d = Panel::new("(d) t = n/f", "χ", "width √⟨(Δθ/π)²⟩").y_range(0.0, 0.3);
    d.log_x = true;
    for (i, (f, w)) in freqs.iter().zip(&w).enumerate() {
        d = d.with(Series::line(format!("f = {f}"), chis.clone(), w.clone()).color(i));
    }
    d = d.with(Series::points("ensemble f = 0.1", ex, ey).color(6));
    let top: Vec<f64> = w.iter().map(|w| *w.last().unwrap_or(&f64::NAN)).collect();
    let chi_top = *chis.last().unwrap_or(&f64::NAN);
    claims.push(Claim::new(
        "Sec. VII: at chi >> 1 the width of the rigid (TT) vesicle decreases with decreasing f",
        "monotonic in f",
        format!(
            "widths {} at f = {:?}",
            top.iter().map(|w| fx(*w, 4)).collect::<Vec<_>>().join(", "),
            freqs
        ),
        &format!("rigid KS, chi = {chi_top:.0}, t = n/f"),
        increasing(&top),
        "Fokker-Planck widths at the largest chi of Fig. 12d",
    ));

    let fig = Figure::new(
        "fig12",
        "Fixed prolate shape (V* = 0.9, eta_in = 1, B = 1.70), oscillatory shear gamma_0 = 1, gamma_m = 0. (a) theta(t) without noise, f = 0.1; (b) distribution over half a period in the periodic state, chi = 100, f = 0.1 (points: ensemble at t f = n + 2/8); (c) distribution at t = n/f for several chi, f = 0.1 (lines: Fokker-Planck; points: ensemble of stochastic Heun paths); (d) width vs chi at t = n/f (lines: Fokker-Planck; points: ensemble).",
        2,
    )
    .with(a)
    .with(b)
    .with(c)
    .with(d);
    Ok((fig, claims))
}

/// Fig. 13: Jeffery's solid ellipsoid.
pub(super) fn fig13(quick: bool, tick: &(dyn Fn() + Sync)) -> Fallible<FigureOutput> {
    let n_ens = if quick { 4000 } else { 20000 };
    let mut claims = Vec::new();
    let a = evolution_panel(&evolution(Kind::Jeffery, 1000.0, 0.1)?, 1000.0, 0.1, "(a)");
    tick();

    // (b): t = n/f at chi = 1000 for several f, and the peak positions at both phases
    let freqs_b = [0.05, 0.1, 0.2, 0.5];
    let dists: Vec<[Distribution; 2]> = freqs_b
        .par_iter()
        .map(|&f| both_phases(Kind::Jeffery, 1000.0, f))
        .collect::<Fallible<_>>()?;
    let mut b = Panel::new("(b) t = n/f, χ = 1000", "θ/π", "P(θ/π)").x_range(-0.5, 0.5);
    for (i, (f, d)) in freqs_b.iter().zip(&dists).enumerate() {
        let (x, y) = curve(&d[0]);
        b = b.with(Series::line(format!("f = {f}"), x, y).color(i));
    }
    tick();
    let at_n: Vec<f64> = dists.iter().map(|d| d[0].theta_max_over_pi).collect();
    let at_half: Vec<f64> = dists.iter().map(|d| d[1].theta_max_over_pi).collect();
    let list = |v: &[f64]| v.iter().map(|x| fx(*x, 3)).collect::<Vec<_>>().join(", ");
    claims.push(Claim::new(
        "Sec. VII: for the solid ellipsoid the peak moves to negative (positive) theta at t = n/f (t = (n+1/2)/f) with increasing f",
        "monotonic in f, negative / positive",
        format!("theta_max/pi at n/f: {}; at (n+1/2)/f: {}", list(&at_n), list(&at_half)),
        "Jeffery (B = 0.588), chi = 1000, f = 0.05, 0.1, 0.2, 0.5",
        at_n[1..].iter().all(|x| *x < 0.0)
            && at_half[1..].iter().all(|x| *x > 0.0)
            && increasing(&at_half)
            && decreasing(&at_n),
        "maxima of the Fokker-Planck densities; agree = moving monotonically with f, to the stated side for f >= 0.1 (at f = 0.05 the peak is still at ~0)",
    ));

    claims.push(jeffery_rotation_claim(&dists[1], 0.1)?);

    // the sharpest peak over f at large chi, and the approach to uniform at small f
    let freqs_scan = [
        1e-4, 3e-4, 0.001, 0.003, 0.01, 0.02, 0.03, 0.05, 0.07, 0.1, 0.14, 0.2, 0.3, 0.5,
    ];
    let (i01, last) = (9, freqs_scan.len() - 1);
    let scan: Vec<f64> = freqs_scan
        .par_iter()
        .map(|&f| {
            periodic(Kind::Jeffery, 1000.0, f)
                .map(|(_, s)| distribution::from_fourier(&s, 100).width)
        })
        .collect::<Fallible<_>>()?;
    tick();
    // the stationary state of steady shear at the same chi (its width here, its peak below)
    let (_, stationary) = periodic(Kind::Jeffery, 1000.0, 0.0)?;
    let steady_1000 = distribution::from_fourier(&stationary, 100).width;
    let best = scan
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))
        .map_or(f64::NAN, |(i, _)| freqs_scan[i]);
    claims.push(Claim::new(
        "Sec. VII: the sharpest peak of the solid ellipsoid is at f ~ 0.1 for large chi (non-monotonic, unlike the TT vesicle)",
        "f ~ 0.1",
        format!("narrowest at f = {best}; widths {} at f = {:?}", list(&scan), freqs_scan),
        "Jeffery, chi = 1000, t = n/f",
        (0.07..=0.14).contains(&best) && scan[4] > scan[i01] && scan[last] > scan[i01],
        "Fokker-Planck widths on a scan in f; agree = the minimum at a neighbour of 0.1 on the scan and wider on both sides",
    ));
    // f << 0.1: the scan's points below 0.05, lowest first
    let low_f: Vec<(f64, f64)> = freqs_scan
        .iter()
        .zip(&scan)
        .filter(|(f, _)| **f < 0.05)
        .map(|(f, w)| (*f, *w))
        .collect();
    let uniform = 0.5 / 3f64.sqrt();
    let (w_lowest, w_next) = (low_f[0].1, low_f[1].1);
    claims.push(Claim::new(
        "Sec. VII: at f << 0.1 the solid ellipsoid's distribution approaches the uniform one",
        "-> 0.289",
        format!(
            "widths {} at f = {}; steady-flow width at the same chi {}",
            low_f.iter().map(|p| fx(p.1, 4)).collect::<Vec<_>>().join(", "),
            low_f.iter().map(|p| format!("{}", p.0)).collect::<Vec<_>>().join(", "),
            fx(steady_1000, 4)
        ),
        "Jeffery, chi = 1000, t = n/f",
        w_lowest > 0.9 * uniform && w_lowest >= w_next,
        format!("Fokker-Planck periodic states on the scan of Fig. 13e (f down to 1e-4); agree = the width at the lowest f above 90% of the uniform width {} and not falling there. Last step of the scan: {} at f = {} -> {} at f = {} ({:+.1}% of the uniform width); the steady-flow width at the same chi is {}", fx(uniform, 4), fx(w_next, 4), low_f[1].0, fx(w_lowest, 4), low_f[0].0, 100.0 * (w_lowest - w_next) / uniform, fx(steady_1000, 4)),
    ));
    let scan_panel = Panel::new(
        "(e) width at t = n/f vs f, χ = 1000 (not a panel of the paper)",
        "f",
        "width √⟨(Δθ/π)²⟩",
    )
    .y_range(0.0, 0.3)
    .with(Series::line("Fokker–Planck", freqs_scan.to_vec(), scan.clone()).color(0))
    .with(
        Series::dashed(
            "uniform 1/(2√3)",
            vec![freqs_scan[0], freqs_scan[last]],
            vec![uniform; 2],
        )
        .color(1),
    )
    .with(
        Series::dashed(
            "steady flow, same χ",
            vec![freqs_scan[0], freqs_scan[last]],
            vec![steady_1000; 2],
        )
        .color(2),
    );
    let scan_panel = Panel {
        log_x: true,
        ..scan_panel
    };

    // ensemble check at chi = 1000 (the regime of (a) and (b)): a periodic state would need
    // ~100 periods of paths to relax from the uniform start (diffusive time 1/(4D) = 25
    // periods), so the check compares the same transient instead: uniform at t = 0, both
    // methods to t = 20/f and 20.5/f
    {
        let (fp, _) = periodic(Kind::Jeffery, 1000.0, 0.1)?;
        let stops = [200.0, 205.0];
        let mut st = FpState::uniform(0.0, fp.modes);
        let mut fds = Vec::new();
        fp.advance(&mut st, &stops, |_, s| {
            fds.push(distribution::from_fourier(s, 200))
        })
        .map_err(|e| e.to_string())?;
        let n = n_ens / 2;
        let ds = ensemble_at(Kind::Jeffery, 1000.0, 0.1, n, 20, 5e-3, &[0.0, 0.5], tick)?;
        for (k, (d, fd)) in ds.iter().zip(&fds).enumerate() {
            claims.push(check_claim(
                &format!("Jeffery, chi = 1000, f = 0.1, transient from uniform to t = {}/f (Figs. 13a-b)", stops[k] / 10.0),
                fd,
                d,
                n,
                5e-3,
            ));
        }
    }

    // ensemble checks at both phases, and panel (d) (not in the paper)
    let mut ex = Vec::new();
    let mut ey = Vec::new();
    let mut dpanel = Panel::new("(d) check: χ = 30, f = 0.1", "θ/π", "P(θ/π)").x_range(-0.5, 0.5);
    for &chi in &[1.0, 10.0, 30.0] {
        let ds = ensemble_at(Kind::Jeffery, chi, 0.1, n_ens, 20, 5e-3, &[0.0, 0.5], tick)?;
        let fd = both_phases(Kind::Jeffery, chi, 0.1)?;
        for (k, (d, fp)) in ds.iter().zip(&fd).enumerate() {
            let phase = if k == 0 { "t = n/f" } else { "t = (n+1/2)/f" };
            claims.push(check_claim(
                &format!("Jeffery, chi = {chi}, f = 0.1, {phase}"),
                fp,
                d,
                n_ens,
                5e-3,
            ));
            if chi == 30.0 {
                let (x, y) = curve(fp);
                let (ex_, ey_) = curve(d);
                dpanel = dpanel
                    .with(Series::line(format!("FP {phase}"), x, y).color(k))
                    .with(ensemble_points(format!("ensemble {phase}"), ex_, ey_, k));
            }
        }
        ex.push(chi);
        ey.push(ds[0].width);
    }

    // (c): width against chi, with the steady-flow points
    let freqs = [0.01, 0.05, 0.1, 0.2, 0.5, 0.0];
    let chis = peclet_grid(quick);
    let w = widths(Kind::Jeffery, &freqs, &chis, tick)?;
    let mut c = Panel::new("(c) t = n/f", "χ", "width √⟨(Δθ/π)²⟩").y_range(0.0, 0.3);
    c.log_x = true;
    for (i, (f, w)) in freqs.iter().zip(&w).enumerate() {
        c = c.with(if *f == 0.0 {
            Series::points("steady flow", chis.clone(), w.clone()).color(i)
        } else {
            Series::line(format!("f = {f}"), chis.clone(), w.clone()).color(i)
        });
    }
    c = c.with(Series::points("ensemble f = 0.1", ex, ey).color(6));
    let steady = &w[5];
    let peak = distribution::from_fourier(&stationary, 200).theta_max_over_pi;
    claims.push(Claim::new(
        "Sec. VII: in steady flow noise shifts the solid ellipsoid's peak slightly to positive theta, and the peak is lower (wider) at smaller chi",
        "theta_max > 0 (small); width falls with chi",
        format!(
            "theta_max/pi = {} at chi = 1000; widths {} .. {} from chi = {:.2} to {:.0}",
            fx(peak, 4),
            fx(steady[0], 4),
            fx(*steady.last().unwrap_or(&f64::NAN), 4),
            chis[0],
            chis.last().unwrap_or(&f64::NAN)
        ),
        "Jeffery, steady shear gamma = 1, chi = gamma/D",
        peak > 0.0 && peak < 0.05 && decreasing(steady),
        "stationary Fokker-Planck density; agree = 0 < theta_max/pi < 0.05 and the width decreasing in chi",
    ));

    let fig = Figure::new(
        "fig13",
        "Solid prolate ellipsoid (Jeffery, B = f0 f1 = 0.588, V* = 0.9), oscillatory shear gamma_0 = 1, gamma_m = 0. (a) distribution over half a period in the periodic state, chi = 1000, f = 0.1; (b) distribution at t = n/f, chi = 1000, f = 0.05, 0.1, 0.2, 0.5; (c) width vs chi at t = n/f, f = 0.01 to 0.5 (lines: Fokker-Planck; points: steady flow gamma = 1 with chi = gamma/D, and ensemble checks); (d) (not in the paper) ensemble vs Fokker-Planck at chi = 30, t = n/f and (n+1/2)/f; (e) (not in the paper) width vs f at chi = 1000 down to f = 1e-4, with the uniform and the steady-flow widths.",
        2,
    )
    .with(a)
    .with(b)
    .with(c)
    .with(dpanel)
    .with(scan_panel);
    Ok((fig, claims))
}

/// Sec. VI-VII: the rigid KS vesicle returns exactly to its angle after every period (the
/// equation is symmetric under time reversal), the deformable one does not, and its approach
/// to the limit cycle is slower at smaller gamma_0.
fn reversibility_claims() -> Fallible<Vec<Claim>> {
    use vesicle_ks::analysis::default_method;
    use vesicle_ks::analysis::fixed_points::{newton, NewtonOptions};
    use vesicle_ks::analysis::fold::alpha_bounds;
    use vesicle_ks::analysis::strobe::StroboscopicMap;
    use vesicle_ks::model::ShapeFunctions;
    let method = default_method();
    let angles: Vec<f64> = (0..64).map(|k| PI * (-0.5 + k as f64 / 64.0)).collect();
    let mut claims = Vec::new();
    // The largest one-period displacement over 64 angles, rigid and deformable. The rigid
    // return is exact, but not its numerical image: the forward half-period contracts theta
    // towards its stable angle by exp(-sqrt(B^2 - 1) gamma_0 / (pi f)) and the backward half
    // expands by the inverse, amplifying the integrator's error of ~1e-7 per period (a
    // period's ~10^2 steps at rtol 1e-10, with a factor 10 of margin) by that factor. The
    // budget at f is 1e-7 times it; at f = 0.02 it is e^22 (the check says nothing there),
    // so the rigid return is tested at f = 0.1 and 0.5, the deformable drift at all three.
    let mut rigid_worst = 0.0f64;
    let mut rigid_ratio = 0.0f64; // drift / budget, worst over f
    let mut budgets = Vec::new();
    let mut deformable_least = f64::INFINITY;
    for &f in &[0.02, 0.1, 0.5] {
        let rigid = model(Kind::Rigid, shear(f));
        let amplification = ((rigid.b * rigid.b - 1.0).max(0.0).sqrt() / (PI * f)).exp();
        let budget = 1e-7 * amplification;
        let map = StroboscopicMap::new(&rigid, &method).map_err(|e| e.to_string())?;
        let deformable = super::model(1.0, 0.0, 1.0, f);
        let dmap = StroboscopicMap::new(&deformable, &method).map_err(|e| e.to_string())?;
        let mut drift = 0.0f64;
        for &t in &angles {
            let y = map.map([t]).map_err(|e| e.to_string())?;
            drift = drift.max((y[0] - t).abs());
            let a0 = PaperFitV09.alpha_rest();
            let d = dmap.map([a0, t]).map_err(|e| e.to_string())?;
            deformable_least = deformable_least.min((d[1] - t).abs().max((d[0] - a0).abs()));
        }
        if f >= 0.1 {
            rigid_worst = rigid_worst.max(drift);
            rigid_ratio = rigid_ratio.max(drift / budget);
            budgets.push(format!("{budget:.1e} at f = {f}"));
        }
    }
    claims.push(Claim::new(
        "Sec. VII: the rigid (original) KS vesicle returns exactly to its angle after each period (time reversal), so it has no attractor at gamma_m = 0",
        "exact return",
        format!("max |theta(t + 1/f) - theta(t)| = {rigid_worst:.1e} rad over 64 angles at f = 0.1, 0.5 (budgets {}; largest drift/budget {rigid_ratio:.2}); the deformable model (gamma_0 = 1, eta = 1, from the rest shape) moves by at least {deformable_least:.1e} at f = 0.02, 0.1, 0.5", budgets.join(", ")),
        "rigid KS, eta_in = 1, gamma_0 = 1, gamma_m = 0",
        rigid_ratio <= 1.0 && deformable_least > 1e-4,
        "one period of the stroboscopic map, DOP853 rtol 1e-10 atol 1e-12; agree = the rigid drift within 1e-7 x exp(sqrt(B^2-1) gamma_0/(pi f)) (a period's accumulated tolerance, amplified by the backward half-period's expansion; f = 0.02, where the factor is e^22, cannot test it) and the deformable start displaced by more than 1e-4 (reversibility broken by the shape equation)",
    ));
    // the leading Floquet multiplier of the TT-based cycle at f = 0.1 for decreasing gamma_0
    let amps = [1.0, 0.3, 0.1, 0.03];
    let mut lams = Vec::new();
    for &g0 in &amps {
        let m = super::model(1.0, 0.0, g0, 0.1);
        let map = StroboscopicMap::new(&m, &method).map_err(|e| e.to_string())?;
        let y0 = [PaperFitV09.alpha_rest(), 0.0];
        let lam = newton(&map, y0, Some(0), alpha_bounds(), &NewtonOptions::default())
            .ok()
            .filter(|p| p.stable)
            .map(|p| p.moduli()[0]);
        lams.push(lam);
    }
    let vals: Vec<f64> = lams.iter().map(|l| l.unwrap_or(f64::NAN)).collect();
    claims.push(Claim::new(
        "Sec. VII: the shape equation breaks the reversibility, but the approach to the limit cycle is slower at smaller gamma_0",
        "slower at smaller gamma_0",
        amps.iter()
            .zip(&vals)
            .map(|(g, l)| format!("gamma_0 = {g}: |lambda| = {}", fx(*l, 6)))
            .collect::<Vec<_>>()
            .join(", "),
        "deformable, eta_in = 1, f = 0.1, TT-based cycle (winding 0)",
        vals.iter().all(|v| v.is_finite() && *v < 1.0) && vals.windows(2).all(|w| w[1] > w[0]),
        "leading Floquet multiplier of the stable period-1 cycle by Newton from the rest shape at theta = 0 (variational Jacobian); the distance to the cycle shrinks by |lambda| per period, so |lambda| closer to 1 is a slower approach; agree = stable at every gamma_0 and |lambda| increasing as gamma_0 decreases",
    ));
    Ok(claims)
}

#[cfg(test)]
mod tests {
    use super::*;
    use vesicle_ks::analysis::distribution::Histogram;

    /// A density on the 200-point grid of theta/pi in [-1/2, 1/2) from `g`.
    fn density(g: impl Fn(f64) -> f64) -> Distribution {
        let x: Vec<f64> = (0..200).map(|i| -0.5 + i as f64 / 200.0).collect();
        let y = x.iter().map(|&t| g(t)).collect();
        Distribution {
            theta_max_over_pi: 0.0,
            width: 0.0,
            width_error: 0.0,
            histogram: Histogram {
                theta_over_pi: x,
                density: y,
                error: Vec::new(),
            },
        }
    }

    /// Periodic bump of width 0.03 at `c` (distance mod 1).
    fn bump(t: f64, c: f64) -> f64 {
        let d = t - c - (t - c).round();
        (-(d / 0.03).powi(2)).exp()
    }

    /// Two separated bumps are two peaks at their centres (to the grid step 0.005); a bump
    /// across the wrap at +-1/2 is one peak; a bump below a tenth of the largest is left out.
    #[test]
    fn peaks_counts_separated_maxima_cyclically() {
        let two = peaks(&density(|t| bump(t, -0.15) + 0.8 * bump(t, 0.2)));
        assert_eq!(two.len(), 2, "{two:?}");
        assert!((two[0] + 0.15).abs() <= 0.005 && (two[1] - 0.2).abs() <= 0.005);
        let wrapped = peaks(&density(|t| bump(t, 0.4975)));
        assert_eq!(wrapped.len(), 1, "{wrapped:?}");
        let small = peaks(&density(|t| bump(t, 0.0) + 0.05 * bump(t, 0.3)));
        assert_eq!(small, vec![0.0]);
    }
}
