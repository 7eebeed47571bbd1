//! Fig. 2c: the fixed-shape KS vesicle (gamma* << 1) at V* = 0.9: the TT angle and the
//! angular velocities as functions of eta_in (analytic, [`steady::rigid_angular_velocities`]).

use super::{fx, Claim, FigureOutput};
use std::f64::consts::PI;
use vesicle_ks::analysis::steady;
use vesicle_ks::model::quasi_spherical::{excess_area, LebedevParameters};
use vesicle_ks::model::{
    critical_viscosity, f0, f1, tank_treading_angle, tumbling_factor, PaperFitV09, ShapeFunctions,
    Viscosities,
};
use vesicle_plot::{Figure, Panel, Series};

pub(super) fn fig2c() -> FigureOutput {
    let a0 = PaperFitV09.alpha_rest();
    let etas: Vec<f64> = (0..=300).map(|k| 0.1 + 11.9 * k as f64 / 300.0).collect();
    let b = |eta: f64| {
        tumbling_factor(
            &PaperFitV09,
            Viscosities {
                eta_in: eta,
                eta_mb: 0.0,
            },
            a0,
        )
        .value
    };
    let theta: Vec<f64> = etas
        .iter()
        .map(|&e| tank_treading_angle(b(e)).map_or(f64::NAN, |t| t / PI))
        .collect();
    let mean: Vec<f64> = etas
        .iter()
        .map(|&e| -steady::rigid_angular_velocities(b(e)).0)
        .collect();
    let msq: Vec<f64> = etas
        .iter()
        .map(|&e| steady::rigid_angular_velocities(b(e)).1)
        .collect();
    // The membrane's phase angle: -<omega>/gamma (Eq. 2's field; see `mean_membrane_rate`).
    let omega: Vec<f64> = etas
        .iter()
        .map(|&e| mean_membrane_rate(a0, e, b(e)))
        .collect();
    let eta_c = critical_viscosity(&PaperFitV09, 0.0).unwrap_or(f64::NAN);
    // y from 0 (every quantity is non-negative, and theta/pi and -<dtheta/dt> start at 0) to
    // the largest value drawn
    let top = [&theta, &mean, &msq, &omega]
        .iter()
        .flat_map(|v| v.iter().copied().filter(|x| x.is_finite()))
        .fold(0.0f64, f64::max);
    let fig = Figure::new("fig2c", "Fig. 2c: fixed-shape KS vesicle at V* = 0.9, eta_mb* = 0: TT angle theta_0/pi, mean angular velocity -<dtheta/dt>/gamma, theta-dot_m/gamma and the membrane's mean phase-angle velocity -<omega>/gamma vs eta_in* (y from 0 to the largest value drawn; theta-dot_m/gamma = 0.5 sqrt(1 + B^2/2) runs from 0.96 at eta_in* = 0.1 to 0.57)", 1)
        .with(
            Panel::new("(c) V* = 0.9, γ* ≪ 1", "η_in*", "θ/π,  angular velocities / γ̇")
                .with(Series::line("θ/π (TT)", etas.clone(), theta))
                .with(Series::line("−⟨θ̇⟩/γ̇", etas.clone(), mean))
                .with(Series::dashed("θ̇_m/γ̇", etas.clone(), msq))
                .with(Series::dashed("−⟨ω⟩/γ̇", etas, omega))
                .y_range(0.0, 1.05 * top),
        );
    // One-sided slopes at eta_c (step h = 1e-5: the sqrt(B - 1) kink gives a slope
    // ~ 1/sqrt(h) on the TB side, a smooth curve a one-sided difference O(h) relative).
    let h = 1e-5;
    let kink = |g: &dyn Fn(f64) -> f64| {
        let (l, r) = ((g(eta_c) - g(eta_c - h)) / h, (g(eta_c + h) - g(eta_c)) / h);
        ((r - l).abs() / l.abs().max(r.abs()).max(1e-12), l, r)
    };
    let k_mean = kink(&|e| -steady::rigid_angular_velocities(b(e)).0);
    let k_omega = kink(&|e| mean_membrane_rate(a0, e, b(e)));
    let k_msq = kink(&|e| steady::rigid_angular_velocities(b(e)).1);
    let b1 = b(1.0);
    let jeff = f0(a0).value * f1(a0).value;
    let claims = vec![
        Claim::new(
            "Sec. III: TT-TB transition viscosity eta_c",
            "5.3",
            fx(eta_c, 3),
            "V*=0.9, eta_mb=0, gamma->0",
            (eta_c - 5.3).abs() < 0.05,
            "bisection on B(alpha_0; eta) = 1",
        ),
        Claim::new(
            "Sec. III: at eta_c the derivatives of the mean angular velocities of theta and of the phase angle omega are discontinuous, while theta-dot_m changes smoothly",
            "kinks in <theta-dot>, <omega>; theta-dot_m smooth",
            format!(
                "slopes left / right of eta_c: -<theta-dot>/gamma {} / {}, -<omega>/gamma {} / {}, theta-dot_m/gamma {} / {}",
                fx(k_mean.1, 4), fx(k_mean.2, 2), fx(k_omega.1, 4), fx(k_omega.2, 2), fx(k_msq.1, 5), fx(k_msq.2, 5)
            ),
            "V* = 0.9, eta_mb = 0, gamma -> 0 (fixed shape)",
            k_mean.0 > 0.5 && k_omega.0 > 0.5 && k_msq.0 < 0.01,
            "one-sided differences (step 1e-5) of the closed forms at eta_c: <theta-dot> = -(gamma/2) sqrt(1 - B^2) in TB, theta-dot_m^2 = (gamma^2/4)(1 + B^2/2), <omega> from the KS kinematics (see the figure's code: -<omega>/gamma = <cos 2 theta>/(2 f1 D)); agree = relative slope jump > 0.5 for both mean velocities and < 0.01 for theta-dot_m",
        ),
        Claim::new(
            "Sec. VII: B at eta_in = 1 and TT angle",
            "B = 1.7, theta_0 = 0.15 pi",
            format!(
                "B = {}, theta_0 = {} pi",
                fx(b1, 3),
                fx(tank_treading_angle(b1).unwrap_or(f64::NAN) / PI, 4)
            ),
            "V*=0.9, eta=1",
            (b1 - 1.7).abs() < 0.05,
            "B(alpha_0) with alpha_0 the zero of S",
        ),
        Claim::new(
            "Sec. VII: Jeffery B = f0 f1",
            "0.59",
            fx(jeff, 4),
            "V*=0.9, eta->inf",
            (jeff - 0.59).abs() < 0.005,
            "f0 f1 at alpha_0",
        ),
    ];
    (fig, claims)
}

/// The membrane's mean phase-angle velocity `-<omega>/gamma` of the fixed-shape KS vesicle in
/// steady shear (docs/model.md, "The membrane's phase angle"). The paper's membrane field
/// (Eq. 2) is `omega (-(a1/a2) x2, (a2/a1) x1, 0)`; Keller and Skalak's kinematics give
/// `d theta/dt = -gamma/2 + (gamma/2) f0 f1 cos 2 theta - f0 omega`, and Eq. 4's `B` follows
/// from it with `omega = -(gamma/2) cos 2 theta / (f1 D)`, `D = 1 + f2 (eta_in - 1)`
/// (eta_mb = 0). Time-averaging with `<d theta/dt> = (gamma/2) (-1 + B <cos 2 theta>)`:
/// `<cos 2 theta> = 1/B` (TT) or `(1 - sqrt(1 - B^2))/B` (TB), so
/// `-<omega>/gamma = <cos 2 theta>/(2 f1 D)`. Limits: a sphere tank-treads at the vorticity,
/// 1/2; the Jeffery limit `D -> infinity` has no membrane motion. The kink at `B = 1` is the
/// discontinuous derivative at eta_c of Sec. III.
fn mean_membrane_rate(alpha: f64, eta_in: f64, b: f64) -> f64 {
    let d = 1.0 + PaperFitV09.f2(alpha).value * (eta_in - 1.0);
    let cos2 = if b >= 1.0 {
        1.0 / b
    } else {
        (1.0 - (1.0 - b * b).sqrt()) / b
    };
    cos2 / (2.0 * f1(alpha).value * d)
}

/// The reduced shear rate at Lebedev's `S` ([`LebedevParameters::shear_rate_of`]).
fn shear_of_s(s: f64, v_star: f64) -> f64 {
    LebedevParameters::shear_rate_of(s, v_star)
}

/// Fig. 2a: the two lines (TT end, TB start) with eta_mb varied at eta_in = 1 are the bottom
/// ones: below the lines with eta_in varied at eta_mb = 0, at every V* and S. `lines` holds per
/// V* the eta_in pair, then the eta_mb pair, over [`S_GRID`].
fn membrane_lines_claim(lines: &[(f64, Vec<[Vec<f64>; 2]>)]) -> Claim {
    // the largest Lambda_mb - Lambda_in over the S where both are found, per line
    let gap = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(x, y)| y - x)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let mut all_below = !lines.is_empty();
    let text = lines
        .iter()
        .map(|(v, l)| {
            if l.len() < 2 {
                all_below = false;
                return format!("V* = {v}: a family missing");
            }
            let (tt, tb) = (gap(&l[0][0], &l[1][0]), gap(&l[0][1], &l[1][1]));
            all_below &= tt < 0.0 && tb < 0.0;
            format!(
                "V* = {v}: max over S of Lambda_mb - Lambda_in: TT end {tt:+.3}, TB start {tb:+.3}; at S = 10: eta_mb lines {}..{}, eta_in lines {}..{}",
                fx(l[1][0][9], 2),
                fx(l[1][1][9], 2),
                fx(l[0][0][9], 2),
                fx(l[0][1][9], 2)
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    Claim::new(
        "Fig. 2a: the lines with eta_mb varied at eta_in = 1 are the bottom three (below those with eta_in varied at eta_mb = 0)",
        "eta_mb lines below the eta_in lines",
        text,
        "V* = 0.85, 0.9, 0.95, S = 0.1..20",
        all_below,
        "the steady boundaries of the figure (bisection in the varied viscosity, bracket 0.01, i.e. < 0.005 in Lambda); agree = at every V* both eta_mb lines below the eta_in lines of the same kind at every S where both are found",
    )
}

/// Lebedev's `Lambda` at `V*` ([`LebedevParameters::lambda`]).
fn lambda(v_star: f64, v: Viscosities) -> f64 {
    LebedevParameters::lambda(excess_area(v_star), v)
}

/// The Lebedev parameters of Fig. 2a.
const S_GRID: [f64; 12] = [
    0.1, 0.3, 0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0, 14.0, 20.0,
];

/// Fig. 2a: steady-flow phase boundaries in the (S, Lambda) plane at V* = 0.85, 0.9, 0.95
/// from the computed ellipsoid geometry; eta_in varied at eta_mb = 0 (upper lines) and eta_mb
/// varied at eta_in = 1 (lower lines). Boundaries by bisection on the steady classification
/// (bracket half-width 0.01 in the varied viscosity, i.e. < 0.005 in Lambda).
pub(super) fn fig2a(tick: &(dyn Fn() + Sync)) -> FigureOutput {
    use rayon::prelude::*;
    use vesicle_ks::analysis::steady::boundaries_along;
    use vesicle_ks::model::EllipsoidFamily;
    let vstars = [0.85, 0.9, 0.95];
    let mut panel = Panel::new("(a) steady flow", "S", "Λ");
    panel.log_x = true;
    let mut claims = Vec::new();
    // Lambda of (TT end, TB start) at each S, per V*, for the two families
    let mut at_s10: Vec<(f64, [f64; 2])> = Vec::new();
    // (V*, Lambda_TT-end, Lambda_TB-start at the smallest S, Lambda at B(alpha_0) = 1, the
    // classifier's unresolved band in Lambda there)
    let mut low_s: Vec<(f64, f64, f64, f64, f64)> = Vec::new();
    let mut onset: Vec<(f64, Option<(f64, f64)>)> = Vec::new();
    // per V*: the (TT end, TB start) lines in Lambda over S_GRID, eta_in varied then eta_mb
    let mut lines: Vec<(f64, Vec<[Vec<f64>; 2]>)> = Vec::new();
    for (k, &v) in vstars.iter().enumerate() {
        let shape = match EllipsoidFamily::cached(v) {
            Ok(s) => s,
            Err(e) => {
                claims.push(Claim::new(
                    "Fig. 2a",
                    "-",
                    format!("geometry failed: {e}"),
                    &format!("V* = {v}"),
                    false,
                    "",
                ));
                continue;
            }
        };
        let interior = |x: f64| Viscosities {
            eta_in: x,
            eta_mb: 0.0,
        };
        let membrane = |x: f64| Viscosities {
            eta_in: 1.0,
            eta_mb: x,
        };
        for (family, range, fam) in [
            (
                "η_in",
                (0.5, 40.0),
                &interior as &(dyn Fn(f64) -> Viscosities + Sync),
            ),
            ("η_mb", (0.0, 40.0), &membrane),
        ] {
            let rows: Vec<Option<(f64, f64)>> = S_GRID
                .par_iter()
                .map(|&s| {
                    let r = boundaries_along(&shape, shear_of_s(s, v), 0.01, range, fam)
                        .ok()
                        .map(|b| (lambda(v, fam(b.eta_tt_end)), lambda(v, fam(b.eta_tb_start))));
                    tick();
                    r
                })
                .collect();
            let tt: Vec<f64> = rows.iter().map(|r| r.map_or(f64::NAN, |r| r.0)).collect();
            let tb: Vec<f64> = rows.iter().map(|r| r.map_or(f64::NAN, |r| r.1)).collect();
            if lines.last().map(|l| l.0) != Some(v) {
                lines.push((v, Vec::new()));
            }
            if let Some(l) = lines.last_mut() {
                l.1.push([tt.clone(), tb.clone()]);
            }
            if family == "η_in" {
                at_s10.push((v, [tt[9], tb[9]]));
                // the S -> 0 limit: B(alpha_0; eta_c) = 1
                let eta_c = critical_viscosity(&shape, 0.0).unwrap_or(f64::NAN);
                // The steady classifier cannot resolve the phase where B is within dB of 1: TT
                // needs theta to settle to 1e-7 rad in its transient 200/gamma (rate
                // gamma sqrt(B^2 - 1) ~ gamma sqrt(2(B - 1)), so B - 1 > (ln 1e7/200)^2/2 =
                // 0.0032) and TB a pi-turn within its window 100/gamma (period
                // 2 pi/(gamma sqrt(1 - B^2)), so 1 - B > (2 pi/100)^2/2 = 0.0020). Between, it
                // reads SW. In Lambda the band is 0.0052/|dB/deta| dLambda/deta, plus the
                // bisection brackets (0.01 in eta each side).
                let a0 = shape.alpha_rest();
                let h = 1e-4;
                let db = (tumbling_factor(&shape, interior(eta_c + h), a0).value
                    - tumbling_factor(&shape, interior(eta_c - h), a0).value)
                    / (2.0 * h);
                let dl = lambda(v, interior(1.0)) - lambda(v, interior(0.0));
                let band = (0.0052 / db.abs() + 0.02) * dl;
                low_s.push((v, tt[0], tb[0], lambda(v, interior(eta_c)), band));
                // the first S of the grid with an SW window wider than twice that band
                let first = (0..S_GRID.len()).find(|&i| tb[i] - tt[i] > 2.0 * band);
                onset.push((
                    v,
                    first.map(|i| (if i > 0 { S_GRID[i - 1] } else { 0.0 }, S_GRID[i])),
                ));
            }
            // one legend entry per V* (the caption says which line is which)
            let l = if family == "η_in" {
                format!("V* = {v}")
            } else {
                String::new()
            };
            panel = panel
                .with(Series::dashed("", S_GRID.to_vec(), tt).color(k))
                .with(Series::line(l, S_GRID.to_vec(), tb).color(k));
        }
    }
    // The perturbation theories as the paper's text quotes them (Sec. III). Their equations
    // are not implemented (see `vesicle_ks::model::quasi_spherical`), so these are the printed
    // values, not computed lines: Lebedev's TT-TB point for S -> 0 (drawn at the smallest S),
    // his SW onset S = sqrt 3, the SW windows at S = 10 of Lebedev and of Danker (Delta_S = 1),
    // and the experimental window (Deschamps et al., S not given), set side by side at
    // S = 10, 11, 12 so that none hides another.
    // One legend entry per source (the caption gives each value).
    panel = panel.with(
        Series::points("Lebedev (quoted)", vec![S_GRID[0]], vec![2.0 / 3f64.sqrt()]).color(3),
    );
    let quoted: [(&str, f64, [f64; 2], usize); 4] = [
        ("", 3f64.sqrt(), [0.5, 1.0], 3),
        ("", 10.0, [1.4, 1.5], 3),
        ("Danker, Δ_S = 1 (quoted)", 11.0, [1.4, 1.7], 4),
        ("experiment (quoted)", 12.0, [1.5, 2.2], 5),
    ];
    for (label, s, window, colour) in quoted {
        // the bar, and its ends marked so that a bar crossing the KS lines stays visible
        panel = panel
            .with(Series::line(label, vec![s; 2], window.to_vec()).color(colour))
            .with(Series::points("", vec![s; 2], window.to_vec()).color(colour));
    }
    // claims
    let fmt = |x: &[(f64, [f64; 2])]| {
        x.iter()
            .map(|(v, w)| format!("V* = {v}: {}..{}", fx(w[0], 2), fx(w[1], 2)))
            .collect::<Vec<_>>()
            .join("; ")
    };
    claims.push(membrane_lines_claim(&lines));
    let mids: Vec<f64> = at_s10.iter().map(|(_, w)| 0.5 * (w[0] + w[1])).collect();
    claims.push(Claim::new(
        "Sec. III: in the generalized KS theory the SW phase shifts upwards (in Lambda) with decreasing V*",
        "upwards with decreasing V*",
        format!("SW window at S = 10: {}", fmt(&at_s10)),
        "eta_mb = 0, eta_in varied",
        mids.windows(2).all(|w| w[0] > w[1]),
        "steady classification, bisection in eta_in; agree = the window's midpoint decreases from V* = 0.85 to 0.95",
    ));
    // The paper's comparison: is each window inside the experiment's band 1.5..2.2 (and the
    // perturbation theory's 1.4..1.5)? Measured as the fraction of the window inside the band.
    let (band_lo, band_hi) = (1.5, 2.2);
    let inside = |lo: f64, hi: f64| {
        if hi > lo {
            ((hi.min(band_hi) - lo.max(band_lo)).max(0.0)) / (hi - lo)
        } else {
            f64::NAN
        }
    };
    let pt_inside = inside(1.4, 1.5);
    let all_inside = !at_s10.is_empty() && at_s10.iter().all(|(_, w)| inside(w[0], w[1]) > 0.999);
    claims.push(Claim::new(
        "Sec. III: the KS SW region is closer to the experiment (1.5 <= Lambda_SW <= 2.2) than the perturbation theory (1.4..1.5 at S = 10)",
        "KS inside 1.5..2.2; perturbation theory 1.4..1.5 below it",
        at_s10
            .iter()
            .map(|(v, w)| format!("V* = {v}: {}..{} ({:.0}% inside, width {})", fx(w[0], 2), fx(w[1], 2), 100.0 * inside(w[0], w[1]), fx(w[1] - w[0], 2)))
            .collect::<Vec<_>>()
            .join("; "),
        "S = 10, eta_mb = 0, eta_in varied",
        all_inside && pt_inside < 0.999,
        format!("the paper's comparison: the fraction of each SW window inside the experiment's band (the perturbation theory's 1.4..1.5: {:.0}% inside, touching its lower edge); agree = the KS window inside the band at every V* shown (the experiment covers 0.79 <= V* <= 0.98) and the perturbation theory's not. Neither theory reproduces the experiment's width 0.7 (KS 0.13-0.15, perturbation theory 0.1)", 100.0 * pt_inside),
    ));
    claims.push(Claim::new(
        "Sec. III: at low shear (S < ~1) the vesicle keeps its prolate shape and the original KS theory holds: a direct TT-TB transition (no SW window)",
        "no SW at S <~ 1",
        low_s
            .iter()
            .map(|(v, tt, tb, c, band)| {
                format!("V* = {v}: Lambda_TT-end {} Lambda_TB-start {} at S = 0.1 (unresolved band {}), B(alpha_0) = 1 at {}", fx(*tt, 3), fx(*tb, 3), fx(*band, 3), fx(*c, 3))
            })
            .collect::<Vec<_>>()
            .join("; "),
        "eta_mb = 0",
        low_s
            .iter()
            .all(|(_, tt, tb, c, band)| tb - tt < *band && *tt <= *c && *c <= *tb),
        "agree = the apparent SW window at S = 0.1 is narrower than the classifier's unresolved band around B = 1 (derived in the code from its transient and window: TT needs B - 1 > 0.0032, TB needs 1 - B > 0.0020, plus the bisection brackets) and contains the rigid-shape limit B(alpha_0) = 1",
    ));
    claims.push(Claim::new(
        "Sec. III: at higher shear (gamma* >~ 1, S >~ 1) the SW phase appears between TT and TB",
        "S >~ 1",
        onset
            .iter()
            .map(|(v, o)| match o {
                Some((a, b)) => format!("V* = {v}: onset between S = {a} and {b}"),
                None => format!("V* = {v}: no SW window up to S = 20"),
            })
            .collect::<Vec<_>>()
            .join("; "),
        "eta_mb = 0, eta_in varied",
        onset.iter().all(|(_, o)| o.is_some_and(|(a, b)| b > 1.0 && a < 5.0)),
        "first S of the grid whose SW window exceeds twice the classifier's unresolved band; agree = the onset lies at S of order one (between 1 and 5). Lebedev's perturbation theory: S > sqrt 3",
    ));
    claims.push(Claim::comparison(
        "Sec. III (Lebedev's perturbation theory, for comparison): TT-TB transition at Lambda = 2/sqrt 3 = 1.155 for S -> 0",
        "1.155 (Lebedev et al., quoted)",
        low_s
            .iter()
            .map(|(v, _, _, c, _)| format!("V* = {v}: {}", fx(*c, 3)))
            .collect::<Vec<_>>()
            .join("; "),
        "eta_mb = 0, S -> 0 (B(alpha_0) = 1)",
        "a comparison, no verdict: the paper quotes Lebedev's value for the perturbation theory and does not claim the KS theory gives it. The KS limit is V*-dependent: for Delta_S -> 0 it tends to sqrt(3/10 pi)(23/24)/(0.8 C_KS) = 1.107 (B ~ 2 alpha_0 + 1/(2 alpha_0 (1 + 0.4 (eta - 1))), alpha_0 -> C_KS sqrt(Delta_S), C_KS of Fig. 2b), 4% below Lebedev's 2/sqrt 3, and at these V* the finite-Delta_S terms raise it to 1.6-2.1",
    ));
    let fig = Figure::new(
        "fig2a",
        "Fig. 2a: steady-flow phase diagram in Lebedev's (S, Lambda) at V* = 0.85, 0.9, 0.95 (computed ellipsoid geometry). Dashed: end of TT; solid: start of TB (SW between). For each V*, the upper pair varies eta_in at eta_mb = 0, the lower pair eta_mb at eta_in = 1. Quoted from the paper's text (Sec. III), not computed (the perturbation theories' equations are not implemented): Lebedev's TT-TB point Lambda = 2/sqrt 3 for S -> 0 (orange point, drawn at S = 0.1), his SW onset S = sqrt 3 (orange tick at the bottom) and SW window 1.4..1.5 at S = 10 (orange bar); Danker's window 1.4..1.7 at S = 10, Delta_S = 1 (purple bar, drawn at S = 11); the experimental window 1.5..2.2 (Deschamps et al., brown bar, drawn at S = 12).",
        1,
    )
    .with(panel.y_range(0.5, 2.6));
    (fig, claims)
}

/// `C_KS`, the exact small-Delta_S limit of the KS tank-treading angle at eta_in = 1:
/// `theta = pi/4 - C_KS sqrt(Delta_S) + O(Delta_S)`, `C_KS = sqrt(45/(128 pi)) = 0.33452`.
///
/// Derivation. At eta_in = 1, eta_mb = 0 Eq. 4 gives, with `a = alpha_0`,
/// `B = f0 (f1 + 1/f1) = [(1 - a^2)/(1 + a^2)] [4 a^2 + (1 - a^2)^2]/[2 a (1 - a^2)]
/// = (1 + a^2)/(2 a)`, so the TT angle `theta_0 = (1/2) arccos(1/B)` solves
/// `cos 2 theta_0 = 2 a/(1 + a^2) = sin(2 arctan a)`: exactly
/// `theta_0 = pi/4 - arctan(alpha_0)` (= `arctan(L2/L1)` for `alpha_D = (L1 - L2)/(L1 + L2)`),
/// see [`theta_tt_eta1`]. Hence `C_KS = lim alpha_0/sqrt(Delta_S)`. The rest shape is the prolate
/// spheroid with `c/a = 1 + delta`, `alpha_0 = delta/(2 + delta)`; its surface
/// `r = R(1 + (2 delta/3) P2(cos psi)) + O(delta^2)` has excess area
/// `Delta_S = (1/2)(l - 1)(l + 2)|u_20|^2 = 32 pi delta^2/45 + O(delta^3)` (l = 2,
/// `u_20 = (2 delta/3) sqrt(4 pi/5)`), so `alpha_0/sqrt(Delta_S) -> (1/2) sqrt(45/(32 pi))`.
/// [`spheroid`] evaluates both without expansion (checked in Fig. 2b's claim).
pub fn c_ks() -> f64 {
    (45.0 / (128.0 * PI)).sqrt()
}

/// The KS tank-treading angle at eta_in = 1, eta_mb = 0 in closed form (see [`c_ks`]):
/// `theta_0 = pi/4 - arctan(alpha_D)`.
pub fn theta_tt_eta1(alpha: f64) -> f64 {
    0.25 * PI - alpha.atan()
}

/// The prolate spheroid of aspect ratio `k = c/a > 1`: `(alpha_D, Delta_S)` with
/// `alpha_D = (k - 1)/(k + 1)` and `Delta_S = A/R_V^2 - 4 pi`, `A = 2 pi a^2 (1 + k asin(e)/e)`,
/// `e = sqrt(1 - 1/k^2)`, `R_V^3 = a^2 c` (closed forms, no expansion).
pub fn spheroid(k: f64) -> (f64, f64) {
    let e = (1.0 - 1.0 / (k * k)).sqrt();
    let area = 2.0 * PI * (1.0 + k * e.asin() / e);
    ((k - 1.0) / (k + 1.0), area / k.powf(2.0 / 3.0) - 4.0 * PI)
}

/// `C_KS` from the closed forms: `alpha_0/sqrt(Delta_S)` of [`spheroid`] at `k = 1 + d` and
/// `1 + 2 d`, Richardson-extrapolated (the ratio is `C_KS + O(d)`, so the error is `O(d^2)`;
/// the cancellation in `Delta_S ~ 2.2 d^2` costs `~1e-16 x 4 pi/Delta_S` relative).
fn c_ks_closed_form(d: f64) -> f64 {
    let r = |k: f64| {
        let (a, ds) = spheroid(k);
        (0.25 * PI - theta_tt_eta1(a)) / ds.sqrt()
    };
    2.0 * r(1.0 + d) - r(1.0 + 2.0 * d)
}

/// Fig. 2b: the KS tank-treading angle at eta_in = 1, eta_mb = 0 against V* (and Delta_S),
/// with the leading-order line `pi/4 - C sqrt(Delta_S)` for the paper's C = 0.35 and the
/// exact KS limit [`c_ks`].
pub(super) fn fig2b() -> FigureOutput {
    use vesicle_ks::model::geometry::{geometry_report, MAX_REDUCED_VOLUME, MIN_REDUCED_VOLUME};
    let n = 40;
    let vs: Vec<f64> = (0..=n)
        .map(|i| {
            MIN_REDUCED_VOLUME + (MAX_REDUCED_VOLUME - MIN_REDUCED_VOLUME) * i as f64 / n as f64
        })
        .collect();
    let theta: Vec<Option<f64>> = vs
        .iter()
        .map(|&v| geometry_report(v, None).ok().map(|r| r.theta_tt_eta1 / PI))
        .collect();
    let ok: Vec<(f64, f64)> = vs
        .iter()
        .zip(&theta)
        .filter_map(|(v, t)| t.map(|t| (*v, t)))
        .collect();
    let deltas: Vec<f64> = ok.iter().map(|(v, _)| excess_area(*v)).collect();
    let th: Vec<f64> = ok.iter().map(|(_, t)| *t).collect();
    let line = |c: f64| -> Vec<f64> { deltas.iter().map(|d| 0.25 - c * d.sqrt() / PI).collect() };
    let pa = Panel::new("(b) KS TT angle, η_in* = 1", "V*", "θ/π")
        .with(Series::line("KS theory", ok.iter().map(|p| p.0).collect(), th.clone()).color(1));
    let pi = Panel::new("(b, inset) vs Δ_S", "Δ_S", "θ/π")
        .with(Series::line("KS theory", deltas.clone(), th.clone()).color(1))
        .with(
            Series::dashed(
                "π/4 − 0.35 √Δ_S (perturbation theory / experiment fit)",
                deltas.clone(),
                line(0.35),
            )
            .color(3),
        )
        .with(
            Series::dashed(
                "π/4 − C_KS √Δ_S (exact KS limit)",
                deltas.clone(),
                line(c_ks()),
            )
            .color(0),
        );
    // C_KS from the closed forms (Richardson at d = 1e-3: error O(d^2) ~ 1e-6, rounding
    // ~1e-16 x 4 pi/2.2e-6 ~ 1e-9 relative).
    let c_closed = c_ks_closed_form(1e-3);
    // The family's TT angle against the closed form pi/4 - arctan(alpha_0), and its rest shape
    // against the spheroid of the same V* (k by bisection on V*(k) = (4 pi/(4 pi + Delta_S))^1.5).
    let identity = vs
        .iter()
        .filter_map(|&v| geometry_report(v, None).ok())
        .map(|r| (r.theta_tt_eta1 - theta_tt_eta1(r.alpha_rest)).abs())
        .fold(0.0f64, f64::max);
    let v_of_k = |k: f64| (4.0 * PI / (4.0 * PI + spheroid(k).1)).powf(1.5);
    let (mut lo, mut hi) = (1.0 + 1e-9, 10.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if v_of_k(mid) > 0.99 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let rest_gap = geometry_report(0.99, None)
        .map(|r| (r.alpha_rest - spheroid(0.5 * (lo + hi)).0).abs())
        .unwrap_or(f64::NAN);
    // The KS curve against the paper's line at V* >= 0.9 and >= 0.82 (the range of the fit).
    let dev = |vmin: f64| {
        ok.iter()
            .zip(&deltas)
            .filter(|((v, _), _)| *v >= vmin - 1e-12)
            .map(|((_, t), d)| (t - (0.25 - 0.35 * d.sqrt() / PI)).abs())
            .fold(0.0f64, f64::max)
    };
    let (dev90, dev82) = (dev(0.9), dev(0.82));
    let gradual = th.windows(2).all(|w| w[1] > w[0]) && th.iter().all(|t| *t > 0.0);
    let claims = vec![
        Claim::comparison(
            "Sec. III: leading-order theta = pi/4 - C sqrt(Delta_S) with C ~ 0.35: the fit of Seifert's perturbation theory to Kantsler-Steinberg's experiment (not a KS prediction), against the exact KS limit",
            "C ~ 0.35 (perturbation theory / experiment fit)",
            format!("KS: C_KS = sqrt(45/128 pi) = {} exactly ({} from the closed forms)", fx(c_ks(), 5), fx(c_closed, 5)),
            "eta_in = 1, eta_mb = 0, Delta_S -> 0",
            format!("a comparison, no verdict: 0.35 is the perturbation theory / experiment fit the paper quotes, not a KS prediction. At eta_in = 1, B = (1 + a^2)/(2a) and theta_0 = pi/4 - arctan(alpha_0) exactly (the family's theta_0 differs from it by {identity:.1e}), so C_KS = lim alpha_0/sqrt(Delta_S) = sqrt(45/128 pi) for the prolate spheroid (the computed rest shape at V* = 0.99 is the spheroid to {rest_gap:.1e} in alpha_0); the closed forms at aspect ratio 1 + 1e-3, 1 + 2e-3, Richardson-extrapolated, give {} (error O(1e-6)). The KS limit is {:.1}% below 0.35, which the paper takes from perturbation theory and experiment; the KS theory does not predict 0.35", fx(c_closed, 6), 100.0 * (1.0 - c_ks() / 0.35)),
        ),
        Claim::new(
            "Sec. III: at V* >~ 0.9 the theories and the experiments agree (the KS theta against the line pi/4 - 0.35 sqrt(Delta_S), which the experiment follows at V* >= 0.82)",
            "good agreement at V* >~ 0.9",
            format!("max |theta_KS - line|/pi = {} at V* >= 0.9, {} at V* >= 0.82", fx(dev90, 4), fx(dev82, 4)),
            "eta_in = 1, eta_mb = 0",
            dev90 < 0.01,
            "rest shape of the computed family on the V* grid of the figure; agree = within 0.01 pi at V* >= 0.9 (about a line width of the inset of Fig. 2b, whose axis spans ~0.15 pi)",
        ),
        Claim::new(
            "Sec. III: the KS theory predicts a gradual decrease of theta with decreasing V* (no TB at eta_in = 1), unlike the perturbation theories",
            "gradual, theta > 0",
            format!(
                "theta/pi from {} (V* = {}) to {} (V* = {})",
                fx(th[0], 4),
                fx(ok[0].0, 3),
                fx(*th.last().unwrap_or(&f64::NAN), 4),
                fx(ok.last().map_or(f64::NAN, |p| p.0), 3)
            ),
            "eta_in = 1, eta_mb = 0",
            gradual && ok.len() == vs.len(),
            "rest shape of the computed family at each V*; agree = monotone in V* and positive over the whole range",
        ),
    ];
    let fig = Figure::new(
        "fig2b",
        "Fig. 2b: tank-treading angle of the KS theory (rest shape of the computed ellipsoid family, eta_in = 1, eta_mb = 0) vs V*, and vs Delta_S with the leading-order lines pi/4 - C sqrt(Delta_S) (C = 0.35 as printed, the perturbation-theory / experiment fit; C_KS = sqrt(45/128 pi) = 0.3345 the exact KS limit of theta_0 = pi/4 - arctan(alpha_0))",
        2,
    )
    .with(pa)
    .with(pi);
    (fig, claims)
}

/// The paper's V* = 0.9 fit functions against the computed ellipsoid geometry (not a figure
/// of the paper; the comparison issue 7 asks for): S(alpha), f2(alpha) and their differences.
pub(super) fn fits() -> FigureOutput {
    use vesicle_ks::model::EllipsoidFamily;
    let fit = PaperFitV09;
    let ours = match EllipsoidFamily::cached(0.9) {
        Ok(s) => s,
        Err(e) => {
            return (
                Figure::new("figfits", "V* = 0.9 fits vs geometry", 1),
                vec![Claim::new(
                    "fits",
                    "-",
                    format!("geometry failed: {e}"),
                    "V* = 0.9",
                    false,
                    "",
                )],
            )
        }
    };
    let top = ours.alpha_max().min(fit.alpha_max());
    let n = 400;
    let alphas: Vec<f64> = (1..n).map(|i| top * i as f64 / n as f64).collect();
    let col = |g: &dyn Fn(f64) -> f64| alphas.iter().map(|&a| g(a)).collect::<Vec<f64>>();
    let (s_o, s_f) = (
        col(&|a| ours.restoring_force(a).value),
        col(&|a| fit.restoring_force(a).value),
    );
    let (f_o, f_f) = (col(&|a| ours.f2(a).value), col(&|a| fit.f2(a).value));
    let ds: Vec<f64> = s_o.iter().zip(&s_f).map(|(o, f)| f - o).collect();
    let df: Vec<f64> = f_o.iter().zip(&f_f).map(|(o, f)| (f - o) / o).collect();
    let s_scale = s_o.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let worst = |v: &[f64]| {
        v.iter().enumerate().fold((0.0f64, 0.0), |(m, at), (i, x)| {
            if x.abs() > m {
                (x.abs(), alphas[i])
            } else {
                (m, at)
            }
        })
    };
    let (ds_max, ds_at) = worst(&ds);
    // relative difference away from the zero of S (where it is 0/0)
    let a0 = ours.alpha_rest();
    let rel: Vec<f64> = alphas
        .iter()
        .zip(ds.iter().zip(&s_o))
        .map(|(a, (d, o))| if (a - a0).abs() > 0.005 { d / o } else { 0.0 })
        .collect();
    let (rel_max, rel_at) = worst(&rel);
    let (df_max, df_at) = worst(&df);
    let pa = Panel::new("(a) S(α_D), V* = 0.9", "α_D", "S")
        .with(Series::line("ellipsoid (computed)", alphas.clone(), s_o).color(0))
        .with(Series::dashed("paper's fit", alphas.clone(), s_f).color(1))
        .y_range(-40.0, 10.0);
    let pb = Panel::new("(b) f2(α_D)", "α_D", "f2")
        .with(Series::line("ellipsoid (computed)", alphas.clone(), f_o).color(0))
        .with(Series::dashed("paper's fit", alphas.clone(), f_f).color(1));
    let pc = Panel::new("(c) fit − computed", "α_D", "ΔS,  100 Δf2/f2")
        .with(Series::line("ΔS", alphas.clone(), ds).color(0))
        .with(Series::line("100 Δf2/f2", alphas, df.iter().map(|x| 100.0 * x).collect()).color(2))
        .y_range(-3.0, 3.0);
    let claims = vec![
        Claim::new(
            "Sec. II: alpha_max of the V* = 0.9 family",
            "0.356",
            fx(ours.alpha_max(), 6),
            "V* = 0.9",
            (ours.alpha_max() - 0.356).abs() < 5e-4,
            "fold of the computed ellipsoid family; agree = within the printed precision",
        ),
        Claim::new(
            "MODEL.md: rest shape alpha_0 (zero of the fit S)",
            "0.32483",
            fx(ours.alpha_rest(), 5),
            "V* = 0.9",
            (ours.alpha_rest() - 0.32483).abs() < 1e-5,
            "prolate spheroid of the computed family",
        ),
        Claim::new(
            "Sec. II: the fit S(alpha) approximates -(1/kappa) dF/d alpha",
            "approximation",
            format!(
                "max |S_fit - S| = {} at alpha = {} ({}% of max |S| on the range); max relative {}% at alpha = {} (|alpha - alpha_0| > 0.005)",
                fx(ds_max, 3),
                fx(ds_at, 4),
                fx(100.0 * ds_max / s_scale, 1),
                fx(100.0 * rel_max, 1),
                fx(rel_at, 4)
            ),
            "V* = 0.9, 0 < alpha < min(alpha_max)",
            ds_max < 0.1 * s_scale,
            "computed family (spectral quadrature, Chebyshev tables); agree = within 10% of the scale of S (the paper calls its fits approximations; the largest absolute differences are next to the fold, the largest relative ones near the zero of S, where S is small)",
        ),
        Claim::new(
            "Sec. II: the fit f2(alpha) approximates 0.5 g (alpha_1^2 + alpha_2^2)",
            "approximation",
            format!("max |f2_fit/f2 - 1| = {}% at alpha = {}", fx(100.0 * df_max, 2), fx(df_at, 4)),
            "V* = 0.9",
            df_max < 0.01,
            "Carlson R_D along the computed family; agree = within 1%",
        ),
        fit_boundaries_claim(&ours),
    ];
    (
        Figure::new(
            "figfits",
            "The paper's V* = 0.9 fit functions (dashed) against the ellipsoid geometry computed from first principles (solid), and their differences",
            3,
        )
        .with(pa)
        .with(pb)
        .with(pc),
        claims,
    )
}

/// Sec. II: the steady phase boundaries in eta_in from the fit functions and from the
/// computed geometry (the analogue of the paper's interpolation) differ by less than 0.04.
fn fit_boundaries_claim<S: vesicle_ks::model::ShapeFunctions + Clone + Sync>(ours: &S) -> Claim {
    use rayon::prelude::*;
    use vesicle_ks::analysis::steady::bifurcation_boundaries;
    const GAMMAS: [f64; 4] = [0.1, 1.0, 3.0, 10.0];
    const PRECISION: f64 = 1e-3;
    let range_end = 40.0;
    let rows: Vec<(f64, [f64; 4])> = GAMMAS
        .par_iter()
        .map(|&g| {
            let (a, b) = rayon::join(
                || bifurcation_boundaries(&PaperFitV09, g, PRECISION),
                || bifurcation_boundaries(ours, g, PRECISION),
            );
            (
                g,
                [
                    a.eta_tt_end(range_end),
                    b.eta_tt_end(range_end),
                    a.eta_tb_start(range_end),
                    b.eta_tb_start(range_end),
                ],
            )
        })
        .collect();
    let worst = rows
        .iter()
        .flat_map(|(_, r)| [(r[0] - r[1]).abs(), (r[2] - r[3]).abs()])
        .fold(
            0.0f64,
            |m, d| if d.is_nan() { f64::INFINITY } else { m.max(d) },
        );
    Claim::new(
        "Sec. II: the phase boundaries from the fit functions and from the interpolated (here: computed) geometry differ by delta-eta_in < 0.04",
        "delta-eta_in < 0.04",
        format!("max |delta eta_in| = {worst:.4}"),
        "V* = 0.9, eta_mb = 0, steady flow at gamma* = 0.1, 1, 3, 10",
        worst < 0.04,
        format!(
            "steady bifurcations along eta_in (TT end: Hopf or saddle-node of the TT point; TB start: homoclinic or SNIC; precision {PRECISION}) with the paper's fits and with the computed ellipsoid family: {}; agree = every difference below 0.04",
            rows.iter()
                .map(|(g, r)| format!(
                    "gamma* = {g}: TT end {} (fit) / {} (computed), TB start {} / {}",
                    fx(r[0], 3),
                    fx(r[1], 3),
                    fx(r[2], 3),
                    fx(r[3], 3)
                ))
                .collect::<Vec<_>>()
                .join("; ")
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed form pi/4 - arctan(a) against 0.5 arccos(1/B) with Eq. 4's B at eta_in = 1
    /// (f0 (f1 + 1/f1)): equal up to rounding (acos has slope <= 1/sin(2 theta) < 2 here,
    /// so a few ulps of 1/B give < 1e-14).
    #[test]
    fn tt_angle_at_eta1_is_pi_over_4_minus_arctan_alpha() {
        for a in [0.01f64, 0.1, 0.2, 0.32483, 0.356] {
            let f0 = (1.0 - a * a) / (1.0 + a * a);
            let f1 = 2.0 * a / (1.0 - a * a);
            let b = f0 * (f1 + 1.0 / f1);
            let direct = 0.5 * (1.0 / b).acos();
            assert!((direct - theta_tt_eta1(a)).abs() < 1e-14, "a = {a}");
        }
    }

    /// The spheroid closed forms tend to sqrt(45/128 pi): Richardson at d = 1e-3 leaves
    /// O(d^2) = 1e-6 (coefficient of order one) plus 1e-9 rounding; 1e-5 is the budget. The
    /// unextrapolated ratio is O(d) = 1e-4 off, so the test separates the two.
    #[test]
    fn c_ks_is_the_limit_of_the_closed_forms() {
        assert!((c_ks_closed_form(1e-3) - c_ks()).abs() < 1e-5);
        let (a, ds) = spheroid(1.001);
        assert!((a.atan() / ds.sqrt() - c_ks()).abs() > 1e-5);
    }

    /// `-<omega>/gamma` in TT satisfies the KS kinematics it comes from: with
    /// `cos 2 theta = 1/B` of the kernel's tumbling factor, `-1/2 + (1/2) f0 f1/B + f0 rate`
    /// vanishes (rounding: terms of order one, 1e-14). A sphere-like shape tank-treads at the
    /// vorticity 1/2 (error O(alpha^2) = 1e-8 at alpha = 1e-4, budget 1e-7), and the TT and
    /// TB branches meet at B = 1 (both `<cos 2 theta>` are 1 there; at `1 -+ 1e-12` the TB
    /// side is `sqrt(2e-12) = 1.4e-6` below, the TT side 1e-12: budget 1e-5).
    #[test]
    fn membrane_rate_follows_the_ks_kinematics() {
        let a = PaperFitV09.alpha_rest();
        for eta in [0.5, 1.0, 3.0, 5.0] {
            let b = tumbling_factor(
                &PaperFitV09,
                Viscosities {
                    eta_in: eta,
                    eta_mb: 0.0,
                },
                a,
            )
            .value;
            assert!(b > 1.0, "TT at eta {eta}");
            let rate = mean_membrane_rate(a, eta, b);
            let (f0a, f1a) = (f0(a).value, f1(a).value);
            let dtheta = -0.5 + 0.5 * f0a * f1a / b + f0a * rate;
            assert!(dtheta.abs() < 1e-14, "eta {eta}: {dtheta}");
        }
        let small = 1e-4;
        let b = (1.0 + small * small) / (2.0 * small);
        assert!((mean_membrane_rate(small, 1.0, b) - 0.5).abs() < 1e-7);
        let (lo, hi) = (
            mean_membrane_rate(a, 5.0, 1.0 + 1e-12),
            mean_membrane_rate(a, 5.0, 1.0 - 1e-12),
        );
        assert!((lo - hi).abs() < 1e-5, "{lo} vs {hi}");
    }
}
