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


def second_cycle(att):
    """The "second limit cycle" of Sec. IV among the attractors at the start frequency: the
    stable symmetric period-1 cycle whose reflection axis is theta = -pi/2 (mod pi), i.e.
    odd reflection index j (the oscillation between -theta_0 and theta_0 - pi). Fallback if
    there is none: the stable period-1 attractor with the smallest basin when there are
    two or more (rule recorded in the result); None if only one attractor."""
    cands = [a for a in att["attractors"]
             if a["period"] == 1 and a["stable"] and a.get("symmetric")
             and a["reflection_index"] % 2 == 1]
    if cands:
        return max(cands, key=lambda a: a["n_starts"]), "symmetric, axis -pi/2 (j odd)"
    per1 = [a for a in att["attractors"] if a["period"] == 1 and a["stable"]]
    if len(per1) >= 2:
        return min(per1, key=lambda a: a["n_starts"]), "smallest basin (no odd-j cycle)"
    return None, "only one attractor"


def bifurcations(amplitude, eta, mean=0.0, f_from=0.25, f_to=0.003, starts=None,
                 max_periods=400):
    """Follow the second limit cycle from f_from towards f_to and list its events."""
    p = Params(eta=eta, mean=mean, amplitude=amplitude)
    att = attractors.find_attractors(p, f_from, starts=starts if starts is not None
                                     else attractors.grid(3, 16), max_periods=max_periods)
    cyc, rule = second_cycle(att)
    out = {"amplitude": amplitude, "eta_in": eta, "mean": mean, "f_from": f_from,
           "f_to": f_to, "attractors_at_start": att["n_attractors"], "selection": rule}
    if cyc is None:
        out.update(status="no_second_cycle", events=[], first_destabilising=None)
        return out
    if cyc.get("symmetric") and mean == 0.0:
        kind, index = "Q", cyc["reflection_index"]
    else:
        kind, index = "P", cyc["winding"]
    fmap = maps.FixedPointMap(p, kind, index)
    res = continue_branch(vesicle_problem(fmap), np.array(cyc["state"]), math.log(f_from),
                          math.log(f_to), lam_to_param=math.exp,
                          stop_after_destabilised=True)
    events = []
    for e in res["events"]:
        e = dict(e)
        e["frequency"] = e.pop("param")
        e["map_multipliers"] = e.pop("multipliers")
        e["P_multipliers"] = _p_multipliers(kind, _jac_at(fmap, e))
        if kind == "Q" and e["type"] == "period_doubling":
            e["type"] = "pitchfork_of_P"  # DQ multiplier -1: symmetry-breaking pitchfork
        events.append(e)
    fd = res["first_destabilising_event"]
    if res["status"] == "lost":
        # Diagnose: a cycle that approaches the sphere (alpha -> 0, where the model is
        # singular and theta jumps) cannot be continued in (alpha, theta).
        out["end_alpha_min"] = cycle_alpha_min(p, res["end"]["param"], res["end"]["state"],
                                               0.5 if kind == "Q" else 1.0)
    out.update(
        followed={"map": kind, "index": index, "start_state": cyc["state"],
                  "start_multipliers": cyc["multipliers"]},
        status=res["status"], lost_reason=res["lost_reason"], steps=res["steps"],
        end={"frequency": res["end"]["param"], "state": res["end"]["state"],
             "stable": res["end"]["stable"]},
        events=events,
        first_destabilising=None if fd is None else {
            "type": events[fd]["type"], "frequency": events[fd]["frequency"]},
    )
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
