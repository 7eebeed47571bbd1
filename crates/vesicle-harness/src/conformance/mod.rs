//! The conformance pack of `CONFORMANCE.md` (issue 28, item 9): standard initial-value
//! problems with closed-form solutions or published reference values, run by every
//! integrator of the kernel through its public [`Integrator`] trait.
//!
//! * **Non-stiff** (DETEST A1-A5, B1-B5, D1-D5, E1-E5 on `[0, 20]`): `dop853`, `verner7`,
//!   `verner9` and `tsit45` at rtol 1e-6, 1e-9 and 1e-12 with `atol = 1e-3 rtol`; `rk4` at the
//!   fixed step `dt = 1/128` (2560 steps; a binary fraction, so every step lands on the grid).
//! * **Stiff** (Robertson to 1e11, HIRES, Van der Pol with eps = 1e-6, OREGO): `bdf`,
//!   `esdirk34` and `tr_bdf2` at rtol 1e-6 and 1e-8, with `atol = rtol` times a per-problem
//!   factor ([`problems::Problem::atol_per_rtol`]: 1e-8 for Robertson, whose y1 and y2 end at
//!   2e-8 and 8e-14; 1e-4 for HIRES; 1 for Van der Pol and OREGO); `dop853` on Van der Pol and
//!   HIRES with a bound of [`EXPLICIT_STIFF_MAX_STEPS`] steps, to show what an explicit method
//!   costs there (a run that exceeds it is a row with its error).
//!
//! **References.** Each component is [`Ref::Exact`] (a closed form evaluated here,
//! [`exact`]), [`Ref::Published`] (quoted from `CONFORMANCE.md`) or
//! [`Ref::PublishedAbsolute`] (published, accurate only absolutely). No expected value comes
//! from an integrator of the kernel. [`ConformanceReport::reference_checks`] compares every
//! closed form with the published number the file quotes for it.
//!
//! **Budget** (the verdict of a row: `max abs error <= budget`).
//! * Adaptive methods: every accepted step keeps its local error estimate within
//!   `atol + rtol |y_i|` in the RMS norm over the `N` components, so each component's local
//!   error estimate is at most `sqrt(N) (atol + rtol |y_i|)`. The global error is the sum of
//!   the local errors, each carried to the end by the flow's propagator; for a flow that does
//!   not amplify them (|propagator| <= 1) the sum of `steps` local errors is bounded by
//!   `sqrt(N) * steps * max_i (atol + rtol yhat_i)`, with `yhat_i` the largest |y_i| seen (the
//!   initial state, the reference, and a scale pass of [`SCALE_STOPS`] samples). Local
//!   extrapolation (the propagated solution is the higher-order one, the estimate the
//!   lower-order one's error) makes this conservative; the bound ignores amplification by the
//!   flow, which is real on some problems (Kepler's phase error grows linearly, the Van der
//!   Pol and OREGO relaxations amplify at the fronts): there a row may fail, and that is
//!   reported as a failure, not hidden by a factor.
//! * `rk4`: twice the Richardson estimate of its error, `2 * 16/15 * max |y(dt) - y(dt/2)|`
//!   (order 4; the factor 2 covers the pre-asymptotic regime, as in `vesicle verify`), plus the
//!   round-off of `steps` steps, `steps * eps * yhat`.
//! * Every budget adds the reference's own accuracy ([`Ref::floor`]): 4 ulp for a closed form,
//!   one unit in the last printed digit of a published value, plus 1e-16 where the file calls
//!   the value accurate only absolutely.
//!
//! **Findings** ([`reference_checks`]): the closed forms confirm the file's mpmath values (A5,
//! B2, B5, D1, D5 with the decimal eccentricity, E1, E4, E5) and contradict the published A1
//! table value (by -2.7e-16), the published A5 (-1.8e-14), B3's y1 (-1.3e-16) and all three
//! B4 values (-5.4e-14, -9.8e-14, +1.2e-14; the closed form `r = 2 + cos t`, `y3 = sin t` was
//! also checked with mpmath's Taylor integrator at 22 digits). The D rows use the orbit of the
//! rounded `f64` initial state, which differs from the decimal-eccentricity solution by up to
//! 1.4e-14 at `t = 20` ([`exact::kepler_state`]).
//!
//! The pack costs about 0.3 s in release on the 2-core development machine
//! ([`ConformanceReport::wall_seconds`]).

pub mod exact;
pub mod problems;

use problems::{Counted, Problem, Ref, Set};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write;
use std::sync::atomic::Ordering;
use std::time::Instant;
use vesicle_ks::error::IntegrateError;
use vesicle_ks::integrate::registry::{adaptive, fixed};
use vesicle_ks::integrate::{Integrator, Method, Tolerances};

/// The tolerances of the non-stiff set.
pub const NONSTIFF_RTOLS: [f64; 3] = [1e-6, 1e-9, 1e-12];
/// `atol / rtol` on the non-stiff set (the DETEST states are O(1) to O(30)).
pub const NONSTIFF_ATOL_PER_RTOL: f64 = 1e-3;
/// The tolerances of the stiff set.
pub const STIFF_RTOLS: [f64; 2] = [1e-6, 1e-8];
/// The fixed step of `rk4` (its Richardson partner runs at `RK4_DT / 2`).
pub const RK4_DT: f64 = 1.0 / 128.0;
/// The adaptive explicit methods of the non-stiff set.
pub const NONSTIFF_METHODS: [&str; 4] = ["dop853", "verner7", "verner9", "tsit45"];
/// The implicit methods of the stiff set.
pub const STIFF_METHODS: [&str; 3] = ["bdf", "esdirk34", "tr_bdf2"];
/// The step bound of `dop853` on the stiff problems it is tried on (Van der Pol, HIRES).
pub const EXPLICIT_STIFF_MAX_STEPS: u64 = 200_000;
/// Samples of the scale pass that measures `yhat` (the largest |y_i| along the solution).
pub const SCALE_STOPS: usize = 64;

/// The verdict of a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Max abs error within the budget.
    Pass,
    /// Max abs error above the budget.
    Fail,
    /// The integrator returned an error (see `status`).
    Error,
}

/// One run: a problem, a method and its setting.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// Problem id (`A1`, ..., `Robertson`).
    pub problem: String,
    /// Registry name of the method.
    pub method: String,
    /// Relative tolerance (`None` for rk4).
    pub rtol: Option<f64>,
    /// Absolute tolerance (`None` for rk4).
    pub atol: Option<f64>,
    /// Step (rk4 only).
    pub dt: Option<f64>,
    /// Max over components of |y - y_ref| at the end (`None` if the run failed).
    pub max_abs_error: Option<f64>,
    /// Max over components of |y - y_ref| / |y_ref|.
    pub max_rel_error: Option<f64>,
    /// `max_abs_error / rtol` (tolerance proportionality; `None` for rk4).
    pub error_over_rtol: Option<f64>,
    /// Right-hand-side evaluations (counted by the problem, so also for failed runs).
    pub rhs_evals: u64,
    /// Jacobian evaluations.
    pub jac_evals: u64,
    /// Accepted steps (`None` if the run failed).
    pub steps: Option<u64>,
    /// Rejected steps.
    pub rejected: Option<u64>,
    /// The error budget (see the module docs).
    pub budget: Option<f64>,
    /// Pass, fail, or error.
    pub verdict: Verdict,
    /// `ok` or the integrator's error message.
    pub status: String,
    /// Where the reference comes from: `exact`, `published`, `published-absolute`, or a mix
    /// (`exact+published-absolute`).
    pub source: String,
    /// What the reference is.
    pub note: String,
    /// Seconds of the run.
    pub wall_seconds: f64,
}

/// A closed form checked against the value `CONFORMANCE.md` publishes for it.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceCheck {
    /// Problem and component (`D5 y3`).
    pub what: String,
    /// The closed form's value.
    pub exact: f64,
    /// The published text.
    pub published: String,
    /// `published - exact`.
    pub difference: f64,
    /// One unit in the last printed digit of the published value.
    pub last_digit: f64,
    /// Whether they agree within one unit of the last printed digit plus 4 ulp.
    pub agrees: bool,
    /// What the file says about the published value.
    pub note: String,
}

/// The whole pack.
#[derive(Debug, Clone, Serialize)]
pub struct ConformanceReport {
    /// Every run, problem by problem.
    pub rows: Vec<Row>,
    /// Closed forms against the published values.
    pub reference_checks: Vec<ReferenceCheck>,
    /// Wall-clock seconds of the whole pack.
    pub wall_seconds: f64,
}

/// One configured method of a problem's runs.
#[derive(Clone, Copy)]
struct Config {
    method: Method,
    rtol: Option<f64>,
    atol: Option<f64>,
}

/// The settings a problem is run at.
fn configs<const N: usize>(p: &Problem<N>) -> Vec<Config> {
    let adaptive_at = |names: &[&str], rtols: &[f64], factor: f64| -> Vec<Config> {
        rtols
            .iter()
            .flat_map(|&rtol| {
                names.iter().map(move |name| {
                    let atol = rtol * factor;
                    Config {
                        method: adaptive(name, Tolerances::new(rtol, atol)).expect("registry name"),
                        rtol: Some(rtol),
                        atol: Some(atol),
                    }
                })
            })
            .collect()
    };
    match p.set {
        Set::NonStiff => {
            let mut c = vec![Config {
                method: fixed("rk4", RK4_DT).expect("rk4 is in the registry"),
                rtol: None,
                atol: None,
            }];
            c.extend(adaptive_at(
                &NONSTIFF_METHODS,
                &NONSTIFF_RTOLS,
                p.atol_per_rtol,
            ));
            c
        }
        Set::Stiff => {
            let mut c = adaptive_at(&STIFF_METHODS, &STIFF_RTOLS, p.atol_per_rtol);
            if p.id == "HIRES" || p.id.starts_with("VdP") {
                c.extend(
                    adaptive_at(&["dop853"], &STIFF_RTOLS, p.atol_per_rtol)
                        .into_iter()
                        .map(|c| Config {
                            method: c.method.with_max_steps(EXPLICIT_STIFF_MAX_STEPS),
                            ..c
                        }),
                );
            }
            c
        }
    }
}

/// The stops of the scale pass: evenly spaced, or logarithmically from 1e-6 for a span
/// longer than 1e4 (Robertson).
fn scale_stops(t_end: f64) -> Vec<f64> {
    let n = SCALE_STOPS;
    if t_end > 1e4 {
        let (a, b) = (1e-6f64.ln(), t_end.ln());
        (1..=n)
            .map(|k| {
                if k == n {
                    t_end
                } else {
                    (a + (b - a) * k as f64 / n as f64).exp()
                }
            })
            .collect()
    } else {
        (1..=n).map(|k| t_end * k as f64 / n as f64).collect()
    }
}

/// `yhat_i`: the largest |y_i| of the initial state, the reference and a scale pass (`dop853`
/// at rtol 1e-8 on the non-stiff set, `bdf` at rtol 1e-6 on the stiff one). The scale pass only
/// sizes the budget; it is never an expected value.
fn y_scale<const N: usize>(p: &Problem<N>) -> [f64; N] {
    let mut s: [f64; N] = std::array::from_fn(|i| p.y0[i].abs().max(p.reference[i].value().abs()));
    let (name, rtol) = match p.set {
        Set::NonStiff => ("dop853", 1e-8),
        Set::Stiff => ("bdf", 1e-6),
    };
    let m = adaptive(name, Tolerances::new(rtol, rtol * p.atol_per_rtol)).expect("registry");
    if let Ok(sol) = Integrator::integrate(&m, &Counted::new(p), 0.0, p.y0, &scale_stops(p.t_end)) {
        for y in &sol.y {
            for i in 0..N {
                s[i] = s[i].max(y[i].abs());
            }
        }
    }
    s
}

fn source<const N: usize>(r: &[Ref; N]) -> String {
    let mut kinds: Vec<&str> = Vec::new();
    for k in r.iter().map(Ref::source) {
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    kinds.join("+")
}

/// `(max abs error, max rel error)` of `y` against the reference.
fn errors<const N: usize>(y: &[f64; N], r: &[Ref; N]) -> (f64, f64) {
    let mut abs = 0.0f64;
    let mut rel = 0.0f64;
    for i in 0..N {
        let (v, e) = (r[i].value(), (y[i] - r[i].value()).abs());
        abs = abs.max(e);
        if v != 0.0 {
            rel = rel.max(e / v.abs());
        }
    }
    if y.iter().any(|v| !v.is_finite()) {
        return (f64::NAN, f64::NAN);
    }
    (abs, rel)
}

fn run_one<const N: usize>(p: &Problem<N>, c: Config, yhat: &[f64; N]) -> Row {
    let field = Counted::new(p);
    let start = Instant::now();
    let result = Integrator::integrate(&c.method, &field, 0.0, p.y0, &[p.t_end]);
    let wall_seconds = start.elapsed().as_secs_f64();
    let floor = p.reference.iter().map(Ref::floor).fold(0.0, f64::max);
    let ymax = yhat.iter().copied().fold(0.0, f64::max);
    let mut row = Row {
        problem: p.id.to_string(),
        method: c.method.name().to_string(),
        rtol: c.rtol,
        atol: c.atol,
        dt: c.rtol.is_none().then_some(RK4_DT),
        max_abs_error: None,
        max_rel_error: None,
        error_over_rtol: None,
        rhs_evals: field.rhs.load(Ordering::Relaxed),
        jac_evals: field.jac.load(Ordering::Relaxed),
        steps: None,
        rejected: None,
        budget: None,
        verdict: Verdict::Error,
        status: "ok".to_string(),
        source: source(&p.reference),
        note: p.note.to_string(),
        wall_seconds,
    };
    let sol = match result {
        Ok(sol) => sol,
        Err(e) => {
            row.status = describe(&e);
            if let IntegrateError::TooManySteps { max_steps, .. } = e {
                row.steps = Some(max_steps);
            }
            return row;
        }
    };
    let y = sol.y[sol.y.len() - 1];
    let (abs, rel) = errors(&y, &p.reference);
    row.max_abs_error = Some(abs);
    row.max_rel_error = Some(rel);
    row.steps = Some(sol.stats.steps);
    row.rejected = Some(sol.stats.rejected);
    let budget = match (c.rtol, c.atol) {
        (Some(rtol), Some(atol)) => {
            row.error_over_rtol = Some(abs / rtol);
            let tol = yhat.iter().map(|&s| atol + rtol * s).fold(0.0, f64::max);
            (N as f64).sqrt() * sol.stats.steps.max(1) as f64 * tol + floor
        }
        _ => {
            // Richardson partner at dt/2.
            let half = fixed("rk4", RK4_DT / 2.0).expect("rk4");
            match Integrator::integrate(&half, &Counted::new(p), 0.0, p.y0, &[p.t_end]) {
                Ok(h) => {
                    let yh = h.y[h.y.len() - 1];
                    let diff = (0..N).map(|i| (y[i] - yh[i]).abs()).fold(0.0, f64::max);
                    2.0 * 16.0 / 15.0 * diff + sol.stats.steps as f64 * f64::EPSILON * ymax + floor
                }
                Err(_) => f64::NAN,
            }
        }
    };
    row.budget = Some(budget);
    row.verdict = if abs <= budget {
        Verdict::Pass
    } else {
        Verdict::Fail
    };
    row
}

/// The error's message, with where the run stopped.
fn describe(e: &IntegrateError) -> String {
    e.to_string()
}

fn run_problem<const N: usize>(p: &Problem<N>) -> Vec<Row> {
    let yhat = y_scale(p);
    configs(p)
        .into_par_iter()
        .map(|c| run_one(p, c, &yhat))
        .collect()
}

/// Closed forms against the published values of `CONFORMANCE.md`.
pub fn reference_checks() -> Vec<ReferenceCheck> {
    let mut out = Vec::new();
    let mut check = |what: &str, exact: f64, published: &str, note: &str| {
        let p: f64 = published.parse().expect("decimal literal");
        let unit = problems::last_digit_unit(published);
        let difference = p - exact;
        out.push(ReferenceCheck {
            what: what.to_string(),
            exact,
            published: published.to_string(),
            difference,
            last_digit: unit,
            agrees: difference.abs() <= unit + 4.0 * f64::EPSILON * exact.abs(),
            note: note.to_string(),
        });
    };
    let e20 = (-20f64).exp();
    check(
        "A1 y",
        e20,
        "2.061153353012535e-09",
        "one published table; the file: off by 2.7e-16",
    );
    let a5 = exact::a5();
    check(
        "A5 y",
        a5,
        "-0.78878266889640142",
        "the file's mpmath value",
    );
    check(
        "A5 y",
        a5,
        "-0.7887826688964196",
        "published; the file: off by ~1.8e-14",
    );
    let b2 = exact::b2(20.0);
    for (i, s) in ["1.0000000010305768", "1.0", "0.99999999896942319"]
        .iter()
        .enumerate()
    {
        check(
            &format!("B2 y{}", i + 1),
            b2[i],
            s,
            "published (mpmath check)",
        );
    }
    check(
        "B3 y1",
        e20,
        "2.061153488557776e-09",
        "published, absolute accuracy only",
    );
    let b4 = exact::b4(20.0);
    for (i, s) in [
        "0.9826950928005993",
        "2.198447081694832",
        "0.9129452507276399",
    ]
    .iter()
    .enumerate()
    {
        check(
            &format!("B4 y{}", i + 1),
            b4[i],
            s,
            "published, not rechecked in the file",
        );
    }
    let b5 = exact::jacobi_sn_cn_dn(20.0, 0.51);
    for (i, s) in [
        "-0.93965707987292038",
        "-0.34211777540007496",
        "0.74141265961999531",
    ]
    .iter()
    .enumerate()
    {
        check(
            &format!("B5 y{}", i + 1),
            b5[i],
            s,
            "the file's Jacobi elliptic values",
        );
    }
    // The published D values solve the problem with the decimal eccentricity; the pack's rows
    // use the orbit of the rounded initial state (see `exact::kepler_state`).
    let d1 = exact::kepler_decimal(1, 20.0);
    let d5 = exact::kepler_decimal(9, 20.0);
    for (i, s) in [
        "0.2198835352008397",
        "0.9427076846341813",
        "-0.9787659841058176",
        "0.3287977990962036",
    ]
    .iter()
    .enumerate()
    {
        check(
            &format!("D1 y{}", i + 1),
            d1[i],
            s,
            "published; the file: agrees to 16 digits",
        );
    }
    for (i, s) in [
        "-1.295266250987574",
        "0.4003938963792321",
        "-0.6775390924707566",
        "-0.1270838154278686",
    ]
    .iter()
    .enumerate()
    {
        check(
            &format!("D5 y{}", i + 1),
            d5[i],
            s,
            "published; the file: agrees to 16 digits",
        );
    }
    let e = problems::e_problems();
    let e1 = exact::e1(e[0].y0, 20.0);
    for (i, s) in ["0.14567236007282465", "-0.098835001955745781"]
        .iter()
        .enumerate()
    {
        check(
            &format!("E1 y{}", i + 1),
            e1[i],
            s,
            "published (mpmath check)",
        );
    }
    let e4 = exact::e4(0.032, 0.4, 20.0);
    for (i, s) in ["33.950914446465564", "0.27678226596728678"]
        .iter()
        .enumerate()
    {
        check(
            &format!("E4 y{}", i + 1),
            e4[i],
            s,
            "published (mpmath check)",
        );
    }
    let e5 = exact::e5_at_20();
    for (i, s) in ["14.117973905426255", "2.4"].iter().enumerate() {
        check(
            &format!("E5 y{}", i + 1),
            e5[i],
            s,
            "published (mpmath check)",
        );
    }
    out
}

/// Runs the whole pack (problems in sequence, each problem's runs on the thread pool).
pub fn run_pack() -> ConformanceReport {
    let start = Instant::now();
    let mut rows = Vec::new();
    for p in problems::a_problems() {
        rows.extend(run_problem(&p));
    }
    rows.extend(run_problem(&problems::b1()));
    for p in problems::b3_problems() {
        rows.extend(run_problem(&p));
    }
    for p in problems::d_problems() {
        rows.extend(run_problem(&p));
    }
    for p in problems::e_problems() {
        rows.extend(run_problem(&p));
    }
    rows.extend(run_problem(&problems::robertson()));
    rows.extend(run_problem(&problems::hires()));
    rows.extend(run_problem(&problems::van_der_pol()));
    rows.extend(run_problem(&problems::orego()));
    ConformanceReport {
        rows,
        reference_checks: reference_checks(),
        wall_seconds: start.elapsed().as_secs_f64(),
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |v| format!("{v:.2e}"))
}

/// The pack as two plain-text tables: the runs, then the reference checks.
pub fn render_table(report: &ConformanceReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<10} {:<9} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9} {:>8} {:>9} {:<7} {:<24} status",
        "problem",
        "method",
        "rtol",
        "atol",
        "abs err",
        "rel err",
        "err/rtol",
        "rhs",
        "steps",
        "budget",
        "verdict",
        "source"
    );
    for r in &report.rows {
        let setting = match (r.rtol, r.dt) {
            (Some(rtol), _) => format!("{rtol:.0e}"),
            (None, Some(dt)) => format!("dt={dt}"),
            _ => "-".to_string(),
        };
        let status = if r.status == "ok" {
            String::new()
        } else {
            r.status.chars().take(110).collect()
        };
        let _ = writeln!(
            s,
            "{:<10} {:<9} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9} {:>8} {:>9} {:<7} {:<24} {}",
            r.problem,
            r.method,
            setting,
            r.atol.map_or("-".to_string(), |a| format!("{a:.0e}")),
            opt(r.max_abs_error),
            opt(r.max_rel_error),
            opt(r.error_over_rtol),
            r.rhs_evals,
            r.steps.map_or("-".to_string(), |v| v.to_string()),
            opt(r.budget),
            match r.verdict {
                Verdict::Pass => "pass",
                Verdict::Fail => "FAIL",
                Verdict::Error => "ERROR",
            },
            r.source,
            status
        );
    }
    let (pass, fail, err) = report
        .rows
        .iter()
        .fold((0, 0, 0), |(p, f, e), r| match r.verdict {
            Verdict::Pass => (p + 1, f, e),
            Verdict::Fail => (p, f + 1, e),
            Verdict::Error => (p, f, e + 1),
        });
    let _ = writeln!(
        s,
        "{} rows: {pass} pass, {fail} fail, {err} error; {:.2} s",
        report.rows.len(),
        report.wall_seconds
    );
    let _ = writeln!(s, "\nreferences:");
    let mut seen: Vec<&str> = Vec::new();
    for r in &report.rows {
        if !seen.contains(&r.problem.as_str()) {
            seen.push(&r.problem);
            let _ = writeln!(s, "  {:<10} {:<24} {}", r.problem, r.source, r.note);
        }
    }
    let _ = writeln!(s, "\nclosed forms against the published values:");
    let _ = writeln!(
        s,
        "{:<7} {:>24} {:>24} {:>10} {:>9} {:<11} note",
        "value", "exact", "published", "pub-exact", "last dig", "verdict"
    );
    for c in &report.reference_checks {
        let _ = writeln!(
            s,
            "{:<7} {:>24} {:>24} {:>10.2e} {:>9.0e} {:<11} {}",
            c.what,
            format!("{:.17e}", c.exact),
            c.published,
            c.difference,
            c.last_digit,
            if c.agrees { "agrees" } else { "CONTRADICTS" },
            c.note
        );
    }
    s
}
