//! Bifurcations of the stroboscopic cycles in the shear frequency (Sec. IV: the second limit
//! cycle, Figs. 3b and 4a; Sec. VI: the edges of the locking windows), by the
//! pseudo-arclength continuation of [`super::continuation`].
//!
//! A cycle found as a fixed point of `P` is followed as a fixed point of the symmetric
//! half-period map `Q` when it is symmetric (zero mean shear and `Q(y) = y + k pi e_theta`
//! to `1e-7`), otherwise as a fixed point of `P^m`. Following `Q` is what tells the two
//! ways a `P` multiplier can reach `+1` apart: a `Q` multiplier `+1` is a fold (the cycle
//! meets a saddle and both disappear), a `Q` multiplier `-1` is a symmetry-breaking pitchfork
//! (two asymmetric saddles meet the symmetric node, which goes on as a saddle: the attractor
//! is lost although the branch continues). "The frequency where the second cycle
//! disappears" is the first event along its branch, in decreasing `f`, at which it stops
//! being stable ([`BranchResult::first_destabilising`]), reported with its type.

use super::attractors::{classify_cycle, CycleClass};
use super::continuation::{
    continue_branch, BranchResult, ContinuationOptions, Event, LostReason, MapBranch,
};
use super::fixed_points::{apply_map, find_fixed_points, FixedPoint, MapKind, SearchOptions};
use super::fold::{alpha_bounds, deformable};
use super::strobe::StroboscopicMap;
use crate::integrate::Integrator;
use crate::model::{PaperFitV09, ShapeFunctions, VectorField};
use serde::Serialize;
use std::f64::consts::PI;

/// A cycle followed in the frequency.
#[derive(Debug, Clone, Serialize)]
pub struct CycleBranch {
    /// Where the cycle was found.
    pub start_frequency: f64,
    /// The cycle there (under `P`).
    pub start: FixedPoint,
    /// The map followed: `Q` for a symmetric cycle, else `P^m`.
    pub map: MapKind,
    /// The winding kept along the branch (of `Q` or of `P^m`).
    pub winding: i64,
    /// `m` of `P^m` (1 for `Q`).
    pub iterate: usize,
    /// The class of the starting cycle's trajectory, where classified.
    pub class: Option<CycleClass>,
    /// The continued branch and its events.
    pub branch: BranchResult,
}

impl CycleBranch {
    /// The first event at which the cycle stops being stable (see the module docs).
    pub fn first_destabilising(&self) -> Option<&Event> {
        self.branch.first_destabilising()
    }
}

/// `Some(k)` when `y` is a fixed point of `Q` with winding `k`: residual below `1e-7`. A `P`
/// fixed point located to `|F| < 1e-9` is within `1e-9 / |1 - lambda| <= 1e-7` of the true
/// one for `|lambda| <= 0.99`, and `Q` moves that error by `|mu| = sqrt|lambda| < 1`; an
/// asymmetric cycle is mapped by `Q` onto its mirror partner, a distinct cycle `> 1e-3` away.
pub fn symmetric_winding<M: VectorField<2>, I: Integrator>(
    map: &StroboscopicMap<'_, 2, M, I>,
    y: [f64; 2],
) -> Option<i64> {
    map.check_symmetric().ok()?;
    let (q, _) = apply_map(map, MapKind::SymmetricHalf, y).ok()?;
    let k = ((q[1] - y[1]) / PI).round();
    ((q[0] - y[0]).abs().max((q[1] - y[1] - k * PI).abs()) < 1e-7).then_some(k as i64)
}

/// Follows the fixed point `start` of `P^iterate` of `model_at(f_start)` towards `f_end`
/// (module docs for the choice of map). `opts.initial_step`'s magnitude is the first step in
/// `ln f`; its direction and `p_bounds` are set from `f_start -> f_end`.
pub fn follow_cycle<F, M, I>(
    model_at: &F,
    integrator: &I,
    start: &FixedPoint,
    iterate: usize,
    (f_start, f_end): (f64, f64),
    opts: &ContinuationOptions,
) -> CycleBranch
where
    F: Fn(f64) -> M + Sync,
    M: VectorField<2>,
    I: Integrator + Sync,
{
    let y = [start.state[0], start.state[1]];
    let model = model_at(f_start);
    let sym = StroboscopicMap::new(&model, integrator)
        .ok()
        .filter(|_| iterate <= 1)
        .and_then(|m| symmetric_winding(&m, y));
    let (kind, winding, iterate) = match sym {
        Some(k) => (MapKind::SymmetricHalf, k, 1),
        None => (MapKind::Period, start.winding, iterate.max(1)),
    };
    let problem = MapBranch {
        model_at,
        integrator,
        kind,
        winding,
        iterate,
    };
    let (a, b) = (f_start.ln(), f_end.ln());
    let o = ContinuationOptions {
        initial_step: opts.initial_step.abs() * (b - a).signum(),
        p_bounds: (a.min(b), a.max(b)),
        ..*opts
    };
    CycleBranch {
        start_frequency: f_start,
        start: start.clone(),
        map: kind,
        winding,
        iterate,
        class: None,
        branch: continue_branch(&problem, y, a, &o),
    }
}

/// Continuation settings for the cycles of the deformable model: alpha kept inside
/// [`alpha_bounds`], first step 0.02 in `ln f`, largest step 0.1 (10% in f), at most 400
/// steps (a symmetric cycle at large eta_in keeps adding half-turns as f falls, with a
/// pitchfork pair per turn: the CLI lists them up to this bound).
pub fn cycle_options() -> ContinuationOptions {
    ContinuationOptions {
        initial_step: 0.02,
        max_step: 0.1,
        max_steps: 400,
        alpha_bounds: alpha_bounds(),
        ..ContinuationOptions::default()
    }
}

/// What [`second_cycle_bifurcation`] found.
#[derive(Debug, Clone, Serialize)]
pub struct SecondCycle {
    /// `(eta_in, gamma_0)`.
    pub eta_in: f64,
    /// Oscillation amplitude.
    pub amplitude: f64,
    /// The branch of the second cycle, `None` when no stable second cycle was found at any
    /// starting frequency.
    pub branch: Option<CycleBranch>,
    /// The first destabilising event along it (in decreasing f): its type, frequency, state
    /// and multipliers; `None` when it stays stable down to the lower bound.
    pub first: Option<Event>,
}

impl SecondCycle {
    /// The frequency of the first destabilising event: a bifurcation, or the end of the
    /// branch at the sphere (a stable cycle that reaches `alpha = 0` stops existing in the
    /// model there); `None` for any other loss of the branch or no event.
    pub fn frequency(&self) -> Option<f64> {
        match &self.first {
            Some(Event::Bifurcation(b)) => Some(b.parameter),
            Some(Event::Lost {
                parameter,
                reason: LostReason::ReachesSphere { .. },
                ..
            }) => Some(*parameter),
            _ => None,
        }
    }
}

/// The stable fixed point of the second limit cycle (the cycle around `theta = -pi/2`) of the
/// deformable model at `(gamma_0, eta_in, f)`, zero mean shear, if it exists.
pub fn second_cycle_point<I: Integrator + Sync>(
    eta_in: f64,
    amplitude: f64,
    f: f64,
    integrator: &I,
) -> Option<FixedPoint> {
    let model = deformable(eta_in, amplitude, f);
    let map = StroboscopicMap::new(&model, integrator).ok()?;
    let fps = find_fixed_points(
        &map,
        PaperFitV09.alpha_rest(),
        alpha_bounds(),
        &SearchOptions::default(),
    );
    fps.into_iter()
        .filter(|p| p.stable && p.winding == 0)
        .find(|p| {
            let spp = 200;
            map.dense([p.state[0], p.state[1]], 1, spp)
                .ok()
                .is_some_and(|d| {
                    classify_cycle(d.theta(), spp, 1, 0, &model.shear)
                        == CycleClass::AroundMinusHalfPi
                })
        })
}

/// The first destabilising bifurcation of the second limit cycle (around `-pi/2`) of
/// `(eta_in, gamma_0)` at zero mean shear: the cycle is found at the first of
/// `f = 0.25, 0.5, 1, 2` where it exists and followed down to `f_min`, stopping at that
/// event (`opts.stop_when_destabilised` is set here).
pub fn second_cycle_bifurcation<I: Integrator + Sync>(
    eta_in: f64,
    amplitude: f64,
    integrator: &I,
    f_min: f64,
    opts: &ContinuationOptions,
) -> SecondCycle {
    let opts = &ContinuationOptions {
        stop_when_destabilised: true,
        ..*opts
    };
    for f_start in [0.25, 0.5, 1.0, 2.0] {
        if let Some(p) = second_cycle_point(eta_in, amplitude, f_start, integrator) {
            let family = |f: f64| deformable(eta_in, amplitude, f);
            let mut branch = follow_cycle(&family, integrator, &p, 1, (f_start, f_min), opts);
            branch.class = Some(CycleClass::AroundMinusHalfPi);
            let first = branch.first_destabilising().cloned();
            return SecondCycle {
                eta_in,
                amplitude,
                branch: Some(branch),
                first,
            };
        }
    }
    SecondCycle {
        eta_in,
        amplitude,
        branch: None,
        first: None,
    }
}
