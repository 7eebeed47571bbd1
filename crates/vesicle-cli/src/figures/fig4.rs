//! Fig. 4: domains of attraction. For each frequency of a log grid, the initial angles
//! theta_int (alpha_int = 0.325 at t = 0) are assigned to the attractor they reach; a point
//! is drawn at (theta_int/pi, f) in the colour of the attractor's class (a second attractor of
//! the same class in the same row in a colour of its own).
//!
//! Labels follow the attractor, not the row: a cycle without net rotation whose theta swings
//! over at least pi per period is a TB rotation ("TB-based": clockwise and back), whatever
//! the centre of its swing. The centre alone (the rule of [`classify_cycle`]) flips between
//! 0 and -pi/2 each time the rotation amplitude of the single TB cycle of (10, 8) drops by a
//! half-turn (Fig. 8c), which labelled one attractor two ways on alternate rows. "Around
//! -pi/2" is kept for the small cycle between -theta_0 and theta_0 - pi (swing below pi).
//!
//! Rows where initial angles do not converge within the cap are explained in the figure's
//! JSON notes: the period-1 cycles there by multi-start Newton and their leading Floquet
//! multiplier, i.e. how many periods convergence would need.
//!
//! [`classify_cycle`]: vesicle_ks::analysis::attractors::classify_cycle

use super::{fx, model, Claim, FigureOutput};
use std::f64::consts::PI;
use vesicle_ks::analysis::attractors::{
    find_attractors, initial_angles, AttractorOptions, CycleClass,
};
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::fixed_points::{find_fixed_points, SearchOptions};
use vesicle_ks::analysis::fold::alpha_bounds;
use vesicle_ks::analysis::response::log_frequencies;
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_plot::{Figure, Panel, Series};

const CLASSES: [(CycleClass, &str); 4] = [
    (CycleClass::TtBased, "TT-based"),
    (CycleClass::TbBased, "TB-based"),
    (CycleClass::SwBased, "SW-based"),
    (CycleClass::AroundMinusHalfPi, "around θ = −π/2"),
];

pub(super) fn fig4(name: &str, sets: &[(f64, f64)], tick: &(dyn Fn() + Sync)) -> FigureOutput {
    let freqs = log_frequencies(0.01, 0.5, 15);
    let thetas = initial_angles(32);
    let method = default_method();
    let mut fig = Figure::new(
        format!("fig{name}"),
        format!("Fig. {name}: domains of the limit cycles over (theta_int, f), alpha_int = 0.325"),
        sets.len().min(3),
    );
    let mut claims = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    // per set: (gamma_0, eta, [(f, attractors, unconverged)])
    let mut counts: Vec<SetCounts> = Vec::new();
    for &(g0, eta) in sets {
        let mut row_counts = Vec::new();
        // slots: the first attractor of each class, unconverged/failed, then a second (or
        // later) attractor of each class in the same row, so coexisting cycles of one class
        // show as separate domains
        let mut pts: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 2 * CLASSES.len() + 1];
        let mut second_at: Vec<(f64, bool)> = Vec::new();
        for &f in &freqs {
            let m = model(eta, 0.0, g0, f);
            let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
            let init: Vec<(f64, [f64; 2])> = thetas.iter().map(|&x| (x, [0.325, x * PI])).collect();
            let mut opts = AttractorOptions::default();
            opts.convergence.max_periods = MAX_PERIODS;
            let t = find_attractors(&map, &m.shear, &init, &opts, tick);
            second_at.push((f, t.attractors.len() >= 2));
            row_counts.push((f, t.attractors.len(), t.unconverged));
            let classes: Vec<CycleClass> = t.attractors.iter().map(label_class).collect();
            if t.unconverged > 0 {
                notes.push(unconverged_note(g0, eta, f, t.unconverged, &map));
            }
            for (x, id) in &t.assignment {
                let slot = if *id >= 0 {
                    let id = *id as usize;
                    let c = classes[id];
                    let later = classes[..id].contains(&c);
                    CLASSES
                        .iter()
                        .position(|(k, _)| *k == c)
                        .map_or(
                            CLASSES.len(),
                            |i| if later { CLASSES.len() + 1 + i } else { i },
                        )
                } else {
                    CLASSES.len()
                };
                pts[slot].push((*x, f));
            }
        }
        let mut panel = Panel::new(format!("(γ̇_0*, η_in*) = ({g0}, {eta})"), "θ_int/π", "f_γ*")
            .x_range(-0.5, 0.5);
        panel.log_y = true;
        // colours: blue, red, green, orange for the classes, purple for unconverged, and
        // cyan, pink, brown, cyan for a second TT-, TB-, SW-based or around -pi/2 cycle
        const COLOURS: [usize; 9] = [0, 1, 2, 3, 4, 7, 6, 5, 7];
        for (k, p) in pts.iter().enumerate() {
            if p.is_empty() {
                continue;
            }
            let label = match k {
                k if k < CLASSES.len() => CLASSES[k].1.to_string(),
                k if k == CLASSES.len() => {
                    format!("unconverged in {MAX_PERIODS} periods / failed (JSON notes)")
                }
                k => format!("{} (2nd cycle)", CLASSES[k - CLASSES.len() - 1].1),
            };
            panel = panel.with(
                Series::points(
                    label,
                    p.iter().map(|q| q.0).collect(),
                    p.iter().map(|q| q.1).collect(),
                )
                .color(COLOURS[k]),
            );
        }
        fig = fig.with(panel);
        counts.push((g0, eta, row_counts));
        if (g0, eta) == (1.0, 1.0) {
            let lowest_two = second_at.iter().find(|s| s.1).map(|s| s.0);
            let highest_one = second_at
                .iter()
                .filter(|s| !s.1)
                .map(|s| s.0)
                .fold(f64::NAN, f64::max);
            claims.push(Claim::new(
                "Sec. IV: two domains merge at f = 0.11",
                "0.11",
                format!(
                    "one domain at f <= {highest_one:.4}, two from f = {:.4} (grid)",
                    lowest_two.unwrap_or(f64::NAN)
                ),
                "gamma_0 = 1, eta = 1, alpha_int = 0.325, 32 angles",
                highest_one < 0.11 && lowest_two.is_some_and(|f| f > 0.11),
                "basins on a 15-point log grid in f; the fold itself is located in Fig. 3b",
            ));
        }
    }
    if let Some(c) = coexistence_claim(&counts) {
        claims.push(c);
    }
    for n in notes {
        fig = fig.note(n);
    }
    (fig, claims)
}

/// One set's attractor counts: (gamma_0, eta_in, per row (f, attractors, unconverged)).
type SetCounts = (f64, f64, Vec<(f64, usize, usize)>);

/// Sec. IV: at middle f three or more limit cycles can coexist at high eta_in (SW, TB): the
/// attractor counts per row of the sets with eta_in >= 6 (TB or SW in steady flow at their
/// gamma_0, Fig. 3a), with the low-eta (1, 1) for contrast where the figure has it.
fn coexistence_claim(counts: &[SetCounts]) -> Option<Claim> {
    let high: Vec<_> = counts.iter().filter(|c| c.1 >= 6.0).collect();
    if high.is_empty() {
        return None;
    }
    let describe = |(g0, eta, rows): &SetCounts| {
        let max = rows.iter().map(|r| r.1).max().unwrap_or(0);
        let at = |k: usize| {
            let fs: Vec<String> = rows
                .iter()
                .filter(|r| r.1 >= k)
                .map(|r| fx(r.0, 3))
                .collect();
            if fs.is_empty() {
                "none".to_string()
            } else {
                fs.join(", ")
            }
        };
        let unconv: usize = rows.iter().map(|r| r.2).sum();
        format!(
            "({g0}, {eta}): at most {max} attractors per row; >= 2 at f = {}; >= 3 at f = {}; {unconv} unconverged starts over the rows",
            at(2),
            at(3)
        )
    };
    let three = high.iter().any(|c| c.2.iter().any(|r| r.1 >= 3));
    let contrast = counts
        .iter()
        .filter(|c| c.1 < 6.0)
        .map(&describe)
        .collect::<Vec<_>>();
    Some(Claim::new(
        "Sec. IV: at middle f three or more limit cycles can coexist at high eta_in (SW, TB); at low eta_in two cycles only at high f",
        ">= 3 at middle f for high eta_in",
        high.iter().map(|c| describe(c)).collect::<Vec<_>>().join("; "),
        &format!(
            "{}; 32 initial angles at alpha = 0.325, 15 log-spaced f in 0.01..0.5",
            high.iter()
                .map(|c| format!("(gamma_0, eta) = ({}, {})", c.0, c.1))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        three,
        format!(
            "the attractor tables of this figure's rows (cap {MAX_PERIODS} periods; an unconverged start may hide a further attractor, so the counts are lower bounds); agree = a row with at least 3 attractors for one of the sets. {}",
            if contrast.is_empty() {
                String::new()
            } else {
                format!("Low eta_in for contrast: {}", contrast.join("; "))
            }
        ),
    ))
}

/// Cap on the shear periods per initial condition.
const MAX_PERIODS: usize = 1500;

/// The class drawn for an attractor: [`CycleClass`] of the analysis, except that a cycle
/// without net rotation whose theta swings over at least pi is TB-based (see the module
/// documentation).
fn label_class(a: &vesicle_ks::analysis::attractors::Attractor) -> CycleClass {
    let swing = a.theta_over_pi_range[1] - a.theta_over_pi_range[0];
    if a.class == CycleClass::AroundMinusHalfPi && swing >= 1.0 {
        CycleClass::TbBased
    } else {
        a.class
    }
}

/// Why a row has unconverged initial angles: the stable period-1 cycles that multi-start
/// Newton finds there (8 seed angles), with the leading multiplier `|lambda|` and the
/// periods `ln(1e-7 / 0.1) / ln |lambda|` that a start 0.1 away needs to come within the
/// convergence tolerance 1e-7.
fn unconverged_note<M, I>(
    g0: f64,
    eta: f64,
    f: f64,
    count: usize,
    map: &StroboscopicMap<'_, 2, M, I>,
) -> String
where
    M: vesicle_ks::model::LaneField<2>,
    I: vesicle_ks::integrate::Integrator,
{
    let opts = SearchOptions {
        seeds_theta: 8,
        extra_alpha_seeds: 0,
        ..SearchOptions::default()
    };
    let fps = find_fixed_points(map, 0.325, alpha_bounds(), &opts);
    let stable: Vec<String> = fps
        .iter()
        .filter(|p| p.stable)
        .map(|p| {
            let lam = p.moduli()[0];
            format!(
                "theta/pi {} (winding {}) |lambda| {} (~{:.0} periods)",
                fx(p.theta_over_pi, 3),
                p.winding,
                fx(lam, 5),
                (1e-6f64).ln() / lam.ln()
            )
        })
        .collect();
    format!(
        "(gamma_0, eta_in) = ({g0}, {eta}), f = {}: {count} initial angles unconverged after {MAX_PERIODS} periods. Stable period-1 cycles by Newton: {}",
        fx(f, 4),
        if stable.is_empty() {
            "none (the attractor has a longer period, or is not a cycle)".to_string()
        } else {
            stable.join("; ")
        }
    )
}
