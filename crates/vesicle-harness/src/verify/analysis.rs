//! The analysis table of `vesicle verify`: the kernel's analyses against the analysis goldens
//! (`tests/golden/analysis/analysis.json`), which the independent Python reference wrote
//! (`vesicle golden regenerate-analysis`; SciPy DOP853 at rtol 1e-11, atol 1e-13 with the
//! variational equations, its own continuation, Hopf and rotation-number code).
//!
//! Budgets, each the sum of the two computations' own stated accuracies:
//! * **bifurcation frequency**: both locate an event to about `1e-7` in `f` (our
//!   `ContinuationOptions::locate_tol = 1e-7` in `ln f`, the reference's Illinois tolerance
//!   1e-10 in arclength); the maps differ by their integration errors (about 1e-11 relative per
//!   period), which move a transversal crossing of a test function by far less. A branch that
//!   ends where the cycle reaches the sphere is located by both correctors failing below
//!   `alpha ~ 4e-5`; `d alpha_min / d f` is about 80 there (measured by the reference), so each
//!   end is uncertain by `5e-7` in f. Budget: `2e-6 f` (relative), the type must agree.
//! * **Hopf point** in `eta`: the reference uses brentq to 1e-12, our continuation locates the
//!   trace zero to `locate_tol`; budget `1e-6`. Type (Hopf / saddle-node) must agree.
//! * **TB start** in `eta`: our bisection half-width (`SteadyBifurcations::precision`) plus the
//!   reference's brentq tolerance 1e-6. The mechanism labels are shown, not compared: ours
//!   calls it homoclinic, the reference finds the SW cycle passing through the sphere.
//! * **fixed points** (every point the reference found, matched to the nearest of ours, theta
//!   compared modulo pi): both Newton solves stop at residuals `|P(y) - y| <= 1e-9` (ours) and
//!   `1e-10` (the reference), so each state is within `residual / min |1 - lambda|` of the true
//!   fixed point; budget `1.1e-9 / min |1 - lambda| + 1e-9` (the last term the maps' own
//!   integration error). The multiplier moduli come from variational equations integrated at
//!   rtol 1e-10 and 1e-11, so relative errors of order 1e-9, amplified by the state error
//!   through the map's second derivative; budget `1e-6 max(1, |lambda|)`. Stability must agree.
//! * **rotation number**: the reference's stated bound plus ours, the same deviation bound for
//!   the same number of periods (twice the reference's), plus the integration error of the
//!   mean advance per period: our DOP853 at rtol 1e-10 keeps each period's theta error below
//!   about `1e-10 (1 + |theta|)`, so the mean advance over pi is off by at most `1e-10` (this
//!   term alone matters on a locked or tank-treading point, where the deviation bound is 0).

use super::Outcome;
use crate::verify::golden::GoldenError;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::Value;
use std::f64::consts::PI;
use std::path::Path;
use vesicle_ks::analysis::bifurcation::{cycle_options, second_cycle_bifurcation};
use vesicle_ks::analysis::continuation::{BifurcationKind, Event, LostReason};
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::fixed_points::{find_fixed_points, SearchOptions};
use vesicle_ks::analysis::fold::{alpha_bounds, deformable};
use vesicle_ks::analysis::mean_shear::rotation_number;
use vesicle_ks::analysis::steady::{bifurcation_boundaries, TtEnd};
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::model::{Deformable, PaperFitV09, ShapeFunctions, ShearProtocol, Viscosities};

/// One row of the analysis table.
#[derive(Debug, Clone, Serialize)]
pub struct AnalysisRow {
    /// What is compared, e.g. `second cycle (1, 1)`.
    pub quantity: String,
    /// The reference's value (with its type where there is one).
    pub reference: String,
    /// Ours.
    pub ours: String,
    /// |ours - reference| of the number compared.
    pub difference: f64,
    /// The budget (module docs).
    pub budget: f64,
    /// Pass or Fail.
    pub outcome: Outcome,
}

fn row(
    quantity: String,
    reference: String,
    ours: String,
    diff: f64,
    budget: f64,
    same_type: bool,
) -> AnalysisRow {
    let outcome = if same_type && diff.is_finite() && diff <= budget {
        Outcome::Pass
    } else {
        Outcome::Fail
    };
    AnalysisRow {
        quantity,
        reference,
        ours,
        difference: diff,
        budget,
        outcome,
    }
}

/// The reference's list `result[key]` (empty when absent).
fn points(result: &Value, key: &str) -> Vec<Value> {
    result[key].as_array().cloned().unwrap_or_default()
}

fn num(v: &Value, key: &str) -> Option<f64> {
    v.get(key).and_then(Value::as_f64)
}

/// Our label of a second cycle's first destabilising event, in the reference's words.
fn event_label(first: &Option<Event>) -> (&'static str, Option<f64>) {
    match first {
        Some(Event::Bifurcation(b)) => (
            match b.kind {
                BifurcationKind::Fold => "fold",
                BifurcationKind::SymmetryBreakingPitchfork | BifurcationKind::BranchPoint => {
                    "pitchfork_of_P"
                }
                BifurcationKind::NeimarkSacker => "neimark_sacker",
                BifurcationKind::PeriodDoubling => "period_doubling",
                _ => "other",
            },
            Some(b.parameter),
        ),
        Some(Event::Lost {
            parameter,
            reason: LostReason::ReachesSphere { .. },
            ..
        }) => ("reaches_sphere", Some(*parameter)),
        Some(_) => ("lost", None),
        None => ("none", None),
    }
}

fn bifurcation_rows(result: &Value) -> Vec<AnalysisRow> {
    let points = points(result, "bifurcations");
    points
        .par_iter()
        .map(|p| {
            let (g0, eta) = (
                num(p, "amplitude").unwrap_or(f64::NAN),
                num(p, "eta_in").unwrap_or(f64::NAN),
            );
            let f_to = num(p, "f_to").unwrap_or(0.005);
            let (ref_type, ref_f) = match p["status"].as_str() {
                Some("destabilised") => (
                    p["events"][0]["type"].as_str().unwrap_or("?").to_string(),
                    num(&p["events"][0], "frequency"),
                ),
                Some("lost") => ("reaches_sphere".to_string(), num(p, "lost_frequency")),
                other => (other.unwrap_or("?").to_string(), None),
            };
            let ours = second_cycle_bifurcation(eta, g0, &default_method(), f_to, &cycle_options());
            let (our_type, our_f) = event_label(&ours.first);
            let diff = match (ref_f, our_f) {
                (Some(a), Some(b)) => (a - b).abs(),
                _ => f64::INFINITY,
            };
            let budget = 2e-6 * ref_f.unwrap_or(0.0);
            row(
                format!("second cycle (gamma_0 {g0}, eta {eta}): first destabilising event"),
                format!(
                    "{ref_type} at f = {}",
                    ref_f.map_or("-".into(), |f| format!("{f:.7}"))
                ),
                format!(
                    "{our_type} at f = {}",
                    our_f.map_or("-".into(), |f| format!("{f:.7}"))
                ),
                diff,
                budget,
                ref_type == our_type,
            )
        })
        .collect()
}

fn steady_rows(result: &Value) -> Vec<AnalysisRow> {
    let points = points(result, "steady");
    let per: Vec<Vec<AnalysisRow>> = points
        .par_iter()
        .map(|p| {
            let shear = num(p, "shear").unwrap_or(f64::NAN);
            let ours = bifurcation_boundaries(&PaperFitV09, shear, 1e-4);
            let (our_tt_type, our_tt) = match ours.tt_end {
                TtEnd::Hopf { at, .. } => ("hopf", at),
                TtEnd::SaddleNode { at } => ("saddle_node", at),
                _ => ("unresolved", f64::NAN),
            };
            let ref_tt_type = p["tt_end_type"].as_str().unwrap_or("?");
            let ref_tt = num(p, "eta_tt_end").unwrap_or(f64::NAN);
            let ref_tb = num(p, "eta_tb_start").unwrap_or(f64::NAN);
            let our_tb = ours.eta_tb_start(f64::NAN);
            vec![
                row(
                    format!("steady shear {shear}: end of TT (eta)"),
                    format!("{ref_tt_type} at {ref_tt:.7}"),
                    format!("{our_tt_type} at {our_tt:.7}"),
                    (ref_tt - our_tt).abs(),
                    1e-6,
                    ref_tt_type == our_tt_type,
                ),
                row(
                    format!("steady shear {shear}: start of TB (eta)"),
                    format!(
                        "{} at {ref_tb:.7}",
                        p["tb_start_type"].as_str().unwrap_or("?")
                    ),
                    format!(
                        "{} at {our_tb:.7}",
                        serde_json::to_value(ours.tb_start)
                            .ok()
                            .and_then(|v| v["kind"].as_str().map(str::to_string))
                            .unwrap_or_default()
                    ),
                    (ref_tb - our_tb).abs(),
                    ours.precision + 1e-6,
                    true,
                ),
            ]
        })
        .collect();
    per.into_iter().flatten().collect()
}

fn fixed_point_rows(result: &Value) -> Vec<AnalysisRow> {
    let points = points(result, "fixed_points");
    let per: Vec<Vec<AnalysisRow>> = points
        .par_iter()
        .map(|p| {
            let get = |k| num(p, k).unwrap_or(f64::NAN);
            let (g0, eta, f) = (get("amplitude"), get("eta_in"), get("frequency"));
            let model = deformable(eta, g0, f);
            let method = default_method();
            let ours = StroboscopicMap::new(&model, &method)
                .map(|map| {
                    find_fixed_points(&map, PaperFitV09.alpha_rest(), alpha_bounds(), &SearchOptions::default())
                })
                .unwrap_or_default();
            let refs = p["fixed_points"].as_array().cloned().unwrap_or_default();
            refs.iter()
                .map(|q| {
                    let alpha = q["state"][0].as_f64().unwrap_or(f64::NAN);
                    let theta = q["state"][1].as_f64().unwrap_or(f64::NAN);
                    let moduli: Vec<f64> = q["moduli"]
                        .as_array()
                        .map(|v| v.iter().filter_map(Value::as_f64).collect())
                        .unwrap_or_default();
                    let stable = q["stable"].as_bool().unwrap_or(false);
                    let dist = |fp: &vesicle_ks::analysis::fixed_points::FixedPoint| {
                        let dt = (fp.theta_over_pi * PI - theta) / PI;
                        let dt = (dt - dt.round()).abs() * PI;
                        (fp.alpha - alpha).abs().max(dt)
                    };
                    let nearest = ours
                        .iter()
                        .min_by(|a, b| dist(a).total_cmp(&dist(b)));
                    let gap = moduli
                        .iter()
                        .map(|m| (1.0 - m).abs())
                        .fold(f64::INFINITY, f64::min);
                    let state_budget = 1.1e-9 / gap + 1e-9;
                    let label = format!(
                        "fixed point (gamma_0 {g0}, eta {eta}, f {f}) at alpha {alpha:.5}, theta {theta:.5}"
                    );
                    let reference = format!(
                        "|lambda| = {:?}, {}",
                        moduli.iter().map(|m| format!("{m:.6}")).collect::<Vec<_>>(),
                        if stable { "stable" } else { "unstable" }
                    );
                    match nearest {
                        None => row(label, reference, "not found".into(), f64::INFINITY, state_budget, false),
                        Some(fp) => {
                            let mut ours_mod = fp.moduli();
                            ours_mod.sort_by(f64::total_cmp);
                            let mut ref_mod = moduli.clone();
                            ref_mod.sort_by(f64::total_cmp);
                            let mult_ok = ours_mod.len() == ref_mod.len()
                                && ours_mod
                                    .iter()
                                    .zip(&ref_mod)
                                    .all(|(a, b)| (a - b).abs() <= 1e-6 * b.abs().max(1.0));
                            row(
                                label,
                                reference,
                                format!(
                                    "state off by {:.1e}, |lambda| = {:?}, {}",
                                    dist(fp),
                                    ours_mod.iter().map(|m| format!("{m:.6}")).collect::<Vec<_>>(),
                                    if fp.stable { "stable" } else { "unstable" }
                                ),
                                dist(fp),
                                state_budget,
                                mult_ok && fp.stable == stable,
                            )
                        }
                    }
                })
                .collect()
        })
        .collect();
    per.into_iter().flatten().collect()
}

fn rotation_rows(result: &Value) -> Vec<AnalysisRow> {
    let points = points(result, "rotation_numbers");
    points
        .par_iter()
        .map(|p| {
            let get = |k| num(p, k).unwrap_or(f64::NAN);
            let (mean, g0, eta, f) = (
                get("mean"),
                get("amplitude"),
                get("eta_in"),
                get("frequency"),
            );
            let transient = p["transient_periods"].as_u64().unwrap_or(200) as usize;
            let periods = p["periods"].as_u64().unwrap_or(1000) as usize;
            let reference = get("rotation_number");
            let error = get("error");
            let model = Deformable::new(
                PaperFitV09,
                Viscosities {
                    eta_in: eta,
                    eta_mb: 0.0,
                },
                ShearProtocol {
                    mean,
                    amplitude: g0,
                    frequency: f,
                },
            );
            let method = default_method();
            let ours = StroboscopicMap::new(&model, &method)
                .ok()
                .and_then(|map| {
                    rotation_number(&map, [PaperFitV09.alpha_rest(), 0.0], transient, periods).ok()
                })
                .unwrap_or(f64::NAN);
            row(
                format!("rotation number (gamma_m {mean}, gamma_0 {g0}, eta {eta}, f {f})"),
                format!("{reference:.7} +- {error:.1e}"),
                format!("{ours:.7}"),
                (reference - ours).abs(),
                2.0 * error + 1e-10,
                true,
            )
        })
        .collect()
}

/// Every analysis row for the goldens in `DIR/analysis/analysis.json`.
pub fn rows(golden_dir: &Path) -> Result<Vec<AnalysisRow>, GoldenError> {
    let path = golden_dir.join("analysis").join("analysis.json");
    let err = |message: String| GoldenError {
        path: path.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| err(e.to_string()))?;
    let doc: Value = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
    let result = &doc["result"];
    let canonical = serde_json::to_string(result).expect("a JSON value serialises");
    let hash = crate::provenance::sha256_hex(&canonical);
    if doc["result_sha256"].as_str() != Some(hash.as_str()) {
        return Err(err(
            "result_sha256 does not match the result (edited by hand? regenerate with `vesicle golden regenerate-analysis`)".into(),
        ));
    }
    let mut out = bifurcation_rows(result);
    out.extend(steady_rows(result));
    out.extend(fixed_point_rows(result));
    out.extend(rotation_rows(result));
    Ok(out)
}

/// The table as Markdown.
pub fn markdown(rows: &[AnalysisRow]) -> String {
    let mut s = String::from("| analysis | reference (Python) | ours | difference | budget | outcome |\n|---|---|---|---|---|---|\n");
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {:.2e} | {:.2e} | {:?} |\n",
            r.quantity, r.reference, r.ours, r.difference, r.budget, r.outcome
        ));
    }
    let failed = rows.iter().filter(|r| r.outcome != Outcome::Pass).count();
    s.push_str(&format!(
        "\n{} analysis rows, {failed} failed\n",
        rows.len()
    ));
    s
}
