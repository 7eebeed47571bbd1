"""Issue 29's Python findings (13, 14, 15's scene half, 7's run_many half, 9): Ctrl-C stops
run, run_many and sweep promptly; bad arguments raise ValueError or TypeError naming the
argument and its range before anything is created; every run_many error names its scene;
thread counts are bounded; a JSON array is never read as an object.

The interrupt tests send SIGINT to this process from a timer thread one second into a run
that takes far longer (tens of seconds to minutes), and require KeyboardInterrupt within a
few seconds of the signal.
"""

import json
import os
import pathlib
import signal
import threading
import time

import pytest

import vesicle_ks

# --- helpers ----------------------------------------------------------------------------------


def scene_dict(end=20.0, theta=0.0, rtol=1e-9):
    return {
        "vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "eta_mb": 0.0, "shape": "deformable"},
        "flow": {"mean": 0.0, "amplitude": 1.0, "frequency": 0.1},
        "initial": {"alpha": 0.325, "theta": theta},
        "time": {"end": end, "samples": 2},
        "integrator": {"method": "dop853", "rtol": rtol, "atol": 1e-14},
    }


# A run of minutes (about 1.3e8 steps of dop853 at rtol 1e-13, some 100 s on one core; the
# default work bound would refuse it, so the calls pass max_work).
LONG = scene_dict(end=1e7, rtol=1e-13)
LONG_WORK = 1e12

# How long after the signal the call must have raised.
PROMPT_S = 5.0


def sigint_after(seconds):
    """SIGINT to this process after `seconds` (Python runs the handler in the main thread)."""
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.daemon = True
    timer.start()
    return timer


def assert_interrupted_promptly(call, delay=1.0):
    """`call()` raises KeyboardInterrupt within PROMPT_S of a SIGINT sent `delay` s into it;
    returns the exception."""
    start = time.monotonic()
    timer = sigint_after(delay)
    try:
        with pytest.raises(KeyboardInterrupt) as e:
            call()
    finally:
        timer.cancel()
    elapsed = time.monotonic() - start
    assert elapsed < delay + PROMPT_S, f"KeyboardInterrupt {elapsed - delay:.1f} s after the signal"
    return e.value


# --- finding 13: Ctrl-C ------------------------------------------------------------------------


def test_ctrl_c_stops_run():
    assert_interrupted_promptly(lambda: vesicle_ks.run(LONG, max_work=LONG_WORK, accuracy=False))
    assert_interrupted_promptly(lambda: vesicle_ks.Scene(LONG).run(max_work=LONG_WORK))
    # and the package works on after an interrupt
    assert len(vesicle_ks.run(scene_dict())) == 2


def test_ctrl_c_stops_run_many():
    assert_interrupted_promptly(
        lambda: vesicle_ks.run_many([LONG, LONG], threads=2, max_work=LONG_WORK, accuracy=False)
    )
    # starts of one template run together in lane groups: interruptible as well
    starts = [scene_dict(end=1e7, theta=0.1 * k, rtol=1e-13) for k in range(4)]
    assert_interrupted_promptly(
        lambda: vesicle_ks.run_many(starts, threads=2, max_work=LONG_WORK, accuracy=False)
    )
    assert len(vesicle_ks.run_many([scene_dict()] * 5)) == 5


def sweep_spec(points=48, shard_size=2):
    """A sweep of `points` summary points of about 0.5 s each (half a minute in all on two
    cores)."""
    base = scene_dict(end=5e4, rtol=1e-13)
    return {
        "name": "interrupt",
        "base": base,
        "axes": [{"field": "flow.amplitude", "range": {"start": 0.5, "stop": 1.5, "num": points}}],
        "analysis": {"kind": "summary"},
        "shard_size": shard_size,
    }


def test_ctrl_c_stops_sweep_and_keeps_what_finished(tmp_path):
    out = tmp_path / "ds"
    exc = assert_interrupted_promptly(
        lambda: vesicle_ks.sweep(sweep_spec(), out, threads=2), delay=3.0
    )
    result = exc.result
    assert result["interrupted"] is True
    assert result["shards"] == 24 and result["points"] == 48
    on_disk = sorted(p.name for p in out.glob("shard-*.parquet"))
    assert 0 < result["complete_shards"] < result["shards"], result
    assert len(on_disk) == result["complete_shards"] == result["computed"], (on_disk, result)
    assert f"{result['complete_shards']} of 24 shards are complete" in str(exc)
    assert "run the same call again" in str(exc)


# --- finding 14: arguments --------------------------------------------------------------------


@pytest.mark.parametrize("threads", [-1, 0, 1025, 10000, 2**70, -(2**70)])
def test_threads_out_of_range_is_value_error_with_the_range(threads):
    with pytest.raises(ValueError, match=r"invalid threads = .*allowed None or an integer from 1 to 1024"):
        vesicle_ks.run_many([scene_dict()], threads=threads)


@pytest.mark.parametrize("threads", [1.5, "2", True])
def test_threads_not_an_integer_is_type_error(threads):
    with pytest.raises(TypeError, match=r"invalid threads"):
        vesicle_ks.run_many([scene_dict()], threads=threads)


@pytest.mark.parametrize(
    "scenes", ["abc", json.dumps(scene_dict()), scene_dict(), b"{}", pathlib.Path("scene.json")],
    ids=["str", "json", "dict", "bytes", "path"],
)
def test_run_many_of_one_scene_is_type_error(scenes):
    with pytest.raises(TypeError, match=r"run_many takes an iterable of scenes.*use run\(\) for one scene"):
        vesicle_ks.run_many(scenes)
    with pytest.raises(TypeError, match=r"run_many takes an iterable of scenes"):
        vesicle_ks.run_many(vesicle_ks.Scene(scene_dict()))


def test_run_many_of_a_non_iterable_is_type_error():
    with pytest.raises(TypeError, match=r"run_many takes an iterable of scenes.*not int"):
        vesicle_ks.run_many(5)


def test_run_many_errors_name_the_scene_index():
    good = scene_dict()
    with pytest.raises(TypeError, match=r"^scenes\[1\]: a scene is a dict.*not NoneType"):
        vesicle_ks.run_many([good, None])
    with pytest.raises(ValueError, match=r"^scenes\[2\]: "):
        vesicle_ks.run_many([good, good, "not json"])
    # a numerical failure: the message names the scene as its `index` does
    bad = scene_dict()
    bad["integrator"]["max_steps"] = 3
    with pytest.raises(vesicle_ks.IntegrationError, match=r"^scenes\[1\]: ") as e:
        vesicle_ks.run_many([good, bad, good], threads=2)
    assert e.value.index == 1
    out = vesicle_ks.run_many([good, bad], errors="return")
    assert str(out[1]).startswith("scenes[1]: ") and out[1].index == 1
    # one scene alone: no index
    with pytest.raises(vesicle_ks.IntegrationError) as e:
        vesicle_ks.run(bad)
    assert not str(e.value).startswith("scenes[")


def test_sweep_bad_client_or_threads_refused_before_anything_is_created(tmp_path):
    out = tmp_path / "ds"
    with pytest.raises(TypeError, match=r"invalid client: allowed None .* dask.distributed.Client, not str"):
        vesicle_ks.sweep(sweep_spec(points=2), out, client="bogus")
    assert not out.exists()
    with pytest.raises(ValueError, match=r"invalid threads = -1: allowed None or an integer from 1 to 1024"):
        vesicle_ks.sweep(sweep_spec(points=2), out, threads=-1)
    assert not out.exists()


# --- finding 7 (Python half): no more threads than scenes ------------------------------------


def test_run_many_threads_capped_at_the_number_of_scenes():
    s = scene_dict()
    start = time.monotonic()
    out = vesicle_ks.run_many([s, s], threads=1024)
    elapsed = time.monotonic() - start
    assert len(out) == 2
    alone = time.monotonic()
    vesicle_ks.run_many([s, s], threads=2)
    alone = time.monotonic() - alone
    # 1024 threads started for 2 scenes cost seconds; capped at 2 it is the same call
    assert elapsed < 1.0 + 3 * alone, (elapsed, alone)
    assert "never more threads than scenes" in " ".join(vesicle_ks.run_many.__doc__.split())
    with pytest.raises(ValueError, match="invalid threads = 10000"):
        vesicle_ks.run_many([s, s], threads=10000)


# --- finding 9 (Python half): an array where an object is expected ------------------------------


@pytest.mark.parametrize("block", ["vesicle", "flow", "initial", "time", "integrator", "output"])
def test_array_for_an_object_is_refused_naming_the_field(block):
    scene = scene_dict()
    scene[block] = [1, 2, 3]
    with pytest.raises(ValueError, match=rf"field `{block}`: expected an object, found an array"):
        vesicle_ks.run(scene)
    with pytest.raises(ValueError, match=rf"field `{block}`: expected an object, found an array"):
        vesicle_ks.Scene.from_json(json.dumps(scene))


def test_array_for_an_event_is_refused():
    scene = scene_dict()
    scene["events"] = [["alpha_extremum"]]
    with pytest.raises(ValueError, match=r"field `events\[0\]`: expected an object, found an array"):
        vesicle_ks.Scene(scene)


def test_flow_as_array_is_not_read_by_position():
    """The finding: `"flow": [1, 2, 3]` ran as mean 1, amplitude 2, frequency 3."""
    scene = scene_dict()
    scene["flow"] = (1.0, 2.0, 3.0)
    with pytest.raises(ValueError, match=r"field `flow`: expected an object"):
        vesicle_ks.run(scene)
