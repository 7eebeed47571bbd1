//! Figs. 10-11: finite mean shear. Fig. 10: cycles and trajectories of the TT phase
//! (eta = 1, gamma_m = 2, gamma_0/gamma_m = 0.5) and the stroboscopic return map of the TB
//! attractor (eta = 8, gamma_m = 10, gamma_0 = 5), with the locking windows. Fig. 11: the
//! frequency response and the amplitude dependence.

use super::{fx, model, rest_starts, trace, Claim, FigureOutput};
use rayon::prelude::*;
use vesicle_ks::analysis::attractors::{find_attractors, AttractorOptions, ConvergenceOptions};
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::fold::alpha_bounds;
use vesicle_ks::analysis::mean_shear::{locking_window, return_map};
use vesicle_ks::analysis::response::{
    log_frequencies, sweep, CycleMeasures, MeasureStatus, Window,
};
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::model::{PaperFitV09, Viscosities};
use vesicle_plot::{Figure, Panel, Series};

pub(super) fn fig10(_tick: &(dyn Fn() + Sync)) -> FigureOutput {
    let mut pa = Panel::new(
        "(a) α_D, η_in* = 1, γ̇_m* = 2, γ̇_0/γ̇_m = 0.5",
        "t f_γ",
        "α_D",
    );
    let mut pb = Panel::new("(b) θ", "t f_γ", "θ/π");
    for (k, &f) in [0.01, 0.2].iter().enumerate() {
        if let Some(c) = trace(&model(1.0, 2.0, 1.0, f), [0.325, 0.1], 1, 400) {
            let l = format!("f_γ* = {f}");
            pa = pa.with(
                if k == 0 {
                    Series::line(l.clone(), c.tf.clone(), c.alpha)
                } else {
                    Series::dashed(l.clone(), c.tf.clone(), c.alpha)
                }
                .color(1 - k),
            );
            pb = pb.with(
                if k == 0 {
                    Series::line(l, c.tf, c.theta)
                } else {
                    Series::dashed(l, c.tf, c.theta)
                }
                .color(1 - k),
            );
        }
    }
    let mut pc = Panel::new("(c) trajectories", "θ/π", "α_D");
    for (k, &r) in [0.01, 0.1, 0.2, 0.5].iter().enumerate() {
        if let Some(c) = trace(&model(1.0, 2.0, 1.0, r * 2.0), [0.325, 0.1], 1, 400) {
            pc = pc.with(Series::line(format!("f_γ/γ̇_m = {r}"), c.theta, c.alpha).color(k));
        }
    }
    let (mut claims, reading) = locking_claims();
    let method = default_method();
    let mut pd = Panel::new(
        "(d) return map, η_in* = 8, γ̇_m* = 10, γ̇_0* = 5",
        "θ_n/π",
        "θ_{n+1}/π",
    );
    // Drawn at the model frequency the decided reading of Sec. VI's axis implies (printed
    // f/gamma_m over its divisor), sampled once per shear period of the model.
    for (k, &r) in [0.1, 0.15].iter().enumerate() {
        let f = 10.0 * r / reading.divisor;
        let m = model(8.0, 10.0, 5.0, f);
        let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
        if let Ok(pts) = return_map(&map, [0.325, 0.0], 300, 400) {
            if r == 0.15 {
                claims.push(intermittency_claim(&pts, r, reading));
            }
            // Reduce theta_n to [-1/2, 1/2) and shift theta_{n+1} by the same multiple of pi.
            let (x, y): (Vec<f64>, Vec<f64>) = pts
                .iter()
                .map(|(a, b)| {
                    let s = (a + 0.5).floor();
                    (a - s, b - s)
                })
                .unzip();
            pd = pd.with(
                Series::points(
                    format!("f_γ/γ̇_m = {r} (printed; model {})", r / reading.divisor),
                    x,
                    y,
                )
                .color(1 - k),
            );
        }
    }
    let line = |d: f64| (vec![-0.5, 0.5], vec![-0.5 - d, 0.5 - d]);
    let (x1, y1) = line(1.0);
    let (x2, y2) = line(2.0);
    pd = pd
        .with(Series::line("θ_{n+1} = θ_n − π", x1, y1).color(5))
        .with(Series::dashed("θ_{n+1} = θ_n − 2π", x2, y2).color(5));
    claims.push(Claim::new(
        "Fig. 10d caption: gamma_0/gamma_m = 5 (text: gamma_0 = 5 with gamma_m = 10, i.e. 0.5)",
        "5 (caption) vs 0.5 (text)",
        "used gamma_0 = 5, gamma_m = 10 (the text's)".into(),
        "eta = 8",
        false,
        "the caption and Sec. VI disagree; with gamma_0/gamma_m = 5 the shear reverses, unlike the Sec. VI premise 0 < gamma_0 < gamma_m",
    ));
    (
        Figure::new("fig10", "Fig. 10: finite mean shear", 2)
            .with(pa)
            .with(pb)
            .with(pc)
            .with(pd),
        claims,
    )
}

/// Sec. VI / Fig. 10d: at printed f/gamma_m = 0.15 the dynamics is intermittent: theta_{n+1}
/// approaches theta_n - pi at theta_n ~ 0 without touching it, so the vesicle stays near
/// theta = 0 at t = n/f for many periods (laminar phases, each step close to -pi) and escapes
/// now and then. From the return map `pts` (theta_n/pi, theta_{n+1}/pi, unwrapped).
fn intermittency_claim(pts: &[(f64, f64)], r: f64, reading: Reading) -> Claim {
    // gap to the line theta_{n+1} = theta_n - pi, and theta_n reduced to [-1/2, 1/2)
    let steps: Vec<(f64, f64)> = pts
        .iter()
        .map(|(a, b)| (b - a + 1.0, a - (a + 0.5).floor()))
        .collect();
    let (gap, at) = steps.iter().fold((f64::INFINITY, f64::NAN), |m, s| {
        if s.0.abs() < m.0 {
            (s.0.abs(), s.1)
        } else {
            m
        }
    });
    // laminar: steps within 0.05 (theta/pi) of -pi (our threshold, the reading precision of
    // the figure); phases of at least 5 consecutive such steps
    let mut phases: Vec<(usize, f64)> = Vec::new();
    let mut run: Vec<f64> = Vec::new();
    for s in steps.iter().chain(std::iter::once(&(f64::INFINITY, 0.0))) {
        if s.0.abs() < 0.05 {
            run.push(s.1.abs());
        } else {
            if run.len() >= 5 {
                phases.push((run.len(), run.iter().sum::<f64>() / run.len() as f64));
            }
            run.clear();
        }
    }
    let near_zero = phases.iter().all(|p| p.1 < 0.1);
    let longest = phases.iter().map(|p| p.0).max().unwrap_or(0);
    Claim::new(
        "Sec. VI / Fig. 10d: at f/gamma_m = 0.15 the dynamics is intermittent: theta_{n+1} approaches theta_n - pi at theta_n = 0 without contact, the vesicle is trapped near theta = 0 at t = n/f and escapes intermittently",
        "approach without contact; trapped at theta = 0, escapes",
        format!(
            "closest approach to theta_n+1 = theta_n - pi: {gap:.2e} pi at theta_n = {} pi; {} laminar phases (longest {longest} periods) of {} return-map points",
            fx(at, 3),
            phases.len(),
            pts.len()
        ),
        &format!(
            "eta = 8, gamma_m = 10, gamma_0 = 5, printed f/gamma_m = {r} (reading {}: model {})",
            reading.name,
            r / reading.divisor
        ),
        gap > 1e-6 && phases.len() >= 2 && near_zero && at.abs() < 0.1,
        "the return map of panel (d) after 300 periods; laminar phase = at least 5 consecutive periods with theta_{n+1} - theta_n within 0.05 pi of -pi; agree = never on the line (gap > 1e-6, above the map's integration error), at least two laminar phases (trapped, then escaping, then trapped again), all with mean |theta_n| < 0.1 pi, and the closest approach at |theta_n| < 0.1 pi",
    )
}

/// A reading of the frequency axis of Sec. VI: the model's `f/gamma_m` is the printed value
/// over `divisor`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Reading {
    name: &'static str,
    divisor: f64,
    what: &'static str,
}

/// The two readings tested. A: the printed `f/gamma_m` is the model's, and `f_TB = f` means
/// `rho = -1/2` (the paper's `f_TB` then counts two per pi-rotation). B: the printed value is
/// twice the model's (every printed frequency, `f_TB` included, is twice the model's), so
/// `f_TB = k f` means `rho = -k` (one pi-rotation per tumble). In both `rho = -k d / 2` with
/// `d` the divisor; the window centres cannot tell the readings apart (`rho ~ 1/f`), the
/// edges and widths can.
const READINGS: [Reading; 2] = [
    Reading {
        name: "A",
        divisor: 1.0,
        what: "printed f/gamma_m = the model's",
    },
    Reading {
        name: "B",
        divisor: 2.0,
        what: "printed f/gamma_m = twice the model's",
    },
];

/// The paper's two locking windows of Sec. VI (`f_TB = k f`, printed edges).
const PAPER_WINDOWS: [(i64, f64, f64); 2] = [(1, 0.1522, 0.1542), (2, 0.0764, 0.0768)];

/// Agreement of an edge: 2 units of the printed last digit (1e-4) of `f/gamma_m`.
const EDGE_TOL: f64 = 2e-4;

/// `rho = -k d / 2` as `(winding, periods)` in lowest terms.
fn rotation(k: i64, divisor: f64) -> (i64, usize) {
    let (n, m) = (-k * divisor.round() as i64, 2i64);
    if n % 2 == 0 {
        (n / 2, 1)
    } else {
        (n, m as usize)
    }
}

/// The Sec. VI locking claims under both readings of the frequency axis, and the reading
/// decided (the one whose edges reproduce both printed windows; A when neither or both do).
fn locking_claims() -> (Vec<Claim>, Reading) {
    let fam = |f: f64| model(8.0, 10.0, 5.0, f);
    let method = default_method();
    // Newton is kept away from the near-sphere region (alpha < 0.05), where B ~ 1/alpha makes
    // the map stiff; the TB cycles here have alpha > 0.1.
    let bounds = (0.05, alpha_bounds().1);
    // (model centre f/gamma_m, rotation): the distinct windows the two readings ask for
    // (A's rho = -1 at 0.0766 is B's rho = -1 at 0.1532 / 2).
    let mut wanted: Vec<(f64, (i64, usize))> = Vec::new();
    for r in READINGS {
        for (k, lo, hi) in PAPER_WINDOWS {
            let key = (0.5 * (lo + hi) / r.divisor, rotation(k, r.divisor));
            if !wanted
                .iter()
                .any(|w| w.1 == key.1 && (w.0 - key.0).abs() < 1e-9)
            {
                wanted.push(key);
            }
        }
    }
    let windows: Vec<_> = wanted
        .par_iter()
        .map(|&(c, rot)| {
            let w = locking_window(&fam, &method, 10.0 * c, [0.3, 0.0], rot, 600, bounds, 1e-7);
            let edges = w
                .as_ref()
                .ok()
                .and_then(|w| Some((w.low.frequency? / 10.0, w.high.frequency? / 10.0)));
            let note = match (&w, edges) {
                (_, Some(_)) => String::new(),
                (Ok(w), None) => format!(
                    "locked at the centre, edges not found ({}; {})",
                    w.low.status, w.high.status
                ),
                (Err(e), _) => e.to_string(),
            };
            ((c, rot), edges, note)
        })
        .collect();
    // Printed-unit edges of paper window `k` under reading `r`.
    let printed = |r: &Reading, k: i64, centre: f64| {
        let rot = rotation(k, r.divisor);
        let (_, e, note) = windows
            .iter()
            .find(|w| w.0 .1 == rot && (w.0 .0 - centre / r.divisor).abs() < 1e-9)
            .expect("computed above");
        (
            rot,
            e.map(|(a, b)| (a * r.divisor, b * r.divisor)),
            note.clone(),
        )
    };
    let matches = |r: &Reading| {
        PAPER_WINDOWS.iter().all(|&(k, lo, hi)| {
            printed(r, k, 0.5 * (lo + hi))
                .1
                .is_some_and(|(a, b)| (a - lo).abs() < EDGE_TOL && (b - hi).abs() < EDGE_TOL)
        })
    };
    let fits: Vec<&Reading> = READINGS.iter().filter(|r| matches(r)).collect();
    let decided = if fits.len() == 1 {
        *fits[0]
    } else {
        READINGS[0]
    };
    let describe = |r: &Reading, k: i64, centre: f64| {
        let ((n, m), e, note) = printed(r, k, centre);
        match e {
            Some((a, b)) => format!(
                "reading {} ({}; rho = {n}/{m}, model f/gamma_m {}..{}): printed {} < f/gamma_m < {} (width {:.1e})",
                r.name, r.what, fx(a / r.divisor, 5), fx(b / r.divisor, 5), fx(a, 5), fx(b, 5), b - a
            ),
            None => format!("reading {} ({}; rho = {n}/{m}): {note}", r.name, r.what),
        }
    };
    let mut claims = Vec::new();
    for (k, lo, hi) in PAPER_WINDOWS {
        let centre = 0.5 * (lo + hi);
        let label = if k == 1 {
            "f_TB = f".to_string()
        } else {
            format!("f_TB = {k} f")
        };
        let (_, e, note) = printed(&decided, k, centre);
        let both = READINGS
            .iter()
            .map(|r| describe(r, k, centre))
            .collect::<Vec<_>>()
            .join("; ");
        claims.push(Claim::new(
            &format!("Sec. VI: locking window {label}"),
            &format!("{lo} < f/gamma_m < {hi} (width {:.1e})", hi - lo),
            match e {
                Some((a, b)) => format!("reading {}: {} < f/gamma_m < {} (width {:.1e})", decided.name, fx(a, 5), fx(b, 5), b - a),
                None => note,
            },
            "eta = 8, gamma_m = 10, gamma_0 = 5",
            e.is_some_and(|(a, b)| (a - lo).abs() < EDGE_TOL && (b - hi).abs() < EDGE_TOL),
            format!("{both}. Locked cycle by Newton on P^m with winding n at the window centre, edges as its folds by continuation in f (bracket 1e-8 in f/gamma_m; examples/rotation_sweep.rs shows the same plateaus); agree = both edges of the decided reading within 2e-4 (2 units of the printed last digit)"),
        ));
        claims.push(Claim::new(
            &format!("Sec. VI: centre of the locking window {label}"),
            &fx(centre, 4),
            e.map_or("-".into(), |(a, b)| fx(0.5 * (a + b), 5)),
            "eta = 8, gamma_m = 10, gamma_0 = 5",
            e.is_some_and(|(a, b)| (0.5 * (a + b) - centre).abs() < 1e-4),
            format!("midpoint of the decided reading's edges (reading {}) against the paper's; agree = within 1e-4 (one unit of the printed last digit). Both readings put a window at this centre (rho ~ 1/f), so the centre does not decide the reading", decided.name),
        ));
    }
    let summary = READINGS
        .iter()
        .map(|r| {
            let per = PAPER_WINDOWS
                .iter()
                .map(|&(k, lo, hi)| {
                    let (_, e, _) = printed(r, k, 0.5 * (lo + hi));
                    e.map_or("no window".into(), |(a, b)| {
                        format!("edge offsets {:+.1e}, {:+.1e}", a - lo, b - hi)
                    })
                })
                .collect::<Vec<_>>()
                .join(" / ");
            format!("{}: {per}", r.name)
        })
        .collect::<Vec<_>>()
        .join("; ");
    claims.push(Claim::new(
        "Sec. VI: reading of the frequency axis (the printed f/gamma_m is the model's, A, or twice it, B)",
        "not stated",
        if fits.len() == 1 {
            format!("reading {} ({})", decided.name, decided.what)
        } else {
            format!("undecided: {} readings reproduce both windows", fits.len())
        },
        "eta = 8, gamma_m = 10, gamma_0 = 5",
        fits.len() == 1,
        format!("{summary} (paper window f_TB = f, then f_TB = 2 f). agree = exactly one reading puts both edges of both printed windows within 2e-4; Fig. 10d is drawn at the decided reading's model frequency"),
    ));
    claims.push(other_windows_claim(&decided, &windows, bounds));
    (claims, decided)
}

/// Sec. VI: "other synchronizations have much narrower regions". Under the decided reading,
/// the windows `f_TB = k f` for `k = 1/2, 3/2, 3` (printed centre `0.1532 / k`, where the
/// printed windows put `k = 1, 2`; `rho ~ 1/f`), located like the paper's two, their printed
/// widths against the narrower of those two. `computed` holds the windows already located
/// (model centre, rotation, edges in model f/gamma_m).
fn other_windows_claim(r: &Reading, computed: &[Located], bounds: (f64, f64)) -> Claim {
    let fam = |f: f64| model(8.0, 10.0, 5.0, f);
    let method = default_method();
    // rho = -k d / 2 for k = p/q: theta turns by -p d pi every 2 q periods (lowest terms)
    let rho = |p: i64, q: i64| {
        let (n, m) = (-p * r.divisor.round() as i64, 2 * q);
        let g = gcd(n.abs(), m);
        (n / g, (m / g) as usize)
    };
    let width_of = |c: f64, rot: (i64, usize)| -> Result<f64, String> {
        if let Some((_, e, note)) = computed
            .iter()
            .find(|w| w.0 .1 == rot && (w.0 .0 - c).abs() < 1e-9)
        {
            return e.map(|(a, b)| (b - a) * r.divisor).ok_or(note.clone());
        }
        let w = locking_window(&fam, &method, 10.0 * c, [0.3, 0.0], rot, 600, bounds, 1e-7)
            .map_err(|e| e.to_string())?;
        match (w.low.frequency, w.high.frequency) {
            (Some(a), Some(b)) => Ok((b - a) / 10.0 * r.divisor),
            _ => Err(format!(
                "edges not found ({}; {})",
                w.low.status, w.high.status
            )),
        }
    };
    let paper: Vec<Result<f64, String>> = PAPER_WINDOWS
        .iter()
        .map(|&(k, lo, hi)| width_of(0.5 * (lo + hi) / r.divisor, rho(k, 1)))
        .collect();
    let others: Vec<((i64, i64), Result<f64, String>)> = [(1i64, 2i64), (3, 2), (3, 1)][..]
        .par_iter()
        .map(|&(p, q)| {
            let printed_centre = 0.1532 * q as f64 / p as f64;
            ((p, q), width_of(printed_centre / r.divisor, rho(p, q)))
        })
        .collect();
    let narrowest_paper = paper
        .iter()
        .filter_map(|w| w.as_ref().ok())
        .fold(f64::INFINITY, |m, w| m.min(*w));
    let show = |w: &Result<f64, String>| match w {
        Ok(w) => format!("{w:.1e}"),
        Err(e) => format!("not located: {e}"),
    };
    let agree = paper.iter().all(Result::is_ok)
        && others
            .iter()
            .all(|(_, w)| w.as_ref().is_ok_and(|w| *w < narrowest_paper));
    Claim::new(
        "Sec. VI: other synchronizations have much narrower regions",
        "much narrower than the two windows",
        format!(
            "printed widths (reading {}): f_TB = f {}, f_TB = 2 f {}; others: {}",
            r.name,
            show(&paper[0]),
            show(&paper[1]),
            others
                .iter()
                .map(|((p, q), w)| {
                    let k = if *q == 1 { format!("{p}") } else { format!("{p}/{q}") };
                    let (n, m) = rho(*p, *q);
                    format!("f_TB = {k} f (rho = {n}/{m}) {}", show(w))
                })
                .collect::<Vec<_>>()
                .join(", ")
        ),
        "eta = 8, gamma_m = 10, gamma_0 = 5",
        agree,
        "each window located like the paper's two (locked cycle by Newton on P^m at the centre guessed from rho ~ 1/f, edges as its folds, bracket 1e-8 in f/gamma_m), widths in printed units; agree = every other window located and narrower than the narrower of the paper's two (a window not located at the centre rho ~ 1/f predicts is either absent or narrower than that guess's error; it gives no width, and the row then reads no)",
    )
}

/// A located window: (model centre f/gamma_m, rotation), its edges in model f/gamma_m, and
/// why they are missing.
type Located = ((f64, (i64, usize)), Option<(f64, f64)>, String);

/// Greatest common divisor (`gcd(0, m) = m`).
fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a.max(1)
    } else {
        gcd(b, a % b)
    }
}

pub(super) fn fig11(tick: &(dyn Fn() + Sync)) -> FigureOutput {
    let freqs = log_frequencies(0.003, 3.0, 24);
    let method = default_method();
    let conv = ConvergenceOptions {
        max_periods: 1500,
        ..ConvergenceOptions::default()
    };
    let mut pa = Panel::new("(a) max / min α_D", "f_γ*", "α_D");
    let mut pb = Panel::new("(b) max / min θ", "f_γ*", "θ/π");
    let mut pc = Panel::new(
        "(c) time of max α_D (solid), min θ (dashed)",
        "f_γ*",
        "t f_γ",
    );
    for p in [&mut pa, &mut pb, &mut pc] {
        p.log_x = true;
    }
    let mut claims = Vec::new();
    let mut delays = Vec::new();
    let mut sets: Vec<(f64, f64, Vec<CycleMeasures>)> = Vec::new();
    for (k, &(gm, r)) in [(2.0, 0.05), (2.0, 0.25), (1.0, 0.25)].iter().enumerate() {
        let g0 = gm * r;
        let ms = sweep(
            &|f| model(1.0, gm, g0, f),
            &method,
            &freqs,
            [0.325, 0.1],
            false,
            &conv,
            400,
            Window::Full,
            tick,
        );
        let col = |g: fn(&CycleMeasures) -> f64| ms.iter().map(g).collect::<Vec<f64>>();
        let l = format!("({gm}, {r})");
        pa = pa
            .with(Series::line(format!("{l} max"), freqs.clone(), col(|m| m.alpha_max)).color(k))
            .with(Series::dashed(format!("{l} min"), freqs.clone(), col(|m| m.alpha_min)).color(k));
        pb = pb
            .with(Series::line(format!("{l} max"), freqs.clone(), col(|m| m.theta_max)).color(k))
            .with(Series::dashed(format!("{l} min"), freqs.clone(), col(|m| m.theta_min)).color(k));
        pc = pc
            .with(
                Series::line(
                    format!("{l} t(α max)"),
                    freqs.clone(),
                    col(|m| m.t_alpha_max),
                )
                .color(k),
            )
            .with(
                Series::dashed(
                    format!("{l} t(θ min)"),
                    freqs.clone(),
                    col(|m| m.t_theta_min),
                )
                .color(k),
            );
        let (lo, hi) = (&ms[0], &ms[ms.len() - 1]);
        claims.push(Claim::new(
            "Sec. VI: low f, alpha max/min at t = 0.25/f and 0.75/f; high f at 0.5/f and 1/f",
            "0.25, 0.75 -> 0.5, 1.0",
            format!(
                "f = {:.4}: {}, {}; f = {:.4}: {}, {}",
                lo.f,
                fx(lo.t_alpha_max, 3),
                fx(lo.t_alpha_min, 3),
                hi.f,
                fx(hi.t_alpha_max, 3),
                fx(hi.t_alpha_min, 3)
            ),
            &format!("eta = 1, gamma_m = {gm}, gamma_0/gamma_m = {r}"),
            (lo.t_alpha_max - 0.25).abs() < 0.05
                && (lo.t_alpha_min - 0.75).abs() < 0.05
                && (hi.t_alpha_max - 0.5).abs() < 0.07
                && (hi.t_alpha_min.rem_euclid(1.0)).min(1.0 - hi.t_alpha_min.rem_euclid(1.0))
                    < 0.07,
            "extrema over one period, 400 samples with parabolic refinement",
        ));
        delays.push((gm, r, hi.f, hi.theta_delay - hi.alpha_delay));
        sets.push((gm, r, ms));
    }
    claims.extend(mean_shear_response_claims(&sets, &freqs, &method));
    let period_fraction = |x: f64| x.rem_euclid(1.0);
    let (f_hi, frac) = (delays[1].2, period_fraction(delays[1].3));
    claims.push(Claim::new(
        "Sec. VI: the phase delay between alpha and theta approaches pi/4 as f/gamma_m increases",
        "pi/4 = 0.785 rad (1/8 period)",
        format!(
            "{} rad = {} period at f/gamma_m = {:.2} ({} and {} period for (gamma_m, gamma_0/gamma_m) = (2, 0.05), (1, 0.25))",
            fx(frac * 2.0 * std::f64::consts::PI, 3),
            fx(frac, 3),
            f_hi / 2.0,
            fx(period_fraction(delays[0].3), 3),
            fx(period_fraction(delays[2].3), 3)
        ),
        "eta = 1, gamma_m = 2, gamma_0/gamma_m = 0.25",
        (frac - 0.125).abs() < 0.02,
        "phase of the fundamental Fourier coefficient of -theta minus that of alpha. Ours tends to a quarter period, as the linearisation predicts: at the TT fixed point -1 + B cos 2 theta_0 = 0, so theta responds to the shear only through alpha and lags it like an integral at high f. The printed pi/4 equals a quarter period only if a period counts pi (MODEL.md: depends on how a phase is counted)",
    ));
    let amps: Vec<f64> = (1..=19).map(|k| 0.1 * k as f64).collect();
    let mut pd = Panel::new("(d) max / min θ vs γ̇_0*, γ̇_m* = 2", "γ̇_0*", "θ/π");
    let mut grows = Vec::new();
    for (k, &f) in [0.01, 0.1, 0.5].iter().enumerate() {
        let ms: Vec<CycleMeasures> = amps
            .par_iter()
            .map(|&g0| {
                let m = model(1.0, 2.0, g0, f);
                let map = StroboscopicMap::new(&m, &method).expect("oscillatory shear");
                let r = vesicle_ks::analysis::response::measure(
                    &map,
                    [0.325, 0.1],
                    &conv,
                    400,
                    Window::Full,
                );
                tick();
                r
            })
            .collect();
        let ptp: Vec<f64> = ms.iter().map(|m| m.theta_max - m.theta_min).collect();
        grows.push((
            f,
            ptp.windows(2).all(|w| w[1] > w[0]),
            ptp[0],
            ptp[ptp.len() - 1],
        ));
        pd = pd
            .with(
                Series::line(
                    format!("f_γ* = {f} max"),
                    amps.clone(),
                    ms.iter().map(|m| m.theta_max).collect(),
                )
                .color(k),
            )
            .with(
                Series::dashed(
                    format!("f_γ* = {f} min"),
                    amps.clone(),
                    ms.iter().map(|m| m.theta_min).collect(),
                )
                .color(k),
            );
    }
    claims.push(Claim::new(
        "Sec. V: the amplitudes grow with gamma_0 (Fig. 11d)",
        "increasing with gamma_0",
        grows
            .iter()
            .map(|(f, _, a, b)| {
                format!(
                    "f = {f}: peak-to-peak theta/pi {} at gamma_0 = 0.1 to {} at 1.9",
                    fx(*a, 4),
                    fx(*b, 4)
                )
            })
            .collect::<Vec<_>>()
            .join("; "),
        "eta = 1, gamma_m = 2, gamma_0 = 0.1..1.9",
        grows.iter().all(|g| g.1),
        "the cycles of panel (d); agree = peak-to-peak theta strictly increasing along the gamma_0 grid at each of the three f",
    ));
    (Figure::new("fig11", "Fig. 11: TT phase with finite mean shear: (a)-(c) vs f for (gamma_m, gamma_0/gamma_m); (d) vs gamma_0", 2).with(pa).with(pb).with(pc).with(pd), claims)
}

/// The Sec. V statements on the response with finite mean shear (`0 < gamma_0 < gamma_m`),
/// from the frequency sweeps of Fig. 11a-c (`sets`: `(gamma_m, gamma_0/gamma_m, measures)`),
/// plus an attractor search for the single limit cycle.
fn mean_shear_response_claims<I: vesicle_ks::integrate::Integrator + Sync>(
    sets: &[(f64, f64, Vec<CycleMeasures>)],
    freqs: &[f64],
    method: &I,
) -> Vec<Claim> {
    let ok = |m: &CycleMeasures| m.status == MeasureStatus::Ok;
    let mut claims = Vec::new();
    // amplitudes fall with f: peak-to-peak alpha and theta non-increasing along the f grid
    // (1e-6 allows the convergence tolerance 1e-7 of each cycle's start on both ends)
    let falls: Vec<String> = sets
        .iter()
        .map(|(gm, r, ms)| {
            let mono = |g: fn(&CycleMeasures) -> f64| {
                ms.windows(2)
                    .filter(|w| ok(&w[0]) && ok(&w[1]))
                    .all(|w| g(&w[1]) <= g(&w[0]) + 1e-6)
            };
            let a = mono(|m| m.alpha_max - m.alpha_min);
            let t = mono(|m| m.theta_max - m.theta_min);
            format!(
                "({gm}, {r}): alpha {}, theta {}",
                if a { "falls" } else { "not monotone" },
                if t { "falls" } else { "not monotone" }
            )
        })
        .collect();
    claims.push(Claim::new(
        "Sec. V: the amplitudes of alpha and theta decrease with increasing f",
        "decreasing with f",
        falls.join("; "),
        "eta = 1, (gamma_m, gamma_0/gamma_m) of Fig. 11",
        falls.iter().all(|s| !s.contains("not")),
        "peak-to-peak alpha and theta/pi of the measured cycles along the f grid of Fig. 11a-b; agree = non-increasing (within 1e-6) for every set",
    ));
    // theta lags more than alpha
    let lag: Vec<(f64, f64, f64, f64)> = sets
        .iter()
        .map(|(gm, r, ms)| {
            let d: Vec<f64> = ms
                .iter()
                .filter(|m| ok(m))
                .map(|m| m.theta_delay - m.alpha_delay)
                .collect();
            let lo = d.iter().copied().fold(f64::INFINITY, f64::min);
            (*gm, *r, lo, d.last().copied().unwrap_or(f64::NAN))
        })
        .collect();
    claims.push(Claim::new(
        "Sec. V: theta shows greater delays than alpha",
        "theta delay > alpha delay",
        lag.iter()
            .map(|(gm, r, lo, hi)| format!("({gm}, {r}): theta - alpha delay from {} (min over f) to {} period at the highest f", fx(*lo, 4), fx(*hi, 3)))
            .collect::<Vec<_>>()
            .join("; "),
        "eta = 1, (gamma_m, gamma_0/gamma_m) of Fig. 11",
        lag.iter().all(|(_, _, lo, hi)| *lo > -1e-3 && *hi > 0.01),
        "phase delays (fundamental Fourier coefficient) of -theta and of alpha behind sin(2 pi f t), 400 samples per period; agree = theta's delay at least alpha's at every f (1e-3 period for the sampling) and larger by > 0.01 period at the highest f",
    ));
    // delays almost independent of gamma_0 and gamma_m
    let spread = |g: fn(&CycleMeasures) -> f64| {
        (0..freqs.len())
            .filter_map(|i| {
                let v: Vec<f64> = sets
                    .iter()
                    .filter_map(|(_, _, ms)| ms.get(i).filter(|m| ok(m)).map(g))
                    .collect();
                (v.len() == sets.len()).then(|| {
                    let (lo, hi) = v
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                            (l.min(x), h.max(x))
                        });
                    (hi - lo, freqs[i])
                })
            })
            .fold((0.0f64, f64::NAN), |m, x| if x.0 > m.0 { x } else { m })
    };
    let (sa, fa) = spread(|m| m.alpha_delay);
    let (st, ft) = spread(|m| m.theta_delay);
    claims.push(Claim::new(
        "Sec. V: the delays are almost independent of gamma_0 and gamma_m",
        "almost independent",
        format!(
            "largest spread over the three sets: alpha delay {} period (at f = {}), theta delay {} period (at f = {})",
            fx(sa, 4),
            fx(fa, 4),
            fx(st, 4),
            fx(ft, 4)
        ),
        "eta = 1, (gamma_m, gamma_0/gamma_m) = (2, 0.05), (2, 0.25), (1, 0.25)",
        sa < 0.05 && st < 0.05,
        "phase delays at each f of the grid, all three sets measured; agree = spread below 0.05 period (the separation at which Fig. 11c's lines would read as distinct)",
    ));
    // oscillation about the steady state at gamma_m (smallest relative amplitude)
    if let Some((gm, r, ms)) = sets.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
        let v = Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        };
        let ss = vesicle_ks::analysis::steady::classify(&PaperFitV09, v, *gm).ok();
        let (a_ss, t_ss) = (
            ss.as_ref().and_then(|s| s.alpha_ss).unwrap_or(f64::NAN),
            ss.as_ref().and_then(|s| s.theta_ss).unwrap_or(f64::NAN) / std::f64::consts::PI,
        );
        let worst = ms
            .iter()
            .filter(|m| ok(m))
            .map(|m| {
                let ca = (0.5 * (m.alpha_max + m.alpha_min) - a_ss).abs()
                    / (m.alpha_max - m.alpha_min).max(1e-12);
                let ct = (0.5 * (m.theta_max + m.theta_min) - t_ss).abs()
                    / (m.theta_max - m.theta_min).max(1e-12);
                ca.max(ct)
            })
            .fold(0.0f64, f64::max);
        claims.push(Claim::new(
            "Sec. V: alpha and theta oscillate around their steady values at gamma = gamma_m",
            "around the steady state at gamma_m",
            format!(
                "steady alpha {} theta/pi {} at gamma = {gm}; the cycles' mid-range lies within {} of their peak-to-peak from it (worst f)",
                fx(a_ss, 4),
                fx(t_ss, 4),
                fx(worst, 3)
            ),
            &format!("eta = 1, gamma_m = {gm}, gamma_0/gamma_m = {r}"),
            worst < 0.1,
            "steady TT fixed point by Newton at gamma_m; mid-range (max + min)/2 of each measured cycle of Fig. 11a-b; agree = within 10% of the peak-to-peak at every f (a second-order shift of the centre, O(amplitude^2), is 5% at this gamma_0/gamma_m)",
        ));
    }
    // a single limit cycle even at high f (gamma_m = 2, gamma_0 = 1)
    let counts: Vec<(f64, usize, usize)> = [0.02, 0.2, 1.0]
        .iter()
        .map(|&f| {
            let m = model(1.0, 2.0, 1.0, f);
            let map = StroboscopicMap::new(&m, method).expect("oscillatory shear");
            let init = rest_starts(12);
            let t = find_attractors(&map, &m.shear, &init, &AttractorOptions::default(), &|| {});
            (
                f,
                t.attractors.len(),
                t.unconverged + t.failed.iter().map(|x| x.1).sum::<usize>(),
            )
        })
        .collect();
    claims.push(Claim::new(
        "Sec. V: with 0 < gamma_0 < gamma_m only one limit cycle exists, even at high f",
        "one",
        counts
            .iter()
            .map(|(f, n, u)| format!("f = {f}: {n} (unconverged or failed {u})"))
            .collect::<Vec<_>>()
            .join("; "),
        "eta = 1, gamma_m = 2, gamma_0 = 1, 12 initial angles at alpha = 0.325",
        counts.iter().all(|c| c.1 == 1 && c.2 == 0),
        "attractor search (cap 4000 periods); agree = exactly one attractor and every initial angle reaches it",
    ));
    claims
}
