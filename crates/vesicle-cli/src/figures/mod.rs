//! The paper's figures of Secs. III-VII, each computed by the analyses and drawn with
//! [`vesicle_plot`], and the claims table of `vesicle reproduce`.
//!
//! Every figure function returns the [`Figure`] and the [`Claim`]s it checks: a printed
//! value of the paper, ours, the parameters, whether they agree and the evidence.

mod fig10_11;
mod fig12_13;
mod fig2;
mod fig3;
mod fig4;
mod fig5;
mod fig6;
mod fig7_9;

use serde::Serialize;
use std::f64::consts::PI;
use vesicle_ks::analysis::attractors::{converge, initial_angles, ConvergenceOptions, Outcome};
use vesicle_ks::analysis::continuation::{BifurcationKind, Event, LostReason};
use vesicle_ks::analysis::default_method;
use vesicle_ks::analysis::strobe::{reduce_theta_over_pi, StroboscopicMap};
use vesicle_ks::model::{Deformable, PaperFitV09, ShearProtocol, Viscosities};
use vesicle_plot::Figure;

/// One quantitative statement of the paper, checked.
#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// Where and what (e.g. "Sec. IV: saddle points of Fig. 5a").
    pub statement: String,
    /// The printed value.
    pub paper: String,
    /// Ours.
    pub ours: String,
    /// The parameters.
    pub parameters: String,
    /// Agreement within the printed precision (meaningless for a comparison).
    pub agree: bool,
    /// A comparison, not a verdict: the row sets our number beside one the paper quotes
    /// from another theory or experiment, which the paper does not claim the KS model
    /// reproduces (no pass/fail; not counted in the agreement total).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub comparison: bool,
    /// Evidence / how it was computed.
    pub evidence: String,
}

impl Claim {
    fn new(
        statement: &str,
        paper: &str,
        ours: String,
        parameters: &str,
        agree: bool,
        evidence: impl Into<String>,
    ) -> Self {
        Self {
            statement: statement.into(),
            paper: paper.into(),
            ours,
            parameters: parameters.into(),
            agree,
            comparison: false,
            evidence: evidence.into(),
        }
    }

    /// A comparison row (see [`Claim::comparison`]): `agree` is false and is not shown.
    fn comparison(
        statement: &str,
        paper: &str,
        ours: String,
        parameters: &str,
        evidence: impl Into<String>,
    ) -> Self {
        Self {
            comparison: true,
            ..Self::new(statement, paper, ours, parameters, false, evidence)
        }
    }

    /// The verdict column of the report: `yes`, `**no**` or `comparison`.
    pub fn verdict(&self) -> &'static str {
        match (self.comparison, self.agree) {
            (true, _) => "comparison",
            (false, true) => "yes",
            (false, false) => "**no**",
        }
    }
}

/// A figure and its checks.
pub type FigureOutput = (Figure, Vec<Claim>);

/// The figure names, in paper order, with a one-line description.
pub const FIGURES: &[(&str, &str)] = &[
    (
        "2a",
        "steady-flow phase diagram in (S, Lambda) at V* = 0.85, 0.9, 0.95",
    ),
    (
        "2b",
        "KS tank-treading angle vs V* and Delta_S, with the small-Delta_S limit",
    ),
    (
        "2c",
        "steady flow, fixed shape: theta_0 and angular velocities vs eta_in",
    ),
    (
        "3a",
        "phase diagram (gamma_0, eta_in): steady boundaries and oscillatory phases",
    ),
    (
        "3b",
        "saddle-node lines of the second limit cycle, f vs eta_in",
    ),
    (
        "4a",
        "domains of attraction over (theta_int, f) at (1,1), (1,6), (10,8)",
    ),
    ("4b", "domains of attraction at (1,4)"),
    ("4c", "domains of attraction at (10,6)"),
    (
        "5a",
        "stroboscopic map at (1,1), f = 0.25, with nodes and saddles",
    ),
    (
        "5bc",
        "alpha(t), theta(t) of the two limit cycles at (1,1), f = 0.25 and f = 0.05",
    ),
    ("5de", "trajectories of the two limit cycles at f = 0.25"),
    ("6", "TT-based frequency response at eta_in = 1"),
    ("7", "TB limit cycles at (10,8), f = 0.01 and 0.021"),
    ("8", "SW/TB frequency response with hysteresis"),
    ("9", "SW limit cycles at (10,6)"),
    ("10", "finite mean shear: cycles, trajectories, return map"),
    ("11", "finite mean shear: frequency and amplitude response"),
    (
        "fits",
        "not in the paper: the V* = 0.9 fit functions against the computed geometry",
    ),
    (
        "12",
        "thermal noise, fixed TT shape: distributions and widths vs chi",
    ),
    (
        "13",
        "thermal noise, solid ellipsoid (Jeffery): distributions and widths vs chi",
    ),
];

/// Why [`build`] produced no figure.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// No figure of that name.
    #[error("unknown figure {0:?}: one of {names}", names = FIGURES.iter().map(|f| f.0).collect::<Vec<_>>().join(", "))]
    Unknown(String),
    /// A solver failed on one of the figure's points (the message names it).
    #[error("figure {figure}: {message}")]
    Failed {
        /// The figure.
        figure: String,
        /// What failed, and where.
        message: String,
    },
}

/// Computes one figure by name. `quick` (Figs. 12-13 only) uses fewer ensemble paths and a
/// shorter Peclet range, for a quick look; `tick` is called as work is done (progress).
pub fn build(
    name: &str,
    quick: bool,
    tick: &(dyn Fn() + Sync),
) -> Result<FigureOutput, BuildError> {
    Ok(match name {
        "2a" => fig2::fig2a(tick),
        "2b" => fig2::fig2b(),
        "2c" => fig2::fig2c(),
        "fits" => fig2::fits(),
        "3a" => fig3::fig3a(tick),
        "3b" => fig3::fig3b(tick),
        "4a" => fig4::fig4("4a", &[(1.0, 1.0), (1.0, 6.0), (10.0, 8.0)], tick),
        "4b" => fig4::fig4("4b", &[(1.0, 4.0)], tick),
        "4c" => fig4::fig4("4c", &[(10.0, 6.0)], tick),
        "5a" => fig5::fig5a(),
        "5bc" => fig5::fig5bc(),
        "5de" => fig5::fig5de(),
        "6" => fig6::fig6(tick),
        "7" => fig7_9::fig7(),
        "8" => fig7_9::fig8(tick),
        "9" => fig7_9::fig9(tick),
        "10" => fig10_11::fig10(tick),
        "11" => fig10_11::fig11(tick),
        "12" | "13" => {
            let out = if name == "12" {
                fig12_13::fig12(quick, tick)
            } else {
                fig12_13::fig13(quick, tick)
            };
            out.map_err(|message| BuildError::Failed {
                figure: name.into(),
                message,
            })?
        }
        _ => return Err(BuildError::Unknown(name.into())),
    })
}

/// The deformable V* = 0.9 model.
pub(crate) fn model(eta_in: f64, mean: f64, amplitude: f64, f: f64) -> Deformable<PaperFitV09> {
    Deformable::new(
        PaperFitV09,
        Viscosities {
            eta_in,
            eta_mb: 0.0,
        },
        ShearProtocol {
            mean,
            amplitude,
            frequency: f,
        },
    )
}

/// The attractor searches' starts: alpha = 0.325 (the initial shape of the figures' scenes)
/// at each of the `n` angles of [`initial_angles`] (in units of pi), each labelled by its
/// angle over pi.
/// The type label of an event along a cycle's branch (Figs. 3b and 8): the bifurcation's
/// type, or why the branch ended.
pub(crate) fn event_kind(e: &Event) -> &'static str {
    match e {
        Event::Bifurcation(b) => match b.kind {
            BifurcationKind::Fold => "fold",
            // Followed as a fixed point of P, the symmetry-breaking pitchfork is a multiplier
            // +1 where the branch does not turn: a branch point of P.
            BifurcationKind::SymmetryBreakingPitchfork | BifurcationKind::BranchPoint => {
                "pitchfork"
            }
            BifurcationKind::NeimarkSacker => "Neimark-Sacker",
            BifurcationKind::PeriodDoubling => "period doubling",
            _ => "other",
        },
        Event::Lost {
            reason: LostReason::ReachesSphere { .. },
            ..
        } => "reaches sphere",
        Event::Lost { .. } => "lost",
        _ => "other",
    }
}

pub(crate) fn rest_starts(n: usize) -> Vec<(f64, [f64; 2])> {
    initial_angles(n)
        .into_iter()
        .map(|x| (x, [0.325, x * PI]))
        .collect()
}

/// A limit cycle sampled densely: `t f` (from a stroboscopic time), alpha, theta/pi.
pub(crate) struct CycleTrace {
    pub tf: Vec<f64>,
    pub alpha: Vec<f64>,
    pub theta: Vec<f64>,
}

/// Converges from `y0` and samples `periods` periods of the cycle reached (theta shifted so
/// its stroboscopic value lies in `[-pi/2, pi/2)`, plus `shift_pi` half-turns).
pub(crate) fn trace(
    m: &Deformable<PaperFitV09>,
    y0: [f64; 2],
    periods: usize,
    spp: usize,
) -> Option<CycleTrace> {
    let method = default_method();
    let f = m.shear.frequency;
    let map = StroboscopicMap::new(m, &method).expect("oscillatory shear");
    let conv = ConvergenceOptions {
        max_periods: 3000,
        ..ConvergenceOptions::default()
    };
    let (mut start, period) = match converge(&map, y0, &conv) {
        Outcome::Converged(c) => (*c.points.last()?, c.period),
        Outcome::Unconverged { last } => (last, 1),
        Outcome::Failed { .. } => return None,
    };
    start[1] = PI * reduce_theta_over_pi(start[1]);
    let d = map.dense(start, periods.max(period), spp).ok()?;
    Some(CycleTrace {
        tf: d.t().iter().map(|t| t * f).collect(),
        alpha: d.alpha().to_vec(),
        theta: d.theta().iter().map(|th| th / PI).collect(),
    })
}

/// `fmt` of a float with `d` decimals.
pub(crate) fn fx(x: f64, d: usize) -> String {
    format!("{x:.d$}")
}
