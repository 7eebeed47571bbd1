//! The stroboscopic (period) map `P: y(n/f) -> y((n+1)/f)` of a periodically sheared model.
//!
//! The shear `gamma(t) = gamma_m + gamma_0 sin(2 pi f t)` has period `T = 1/f`, so the map
//! does not depend on `n`: every application integrates from `t = 0` to `t = T` (stop time
//! `1/f` computed once), which keeps `sin(2 pi f t)` evaluated at small arguments. A run of
//! `k` periods uses the stop times `n/f`, `n = 1..k`, each computed from `n`; every
//! integrator of [`crate::integrate`] lands on them exactly (fixed-step RK4 takes equal
//! steps between them, the adaptive methods stop there).
//!
//! The period comes from the model's own shear protocol ([`VectorField::shear`]), never
//! passed beside it; [`StroboscopicMap::new`] fails with [`AnalysisError::NotPeriodic`] when
//! the shear does not oscillate. The map is generic over any [`Integrator`].
//!
//! **The symmetric half-period map.** At zero mean shear `gamma(t + T/2) = -gamma(t)`, and the
//! KS equations are invariant under `(t, theta, gamma) -> (t + T/2, -theta, -gamma)`
//! (`d theta/dt = gamma/2 (-1 + B cos 2 theta)` and `gamma sin 2 theta` are both unchanged),
//! so with `R (alpha, theta) = (alpha, -theta)` and `Phi` the flow,
//! `Phi(T, T/2) = R Phi(T/2, 0) R` and `P = Q^2` with `Q = R Phi(T/2, 0)`
//! ([`StroboscopicMap::half_map_with_jacobian`]). A cycle that is its own mirror image half a
//! period later is a fixed point of `Q` (with a winding: `Q(y) = y + k pi e_theta`); its `P`
//! multipliers are the squares of its `Q` multipliers, so a `Q` multiplier through `-1` is a
//! `P` multiplier through `+1` that is *not* a fold but a symmetry-breaking pitchfork.
//!
//! Angles: the shape is symmetric under `theta -> theta + pi`, so states are compared with
//! theta modulo pi ([`state_distance`]); trajectories keep theta unwrapped.
//!
//! **Jacobian of the map (monodromy matrix).** [`StroboscopicMap::map_with_jacobian`]
//! integrates the variational equations `dPhi/dt = J(t, y) Phi`, `Phi(0) = I`, alongside the
//! state. We use them rather than finite differences of `P` because the shape direction of
//! the deformable map contracts by factors down to `1e-10` and below per period: a difference
//! quotient with step `h` has an absolute error about `h |P''| + eps_int / h >= 1e-5` at the
//! integrator tolerances we use, which would hide such multipliers and blur multipliers near
//! 1 at the fold, while the variational equations give `Phi` to the integrator's relative
//! tolerance in one run (instead of `N + 1`). Finite differences remain as a test oracle.
//!
//! **Many starts.** For a model with a [`LaneField`], [`StroboscopicMap::iterate_many`],
//! [`StroboscopicMap::map_with_jacobian_many`] and
//! [`StroboscopicMap::half_map_with_jacobian_many`] apply the map to many starts in one
//! [`Integrator::integrate_many`] (the variational equations are a `LaneField` too), each
//! start bit for bit what the one-start function gives.

use super::error::AnalysisError;
use crate::error::IntegrateError;
use crate::integrate::{Integrator, Samples};
use crate::model::lanes::{Real, LANES};
use crate::model::{DomainViolation, LaneField, Lanes, ShearProtocol, VectorField};
use nalgebra::Matrix2;
use std::f64::consts::PI;

/// Index of the `theta` component of a model's state (the last one for every model).
pub fn theta_index<const N: usize, M: VectorField<N>>(model: &M) -> usize {
    model
        .names()
        .iter()
        .position(|n| *n == "theta")
        .unwrap_or(N - 1)
}

/// `theta/pi` reduced to `[-0.5, 0.5)`.
pub fn reduce_theta_over_pi(theta: f64) -> f64 {
    let x = theta / PI;
    let r = x - (x + 0.5).floor();
    if r >= 0.5 {
        r - 1.0
    } else {
        r
    }
}

/// An angle difference reduced modulo pi to `[-pi/2, pi/2)`.
pub fn wrap_mod_pi(d: f64) -> f64 {
    PI * reduce_theta_over_pi(d)
}

/// Max-norm distance of two states with the theta component compared modulo pi.
pub fn state_distance<const N: usize>(a: &[f64; N], b: &[f64; N], theta_idx: usize) -> f64 {
    (0..N)
        .map(|i| {
            if i == theta_idx {
                wrap_mod_pi(a[i] - b[i]).abs()
            } else {
                (a[i] - b[i]).abs()
            }
        })
        .fold(0.0, f64::max)
}

impl<const N: usize, M: LaneField<N>, I: Integrator> StroboscopicMap<'_, N, M, I> {
    /// [`StroboscopicMap::iterate`] from each of `starts`, in order, bit for bit the same
    /// ([`Integrator::integrate_many`]: lane batches for our explicit pairs).
    pub fn iterate_many(
        &self,
        starts: &[[f64; N]],
        periods: usize,
    ) -> Vec<Result<Vec<[f64; N]>, IntegrateError>> {
        if periods == 0 {
            return starts.iter().map(|y0| Ok(vec![*y0])).collect();
        }
        let stops: Vec<f64> = (1..=periods).map(|n| n as f64 * self.period).collect();
        self.method
            .integrate_many(self.model, 0.0, starts, &stops)
            .into_iter()
            .zip(starts)
            .map(|(sol, y0)| {
                sol.map(|sol| {
                    let mut out = Vec::with_capacity(periods + 1);
                    out.push(*y0);
                    out.extend(sol.y);
                    out
                })
            })
            .collect()
    }

    /// [`StroboscopicMap::map_with_jacobian`] from each of `starts`, in order, bit for bit the
    /// same (the variational equations of all starts through [`Integrator::integrate_many`]).
    pub fn map_with_jacobian_many(&self, starts: &[[f64; N]], p: usize) -> Vec<MapResult<N>> {
        self.flow_with_jacobian_many(starts, p.max(1) as f64 * self.period)
    }

    /// [`StroboscopicMap::half_map_with_jacobian`] from each of `starts`, in order, bit for bit
    /// the same. Fails with [`AnalysisError::NotSymmetric`] at non-zero mean shear.
    pub fn half_map_with_jacobian_many(
        &self,
        starts: &[[f64; N]],
    ) -> Result<Vec<MapResult<N>>, AnalysisError> {
        self.check_symmetric()?;
        let flows = self.flow_with_jacobian_many(starts, 0.5 / self.shear.frequency);
        Ok(flows
            .into_iter()
            .map(|r| r.map(|f| self.reflect(f)))
            .collect())
    }

    fn flow_with_jacobian_many(&self, starts: &[[f64; N]], stop: f64) -> Vec<MapResult<N>> {
        match N {
            1 => self.variational_many::<2>(starts, stop),
            2 => self.variational_many::<6>(starts, stop),
            _ => starts
                .iter()
                .map(|_| Err(unsupported_dimension::<N>()))
                .collect(),
        }
    }

    fn variational_many<const K: usize>(
        &self,
        starts: &[[f64; N]],
        stop: f64,
    ) -> Vec<MapResult<N>> {
        let var = Variational::<N, M> { model: self.model };
        let z0: Vec<[f64; K]> = starts.iter().map(tangent_start).collect();
        self.method
            .integrate_many::<K, _>(&var, 0.0, &z0, &[stop])
            .into_iter()
            .map(|sol| sol.map(|sol| tangent_split(&sol.y[0])))
            .collect()
    }
}

/// A map's image and Jacobian `(M(y), DM(y))`, or why the integration failed.
pub type MapResult<const N: usize> = Result<([f64; N], [[f64; N]; N]), IntegrateError>;

/// The variational equations are instantiated for one- and two-variable models only.
fn unsupported_dimension<const N: usize>() -> IntegrateError {
    IntegrateError::InvalidSetting {
        field: "state dimension",
        value: N.to_string(),
        allowed: "1 or 2 (the variational equations are instantiated for the crate's models)",
    }
}

/// `z0 = (y0, I)`: the start of the variational equations (`Phi` row-major).
fn tangent_start<const N: usize, const K: usize>(y0: &[f64; N]) -> [f64; K] {
    debug_assert_eq!(K, N + N * N);
    std::array::from_fn(|i| {
        if i < N {
            y0[i]
        } else {
            let k = i - N;
            if k / N == k % N {
                1.0
            } else {
                0.0
            }
        }
    })
}

/// `z = (y, Phi)` split into the state and the row-major `N x N` matrix `Phi`.
fn tangent_split<const N: usize, const K: usize>(z: &[f64; K]) -> ([f64; N], [[f64; N]; N]) {
    let y: [f64; N] = std::array::from_fn(|i| z[i]);
    let jac: [[f64; N]; N] = std::array::from_fn(|r| std::array::from_fn(|c| z[N + r * N + c]));
    (y, jac)
}

/// The stroboscopic map of one model under periodic shear (or its `m`-th iterate, see
/// [`StroboscopicMap::iterated`]).
#[derive(Debug, Clone, Copy)]
pub struct StroboscopicMap<'a, const N: usize, M: VectorField<N>, I: Integrator> {
    /// The model (its shear is periodic).
    pub model: &'a M,
    /// The integrator.
    pub method: &'a I,
    /// The time one application of the map spans: `m/f` (`m = 1` unless iterated).
    pub period: f64,
    /// The shear protocol the period was taken from.
    pub shear: ShearProtocol,
    /// Index of theta in the state.
    pub theta_idx: usize,
}

impl<'a, const N: usize, M: VectorField<N>, I: Integrator> StroboscopicMap<'a, N, M, I> {
    /// The period map of `model` integrated by `method`; the period `1/f` is the model's
    /// shear period. Fails when the model has no oscillating shear.
    pub fn new(model: &'a M, method: &'a I) -> Result<Self, AnalysisError> {
        let shear = model.shear();
        let period = shear
            .and_then(|s| s.period())
            .filter(|p| p.is_finite() && *p > 0.0)
            .ok_or(AnalysisError::NotPeriodic { shear })?;
        Ok(Self {
            model,
            method,
            period,
            shear: shear.expect("checked above"),
            theta_idx: theta_index(model),
        })
    }

    /// The `m`-th iterate `P^m` as a map of its own (period `m/f`; a period-`m` cycle of `P`
    /// is a fixed point of it). `m = 0` is taken as 1.
    pub fn iterated(mut self, m: usize) -> Self {
        self.period = m.max(1) as f64 / self.shear.frequency;
        self
    }

    /// Checks that the half-period map `Q` is defined: zero mean shear (module docs).
    pub fn check_symmetric(&self) -> Result<(), AnalysisError> {
        if self.shear.mean == 0.0 {
            Ok(())
        } else {
            Err(AnalysisError::NotSymmetric {
                mean: self.shear.mean,
            })
        }
    }

    /// The symmetric half-period map `Q(y) = R Phi(T/2, 0) y` with `R: theta -> -theta`, and
    /// its Jacobian `R D Phi(T/2, 0)` (module docs; `T = 1/f`, whatever [`Self::iterated`]
    /// set). Fails with [`AnalysisError::NotSymmetric`] at non-zero mean shear.
    pub fn half_map_with_jacobian(
        &self,
        y0: [f64; N],
    ) -> Result<([f64; N], [[f64; N]; N]), AnalysisError> {
        self.check_symmetric()?;
        Ok(self.reflect(self.flow_with_jacobian(y0, 0.5 / self.shear.frequency)?))
    }

    /// `y0` followed by the states at `t = n T`, `n = 1..=periods` (so `periods + 1` states).
    pub fn iterate(&self, y0: [f64; N], periods: usize) -> Result<Vec<[f64; N]>, IntegrateError> {
        if periods == 0 {
            return Ok(vec![y0]);
        }
        let stops: Vec<f64> = (1..=periods).map(|n| n as f64 * self.period).collect();
        let sol = self.method.integrate(self.model, 0.0, y0, &stops)?;
        let mut out = Vec::with_capacity(periods + 1);
        out.push(y0);
        out.extend(sol.y);
        Ok(out)
    }

    /// One application `P(y0)`.
    pub fn map(&self, y0: [f64; N]) -> Result<[f64; N], IntegrateError> {
        let sol = self.method.integrate(self.model, 0.0, y0, &[self.period])?;
        Ok(sol.y[0])
    }

    /// The trajectory from `y0` over `periods` periods from `t = 0`, observed
    /// ([`VectorField::observe`]) at `samples_per_period` times per period (`t = k T /
    /// samples_per_period`, landed on exactly) plus the start.
    pub fn dense(
        &self,
        y0: [f64; N],
        periods: usize,
        samples_per_period: usize,
    ) -> Result<Samples, IntegrateError> {
        let k = periods.max(1) * samples_per_period.max(1);
        let dt = self.period / samples_per_period.max(1) as f64;
        let stops: Vec<f64> = (1..=k).map(|i| i as f64 * dt).collect();
        let sol = self.method.integrate(self.model, 0.0, y0, &stops)?;
        let mut out = Samples::with_capacity(k + 1);
        for (t, y) in std::iter::once(0.0)
            .zip([y0])
            .chain(stops.into_iter().zip(sol.y))
        {
            let (alpha, theta) = self.model.observe(&y);
            out.push(t, alpha, theta);
        }
        Ok(out)
    }

    /// `P^p(y0)` and its Jacobian `D P^p(y0)` from the variational equations (see the module
    /// docs). Implemented for the one- and two-variable models of the crate.
    pub fn map_with_jacobian(
        &self,
        y0: [f64; N],
        p: usize,
    ) -> Result<([f64; N], [[f64; N]; N]), IntegrateError> {
        self.flow_with_jacobian(y0, p.max(1) as f64 * self.period)
    }

    /// The flow `Phi(stop, 0) y0` and its Jacobian from the variational equations.
    fn flow_with_jacobian(
        &self,
        y0: [f64; N],
        stop: f64,
    ) -> Result<([f64; N], [[f64; N]; N]), IntegrateError> {
        match N {
            1 => self.variational::<2>(y0, stop),
            2 => self.variational::<6>(y0, stop),
            _ => Err(unsupported_dimension::<N>()),
        }
    }

    fn variational<const K: usize>(
        &self,
        y0: [f64; N],
        stop: f64,
    ) -> Result<([f64; N], [[f64; N]; N]), IntegrateError> {
        let var = Variational::<N, M> { model: self.model };
        let sol = self
            .method
            .integrate::<K, _>(&var, 0.0, tangent_start(&y0), &[stop])?;
        Ok(tangent_split(&sol.y[0]))
    }

    /// `R y` and `R J` with `R: theta -> -theta` (the half-period map from the flow).
    fn reflect(&self, (mut y, mut jac): ([f64; N], [[f64; N]; N])) -> ([f64; N], [[f64; N]; N]) {
        let ti = self.theta_idx;
        y[ti] = -y[ti];
        for v in jac[ti].iter_mut() {
            *v = -*v;
        }
        (y, jac)
    }

    /// `D P^p(y0)` by central differences with step `h` (a test oracle for
    /// [`Self::map_with_jacobian`]).
    pub fn jacobian_fd(
        &self,
        y0: [f64; N],
        p: usize,
        h: f64,
    ) -> Result<[[f64; N]; N], IntegrateError> {
        let mut jac = [[0.0; N]; N];
        let stop = p.max(1) as f64 * self.period;
        for c in 0..N {
            let mut plus = y0;
            let mut minus = y0;
            plus[c] += h;
            minus[c] -= h;
            let yp = self.method.integrate(self.model, 0.0, plus, &[stop])?.y[0];
            let ym = self.method.integrate(self.model, 0.0, minus, &[stop])?.y[0];
            for r in 0..N {
                jac[r][c] = (yp[r] - ym[r]) / (2.0 * h);
            }
        }
        Ok(jac)
    }
}

/// A model with its variational equations: state `z = (y, Phi)` with `Phi` row-major
/// `N x N`, `dy/dt = v(t, y)`, `dPhi/dt = J(t, y) Phi`. Implements `VectorField<K>` for the
/// `K = N + N^2` the caller instantiates (checked at run time: another `K` reports
/// a non-finite state).
///
/// Its Jacobian is the block-diagonal part `diag(J, J, ...)` (the second derivatives of `v`
/// are not available); explicit integrators never use it, implicit ones then run a
/// simplified Newton iteration.
struct Variational<'a, const N: usize, M: VectorField<N>> {
    model: &'a M,
}

impl<const N: usize, const K: usize, M: VectorField<N>> VectorField<K> for Variational<'_, N, M> {
    #[inline(always)]
    fn rhs(&self, t: f64, z: &[f64; K]) -> [f64; K] {
        let y: [f64; N] = std::array::from_fn(|i| z[i]);
        tangent(self.model.rhs(t, &y), self.model.jacobian(t, &y), z)
    }

    fn jacobian(&self, t: f64, z: &[f64; K]) -> [[f64; K]; K] {
        let y: [f64; N] = std::array::from_fn(|i| z[i]);
        let j = self.model.jacobian(t, &y);
        let mut out = [[0.0; K]; K];
        for r in 0..N {
            for c in 0..N {
                out[r][c] = j[r][c];
            }
        }
        // dPhi[r][c]/dPhi[k][c] = J[r][k].
        for r in 0..N {
            for c in 0..N {
                for k in 0..N {
                    out[N + r * N + c][N + k * N + c] = j[r][k];
                }
            }
        }
        out
    }

    #[inline(always)]
    fn domain_violation(&self, z: &[f64; K]) -> Option<DomainViolation> {
        if K != N + N * N {
            return Some(DomainViolation::NonFinite);
        }
        let y: [f64; N] = std::array::from_fn(|i| z[i]);
        if let Some(v) = self.model.domain_violation(&y) {
            return Some(v);
        }
        (!z.iter().all(|x| x.is_finite())).then_some(DomainViolation::NonFinite)
    }

    fn observe(&self, z: &[f64; K]) -> (f64, f64) {
        let y: [f64; N] = std::array::from_fn(|i| z[i]);
        self.model.observe(&y)
    }

    fn names(&self) -> [&'static str; K] {
        let base = self.model.names();
        std::array::from_fn(|i| if i < N { base[i] } else { "phi" })
    }

    fn shear(&self) -> Option<ShearProtocol> {
        self.model.shear()
    }
}

/// The variational equations on lanes: the model's [`LaneField::rhs_lanes`] and
/// [`LaneField::jacobian_lanes`] and the same `tangent` formula, so each lane has the bits
/// of [`VectorField::rhs`].
impl<const N: usize, const K: usize, M: LaneField<N>> LaneField<K> for Variational<'_, N, M> {
    #[inline(always)]
    fn rhs_lanes(&self, t: Lanes, z: &[Lanes; K]) -> [Lanes; K] {
        let y: [Lanes; N] = std::array::from_fn(|i| z[i]);
        tangent(
            self.model.rhs_lanes(t, &y),
            self.model.jacobian_lanes(t, &y),
            z,
        )
    }

    #[inline(always)]
    fn outside_lanes(&self, z: &[Lanes; K]) -> [bool; LANES] {
        if K != N + N * N {
            return [true; LANES];
        }
        let y: [Lanes; N] = std::array::from_fn(|i| z[i]);
        let mut out = self.model.outside_lanes(&y);
        for (l, o) in out.iter_mut().enumerate() {
            *o |= !z.iter().all(|x| x.0[l].is_finite());
        }
        out
    }
}

/// `dz/dt = (v, J Phi)` for `z = (y, Phi)`, `Phi` row-major: entry `(r, c)` is
/// `sum_k J[r][k] Phi[k][c]`, summed from the `k = 0` term (bit for bit `Iterator::sum`, which
/// starts from `-0.0`), on one `f64` or on lanes.
#[inline(always)]
fn tangent<T: Real, const N: usize, const K: usize>(
    v: [T; N],
    j: [[T; N]; N],
    z: &[T; K],
) -> [T; K] {
    let mut out = [T::from(0.0); K];
    for (i, o) in out.iter_mut().enumerate() {
        *o = if i < N {
            v[i]
        } else {
            let (r, c) = ((i - N) / N, (i - N) % N);
            let mut sum = j[r][0] * z[N + c];
            for k in 1..N {
                sum = sum + j[r][k] * z[N + k * N + c];
            }
            sum
        };
    }
    out
}

/// A row-major `[[f64; N]; N]` (how models return Jacobians) with `N = 2` as nalgebra's
/// `Matrix2` (the caller checks `N`).
pub(crate) fn matrix2<const N: usize>(m: &[[f64; N]; N]) -> Matrix2<f64> {
    debug_assert_eq!(N, 2);
    Matrix2::new(m[0][0], m[0][1], m[1][0], m[1][1])
}

/// Eigenvalues `(re, im)` of a 1x1 or 2x2 matrix (the Floquet multipliers of a fixed point
/// of the map), largest modulus first (ties: larger real part, then larger imaginary part
/// first, so a complex pair is listed `re + i im`, `re - i im`).
///
/// The 2x2 case is nalgebra's real Schur form (`complex_eigenvalues`): a Givens rotation
/// triangulates a matrix with real eigenvalues, a complex pair comes from the discriminant
/// `((m00 - m11)/2)^2 + m01 m10`, which unlike `tr^2/4 - det` does not cancel when the two
/// multipliers are nearly equal (at a fold both are near 1). A multiplier far below the
/// other is accurate to about `1e-16 |M|` absolutely, not relatively: so is the closed form
/// `det / (tr/2 + sqrt(tr^2/4 - det))` this replaced, whose `det` cancels as much, and so is
/// any eigenvalue of a matrix whose entries carry rounding errors of that size
/// (`tests::eigenvalue_accuracy_against_exact`).
pub fn eigenvalues<const N: usize>(m: &[[f64; N]; N]) -> Vec<(f64, f64)> {
    let mut ev: Vec<(f64, f64)> = match N {
        1 => vec![(m[0][0], 0.0)],
        2 => matrix2(m)
            .complex_eigenvalues()
            .iter()
            .map(|z| (z.re, z.im))
            .collect(),
        _ => Vec::new(),
    };
    ev.sort_by(|a, b| {
        b.0.hypot(b.1)
            .total_cmp(&a.0.hypot(a.1))
            .then(b.0.total_cmp(&a.0))
            .then(b.1.total_cmp(&a.1))
    });
    ev
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::diffsol::{Diffsol, Scheme};
    use crate::model::{Deformable, PaperFitV09, ShearProtocol, Viscosities};

    #[test]
    fn reduction_mod_pi() {
        assert_eq!(reduce_theta_over_pi(0.0), 0.0);
        assert!((reduce_theta_over_pi(0.5 * PI) + 0.5).abs() < 1e-15);
        assert!((reduce_theta_over_pi(-0.5 * PI) + 0.5).abs() < 1e-15);
        assert!((reduce_theta_over_pi(1.3 * PI) - 0.3).abs() < 1e-12);
        assert!((reduce_theta_over_pi(-7.2 * PI) + 0.2).abs() < 1e-12);
        assert!(state_distance(&[0.1, 0.2], &[0.1, 0.2 + 3.0 * PI], 1) < 1e-12);
    }

    #[test]
    fn eigenvalues_of_known_matrices() {
        let ev = eigenvalues(&[[2.0, 0.0], [0.0, 0.5]]);
        assert_eq!(ev, vec![(2.0, 0.0), (0.5, 0.0)]);
        let ev = eigenvalues(&[[0.0, -1.0], [1.0, 0.0]]);
        assert!((ev[0].0).abs() < 1e-15 && (ev[0].1.abs() - 1.0).abs() < 1e-15);
        // Tiny multiplier next to a large one keeps its relative accuracy.
        let ev = eigenvalues(&[[1.0, 0.3], [0.0, 1e-14]]);
        assert!((ev[1].0 - 1e-14).abs() < 1e-28);
    }

    /// `S D S^-1` with `S = [[2, 1], [1, 1]]` (`S^-1 = [[1, -1], [-1, 2]]`) and `D` the real
    /// block of the eigenvalues `l1, l2` or of the pair `a +- i b`: every entry is a dyadic
    /// number with few bits, so the matrix is exact in f64 and its eigenvalues are known.
    fn similar(d: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
        let (s, si) = ([[2.0, 1.0], [1.0, 1.0]], [[1.0, -1.0], [-1.0, 2.0]]);
        let mul = |a: [[f64; 2]; 2], b: [[f64; 2]; 2]| -> [[f64; 2]; 2] {
            std::array::from_fn(|r| std::array::from_fn(|c| a[r][0] * b[0][c] + a[r][1] * b[1][c]))
        };
        mul(mul(s, d), si)
    }

    /// nalgebra's eigenvalues on matrices with known spectra: a multiplier 2^-30 next to 0.75
    /// (the contracting shape direction), two multipliers 2^-20 apart near 1 (a fold), a
    /// complex pair 2^-19 off the real axis. Error budget (Bauer-Fike): a backward-stable 2x2
    /// Schur step perturbs `M` by at most about `4 eps |M|`, moved into an eigenvalue by at most
    /// `kappa_2(S) = ((3 + sqrt 5)/2)^2 = 6.85`: `|d lambda| <= 6.85 * 4 eps |M|_F`.
    #[test]
    fn eigenvalue_accuracy_against_exact() {
        let (tiny, gap, b) = (2f64.powi(-30), 2f64.powi(-20), 2f64.powi(-20));
        let cases = [
            (
                similar([[0.75, 0.0], [0.0, tiny]]),
                [(0.75, 0.0), (tiny, 0.0)],
            ),
            (
                similar([[1.0, 0.0], [0.0, 1.0 - gap]]),
                [(1.0, 0.0), (1.0 - gap, 0.0)],
            ),
            (similar([[0.5, -b], [b, 0.5]]), [(0.5, b), (0.5, -b)]),
        ];
        for (m, exact) in cases {
            let norm = m.iter().flatten().map(|x| x * x).sum::<f64>().sqrt();
            let budget = 6.86 * 4.0 * f64::EPSILON * norm;
            let ev = eigenvalues(&m);
            for (got, want) in ev.iter().zip(exact) {
                let err = (got.0 - want.0).hypot(got.1 - want.1);
                assert!(
                    err <= budget,
                    "{m:?}: {got:?} vs {want:?}, error {err:e} > {budget:e}"
                );
            }
        }
    }

    /// The variational Jacobian agrees with central differences. Error budget: the
    /// difference quotient with h = 1e-5 has truncation error h^2 |P'''| / 6 <~ 1e-8 and
    /// rounding error eps_int / h ~ 1e-12 / 1e-5 = 1e-7 at rtol = 1e-12; we allow 1e-5.
    #[test]
    fn variational_jacobian_matches_finite_differences() {
        let model = Deformable::new(
            PaperFitV09,
            Viscosities {
                eta_in: 1.0,
                eta_mb: 0.0,
            },
            ShearProtocol::oscillatory(1.0, 0.25),
        );
        let method = Diffsol::new(Scheme::Tsit45, 1e-12, 1e-14);
        let map = StroboscopicMap::new(&model, &method).unwrap();
        let y0 = [0.3, -0.2];
        let (y, jac) = map.map_with_jacobian(y0, 1).unwrap();
        let direct = map.map(y0).unwrap();
        assert!(state_distance(&y, &direct, 1) < 1e-10);
        let fd = map.jacobian_fd(y0, 1, 1e-5).unwrap();
        for r in 0..2 {
            for c in 0..2 {
                assert!(
                    (jac[r][c] - fd[r][c]).abs() < 1e-5 * (1.0 + fd[r][c].abs()),
                    "J[{r}][{c}] {} vs {}",
                    jac[r][c],
                    fd[r][c]
                );
            }
        }
    }
}
