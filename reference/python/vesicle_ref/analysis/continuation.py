"""Newton for fixed points and pseudo-arclength continuation of a fixed-point branch with
test functions for its codimension-one bifurcations.

A *problem* is a callable ``problem(y, lam) -> (G, Gy, Glam, DM)``: the residual G(y, lam) of
the fixed-point equation (G = M(y) - y - shift), its Jacobians dG/dy (= DM - I) and dG/dlam,
and DM, the Jacobian of the followed map (its eigenvalues are the multipliers). It may raise
any exception (e.g. `maps.OutOfDomain`): the step is then treated as a failed corrector.

Test functions along the branch (n = dim y, multipliers mu_i of DM):
  fold             det(DM - I) = prod (mu_i - 1) changes sign *and* the lam-component of
                   the tangent changes sign (turning point); a sign change of det(DM - I)
                   without a turn is reported as "branch_point" (a +1 crossing without fold).
  period_doubling  det(DM + I) = prod (mu_i + 1) changes sign (a multiplier -1). On the
                   symmetric half-map Q this is the symmetry-breaking pitchfork of P = Q^2.
  neimark_sacker   det(DM) - 1 changes sign with a complex pair at the located point (n = 2:
                   tr^2 < 4 det); a real pair with product 1 (neutral saddle) is not an event.
Each event is located by the Illinois variant of regula falsi on the test function, with a
corrector at every trial arclength from the last point before the sign change, until the
bracket is below `locate_tol` in arclength (about 1e-10; lam differs by much less across it).

Steps are accepted only when the corrector converges (|dx| < newton_tol within max_newton
iterations), the new tangent makes an angle below ~25 degrees with the previous one, and
the point moved by no more than 1.5 times the step: never by a distance modulo pi. A step
that fails is halved; below h_min the branch is returned as "lost".
"""

from __future__ import annotations

import math

import numpy as np


class CorrectorFailed(RuntimeError):
    pass


def newton(problem, y0, lam, tol=1e-11, max_iter=30, max_step=0.2):
    """Newton on G(y, lam) = 0 at fixed lam. Returns (y, DM, iterations). The update is
    capped in norm by max_step (a damped Newton far from the root)."""
    y = np.array(y0, dtype=float)
    for it in range(1, max_iter + 1):
        g, gy, _, dm = problem(y, lam)
        dy = -np.linalg.solve(gy, g)
        n = np.linalg.norm(dy)
        if n > max_step:
            dy *= max_step / n
        y = y + dy
        if n < tol:
            g, gy, _, dm = problem(y, lam)
            return y, dm, it
    raise CorrectorFailed(f"Newton did not converge from {list(y0)} at lam = {lam}")


def tangent(gy, glam, prev=None):
    """Unit null vector of [Gy | Glam] (n x (n+1)), oriented along prev (or with
    d lam > 0 if prev is None ... callers orient it)."""
    a = np.hstack([gy, glam.reshape(-1, 1)])
    _, _, vt = np.linalg.svd(a)
    t = vt[-1]
    if prev is not None and np.dot(t, prev) < 0.0:
        t = -t
    return t / np.linalg.norm(t)


def multipliers(dm):
    return np.linalg.eigvals(dm)


def tests(dm):
    n = dm.shape[0]
    eye = np.eye(n)
    return {
        "fold": float(np.linalg.det(dm - eye)),
        "period_doubling": float(np.linalg.det(dm + eye)),
        "neimark_sacker": float(np.linalg.det(dm) - 1.0),
    }


def _is_complex_pair(dm):
    if dm.shape[0] != 2:
        mu = multipliers(dm)
        return bool(np.any(np.abs(mu.imag) > 1e-12 * np.abs(mu)))
    tr, det = np.trace(dm), np.linalg.det(dm)
    return tr * tr < 4.0 * det


class _Point:
    __slots__ = ("x", "t", "dm", "tests")

    def __init__(self, x, t, dm):
        self.x, self.t, self.dm = x, t, dm
        self.tests = tests(dm)


def _correct(problem, x_pred, t_ref, tol, max_iter):
    """Corrector on {G(y, lam) = 0, t_ref . (x - x_pred) = 0}."""
    x = x_pred.copy()
    n = len(x) - 1
    for it in range(1, max_iter + 1):
        g, gy, glam, dm = problem(x[:n], x[n])
        a = np.zeros((n + 1, n + 1))
        a[:n, :n] = gy
        a[:n, n] = glam
        a[n] = t_ref
        rhs = np.concatenate([g, [np.dot(t_ref, x - x_pred)]])
        dx = -np.linalg.solve(a, rhs)
        x = x + dx
        if not np.all(np.isfinite(x)):
            raise CorrectorFailed("non-finite corrector")
        if np.linalg.norm(dx) < tol:
            g, gy, glam, dm = problem(x[:n], x[n])
            if np.linalg.norm(g) > 1e3 * tol + 1e-9:
                raise CorrectorFailed("residual")
            return x, gy, glam, dm, it
    raise CorrectorFailed("corrector did not converge")


def _describe(x, dm, n, lam_to_param):
    mu = multipliers(dm)
    return {
        "param": lam_to_param(x[n]),
        "state": [float(v) for v in x[:n]],
        "multipliers": [[float(m.real), float(m.imag)] for m in mu],
        "moduli": [float(abs(m)) for m in mu],
        "stable": bool(np.max(np.abs(mu)) < 1.0),
    }


def continue_branch(problem, y0, lam0, lam_stop, *, h0=0.02, h_max=0.1, h_min=1e-7,
                    newton_tol=1e-10, max_newton=7, max_steps=600, max_events=6,
                    locate_tol=1e-10, lam_to_param=lambda v: float(v), lam_window=None,
                    stop_after_destabilised=False):
    """Follow the fixed-point branch through (y0, lam0) towards lam_stop.

    Returns a dict: status ("reached" lam_stop, "left_window" (lam left lam_window, e.g.
    after a fold the branch turned back), "lost" (corrector failed below h_min or the
    trajectory left the domain), "max_steps", "max_events", "destabilised"), the events
    (each with type, the parameter, state, multipliers), the first event at which the
    followed point loses stability, the number of steps and the branch samples (lam, y, max
    modulus).

    stop_after_destabilised: stop right after the first event at which the followed point
    loses stability (status "destabilised"); False: go on to lam_stop.
    """
    n = len(y0)
    y, dm, _ = newton(problem, y0, lam0)
    g, gy, glam, dm = problem(y, lam0)
    direction = 1.0 if lam_stop > lam0 else -1.0
    t = tangent(gy, glam)
    if t[n] * direction < 0:
        t = -t
    if lam_window is None:
        lam_window = (min(lam0, lam_stop), max(lam0, lam_stop))
    lo_w, hi_w = lam_window
    cur = _Point(np.concatenate([y, [lam0]]), t, dm)
    start = _describe(cur.x, cur.dm, n, lam_to_param)
    events, samples = [], [(cur.x[n], list(cur.x[:n]), float(np.max(np.abs(multipliers(dm)))))]
    h = h0
    status, lost_reason = "max_steps", None
    first_destab = None
    steps = 0
    events_since_unstable = 0
    while steps < max_steps:
        # Shorten the step to land on lam_stop exactly when it is near.
        try:
            x_new, gy, glam, dm, iters = _correct(
                problem, cur.x + h * cur.t, cur.t, newton_tol, max_newton)
            t_new = tangent(gy, glam, cur.t)
            moved = np.linalg.norm(x_new - cur.x)
            if np.dot(t_new, cur.t) < 0.9 or moved > 1.5 * h:
                raise CorrectorFailed("tangent turned or point jumped")
        except Exception as exc:  # noqa: BLE001 - any failure of the map is a failed step
            h *= 0.5
            if h < h_min:
                status, lost_reason = "lost", f"{type(exc).__name__}: {exc}"
                break
            continue
        steps += 1
        new = _Point(x_new, t_new, dm)
        # Test functions: sign changes between cur and new.
        found = []
        for kind in ("fold", "period_doubling", "neimark_sacker"):
            a, b = cur.tests[kind], new.tests[kind]
            if a == 0.0 or a * b < 0.0:
                found.append(kind)
        located = []
        for kind in found:
            ev = _locate(problem, cur, h, kind, newton_tol, max_newton, locate_tol)
            if ev is None:
                continue
            x_ev, dm_ev = ev
            typ = kind
            if kind == "fold" and cur.t[n] * new.t[n] > 0.0:
                typ = "branch_point"
            if kind == "neimark_sacker" and not _is_complex_pair(dm_ev):
                continue  # neutral saddle, not a bifurcation
            d = _describe(x_ev, dm_ev, n, lam_to_param)
            d["type"] = typ
            mu_before = np.max(np.abs(multipliers(cur.dm)))
            mu_after = np.max(np.abs(multipliers(new.dm)))
            d["destabilising"] = bool(mu_before < 1.0 <= mu_after)
            d["stable_before"] = bool(mu_before < 1.0)
            d["_s"] = float(np.dot(x_ev - cur.x, cur.t))
            located.append(d)
        located.sort(key=lambda e: e["_s"])
        for d in located:
            del d["_s"]
            events.append(d)
            if d["destabilising"] and first_destab is None:
                first_destab = len(events) - 1
        cur = new
        samples.append((cur.x[n], list(cur.x[:n]), float(np.max(np.abs(multipliers(dm))))))
        unstable = np.max(np.abs(multipliers(dm))) >= 1.0
        if located and unstable:
            events_since_unstable += len(located)
        if len(events) >= max_events:
            status = "max_events"
            break
        if stop_after_destabilised and first_destab is not None:
            status = "destabilised"
            break
        if not (lo_w - 1e-12 <= cur.x[n] <= hi_w + 1e-12):
            status = "reached" if (cur.x[n] - lam_stop) * direction >= 0 else "left_window"
            break
        # Step control from the corrector's effort.
        if iters <= 3:
            h = min(h * 1.5, h_max)
        elif iters >= 5:
            h *= 0.7
    end = _describe(cur.x, cur.dm, n, lam_to_param)
    return {
        "status": status,
        "lost_reason": lost_reason,
        "start": start,
        "end": end,
        "events": events,
        "first_destabilising_event": first_destab,
        "steps": steps,
        "samples": samples,
    }


def _locate(problem, cur, h, kind, tol, max_newton, locate_tol):
    """Zero of the test function `kind` on the arc from cur (s = 0) to s = h along the
    predictor cur.x + s cur.t, corrected orthogonally to cur.t. Illinois regula falsi."""

    def at(s):
        x, gy, glam, dm, _ = _correct(problem, cur.x + s * cur.t, cur.t, tol, max_newton + 3)
        return tests(dm)[kind], x, dm

    try:
        fa = cur.tests[kind]
        sa, sb = 0.0, h
        fb, xb, dmb = at(sb)
        xa, dma = cur.x, cur.dm
        if fa * fb > 0.0:
            return None
        side = 0
        for _ in range(200):
            if abs(sb - sa) < locate_tol:
                break
            s = (sa * fb - sb * fa) / (fb - fa)
            if not (min(sa, sb) < s < max(sa, sb)):
                s = 0.5 * (sa + sb)
            fs, xs, dms = at(s)
            if fs == 0.0:
                return xs, dms
            if fs * fb < 0.0:
                sa, fa, xa, dma = sb, fb, xb, dmb
                sb, fb, xb, dmb = s, fs, xs, dms
                side = 0
            else:
                sb, fb, xb, dmb = s, fs, xs, dms
                if side == -1:
                    fa *= 0.5
                side = -1
        # the end with the smaller test value
        return (xa, dma) if abs(fa) < abs(fb) else (xb, dmb)
    except Exception:  # noqa: BLE001
        return None
