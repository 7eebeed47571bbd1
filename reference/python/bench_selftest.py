"""Self-test of the work-precision peers (vesicle_ref.peers).

Run from the repository root after `bash ci/setup-bench.sh`:
    .venv/bin/python reference/python/bench_selftest.py [--repeats N] [--batch N]

Checks (exits 1 if any fails):
  (a) The numba kernels of peer_models (njit rates and Jacobians, numbalsoda's cfunc and
      CVODE's callables) equal models.py's formulas to 1e-14 at 200 random states.
  (b) TT scene (deformable, eta 1, gamma_0 1, f 0.1, alpha 0.325, theta 0, t in [0, 100],
      200 samples): every peer at rtol 1e-9, atol 1e-11 against SciPy DOP853 at rtol 1e-13;
      error = max over samples of |alpha - ref| and |theta - ref|; each peer that ran must
      be within 1e-6. Prints peer, error, wall_min, compile seconds, nfev.
  (c) Hard scene (eta 1, gamma_0 10, f 0.25, start alpha 0.35 near the wall, t in [0, 40])
      at rtol 1e-3: prints which peers fail; every row is either a clean error row (a
      message, no arrays) or a trajectory inside 0 < alpha < alpha_max.
  (d) Batch: 1000 starts theta in [-pi/2, pi/2) of the TT scene at rtol 1e-8 with
      diffrax Tsit5/Dopri8 (vmap) and numbalsoda DOP853 (compiled loop); prints wall
      times; the final states of the three agree to 1e-5.
  (e) Bad arguments raise ValueError; a missing library gives a "not installed" row; a
      solver out of steps gives an error row; the rigid model and t_eval starting at t > 0
      work.
"""

import argparse
import ctypes
import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from vesicle_ref import models, peers  # noqa: E402
from vesicle_ref.solve import parse_scene, solve  # noqa: E402

FAILURES = []


def check(name: str, ok: bool, detail: str) -> None:
    print(f"[{'ok' if ok else 'FAIL'}] {name}: {detail}", flush=True)
    if not ok:
        FAILURES.append(name)


def scene(eta_in=1.0, amplitude=1.0, frequency=0.1, alpha=0.325, theta=0.0, shape="deformable"):
    return json.dumps(
        {
            "name": "bench-selftest",
            "vesicle": {"reduced_volume": 0.9, "eta_in": eta_in, "eta_mb": 0.0, "shape": shape},
            "flow": {"mean": 0.0, "amplitude": amplitude, "frequency": frequency},
            "initial": {"alpha": alpha, "theta": theta},
        }
    )


TT = scene()
HARD = scene(amplitude=10.0, frequency=0.25, alpha=0.35)


def fmt(x, spec=".2e"):
    return "-" if x is None else format(x, spec)


# --------------------------------------------------------------------------------------


def check_kernels():
    """(a) compiled kernels against models.py (math namespace), relative to 1e-14."""
    try:
        from vesicle_ref import peer_models as pm
    except ImportError as error:
        check("kernels", False, f"peer_models cannot be imported: {error}")
        return
    # Compile first, through the function the peers use, so their compile_seconds are real.
    for shape in ("deformable", "rigid"):
        model, _ = parse_scene(scene(shape=shape))
        pm.compile_kernels(model.kind, model.parameters)
    rng = np.random.default_rng(4)
    worst = 0.0

    def rel(a, b):
        return abs(a - b) / max(1.0, abs(b))

    for eta_in in (1.0, 6.0):
        model, _ = parse_scene(scene(eta_in=eta_in, amplitude=10.0, frequency=0.25))
        p = tuple(float(x) for x in model.parameters)
        plain, _, _ = pm.numbalsoda_rhs("deformable")
        rhs, jac = pm.sundials_functions("deformable")
        data = np.array(p + (0.0,))
        for _ in range(200):
            t = rng.uniform(0.0, 40.0)
            a = rng.uniform(1e-4, models.ALPHA_MAX - 1e-6)
            th = rng.uniform(-4.0, 4.0)
            want = models.deformable_rates(t, a, th, p, math)
            want_j = models.deformable_jacobian(t, a, th, p, math)
            got = pm.deformable_rates(t, a, th, p)
            got_j = pm.deformable_jacobian(t, a, th, p)
            u, du = np.array([a, th]), np.zeros(2)
            plain.ctypes(t, u.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                         du.ctypes.data_as(ctypes.POINTER(ctypes.c_double)),
                         data.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
            yp, jj = np.zeros(2), np.zeros((2, 2))
            rhs(t, u, yp, p)
            jac(t, u, yp, jj, p)
            for k in range(2):
                worst = max(worst, rel(got[k], want[k]), rel(du[k], want[k]), rel(yp[k], want[k]))
                for m in range(2):
                    worst = max(worst, rel(got_j[k][m], want_j[k][m]), rel(jj[k, m], want_j[k][m]))
    rigid, _ = parse_scene(scene(shape="rigid"))
    p = tuple(float(x) for x in rigid.parameters)
    for _ in range(200):
        t, th = rng.uniform(0.0, 40.0), rng.uniform(-4.0, 4.0)
        worst = max(worst, rel(pm.fixed_shape_rate(t, th, p), models.fixed_shape_rate(t, th, p, math)),
                    rel(pm.fixed_shape_jacobian(t, th, p), models.fixed_shape_jacobian(t, th, p, math)))
    outside = pm.deformable_rates(1.0, models.ALPHA_MAX + 1e-3, 0.0, p + (0.0, 0.0))
    check("kernels", worst <= 1e-14 and all(math.isnan(x) for x in outside),
          f"numba rates/Jacobians/cfunc/CVODE callables vs models.py: max rel diff {worst:.1e} "
          "(<= 1e-14); NaN outside the domain")


def print_row(row, error_vs_ref=None):
    if row["error"]:
        print(f"  {row['peer']:<22} FAILED  {row['error']}")
        return
    print(
        f"  {row['peer']:<22} {fmt(error_vs_ref):>9} {fmt(row['wall_min']):>10} "
        f"{fmt(row['wall_median']):>10} {fmt(row['compile_seconds'], '.2f'):>8} "
        f"{fmt(row['stats']['nfev'], 'd'):>8} {fmt(row['stats']['steps'], 'd'):>7} "
        f"{fmt(row['stats']['rejected'], 'd'):>6}"
    )


HEADER = (f"  {'peer':<22} {'error':>9} {'wall_min':>10} {'wall_med':>10} {'compile':>8} "
          f"{'nfev':>8} {'steps':>7} {'rej':>6}")


def check_tt(repeats):
    """(b) all peers on the TT scene at rtol 1e-9 against DOP853 at rtol 1e-13."""
    ts = np.linspace(0.0, 100.0, 200).tolist()
    ref = solve(TT, "scipy", "DOP853", 1e-13, 1e-15, ts)
    ra, rt = np.array(ref["alpha"]), np.array(ref["theta"])
    print(f"TT scene, rtol 1e-9, atol 1e-11, {repeats} timed repeats (seconds):")
    print(HEADER)
    for peer in peers.PEERS:
        row = peers.run_peer(TT, peer, 1e-9, 1e-11, ts, repeats)
        if row["error"]:
            print_row(row)
            installed = "not installed" not in row["error"]
            check(f"tt {peer}", not installed, "ran" if not installed else row["error"])
            continue
        err = max(np.max(np.abs(np.array(row["alpha"]) - ra)),
                  np.max(np.abs(np.array(row["theta"]) - rt)))
        print_row(row, err)
        if err >= 1e-6:
            check(f"tt {peer}", False, f"error {err:.2e} >= 1e-6")
        if row["t"] != ts or len(row["alpha"]) != 200:
            check(f"tt {peer} samples", False, "t or alpha not the 200 requested samples")
    check("tt", not any(f.startswith("tt ") for f in FAILURES), "every peer within 1e-6 of the reference")


def check_hard(repeats):
    """(c) the hard scene at rtol 1e-3: failures are clean rows."""
    ts = np.linspace(0.0, 40.0, 200).tolist()
    print("Hard scene (gamma_0 10, f 0.25, alpha 0.35, t in [0, 40]), rtol 1e-3, atol 1e-5:")
    ref = solve(HARD, "scipy", "DOP853", 1e-13, 1e-15, ts)
    ra, rt = np.array(ref["alpha"]), np.array(ref["theta"])
    print(HEADER)
    ok, failed = True, []
    for peer in peers.PEERS:
        row = peers.run_peer(HARD, peer, 1e-3, 1e-5, ts, repeats)
        if row["error"]:
            failed.append(peer)
            ok &= set(row) == {"peer", "error"} and row["peer"] == peer and len(row["error"]) > 20
            print_row(row)
            continue
        alpha = np.array(row["alpha"])
        ok &= bool(np.all((alpha > 0.0) & (alpha < models.ALPHA_MAX)))
        err = max(np.max(np.abs(alpha - ra)), np.max(np.abs(np.array(row["theta"]) - rt)))
        print_row(row, err)
    check("hard", ok, f"failed peers: {', '.join(failed) or 'none'}; the others stay in the domain")


def check_batch(repeats, n):
    """(d) 1000 starts of the TT scene at rtol 1e-8."""
    thetas = (-math.pi / 2 + math.pi * np.arange(n) / n).tolist()
    ts = np.linspace(0.0, 100.0, 200).tolist()
    print(f"Batch: {n} starts theta in [-pi/2, pi/2), TT scene, rtol 1e-8, atol 1e-10:")
    finals = {}
    for peer in ("diffrax-Tsit5", "diffrax-Dopri8", "numbalsoda-DOP853"):
        start = time.perf_counter()
        row = peers.run_peer_batch(TT, peer, 1e-8, 1e-10, thetas, ts, repeats)
        total = time.perf_counter() - start
        if row["error"]:
            print(f"  {peer:<22} FAILED  {row['error']}")
            check(f"batch {peer}", False, row["error"])
            continue
        print(f"  {peer:<22} wall_min {row['wall_min']:.3f} s  wall_median {row['wall_median']:.3f} s"
              f"  compile {fmt(row['compile_seconds'], '.2f')} s  (call total {total:.1f} s)")
        finals[peer] = np.array([row["alpha_final"], row["theta_final"]])
        if len(row["theta_final"]) != n:
            check(f"batch {peer}", False, "wrong number of final states")
    if len(finals) > 1:
        names = list(finals)
        diff = max(np.max(np.abs(finals[a] - finals[names[0]])) for a in names[1:])
        check("batch agreement", diff < 1e-5, f"final states of {', '.join(names)} agree to {diff:.1e}")


def check_arguments():
    """(e) bad arguments raise ValueError; a missing library is an error row."""
    ts = [0.0, 1.0]
    bad = {
        "unknown peer": lambda: peers.run_peer(TT, "scipy-Euler", 1e-6, 1e-8, ts, 1),
        "rtol": lambda: peers.run_peer(TT, "scipy-DOP853", -1.0, 1e-8, ts, 1),
        "repeats": lambda: peers.run_peer(TT, "scipy-DOP853", 1e-6, 1e-8, ts, 0),
        "t_eval": lambda: peers.run_peer(TT, "scipy-DOP853", 1e-6, 1e-8, [1.0, 0.5], 1),
        "scene": lambda: peers.run_peer("{}", "scipy-DOP853", 1e-6, 1e-8, ts, 1),
        "thetas": lambda: peers.run_peer_batch(TT, "scipy-DOP853", 1e-6, 1e-8, [], ts, 1),
    }
    raised = []
    for name, call in bad.items():
        try:
            call()
        except ValueError:
            raised.append(name)
    check("arguments", raised == list(bad), f"ValueError for: {', '.join(raised)}")

    # a warm-up slower than the per-configuration limit is an error row, not repeated
    slow = peers.run_peer(TT, "scipy-DOP853", 1e-6, 1e-8, ts, 3, time_limit=1e-9)
    fast = peers.run_peer(TT, "scipy-DOP853", 1e-6, 1e-8, ts, 3, time_limit=60.0)
    check(
        "time limit",
        "time limit" in (slow.get("error") or "")
        and slow.get("timed_out") is True
        and fast.get("error") is None
        and fast["repeats"] == 3
        and fast["wall_min"] <= fast["wall_median"] <= fast["wall_max"],
        f"limit 1e-9 s: {slow.get('error')}; limit 60 s: {fast.get('repeats')} repeats",
    )
    # a repeat budget already spent after the first timed run stops the repeats there
    capped = peers.run_peer(TT, "scipy-DOP853", 1e-6, 1e-8, ts, 5, repeat_budget=0.0)
    check(
        "repeat budget",
        capped.get("error") is None and capped["repeats"] == 1,
        f"budget 0 s: {capped.get('repeats')} repeats of 5 asked",
    )

    saved = {k: sys.modules.get(k) for k in ("sksundae",)}
    sys.modules["sksundae"] = None  # makes `import sksundae` raise ImportError
    try:
        row = peers.run_peer(TT, "sundials-CVODE-BDF", 1e-6, 1e-8, ts, 1)
    finally:
        for k, v in saved.items():
            if v is None:
                sys.modules.pop(k, None)
            else:
                sys.modules[k] = v
    check("not installed", row.get("error") is not None and "not installed" in row["error"],
          f"row: {row}")
    # A solver that runs out of steps is a failed row, not an exception.
    saved_steps = peers.PEER_MAX_STEPS
    peers.PEER_MAX_STEPS = 20
    try:
        rows = [peers.run_peer(TT, peer, 1e-9, 1e-11, [0.0, 100.0], 1)
                for peer in ("numbalsoda-DOP853", "numbalsoda-LSODA", "sundials-CVODE-Adams")]
    finally:
        peers.PEER_MAX_STEPS = saved_steps
    check("step budget", all(r["error"] and set(r) == {"peer", "error"} for r in rows),
          " | ".join(str(r.get("error")) for r in rows))
    rigid = peers.run_peer(scene(shape="rigid"), "numbalsoda-DOP853", 1e-9, 1e-11, [0.0, 5.0, 10.0], 1)
    ref = solve(scene(shape="rigid"), "scipy", "DOP853", 1e-13, 1e-15, [0.0, 5.0, 10.0])
    ok = rigid["error"] is None and max(abs(a - b) for a, b in zip(rigid["theta"], ref["theta"])) < 1e-7
    check("rigid model", ok, f"numbalsoda DOP853 on the rigid model matches SciPy ({rigid.get('error')})")
    # t_eval not starting at 0: the solvers that start at their first output prepend t = 0.
    late = [5.0, 10.0]
    ref = solve(TT, "scipy", "DOP853", 1e-13, 1e-15, late)
    worst = 0.0
    for peer in ("sundials-CVODE-Adams", "numbalsoda-DOP853", "diffrax-Dopri8", "scipy-DOP853"):
        row = peers.run_peer(TT, peer, 1e-10, 1e-12, late, 1)
        if row["error"] is None:
            worst = max(worst, max(abs(a - b) for a, b in zip(row["theta"], ref["theta"])))
        else:
            worst = math.inf
    check("t_eval from t > 0", worst < 1e-7, f"max theta error {worst:.1e}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batch", type=int, default=1000)
    args = parser.parse_args()
    print("versions:", json.dumps(peers.versions()))
    start = time.perf_counter()
    check_kernels()
    check_arguments()
    check_tt(args.repeats)
    check_hard(args.repeats)
    check_batch(args.repeats, args.batch)
    print(f"bench_selftest: {len(FAILURES)} failed ({', '.join(FAILURES) or 'none'}) "
          f"in {time.perf_counter() - start:.0f} s")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
