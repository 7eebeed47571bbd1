//! The analysis subcommands: `attractors`, `strobe-fixed-points`, `rotation-number`, `fold`,
//! `bifurcations`, `steady-boundaries`. Each prints one JSON document on stdout.

use super::{output, Failure};
use clap::Args;
use std::path::PathBuf;
use vesicle_ks::analysis::attractors::classify_cycle;
use vesicle_ks::analysis::bifurcation::{cycle_options, follow_cycle, second_cycle_point};
use vesicle_ks::analysis::fixed_points::{find_fixed_points, SearchOptions};
use vesicle_ks::analysis::fold::alpha_bounds;
use vesicle_ks::analysis::strobe::StroboscopicMap;
use vesicle_ks::analysis::{default_method, steady};
use vesicle_ks::model::{PaperFitV09, ShapeFunctions, ShearProtocol};
use vesicle_ks::scene::{work, Scene};
use vesicle_sweep::documents::{self, DocError};

pub use vesicle_harness::progress::bar as progress;

impl From<DocError> for Failure {
    fn from(e: DocError) -> Self {
        match e {
            DocError::Invalid(m) => Failure::invalid(m),
            DocError::Scene(e) => e.into(),
            DocError::Integrate(e) => e.into(),
            DocError::Work(e) => e.into(),
        }
    }
}

/// The scene of a scene-based analysis and its command-line overrides.
#[derive(Args, Debug, Clone)]
pub struct SceneOverrides {
    /// Scene file (JSON).
    pub scene: PathBuf,
    #[command(flatten)]
    pub overrides: super::overrides::Overrides,
}

impl SceneOverrides {
    /// Reads the scene and applies the overrides; fails unless the shear is periodic.
    pub fn scene(&self) -> Result<Scene, Failure> {
        let scene = self.overrides.scene(&self.scene)?;
        if scene.spec().shear().period().is_none() {
            return Err(Failure::invalid(
                "this analysis needs periodic shear: flow.amplitude > 0 and flow.frequency > 0",
            ));
        }
        Ok(scene)
    }
}

/// `vesicle attractors` ([`documents::attractors`]).
pub fn attractors(
    o: &SceneOverrides,
    initial_thetas: usize,
    initial_alpha: Option<f64>,
    periods: usize,
    limit: f64,
) -> Result<(), Failure> {
    let scene = o.scene()?;
    let doc = documents::attractors(&scene, initial_thetas, initial_alpha, periods, limit)?;
    output::write_json(&doc, None)
}

/// `vesicle strobe-fixed-points` ([`documents::strobe_fixed_points`]).
pub fn fixed_points(o: &SceneOverrides, seeds: usize, limit: f64) -> Result<(), Failure> {
    let scene = o.scene()?;
    let doc = documents::strobe_fixed_points(&scene, seeds, limit)?;
    output::write_json(&doc, None)
}

/// `vesicle rotation-number` ([`documents::rotation_number`]).
pub fn rotation(
    o: &SceneOverrides,
    transient: usize,
    periods: usize,
    limit: f64,
) -> Result<(), Failure> {
    let scene = o.scene()?;
    let doc = documents::rotation_number(&scene, transient, periods, limit)?;
    output::write_json(&doc, None)
}

/// `vesicle fold` ([`documents::fold`]).
pub fn fold(eta: f64, amplitude: f64, precision: f64, limit: f64) -> Result<(), Failure> {
    let doc = documents::fold(eta, amplitude, precision, limit)?;
    if doc["outcome"] == "neutral" {
        output::note(&format!(
            "note: fold at eta = {}, amplitude = {}: the second cycle is neutral (a Floquet multiplier within 1e-6 of the unit circle from f = {}), so its stability is within the map's error and no bifurcation can be resolved; \"frequency\" is null",
            vesicle_ks::error::short(eta),
            vesicle_ks::error::short(amplitude),
            doc["neutral"]["from"]
        ));
    } else if doc["outcome"] != "found" {
        output::note(&format!(
            "note: fold at eta = {}, amplitude = {}: nothing found ({}); \"frequency\" is null",
            vesicle_ks::error::short(eta),
            vesicle_ks::error::short(amplitude),
            doc["outcome"].as_str().unwrap_or("?")
        ));
    }
    output::write_json(&doc, None)
}

/// `vesicle bifurcations`: every stable cycle (fixed point of `P`) found at `from` is
/// continued to `to` and every event along its branch is listed.
pub fn bifurcations(
    eta: f64,
    amplitude: f64,
    mean: f64,
    from: Option<f64>,
    to: f64,
) -> Result<(), Failure> {
    documents::check_positive("eta", eta, 1e6)?;
    documents::check_positive("amplitude", amplitude, 1e4)?;
    if !(mean.is_finite() && mean.abs() <= 1e4) {
        return Err(Failure::invalid(format!(
            "invalid --mean = {mean}: allowed |mean| <= 1e4"
        )));
    }
    for (name, f) in [("from", from.unwrap_or(1.0)), ("to", to)] {
        if !(f.is_finite() && (1e-4..=100.0).contains(&f)) {
            return Err(Failure::invalid(format!(
                "invalid --{name} = {f}: allowed 1e-4 <= f <= 100"
            )));
        }
    }
    let method = default_method();
    let family = |f: f64| {
        vesicle_ks::model::Deformable::new(
            PaperFitV09,
            vesicle_ks::model::Viscosities {
                eta_in: eta,
                eta_mb: 0.0,
            },
            ShearProtocol {
                mean,
                amplitude,
                frequency: f,
            },
        )
    };
    let from = from.unwrap_or_else(|| {
        [0.25, 0.5, 1.0, 2.0]
            .into_iter()
            .find(|&f| mean == 0.0 && second_cycle_point(eta, amplitude, f, &method).is_some())
            .unwrap_or(0.25)
    });
    let model = family(from);
    let map = StroboscopicMap::new(&model, &method).map_err(|e| Failure::invalid(e.to_string()))?;
    let fps = find_fixed_points(
        &map,
        PaperFitV09.alpha_rest(),
        alpha_bounds(),
        &SearchOptions::default(),
    );
    let opts = cycle_options();
    let branches: Vec<serde_json::Value> = fps
        .iter()
        .filter(|p| p.stable)
        .map(|p| {
            let mut b = follow_cycle(&family, &method, p, 1, (from, to), &opts);
            let spp = 200;
            b.class = map
                .dense([p.state[0], p.state[1]], 1, spp)
                .ok()
                .map(|d| classify_cycle(d.theta(), spp, 1, p.winding, &model.shear));
            serde_json::json!({
                "class": b.class,
                "map": b.map,
                "winding": b.winding,
                "start": p,
                "events": b.branch.events,
                "first_destabilising_event": b.first_destabilising(),
                "end": b.branch.end,
                "points": b.branch.points.len(),
            })
        })
        .collect();
    let doc = serde_json::json!({
        "eta_in": eta,
        "amplitude": amplitude,
        "mean": mean,
        "from": from,
        "to": to,
        "branches": branches,
        "convention": "one branch per stable fixed point of P found at `from`; parameter = f; spectrum = multipliers of the map followed (symmetric_half: Q, whose squares are the multipliers of P)",
        "integrator": super::output::integrator_doc(&method),
    });
    output::write_json(&doc, None)
}

/// `vesicle steady-boundaries`.
pub fn steady_boundaries(shear: f64, precision: f64, limit: f64) -> Result<(), Failure> {
    documents::check_positive("shear", shear, 1e4)?;
    if !(precision.is_finite() && (1e-6..=1.0).contains(&precision)) {
        return Err(Failure::invalid(format!(
            "invalid --precision = {precision}: allowed 1e-6 <= precision <= 1"
        )));
    }
    work::check(
        work::steady_boundaries(&PaperFitV09, shear, precision),
        limit,
        format!(
            "`steady-boundaries` at shear {}: two bisections of transient classifications",
            vesicle_ks::error::short(shear)
        ),
    )?;
    let b = steady::bifurcation_boundaries(&PaperFitV09, shear, precision);
    let cross = steady::boundaries(&PaperFitV09, shear, precision)?;
    let range_end = 40.0;
    let doc = serde_json::json!({
        "shear": shear,
        "eta_tt_end": b.eta_tt_end(range_end),
        "eta_tb_start": b.eta_tb_start(range_end),
        "precision": precision,
        "bifurcations": b,
        "cross_check": cross,
        "agree": (b.eta_tt_end(range_end) - cross.eta_tt_end).abs() <= 2.0 * precision
            && (b.eta_tb_start(range_end) - cross.eta_tb_start).abs() <= 2.0 * precision,
        "convention": "eta_tt_end / eta_tb_start from the bifurcations (TT end: Hopf or saddle-node of the TT fixed point; TB start: saddle-node on the invariant circle, or the homoclinic destruction of the SW cycle); cross_check: bisection on the transient classification",
    });
    output::write_json(&doc, None)
}
