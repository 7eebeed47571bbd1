"""Oscillatory shear: fixed points of P and Q, the second limit cycle's bifurcations in f,
rotation numbers at finite mean shear."""

from __future__ import annotations

import math

import numpy as np

from . import attractors, maps
from .continuation import continue_branch, newton
from .field import Params


def vesicle_problem(fmap: maps.FixedPointMap):
    """Continuation problem in lam = ln f for the fixed points of `fmap`."""

    def problem(y, lam):
        f = math.exp(lam)
        g, gy, gf, m = fmap.residual(y, f)
        return g, gy, gf * f, m.jac

    return problem


def _p_multipliers(kind, dm):
    """Multipliers of P at the point: DM's (kind P) or those of DQ^2 (kind Q)."""
    dp = dm if kind == "P" else dm @ dm
    return [[float(v.real), float(v.imag)] for v in np.linalg.eigvals(dp)]


F_FROM_LIST = (0.25, 0.4, 0.6, 1.0, 1.6, 2.5)
SPHERE_ALPHA = 1e-3  # a lost branch whose cycle dips below this alpha "reaches the sphere"


def scan_starts(n_alpha=2, n_theta=16, alpha_range=(0.25, 0.33)):
    """Newton starts for the symmetric-cycle search: n_alpha values of alpha times n_theta
    angles uniform in [-pi, 0) (one period of the shape symmetry; Q_1's fixed points with
    theta outside it are pi-shifts of fixed points of Q_{1 +- 2}, i.e. other lifts)."""
    al = np.linspace(*alpha_range, n_alpha)
    th = -math.pi + math.pi * (np.arange(n_theta) + 0.5) / n_theta
    a, t = np.meshgrid(al, th, indexing="ij")
    return np.column_stack([a.ravel(), t.ravel()])


def _scan_newton(prob, y0, lam, tol=1e-10, max_iter=25, max_step=0.1):
    """Damped Newton for the scan, abandoned early when it is clearly not converging
    (residual above 1e-2 after 10 iterations): a failed start costs few map evaluations.
    Returns (y, DM, iterations) or None."""
    y = np.array(y0, dtype=float)
    for it in range(1, max_iter + 1):
        try:
            g, gy, _, dm = prob(y, lam)
            dy = -np.linalg.solve(gy, g)
        except Exception:  # noqa: BLE001 - left the domain, singular Jacobian
            return None
        if it >= 10 and np.linalg.norm(g) > 1e-2:
            return None
        n = np.linalg.norm(dy)
        if n > max_step:
            dy *= max_step / n
        y = y + dy
        if n < tol:
            try:
                g, gy, _, dm = prob(y, lam)
            except Exception:  # noqa: BLE001
                return None
            return y, dm, it
    return None


def symmetric_cycles(p, f, j=1, starts=None):
    """Fixed points of the half-map Q_j at frequency f (gamma_m = 0) by Newton from `starts`
    (default `scan_starts()`), deduplicated modulo pi in theta (tolerance 1e-6). Each:
    state (theta lifted as Newton left it), theta_mod_pi, half_map_multipliers (real,
    ascending), P multipliers (= squares), moduli, stable (as a cycle of P), n_newton_starts
    (starts that converged to it: a Newton basin, not a dynamical one)."""
    prob = vesicle_problem(maps.FixedPointMap(p, "Q", j))
    lam = math.log(f)
    found = []
    for y0 in (scan_starts() if starts is None else starts):
        r = _scan_newton(prob, y0, lam)
        if r is None:
            continue
        y, dm, _ = r
        w = float((y[1] + 0.5 * math.pi) % math.pi - 0.5 * math.pi)
        for c in found:
            dth = (w - c["theta_mod_pi"] + 0.5 * math.pi) % math.pi - 0.5 * math.pi
            if abs(c["state"][0] - y[0]) < 1e-6 and abs(dth) < 1e-6:
                c["n_newton_starts"] += 1
                break
        else:
            mq = np.linalg.eigvals(dm)
            mp = mq * mq
            found.append({
                "reflection_index": j, "state": [float(y[0]), float(y[1])],
                "theta_mod_pi": w,
                "half_map_multipliers": [float(v) for v in sorted(mq.real)],
                "multipliers": [[float(v.real), float(v.imag)] for v in mp],
                "moduli": [float(abs(v)) for v in mp],
                "stable": bool(np.max(np.abs(mq)) < 1.0),
                "n_newton_starts": 1,
            })
    return found


def second_cycle_search(p, f_list=F_FROM_LIST, starts=None):
    """The "second limit cycle" of Sec. IV: the stable symmetric period-1 cycle of P whose
    reflection axis is theta = -pi/2 (mod pi), i.e. a stable fixed point of the half-map
    Q_1 (odd reflection index; the oscillation between -theta_0 and theta_0 - pi). The
    frequencies of f_list are tried in order; at the first one where Q_1 has a stable fixed
    point it is taken (the one with most Newton starts if several). Returns (cycle or None,
    f_from or None, tried: [{frequency, odd_j_fixed_points, stable}])."""
    tried = []
    for f in f_list:
        cyc = symmetric_cycles(p, f, 1, starts)
        stable = [c for c in cyc if c["stable"]]
        tried.append({"frequency": f, "odd_j_fixed_points": len(cyc),
                      "stable": len(stable),
                      "unstable_half_map_multipliers": [c["half_map_multipliers"]
                                                        for c in cyc if not c["stable"]]})
        if stable:
            return max(stable, key=lambda c: c["n_newton_starts"]), f, tried
    return None, None, tried


def bifurcations(amplitude, eta, mean=0.0, f_from=F_FROM_LIST, f_to=0.005, starts=None,
                 sphere_samples=8):
    """Follow the second limit cycle from the first frequency of f_from (a number or a
    list) where it exists towards f_to and list its events."""
    p = Params(eta=eta, mean=mean, amplitude=amplitude)
    f_list = [float(f_from)] if np.isscalar(f_from) else [float(v) for v in f_from]
    out = {"amplitude": amplitude, "eta_in": eta, "mean": mean, "f_to": f_to,
           "f_from_list": f_list}
    if mean != 0.0:
        out.update(status="no_second_cycle", f_from=None, f_from_tried=[],
                   reason="the second cycle is defined by the half-period symmetry, which "
                          "needs gamma_m = 0", events=[], first_destabilising=None)
        return out
    n_starts = len(scan_starts() if starts is None else starts)
    cyc, f0, tried = second_cycle_search(p, f_list, starts)
    out["f_from"] = f0
    out["f_from_tried"] = tried
    out["selection"] = (f"stable fixed point of Q_1 (symmetric cycle, axis -pi/2), Newton "
                        f"from {n_starts} starts (alpha x theta grid) at each f_from tried, "
                        f"first f with one")
    if cyc is None:
        out.update(status="no_second_cycle",
                   reason=f"no second cycle found at f = {f_list}", events=[],
                   first_destabilising=None)
        return out
    kind, index = "Q", 1
    fmap = maps.FixedPointMap(p, kind, index)
    res = continue_branch(vesicle_problem(fmap), np.array(cyc["state"]), math.log(f0),
                          math.log(f_to), lam_to_param=math.exp,
                          stop_after_destabilised=True)
    events = []
    for e in res["events"]:
        e = dict(e)
        e["frequency"] = e.pop("param")
        e["map_multipliers"] = e.pop("multipliers")
        e["P_multipliers"] = _p_multipliers(kind, _jac_at(fmap, e))
        if e["type"] == "period_doubling":
            e["type"] = "pitchfork_of_P"  # DQ multiplier -1: symmetry-breaking pitchfork
        events.append(e)
    fd = res["first_destabilising_event"]
    out.update(
        followed={"map": kind, "index": index, "start_state": cyc["state"],
                  "start_half_map_multipliers": cyc["half_map_multipliers"],
                  "start_multipliers": cyc["multipliers"]},
        status=res["status"], lost_reason=res["lost_reason"], steps=res["steps"],
        end={"frequency": res["end"]["param"], "state": res["end"]["state"],
             "stable": res["end"]["stable"]},
        events=events,
        first_destabilising=None if fd is None else {
            "type": events[fd]["type"], "frequency": events[fd]["frequency"]},
    )
    if res["status"] == "lost":
        # Diagnose: a cycle that approaches the sphere (alpha -> 0, where the model is
        # singular and theta jumps) cannot be continued in (alpha, theta).
        s_end = 0.5 if kind == "Q" else 1.0
        approach = []
        for lam, y, _ in res["samples"][-sphere_samples:]:
            approach.append([math.exp(lam), cycle_alpha_min(p, math.exp(lam), y, s_end)])
        out["end_alpha_min"] = cycle_alpha_min(p, res["end"]["param"], res["end"]["state"],
                                               s_end)
        out["approach_alpha_min"] = approach
        out["corrector_message"] = res["lost_reason"]
        if out["end_alpha_min"] < SPHERE_ALPHA:
            out["lost_reason"] = "cycle reaches the sphere (alpha_min -> 0)"
            out["lost_frequency"] = res["end"]["param"]
    return out


def cycle_alpha_min(p, f, y, s_end):
    """Smallest alpha along the trajectory from y over s in [0, s_end] (dense DOP853)."""
    from scipy.integrate import solve_ivp

    from .field import plain
    sol = solve_ivp(plain(p, f), (0.0, s_end), y, method="DOP853", rtol=1e-11, atol=1e-13,
                    dense_output=True)
    return float(np.min(sol.sol(np.linspace(0.0, s_end, 20001))[0]))


def _jac_at(fmap, e):
    return fmap(np.array(e["state"]), e["param"] if "param" in e else e["frequency"]).jac


def fixed_points(amplitude, eta, frequency, mean=0.0, starts=None, max_periods=400):
    """Fixed points of P at one frequency: the stable ones from attractor counting and the
    unstable symmetric ones found by Newton on Q_j (j = 0, 1) from a theta grid."""
    p = Params(eta=eta, mean=mean, amplitude=amplitude)
    att = attractors.find_attractors(p, frequency, starts=starts if starts is not None
                                     else attractors.grid(2, 12), max_periods=max_periods)
    found = [a for a in att["attractors"] if a["period"] == 1]
    if mean == 0.0:
        for j in (0, 1):
            fmap = maps.FixedPointMap(p, "Q", j)
            prob = vesicle_problem(fmap)
            for th in np.linspace(-0.5 * math.pi, 0.5 * math.pi, 9, endpoint=False):
                try:
                    y, _, _ = newton(prob, [0.325, th], math.log(frequency), tol=1e-11,
                                     max_iter=40, max_step=0.1)
                    c = attractors.classify_fixed_point(p, frequency, y)
                except Exception:  # noqa: BLE001
                    continue
                c["points"] = [c["state"]]
                if not any(attractors.same_cycle(c, a, 1e-6) for a in found):
                    c["n_starts"], c["basin_fraction"] = 0, 0.0
                    found.append(c)
    for a in found:
        a.pop("points", None)
    found.sort(key=lambda a: (a["theta_mod_pi"], a["state"][0]))
    return {"amplitude": amplitude, "eta_in": eta, "mean": mean, "frequency": frequency,
            "fixed_points": found}


def rotation_number(mean, amplitude, eta, frequency, transient=200, periods=1000,
                    rigid=False, alpha0=0.325, theta0=0.0):
    """rho = lim (theta(nT) - theta(0)) / (n pi): half-turns of theta per shear period
    (negative: clockwise, the sense of the shear), from the stroboscopic sequence after a
    transient. Error estimate: max_n |theta_n - theta_0 - n rho pi| / (N pi), the bound a
    circle map gives (the deviation from uniform advance of a monotone circle map stays below
    one turn), with the difference of the two halves' averages as a second estimate."""
    p = Params(eta=eta, mean=mean, amplitude=amplitude, rigid=rigid)
    y = np.array([alpha0, theta0], dtype=float)
    for _ in range(transient):
        y = maps.flow(p, frequency, y, 1.0, variational=False, rtol=1e-10, atol=1e-12)
    th = [y[1]]
    for _ in range(periods):
        y = maps.flow(p, frequency, y, 1.0, variational=False, rtol=1e-10, atol=1e-12)
        th.append(y[1])
    th = np.array(th)
    n = len(th) - 1
    rho = (th[-1] - th[0]) / (n * math.pi)
    dev = np.max(np.abs(th - th[0] - rho * math.pi * np.arange(n + 1)))
    h = n // 2
    r1 = (th[h] - th[0]) / (h * math.pi)
    r2 = (th[-1] - th[h]) / ((n - h) * math.pi)
    return {"mean": mean, "amplitude": amplitude, "eta_in": eta, "frequency": frequency,
            "rotation_number": float(rho), "error": float(max(dev / (n * math.pi),
                                                               abs(r1 - r2))),
            "deviation_bound": float(dev / (n * math.pi)), "halves_difference": float(abs(r1 - r2)),
            "transient_periods": transient, "periods": periods,
            "definition": "(theta(nT) - theta(0)) / (n pi) per shear period after the transient"}
