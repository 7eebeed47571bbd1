//! Fixed points of the stroboscopic map by Newton's method, stable and unstable alike (the
//! nodes and saddles of Fig. 5a), with their Floquet multipliers.
//!
//! A fixed point with winding `k` solves `F(y) = P(y) - y - k pi e_theta = 0` (theta is an
//! angle modulo pi; `k` counts the pi-rotations per period). Newton's step solves
//! `(DP - I) dy = -F` with `DP` from the variational equations (see [`super::strobe`]); the
//! step is damped so that alpha moves by at most `max_step_alpha` and theta by at most
//! `max_step_theta`, and alpha is kept inside the model's domain. Convergence: `|F| <
//! residual_tol` (max norm). The multipliers are the eigenvalues of `DP` at the solution;
//! stable means all of modulus `< 1`.
//!
//! The same Newton iteration solves `Q(y) - y - k pi e_theta = 0` for the symmetric
//! half-period map `Q` of [`super::strobe`] ([`MapKind::SymmetricHalf`]): a symmetric cycle
//! is a fixed point of `Q`, and its `P` multipliers are the squares of the `Q` ones.
//! [`find_fixed_points`] searches both maps at zero mean shear, because a strongly repelling
//! symmetric saddle (`|lambda| ~ 4` at `(gamma_0, eta) = (0.1, 1)`, `f <= 0.005`) has a
//! Newton basin for `P` that the relaxed seeds miss, while for `Q` its multiplier is only
//! `|mu| = 2` and unrelaxed seeds on the `theta` grid reach it.

use super::error::AnalysisError;
use super::strobe::{eigenvalues, matrix2, reduce_theta_over_pi, state_distance, StroboscopicMap};
use crate::error::IntegrateError;
use crate::integrate::Integrator;
use crate::model::{LaneField, VectorField};
use nalgebra::Vector2;
use serde::Serialize;
use std::f64::consts::PI;

/// Settings of [`newton`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NewtonOptions {
    /// Iteration cap.
    pub max_iterations: usize,
    /// Convergence: `|P(y) - y - k pi e_theta| < residual_tol`.
    pub residual_tol: f64,
    /// Largest change of alpha per step.
    pub max_step_alpha: f64,
    /// Largest change of theta per step (radians).
    pub max_step_theta: f64,
}

impl Default for NewtonOptions {
    /// `residual_tol = 1e-9`: 100 times the map's integration error at the analyses'
    /// tolerance (DOP853 rtol 1e-10), so it is reachable, and small enough that the root is
    /// located to `1e-9 / |1 - lambda|`.
    fn default() -> Self {
        Self {
            max_iterations: 40,
            residual_tol: 1e-9,
            max_step_alpha: 0.02,
            max_step_theta: 0.1 * PI,
        }
    }
}

/// Which map a fixed point is a fixed point of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum MapKind {
    /// The period map `P` (or the iterate the [`StroboscopicMap`] stands for).
    Period,
    /// The symmetric half-period map `Q` (`P = Q^2`; zero mean shear only).
    SymmetricHalf,
}

/// `(M(y), DM(y))` for a map `M`, or why it could not be applied.
pub type Applied<const N: usize> = Result<([f64; N], [[f64; N]; N]), AnalysisError>;

/// `M(y)` and `DM(y)` for the map `kind` of `map`.
pub fn apply_map<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    kind: MapKind,
    y: [f64; N],
) -> Applied<N> {
    match kind {
        MapKind::Period => Ok(map.map_with_jacobian(y, 1)?),
        MapKind::SymmetricHalf => map.half_map_with_jacobian(y),
    }
}

/// [`apply_map`] from each of `starts`, in order, bit for bit the same (the variational
/// equations of all starts in one [`Integrator::integrate_many`]).
pub fn apply_map_many<const N: usize, M: LaneField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    kind: MapKind,
    starts: &[[f64; N]],
) -> Vec<Applied<N>> {
    let mapped = match kind {
        MapKind::Period => map.map_with_jacobian_many(starts, 1),
        MapKind::SymmetricHalf => match map.half_map_with_jacobian_many(starts) {
            Ok(m) => m,
            Err(e) => return starts.iter().map(|_| Err(e.clone())).collect(),
        },
    };
    mapped.into_iter().map(|r| r.map_err(Into::into)).collect()
}

/// `C = A B` for square matrices.
pub(crate) fn mat_mul<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> [[f64; N]; N] {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..N).map(|k| a[r][k] * b[k][c]).sum()))
}

/// A fixed point of the stroboscopic map.
#[derive(Debug, Clone, Serialize)]
pub struct FixedPoint {
    /// theta/pi reduced to `[-0.5, 0.5)`.
    pub theta_over_pi: f64,
    /// alpha (the fixed shape for one-variable models).
    pub alpha: f64,
    /// All multipliers inside the unit circle.
    pub stable: bool,
    /// Floquet multipliers: real parts, largest modulus first.
    pub multipliers: Vec<f64>,
    /// Imaginary parts of the multipliers (0 for real ones).
    pub multipliers_imag: Vec<f64>,
    /// Pi-rotations of theta per period.
    pub winding: i64,
    /// Final residual.
    pub residual: f64,
    /// Newton iterations used.
    pub iterations: usize,
    /// `period`: found as a fixed point of `P`; `symmetric_half`: of `Q` (a symmetric cycle;
    /// `stable`, `multipliers` and `winding` still refer to `P`).
    pub found_as: MapKind,
    /// For a symmetric cycle, the multipliers `(re, im)` of `DQ` (their squares are the `P`
    /// multipliers); `None` for a cycle found as a fixed point of `P` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub half_map_multipliers: Option<Vec<(f64, f64)>>,
    /// The state (in the model's component order).
    #[serde(skip)]
    pub state: Vec<f64>,
}

impl FixedPoint {
    /// Moduli `|lambda|` of the Floquet multipliers, largest first.
    pub fn moduli(&self) -> Vec<f64> {
        self.multipliers
            .iter()
            .zip(&self.multipliers_imag)
            .map(|(re, im)| re.hypot(*im))
            .collect()
    }
}

/// Why Newton's method did not converge.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum NewtonFailure {
    /// The iteration cap was reached.
    NoConvergence {
        /// Residual at the end.
        residual: f64,
    },
    /// `DP - I` is singular (a neutral family, or exactly at a fold).
    Singular,
    /// An integration failed.
    Integrate(IntegrateError),
    /// The map cannot be applied (the half-period map at non-zero mean shear).
    Map(AnalysisError),
}

impl From<AnalysisError> for NewtonFailure {
    fn from(e: AnalysisError) -> Self {
        match e {
            AnalysisError::Integrate(e) => NewtonFailure::Integrate(e),
            other => NewtonFailure::Map(other),
        }
    }
}

/// `F = P(y) - y - k pi e_theta`, `k` fixed or (when `None`) the nearest integer.
fn residual<const N: usize>(
    y: &[f64; N],
    py: &[f64; N],
    ti: usize,
    winding: Option<i64>,
) -> ([f64; N], i64) {
    let k = winding.unwrap_or_else(|| ((py[ti] - y[ti]) / PI).round() as i64);
    let f = std::array::from_fn(|i| {
        if i == ti {
            py[i] - y[i] - k as f64 * PI
        } else {
            py[i] - y[i]
        }
    });
    (f, k)
}

fn norm<const N: usize>(v: &[f64; N]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Solves `A x = b` for 1x1 and 2x2 `A` (nalgebra's LU with partial pivoting); `None` when
/// `A` is singular to working precision, `|det A| <= 1e-14 max|a_ij|^2` (the determinant's
/// own rounding error is about `eps max|a_ij|^2 = 2e-16 max|a_ij|^2`; at `1e-14` the
/// Newton step would be dominated by it).
pub(crate) fn solve<const N: usize>(a: &[[f64; N]; N], b: &[f64; N]) -> Option<[f64; N]> {
    match N {
        1 => (a[0][0] != 0.0).then(|| std::array::from_fn(|_| b[0] / a[0][0])),
        2 => {
            let a = matrix2(a);
            let det = a.determinant();
            if det.is_nan() || det.abs() <= 1e-14 * a.amax().powi(2) {
                return None;
            }
            let x = a.lu().solve(&Vector2::new(b[0], b[1]))?;
            Some(std::array::from_fn(|i| x[i]))
        }
        _ => None,
    }
}

/// Newton's method for a fixed point of `P` with winding `winding` (`None`: the nearest
/// integer at each step) from `y0`. `alpha_bounds` keeps the shape component inside the
/// domain.
pub fn newton<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    y0: [f64; N],
    winding: Option<i64>,
    alpha_bounds: (f64, f64),
    opts: &NewtonOptions,
) -> Result<FixedPoint, NewtonFailure> {
    newton_map(map, MapKind::Period, y0, winding, alpha_bounds, opts)
}

/// [`newton`] for the fixed points of the map `kind` (`Q(y) = y + k pi e_theta` for
/// [`MapKind::SymmetricHalf`]); the point returned describes the cycle under `P`.
pub fn newton_map<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    kind: MapKind,
    y0: [f64; N],
    winding: Option<i64>,
    alpha_bounds: (f64, f64),
    opts: &NewtonOptions,
) -> Result<FixedPoint, NewtonFailure> {
    let setup = NewtonSetup {
        kind,
        winding,
        alpha_bounds,
        opts,
    };
    let mut y = y0;
    let mut it = 0;
    loop {
        let applied = apply_map(map, kind, y);
        if let Some(done) = setup.step(map, &mut y, it, applied) {
            return done;
        }
        it += 1;
    }
}

/// [`newton_map`] from each of `starts`, in order, bit for bit the same: the open starts take
/// their Newton steps together, one [`apply_map_many`] per iteration (lane batches for our
/// explicit pairs), so a start's iterates, result and iteration count are those of
/// [`newton_map`] from it alone.
pub fn newton_many<const N: usize, M: LaneField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    kind: MapKind,
    starts: &[[f64; N]],
    winding: Option<i64>,
    alpha_bounds: (f64, f64),
    opts: &NewtonOptions,
) -> Vec<Result<FixedPoint, NewtonFailure>> {
    let setup = NewtonSetup {
        kind,
        winding,
        alpha_bounds,
        opts,
    };
    let mut y = starts.to_vec();
    let mut out: Vec<Option<Result<FixedPoint, NewtonFailure>>> =
        starts.iter().map(|_| None).collect();
    let mut open: Vec<usize> = (0..starts.len()).collect();
    let mut it = 0;
    while !open.is_empty() {
        let at: Vec<[f64; N]> = open.iter().map(|&i| y[i]).collect();
        let applied = apply_map_many(map, kind, &at);
        open = open
            .into_iter()
            .zip(applied)
            .filter_map(|(i, a)| match setup.step(map, &mut y[i], it, a) {
                Some(done) => {
                    out[i] = Some(done);
                    None
                }
                None => Some(i),
            })
            .collect();
        it += 1;
    }
    // Every start left `open` with its result.
    out.into_iter().flatten().collect()
}

/// What one Newton run is asked ([`newton_map`], [`newton_many`]).
struct NewtonSetup<'o> {
    kind: MapKind,
    winding: Option<i64>,
    alpha_bounds: (f64, f64),
    opts: &'o NewtonOptions,
}

impl NewtonSetup<'_> {
    /// Iteration `it` at `y`, given `(M(y), DM(y))`: the result when the run ends here
    /// (converged, the iteration cap, a singular `DM - I`, a failed map), otherwise `None`
    /// with `y` moved by the damped Newton step (module docs).
    fn step<const N: usize, M: VectorField<N>, I: Integrator>(
        &self,
        map: &StroboscopicMap<'_, N, M, I>,
        y: &mut [f64; N],
        it: usize,
        applied: Applied<N>,
    ) -> Option<Result<FixedPoint, NewtonFailure>> {
        let (opts, ti) = (self.opts, map.theta_idx);
        let (py, dp) = match applied {
            Ok(m) => m,
            Err(e) => return Some(Err(e.into())),
        };
        let (f, k) = residual(y, &py, ti, self.winding);
        let res = norm(&f);
        if res < opts.residual_tol {
            return Some(Ok(match self.kind {
                MapKind::Period => fixed_point(map, *y, &dp, k, res, it),
                MapKind::SymmetricHalf => {
                    // P = Q^2 and DQ is pi-periodic in theta, so DP = DQ DQ and a Q winding
                    // k gives P(y) = Q(y + k pi) = Q(y) - k pi = y: P winding 0.
                    let mut p = fixed_point(map, *y, &mat_mul(&dp, &dp), 0, res, it);
                    p.found_as = MapKind::SymmetricHalf;
                    p.half_map_multipliers = Some(eigenvalues(&dp));
                    p
                }
            }));
        }
        if it >= opts.max_iterations {
            return Some(Err(NewtonFailure::NoConvergence { residual: res }));
        }
        let a: [[f64; N]; N] = std::array::from_fn(|r| {
            std::array::from_fn(|c| dp[r][c] - if r == c { 1.0 } else { 0.0 })
        });
        let minus_f: [f64; N] = std::array::from_fn(|i| -f[i]);
        let Some(mut dy) = solve(&a, &minus_f) else {
            return Some(Err(NewtonFailure::Singular));
        };
        let mut scale: f64 = 1.0;
        for (i, d) in dy.iter().enumerate() {
            let cap = if i == ti {
                opts.max_step_theta
            } else {
                opts.max_step_alpha
            };
            if d.abs() > cap {
                scale = scale.min(cap / d.abs());
            }
        }
        for d in dy.iter_mut() {
            *d *= scale;
        }
        for i in 0..N {
            y[i] += dy[i];
            if i != ti {
                y[i] = y[i].clamp(self.alpha_bounds.0, self.alpha_bounds.1);
            }
        }
        None
    }
}

fn fixed_point<const N: usize, M: VectorField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    y: [f64; N],
    dp: &[[f64; N]; N],
    winding: i64,
    residual: f64,
    iterations: usize,
) -> FixedPoint {
    let ev = eigenvalues(dp);
    let (alpha, theta) = map.model.observe(&y);
    FixedPoint {
        theta_over_pi: reduce_theta_over_pi(theta),
        alpha,
        stable: ev.iter().all(|(re, im)| re.hypot(*im) < 1.0),
        multipliers: ev.iter().map(|e| e.0).collect(),
        multipliers_imag: ev.iter().map(|e| e.1).collect(),
        winding,
        residual,
        iterations,
        found_as: MapKind::Period,
        half_map_multipliers: None,
        state: y.to_vec(),
    }
}

/// Settings of [`find_fixed_points`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SearchOptions {
    /// Newton settings.
    pub newton: NewtonOptions,
    /// Number of seed angles in `[-pi/2, pi/2)`.
    pub seeds_theta: usize,
    /// Periods each seed is iterated before Newton (to land on the slow manifold: the
    /// "sinusoidal curve" of Fig. 5a onto which the map relaxes fast).
    pub relax_periods: usize,
    /// Two roots closer than this (max norm, theta mod pi) are the same.
    pub dedup_tol: f64,
    /// Further alpha seeds `alpha_seed (1 - j / (extra_alpha_seeds + 1))`, `j = 1..=extra`,
    /// from which Newton on `P` starts unrelaxed at every seed angle: relaxing first pulls a
    /// start away from a repelling fixed point, and one far below the rest shape (e.g. the
    /// unstable node at `alpha = 0.187` of `(gamma_0, eta, f) = (10, 8, 0.25)`, found by the
    /// independent analysis reference) is not reached from `alpha_seed`.
    pub extra_alpha_seeds: usize,
}

impl Default for SearchOptions {
    fn default() -> Self {
        Self {
            newton: NewtonOptions::default(),
            seeds_theta: 48,
            relax_periods: 1,
            dedup_tol: 1e-6,
            extra_alpha_seeds: 2,
        }
    }
}

/// Multi-start Newton: seeds at `theta/pi = -0.5 + (k + 0.5)/seeds` with `alpha = alpha_seed`,
/// each relaxed for `relax_periods` periods, then Newton with free winding; at zero mean
/// shear the same seeds, unrelaxed, also start Newton on the half-period map `Q` (module
/// docs), which finds the repelling symmetric saddles; and Newton on `P` starts unrelaxed
/// from lower alpha seeds ([`SearchOptions::extra_alpha_seeds`]). Distinct roots are returned
/// sorted by theta (a root found both ways is kept once, with its `Q` multipliers). Seeds that
/// fail are skipped (a seed is only a guess). The seeds of each map are iterated together
/// ([`StroboscopicMap::iterate_many`], [`newton_many`]), which gives each the result it has
/// alone.
pub fn find_fixed_points<const N: usize, M: LaneField<N>, I: Integrator>(
    map: &StroboscopicMap<'_, N, M, I>,
    alpha_seed: f64,
    alpha_bounds: (f64, f64),
    opts: &SearchOptions,
) -> Vec<FixedPoint> {
    let ti = map.theta_idx;
    let n = opts.seeds_theta.max(1);
    let seed = |k: usize, alpha: f64| -> [f64; N] {
        let theta = PI * (-0.5 + (k as f64 + 0.5) / n as f64);
        std::array::from_fn(|i| if i == ti { theta } else { alpha })
    };
    let grid: Vec<[f64; N]> = (0..n).map(|k| seed(k, alpha_seed)).collect();
    let relaxed: Vec<[f64; N]> = map
        .iterate_many(&grid, opts.relax_periods)
        .into_iter()
        .filter_map(|r| r.ok()?.pop())
        .collect();
    let extra = opts.extra_alpha_seeds;
    let unrelaxed = (0..if N > 1 { n * extra } else { 0 }).map(|idx| {
        let (k, j) = (idx % n, idx / n + 1);
        seed(k, alpha_seed * (1.0 - j as f64 / (extra + 1) as f64))
    });
    // Newton on P from the relaxed and the unrelaxed seeds in one batch, on Q from the grid.
    let starts: Vec<[f64; N]> = relaxed.iter().copied().chain(unrelaxed).collect();
    let newton_opts = &opts.newton;
    let mut roots = newton_many(
        map,
        MapKind::Period,
        &starts,
        None,
        alpha_bounds,
        newton_opts,
    );
    let unrelaxed_roots = roots.split_off(relaxed.len());
    let symmetric = if map.check_symmetric().is_ok() {
        let kind = MapKind::SymmetricHalf;
        newton_many(map, kind, &grid, None, alpha_bounds, newton_opts)
    } else {
        Vec::new()
    };
    let mut out: Vec<FixedPoint> = Vec::new();
    for r in roots
        .into_iter()
        .chain(symmetric)
        .chain(unrelaxed_roots)
        .filter_map(Result::ok)
    {
        let y: [f64; N] = std::array::from_fn(|i| r.state[i]);
        let dup = out.iter_mut().find(|q| {
            let z: [f64; N] = std::array::from_fn(|i| q.state[i]);
            state_distance(&y, &z, ti) < opts.dedup_tol
        });
        match dup {
            Some(q) => {
                if q.half_map_multipliers.is_none() {
                    q.half_map_multipliers = r.half_map_multipliers;
                }
            }
            None => out.push(r),
        }
    }
    out.sort_by(|a, b| a.theta_over_pi.total_cmp(&b.theta_over_pi));
    out
}
