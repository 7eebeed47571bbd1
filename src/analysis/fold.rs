//! Saddle-node (fold) bifurcations of the stroboscopic map by natural-parameter continuation
//! in the shear frequency (Sec. IV: the second limit cycle, Figs. 3b and 4a; Sec. VI: the
//! edges of the locking windows).
//!
//! A fixed point of `P_f` with winding `k` is followed from `f_start` in steps `h` (secant
//! predictor, Newton corrector of [`super::fixed_points::newton`]). A corrector that does not
//! converge within `max_jump` of the prediction means the branch has ended: the step is
//! halved and retried from the last point found, until `|h| < precision`. Near a fold the
//! node and the saddle approach each other like `sqrt(f - f_c)` and both are accepted (they
//! exist on the same side of the fold), so the bracket `[f_ok, f_ok + h]` of the last
//! success and the first failure contains the fold; the reported frequency is its midpoint,
//! with half its width as the stated precision. A branch whose point is unstable where it ends
//! (leading multiplier `|lambda| >= 1`: it lost stability through another bifurcation on the
//! way) yields no frequency, with a status saying so.

use super::attractors::{classify_cycle, CycleClass};
use super::fixed_points::{find_fixed_points, newton, NewtonOptions, SearchOptions};
use super::strobe::{state_distance, StroboscopicMap};
use crate::integrate::Method;
use crate::model::{
    Deformable, PaperFitV09, ShapeFunctions, ShearProtocol, VectorField, Viscosities,
};
use serde::Serialize;

/// Settings of [`continue_to_fold`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FoldOptions {
    /// First step as a fraction of `f_start` (negative: towards lower frequency).
    pub first_step: f64,
    /// Stop when the step is below this (absolute, in units of f*).
    pub precision: f64,
    /// Give up beyond these frequencies.
    pub f_bounds: (f64, f64),
    /// A corrector landing farther than this from the prediction is rejected (max norm).
    pub max_jump: f64,
    /// Newton settings.
    pub newton: NewtonOptions,
    /// The map followed is the `periods`-th iterate of `P_f` (a period-`q` cycle of a
    /// locking window `rho = p/q` is a fixed point of `P_f^q` with winding `p`); 1 for the
    /// period-1 cycles of Sec. IV.
    pub periods: usize,
}

impl Default for FoldOptions {
    fn default() -> Self {
        Self {
            first_step: -0.05,
            precision: 1e-5,
            f_bounds: (1e-3, 10.0),
            max_jump: 0.05,
            newton: NewtonOptions::default(),
            periods: 1,
        }
    }
}

/// A located fold.
#[derive(Debug, Clone, Serialize)]
pub struct Fold {
    /// The fold frequency (midpoint of the bracket); `None` when the branch did not end
    /// within the bounds.
    pub frequency: Option<f64>,
    /// `[last f with the fixed point, first f without]` (ordered as found).
    pub bracket: [f64; 2],
    /// Half the bracket width.
    pub precision: f64,
    /// Modulus of the largest multiplier at the last point found (-> 1 at the fold).
    pub last_multiplier: f64,
    /// Continuation steps taken.
    pub steps: usize,
    /// Independent estimate from the normal form: `(1 - |lambda|)^2` is linear in `f` near
    /// the fold; the line through the last two points found, extrapolated to zero.
    pub frequency_extrapolated: Option<f64>,
    /// `ok`, or why no fold was located.
    pub status: String,
}

/// Follows the fixed point `y_start` (winding `winding`) of the family `model_at(f)` from
/// `f_start` until it disappears (module docs).
pub fn continue_to_fold<const N: usize, M: VectorField<N>>(
    model_at: &dyn Fn(f64) -> M,
    method: &Method,
    f_start: f64,
    y_start: [f64; N],
    winding: i64,
    alpha_bounds: (f64, f64),
    opts: &FoldOptions,
) -> Fold {
    let mut f = f_start;
    let mut y = y_start;
    let mut prev: Option<(f64, [f64; N])> = None;
    let mut h = opts.first_step * f_start;
    let mut steps = 0;
    let mut last_multiplier = f64::NAN;
    let mut history: Vec<(f64, f64)> = Vec::new();
    while h.abs() >= opts.precision {
        let f_next = f + h;
        if f_next < opts.f_bounds.0 || f_next > opts.f_bounds.1 {
            return Fold {
                frequency: None,
                bracket: [f, f_next],
                precision: f64::NAN,
                last_multiplier,
                steps,
                frequency_extrapolated: None,
                status: format!(
                    "branch continues beyond f = {f_next:.4} (bounds {:?})",
                    opts.f_bounds
                ),
            };
        }
        // Secant predictor in f.
        let pred: [f64; N] = match prev {
            Some((fp, yp)) if (f - fp).abs() > 0.0 => {
                std::array::from_fn(|i| y[i] + (y[i] - yp[i]) * h / (f - fp))
            }
            _ => y,
        };
        let model = model_at(f_next);
        let map = StroboscopicMap::new(&model, method, opts.periods.max(1) as f64 / f_next);
        let ti = map.theta_idx;
        steps += 1;
        match newton(&map, pred, Some(winding), alpha_bounds, &opts.newton) {
            Ok(fp) if state_distance(&arr(&fp.state), &pred, ti) < opts.max_jump => {
                last_multiplier = fp.moduli()[0];
                history.push((f_next, (1.0 - last_multiplier).powi(2)));
                prev = Some((f, y));
                f = f_next;
                y = arr(&fp.state);
                h *= 1.5;
                if h.abs() > 0.1 * f {
                    h = 0.1 * f * h.signum();
                }
            }
            _ => h *= 0.5,
        }
    }
    let other = f + 2.0 * h;
    let frequency_extrapolated = match history.as_slice() {
        [.., (f1, q1), (f2, q2)] if q1 != q2 => Some(f2 - q2 * (f1 - f2) / (q1 - q2)),
        _ => None,
    };
    // The branch ended; it is the saddle-node of a node only if the point followed was still
    // stable there (at a saddle-node the leading multiplier tends to 1 from below). A point
    // that had lost stability on the way (through another bifurcation) is no attractor near
    // the end, so the end of the branch is not where the attracting cycle appears.
    let stable = last_multiplier < 1.0;
    Fold {
        frequency: stable.then_some(0.5 * (f + other)),
        bracket: [f, other],
        precision: 0.5 * (other - f).abs(),
        last_multiplier,
        steps,
        frequency_extrapolated,
        status: if stable {
            "ok".into()
        } else {
            format!(
                "the fixed point followed was unstable (|lambda| = {last_multiplier:.3}) where its branch ended at f = {f:.6}: not the saddle-node of an attractor"
            )
        },
    }
}

fn arr<const N: usize>(v: &[f64]) -> [f64; N] {
    std::array::from_fn(|i| v[i])
}

/// The stable fixed point of the second limit cycle (the cycle around `theta = -pi/2`) of the
/// deformable model at `(gamma_0, eta_in, f)`, zero mean shear, if it exists.
pub fn second_cycle_node(eta_in: f64, amplitude: f64, f: f64, method: &Method) -> Option<[f64; 2]> {
    let model = deformable(eta_in, amplitude, f);
    let map = StroboscopicMap::new(&model, method, 1.0 / f);
    let bounds = alpha_bounds();
    let fps = find_fixed_points(
        &map,
        PaperFitV09.alpha_rest(),
        bounds,
        &SearchOptions::default(),
    );
    fps.into_iter()
        .filter(|p| p.stable && p.winding == 0)
        .map(|p| arr::<2>(&p.state))
        .find(|y| {
            let spp = 200;
            map.dense(*y, 1, spp).ok().is_some_and(|d| {
                let theta: Vec<f64> = d.y.iter().map(|s| s[1]).collect();
                classify_cycle(&theta, spp, 1, 0, &model.shear) == CycleClass::AroundMinusHalfPi
            })
        })
}

/// The deformable model with the paper's V* = 0.9 fits under zero-mean oscillatory shear.
pub fn deformable(eta_in: f64, amplitude: f64, f: f64) -> Deformable<PaperFitV09> {
    Deformable::new(
        PaperFitV09,
        Viscosities {
            eta_in,
            eta_mb: 0.0,
        },
        ShearProtocol::oscillatory(amplitude, f),
    )
}

/// The alpha interval Newton may use: the open domain `(0, alpha_max)` shrunk by `1e-6`.
pub fn alpha_bounds() -> (f64, f64) {
    (1e-6, PaperFitV09.alpha_max() - 1e-6)
}

/// The saddle-node frequency below which the second limit cycle (around -pi/2) no longer
/// exists, for `(eta_in, gamma_0)` at zero mean shear: the node is found at the first of
/// `f = 0.25, 0.5, 1, 2` where it exists and continued downwards.
pub fn second_cycle_fold(eta_in: f64, amplitude: f64, method: &Method, opts: &FoldOptions) -> Fold {
    for f_start in [0.25, 0.5, 1.0, 2.0] {
        if let Some(y) = second_cycle_node(eta_in, amplitude, f_start, method) {
            let family = |f: f64| deformable(eta_in, amplitude, f);
            return continue_to_fold(&family, method, f_start, y, 0, alpha_bounds(), opts);
        }
    }
    Fold {
        frequency: None,
        bracket: [f64::NAN; 2],
        precision: f64::NAN,
        last_multiplier: f64::NAN,
        steps: 0,
        frequency_extrapolated: None,
        status: "no stable cycle around theta = -pi/2 found at f = 0.25, 0.5, 1, 2".into(),
    }
}
