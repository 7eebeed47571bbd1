"""The vector field of the deformable V* = 0.9 paper-fit model (eta_mb = 0) in the scaled
time s = f t, with its Jacobian, for the analyses (stroboscopic maps, continuation).

Written from MODEL.md's equations; the formulas are fused into one scalar function (math,
not NumPy) because SciPy calls it once per stage. `selftest` checks it against
`models.deformable_rates` / `models.deformable_jacobian`.

In s = f t the shear is gamma(s) = gamma_m + gamma_0 sin(2 pi s), one shear period is
s in [0, 1], and the field is G(s, y; f) = F(y, gamma(s)) / f, so dG/df = -G/f exactly.
That gives the frequency sensitivity of the maps for the continuation for free.

``rigid=True`` freezes alpha (d alpha/dt = 0, B = B(alpha) at the frozen alpha): the rigid
Keller-Skalak model, used by the self-test's closed-form rotation number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

ALPHA_MAX = 0.356
_SQRT_AMAX = math.sqrt(ALPHA_MAX)
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Params:
    """Model and flow parameters (reduced units; eta = eta_in*, rates in 1/tau)."""

    eta: float
    mean: float = 0.0
    amplitude: float = 0.0
    rigid: bool = False
    reduced_volume: float = 0.9

    @property
    def c(self) -> float:
        """Relaxation coefficient c = 45 / (8 pi (32 + 23 eta) V*) (MODEL.md, eta_mb = 0)."""
        return 45.0 / (8.0 * math.pi * (32.0 + 23.0 * self.eta) * self.reduced_volume)

    @property
    def a1(self) -> float:
        """Shear coefficient A1 = 30 / (32 + 23 eta)."""
        return 30.0 / (32.0 + 23.0 * self.eta)

    def shear(self, s: float) -> float:
        """gamma at scaled time s = f t."""
        return self.mean + self.amplitude * math.sin(TWO_PI * s)


def shape_terms(alpha: float, eta: float):
    """(S, S', B, B') at alpha: restoring force, KS factor and their alpha-derivatives."""
    a2 = alpha * alpha
    a4 = a2 * a2
    d = ALPHA_MAX - alpha
    sq = math.sqrt(d)
    s = 30.0 * alpha - 820.0 * a4 * alpha - 1.7 / sq + 1.7 / _SQRT_AMAX
    ds = 30.0 - 4100.0 * a4 - 0.85 / (d * sq)
    e = math.exp(124.0 * (alpha - 0.39))
    f2 = 0.3185 + 0.6 * a2 + 14.0 * a4 * a2 + e
    df2 = 1.2 * alpha + 84.0 * a4 * alpha + 124.0 * e
    f0 = (1.0 - a2) / (1.0 + a2)
    df0 = -4.0 * alpha / (1.0 + a2) ** 2
    f1 = 2.0 * alpha / (1.0 - a2)
    df1 = 2.0 * (1.0 + a2) / (1.0 - a2) ** 2
    den = 1.0 + f2 * (eta - 1.0)
    dden = df2 * (eta - 1.0)
    q = 1.0 / (f1 * den)
    b = f0 * (f1 + q)
    db = df0 * (f1 + q) + f0 * (df1 - q * q * (df1 * den + f1 * dden))
    return s, ds, b, db


def rates(alpha: float, theta: float, gamma: float, p: Params):
    """(alpha', theta') and the Jacobian entries (j11, j12, j21, j22) in physical time t."""
    s, ds, b, db = shape_terms(alpha, p.eta)
    sin2, cos2 = math.sin(2.0 * theta), math.cos(2.0 * theta)
    th = 0.5 * gamma * (-1.0 + b * cos2)
    j21 = 0.5 * gamma * db * cos2
    j22 = -gamma * b * sin2
    if p.rigid:
        return 0.0, th, 0.0, 0.0, j21, j22
    w = 1.0 - (alpha / ALPHA_MAX) ** 2
    dw = -2.0 * alpha / ALPHA_MAX**2
    force = p.c * s + gamma * p.a1 * sin2
    al = w * force
    j11 = dw * force + w * p.c * ds
    j12 = 2.0 * w * gamma * p.a1 * cos2
    return al, th, j11, j12, j21, j22


def in_domain(alpha: float) -> bool:
    return 0.0 < alpha < ALPHA_MAX


def augmented(p: Params, f: float):
    """RHS in s of z = (alpha, theta, Y11, Y12, Y21, Y22, ya, yt, int div):
    state, variational matrix Y = dy/dy0 (row-major), frequency sensitivity dy/df and the
    integral of the divergence tr J over physical time (for Liouville's formula).

    Outside 0 < alpha < alpha_max the model is meaningless: NaN makes the step fail.
    """
    inv_f = 1.0 / f
    nan9 = [math.nan] * 9

    def fun(s, z):
        alpha = z[0]
        if not (0.0 < alpha < ALPHA_MAX):
            return nan9
        gamma = p.mean + p.amplitude * math.sin(TWO_PI * s)
        al, th, j11, j12, j21, j22 = rates(alpha, z[1], gamma, p)
        y11, y12, y21, y22, ya, yt = z[2], z[3], z[4], z[5], z[6], z[7]
        return [
            al * inv_f,
            th * inv_f,
            (j11 * y11 + j12 * y21) * inv_f,
            (j11 * y12 + j12 * y22) * inv_f,
            (j21 * y11 + j22 * y21) * inv_f,
            (j21 * y12 + j22 * y22) * inv_f,
            (j11 * ya + j12 * yt - al * inv_f) * inv_f,
            (j21 * ya + j22 * yt - th * inv_f) * inv_f,
            (j11 + j22) * inv_f,
        ]

    return fun


def plain(p: Params, f: float):
    """RHS in s of the state alone."""
    inv_f = 1.0 / f

    def fun(s, z):
        alpha = z[0]
        if not (0.0 < alpha < ALPHA_MAX):
            return [math.nan, math.nan]
        gamma = p.mean + p.amplitude * math.sin(TWO_PI * s)
        al, th, *_ = rates(alpha, z[1], gamma, p)
        return [al * inv_f, th * inv_f]

    return fun
