"""Steady shear (gamma_0 = 0, gamma_m = gamma > 0): the autonomous 2x2 system.

Fixed points: theta' = 0 gives cos 2 theta = 1/B(alpha); alpha' = 0 gives
sin 2 theta = -c S(alpha) / (gamma A1). So alpha solves
h(alpha) = (c S / (gamma A1))^2 + 1/B^2 - 1 = 0 and theta = atan2(-c S/(gamma A1), 1/B)/2
(negative where S > 0, i.e. alpha < alpha_0: the sheared shape of eta > eta_c).

TT end: the stable fixed point followed in eta loses stability either by a Hopf
bifurcation (tr J = 0, det J > 0; located by brentq to 1e-12 in eta) or by a saddle-node
(the node meets the saddle: det J = 0, the double root of h; located by brentq on the
minimum of h). At a Hopf point the first Lyapunov coefficient l1 (Kuznetsov, Elements of
Applied Bifurcation Theory, Eq. (3.20)) with B and C, the second and third derivatives of
the field, from central differences of the analytic Jacobian (two step sizes give an error
estimate): l1 < 0 supercritical (a stable SW cycle is born), l1 > 0 subcritical.

TB start: in the shape plane (X, Y) = alpha (cos 2 theta, sin 2 theta) the sphere alpha = 0
is one point, and the flow crosses it in finite time (alpha' -> gamma A1 sin 2 theta and
alpha theta' -> gamma cos 2 theta / (4 D(0)) as alpha -> 0). A SW cycle does not encircle the
sphere (theta bounded); a TB cycle does (theta turns). The SW cycle grows with eta until it
passes through the sphere, and beyond it encircles it: that is the event that turns SW into
TB. Test function: tau = +alpha_min of the attracting cycle if it does not wind (SW), -alpha_min
if it winds (TB); brentq on tau locates the event. The period of the cycle stays finite
through it (it is not a homoclinic loop nor a SNIC; the returned periods on both sides show
it). At low shear (no Hopf: the TT node ends in a saddle-node on the rotation orbit, a SNIC)
TT end and TB start coincide.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from .field import ALPHA_MAX, Params, rates, shape_terms

_AL_GRID = np.concatenate([np.geomspace(1e-6, 0.05, 200),
                           np.linspace(0.05, ALPHA_MAX * (1 - 1e-9), 3000)[1:]])


def _h(a, eta, gamma):
    p = Params(eta=eta)
    s, _, b, _ = shape_terms(a, eta)
    return (p.c * s / (gamma * p.a1)) ** 2 + 1.0 / b**2 - 1.0


def jacobian(alpha, theta, gamma, eta):
    r = rates(alpha, theta, gamma, Params(eta=eta))
    return np.array([[r[2], r[3]], [r[4], r[5]]])


def field(alpha, theta, gamma, eta):
    r = rates(alpha, theta, gamma, Params(eta=eta))
    return np.array([r[0], r[1]])


def fixed_points(gamma, eta):
    """All fixed points (alpha, theta, eigenvalues) in 0 < alpha < alpha_max, |theta| < pi/4."""
    p = Params(eta=eta)
    hv = np.array([_h(a, eta, gamma) for a in _AL_GRID])
    out = []
    for i in np.nonzero(hv[:-1] * hv[1:] < 0)[0]:
        a = brentq(_h, _AL_GRID[i], _AL_GRID[i + 1], args=(eta, gamma), xtol=1e-15,
                   rtol=1e-15)
        s, _, b, _ = shape_terms(a, eta)
        th = 0.5 * math.atan2(-p.c * s / (gamma * p.a1), 1.0 / b)
        j = jacobian(a, th, gamma, eta)
        out.append({"alpha": a, "theta": th, "eigenvalues": np.linalg.eigvals(j),
                    "trace": float(np.trace(j)), "det": float(np.linalg.det(j))})
    return out


def _stable_tt(gamma, eta, near=None):
    """The stable fixed point (the TT state) nearest `near` (alpha), or None."""
    fps = [fp for fp in fixed_points(gamma, eta) if np.max(fp["eigenvalues"].real) < 0]
    if not fps:
        return None
    if near is None:
        return max(fps, key=lambda fp: fp["alpha"])
    return min(fps, key=lambda fp: abs(fp["alpha"] - near))


def _fp_near(gamma, eta, alpha_near):
    fps = fixed_points(gamma, eta)
    if not fps:
        return None
    return min(fps, key=lambda fp: abs(fp["alpha"] - alpha_near))


def lyapunov_coefficient(gamma, eta, alpha, theta, eps=(2e-4, 1e-3), jac_fn=None):
    """First Lyapunov coefficient at a Hopf point (Kuznetsov (3.20)):
    l1 = Re[<p, C(q,q,qb)> - 2 <p, B(q, A^-1 B(q,qb))> + <p, B(qb, (2 i w - A)^-1 B(q,q))>]/(2w)
    with A q = i w q, A^T p = -i w p, <p, q> = conj(p) . q = 1 and <q, q> = 1 (numpy's unit
    eigenvector; l1 scales with |q|^2, only its sign is invariant). Returns (l1, error estimate,
    omega)."""
    x0 = np.array([alpha, theta])
    if jac_fn is None:
        def jac_fn(x):
            return jacobian(x[0], x[1], gamma, eta)
    a = jac_fn(x0)
    ev, vec = np.linalg.eig(a)
    k = int(np.argmax(ev.imag))
    w = ev[k].imag
    q = vec[:, k]
    evt, vect = np.linalg.eig(a.T)
    kt = int(np.argmin(np.abs(evt - (-1j * w))))
    pv = vect[:, kt]
    pv = pv / np.conj(np.vdot(pv, q))  # now vdot(pv, q) = conj(pv) . q = 1

    J = jac_fn

    def l1_with(e):
        def b2(u, v):  # real u, complex v
            return (J(x0 + e * u) - J(x0 - e * u)) @ v / (2 * e)

        def B(u, v):
            return b2(u.real, v) + 1j * b2(u.imag, v)

        def c3(u, v, z):  # real u, v
            return (J(x0 + e * (u + v)) - J(x0 + e * (u - v)) - J(x0 - e * (u - v))
                    + J(x0 - e * (u + v))) @ z / (4 * e * e)

        def C(u, v, z):
            return (c3(u.real, v.real, z) + 1j * c3(u.imag, v.real, z)
                    + 1j * c3(u.real, v.imag, z) - c3(u.imag, v.imag, z))

        qb = np.conj(q)
        t1 = np.vdot(pv, C(q, q, qb))
        t2 = np.vdot(pv, B(q, np.linalg.solve(a, B(q, qb))))
        t3 = np.vdot(pv, B(qb, np.linalg.solve(2j * w * np.eye(2) - a, B(q, q))))
        return float((t1 - 2 * t2 + t3).real / (2 * w))

    l_a, l_b = l1_with(eps[0]), l1_with(eps[1])
    return l_a, abs(l_a - l_b), w


def _cycle(gamma, eta, y0, t_transient=None, t_window=None):
    """The attracting motion reached from y0, from one long DOP853 run (rtol 1e-10): after
    the transient, over the window, whether theta winds (drift of more than pi: TB), the
    smallest alpha, and the period (time per pi-turn of theta for TB; mean time between
    downward crossings of theta's mean for SW). None if the run fails (left the domain)."""
    p = Params(eta=eta)

    def F(t, y):
        if not (0.0 < y[0] < ALPHA_MAX):
            return [math.nan, math.nan]
        r = rates(y[0], y[1], gamma, p)
        return [r[0], r[1]]

    t_tr = t_transient if t_transient is not None else 400.0 / gamma + 200.0
    t_w = t_window if t_window is not None else 100.0 / gamma + 50.0
    sol = solve_ivp(F, (0, t_tr + t_w), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    dense_output=True)
    if sol.status != 0:
        return None
    t = np.linspace(t_tr, t_tr + t_w, 40001)
    a, th = sol.sol(t)
    drift = th[-1] - th[0]
    winds = abs(drift) > math.pi
    if winds:
        period = t_w * math.pi / abs(drift)
    else:
        m = th - th.mean()
        down = np.nonzero((m[:-1] > 0) & (m[1:] <= 0))[0]
        period = float(np.mean(np.diff(t[down]))) if len(down) > 1 else None
    return {"winds": bool(winds), "alpha_min": float(a.min()), "period": period,
            "theta_range": [float(th.min()), float(th.max())], "theta_drift": float(drift)}


def _tau(gamma, eta, y0):
    c = _cycle(gamma, eta, y0)
    if c is None:
        return math.nan, None
    return (-c["alpha_min"] if c["winds"] else c["alpha_min"]), c


def steady(gamma, eta_range=(1.0, 12.0), d_eta=0.05):
    """TT end (Hopf or saddle-node) and TB start at shear rate gamma."""
    eta_c = brentq(lambda e: shape_terms(rest_alpha(), e)[2] - 1.0, 1.0, 20.0, xtol=1e-13)
    out = {"shear": gamma, "eta_B_rest_equals_1": eta_c,
           "eta_B_rest_equals_1_note": "B(alpha_0) = 1: the low-shear TT-TB criterion; also "
           "where the TT angle theta_ss changes sign (theta_ss = 0 needs S = 0, alpha = alpha_0)"}
    eta = eta_range[0]
    fp = _stable_tt(gamma, eta)
    prev = fp
    while eta < eta_range[1]:
        e2 = eta + d_eta
        fp2 = _fp_near(gamma, e2, prev["alpha"])
        if fp2 is None or abs(fp2["alpha"] - prev["alpha"]) > 0.05 or fp2["det"] <= 0:
            # saddle-node: the node met the saddle between eta and e2
            def gmin(e):
                hv = [_h(a, e, gamma) for a in np.linspace(prev["alpha"] - 0.03,
                                                             min(prev["alpha"] + 0.03, ALPHA_MAX - 1e-9), 600)]
                return min(hv)
            from scipy.optimize import minimize_scalar

            def hmin(e):
                lo = max(prev["alpha"] - 0.03, 1e-6)
                hi = min(prev["alpha"] + 0.03, ALPHA_MAX * (1 - 1e-9))
                grid = np.linspace(lo, hi, 400)
                hv = np.array([_h(a, e, gamma) for a in grid])
                i = int(np.argmin(hv))
                r = minimize_scalar(_h, bounds=(grid[max(i - 1, 0)], grid[min(i + 1, 399)]),
                                    args=(e, gamma), method="bounded",
                                    options={"xatol": 1e-14})
                hmin.x = r.x
                return r.fun
            e_sn = brentq(hmin, eta, e2, xtol=1e-10)
            hmin(e_sn)
            a_sn = float(hmin.x)
            s_sn, _, b_sn, _ = shape_terms(a_sn, e_sn)
            pp = Params(eta=e_sn)
            th_sn = 0.5 * math.atan2(-pp.c * s_sn / (gamma * pp.a1), 1.0 / b_sn)
            out.update(tt_end_type="saddle_node", eta_tt_end=e_sn,
                       tt_end_state=[a_sn, th_sn])
            # after a saddle-node on the rotation orbit (SNIC) the motion is TB at once;
            # check: rotation just above, with the period growing towards e_sn
            checks = []
            for de in (0.02, 0.005):
                c = _cycle(gamma, e_sn + de, [a_sn, th_sn], t_transient=2000.0 / gamma,
                           t_window=4000.0 / gamma)
                checks.append({"eta": e_sn + de, "cycle": c})
            snic = all(c["cycle"] and c["cycle"]["winds"] for c in checks) and \
                checks[1]["cycle"]["period"] > checks[0]["cycle"]["period"]
            out.update(tb_start_type="saddle_node_on_invariant_circle" if snic
                       else "unknown", eta_tb_start=e_sn, tb_check=checks)
            return out
        if fp2["trace"] >= 0.0:
            fp_prev = prev

            def tr(e):
                q = _fp_near(gamma, e, fp_prev["alpha"])
                return q["trace"]
            e_h = brentq(tr, eta, e2, xtol=1e-12, rtol=1e-15)
            q = _fp_near(gamma, e_h, fp_prev["alpha"])
            l1, l1_err, w = lyapunov_coefficient(gamma, e_h, q["alpha"], q["theta"])
            out.update(tt_end_type="hopf", eta_tt_end=e_h, hopf={
                "eta": e_h, "state": [q["alpha"], q["theta"]], "trace": q["trace"],
                "det": q["det"], "omega": w, "period_2pi_over_omega": 2 * math.pi / w,
                "lyapunov_l1": l1, "lyapunov_l1_error": l1_err,
                "criticality": "supercritical" if l1 < 0 else "subcritical"})
            out.update(_tb_start(gamma, e_h, q))
            return out
        prev, eta = fp2, e2
    out.update(tt_end_type="none", eta_tt_end=None)
    return out


def _tb_start(gamma, e_h, q):
    """brentq on tau (signed alpha_min of the attracting cycle) above the Hopf point."""
    y0 = [q["alpha"] - 0.01, q["theta"]]
    lo = e_h + 0.02
    t_lo, c_lo = _tau(gamma, lo, y0)
    hi, t_hi, c_hi = lo, t_lo, c_lo
    step = 0.25
    while not (t_hi < 0):
        hi += step
        t_hi, c_hi = _tau(gamma, hi, y0)
        if hi > e_h + 6:
            return {"tb_start_type": "not_found", "eta_tb_start": None}
    lo = hi - step
    t_lo, c_lo = _tau(gamma, lo, y0)
    if not (t_lo > 0):
        return {"tb_start_type": "not_found", "eta_tb_start": None,
                "note": f"no SW cycle at eta = {lo}"}
    cache = {}

    def f(e):
        t, c = _tau(gamma, e, y0)
        cache[e] = c
        return t
    e_tb = brentq(f, lo, hi, xtol=1e-6)
    below, above = _tau(gamma, e_tb - 1e-4, y0)[1], _tau(gamma, e_tb + 1e-4, y0)[1]
    return {"tb_start_type": "cycle_through_sphere", "eta_tb_start": e_tb,
            "eta_tb_start_xtol": 1e-6,
            "sw_cycle_below": below, "tb_cycle_above": above}


_REST = []


def rest_alpha():
    if not _REST:
        from .field import shape_terms as st
        _REST.append(brentq(lambda a: st(a, 1.0)[0], 1e-6, ALPHA_MAX * (1 - 1e-12),
                            xtol=1e-15))
    return _REST[0]


def tt_point(gamma, eta):
    """The TT fixed point (stable if any, else the one with the largest alpha) and its
    Jacobian eigenvalues."""
    fps = fixed_points(gamma, eta)
    st = [fp for fp in fps if np.max(fp["eigenvalues"].real) < 0]
    fp = st[0] if st else (max(fps, key=lambda q: q["alpha"]) if fps else None)
    if fp is None:
        return None
    ev = fp["eigenvalues"]
    return {"alpha": fp["alpha"], "theta": fp["theta"],
            "eigenvalues": [[float(v.real), float(v.imag)] for v in ev],
            "stable": bool(np.max(ev.real) < 0), "focus": bool(abs(ev[0].imag) > 0),
            "period_2pi_over_omega": (2 * math.pi / abs(ev[0].imag)) if ev[0].imag else None}
