"""Attractor counting with basins.

Starts on a grid over (alpha, theta) at t = 0 are iterated under the stroboscopic map P
(vectorised DP5, `ensemble`) until each converges to a period-m cycle of P (m <= M_MAX)
with a winding k (P^m(y) = y + (0, k pi)); theta mod pi is used for *identification only*.
Convergence of a start: the residual d = |P^m(y_n) - y_n - (0, k pi)| (k the nearest
integer) is below `tol` and not larger than one m-step earlier. Converged starts are
clustered (alpha and theta mod pi within `cluster_tol` of a cycle point); each cluster's
cycle is polished by Newton on P^m with the DOP853 variational equations (`maps`), which
gives its multipliers and stability, and for m = 1 and gamma_m = 0 its symmetry: the cycle
is symmetric when Q_j(y) = y for some integer j, the reflection axis being theta = -j pi/2
(mod pi: j odd means the axis -pi/2, the "oscillation around -pi/2").
"""

from __future__ import annotations

import math

import numpy as np

from . import ensemble, maps
from .continuation import CorrectorFailed, newton
from .field import Params

M_MAX = 4


def _wrap(theta):
    """theta mod pi in [-pi/2, pi/2)."""
    return (np.asarray(theta) + 0.5 * math.pi) % math.pi - 0.5 * math.pi


def grid(n_alpha=4, n_theta=30, alpha_range=(0.05, 0.34)):
    """Starts: n_alpha values of alpha (uniform in alpha_range) times n_theta angles uniform
    in [-pi/2, pi/2) (one period of the shape symmetry)."""
    al = np.linspace(*alpha_range, n_alpha)
    th = -0.5 * math.pi + math.pi * (np.arange(n_theta) + 0.5) / n_theta
    a, t = np.meshgrid(al, th, indexing="ij")
    return np.column_stack([a.ravel(), t.ravel()])


def _converged(traj, n, tol):
    """(m, k) of the smallest period m with residual < tol at step n (and non-increasing),
    or None."""
    for m in range(1, M_MAX + 1):
        if n - 2 * m < 0:
            break
        y, ym, y2m = traj[n], traj[n - m], traj[n - 2 * m]
        k = round((y[1] - ym[1]) / math.pi)
        k2 = round((ym[1] - y2m[1]) / math.pi)
        d = math.hypot(y[0] - ym[0], y[1] - ym[1] - k * math.pi)
        d2 = math.hypot(ym[0] - y2m[0], ym[1] - y2m[1] - k2 * math.pi)
        if k == k2 and d < tol and d <= d2 * 1.0001 + 1e-12:
            return m, k
    return None


def _accelerated(p, f, tr, cycles, cluster_tol):
    """A slowly converging start: if its last period-1 steps shrink geometrically (ratio q
    < 1, step < 1e-3), Newton from the last iterate. Returns the index of a known stable
    cycle the iterates are approaching monotonically (distance < 1e-2, decreasing over the
    last 2 M_MAX steps), (1, k) to polish a new one, or None."""
    n = len(tr) - 1
    k = round((tr[n, 1] - tr[n - 1, 1]) / math.pi)
    steps = [math.hypot(tr[i, 0] - tr[i - 1, 0], tr[i, 1] - tr[i - 1, 1] - k * math.pi)
             for i in range(n - 2 * M_MAX + 1, n + 1)]
    if steps[-1] > 1e-3 or not all(b < a for a, b in zip(steps, steps[1:])):
        return None
    for ci, cyc in enumerate(cycles):
        if cyc["period"] != 1 or not cyc["stable"] or cyc["winding"] != k:
            continue
        y = np.array(cyc["state"])
        dist = [math.hypot(q[0] - y[0], float(_wrap(q[1] - y[1]))) for q in tr[-2 * M_MAX:]]
        if dist[-1] < 1e-2 and all(b < a for a, b in zip(dist, dist[1:])):
            return ci
    return 1, k


def _power_problem(p, f, m, k):
    """Residual of P^m(y) = y + (0, k pi) at fixed f (lam unused)."""

    def problem(y, lam):
        r = maps.flow(p, f, y, float(m))
        g = r.y - np.asarray(y) - np.array([0.0, k * math.pi])
        return g, r.jac - np.eye(2), r.dfreq * f, r.jac

    return problem


def classify_fixed_point(p: Params, f: float, y, m: int = 1, k: int = 0):
    """Newton-polished cycle of P^m with winding k near y: state, multipliers, stability,
    symmetry (m = 1, gamma_m = 0). Raises CorrectorFailed if Newton fails."""
    prob = _power_problem(p, f, m, k)
    ys, dm, _ = newton(prob, y, 0.0, tol=1e-11, max_iter=40, max_step=0.05)
    ys[1] -= math.pi * math.floor(ys[1] / math.pi + 0.5)  # canonical lift (P commutes with pi)
    mu = np.linalg.eigvals(dm)
    out = {
        "period": m,
        "winding": k,
        "state": [float(ys[0]), float(ys[1])],
        "theta_mod_pi": float(_wrap(ys[1])),
        "multipliers": [[float(v.real), float(v.imag)] for v in mu],
        "moduli": [float(abs(v)) for v in mu],
        "stable": bool(np.max(np.abs(mu)) < 1.0),
        "symmetric": None,
        "reflection_index": None,
    }
    if m == 1 and p.mean == 0.0:
        h = maps.flow(p, f, ys, 0.5, variational=False)
        j = round((-h[1] - ys[1]) / math.pi)
        resid = math.hypot(h[0] - ys[0], -h[1] - j * math.pi - ys[1])
        out["symmetric"] = bool(resid < 1e-7)
        out["symmetry_residual"] = float(resid)
        if out["symmetric"]:
            out["reflection_index"] = int(j)
            dq = maps.half_map(p, f, ys, j).jac
            mq = np.linalg.eigvals(dq)
            out["half_map_multipliers"] = [float(v.real) for v in sorted(mq.real)]
    return out


def same_cycle(a, b, tol):
    """Whether two polished cycles (dicts) are the same attractor (theta mod pi)."""
    if a["period"] != b["period"]:
        return False
    pa = np.array(a["points"])
    pb = np.array(b["points"])
    for q in pb:
        d = np.hypot(pa[:, 0] - q[0], _wrap(pa[:, 1] - q[1]))
        if np.min(d) > tol:
            return False
    return True


def find_attractors(p: Params, f: float, starts=None, max_periods=1500, chunk=50,
                    tol=1e-8, cluster_tol=1e-4):
    """Count the attractors of P reached from `starts` (default `grid()`); returns a dict
    with the attractors (polished, with basin fractions and the number of starts), the
    fraction of starts unresolved after max_periods and of starts lost (left the domain)."""
    if starts is None:
        starts = grid()
    starts = np.asarray(starts, dtype=float)
    n = len(starts)
    label = np.full(n, -1)
    cur = starts.copy()
    history = [[s.copy()] for s in starts]
    done_periods = 0
    lost = np.zeros(n, dtype=bool)
    cycles = []  # polished cycles
    while done_periods < max_periods:
        todo = np.nonzero((label < 0) & ~lost)[0]
        if len(todo) == 0:
            break
        steps = min(chunk, max_periods - done_periods)
        traj, lo = ensemble.periods(p, f, cur[todo], steps)
        done_periods += steps
        for idx, i in enumerate(todo):
            if lo[idx]:
                lost[i] = True
                continue
            tr = np.concatenate([np.array(history[i][-2 * M_MAX:]), traj[idx, 1:]])
            history[i] = list(tr[-2 * M_MAX - 1:])
            cur[i] = tr[-1]
            c = _converged(tr, len(tr) - 1, tol)
            near = cluster_tol * 10
            if c is None:
                near = 1e-2
                c = _accelerated(p, f, tr, cycles, cluster_tol)
                if c is None:
                    continue
                if isinstance(c, int):
                    label[i] = c
                    continue
            m, k = c
            pts = tr[-m:]
            for ci, cyc in enumerate(cycles):
                if cyc["period"] == m and same_cycle(cyc, {"period": m, "points": pts},
                                                      cluster_tol):
                    label[i] = ci
                    break
            else:
                try:
                    pol = classify_fixed_point(p, f, tr[-1], m, k)
                except (CorrectorFailed, maps.OutOfDomain, np.linalg.LinAlgError):
                    continue
                y = np.array(pol["state"])
                pts_pol = [y]
                for _ in range(m - 1):
                    pts_pol.append(maps.flow(p, f, pts_pol[-1], 1.0, variational=False))
                pol["points"] = [[float(a), float(b)] for a, b in pts_pol]
                # Newton may land on another cycle than the iterate's: accept only if close.
                if not same_cycle(pol, {"period": m, "points": pts}, near):
                    continue
                if near > cluster_tol * 10 and not pol["stable"]:
                    continue
                for ci, cyc in enumerate(cycles):
                    if same_cycle(cyc, pol, cluster_tol):
                        label[i] = ci
                        break
                else:
                    cycles.append(pol)
                    label[i] = len(cycles) - 1
    out = []
    for ci, cyc in enumerate(cycles):
        c = dict(cyc)
        c["n_starts"] = int(np.sum(label == ci))
        c["basin_fraction"] = c["n_starts"] / n
        out.append(c)
    out.sort(key=lambda c: -c["n_starts"])
    return {
        "frequency": f,
        "n_starts": n,
        "max_periods": max_periods,
        "periods_used": done_periods,
        "n_attractors": len(out),
        "attractors": out,
        "unresolved_fraction": float(np.sum((label < 0) & ~lost)) / n,
        "lost_fraction": float(np.sum(lost)) / n,
    }
