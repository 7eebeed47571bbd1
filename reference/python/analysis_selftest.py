"""Self-test of vesicle_ref.analysis (issue 12 part 3). Run:
    .venv/bin/python reference/python/analysis_selftest.py
Exits 1 on a failed check. Each tolerance is derived in its comment."""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from vesicle_ref import models  # noqa: E402
from vesicle_ref.analysis import continuation as C  # noqa: E402
from vesicle_ref.analysis import maps, oscillatory, steady  # noqa: E402
from vesicle_ref.analysis.field import Params, rates  # noqa: E402

FAILED = []


def check(name, ok, detail=""):
    print(f"{'ok  ' if ok else 'FAIL'} {name}  {detail}")
    if not ok:
        FAILED.append(name)


def main():
    t0 = time.time()
    # 1. Fused field vs models.py (same float64 formulas, different grouping: a few ulp).
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(50):
        a, th, g, eta = rng.uniform(0.01, 0.35), rng.uniform(-3, 3), rng.uniform(-10, 10), \
            rng.uniform(0.5, 10)
        par = Params(eta=eta)
        r = rates(a, th, g, par)
        pm = (eta, par.c, par.a1, g, 0.0, 0.0)
        ref = models.deformable_rates(0.0, a, th, pm, math)
        jr = models.deformable_jacobian(0.0, a, th, pm, math)
        mine = [r[0], r[1], r[2], r[3], r[4], r[5]]
        theirs = [ref[0], ref[1], jr[0][0], jr[0][1], jr[1][0], jr[1][1]]
        scale = max(1.0, max(abs(v) for v in theirs))
        worst = max(worst, max(abs(x - y) for x, y in zip(mine, theirs)) / scale)
    check("field == models.deformable_rates/jacobian", worst < 1e-12, f"max rel {worst:.1e}")

    p = Params(eta=1.0, amplitude=1.0)
    f = 0.1
    y = np.array([0.33, -0.3])
    m = maps.strobe(p, f, y)
    # 2. Liouville: det DP = exp(int div). The computed det carries the error of Y's
    # entries (relative ~ K rtol, K ~ 1e3 for the global error over a period) on the scale
    # |Y11 Y22| + |Y12 Y21| at which det cancels.
    det = np.linalg.det(m.jac)
    scale = abs(m.jac[0, 0] * m.jac[1, 1]) + abs(m.jac[0, 1] * m.jac[1, 0])
    tol = 1e3 * maps.RTOL * scale
    check("Liouville det DP = exp(int div)", abs(det - math.exp(m.div_integral)) < tol,
          f"det {det:.6e} exp {math.exp(m.div_integral):.6e} tol {tol:.1e}")
    # 3. DP and dP/df vs central differences, step h: truncation h^2 |P'''| (~h^2) plus
    # integration error K rtol / h (K ~ 1e3): tol = 10 (h^2 + 1e3 rtol / h) times the scale.
    h = 1e-5
    fd = np.zeros((2, 2))
    for k in range(2):
        e = np.zeros(2)
        e[k] = h
        fd[:, k] = (maps.strobe(p, f, y + e).y - maps.strobe(p, f, y - e).y) / (2 * h)
    tol = 10 * (h * h + 1e3 * maps.RTOL / h) * max(1.0, np.max(np.abs(m.jac)))
    check("DP vs finite differences", np.max(np.abs(fd - m.jac)) < tol,
          f"{np.max(np.abs(fd - m.jac)):.1e} < {tol:.1e}")
    hf = 1e-6
    fdf = (maps.strobe(p, f + hf, y).y - maps.strobe(p, f - hf, y).y) / (2 * hf)
    tolf = 10 * (hf * hf * 1e3 + 1e3 * maps.RTOL / hf) * max(1.0, np.max(np.abs(m.dfreq)))
    check("dP/df vs finite differences", np.max(np.abs(fdf - m.dfreq)) < tolf,
          f"{np.max(np.abs(fdf - m.dfreq)):.1e} < {tolf:.1e}")
    # 4. SciPy solve_ivp DOP853 (Python) vs ode dop853 (Fortran): same scheme, different
    # step sequences; agree to the global error, ~1e3 rtol.
    m2 = maps.strobe(p, f, y, method="solve_ivp")
    check("solve_ivp vs ode dop853", np.max(np.abs(m2.y - m.y)) < 1e3 * maps.RTOL,
          f"{np.max(np.abs(m2.y - m.y)):.1e}")
    # 5. P = Q_j^2 at any point (gamma_m = 0) and at the symmetric fixed point
    # (second cycle at gamma_0 = 1, eta = 1, f = 0.25, j = 1): the difference is the
    # integration error of two half periods vs one period, ~1e3 rtol.
    f2 = 0.25
    q = maps.FixedPointMap(p, "Q", 1)
    ys, dq, _ = C.newton(oscillatory.vesicle_problem(q), [0.336, -0.88], math.log(f2))
    for label, y0 in (("a generic point", np.array([0.3, 0.4])), ("the fixed point of Q_1", ys)):
        pq = maps.half_map(p, f2, maps.half_map(p, f2, y0, 1).y, 1)
        pp = maps.strobe(p, f2, y0)
        d = np.max(np.abs(pq.y - pp.y))
        dj = np.max(np.abs(pq.jac @ np.eye(2) - pp.jac)) if False else np.max(
            np.abs(maps.half_map(p, f2, maps.half_map(p, f2, y0, 1).y, 1).jac
                   @ maps.half_map(p, f2, y0, 1).jac - pp.jac))
        check(f"P = Q_1^2 at {label}", d < 1e3 * maps.RTOL and dj < 1e4 * maps.RTOL,
              f"|dy| {d:.1e} |dJ| {dj:.1e}")
    check("Q_1 fixed point is a P fixed point (winding 0)",
          np.max(np.abs(maps.strobe(p, f2, ys).y - ys)) < 1e3 * maps.RTOL)
    mq = np.linalg.eigvals(dq)
    check("det DQ < 0 (real multipliers of opposite sign)", mq.real.min() < 0 < mq.real.max()
          and np.all(mq.imag == 0))
    # 6. Toy maps with analytic bifurcations; the located events must match to the
    # location tolerance (arclength bracket 1e-10 -> parameter error ~1e-10; 1e-8 allowed).
    b = 0.3

    def henon(yv, a):
        x, v = yv
        dm = np.array([[-2 * a * x, 1], [b, 0]])
        return np.array([1 - a * x * x + v, b * x]) - yv, dm - np.eye(2), \
            np.array([-x * x, 0.0]), dm
    a0 = 0.2
    x = (-(1 - b) + math.sqrt((1 - b) ** 2 + 4 * a0)) / (2 * a0)
    r = C.continue_branch(henon, [x, b * x], a0, -0.5, lam_window=(-0.5, 1.0), max_steps=200)
    ev = [e for e in r["events"] if e["type"] == "fold"]
    check("Henon fold at a = -(1-b)^2/4", len(ev) == 1 and abs(ev[0]["param"] + (1 - b) ** 2 / 4)
          < 1e-8, f"{[(e['type'], e['param']) for e in r['events']]}")
    r = C.continue_branch(henon, [x, b * x], a0, 1.0)
    ev = r["events"]
    check("Henon period doubling at a = 3(1-b)^2/4", len(ev) == 1 and ev[0]["type"] ==
          "period_doubling" and abs(ev[0]["param"] - 0.75 * (1 - b) ** 2) < 1e-8,
          f"{[(e['type'], e['param']) for e in ev]}")

    def dlog(yv, rr):
        x, v = yv
        dm = np.array([[rr * (1 - v), -rr * x], [1, 0]])
        return np.array([rr * x * (1 - v), x]) - yv, dm - np.eye(2), \
            np.array([x * (1 - v), 0.0]), dm
    r = C.continue_branch(dlog, [1 / 3, 1 / 3], 1.5, 2.5)
    ev = r["events"]
    check("delayed logistic Neimark-Sacker at r = 2", len(ev) == 1 and ev[0]["type"] ==
          "neimark_sacker" and abs(ev[0]["param"] - 2.0) < 1e-8,
          f"{[(e['type'], e['param']) for e in ev]}")
    # 7. Hopf: trace = 0 at the located eta (brentq xtol 1e-12 times |d tr/d eta| ~ 1).
    g = 3.0
    fp = steady._stable_tt(g, 5.8)
    e_h = __import__("scipy.optimize", fromlist=["brentq"]).brentq(
        lambda e: steady._fp_near(g, e, fp["alpha"])["trace"], 5.8, 5.9, xtol=1e-12)
    qh = steady._fp_near(g, e_h, fp["alpha"])
    check("Hopf trace = 0, det > 0", abs(qh["trace"]) < 1e-10 and qh["det"] > 0,
          f"eta {e_h:.10f} tr {qh['trace']:.1e}")
    # TT point fact: stable focus at (eta 5.65, gamma 3), 2 pi / omega = 8.79.
    tt = steady.tt_point(3.0, 5.65)
    check("TT focus at eta 5.65, gamma 3 stable, 2pi/omega = 8.79", tt["stable"] and
          abs(tt["period_2pi_over_omega"] - 8.79) < 0.01, f"{tt['period_2pi_over_omega']:.4f}")
    # 8. Lyapunov coefficient of the Hopf normal form x' = -y + a x r^2, y' = x + a y r^2:
    # in the complex coordinate of a unit eigenvector q (<q, q> = 1, as numpy's eig gives),
    # x = z q + conj(z q) gives z' = i z + 2 a z |z|^2, so Kuznetsov's l1 = 2 a (omega = 1).
    # (l1 scales with |q|^2; its sign is what is invariant.) The central differences of the
    # cubic are exact up to rounding (~eps / e^2 ~ 1e-9).
    for a in (-0.7, 0.3):
        def jn(xv, a=a):
            x1, y1 = xv
            return np.array([[a * (3 * x1 * x1 + y1 * y1), -1 + 2 * a * x1 * y1],
                             [1 + 2 * a * x1 * y1, a * (x1 * x1 + 3 * y1 * y1)]])
        l1, err, w = steady.lyapunov_coefficient(0, 0, 0.0, 0.0, jac_fn=jn)
        check(f"Lyapunov l1 of the normal form (a = {a})", abs(l1 - 2 * a) < 1e-7, f"{l1:.10f}")
    # 9. Rotation number of the rigid model: theta(t) = Theta(tau(t)), tau = int gamma dt,
    # so per shear period tau advances gamma_m / f and rho = -(gamma_m/f) sqrt(1-B^2)/(2 pi)
    # exactly (any gamma_0). The estimate's error bar must cover the difference.
    a0r = models.rest_shape()
    for eta in (8.0, 10.0):
        bb = models.tank_treading_factor(a0r, eta)
        gm, g0, fr = 10.0, 5.0, 1.3
        exact = -(gm / fr) * math.sqrt(1 - bb * bb) / (2 * math.pi)
        rn = oscillatory.rotation_number(gm, g0, eta, fr, transient=10, periods=300,
                                         rigid=True, alpha0=a0r)
        check(f"rigid rotation number eta={eta}", abs(rn["rotation_number"] - exact)
              <= rn["error"] + 1e-9, f"{rn['rotation_number']:.10f} vs {exact:.10f} "
              f"(err {rn['error']:.1e})")
    # 10. Known fold of the second cycle at (gamma_0, eta) = (1, 1): type fold near 0.11.
    res = C.continue_branch(oscillatory.vesicle_problem(q), ys, math.log(0.25),
                            math.log(0.05), lam_to_param=math.exp, stop_after_destabilised=True)
    ev = res["events"]
    check("(1, 1): second cycle ends in a fold near f = 0.11", len(ev) >= 1 and
          ev[0]["type"] == "fold" and 0.10 < ev[0]["param"] < 0.12,
          f"{[(e['type'], e['param']) for e in ev]}")
    # 11. The second-cycle search (Newton on Q_1 from the scan grid) at (1, 1), f = 0.25
    # finds exactly one stable odd-j cycle, the fixed point ys of check 5 (both Newton to
    # 1e-10 or better on the same map: 1e-8 allowed), with P multipliers = DQ's squared.
    cyc, f_found, tried = oscillatory.second_cycle_search(Params(eta=1.0, amplitude=1.0),
                                                          [0.25])
    ok = cyc is not None and f_found == 0.25 and tried[0]["stable"] == 1 and \
        abs(cyc["state"][0] - ys[0]) < 1e-8 and \
        abs((cyc["state"][1] - ys[1] + 0.5 * math.pi) % math.pi - 0.5 * math.pi) < 1e-8 and \
        np.allclose(sorted(m[0] for m in cyc["multipliers"]),
                    sorted(v * v for v in cyc["half_map_multipliers"]), rtol=1e-12)
    check("second-cycle search at (1, 1), f = 0.25", ok,
          f"{None if cyc is None else cyc['state']} vs {list(ys)}; tried {tried}")
    print(f"{len(FAILED)} failed; {time.time() - t0:.1f} s")
    return 1 if FAILED else 0


if __name__ == "__main__":
    sys.exit(main())
