//! Pseudo-arclength continuation of a one-parameter family of two-variable problems
//! `F(y, p) = 0`, with test functions that detect and locate its bifurcations.
//!
//! **The problems** ([`Branch`]). Fixed points of the stroboscopic map `P` (or its iterate
//! `P^m`) and of the symmetric half-period map `Q` ([`MapBranch`]: `F = M(y) - y - k pi
//! e_theta`, theta lifted, the winding `k` fixed along the branch, the parameter
//! `p = ln f` so that equal steps resolve `f = 0.001` as well as `f = 2`), and equilibria of
//! an autonomous field ([`EquilibriumBranch`]: `F = v(y)`, the parameter e.g. `eta_in`).
//!
//! **The continuation** (Keller's pseudo-arclength method; Kuznetsov, *Elements of Applied
//! Bifurcation Theory*, Sec. 10.2). With `x = (y, p)` and the tangent `t` (the null vector
//! of `[F_y | F_p]`, oriented by the previous one), a step of length `ds` predicts
//! `x + ds t` and corrects with Newton's method on `F(x) = 0, t.(x - x_pred) = 0`. `F_y`
//! comes from the variational equations; `F_p` is a central difference with step `h_p`
//! (error `h_p^2 |F_ppp| + eps_map / h_p`, about `1e-6` at `h_p = 1e-4` and map errors
//! `1e-10`: it only slows Newton and tilts the predictor, it does not move the solution). A
//! step is accepted when the corrector converges (`|F| < residual_tol` within
//! `max_corrector_iterations`) and the new tangent turns by less than `max_tangent_angle`;
//! otherwise `ds` is halved, and a branch whose step falls below `min_step` is **lost**
//! ([`Event::Lost`]), which is never a bifurcation. Distances are Euclidean in
//! `(alpha, theta, p)`; theta is never reduced modulo pi.
//!
//! **Test functions** on the linearisation `S` (`DM` for a map, the Jacobian for a flow):
//!
//! | map | test | zero at | event |
//! |---|---|---|---|
//! | any | `det(S - I)` | multiplier `+1` | fold (the branch turns in `p`) or branch point |
//! | `P` | `det(S + I)` | multiplier `-1` | period doubling |
//! | `Q` | `det(S + I)` | `Q` multiplier `-1` | symmetry-breaking pitchfork of `P = Q^2` |
//! | any | `det S - 1` (complex pair) | pair on the unit circle | Neimark–Sacker |
//! | flow | `det S` | eigenvalue 0 | fold or branch point |
//! | flow | `tr S` (with `det S > 0`) | pair on the imaginary axis | Hopf |
//!
//! A sign change between two accepted points is located by the Illinois (modified regula
//! falsi) method on the arclength from the first of them, each trial point corrected on the
//! hyperplane orthogonal to the tangent, until the bracket is below `locate_tol`. A fold and
//! a branch point are told apart by the tangent: at a fold its `p` component changes sign.
//! `det S - 1` also vanishes at a *neutral saddle* (real multipliers `mu, 1/mu`), which is
//! no bifurcation and is not reported.
//!
//! **Neutral stretches** (maps). Where a multiplier lies within `neutral_tol` of the unit
//! circle, stability is not decided by the map's integration error, and near a
//! conservative map (the rigid limit, `eta_in -> infinity`, where every angle returns after
//! a period and a multiplier is `1` identically) the test functions change sign in that
//! error, step after step. Such accepted points are reported as one [`Event::Neutral`] per
//! contiguous stretch, and a sign change between two neutral points is counted there and
//! never located as a bifurcation. A sign change with one end outside the band is real
//! and is located as usual.

use super::error::AnalysisError;
use super::fixed_points::{apply_map, MapKind};
use super::strobe::{eigenvalues, StroboscopicMap};
use crate::integrate::Integrator;
use crate::model::VectorField;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use std::f64::consts::PI;

/// `F(y, p)`, its Jacobian in `y` and the matrix whose spectrum decides stability.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linearization {
    /// `F(y, p)`.
    pub residual: [f64; 2],
    /// `dF/dy`.
    pub jacobian: [[f64; 2]; 2],
    /// `DM` (maps: multipliers) or the field's Jacobian (flows: eigenvalues).
    pub stability: [[f64; 2]; 2],
}

/// Whether the spectrum is read as map multipliers or as flow eigenvalues.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Spectrum {
    /// Multipliers of the period map `P` (stable inside the unit circle).
    PeriodMap,
    /// Multipliers of the symmetric half-period map `Q` (`P = Q^2`).
    HalfMap,
    /// Eigenvalues of an autonomous field (stable in the left half plane).
    Flow,
}

/// A one-parameter family of problems `F(y, p) = 0` in two variables.
pub trait Branch: Sync {
    /// `F`, `F_y` and the stability matrix at `(y, p)`.
    fn evaluate(&self, y: [f64; 2], p: f64) -> Result<Linearization, AnalysisError>;
    /// How to read the spectrum of the stability matrix.
    fn spectrum(&self) -> Spectrum;
    /// The physical parameter of `p` (e.g. `f = exp p`).
    fn physical(&self, p: f64) -> f64 {
        p
    }
    /// `p` of a physical parameter (inverse of [`Branch::physical`]).
    fn parameter_of(&self, x: f64) -> f64 {
        x
    }
    /// The smallest alpha along the solution at `(y, p)` (the cycle's whole period for a
    /// map), where the problem can say: a branch that ends with it near 0 ends at the sphere,
    /// the model's singular boundary (`B ~ 1/alpha`), not at a bifurcation.
    fn min_alpha(&self, _y: [f64; 2], _p: f64) -> Option<f64> {
        None
    }
}

/// Fixed points of `P^m` (winding `k`: `P^m(y) = y + k pi e_theta`) or of `Q` of the family
/// `model_at(f)`, continued in `p = ln f`.
pub struct MapBranch<'a, F, I> {
    /// The family of models, one per frequency.
    pub model_at: F,
    /// The integrator.
    pub integrator: &'a I,
    /// `P` (with `iterate = m`) or `Q`.
    pub kind: MapKind,
    /// Pi-rotations of theta per application, kept fixed along the branch.
    pub winding: i64,
    /// `m` of `P^m` (1 for `Q`).
    pub iterate: usize,
}

impl<F, M, I> Branch for MapBranch<'_, F, I>
where
    F: Fn(f64) -> M + Sync,
    M: VectorField<2>,
    I: Integrator + Sync,
{
    fn evaluate(&self, y: [f64; 2], p: f64) -> Result<Linearization, AnalysisError> {
        let model = (self.model_at)(p.exp());
        let map = StroboscopicMap::new(&model, self.integrator)?.iterated(self.iterate);
        let (my, dm) = apply_map(&map, self.kind, y)?;
        let ti = map.theta_idx;
        let residual = std::array::from_fn(|i| {
            my[i]
                - y[i]
                - if i == ti {
                    self.winding as f64 * PI
                } else {
                    0.0
                }
        });
        let jacobian =
            std::array::from_fn(|r| std::array::from_fn(|c| dm[r][c] - f64::from(r == c)));
        Ok(Linearization {
            residual,
            jacobian,
            stability: dm,
        })
    }
    fn spectrum(&self) -> Spectrum {
        match self.kind {
            MapKind::SymmetricHalf => Spectrum::HalfMap,
            _ => Spectrum::PeriodMap,
        }
    }
    fn physical(&self, p: f64) -> f64 {
        p.exp()
    }
    fn parameter_of(&self, x: f64) -> f64 {
        x.ln()
    }
    /// Sampled at 4000 points per application (the minimum is resolved to the sampling:
    /// enough to tell `1e-4` from `1e-2`).
    fn min_alpha(&self, y: [f64; 2], p: f64) -> Option<f64> {
        let model = (self.model_at)(p.exp());
        let map = StroboscopicMap::new(&model, self.integrator)
            .ok()?
            .iterated(self.iterate);
        let d = map.dense(y, 1, 4000).ok()?;
        Some(d.alpha().iter().copied().fold(f64::INFINITY, f64::min))
    }
}

/// Equilibria `v(y) = 0` of the autonomous family `model_at(p)` (the time argument of the
/// field is 0: the field must not depend on time, e.g. steady shear).
pub struct EquilibriumBranch<F> {
    /// The family of models.
    pub model_at: F,
}

impl<F, M> Branch for EquilibriumBranch<F>
where
    F: Fn(f64) -> M + Sync,
    M: VectorField<2>,
{
    fn evaluate(&self, y: [f64; 2], p: f64) -> Result<Linearization, AnalysisError> {
        let m = (self.model_at)(p);
        let j = m.jacobian(0.0, &y);
        Ok(Linearization {
            residual: m.rhs(0.0, &y),
            jacobian: j,
            stability: j,
        })
    }
    fn spectrum(&self) -> Spectrum {
        Spectrum::Flow
    }
}

/// Settings of [`continue_branch`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContinuationOptions {
    /// First arclength step; its sign sets the initial direction in `p`.
    pub initial_step: f64,
    /// Smallest step before the branch counts as lost.
    pub min_step: f64,
    /// Largest step.
    pub max_step: f64,
    /// Cap on accepted steps.
    pub max_steps: usize,
    /// Newton iterations per corrector.
    pub max_corrector_iterations: usize,
    /// Corrector convergence `|F| < residual_tol` (max norm).
    pub residual_tol: f64,
    /// Largest angle (radians) between successive tangents.
    pub max_tangent_angle: f64,
    /// The branch ends when `p` leaves this interval.
    pub p_bounds: (f64, f64),
    /// The branch ends when alpha (state component 0) leaves this interval.
    pub alpha_bounds: (f64, f64),
    /// Step of the central difference for `F_p`.
    pub fd_step: f64,
    /// Arclength bracket at which an event counts as located.
    pub locate_tol: f64,
    /// The branch ends when the largest multiplier modulus (maps) exceeds this: the map's
    /// integration error, amplified by `|mu|`, then exceeds `residual_tol`.
    pub max_multiplier: f64,
    /// Stop at the first event where the followed point stops being stable (what
    /// [`BranchResult::first_destabilising`] reports), instead of following the unstable
    /// branch on.
    pub stop_when_destabilised: bool,
    /// A map point with a multiplier `mu` such that `| |mu| - 1 | <= neutral_tol` is neutral
    /// (module docs): its stability and the sign of its test functions are within the map's
    /// error.
    pub neutral_tol: f64,
}

impl Default for ContinuationOptions {
    /// `residual_tol = 1e-9` as for [`super::fixed_points::NewtonOptions`] (100 times the
    /// map's integration error at DOP853 rtol 1e-10); `locate_tol = 1e-7`: the located
    /// parameter is then exact to about `1e-7` in `p` (`1e-7` relative in `f`), far below
    /// every tolerance that uses it; `max_multiplier = 1e3`: the integration error of one
    /// application (about `1e-12` relative at DOP853 rtol 1e-10 on these smooth periods)
    /// times `|mu|` stays below `residual_tol`; a tangent turn of at most 0.3 rad keeps the predictor
    /// within `ds^2 kappa / 2` of the branch for curvatures `kappa ~ 0.3/ds`;
    /// `neutral_tol = 1e-6`, the attractor search's
    /// ([`super::attractors::AttractorOptions::neutral_tol`]): four orders above the
    /// multipliers' error (the variational equations at DOP853 rtol 1e-10, about `1e-10`), and
    /// a cycle that close to neutral needs `> 1e6` periods to attract.
    fn default() -> Self {
        Self {
            initial_step: -0.02,
            min_step: 1e-7,
            max_step: 0.1,
            max_steps: 2000,
            max_corrector_iterations: 8,
            residual_tol: 1e-9,
            max_tangent_angle: 0.3,
            p_bounds: (f64::NEG_INFINITY, f64::INFINITY),
            alpha_bounds: (1e-6, f64::INFINITY),
            fd_step: 1e-4,
            locate_tol: 1e-7,
            max_multiplier: 1e3,
            stop_when_destabilised: false,
            neutral_tol: 1e-6,
        }
    }
}

/// A point of a continued branch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BranchPoint {
    /// The continuation parameter `p`.
    pub p: f64,
    /// The physical parameter (`f` for map branches).
    pub parameter: f64,
    /// The state `(alpha, theta)`, theta lifted.
    pub state: [f64; 2],
    /// Multipliers (maps) or eigenvalues (flows) `(re, im)`, largest modulus first.
    pub spectrum: Vec<(f64, f64)>,
    /// All multipliers inside the unit circle (maps; for `Q` this is stability under `P` as
    /// well) or all eigenvalues in the left half plane (flows).
    pub stable: bool,
}

/// The type of a located bifurcation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum BifurcationKind {
    /// Saddle-node: a multiplier `+1` (maps) or eigenvalue 0 (flows) where the branch turns.
    Fold,
    /// A multiplier `+1` (eigenvalue 0) where the branch does not turn: another branch
    /// crosses (transcritical or pitchfork of the continued map).
    BranchPoint,
    /// A multiplier of `P` through `-1`.
    PeriodDoubling,
    /// A multiplier of the half map `Q` through `-1`: `P = Q^2` has a multiplier `+1` there,
    /// and two asymmetric cycles (swapped by the symmetry) branch off the symmetric one.
    SymmetryBreakingPitchfork,
    /// A complex pair of multipliers through the unit circle (torus bifurcation).
    NeimarkSacker,
    /// A complex pair of eigenvalues through the imaginary axis (flows).
    Hopf,
}

/// A bifurcation located on a branch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bifurcation {
    /// Its type.
    pub kind: BifurcationKind,
    /// The continuation parameter there.
    pub p: f64,
    /// The physical parameter there (`f` for map branches).
    pub parameter: f64,
    /// Half the width of the final bracket, in the physical parameter.
    pub precision: f64,
    /// The state there.
    pub state: [f64; 2],
    /// The spectrum there (multipliers of the continued map, or eigenvalues).
    pub spectrum: Vec<(f64, f64)>,
    /// The point followed was stable just before the event (in the direction of travel).
    pub stable_before: bool,
    /// ... and just after it.
    pub stable_after: bool,
}

/// Why a branch was lost.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum LostReason {
    /// The corrector did not converge for any step down to `min_step`.
    NoConvergence,
    /// The tangent turned by more than `max_tangent_angle` at every step down to `min_step`.
    TangentTurn,
    /// The map or field could not be evaluated (an integration failed).
    Evaluation(String),
    /// The solution comes within `min_alpha < 1e-3` of the sphere `alpha = 0`, where the
    /// model is singular: the branch ends at the model's boundary (the cycle disappears
    /// through the sphere), not at a bifurcation.
    ReachesSphere {
        /// The smallest alpha along the last solution found.
        min_alpha: f64,
    },
}

/// An event along a branch.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Event {
    /// A located bifurcation.
    Bifurcation(Bifurcation),
    /// The continuation could not go on from here (not a bifurcation).
    Lost {
        /// The last point found.
        p: f64,
        /// Its physical parameter.
        parameter: f64,
        /// Its state.
        state: [f64; 2],
        /// Whether it was stable.
        stable: bool,
        /// Why.
        reason: LostReason,
    },
    /// A stretch of accepted map points, in order of travel, each with a multiplier within
    /// `neutral_tol` of the unit circle (module docs): not a bifurcation, and no bifurcation
    /// is located inside it.
    Neutral {
        /// The physical parameter of its first point.
        from: f64,
        /// ... and of its last.
        to: f64,
        /// Its accepted points.
        points: usize,
        /// Sign changes of the test functions between its points, left unlocated.
        unresolved_sign_changes: usize,
        /// The smallest `| |mu| - 1 |` over it.
        closest: f64,
    },
}

impl Event {
    /// The physical parameter of the event.
    pub fn parameter(&self) -> f64 {
        match self {
            Event::Bifurcation(b) => b.parameter,
            Event::Lost { parameter, .. } => *parameter,
            Event::Neutral { from, .. } => *from,
        }
    }
}

/// How a branch ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum BranchEnd {
    /// The parameter left `p_bounds`.
    ParameterBound,
    /// alpha left `alpha_bounds`.
    AlphaBound,
    /// `max_steps` accepted steps were taken.
    StepLimit,
    /// A multiplier exceeded `max_multiplier`: the point is too repelling to be resolved by
    /// the map's integration (maps only; not a bifurcation).
    MultiplierBound,
    /// The branch was lost (see the [`Event::Lost`] event).
    Lost,
    /// Stopped at the first destabilising event (`stop_when_destabilised`).
    Destabilised,
    /// The start could not be corrected onto the branch.
    NoStart,
}

/// A continued branch: its points, its events in order of travel, and how it ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BranchResult {
    /// What the spectrum means.
    pub spectrum: Spectrum,
    /// Accepted points, in order.
    pub points: Vec<BranchPoint>,
    /// Events, in order of travel.
    pub events: Vec<Event>,
    /// How it ended.
    pub end: BranchEnd,
}

impl BranchResult {
    /// The first event at which the followed point stops being stable (a bifurcation with
    /// `stable_before && !stable_after`), or the branch being lost while still stable.
    pub fn first_destabilising(&self) -> Option<&Event> {
        self.events.iter().find(|e| match e {
            Event::Bifurcation(b) => b.stable_before && !b.stable_after,
            Event::Lost { stable, .. } => *stable,
            Event::Neutral { .. } => false,
        })
    }

    /// The first neutral stretch ([`Event::Neutral`]), if any.
    pub fn first_neutral(&self) -> Option<&Event> {
        self.events
            .iter()
            .find(|e| matches!(e, Event::Neutral { .. }))
    }
}

/// `| |mu| - 1 |` of the multiplier closest to the unit circle (maps), `None` for a flow
/// (its Jacobian is analytic: the sign of its test functions is exact to rounding).
fn neutral_distance(stability: &[[f64; 2]; 2], spectrum: Spectrum) -> Option<f64> {
    (spectrum != Spectrum::Flow).then(|| {
        eigenvalues(stability)
            .iter()
            .map(|e| (e.0.hypot(e.1) - 1.0).abs())
            .fold(f64::INFINITY, f64::min)
    })
}

/// Adds the point at `parameter` with neutral distance `d` to the open neutral stretch (the
/// last event, when `open`), or starts one; returns whether the point is neutral.
fn record_neutral(
    events: &mut Vec<Event>,
    open: bool,
    parameter: f64,
    d: Option<f64>,
    tol: f64,
) -> bool {
    let Some(d) = d.filter(|d| *d <= tol) else {
        return false;
    };
    match events.last_mut() {
        Some(Event::Neutral {
            to,
            points,
            closest,
            ..
        }) if open => {
            *to = parameter;
            *points += 1;
            *closest = closest.min(d);
        }
        _ => events.push(Event::Neutral {
            from: parameter,
            to: parameter,
            points: 1,
            unresolved_sign_changes: 0,
            closest: d,
        }),
    }
    true
}

type X = [f64; 3];

fn dot(a: &X, b: &X) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn normalised(a: X) -> X {
    let n = dot(&a, &a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

/// Solves the 3x3 bordered system `a x = b` (nalgebra's LU with partial pivoting); `None`
/// when it is singular or the solution is not finite.
fn solve3(a: [[f64; 3]; 3], b: X) -> Option<X> {
    let m = Matrix3::from_fn(|r, c| a[r][c]);
    let x = m.lu().solve(&Vector3::from(b))?;
    x.iter()
        .all(|v| v.is_finite())
        .then_some([x[0], x[1], x[2]])
}

/// `F`, `[F_y | F_p]` and the stability matrix at `x`.
struct Eval {
    residual: [f64; 2],
    rows: [[f64; 3]; 2],
    stability: [[f64; 2]; 2],
}

fn eval<B: Branch + ?Sized>(b: &B, x: &X, h: f64) -> Result<Eval, AnalysisError> {
    let y = [x[0], x[1]];
    let lin = b.evaluate(y, x[2])?;
    let plus = b.evaluate(y, x[2] + h)?.residual;
    let minus = b.evaluate(y, x[2] - h)?.residual;
    let fp = [
        (plus[0] - minus[0]) / (2.0 * h),
        (plus[1] - minus[1]) / (2.0 * h),
    ];
    Ok(Eval {
        residual: lin.residual,
        rows: std::array::from_fn(|r| [lin.jacobian[r][0], lin.jacobian[r][1], fp[r]]),
        stability: lin.stability,
    })
}

/// The unit null vector of the 2x3 matrix `[F_y | F_p]` (the cross product of its rows),
/// oriented along `reference`.
fn tangent(rows: &[[f64; 3]; 2], reference: &X) -> X {
    let (a, b) = (rows[0], rows[1]);
    let t = normalised([
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]);
    if dot(&t, reference) < 0.0 {
        [-t[0], -t[1], -t[2]]
    } else {
        t
    }
}

/// Newton on `F(x) = 0`, `t.(x - pred) = 0` from `pred`; the converged point and its
/// evaluation, with the iterations used.
fn correct<B: Branch + ?Sized>(
    b: &B,
    pred: X,
    t: &X,
    opts: &ContinuationOptions,
) -> Result<Option<(X, Eval, usize)>, AnalysisError> {
    let mut x = pred;
    for it in 0..=opts.max_corrector_iterations {
        let e = eval(b, &x, opts.fd_step)?;
        let res = e.residual[0].abs().max(e.residual[1].abs());
        if !res.is_finite() {
            return Ok(None);
        }
        if res < opts.residual_tol {
            return Ok(Some((x, e, it)));
        }
        if it == opts.max_corrector_iterations {
            break;
        }
        let g = [
            -e.residual[0],
            -e.residual[1],
            -(t[0] * (x[0] - pred[0]) + t[1] * (x[1] - pred[1]) + t[2] * (x[2] - pred[2])),
        ];
        let Some(dx) = solve3([e.rows[0], e.rows[1], *t], g) else {
            return Ok(None);
        };
        for i in 0..3 {
            x[i] += dx[i];
        }
    }
    Ok(None)
}

/// The stability and the three test functions at a point (module table).
#[derive(Debug, Clone, Copy)]
struct Tests {
    stable: bool,
    fold: f64,
    flip: f64,
    neimark: f64,
    complex: bool,
}

fn tests(s: &[[f64; 2]; 2], spectrum: Spectrum) -> Tests {
    let tr = s[0][0] + s[1][1];
    let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
    let complex = 0.25 * tr * tr - det < 0.0;
    let ev = eigenvalues(s);
    match spectrum {
        Spectrum::Flow => Tests {
            stable: ev.iter().all(|e| e.0 < 0.0),
            fold: det,
            flip: 1.0,
            neimark: if det > 0.0 { tr } else { f64::NAN },
            complex,
        },
        _ => Tests {
            stable: ev.iter().all(|e| e.0.hypot(e.1) < 1.0),
            // det(S - I) = 1 - tr + det, det(S + I) = 1 + tr + det.
            fold: 1.0 - tr + det,
            flip: 1.0 + tr + det,
            neimark: det - 1.0,
            complex,
        },
    }
}

fn point<B: Branch + ?Sized>(b: &B, x: &X, e: &Eval) -> BranchPoint {
    let ev = eigenvalues(&e.stability);
    BranchPoint {
        p: x[2],
        parameter: b.physical(x[2]),
        state: [x[0], x[1]],
        stable: tests(&e.stability, b.spectrum()).stable,
        spectrum: ev,
    }
}

/// Which test function changed sign.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Which {
    Fold,
    Flip,
    Neimark,
}

fn value(t: &Tests, w: Which) -> f64 {
    match w {
        Which::Fold => t.fold,
        Which::Flip => t.flip,
        Which::Neimark => t.neimark,
    }
}

/// Locates the zero of test `which` between `xa` (arclength 0) and the accepted point at
/// arclength `ds` along `ta`, by the Illinois method on the arclength. Returns the point,
/// its evaluation and the bracket half-width in `p`.
#[allow(clippy::too_many_arguments)]
fn locate<B: Branch + ?Sized>(
    b: &B,
    xa: &X,
    ta: &X,
    ds: f64,
    (ga, gb): (f64, f64),
    xb: (&X, &Eval),
    which: Which,
    opts: &ContinuationOptions,
) -> Result<(X, Eval, f64), AnalysisError> {
    let spectrum = b.spectrum();
    let (mut s_lo, mut g_lo, mut s_hi, mut g_hi) = (0.0, ga, ds, gb);
    let (mut best_x, mut best_e) = (*xb.0, Eval { ..*xb.1 });
    let (mut p_lo, mut p_hi) = (xa[2], xb.0[2]);
    let mut side = 0i8;
    for _ in 0..60 {
        if (s_hi - s_lo).abs() < opts.locate_tol {
            break;
        }
        let mut s = s_lo - g_lo * (s_hi - s_lo) / (g_hi - g_lo);
        if !s.is_finite() || (s - s_lo) * (s - s_hi) >= 0.0 {
            s = 0.5 * (s_lo + s_hi);
        }
        let pred = [xa[0] + s * ta[0], xa[1] + s * ta[1], xa[2] + s * ta[2]];
        let Some((x, e, _)) = correct(b, pred, ta, opts)? else {
            // A trial the corrector cannot reach: bisect instead.
            let mid = 0.5 * (s_lo + s_hi);
            if (mid - s).abs() < opts.locate_tol {
                break;
            }
            s_hi = mid;
            continue;
        };
        let g = value(&tests(&e.stability, spectrum), which);
        if !g.is_finite() {
            break;
        }
        if (g > 0.0) == (g_lo > 0.0) {
            s_lo = s;
            g_lo = g;
            p_lo = x[2];
            if side == -1 {
                g_hi *= 0.5;
            }
            side = -1;
        } else {
            s_hi = s;
            g_hi = g;
            p_hi = x[2];
            if side == 1 {
                g_lo *= 0.5;
            }
            side = 1;
        }
        best_x = x;
        best_e = e;
        if g == 0.0 {
            break;
        }
    }
    let precision = 0.5 * (b.physical(p_hi) - b.physical(p_lo)).abs();
    Ok((best_x, best_e, precision))
}

/// Continues the branch of `problem` through `(y0, p0)` (first corrected at fixed `p0`) in
/// the direction of `opts.initial_step`'s sign in `p`, recording every event (module docs).
pub fn continue_branch<B: Branch + ?Sized>(
    problem: &B,
    y0: [f64; 2],
    p0: f64,
    opts: &ContinuationOptions,
) -> BranchResult {
    let spectrum = problem.spectrum();
    let mut result = BranchResult {
        spectrum,
        points: Vec::new(),
        events: Vec::new(),
        end: BranchEnd::NoStart,
    };
    // Start: Newton at fixed p (the hyperplane p = p0).
    let t_fixed = [0.0, 0.0, 1.0];
    let start = correct(
        problem,
        [y0[0], y0[1], p0],
        &t_fixed,
        &ContinuationOptions {
            max_corrector_iterations: 30,
            ..*opts
        },
    );
    let (mut x, mut e) = match start {
        Ok(Some((x, e, _))) => (x, e),
        _ => return result,
    };
    let dir = opts.initial_step.signum();
    let mut t = tangent(&e.rows, &[0.0, 0.0, dir]);
    let mut tst = tests(&e.stability, spectrum);
    result.points.push(point(problem, &x, &e));
    let mut neutral = record_neutral(
        &mut result.events,
        false,
        problem.physical(x[2]),
        neutral_distance(&e.stability, spectrum),
        opts.neutral_tol,
    );
    let mut ds = opts.initial_step.abs().clamp(opts.min_step, opts.max_step);
    let lost = |result: &mut BranchResult, x: &X, stable: bool, reason: LostReason| {
        result.events.push(Event::Lost {
            p: x[2],
            parameter: problem.physical(x[2]),
            state: [x[0], x[1]],
            stable,
            reason,
        });
        result.end = BranchEnd::Lost;
    };
    for _ in 0..opts.max_steps {
        // One accepted step, or the branch is lost.
        let mut reason = LostReason::NoConvergence;
        let accepted = loop {
            if ds < opts.min_step {
                break None;
            }
            let pred = [x[0] + ds * t[0], x[1] + ds * t[1], x[2] + ds * t[2]];
            match correct(problem, pred, &t, opts) {
                Err(err) => {
                    reason = LostReason::Evaluation(err.to_string());
                    ds *= 0.5;
                }
                Ok(None) => {
                    reason = LostReason::NoConvergence;
                    ds *= 0.5;
                }
                Ok(Some((xn, en, its))) => {
                    let tn = tangent(&en.rows, &t);
                    if dot(&t, &tn).clamp(-1.0, 1.0).acos() > opts.max_tangent_angle {
                        reason = LostReason::TangentTurn;
                        ds *= 0.5;
                    } else {
                        break Some((xn, en, tn, its));
                    }
                }
            }
        };
        let Some((xn, en, tn, its)) = accepted else {
            let reason = match problem.min_alpha([x[0], x[1]], x[2]) {
                Some(a) if a < 1e-3 => LostReason::ReachesSphere { min_alpha: a },
                _ => reason,
            };
            lost(&mut result, &x, tst.stable, reason);
            return result;
        };
        let tn_tests = tests(&en.stability, spectrum);
        let dn = neutral_distance(&en.stability, spectrum);
        // Both ends neutral: sign changes between them are the map's error (module docs).
        let unresolved = neutral && dn.is_some_and(|d| d <= opts.neutral_tol);
        // Sign changes of the test functions between x and xn, located in order.
        let mut found: Vec<Bifurcation> = Vec::new();
        for which in [Which::Fold, Which::Flip, Which::Neimark] {
            let (ga, gb) = (value(&tst, which), value(&tn_tests, which));
            if !(ga.is_finite() && gb.is_finite()) || (ga > 0.0) == (gb > 0.0) {
                continue;
            }
            if spectrum == Spectrum::Flow && which == Which::Flip {
                continue;
            }
            if unresolved {
                if let Some(Event::Neutral {
                    unresolved_sign_changes,
                    ..
                }) = result.events.last_mut()
                {
                    *unresolved_sign_changes += 1;
                }
                continue;
            }
            let located = locate(problem, &x, &t, ds, (ga, gb), (&xn, &en), which, opts);
            let Ok((xl, el, precision)) = located else {
                continue;
            };
            let lt = tests(&el.stability, spectrum);
            let kind = match (which, spectrum) {
                (Which::Fold, _) if t[2] * tn[2] < 0.0 => BifurcationKind::Fold,
                (Which::Fold, _) => BifurcationKind::BranchPoint,
                (Which::Flip, Spectrum::HalfMap) => BifurcationKind::SymmetryBreakingPitchfork,
                (Which::Flip, _) => BifurcationKind::PeriodDoubling,
                (Which::Neimark, _) if !lt.complex => continue, // a neutral saddle
                (Which::Neimark, Spectrum::Flow) => BifurcationKind::Hopf,
                (Which::Neimark, _) => BifurcationKind::NeimarkSacker,
            };
            found.push(Bifurcation {
                kind,
                p: xl[2],
                parameter: problem.physical(xl[2]),
                precision,
                state: [xl[0], xl[1]],
                spectrum: eigenvalues(&el.stability),
                stable_before: tst.stable,
                stable_after: tn_tests.stable,
            });
        }
        // In order of travel (arclength from x).
        found.sort_by(|a, b| {
            let d = |q: &Bifurcation| {
                (q.state[0] - x[0])
                    .hypot(q.state[1] - x[1])
                    .hypot(q.p - x[2])
            };
            d(a).total_cmp(&d(b))
        });
        let located = !found.is_empty();
        result
            .events
            .extend(found.into_iter().map(Event::Bifurcation));
        // A located event between two points closes the stretch before it.
        neutral = record_neutral(
            &mut result.events,
            neutral && !located,
            problem.physical(xn[2]),
            dn,
            opts.neutral_tol,
        );
        if opts.stop_when_destabilised && result.first_destabilising().is_some() {
            result.points.push(point(problem, &xn, &en));
            result.end = BranchEnd::Destabilised;
            return result;
        }
        x = xn;
        e = en;
        t = tn;
        tst = tn_tests;
        result.points.push(point(problem, &x, &e));
        if x[2] < opts.p_bounds.0 || x[2] > opts.p_bounds.1 {
            result.end = BranchEnd::ParameterBound;
            return result;
        }
        if x[0] < opts.alpha_bounds.0 || x[0] > opts.alpha_bounds.1 {
            result.end = BranchEnd::AlphaBound;
            return result;
        }
        let largest = result
            .points
            .last()
            .map_or(0.0, |q| q.spectrum.first().map_or(0.0, |e| e.0.hypot(e.1)));
        if spectrum != Spectrum::Flow && largest > opts.max_multiplier {
            result.end = BranchEnd::MultiplierBound;
            return result;
        }
        ds = if its <= 2 {
            (ds * 1.5).min(opts.max_step)
        } else if its >= 5 {
            ds * 0.7
        } else {
            ds
        };
    }
    let _ = e;
    result.end = BranchEnd::StepLimit;
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{DomainViolation, VectorField};

    /// `dx/dt = mu - x^2` (fold at mu = 0) with `dy/dt = -y`, parameter mu.
    struct SaddleNode(f64);
    impl VectorField<2> for SaddleNode {
        fn rhs(&self, _: f64, y: &[f64; 2]) -> [f64; 2] {
            [self.0 - y[0] * y[0], -y[1]]
        }
        fn jacobian(&self, _: f64, y: &[f64; 2]) -> [[f64; 2]; 2] {
            [[-2.0 * y[0], 0.0], [0.0, -1.0]]
        }
        fn domain_violation(&self, _: &[f64; 2]) -> Option<DomainViolation> {
            None
        }
        fn observe(&self, y: &[f64; 2]) -> (f64, f64) {
            (y[0], y[1])
        }
        fn names(&self) -> [&'static str; 2] {
            ["alpha", "theta"]
        }
    }

    /// Hopf normal form `dx = mu x - y`, `dy = x + mu y` (plus cubic terms that vanish at the
    /// equilibrium's linearisation): the pair `mu +- i` crosses at mu = 0.
    struct HopfNormal(f64);
    impl VectorField<2> for HopfNormal {
        fn rhs(&self, _: f64, y: &[f64; 2]) -> [f64; 2] {
            let r2 = y[0] * y[0] + y[1] * y[1];
            [
                self.0 * y[0] - y[1] - y[0] * r2,
                y[0] + self.0 * y[1] - y[1] * r2,
            ]
        }
        fn jacobian(&self, _: f64, y: &[f64; 2]) -> [[f64; 2]; 2] {
            let (x, z) = (y[0], y[1]);
            [
                [self.0 - 3.0 * x * x - z * z, -1.0 - 2.0 * x * z],
                [1.0 - 2.0 * x * z, self.0 - x * x - 3.0 * z * z],
            ]
        }
        fn domain_violation(&self, _: &[f64; 2]) -> Option<DomainViolation> {
            None
        }
        fn observe(&self, y: &[f64; 2]) -> (f64, f64) {
            (y[0], y[1])
        }
        fn names(&self) -> [&'static str; 2] {
            ["alpha", "theta"]
        }
    }

    /// A map family with the fixed point `y = 0` for every `p` and the diagonal multipliers
    /// `mu(p)` and `1/2`: `F = (S - I) y`.
    struct DiagonalMap(fn(f64) -> f64);
    impl Branch for DiagonalMap {
        fn evaluate(&self, y: [f64; 2], p: f64) -> Result<Linearization, AnalysisError> {
            let s = [[(self.0)(p), 0.0], [0.0, 0.5]];
            let jacobian = [[s[0][0] - 1.0, 0.0], [0.0, -0.5]];
            Ok(Linearization {
                residual: [jacobian[0][0] * y[0], -0.5 * y[1]],
                jacobian,
                stability: s,
            })
        }
        fn spectrum(&self) -> Spectrum {
            Spectrum::PeriodMap
        }
    }

    /// The located bifurcations of a branch, in order.
    fn bifurcations(r: &BranchResult) -> Vec<&Bifurcation> {
        r.events
            .iter()
            .filter_map(|e| match e {
                Event::Bifurcation(b) => Some(b),
                _ => None,
            })
            .collect()
    }

    fn map_opts() -> ContinuationOptions {
        ContinuationOptions {
            initial_step: 0.01,
            max_step: 0.02,
            alpha_bounds: (f64::NEG_INFINITY, f64::INFINITY),
            p_bounds: (-1.0, 1.0),
            ..ContinuationOptions::default()
        }
    }

    /// A multiplier that wanders `1e-9` about 1 (a conservative map seen through its
    /// integration error) changes the sign of `det(S - I)` about 30 times on `p in [0, 1]`:
    /// one neutral stretch over the whole branch, every sign change counted there, and no
    /// bifurcation reported.
    #[test]
    fn a_neutral_multiplier_is_one_stretch_not_a_string_of_branch_points() {
        let b = DiagonalMap(|p| 1.0 + 1e-9 * (100.0 * p).sin());
        let r = continue_branch(&b, [0.0, 0.0], -0.5, &map_opts());
        assert_eq!(r.end, BranchEnd::ParameterBound);
        assert_eq!(r.events.len(), 1, "{:?}", r.events);
        match r.events[0] {
            Event::Neutral {
                from,
                to,
                points,
                unresolved_sign_changes,
                closest,
            } => {
                assert_eq!(from, -0.5);
                assert!(to >= 1.0, "{to}");
                assert_eq!(points, r.points.len());
                // 100 p / pi ~ 48 zeros of the sine on [-0.5, 1]; steps of up to 0.02 miss
                // none of them (half-period 0.031), but the count is that of accepted steps
                // with a sign change: at least half.
                assert!(unresolved_sign_changes >= 24, "{unresolved_sign_changes}");
                assert!(closest <= 1e-9);
            }
            ref e => panic!("{e:?}"),
        }
        assert!(r.first_destabilising().is_none());
    }

    /// A multiplier crossing 1 with a finite speed (`mu = 1 + 0.1 p`) is a branch point,
    /// located at `p = 0` to `locate_tol`, even though points near it are within
    /// `neutral_tol`: one end of the bracket is outside the band.
    #[test]
    fn a_real_crossing_of_one_is_still_located() {
        let b = DiagonalMap(|p| 1.0 + 0.1 * p);
        let r = continue_branch(&b, [0.0, 0.0], -0.5, &map_opts());
        let found = bifurcations(&r);
        assert_eq!(found.len(), 1, "{:?}", r.events);
        assert_eq!(found[0].kind, BifurcationKind::BranchPoint);
        assert!(found[0].parameter.abs() < 1e-6, "{:?}", found[0]);
        assert!(found[0].stable_before && !found[0].stable_after);
    }

    /// The fold of `mu = x^2` is at mu = 0 exactly; located to `locate_tol = 1e-7` in
    /// arclength, `|mu| < 1e-6` allows for the secant's last bracket; the stable node
    /// (x > 0) is followed down to the fold and becomes the saddle after it.
    #[test]
    fn locates_an_exact_fold_and_turns_round_it() {
        let b = EquilibriumBranch {
            model_at: SaddleNode,
        };
        let opts = ContinuationOptions {
            initial_step: -0.05,
            alpha_bounds: (f64::NEG_INFINITY, f64::INFINITY),
            p_bounds: (-1.0, 1.0),
            ..ContinuationOptions::default()
        };
        let r = continue_branch(&b, [0.7, 0.0], 0.49, &opts);
        let folds = bifurcations(&r);
        assert_eq!(folds.len(), 1, "{:?}", r.events);
        assert_eq!(folds[0].kind, BifurcationKind::Fold);
        assert!(folds[0].parameter.abs() < 1e-6, "{:?}", folds[0]);
        assert!(folds[0].stable_before && !folds[0].stable_after);
        assert_eq!(r.end, BranchEnd::ParameterBound);
        assert!(r.points.last().unwrap().state[0] < 0.0);
    }

    /// The Hopf point of the normal form is mu = 0 exactly (trace 2 mu); it is found, typed
    /// Hopf, and the branch (x = y = 0 for every mu) has no fold.
    #[test]
    fn locates_an_exact_hopf_point() {
        let b = EquilibriumBranch {
            model_at: HopfNormal,
        };
        let opts = ContinuationOptions {
            initial_step: 0.03,
            alpha_bounds: (f64::NEG_INFINITY, f64::INFINITY),
            p_bounds: (-0.5, 0.5),
            ..ContinuationOptions::default()
        };
        let r = continue_branch(&b, [0.0, 0.0], -0.31, &opts);
        assert_eq!(r.events.len(), 1, "{:?}", r.events);
        match &r.events[0] {
            Event::Bifurcation(h) => {
                assert_eq!(h.kind, BifurcationKind::Hopf);
                assert!(h.parameter.abs() < 1e-6, "{h:?}");
                assert!(h.stable_before && !h.stable_after);
            }
            e => panic!("{e:?}"),
        }
    }
}
