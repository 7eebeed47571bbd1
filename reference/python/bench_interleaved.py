"""The 2x-numbalsoda cells of issue 14, interleaved: ours and numbalsoda's DOP853 alternate
in one process, so that a slow phase of a shared machine falls on both.

Ours is `vesicle_ks.run(scene, accuracy=False)` (the Python package, timed around the
call, so its conversion of the samples to numpy counts against us); numbalsoda is its
prepared solve (`vesicle_ref.peers`, timed the same way, as `bench work-precision` times
it), both on the scene's own sample times with atol = rtol * 1e-2. Each cell pairs the
configurations that the committed `bench/results/work-precision.md` picked as each
library's fastest at the target error. Per cell: 15 rounds of 5 calls each way, median
and min-max of the per-call means, and the ratio numbalsoda / ours.

Run from the repository root after `bash ci/setup-py-package.sh` and `bash ci/setup-bench.sh`:
    .venv/bin/python reference/python/bench_interleaved.py
"""
import json, statistics, sys, time
sys.path.insert(0, "reference/python")
import numpy as np
import vesicle_ks
from vesicle_ref import peers
from vesicle_ref.solve import parse_scene

CELLS = [  # scene, our solver, our rtol, numbalsoda rtol (the committed run's Pareto picks)
    ("tt", "dop853", 1e-3, 1e-7), ("tt", "dop853", 1e-5, 1e-9),
    ("sw", "verner7", 1e-6, 1e-8), ("sw", "verner9", 1e-10, 1e-11),
    ("biased-tb", "dop853", 1e-7, 1e-8), ("biased-tb", "verner9", 1e-9, 1e-12),
    ("hard", "verner7", 1e-6, 1e-7), ("hard", "verner9", 1e-8, 1e-10),
]
ROUNDS, INNER = 15, 5
print("load before:", open("/proc/loadavg").read().split()[:3])
for scene_name, solver, rtol, nrtol in CELLS:
    spec = json.load(open(f"bench/scenes/{scene_name}.json"))
    spec["integrator"] = {"method": solver, "rtol": rtol, "atol": rtol * 1e-2}
    scene = vesicle_ks.Scene(spec)
    model, y0 = parse_scene(json.dumps(spec))
    ts = np.asarray(scene.times, dtype=float)
    nb = peers._prepare("numbalsoda-DOP853", model, y0, nrtol, nrtol * 1e-2, ts)
    nb.finish(nb.solve_once()); vesicle_ks.run(scene, accuracy=False)
    ours, theirs = [], []
    for _ in range(ROUNDS):
        t0 = time.perf_counter()
        for _ in range(INNER):
            vesicle_ks.run(scene, accuracy=False)
        t1 = time.perf_counter()
        for _ in range(INNER):
            nb.solve_once()
        t2 = time.perf_counter()
        ours.append((t1 - t0) / INNER); theirs.append((t2 - t1) / INNER)
    mo, mt = statistics.median(ours), statistics.median(theirs)
    print(f"{scene_name:10s} ours {solver} {rtol:.0e}: median {mo*1e3:.3f} ms [{min(ours)*1e3:.3f}, {max(ours)*1e3:.3f}]"
          f" | numbalsoda {nrtol:.0e}: {mt*1e3:.3f} ms [{min(theirs)*1e3:.3f}, {max(theirs)*1e3:.3f}]"
          f" | ratio of medians {mt/mo:.2f}, per-round ratios {min(t/o for t,o in zip(theirs,ours)):.2f}-{max(t/o for t,o in zip(theirs,ours)):.2f}")
print("load after:", open("/proc/loadavg").read().split()[:3])
