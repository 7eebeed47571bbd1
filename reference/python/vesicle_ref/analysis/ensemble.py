"""Vectorised Dormand-Prince 5(4) integration of many starts at once (NumPy), with a step
size of its own for every start, for attractor counting (where hundreds of starts are
iterated for hundreds of periods). Accuracy (rtol 1e-9 by default) serves identification
only; fixed points found this way are polished by Newton on the DOP853 map (`maps`).

A start whose alpha leaves (0, alpha_max) is frozen and flagged (``lost``).
"""

from __future__ import annotations

import numpy as np

from .field import ALPHA_MAX, TWO_PI, Params

# Dormand-Prince 5(4) tableau.
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_A = [
    [],
    [1 / 5],
    [3 / 40, 9 / 40],
    [44 / 45, -56 / 15, 32 / 9],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
]
_B = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0])
_E = _B - np.array([5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100, 1 / 40])


def _rhs(s, a, th, p: Params, inv_f):
    """Vectorised field in s (alpha', theta') / f, NaN outside the domain."""
    gamma = p.mean + p.amplitude * np.sin(TWO_PI * s)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        a2 = a * a
        a4 = a2 * a2
        sq = np.sqrt(ALPHA_MAX - a)
        S = 30.0 * a - 820.0 * a4 * a - 1.7 / sq + 1.7 / np.sqrt(ALPHA_MAX)
        f2 = 0.3185 + 0.6 * a2 + 14.0 * a4 * a2 + np.exp(124.0 * (a - 0.39))
        f0 = (1.0 - a2) / (1.0 + a2)
        f1 = 2.0 * a / (1.0 - a2)
        B = f0 * (f1 + 1.0 / (f1 * (1.0 + f2 * (p.eta - 1.0))))
        s2, c2 = np.sin(2.0 * th), np.cos(2.0 * th)
        dth = 0.5 * gamma * (-1.0 + B * c2) * inv_f
        if p.rigid:
            da = np.zeros_like(a)
        else:
            da = (1.0 - (a / ALPHA_MAX) ** 2) * (p.c * S + gamma * p.a1 * s2) * inv_f
        bad = ~((a > 0.0) & (a < ALPHA_MAX))
        da = np.where(bad, np.nan, da)
        dth = np.where(bad, np.nan, dth)
    return da, dth


def periods(p: Params, f: float, y0, n_periods: int, rtol=1e-9, atol=1e-11, h0=1e-3,
            h_min=1e-13):
    """Iterate the stroboscopic map n_periods times from each row of y0 (N x 2).

    Returns (traj, lost): traj is N x (n_periods + 1) x 2 (theta lifted), lost a bool array
    of starts that left the domain or whose step fell below h_min (their rows hold NaN after).
    """
    y = np.array(y0, dtype=float)
    n = len(y)
    traj = np.full((n, n_periods + 1, 2), np.nan)
    traj[:, 0] = y
    lost = np.zeros(n, dtype=bool)
    h = np.full(n, h0)
    inv_f = 1.0 / f
    for k in range(1, n_periods + 1):
        s = np.zeros(n)
        live = ~lost
        while True:
            act = np.nonzero(live & (s < 1.0))[0]
            if len(act) == 0:
                break
            sa, ya, ha = s[act], y[act], np.minimum(h[act], 1.0 - s[act])
            ks_a, ks_t = [], []
            for i in range(7):
                a = ya[:, 0].copy()
                t = ya[:, 1].copy()
                for j, coef in enumerate(_A[i]):
                    if coef != 0.0:
                        a += ha * coef * ks_a[j]
                        t += ha * coef * ks_t[j]
                da, dt = _rhs(sa + _C[i] * ha, a, t, p, inv_f)
                ks_a.append(da)
                ks_t.append(dt)
            # stage 7 is at the 5th-order solution (FSAL), a and t hold it
            ea = ha * sum(_E[i] * ks_a[i] for i in range(7) if _E[i] != 0.0)
            et = ha * sum(_E[i] * ks_t[i] for i in range(7) if _E[i] != 0.0)
            sc_a = atol + rtol * np.maximum(np.abs(ya[:, 0]), np.abs(a))
            sc_t = atol + rtol * np.maximum(np.abs(ya[:, 1]), np.abs(t))
            err = np.sqrt(0.5 * ((ea / sc_a) ** 2 + (et / sc_t) ** 2))
            err = np.where(np.isfinite(err), err, np.inf)
            ok = err <= 1.0
            acc = act[ok]
            y[acc, 0] = a[ok]
            y[acc, 1] = t[ok]
            s[acc] = sa[ok] + ha[ok]
            fac = np.where(err > 0, 0.9 * err ** (-0.2), 5.0)
            fac = np.clip(fac, 0.2, 5.0)
            fac = np.where(ok, fac, np.minimum(fac, 0.5))
            h[act] = ha * fac
            tiny = act[h[act] < h_min]
            if len(tiny):
                lost[tiny] = True
                live[tiny] = False
                y[tiny] = np.nan
            s = np.where(s > 1.0 - 1e-15, 1.0, s) if False else s
        traj[:, k] = y
    return traj, lost
