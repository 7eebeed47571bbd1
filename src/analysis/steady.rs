//! Steady shear (`gamma_0 = 0`): the phase of the long-time deformable dynamics — tank-treading
//! (TT, a fixed point), tumbling (TB, theta rotates) or swinging (SW, theta and alpha
//! oscillate with theta bounded) — and, in TT, the fixed point `(alpha_ss, theta_ss)` with
//! `theta_ss = 0.5 arccos(1/B(alpha_ss))` (MODEL.md).

use super::strobe::matrix2;
use crate::error::IntegrateError;
use crate::model::{
    tank_treading_angle, Deformable, ShapeFunctions, ShearProtocol, VectorField, Viscosities,
};
use nalgebra::Vector2;
use serde::Serialize;

/// Dynamical phase in steady shear.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Phase {
    /// Tank-treading: stationary shape and angle.
    TT,
    /// Tumbling: theta rotates.
    TB,
    /// Swinging: theta and shape oscillate, theta bounded.
    SW,
}

/// Result of [`classify`].
#[derive(Debug, Clone, Serialize)]
pub struct SteadyState {
    /// The phase.
    pub phase: Phase,
    /// `B(alpha_ss)` at the TT fixed point.
    #[serde(rename = "B")]
    pub b: Option<f64>,
    /// Sheared shape at the TT fixed point.
    pub alpha_ss: Option<f64>,
    /// TT angle `0.5 arccos(1/B(alpha_ss))`.
    pub theta_ss: Option<f64>,
    /// Period of theta (TB: time for theta to fall by pi; SW: oscillation period), if any.
    pub period: Option<f64>,
}

/// Classifies the long-time dynamics of a deformable vesicle in steady shear `gamma > 0`,
/// started from its rest shape at `theta = 0`.
///
/// Criterion: after a transient of `200/gamma + 200` time units, over a window of
/// `100/gamma + 100`: theta falling by more than pi is TB; a theta range below `1e-7` rad, or
/// an oscillation still decaying towards a stable fixed point (the range over the second
/// half of the window below 99% of the first half's), is TT (then the fixed point is refined
/// by Newton's method on the RHS); otherwise SW. The integrator is
/// [`super::default_method`] (DOP853 at rtol 1e-10). This transient classification is the
/// cross-check of the bifurcation answer of [`bifurcation_boundaries`].
pub fn classify<S: ShapeFunctions + Clone>(
    shape: &S,
    v: Viscosities,
    gamma: f64,
) -> Result<SteadyState, IntegrateError> {
    let model = Deformable::new(shape.clone(), v, ShearProtocol::steady(gamma));
    let transient = 200.0 / gamma + 200.0;
    let window = 100.0 / gamma + 100.0;
    let n = 4001;
    let stops: Vec<f64> = (0..n)
        .map(|i| transient + window * i as f64 / (n - 1) as f64)
        .collect();
    let y0 = [shape.alpha_rest(), 0.0];
    let sol = super::default_method().integrate(&model, 0.0, y0, &stops)?;
    let theta: Vec<f64> = sol.y.iter().map(|y| y[1]).collect();
    let (lo, hi) = theta
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
            (l.min(x), h.max(x))
        });
    let drop = theta[0] - theta[n - 1];
    if drop.abs() > std::f64::consts::PI {
        let period = window / (drop.abs() / std::f64::consts::PI);
        return Ok(SteadyState {
            phase: Phase::TB,
            b: None,
            alpha_ss: None,
            theta_ss: None,
            period: Some(period),
        });
    }
    // A decaying oscillation is TT that has not converged yet: the theta range over the
    // second half of the window is below 99% of that over the first half (an SW cycle keeps
    // its amplitude to the sampling error, ~1e-4 relative at >= 100 samples per period),
    // and Newton from the last state finds a fixed point with both eigenvalues' real parts
    // negative.
    let range = |x: &[f64]| {
        let (l, h) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        h - l
    };
    let half = n / 2;
    let decaying = range(&theta[half..]) < 0.99 * range(&theta[..half]) && {
        let (a, t) = newton_fixed_point(&model, *sol.y.last().unwrap());
        let j = model.jacobian(0.0, &[a, t]);
        let v = model.rhs(0.0, &[a, t]);
        let j = matrix2(&j);
        v[0].abs().max(v[1].abs()) < 1e-10 && j.trace() < 0.0 && j.determinant() > 0.0
    };
    if hi - lo < 1e-7 || decaying {
        let (alpha_ss, theta_n) = newton_fixed_point(&model, *sol.y.last().unwrap());
        let b = model.tumbling_factor(alpha_ss);
        // The Newton angle itself: for eta_in > eta_c the fixed point sits at a negative
        // angle, theta_ss = -0.5 arccos(1/B) (the sheared shape is compressed, B > 1).
        let theta_ss = theta_n;
        debug_assert!(tank_treading_angle(b).is_none_or(|t| (t - theta_ss.abs()).abs() < 1e-6));
        return Ok(SteadyState {
            phase: Phase::TT,
            b: Some(b),
            alpha_ss: Some(alpha_ss),
            theta_ss: Some(theta_ss),
            period: None,
        });
    }
    // SW: period from upward mean crossings of theta.
    let mean = 0.5 * (lo + hi);
    let crossings: Vec<f64> = (1..n)
        .filter(|&i| theta[i - 1] < mean && theta[i] >= mean)
        .map(|i| {
            stops[i - 1]
                + (stops[i] - stops[i - 1]) * (mean - theta[i - 1]) / (theta[i] - theta[i - 1])
        })
        .collect();
    let period = (crossings.len() >= 2)
        .then(|| (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64);
    Ok(SteadyState {
        phase: Phase::SW,
        b: None,
        alpha_ss: None,
        theta_ss: None,
        period,
    })
}

/// Newton's method on `v(alpha, theta) = 0` with the analytic Jacobian (steady shear, so `t`
/// does not matter).
fn newton_fixed_point<M: VectorField<2>>(model: &M, mut y: [f64; 2]) -> (f64, f64) {
    for _ in 0..20 {
        let f = model.rhs(0.0, &y);
        let j = matrix2(&model.jacobian(0.0, &y));
        let det = j.determinant();
        if det == 0.0 || !det.is_finite() {
            break;
        }
        let Some(d) = j.lu().solve(&Vector2::new(f[0], f[1])) else {
            break;
        };
        let (dx, dy) = (d[0], d[1]);
        y = [y[0] - dx, y[1] - dy];
        if dx.abs() + dy.abs() < 1e-15 {
            break;
        }
    }
    (y[0], y[1])
}

/// The steady-flow phase boundaries at one shear rate: TT for `eta_in < eta_tt_end`, TB for
/// `eta_in > eta_tb_start`, SW in between (equal when there is no SW window).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Boundaries {
    /// Reduced shear rate.
    pub shear: f64,
    /// End of the TT phase.
    pub eta_tt_end: f64,
    /// Start of the TB phase.
    pub eta_tb_start: f64,
    /// Half-width of the final bisection bracket of each boundary.
    pub precision: f64,
}

/// Locates `eta_tt_end` and `eta_tb_start` at shear rate `gamma` by bisection on
/// [`classify`] in `0.5 <= eta_in <= 40` (`eta_mb = 0`) down to the bracket half-width
/// `precision`.
///
/// The classification's TT test (theta range below 1e-7 rad after the transient) makes
/// slowly converging TT states near the boundary read as SW, so `eta_tt_end` is a lower
/// bound accurate to the width of that slow zone; the tests check it against the analytic
/// low-shear limit `B(alpha_0) = 1` (eta_c = 5.27).
pub fn boundaries<S: ShapeFunctions + Clone>(
    shape: &S,
    gamma: f64,
    precision: f64,
) -> Result<Boundaries, IntegrateError> {
    boundaries_along(shape, gamma, precision, (0.5, 40.0), &|eta| Viscosities {
        eta_in: eta,
        eta_mb: 0.0,
    })
}

/// The same boundaries along any one-parameter family of viscosities `viscosities(x)`,
/// `x` in `range` (e.g. the membrane viscosity at `eta_in = 1`, Fig. 2a): TT below the
/// first returned value, TB above the second (the fields keep their `eta_*` names; they hold
/// `x`). A boundary outside `range` is reported as the range's end.
pub fn boundaries_along<S: ShapeFunctions + Clone>(
    shape: &S,
    gamma: f64,
    precision: f64,
    range: (f64, f64),
    viscosities: &dyn Fn(f64) -> Viscosities,
) -> Result<Boundaries, IntegrateError> {
    let phase = |x: f64| classify(shape, viscosities(x), gamma).map(|s| s.phase);
    let bisect = |pred: &dyn Fn(Phase) -> bool| -> Result<f64, IntegrateError> {
        let (mut lo, mut hi) = range;
        if !pred(phase(lo)?) {
            return Ok(lo);
        }
        if pred(phase(hi)?) {
            return Ok(hi);
        }
        while 0.5 * (hi - lo) > precision {
            let mid = 0.5 * (lo + hi);
            if pred(phase(mid)?) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(0.5 * (lo + hi))
    };
    let eta_tt_end = bisect(&|p| p == Phase::TT)?;
    let eta_tb_start = bisect(&|p| p != Phase::TB)?;
    Ok(Boundaries {
        shear: gamma,
        eta_tt_end,
        eta_tb_start,
        precision,
    })
}

/// Angular velocities of the fixed-shape KS vesicle (Fig. 2c), per unit shear rate:
/// the mean `<theta-dot>/gamma` (0 in TT, `-sqrt(1 - B^2)/2` in TB, from the tumbling period
/// `2 pi / (gamma sqrt(1 - B^2))` for theta to fall by pi) and the paper's
/// `theta-dot_m/gamma` with `theta-dot_m^2 = (1/pi) int_0^pi theta-dot^2 d theta
/// = (gamma/2)^2 (1 + B^2/2)`.
pub fn rigid_angular_velocities(b: f64) -> (f64, f64) {
    let mean = if b < 1.0 {
        -0.5 * (1.0 - b * b).sqrt()
    } else {
        0.0
    };
    (mean, 0.5 * (1.0 + 0.5 * b * b).sqrt())
}

/// Super- or subcritical Hopf bifurcation (sign of the first Lyapunov coefficient).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Criticality {
    /// `l1 < 0`: a small stable cycle (SW) is born as the focus loses stability.
    Supercritical,
    /// `l1 > 0`: an unstable cycle shrinks onto the focus; below the Hopf point the stable
    /// focus coexists with a large cycle (a bistable window).
    Subcritical,
}

/// How tank-treading ends along the viscosity family.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum TtEnd {
    /// Hopf bifurcation of the TT fixed point: its eigenvalues `+- i omega` cross the
    /// imaginary axis; SW begins (supercritical) or the state jumps (subcritical).
    Hopf {
        /// The parameter at the Hopf point.
        at: f64,
        /// Angular frequency `omega` of the eigenvalues there.
        omega: f64,
        /// First Lyapunov coefficient `l1` (Kuznetsov's normalisation, eq. 3.20).
        lyapunov: f64,
        /// Its sign.
        criticality: Criticality,
    },
    /// Saddle-node of the TT node with the saddle (eigenvalue 0): on the invariant circle
    /// of the cylinder, so theta starts to rotate at once (TT -> TB, no SW).
    SaddleNode {
        /// The parameter at the fold.
        at: f64,
    },
    /// TT is stable over the whole range.
    Beyond,
    /// No destabilising event was found but the branch ended before the end of the range
    /// (lost, or out of the alpha bounds): the TT end is not resolved.
    Unresolved {
        /// Where the continuation stopped.
        at: f64,
        /// How it ended.
        end: super::continuation::BranchEnd,
    },
}

/// How tumbling begins.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum TbStart {
    /// The saddle-node on the invariant circle that also ends TT.
    SaddleNodeOnCircle {
        /// The parameter.
        at: f64,
    },
    /// The SW cycle grows into the saddle (a homoclinic loop, where its period diverges) and
    /// is destroyed; the orbit leaving the unstable focus then rotates. Located by bisection
    /// on that escape test between the Hopf point and the fold where the fixed points vanish.
    Homoclinic {
        /// The parameter.
        at: f64,
        /// Where the unstable focus and the saddle meet and vanish (`>= at`).
        fixed_points_vanish: Option<f64>,
    },
    /// No TB within the range.
    Beyond,
}

/// The steady phase boundaries at one shear rate from the bifurcations of the steady system.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyBifurcations {
    /// Reduced shear rate.
    pub shear: f64,
    /// The end of TT.
    pub tt_end: TtEnd,
    /// The start of TB.
    pub tb_start: TbStart,
    /// Bisection half-width of the homoclinic point.
    pub precision: f64,
}

impl SteadyBifurcations {
    /// The TT end as a number (the range end when TT persists).
    pub fn eta_tt_end(&self, range_end: f64) -> f64 {
        match self.tt_end {
            TtEnd::Hopf { at, .. } | TtEnd::SaddleNode { at } => at,
            TtEnd::Beyond => range_end,
            TtEnd::Unresolved { .. } => f64::NAN,
        }
    }
    /// The TB start as a number (the range end when no TB).
    pub fn eta_tb_start(&self, range_end: f64) -> f64 {
        match self.tb_start {
            TbStart::SaddleNodeOnCircle { at } | TbStart::Homoclinic { at, .. } => at,
            TbStart::Beyond if matches!(self.tt_end, TtEnd::Unresolved { .. }) => f64::NAN,
            TbStart::Beyond => range_end,
        }
    }
    /// The phase at parameter `x` by these boundaries. A subcritical Hopf point leaves a
    /// bistable window below it that is not located here: the phase there is TT by the
    /// fixed point's stability (the cross-check may find the coexisting cycle). `None` when
    /// the TT end is unresolved.
    pub fn phase(&self, x: f64, range_end: f64) -> Option<Phase> {
        if self.eta_tt_end(range_end).is_nan() {
            return None;
        }
        Some(if x < self.eta_tt_end(range_end) {
            Phase::TT
        } else if x < self.eta_tb_start(range_end) {
            Phase::SW
        } else {
            Phase::TB
        })
    }
}

/// The first Lyapunov coefficient of the Hopf point `y0` of the planar field `v` with
/// Jacobian `a` (eigenvalues `+- i omega`), by Kuznetsov's invariant formula (*Elements of
/// Applied Bifurcation Theory*, eq. 3.20):
/// `l1 = Re(<p, C(q,q,q*)> - 2 <p, B(q, A^-1 B(q,q*))> + <p, B(q*, (2 i omega - A)^-1 B(q,q))>) / (2 omega)`
/// with `A q = i omega q`, `A^T p = -i omega p`, `<p, q> = 1`. `B` and `C` are central
/// differences of the analytic Jacobian (`h = 1e-4`: truncation `h^2 |v''''| ~ 1e-8`,
/// rounding `eps / h^2 ~ 1e-8` for the third derivatives, both far below the O(1) values
/// whose sign is read).
pub fn first_lyapunov<M: VectorField<2>>(model: &M, y0: [f64; 2]) -> f64 {
    use num_complex::Complex64 as C;
    let a = model.jacobian(0.0, &y0);
    let omega = matrix2(&a).determinant().sqrt();
    let i = C::new(0.0, 1.0);
    // q: (A - i omega) q = 0 -> q = (a01, i omega - a00) (or from the second row).
    let q = if a[0][1].abs() > 1e-300 {
        [C::from(a[0][1]), i * omega - a[0][0]]
    } else {
        [i * omega - a[1][1], C::from(a[1][0])]
    };
    // Kuznetsov's normalisation <q, q> = 1 (l1 scales with |q|^2).
    let qn = (q[0].norm_sqr() + q[1].norm_sqr()).sqrt();
    let q = [q[0] / qn, q[1] / qn];
    // p: (A^T + i omega) p = 0 -> p = (a10, -i omega - a00)... normalised by <p, q> = 1.
    let mut p = if a[1][0].abs() > 1e-300 {
        [C::from(a[1][0]), -i * omega - a[0][0]]
    } else {
        [-i * omega - a[1][1], C::from(a[0][1])]
    };
    let pq = p[0].conj() * q[0] + p[1].conj() * q[1];
    // <p, q> = conj(p) . q = 1  ->  scale p by conj(1 / pq).
    let s = (C::from(1.0) / pq).conj();
    p = [p[0] * s, p[1] * s];
    let h = 1e-4;
    let jac = |y: [f64; 2]| model.jacobian(0.0, &y);
    let shift = |d: [f64; 2], e: f64| [y0[0] + e * d[0], y0[1] + e * d[1]];
    // B(x, z) for real x, complex z: (J(y0 + h x) - J(y0 - h x)) z / (2h).
    let b_real = |x: [f64; 2], z: [C; 2]| -> [C; 2] {
        let (jp, jm) = (jac(shift(x, h)), jac(shift(x, -h)));
        std::array::from_fn(|r| {
            (0..2)
                .map(|c| z[c] * (jp[r][c] - jm[r][c]) / (2.0 * h))
                .sum()
        })
    };
    let b = |x: [C; 2], z: [C; 2]| -> [C; 2] {
        let re = b_real([x[0].re, x[1].re], z);
        let im = b_real([x[0].im, x[1].im], z);
        [re[0] + i * im[0], re[1] + i * im[1]]
    };
    // C(x, w, z) for real x, w: the mixed second difference of J times z.
    let c_real = |x: [f64; 2], w: [f64; 2], z: [C; 2]| -> [C; 2] {
        let d = |sx: f64, sw: f64| {
            jac([
                y0[0] + h * (sx * x[0] + sw * w[0]),
                y0[1] + h * (sx * x[1] + sw * w[1]),
            ])
        };
        let (pp, pm, mp, mm) = (d(1.0, 1.0), d(1.0, -1.0), d(-1.0, 1.0), d(-1.0, -1.0));
        std::array::from_fn(|r| {
            (0..2)
                .map(|c| z[c] * (pp[r][c] - pm[r][c] - mp[r][c] + mm[r][c]) / (4.0 * h * h))
                .sum()
        })
    };
    let (qr, qi) = ([q[0].re, q[1].re], [q[0].im, q[1].im]);
    let qc = [q[0].conj(), q[1].conj()];
    // C(q, q, z) = C(qr, qr, z) - C(qi, qi, z) + 2 i C(qr, qi, z) (symmetric, linear in z).
    let cqq = |z: [C; 2]| -> [C; 2] {
        let (x, y, w) = (c_real(qr, qr, z), c_real(qi, qi, z), c_real(qr, qi, z));
        std::array::from_fn(|r| x[r] - y[r] + 2.0 * i * w[r])
    };
    let dotp = |v: [C; 2]| p[0].conj() * v[0] + p[1].conj() * v[1];
    let solve = |m: [[C; 2]; 2], r: [C; 2]| -> [C; 2] {
        let d = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        [
            (r[0] * m[1][1] - r[1] * m[0][1]) / d,
            (m[0][0] * r[1] - m[1][0] * r[0]) / d,
        ]
    };
    let am: [[C; 2]; 2] = std::array::from_fn(|r| std::array::from_fn(|c| C::from(a[r][c])));
    let term1 = dotp(cqq(qc));
    let bqqc = b(q, qc);
    let ainv = solve(am, bqqc);
    let term2 = dotp(b(q, ainv));
    let two_iw: [[C; 2]; 2] = std::array::from_fn(|r| {
        std::array::from_fn(|c| if r == c { 2.0 * i * omega } else { C::from(0.0) } - am[r][c])
    });
    let bqq = b(q, q);
    let term3 = dotp(b(qc, solve(two_iw, bqq)));
    (term1 - 2.0 * term2 + term3).re / (2.0 * omega)
}

/// Whether the orbit leaving the unstable focus `y_focus` (perturbed by `1e-6` in theta)
/// rotates (theta moves by more than pi from it) within `t_max`.
fn escapes<M: VectorField<2>>(model: &M, y_focus: [f64; 2], t_max: f64) -> Option<bool> {
    let method = super::default_method();
    let n = 2000;
    let stops: Vec<f64> = (1..=n).map(|k| t_max * k as f64 / n as f64).collect();
    let sol = method
        .integrate(model, 0.0, [y_focus[0], y_focus[1] + 1e-6], &stops)
        .ok()?;
    Some(
        sol.y
            .iter()
            .any(|y| (y[1] - y_focus[1]).abs() > std::f64::consts::PI),
    )
}

/// The steady phase boundaries at shear rate `gamma` along `viscosities(x)`, `x` in `range`,
/// from the bifurcations of the TT fixed point (module [`super::continuation`], the
/// equilibria of the 2x2 autonomous system continued in `x`): the TT end is the first event
/// that destabilises the TT node (Hopf: `tr J = 0` with `det J > 0`; or a saddle-node:
/// `det J = 0`); after a Hopf point the TB start is the homoclinic destruction of the SW
/// cycle, located by bisection (to `precision`) on whether the orbit leaving the unstable
/// focus rotates within `t_max = 400/gamma + 400` (the SW period is about 10/gamma away from
/// the homoclinic point and diverges only logarithmically near it).
pub fn bifurcations_along<S: ShapeFunctions + Clone + Sync>(
    shape: &S,
    gamma: f64,
    precision: f64,
    range: (f64, f64),
    viscosities: &(dyn Fn(f64) -> Viscosities + Sync),
) -> SteadyBifurcations {
    use super::continuation::{
        continue_branch, BifurcationKind, ContinuationOptions, EquilibriumBranch, Event,
    };
    let model_at =
        |x: f64| Deformable::new(shape.clone(), viscosities(x), ShearProtocol::steady(gamma));
    let problem = EquilibriumBranch { model_at };
    let m0 = model_at(range.0);
    let a0 = shape.alpha_rest();
    let y0 = [
        a0,
        tank_treading_angle(m0.tumbling_factor(a0)).unwrap_or(0.0),
    ];
    let (a, t) = newton_fixed_point(&m0, y0);
    let opts = ContinuationOptions {
        initial_step: 0.01,
        max_step: 0.05,
        p_bounds: range,
        alpha_bounds: (1e-6, shape.alpha_max() - 1e-6),
        fd_step: 1e-6,
        ..ContinuationOptions::default()
    };
    let branch = continue_branch(&problem, [a, t], range.0, &opts);
    let mut tt_end = TtEnd::Beyond;
    let mut hopf_state = None;
    let mut vanish = None;
    for e in &branch.events {
        if let Event::Bifurcation(b) = e {
            match (b.kind, tt_end) {
                (BifurcationKind::Hopf, TtEnd::Beyond) if b.stable_before => {
                    let m = model_at(b.parameter);
                    let l1 = first_lyapunov(&m, b.state);
                    tt_end = TtEnd::Hopf {
                        at: b.parameter,
                        omega: b.spectrum[0].1.abs(),
                        lyapunov: l1,
                        criticality: if l1 < 0.0 {
                            Criticality::Supercritical
                        } else {
                            Criticality::Subcritical
                        },
                    };
                    hopf_state = Some(b.state);
                }
                (BifurcationKind::Fold, TtEnd::Beyond) if b.stable_before => {
                    tt_end = TtEnd::SaddleNode { at: b.parameter };
                }
                (BifurcationKind::Fold, TtEnd::Hopf { .. }) if vanish.is_none() => {
                    vanish = Some(b.parameter)
                }
                _ => {}
            }
        }
    }
    if tt_end == TtEnd::Beyond && branch.end != super::continuation::BranchEnd::ParameterBound {
        tt_end = TtEnd::Unresolved {
            at: branch.points.last().map_or(range.0, |q| q.p),
            end: branch.end,
        };
    }
    let tb_start = match tt_end {
        TtEnd::SaddleNode { at } => TbStart::SaddleNodeOnCircle { at },
        TtEnd::Beyond | TtEnd::Unresolved { .. } => TbStart::Beyond,
        TtEnd::Hopf { at, .. } => {
            // The unstable focus on the branch beyond the Hopf point (before the fold).
            let focus_at = |x: f64| -> Option<[f64; 2]> {
                let near = branch
                    .points
                    .iter()
                    .filter(|q| !q.stable && q.p > at)
                    .min_by(|p, q| (p.p - x).abs().total_cmp(&(q.p - x).abs()))?;
                let m = model_at(x);
                let y = newton_fixed_point(&m, near.state);
                let v = m.rhs(0.0, &[y.0, y.1]);
                (v[0].abs().max(v[1].abs()) < 1e-10).then_some([y.0, y.1])
            };
            let t_max = 400.0 / gamma + 400.0;
            let rotates = |x: f64| -> Option<bool> {
                let m = model_at(x);
                match focus_at(x) {
                    Some(y) => escapes(&m, y, t_max),
                    None => Some(true), // no fixed point left: rotation
                }
            };
            let hi_end = vanish.unwrap_or(range.1);
            let (mut lo, mut hi) = (at, hi_end);
            let _ = hopf_state;
            if rotates(hi) != Some(true) {
                TbStart::Beyond
            } else {
                while hi - lo > 2.0 * precision {
                    let mid = 0.5 * (lo + hi);
                    if rotates(mid) == Some(true) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                TbStart::Homoclinic {
                    at: 0.5 * (lo + hi),
                    fixed_points_vanish: vanish,
                }
            }
        }
    };
    SteadyBifurcations {
        shear: gamma,
        tt_end,
        tb_start,
        precision,
    }
}

/// [`bifurcations_along`] in `eta_in`, `0.5 <= eta_in <= 40`, `eta_mb = 0`.
pub fn bifurcation_boundaries<S: ShapeFunctions + Clone + Sync>(
    shape: &S,
    gamma: f64,
    precision: f64,
) -> SteadyBifurcations {
    bifurcations_along(shape, gamma, precision, (0.5, 40.0), &|eta| Viscosities {
        eta_in: eta,
        eta_mb: 0.0,
    })
}

/// The document of `vesicle steady` (and of the Python `vesicle_ks.steady`): the transient
/// classification's fields (`B`, `alpha_ss`, `theta_ss`, `period`), with `phase` from the
/// bifurcations of the steady system along eta_in at this shear rate
/// ([`bifurcation_boundaries`], precision 1e-3), `phase_by_transient` and `agree` (the
/// cross-check), and the bifurcations themselves. One function, so both front ends give the
/// same JSON.
pub fn report<S>(shape: &S, v: Viscosities, shear: f64) -> Result<serde_json::Value, IntegrateError>
where
    S: ShapeFunctions + Clone + Sync,
{
    let state = classify(shape, v, shear)?;
    let range_end = 40.0;
    let b = bifurcation_boundaries(shape, shear, 1e-3);
    let phase = b.phase(v.eta_in, range_end);
    let mut doc = serde_json::to_value(&state).expect("serialisable");
    if let Some(obj) = doc.as_object_mut() {
        obj.insert(
            "phase".into(),
            serde_json::to_value(phase).expect("serialisable"),
        );
        obj.insert(
            "phase_by_transient".into(),
            serde_json::to_value(state.phase).expect("serialisable"),
        );
        obj.insert("agree".into(), (phase == Some(state.phase)).into());
        obj.insert(
            "bifurcations".into(),
            serde_json::to_value(b).expect("serialisable"),
        );
        obj.insert(
            "convention".into(),
            "phase: by the bifurcations of the steady fixed point along eta_in (TT below the TT end, TB from the TB start); phase_by_transient: the transient classification, a cross-check; agree says whether they match".into(),
        );
    }
    Ok(doc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::DomainViolation;

    /// `dx = -y + a x r^2`, `dy = x + a y r^2`: a Hopf point at the origin with omega = 1,
    /// `dr/dt = a r^3`. In Kuznetsov's coordinate `w = <p, x>` with `<q, q> = 1` the circular
    /// eigenvector gives `|x|^2 = 2 |w|^2`, so `dw/dt = i w + 2 a w |w|^2`, `c1 = 2a` and
    /// `l1 = Re c1 / omega = 2a` exactly (same sign as `dr/dt`). The finite differences
    /// (h = 1e-4) of a cubic field are exact up to rounding (~1e-8), so 1e-6 is allowed.
    struct Cubic(f64);
    impl VectorField<2> for Cubic {
        fn rhs(&self, _: f64, y: &[f64; 2]) -> [f64; 2] {
            let r2 = y[0] * y[0] + y[1] * y[1];
            [-y[1] + self.0 * y[0] * r2, y[0] + self.0 * y[1] * r2]
        }
        fn jacobian(&self, _: f64, y: &[f64; 2]) -> [[f64; 2]; 2] {
            let (x, z, a) = (y[0], y[1], self.0);
            [
                [a * (3.0 * x * x + z * z), -1.0 + 2.0 * a * x * z],
                [1.0 + 2.0 * a * x * z, a * (x * x + 3.0 * z * z)],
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

    #[test]
    fn first_lyapunov_of_the_normal_form() {
        for a in [-0.7, 0.3] {
            let l1 = first_lyapunov(&Cubic(a), [0.0, 0.0]);
            assert!((l1 - 2.0 * a).abs() < 1e-6, "a = {a}: l1 = {l1}");
        }
    }
}
