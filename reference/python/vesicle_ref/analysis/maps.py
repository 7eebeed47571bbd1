"""Stroboscopic map P (one shear period from t = 0) and the symmetric half-map Q, with their
Jacobians from the variational equations integrated together with the state.

State y = (alpha, theta) with theta lifted (never reduced mod pi). A fixed point of P with
winding k satisfies P(y) = y + (0, k pi). The half-map with reflection index j is

    Q_j(y) = R Phi_{T/2}(y) - (0, j pi),   R(alpha, theta) = (alpha, -theta),

(the reflection theta -> j pi - theta ... written so that Q_j(y) = y means
theta(T/2) = -theta(0) - j pi). Why P = Q_j^2 when gamma_m = 0: gamma(t + T/2) = -gamma(t),
and the field satisfies F(t + T/2, R y) = R F(t, y) (alpha' is even in (gamma, theta) ->
(-gamma, -theta); theta' = gamma/2 (-1 + B cos 2 theta) changes sign). Hence
Phi_{T/2 -> T}(R y) = R Phi_{0 -> T/2}(y), so P = R Phi R Phi = Q_0^2; the shift by j pi
commutes through (the field is pi-periodic in theta) and cancels in Q_j^2: Q_j^2 = Q_0^2 = P.
A fixed point of Q_j is therefore a fixed point of P with winding 0 (a symmetric cycle),
and DQ = diag(1, -1) DPhi has det DQ = -exp(int div) < 0: its multipliers are real with
opposite signs (no Neimark-Sacker on a symmetric branch), DP = DQ^2.

Integrator: SciPy's DOP853 (Hairer's Fortran code, `scipy.integrate.ode`), rtol 1e-11,
atol 1e-13 by default; `method="solve_ivp"` uses `solve_ivp(method="DOP853")` (the pure
Python implementation of the same scheme; the self-test compares the two).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.integrate import ode, solve_ivp

from .field import ALPHA_MAX, Params, augmented, plain

RTOL = 1e-11
ATOL = 1e-13
NSTEPS = 2_000_000


class OutOfDomain(RuntimeError):
    """The trajectory left 0 < alpha < alpha_max (through a sphere or into the wall)."""


@dataclass
class MapResult:
    y: np.ndarray  # image of the state (theta lifted)
    jac: np.ndarray  # 2x2 d y / d y0
    dfreq: np.ndarray  # d y / d f
    div_integral: float  # int_0^t tr J dt (physical time)


def flow(p: Params, f: float, y0, s_end: float, variational: bool = True,
         rtol: float = RTOL, atol: float = ATOL, method: str = "dop853"):
    """Integrate from s = 0 (t = 0) to s_end (t = s_end / f). Returns MapResult, or the final
    state (ndarray) if variational is False. Raises OutOfDomain on leaving the domain."""
    y0 = np.asarray(y0, dtype=float)
    if variational:
        z0 = [y0[0], y0[1], 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
        fun = augmented(p, f)
    else:
        z0 = [y0[0], y0[1]]
        fun = plain(p, f)
    if not (0.0 < y0[0] < ALPHA_MAX):
        raise OutOfDomain(f"start alpha = {y0[0]} outside (0, {ALPHA_MAX})")
    if method == "dop853":
        r = ode(fun).set_integrator("dop853", rtol=rtol, atol=atol, nsteps=NSTEPS)
        r.set_initial_value(z0, 0.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            z = r.integrate(s_end)
        ok = r.successful() and np.all(np.isfinite(z))
    else:
        sol = solve_ivp(fun, (0.0, s_end), z0, method="DOP853", rtol=rtol, atol=atol)
        z = sol.y[:, -1]
        ok = sol.success and np.all(np.isfinite(z))
    if not ok or not (0.0 < z[0] < ALPHA_MAX):
        raise OutOfDomain(f"trajectory from {list(y0)} left 0 < alpha < {ALPHA_MAX} "
                          f"(or the integrator failed) before s = {s_end}")
    z = np.asarray(z, dtype=float)
    if not variational:
        return z
    return MapResult(z[:2].copy(), z[2:6].reshape(2, 2).copy(), z[6:8].copy(), float(z[8]))


def strobe(p: Params, f: float, y0, **kw) -> MapResult:
    """P: one shear period T = 1/f from t = 0."""
    return flow(p, f, y0, 1.0, **kw)


_R = np.diag([1.0, -1.0])


def half_map(p: Params, f: float, y0, j: int = 0, **kw) -> MapResult:
    """Q_j(y) = R Phi_{T/2}(y) - (0, j pi), with DQ = R DPhi and dQ/df = R dPhi/df."""
    m = flow(p, f, y0, 0.5, **kw)
    y = _R @ m.y - np.array([0.0, j * math.pi])
    return MapResult(y, _R @ m.jac, _R @ m.dfreq, m.div_integral)


class FixedPointMap:
    """The map whose zeros G(y, f) = M(y) - y - shift are the fixed points followed:
    kind "P" with winding k (shift (0, k pi)), or kind "Q" with reflection index j."""

    def __init__(self, p: Params, kind: str = "P", index: int = 0, **kw):
        if kind not in ("P", "Q"):
            raise ValueError(kind)
        if kind == "Q" and p.mean != 0.0:
            raise ValueError("the half-map Q is a symmetry only when gamma_m = 0")
        self.p, self.kind, self.index, self.kw = p, kind, index, kw

    def __call__(self, y, f) -> MapResult:
        if self.kind == "P":
            m = strobe(self.p, f, y, **self.kw)
            m.y = m.y - np.array([0.0, self.index * math.pi])
            return m
        return half_map(self.p, f, y, self.index, **self.kw)

    def residual(self, y, f):
        """G = M(y) - y (shift included), DG/dy = DM - I, dG/df."""
        m = self(y, f)
        return m.y - np.asarray(y), m.jac - np.eye(2), m.dfreq, m
