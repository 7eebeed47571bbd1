"""Tests of the Python package vesicle_ks against the `vesicle` CLI.

Run through `bash ci/test-py-package.sh` (sets up the package, builds the CLI, runs pytest).
The CLI binary is $VESICLE_CLI, else <repo>/target/release/vesicle.

Equality is bitwise: the CLI writes shortest round-trip floats (serde_json float_roundtrip),
which Python's json parses back to the same f64, so the two sides must agree in every bit
(only stats['wall_seconds'] is a measurement and differs between runs).
"""

import concurrent.futures
import copy
import importlib.resources
import json
import multiprocessing
import os
import pathlib
import pickle
import warnings
import subprocess
import threading
import time

import numpy as np
import pytest

import vesicle_ks

REPO = pathlib.Path(__file__).resolve().parents[3]
SCENES = sorted((REPO / "scenes").glob("*.json"))


@pytest.fixture(scope="session")
def cli():
    exe = pathlib.Path(os.environ.get("VESICLE_CLI", REPO / "target" / "release" / "vesicle"))
    if not exe.is_file():
        pytest.fail(f"no vesicle binary at {exe}: `cargo build --release -p vesicle-cli` or set VESICLE_CLI")

    def call(*args):
        return subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, check=False)

    return call


def cli_json(cli, *args):
    out = cli(*args)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def cli_error(cli, *args):
    """(exit code, message) of a failing CLI call (stderr is `error: MESSAGE`)."""
    out = cli(*args)
    assert out.returncode != 0
    line = out.stderr.strip().splitlines()[-1]
    assert line.startswith("error: "), out.stderr
    return out.returncode, line[len("error: "):]


def bits(values, dtype=np.float64):
    """The bit patterns of an array (so -0.0 != 0.0 and NaN == NaN of the same payload)."""
    a = np.asarray(values, dtype=dtype)
    return a.view(np.uint64) if dtype == np.float64 else a


def assert_same_bits(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, f"{what}: shapes {a.shape} != {b.shape}"
    ne = np.flatnonzero(bits(a) != bits(b))
    assert ne.size == 0, f"{what}: {ne.size} values differ, first at {ne[0]}: {a[ne[0]]!r} != {b[ne[0]]!r}"


def without_wall(stats):
    return {k: v for k, v in stats.items() if k != "wall_seconds"}


def assert_trajectory_equals_doc(traj, doc):
    """A Trajectory against the JSON document of `vesicle run`."""
    assert_same_bits(traj.t, doc["t"], "t")
    assert_same_bits(traj.alpha, doc["alpha"], "alpha")
    assert_same_bits(traj.theta, doc["theta"], "theta")
    strobe = doc["strobe"]
    assert traj.strobe_n.dtype == np.uint64
    assert traj.strobe_n.tolist() == strobe["n"]
    assert_same_bits(traj.strobe_t, strobe["t"], "strobe_t")
    assert_same_bits(traj.strobe_alpha, strobe["alpha"], "strobe_alpha")
    assert_same_bits(traj.strobe_theta, strobe["theta"], "strobe_theta")
    assert without_wall(traj.stats) == without_wall(doc["stats"])
    assert traj.model == doc["model"]
    assert traj.scene.to_dict() == doc["scene"]
    assert_same_accuracy(traj.accuracy, doc["accuracy"])
    assert list(traj.warnings) == doc["warnings"]


def assert_same_accuracy(a, b):
    """Two error estimates (dicts) equal to the last bit (None for a missing estimate)."""
    assert a.keys() == b.keys(), (a, b)
    for key in a:
        if isinstance(a[key], float) or isinstance(b[key], float):
            assert_same_bits([a[key]], [b[key]], f"accuracy[{key!r}]")
        else:
            assert a[key] == b[key], key


def assert_same_trajectory(a, b):
    for name in ("t", "alpha", "theta", "strobe_t", "strobe_alpha", "strobe_theta"):
        assert_same_bits(getattr(a, name), getattr(b, name), name)
    assert a.strobe_n.tolist() == b.strobe_n.tolist()
    assert without_wall(a.stats) == without_wall(b.stats)
    assert a.scene == b.scene
    assert (a.accuracy is None) == (b.accuracy is None)
    if a.accuracy is not None:
        assert_same_accuracy(a.accuracy, b.accuracy)
    assert a.warnings == b.warnings


def scene_dict(**changes):
    """A small deformable scene (dop853), with dotted-path overrides."""
    scene = {
        "vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "eta_mb": 0.0, "shape": "deformable"},
        "flow": {"mean": 0.0, "amplitude": 1.0, "frequency": 0.1},
        "initial": {"alpha": 0.325, "theta": 0.0},
        "time": {"end": 20.0, "samples": 41},
        "integrator": {"method": "dop853", "rtol": 1e-9, "atol": 1e-11},
    }
    for path, value in changes.items():
        *parents, leaf = path.split("__")
        node = scene
        for p in parents:
            node = node[p]
        node[leaf] = value
    return scene


def write_scene(tmp_path, scene, name="scene.json"):
    path = tmp_path / name
    path.write_text(json.dumps(scene))
    return path


# --- results equal the CLI's, to the last bit -------------------------------------------------


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_run_equals_cli_bit_for_bit(cli, path):
    doc = cli_json(cli, "run", path)
    assert_trajectory_equals_doc(vesicle_ks.run(path), doc)
    # The same scene as a dict, as JSON text and as a Scene object gives the same bits.
    as_dict = json.loads(path.read_text())
    for given in (as_dict, path.read_text(), vesicle_ks.Scene(as_dict), vesicle_ks.Scene.from_file(path)):
        assert_trajectory_equals_doc(vesicle_ks.run(given), doc)


def test_scene_list_is_not_empty():
    assert len(SCENES) >= 5


def test_bit_comparison_sees_one_ulp_and_signed_zero():
    """The comparison above can fail: one ulp, or -0.0 against 0.0, is a difference."""
    x = np.array([0.1, 0.0])
    with pytest.raises(AssertionError):
        assert_same_bits(x, [np.nextafter(0.1, 1.0), 0.0], "ulp")
    with pytest.raises(AssertionError):
        assert_same_bits(x, [0.1, -0.0], "zero")
    assert_same_bits(x, json.loads(json.dumps(x.tolist())), "round trip")


def test_run_many_equals_run_for_any_thread_count():
    scenes = [vesicle_ks.Scene.from_file(p) for p in SCENES] * 2
    single = [vesicle_ks.run(s) for s in scenes]
    for threads in (1, 2, 3, None):
        batch = vesicle_ks.run_many(scenes, threads=threads)
        assert len(batch) == len(scenes)
        for a, b in zip(single, batch):
            assert_same_trajectory(a, b)


def test_run_many_of_starts_equals_run():
    # ten starts of one template run together in lane groups (dop853) or one by one (rk4):
    # each must be its own run to the last bit, accuracy estimate included
    for integrator in ({"method": "dop853", "rtol": 1e-8, "atol": 1e-10}, {"method": "rk4", "dt": 0.01}):
        scenes = [scene_dict(initial__theta=0.3 * k - 1.2, initial__alpha=0.05 + 0.02 * k) for k in range(10)]
        for s in scenes:
            s["integrator"] = integrator
        single = [vesicle_ks.run(s) for s in scenes]
        for threads in (1, 2):
            batch = vesicle_ks.run_many(scenes, threads=threads)
            for a, b in zip(single, batch):
                assert_same_trajectory(a, b)


def test_run_many_accepts_any_iterable_of_scene_likes():
    dicts = [scene_dict(initial__theta=0.1 * k) for k in range(5)]
    out = vesicle_ks.run_many(iter(dicts), threads=2)
    assert [t.scene.to_dict()["initial"]["theta"] for t in out] == [0.1 * k for k in range(5)]
    assert vesicle_ks.run_many([]) == []


@pytest.mark.parametrize("eta,shear,v_star", [(1.0, 1.0, 0.9), (10.0, 1.0, 0.9), (3.0, 0.5, 0.9), (1.0, 1.0, 0.85)])
def test_steady_equals_cli(cli, eta, shear, v_star):
    doc = cli_json(cli, "steady", "--eta", eta, "--shear", shear, "--v-star", v_star)
    assert vesicle_ks.steady(eta, shear, v_star) == doc
    if v_star == 0.9:
        assert vesicle_ks.steady(eta, shear) == doc


@pytest.mark.parametrize("v_star,alpha", [(0.9, None), (0.9, 0.2), (0.7, 0.1), (0.99, None)])
def test_geometry_equals_cli(cli, v_star, alpha):
    args = ["geometry", "--v-star", v_star] + ([] if alpha is None else ["--alpha", alpha])
    assert vesicle_ks.geometry(v_star, alpha) == cli_json(cli, *args)


# --- error types and messages ----------------------------------------------------------------


def test_invalid_field_is_value_error_with_the_cli_message(cli, tmp_path):
    bad = scene_dict(vesicle__eta_in=-1.0)
    path = write_scene(tmp_path, bad)
    code, message = cli_error(cli, "run", path)
    assert code == 2
    assert "vesicle.eta_in" in message
    for given in (bad, json.dumps(bad), path):
        with pytest.raises(ValueError) as e:
            vesicle_ks.run(given)
        assert str(e.value) == message
    with pytest.raises(ValueError, match="vesicle.eta_in"):
        vesicle_ks.Scene(bad)


def test_schema_error_names_the_field(cli, tmp_path):
    bad = scene_dict()
    bad["vesicle"]["colour"] = "red"
    path = write_scene(tmp_path, bad)
    code, message = cli_error(cli, "run", path)
    assert code == 2
    with pytest.raises(ValueError) as e:
        vesicle_ks.run(path)
    assert str(e.value) == message  # a file: the very same text, file name included
    with pytest.raises(ValueError, match=r"scene <dict> does not match the schema: field `vesicle.colour`: unknown field `colour`"):
        vesicle_ks.run(bad)
    missing = scene_dict()
    del missing["time"]
    with pytest.raises(ValueError, match="missing field `time`"):
        vesicle_ks.run(missing)


def test_unreadable_file_and_bad_types(tmp_path):
    with pytest.raises(ValueError, match="cannot read scene"):
        vesicle_ks.run(tmp_path / "absent.json")
    with pytest.raises(TypeError, match="a scene is a dict"):
        vesicle_ks.run(42)
    with pytest.raises(ValueError, match=r"field `initial.theta`: NaN is not a JSON number"):
        vesicle_ks.run(scene_dict(initial__theta=float("nan")))
    with pytest.raises(ValueError, match="field `flow.amplitude`: a Python object has no JSON form"):
        vesicle_ks.run(scene_dict(flow__amplitude=object()))
    # numpy scalars are numbers
    traj = vesicle_ks.run(scene_dict(flow__amplitude=np.float64(1.0), time__samples=np.int64(41)))
    assert len(traj) == 41


def domain_exit_scene():
    """The hard scene (alpha = 0.35 next to the wall at 0.356, gamma_0 = 10) with a far too
    large fixed RK4 step: a stage leaves the shape family."""
    scene = json.loads((REPO / "scenes" / "hard-near-wall.json").read_text())
    scene["integrator"] = {"method": "rk4", "dt": 0.5}
    return scene


def test_numerical_failure_is_integration_error_with_t_and_state(cli, tmp_path):
    scene = domain_exit_scene()
    code, message = cli_error(cli, "run", write_scene(tmp_path, scene))
    assert code == 1
    with pytest.raises(vesicle_ks.IntegrationError) as e:
        vesicle_ks.run(scene)
    err = e.value
    assert isinstance(err, RuntimeError)
    assert str(err) == message
    assert err.kind == "domain_exit"
    assert isinstance(err.t, float) and 0.0 <= err.t <= scene["time"]["end"]
    assert isinstance(err.state, tuple) and len(err.state) == 2
    assert err.reason and "alpha" in err.reason
    assert err.index is None


def test_too_many_steps_is_integration_error(cli, tmp_path):
    scene = scene_dict(integrator__max_steps=10)
    code, message = cli_error(cli, "run", write_scene(tmp_path, scene))
    assert code == 1
    with pytest.raises(vesicle_ks.IntegrationError) as e:
        vesicle_ks.run(scene)
    assert str(e.value) == message
    assert e.value.kind == "too_many_steps" and e.value.state is None and e.value.t < 20.0


def test_run_many_errors():
    good = scene_dict()
    bad = domain_exit_scene()
    with pytest.raises(vesicle_ks.IntegrationError) as e:
        vesicle_ks.run_many([good, bad, good], threads=2)
    assert e.value.index == 1
    out = vesicle_ks.run_many([good, bad, good], threads=2, errors="return")
    assert isinstance(out[0], vesicle_ks.Trajectory) and isinstance(out[2], vesicle_ks.Trajectory)
    assert isinstance(out[1], vesicle_ks.IntegrationError) and out[1].index == 1
    with pytest.raises(ValueError, match=r"^scenes\[1\]: invalid scene field `vesicle.eta_in`"):
        vesicle_ks.run_many([good, scene_dict(vesicle__eta_in=-1.0)])
    with pytest.raises(ValueError, match="threads = 0"):
        vesicle_ks.run_many([good], threads=0)
    with pytest.raises(ValueError, match="errors"):
        vesicle_ks.run_many([good], errors="ignore")


def jeffery_rk4_dt1():
    """Issue 13's wrong answer: a Jeffery scene at shear amplitude 1e6, rk4 at dt = 1 (ten
    steps): theta(10) = -79062 where the exact value is 0; the half-step check disagrees."""
    return {
        "vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "shape": "jeffery"},
        "flow": {"mean": 0.0, "amplitude": 1e6, "frequency": 0.1},
        "initial": {"theta": 0.0},
        "time": {"end": 10.0, "samples": 11},
        "integrator": {"method": "rk4", "dt": 1.0},
    }


def test_wrong_answer_gives_the_cli_warning(cli, tmp_path):
    scene = jeffery_rk4_dt1()
    doc = cli_json(cli, "run", write_scene(tmp_path, scene))
    assert doc["warnings"], "the CLI warns"
    with pytest.warns(vesicle_ks.AccuracyWarning, match="estimated global error of theta"):
        traj = vesicle_ks.run(scene)
    assert_trajectory_equals_doc(traj, doc)
    assert traj.accuracy["check"].startswith("richardson")
    # warnings as errors (the --strict of Python) raise instead of returning
    with warnings.catch_warnings():
        warnings.simplefilter("error", vesicle_ks.AccuracyWarning)
        with pytest.raises(vesicle_ks.AccuracyWarning):
            vesicle_ks.run(scene)
        with pytest.raises(vesicle_ks.AccuracyWarning):
            vesicle_ks.run_many([scene_dict(), scene])
    # accuracy=False: no check, no estimate, no warning
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        quick = vesicle_ks.run(scene, accuracy=False)
    assert quick.accuracy is None and quick.warnings == ()
    assert_same_bits(quick.theta, traj.theta, "theta")


def test_work_bound_is_work_limit_error_with_the_cli_message(cli, tmp_path):
    scene = scene_dict(time__end=1000.0)
    path = write_scene(tmp_path, scene)
    code, message = cli_error(cli, "run", path, "--max-work", 1000)
    assert code == 2 and "estimated work" in message
    with pytest.raises(vesicle_ks.WorkLimitError) as e:
        vesicle_ks.run(scene, max_work=1000)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == message.replace("`--max-work STEPS` on the command line", "max_work=STEPS")
    assert e.value.limit == 1000.0 and e.value.estimate > 1000.0
    assert vesicle_ks.run(scene, max_work=1e6, accuracy=False).t[-1] == 1000.0
    with pytest.raises(vesicle_ks.WorkLimitError, match=r"^scenes\[1\]: estimated work"):
        vesicle_ks.run_many([scene_dict(), scene], max_work=1000)
    with pytest.raises(ValueError, match="invalid max_work = 0"):
        vesicle_ks.run(scene, max_work=0)
    # the analyses take the same bound, with the CLI's estimate
    code, message = cli_error(cli, "attractors", path, "--max-work", 1000)
    assert code == 2
    with pytest.raises(vesicle_ks.WorkLimitError) as e:
        vesicle_ks.attractors(scene, max_work=1000)
    assert str(e.value) == message.replace("`--max-work STEPS` on the command line", "max_work=STEPS")
    for call in (
        lambda: vesicle_ks.strobe_fixed_points(scene, max_work=1000),
        lambda: vesicle_ks.rotation_number(scene, max_work=1000),
        lambda: vesicle_ks.fold(1.0, 1.0, max_work=1000),
        lambda: vesicle_ks.steady(1.0, 1e-3, max_work=1000),
    ):
        with pytest.raises(vesicle_ks.WorkLimitError, match="estimated work"):
            call()


def test_analysis_errors(cli):
    with pytest.raises(ValueError, match=r"invalid eta = -1: allowed 0 < eta <= 1e6"):
        vesicle_ks.steady(-1.0, 1.0)
    with pytest.raises(ValueError, match=r"invalid shear = 0: allowed 0 < shear <= 1e4"):
        vesicle_ks.steady(1.0, 0.0)
    with pytest.raises(ValueError, match="invalid v_star = 0.3"):
        vesicle_ks.steady(1.0, 1.0, 0.3)
    code, message = cli_error(cli, "geometry", "--v-star", 0.3)
    assert code == 2
    with pytest.raises(ValueError) as e:
        vesicle_ks.geometry(0.3)
    assert str(e.value) == message
    with pytest.raises(ValueError, match="invalid geometry request"):
        vesicle_ks.geometry(0.9, 0.5)


# --- pickling, repr, docs, stubs -------------------------------------------------------------


@pytest.mark.parametrize("protocol", [2, pickle.DEFAULT_PROTOCOL, pickle.HIGHEST_PROTOCOL])
def test_pickle_round_trips(protocol):
    scene = vesicle_ks.Scene(scene_dict())
    traj = scene.run()
    scene2 = pickle.loads(pickle.dumps(scene, protocol))
    assert scene2 == scene and hash(scene2) == hash(scene) and scene2.to_json() == scene.to_json()
    traj2 = pickle.loads(pickle.dumps(traj, protocol))
    assert_same_trajectory(traj, traj2)
    assert traj2.stats == traj.stats
    assert not traj2.theta.flags.writeable
    assert copy.deepcopy(traj).theta.tolist() == traj.theta.tolist()
    with pytest.raises(vesicle_ks.IntegrationError) as e:
        vesicle_ks.run(domain_exit_scene())
    err2 = pickle.loads(pickle.dumps(e.value, protocol))
    assert type(err2) is vesicle_ks.IntegrationError
    assert (str(err2), err2.t, err2.state, err2.kind) == (str(e.value), e.value.t, e.value.state, e.value.kind)


def _run_in_child(scene):
    return vesicle_ks.run(scene)


def test_objects_cross_process_boundaries():
    """What Dask and Ray do: ship a Scene to a fresh (spawned) process, get a Trajectory back."""
    scene = vesicle_ks.Scene(scene_dict())
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
        remote = pool.submit(_run_in_child, scene).result(timeout=120)
    assert_same_trajectory(remote, vesicle_ks.run(scene))


def test_repr_and_readonly_arrays():
    traj = vesicle_ks.run(scene_dict(name="demo"))
    assert repr(traj).startswith("Trajectory(samples=41, t=[0.0, 20.0], ")
    assert "method='dop853'" in repr(traj)
    assert repr(traj.scene).startswith("Scene(name='demo', shape='deformable', reduced_volume=0.9, eta_in=1.0")
    with pytest.raises(ValueError):
        traj.theta[0] = 1.0
    assert traj.to_dict()["strobe"]["n"].tolist() == [0, 1, 2]
    assert traj.scene.times.tolist() == traj.t.tolist()


def test_docstrings_and_stubs():
    for obj in (vesicle_ks, vesicle_ks.run, vesicle_ks.run_many, vesicle_ks.steady, vesicle_ks.geometry,
                vesicle_ks.Scene, vesicle_ks.Trajectory, vesicle_ks.IntegrationError,
                vesicle_ks.Scene.to_dict, vesicle_ks.Trajectory.to_dict):
        assert obj.__doc__ and len(obj.__doc__) > 40, obj
    assert "run_many(scenes, threads=None, errors='raise')" in vesicle_ks.run_many.__doc__ or \
        "threads=None" in str(getattr(vesicle_ks.run_many, "__text_signature__", ""))
    files = importlib.resources.files("vesicle_ks")
    assert (files / "py.typed").is_file()
    stub = (files / "__init__.pyi").read_text()
    for name in vesicle_ks.__all__:
        assert name in stub, name


# --- the GIL is released -------------------------------------------------------------------

# RK4 over 400 time units at dt = 1e-3 (4e5 steps, about 0.1 s) with almost no output: all of
# the time is spent inside the kernel.
LONG = scene_dict(time__end=400.0, time__samples=2, integrator={"method": "rk4", "dt": 1e-3})


def test_gil_released_during_run():
    """While one thread integrates, another keeps running Python code: with the GIL held it
    could not run a single bytecode until the integration returned. (This holds on a loaded
    machine too, unlike the speed-up below.)"""
    scene = vesicle_ks.Scene(LONG)
    worker = threading.Thread(target=scene.run)
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
    worker.join()
    print(f"\nPython loop iterations while the kernel ran in another thread: {ticks}")
    assert ticks > 10_000


def best_of(repeats, f):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - start)
    return best


def timing_mode():
    """'assert' or 'report': $VESICLE_PY_TIMING if set, else 'assert' only where two cores
    are free (1-minute load average below cpu_count - 1.5), since a speed-up needs them."""
    mode = os.environ.get("VESICLE_PY_TIMING")
    if mode in ("assert", "report"):
        return mode, f"VESICLE_PY_TIMING={mode}"
    load, cpus = os.getloadavg()[0], os.cpu_count() or 1
    if load < cpus - 1.5:
        return "assert", f"load {load:.2f} on {cpus} cores"
    return "report", f"load {load:.2f} on {cpus} cores: no two free cores, ratio reported only"


def test_two_threads_faster_than_one():
    """Two Python threads calling run() against one thread doing both runs, and run_many with
    threads=2 against threads=1: wall-time ratios (best of 5) printed; with 2 free cores they
    approach 2. Asserted > 1.2 where two cores are free (see timing_mode), else reported."""
    if (os.cpu_count() or 1) < 2:
        pytest.skip("needs two cores")
    scene = vesicle_ks.Scene(LONG)

    def one_thread():
        scene.run()
        scene.run()

    def two_threads():
        threads = [threading.Thread(target=scene.run) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()

    mode, why = timing_mode()
    one_thread()  # warm up
    t1 = best_of(5, one_thread)
    t2 = best_of(5, two_threads)
    batch1 = best_of(5, lambda: vesicle_ks.run_many([scene] * 4, threads=1))
    batch2 = best_of(5, lambda: vesicle_ks.run_many([scene] * 4, threads=2))
    ratio, batch_ratio = t1 / t2, batch1 / batch2
    print(f"\nGIL release ({why}): 2 runs on 1 thread {t1:.3f} s, on 2 threads {t2:.3f} s: "
          f"ratio {ratio:.2f}x; run_many of 4: threads=1 {batch1:.3f} s, threads=2 {batch2:.3f} s: "
          f"ratio {batch_ratio:.2f}x")
    if mode == "assert":
        assert ratio > 1.2
        assert batch_ratio > 1.2
