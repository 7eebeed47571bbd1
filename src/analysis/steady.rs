//! Steady shear (`gamma_0 = 0`): the phase of the long-time deformable dynamics — tank-treading
//! (TT, a fixed point), tumbling (TB, theta rotates) or swinging (SW, theta and alpha
//! oscillate with theta bounded) — and, in TT, the fixed point `(alpha_ss, theta_ss)` with
//! `theta_ss = 0.5 arccos(1/B(alpha_ss))` (MODEL.md).

use crate::error::IntegrateError;
use crate::model::{
    tank_treading_angle, Deformable, ShapeFunctions, ShearProtocol, VectorField, Viscosities,
};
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
/// `100/gamma + 100`: theta falling by more than pi is TB; a theta range below `1e-7` rad is
/// TT (then the fixed point is refined by Newton's method on the RHS); otherwise SW. The
/// integrator is [`super::default_method`] (DOP853 at rtol 1e-10).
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
    if hi - lo < 1e-7 {
        let (alpha_ss, theta_n) = newton_fixed_point(&model, *sol.y.last().unwrap());
        let b = model.tumbling_factor(alpha_ss);
        let theta_ss = tank_treading_angle(b).unwrap_or(theta_n);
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
        let j = model.jacobian(0.0, &y);
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det == 0.0 || !det.is_finite() {
            break;
        }
        let dx = (f[0] * j[1][1] - f[1] * j[0][1]) / det;
        let dy = (j[0][0] * f[1] - j[1][0] * f[0]) / det;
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
