//! The Fokker–Planck equation of the noisy fixed-shape angle (paper Sec. VII):
//!
//! ```text
//! dP/dt = -d/dtheta ( v P ) + D d^2 P / dtheta^2,   v = gamma(t)/2 (-1 + B cos 2 theta)
//! ```
//! on the circle of period pi. With `P = sum_k p_k exp(2 i k theta)`, `p_{-k} = conj(p_k)`
//! and `p_0 = 1/pi` (normalisation), the drift couples only neighbouring modes:
//!
//! ```text
//! dp_k/dt = i k gamma(t) p_k - i k gamma(t) B/2 (p_{k-1} + p_{k+1}) - 4 D k^2 p_k,  k = 1..K
//! ```
//! with `p_{K+1} = 0`: a complex tridiagonal linear system `p' = J(t) p + g(t)`,
//! `J = gamma(t) A + D L`, the source `g` coming from `p_0` in the `k = 1` row.
//!
//! **Integrator.** The system is stiff for large `k` (`-4 D K^2`) and oscillatory
//! (`i gamma k`); we integrate it with our own L-stable, stiffly accurate SDIRK of order 4
//! with an embedded order-3 solution (Hairer & Wanner, *Solving ODEs II*, Sec. IV.6,
//! Table 6.5, gamma = 1/4). Each stage is one banded solve `(I - h/4 J(t_i)) Y_i = Z_i +
//! h/4 g(t_i)` by tridiagonal LU with partial pivoting (LAPACK `zgtsv`'s algorithm); the
//! step size is controlled by the embedded error estimate (elementary controller with
//! exponent 1/4), and steps are shortened to land exactly on every stop time.
//!
//! **Modes.** The periodic state at Peclet number chi has angular structure on the scale
//! `sqrt(D / gamma_0) = chi^{-1/2}`; [`modes_for`] starts from `K = 2 sqrt(chi) + 16` and
//! [`FokkerPlanck::with_converged_modes`] doubles K until the top fifth of the spectrum
//! carries less than `1e-10` (checked on the result, not assumed).

use crate::error::IntegrateError;
use crate::model::{FixedShape, ShearProtocol};
use num_complex::Complex64 as C;
use std::f64::consts::PI;

/// The starting number of Fourier modes for Peclet number `peclet`: `ceil(2 sqrt(chi)) + 16`.
pub fn modes_for(peclet: f64) -> usize {
    (2.0 * peclet.max(0.0).sqrt()).ceil() as usize + 16
}

/// Largest number of modes a solver may use.
pub const MAX_MODES: usize = 1 << 16;

/// SDIRK4 of Hairer & Wanner (Table IV.6.5): `c`, lower-triangular `A` (diagonal 1/4),
/// `b` (= last row of `A`: stiffly accurate) and the embedded order-3 weights `b_hat`.
pub mod sdirk4 {
    /// Stage times.
    pub const C: [f64; 5] = [0.25, 0.75, 11.0 / 20.0, 0.5, 1.0];
    /// The Butcher matrix (row i, columns 0..=i).
    pub const A: [[f64; 5]; 5] = [
        [0.25, 0.0, 0.0, 0.0, 0.0],
        [0.5, 0.25, 0.0, 0.0, 0.0],
        [17.0 / 50.0, -1.0 / 25.0, 0.25, 0.0, 0.0],
        [371.0 / 1360.0, -137.0 / 2720.0, 15.0 / 544.0, 0.25, 0.0],
        [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0, 0.25],
    ];
    /// Order-4 weights.
    pub const B: [f64; 5] = A[4];
    /// Embedded order-3 weights.
    pub const B_HAT: [f64; 5] = [59.0 / 48.0, -17.0 / 96.0, 225.0 / 32.0, -85.0 / 12.0, 0.0];
    /// The diagonal.
    pub const GAMMA: f64 = 0.25;
}

/// Work statistics of a Fokker–Planck solve.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct FpStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Number of modes.
    pub modes: usize,
}

/// The density's Fourier coefficients `p_1..p_K` at time `t` (`p_0 = 1/pi` implicit).
#[derive(Debug, Clone, PartialEq)]
pub struct FpState {
    /// Time.
    pub t: f64,
    /// `p_k` for `k = 1..=K` (index `k - 1`).
    pub coeffs: Vec<C>,
}

impl FpState {
    /// The uniform density at time `t`.
    pub fn uniform(t: f64, modes: usize) -> Self {
        Self {
            t,
            coeffs: vec![C::new(0.0, 0.0); modes],
        }
    }
    /// A delta at `theta0` (truncated to K modes; smoothed at once by diffusion).
    pub fn point(t: f64, modes: usize, theta0: f64) -> Self {
        Self {
            t,
            coeffs: (1..=modes)
                .map(|k| C::from_polar(1.0 / PI, -2.0 * k as f64 * theta0))
                .collect(),
        }
    }
    /// `E[cos 2 theta] = pi Re p_1`.
    pub fn mean_cos2(&self) -> f64 {
        PI * self.coeffs.first().map_or(0.0, |c| c.re)
    }
    /// The density `P(theta)` (per radian).
    pub fn density(&self, theta: f64) -> f64 {
        let z = C::from_polar(1.0, 2.0 * theta);
        let mut e = z;
        let mut s = 0.0;
        for c in &self.coeffs {
            s += (c * e).re;
            e *= z;
        }
        1.0 / PI + 2.0 * s
    }
    /// Largest `|p_k|` among the top fifth of the modes (the truncation indicator).
    pub fn tail(&self) -> f64 {
        let k = self.coeffs.len();
        self.coeffs[k - k / 5..]
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max)
    }
}

/// The Fokker–Planck solver for one fixed-shape model and diffusion constant.
#[derive(Debug, Clone)]
pub struct FokkerPlanck {
    /// `B` of the fixed shape.
    pub b: f64,
    /// Shear protocol.
    pub shear: ShearProtocol,
    /// Diffusion constant `D = gamma_0/chi` (`> 0`).
    pub diffusion: f64,
    /// Number of modes K.
    pub modes: usize,
    /// Local error tolerance on each coefficient (absolute; coefficients are `<= 1/pi`).
    pub tol: f64,
    /// `Some(h)`: take fixed steps of at most `h` with no error control (convergence tests).
    pub fixed_step: Option<f64>,
}

/// Tridiagonal solve with partial pivoting (LAPACK `zgtsv`): `dl` sub-, `d` main, `du`
/// super-diagonal, all overwritten; the solution replaces `rhs`. Returns false if singular.
fn gtsv(dl: &mut [C], d: &mut [C], du: &mut [C], rhs: &mut [C]) -> bool {
    let n = d.len();
    let abs1 = |z: C| z.re.abs() + z.im.abs();
    for i in 0..n.saturating_sub(1) {
        if abs1(d[i]) >= abs1(dl[i]) {
            if d[i] == C::new(0.0, 0.0) {
                return false;
            }
            let fact = dl[i] / d[i];
            d[i + 1] -= fact * du[i];
            rhs[i + 1] -= fact * rhs[i];
            dl[i] = C::new(0.0, 0.0);
        } else {
            let fact = d[i] / dl[i];
            d[i] = dl[i];
            let temp = d[i + 1];
            d[i + 1] = du[i] - fact * temp;
            if i + 2 < n {
                dl[i] = du[i + 1];
                du[i + 1] = -fact * dl[i];
            } else {
                dl[i] = C::new(0.0, 0.0);
            }
            du[i] = temp;
            let tb = rhs[i];
            rhs[i] = rhs[i + 1];
            rhs[i + 1] = tb - fact * rhs[i + 1];
        }
    }
    if d[n - 1] == C::new(0.0, 0.0) {
        return false;
    }
    rhs[n - 1] /= d[n - 1];
    if n > 1 {
        rhs[n - 2] = (rhs[n - 2] - du[n - 2] * rhs[n - 1]) / d[n - 2];
    }
    for i in (0..n.saturating_sub(2)).rev() {
        rhs[i] = (rhs[i] - du[i] * rhs[i + 1] - dl[i] * rhs[i + 2]) / d[i];
    }
    true
}

struct Work {
    dl: Vec<C>,
    d: Vec<C>,
    du: Vec<C>,
    k: [Vec<C>; 5],
    z: Vec<C>,
}

impl FokkerPlanck {
    /// The solver for `model` with diffusion `D` and `modes` Fourier modes.
    pub fn new(model: &FixedShape, diffusion: f64, modes: usize) -> Result<Self, IntegrateError> {
        if !(diffusion.is_finite() && diffusion > 0.0) {
            return Err(IntegrateError::InvalidSetting {
                field: "diffusion",
                value: diffusion.to_string(),
                allowed: "0 < D, finite",
            });
        }
        if !(2..=MAX_MODES).contains(&modes) {
            return Err(IntegrateError::InvalidSetting {
                field: "modes",
                value: modes.to_string(),
                allowed: "2 <= modes <= 65536",
            });
        }
        Ok(Self {
            b: model.b,
            shear: model.shear,
            diffusion,
            modes,
            tol: 1e-9,
            fixed_step: None,
        })
    }

    /// `y' = J(t) y + g(t)` evaluated into `out`.
    pub fn rhs(&self, t: f64, y: &[C], out: &mut [C]) {
        let gamma = self.shear.rate(t);
        let half_b = 0.5 * self.b;
        let n = y.len();
        for j in 0..n {
            let k = (j + 1) as f64;
            let prev = if j == 0 {
                C::new(1.0 / PI, 0.0)
            } else {
                y[j - 1]
            };
            let next = if j + 1 < n {
                y[j + 1]
            } else {
                C::new(0.0, 0.0)
            };
            out[j] = C::new(0.0, gamma * k) * (y[j] - half_b * (prev + next))
                - 4.0 * self.diffusion * k * k * y[j];
        }
    }

    /// Solves `(I - c J(t)) x = rhs + c g(t)` in place.
    fn stage_solve(&self, t: f64, c: f64, rhs: &mut [C], w: &mut Work, source: bool) -> bool {
        let gamma = self.shear.rate(t);
        let half_b = 0.5 * self.b;
        let n = rhs.len();
        for j in 0..n {
            let k = (j + 1) as f64;
            w.d[j] = C::new(1.0 + 4.0 * c * self.diffusion * k * k, -c * gamma * k);
            let off = C::new(0.0, c * gamma * k * half_b);
            // row j: coefficient of p_{k-1} is at dl[j-1], of p_{k+1} at du[j]
            if j > 0 {
                w.dl[j - 1] = off;
            }
            if j + 1 < n {
                w.du[j] = off;
            }
        }
        // source: row 0 picks up -i gamma B/2 p_0, times c
        if source {
            rhs[0] += C::new(0.0, -c * gamma * half_b / PI);
        }
        gtsv(&mut w.dl[..n - 1], &mut w.d[..n], &mut w.du[..n - 1], rhs)
    }

    /// Integrates `state` to each time in `stops` (sorted, `>= state.t`), calling `at_stop`
    /// with the state at each. Returns the work statistics.
    pub fn advance(
        &self,
        state: &mut FpState,
        stops: &[f64],
        at_stop: impl FnMut(usize, &FpState),
    ) -> Result<FpStats, IntegrateError> {
        self.advance_impl(state, stops, true, at_stop)
    }

    /// As [`advance`](Self::advance); `source = false` drops the `p_0` source (the
    /// homogeneous part, used for the period map's linear part).
    fn advance_impl(
        &self,
        state: &mut FpState,
        stops: &[f64],
        source: bool,
        mut at_stop: impl FnMut(usize, &FpState),
    ) -> Result<FpStats, IntegrateError> {
        crate::integrate::check_stops(state.t, stops)?;
        if state.coeffs.len() != self.modes {
            return Err(IntegrateError::InvalidSetting {
                field: "state",
                value: state.coeffs.len().to_string(),
                allowed: "one coefficient per mode",
            });
        }
        use sdirk4::{A, B, B_HAT, C as CS, GAMMA};
        let n = self.modes;
        let zero = C::new(0.0, 0.0);
        let mut w = Work {
            dl: vec![zero; n],
            d: vec![zero; n],
            du: vec![zero; n],
            k: std::array::from_fn(|_| vec![zero; n]),
            z: vec![zero; n],
        };
        let mut stats = FpStats {
            modes: n,
            ..FpStats::default()
        };
        let period = self.shear.period().unwrap_or(10.0);
        let mut h = period / 200.0;
        for (si, &stop) in stops.iter().enumerate() {
            while state.t < stop {
                if let Some(hf) = self.fixed_step {
                    let remaining = stop - state.t;
                    h = remaining / (remaining / hf - 1e-9).ceil().max(1.0);
                }
                let last = state.t + h >= stop - 1e-12 * stop.abs().max(1.0);
                let hs = if last { stop - state.t } else { h };
                // stages
                let mut ok = true;
                for i in 0..5 {
                    for m in 0..n {
                        let mut z = state.coeffs[m];
                        for (j, kj) in w.k.iter().enumerate().take(i) {
                            z += hs * A[i][j] * kj[m];
                        }
                        w.z[m] = z;
                    }
                    let mut y = w.z.clone();
                    let ti = state.t + CS[i] * hs;
                    if !self.stage_solve(ti, GAMMA * hs, &mut y, &mut w, source) {
                        ok = false;
                        break;
                    }
                    let inv = 1.0 / (GAMMA * hs);
                    for m in 0..n {
                        w.k[i][m] = (y[m] - w.z[m]) * inv;
                    }
                }
                let mut err = 0.0f64;
                if ok {
                    for m in 0..n {
                        let mut e = zero;
                        for i in 0..5 {
                            e += (B[i] - B_HAT[i]) * w.k[i][m];
                        }
                        err = err.max((hs * e).norm());
                    }
                    ok = err.is_finite();
                }
                let ratio = if ok && self.fixed_step.is_some() {
                    0.0
                } else if ok {
                    err / self.tol
                } else {
                    f64::INFINITY
                };
                if ratio <= 1.0 {
                    for m in 0..n {
                        let mut s = zero;
                        for i in 0..5 {
                            s += B[i] * w.k[i][m];
                        }
                        state.coeffs[m] += hs * s;
                    }
                    state.t = if last { stop } else { state.t + hs };
                    stats.steps += 1;
                } else {
                    stats.rejected += 1;
                }
                let fac = if ratio.is_finite() {
                    (0.9 * ratio.max(1e-12).powf(-0.25)).clamp(0.2, 4.0)
                } else {
                    0.2
                };
                if !(last && ratio <= 1.0) {
                    h = hs * fac;
                }
                if h < 1e-14 * period {
                    return Err(IntegrateError::StepSizeUnderflow {
                        t: state.t,
                        h,
                        state: vec![],
                    });
                }
            }
            at_stop(si, state);
        }
        Ok(stats)
    }

    /// The periodic state at phase 0 (`t = n/f`): the fixed point of the period map
    /// `p -> Phi p + c`, solved as `(I - Phi) p = c` by GMRES (complex, modified
    /// Gram–Schmidt, Givens rotations), each matrix–vector product one period of the
    /// homogeneous system. Plain period-by-period relaxation needs O(chi) periods at large
    /// chi for a time-reversible drift (the deterministic period map is the identity, so
    /// only the noise relaxes the density); GMRES needs about as many periods as there are
    /// slow modes. Converged when the true residual `|Phi p + c - p|_max < tol`. Returns the
    /// state, the number of periods integrated and the statistics.
    pub fn periodic_state(
        &self,
        tol: f64,
        max_periods: usize,
    ) -> Result<(FpState, usize, FpStats), IntegrateError> {
        let Some(period) = self.shear.period() else {
            return Ok((
                self.steady_state()?,
                0,
                FpStats {
                    modes: self.modes,
                    ..FpStats::default()
                },
            ));
        };
        let n = self.modes;
        let zero = C::new(0.0, 0.0);
        let mut total = FpStats {
            modes: n,
            ..FpStats::default()
        };
        let mut periods = 0usize;
        let map = |p: &[C],
                   source: bool,
                   total: &mut FpStats,
                   periods: &mut usize|
         -> Result<Vec<C>, IntegrateError> {
            let mut st = FpState {
                t: 0.0,
                coeffs: p.to_vec(),
            };
            let s = self.advance_impl(&mut st, &[period], source, |_, _| {})?;
            total.steps += s.steps;
            total.rejected += s.rejected;
            *periods += 1;
            Ok(st.coeffs)
        };
        let norm = |v: &[C]| v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let maxnorm = |v: &[C]| v.iter().map(|z| z.norm()).fold(0.0, f64::max);
        // start: two plain periods from the uniform density
        let mut x = vec![zero; n];
        for _ in 0..2 {
            x = map(&x, true, &mut total, &mut periods)?;
        }
        let max_krylov = 150.min(n);
        loop {
            // residual r = Phi x + c - x
            let fx = map(&x, true, &mut total, &mut periods)?;
            let r: Vec<C> = fx.iter().zip(&x).map(|(a, b)| a - b).collect();
            if maxnorm(&r) < tol {
                return Ok((FpState { t: 0.0, coeffs: x }, periods, total));
            }
            if periods >= max_periods {
                return Err(IntegrateError::TooManySteps {
                    max_steps: max_periods as u64,
                    t: periods as f64 * period,
                    t_end: f64::INFINITY,
                });
            }
            let beta = norm(&r);
            let mut v: Vec<Vec<C>> = vec![r.iter().map(|z| z / beta).collect()];
            let mut h: Vec<Vec<C>> = Vec::new(); // column j has j + 2 entries
            let mut cs: Vec<f64> = Vec::new();
            let mut sn: Vec<C> = Vec::new();
            let mut g = vec![C::new(beta, 0.0)];
            for j in 0..max_krylov {
                // w = (I - Phi) v_j
                let phiv = map(&v[j], false, &mut total, &mut periods)?;
                let mut w: Vec<C> = v[j].iter().zip(&phiv).map(|(a, b)| a - b).collect();
                let mut col = vec![zero; j + 2];
                for (i, vi) in v.iter().enumerate() {
                    let hij: C = vi.iter().zip(&w).map(|(a, b)| a.conj() * b).sum();
                    col[i] = hij;
                    for (wm, vm) in w.iter_mut().zip(vi) {
                        *wm -= hij * vm;
                    }
                }
                let wn = norm(&w);
                col[j + 1] = C::new(wn, 0.0);
                for i in 0..j {
                    let t = cs[i] * col[i] + sn[i] * col[i + 1];
                    col[i + 1] = -sn[i].conj() * col[i] + cs[i] * col[i + 1];
                    col[i] = t;
                }
                let (a, b) = (col[j], col[j + 1]);
                let nrm = (a.norm_sqr() + b.norm_sqr()).sqrt();
                let (c, s) = if a.norm() == 0.0 {
                    (0.0, C::new(1.0, 0.0))
                } else {
                    (a.norm() / nrm, (a / a.norm()) * b.conj() / nrm)
                };
                col[j] = c * a + s * b;
                col[j + 1] = zero;
                cs.push(c);
                sn.push(s);
                g.push(-s.conj() * g[j]);
                g[j] *= c;
                h.push(col);
                let done = g[j + 1].norm() < 0.1 * tol || wn == 0.0 || periods >= max_periods;
                if !done {
                    v.push(w.iter().map(|z| z / wn).collect());
                }
                if done || j + 1 == max_krylov {
                    // back-substitute H y = g
                    let m = j + 1;
                    let mut y = vec![zero; m];
                    for i in (0..m).rev() {
                        let mut s = g[i];
                        for k in i + 1..m {
                            s -= h[k][i] * y[k];
                        }
                        y[i] = s / h[i][i];
                    }
                    for (k, yk) in y.iter().enumerate() {
                        for (xm, vm) in x.iter_mut().zip(&v[k]) {
                            *xm += yk * vm;
                        }
                    }
                    break;
                }
            }
        }
    }

    /// Stationary density of steady shear (`gamma = mean`): solves `J p + g = 0` directly.
    pub fn steady_state(&self) -> Result<FpState, IntegrateError> {
        let gamma = self.shear.mean;
        let n = self.modes;
        let zero = C::new(0.0, 0.0);
        let mut w = Work {
            dl: vec![zero; n],
            d: vec![zero; n],
            du: vec![zero; n],
            k: std::array::from_fn(|_| Vec::new()),
            z: Vec::new(),
        };
        let half_b = 0.5 * self.b;
        for j in 0..n {
            let k = (j + 1) as f64;
            w.d[j] = C::new(-4.0 * self.diffusion * k * k, gamma * k);
            let off = C::new(0.0, -gamma * k * half_b);
            if j > 0 {
                w.dl[j - 1] = off;
            }
            if j + 1 < n {
                w.du[j] = off;
            }
        }
        let mut rhs = vec![zero; n];
        rhs[0] = C::new(0.0, gamma * half_b / PI);
        if !gtsv(
            &mut w.dl[..n - 1],
            &mut w.d[..n],
            &mut w.du[..n - 1],
            &mut rhs,
        ) {
            return Err(IntegrateError::Backend {
                method: "fokker_planck",
                t: 0.0,
                message: "singular stationary system".into(),
            });
        }
        Ok(FpState {
            t: 0.0,
            coeffs: rhs,
        })
    }

    /// The solver with `modes_for(chi)` modes, doubled until the periodic state's tail
    /// (largest |p_k| of the top fifth) is below `1e-10`. Returns the solver and the state.
    pub fn with_converged_modes(
        model: &FixedShape,
        diffusion: f64,
        peclet: f64,
        tol: f64,
        max_periods: usize,
    ) -> Result<(Self, FpState, usize, FpStats), IntegrateError> {
        let mut modes = modes_for(peclet);
        loop {
            let fp = Self::new(model, diffusion, modes)?;
            let (state, periods, stats) = fp.periodic_state(tol, max_periods)?;
            if state.tail() < 1e-10 || modes * 2 > MAX_MODES {
                return Ok((fp, state, periods, stats));
            }
            modes *= 2;
        }
    }
}

/// The density at each of `stops` from an initial uniform density (`theta0 = None`) or a
/// point `theta0` at `t = 0`, with the mode count doubled from [`modes_for`] until the tail
/// at every stop is below `1e-10`. Returns the states and the statistics of the last solve.
pub fn evolve_converged(
    model: &FixedShape,
    diffusion: f64,
    peclet: f64,
    theta0: Option<f64>,
    stops: &[f64],
) -> Result<(Vec<FpState>, FpStats), IntegrateError> {
    let mut modes = modes_for(peclet).max(if theta0.is_some() { 64 } else { 2 });
    loop {
        let fp = FokkerPlanck::new(model, diffusion, modes)?;
        let mut state = match theta0 {
            None => FpState::uniform(0.0, modes),
            Some(t) => FpState::point(0.0, modes, t),
        };
        let mut out = Vec::with_capacity(stops.len());
        let stats = fp.advance(&mut state, stops, |_, s| out.push(s.clone()))?;
        let tail = out.iter().map(FpState::tail).fold(0.0, f64::max);
        if tail < 1e-10 || modes * 2 > MAX_MODES {
            return Ok((out, stats));
        }
        modes *= 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Order conditions of the SDIRK4 tableau up to order 4 (exact rationals, so 1e-14).
    #[test]
    fn sdirk4_order_conditions() {
        use sdirk4::*;
        for i in 0..5 {
            let row: f64 = A[i].iter().sum();
            assert!((row - C[i]).abs() < 1e-14, "row {i}");
        }
        let dot = |w: &[f64; 5], v: &[f64; 5]| w.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        let ac: [f64; 5] = std::array::from_fn(|i| dot(&A[i], &C));
        let ac2: [f64; 5] =
            std::array::from_fn(|i| dot(&A[i], &std::array::from_fn(|j| C[j] * C[j])));
        let aac: [f64; 5] = std::array::from_fn(|i| dot(&A[i], &ac));
        let c2: [f64; 5] = std::array::from_fn(|i| C[i] * C[i]);
        let c3: [f64; 5] = std::array::from_fn(|i| C[i] * C[i] * C[i]);
        let cac: [f64; 5] = std::array::from_fn(|i| C[i] * ac[i]);
        let conds = [
            (dot(&B, &[1.0; 5]), 1.0),
            (dot(&B, &C), 0.5),
            (dot(&B, &c2), 1.0 / 3.0),
            (dot(&B, &ac), 1.0 / 6.0),
            (dot(&B, &c3), 0.25),
            (dot(&B, &cac), 1.0 / 8.0),
            (dot(&B, &ac2), 1.0 / 12.0),
            (dot(&B, &aac), 1.0 / 24.0),
        ];
        for (i, (got, want)) in conds.iter().enumerate() {
            assert!((got - want).abs() < 1e-13, "condition {i}: {got} vs {want}");
        }
        // embedded: order 3
        for (i, (got, want)) in [
            (dot(&B_HAT, &[1.0; 5]), 1.0),
            (dot(&B_HAT, &C), 0.5),
            (dot(&B_HAT, &c2), 1.0 / 3.0),
            (dot(&B_HAT, &ac), 1.0 / 6.0),
        ]
        .iter()
        .enumerate()
        {
            assert!(
                (got - want).abs() < 1e-13,
                "embedded condition {i}: {got} vs {want}"
            );
        }
    }

    #[test]
    fn gtsv_matches_dense_with_pivoting() {
        // a matrix that needs row interchanges (small diagonal)
        let n = 6;
        let d0: Vec<C> = (0..n).map(|i| C::new(0.01 * i as f64, 0.1)).collect();
        let dl0: Vec<C> = (0..n - 1).map(|i| C::new(1.0 + i as f64, -0.5)).collect();
        let du0: Vec<C> = (0..n - 1).map(|i| C::new(-0.3, 2.0 - i as f64)).collect();
        let x: Vec<C> = (0..n)
            .map(|i| C::new(i as f64 - 2.0, 0.5 * i as f64))
            .collect();
        let mut b: Vec<C> = (0..n)
            .map(|i| {
                let mut s = d0[i] * x[i];
                if i > 0 {
                    s += dl0[i - 1] * x[i - 1];
                }
                if i + 1 < n {
                    s += du0[i] * x[i + 1];
                }
                s
            })
            .collect();
        let (mut dl, mut d, mut du) = (dl0.clone(), d0.clone(), du0.clone());
        assert!(gtsv(&mut dl, &mut d, &mut du, &mut b));
        for i in 0..n {
            assert!((b[i] - x[i]).norm() < 1e-12, "{i}: {} vs {}", b[i], x[i]);
        }
    }
}
