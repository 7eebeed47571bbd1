"""Self-test of the extended-precision truth against mpmath (issue 28, items 2 and 3). Run:
    .venv/bin/python reference/python/truth_selftest.py
Exits 1 on a failed check. What is compared, and why each bound is what it is, is in the
module doc of `truth_mpmath.py`; in short:

  (1) every truth file in tests/golden/truth: mpmath.odefun (40 digits, its own RHS of
      docs/model.md) from t0 to the first few sample times (`truth_mpmath.span_times`)
      agrees with the file within 1e-25 at every one of them, for every component;
  (2) the rigid and Jeffery scenes: the closed-form solution agrees with mpmath within
      1e-35 (mpmath's own accuracy: it decides which side a disagreement in (1) is on) and
      with the truth within 1e-25;
  (3) the RHS against the Python reference's f64 RHS (vesicle_ref.models.NumpyRhs) at 1000
      random states: every component within its derived rounding budget, and the budget's
      exact expression equal to the mpmath RHS within 1e-30 relative;
  (4) negative control: one scene with the fit's constants taken as decimals instead of
      the f64 values differs from the truth by more than 1e-20 (so (1) would see a
      problem-statement slip of one rounding).

Scenes run on two processes (this machine has two cores): 45 s of CPU in all; 68 s wall
measured while other builds kept the load average at 5.
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import truth_mpmath as T  # noqa: E402

TRUTH_BOUND = 1e-25
CLOSED_FORM_MPMATH_BOUND = 1e-35
TREE_GAP_BOUND = 1e-30
NEGATIVE_CONTROL = ("steady-tb", 1e-20)
#: The slowest scenes first, so the two workers finish together.
SLOW_FIRST = ("hard-long-run", "mean-eta1", "mean-eta8", "hard-high-frequency", "hard-near-wall")

FAILED: list[str] = []


def check(name: str, ok: bool, detail: str = "") -> None:
    print(f"{'ok  ' if ok else 'FAIL'} {name}  {detail}", flush=True)
    if not ok:
        FAILED.append(name)


def _scene(path: str) -> dict:
    return T.short_span(T.load(path))


def _negative(name: str) -> dict:
    return T.short_span(T.load(name), decimal_constants=True)


def main() -> int:
    start = time.perf_counter()
    paths = T.truth_files()
    check("truth files present", len(paths) > 0, f"{len(paths)} in {T.TRUTH_DIR}")
    order = sorted(paths, key=lambda p: (p.stem not in SLOW_FIRST,
                                         SLOW_FIRST.index(p.stem) if p.stem in SLOW_FIRST else 0,
                                         p.stem))
    workers = max(1, min(2, os.cpu_count() or 1))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        scenes = {p.stem: pool.submit(_scene, str(p)) for p in order}
        negative = pool.submit(_negative, NEGATIVE_CONTROL[0])
        rhs = T.rhs_agreement()  # in this process, while the workers run
        results = {name: f.result() for name, f in scenes.items()}
        neg = negative.result()

    for name in sorted(results):
        r = results[name]
        diffs = ", ".join(f"{c} {v:.2e}" for c, v in r["max_diff"].items())
        check(f"{name}: mpmath vs truth", r["max_diff_all"] <= TRUTH_BOUND and len(r["times"]) >= 2,
              f"t0..{r['times'][-1]:g} ({len(r['times'])} times): {diffs} (bound {TRUTH_BOUND:.0e}; "
              f"truth self-check {r['truth_self_check']:.1e}; {r['seconds']:.1f} s)")
        if "exact_vs_truth" in r:
            check(f"{name}: closed form vs mpmath", r["exact_vs_mpmath"] <= CLOSED_FORM_MPMATH_BOUND,
                  f"{r['exact_vs_mpmath']:.1e} (bound {CLOSED_FORM_MPMATH_BOUND:.0e})")
            check(f"{name}: closed form vs truth", r["exact_vs_truth"] <= TRUTH_BOUND,
                  f"{r['exact_vs_truth']:.1e} (bound {TRUTH_BOUND:.0e})")

    check("RHS vs vesicle_ref.models within the derived rounding budget",
          not rhs["over_budget"],
          f"{rhs['components']} components at {rhs['n']} states: {len(rhs['over_budget'])} over; "
          f"worst error/budget {rhs['worst_ratio']:.3f}, median {rhs['median_ratio']:.3f}; "
          f"worst |f64 - mpmath| {rhs['worst_abs']:.1e} (largest budget {rhs['worst_budget']:.1e}); "
          f"worst {rhs['worst_ulps']:.3g} ulp of the value (at cancellations) ({rhs['seconds']:.1f} s)")
    for item in rhs["over_budget"][:5]:
        print("     over budget:", item)
    check("RHS budget's exact expression == mpmath RHS", rhs["tree_gap"] <= TREE_GAP_BOUND,
          f"max relative gap {rhs['tree_gap']:.1e} (bound {TREE_GAP_BOUND:.0e})")

    check(f"negative control: {NEGATIVE_CONTROL[0]} with decimal constants differs",
          neg["max_diff_all"] > NEGATIVE_CONTROL[1],
          f"{neg['max_diff_all']:.2e} (must exceed {NEGATIVE_CONTROL[1]:.0e})")

    elapsed = time.perf_counter() - start
    print(f"truth_selftest: {len(results)} scenes, {elapsed:.1f} s on {workers} processes, "
          f"{'FAILED: ' + ', '.join(FAILED) if FAILED else 'all ok'}")
    return 1 if FAILED else 0


if __name__ == "__main__":
    sys.exit(main())
