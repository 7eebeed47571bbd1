"""Sweeps: `vesicle sweep SPEC --out DIR` and `vesicle_ks.sweep(spec, out, client)` write the
same dataset, nothing is lost or doubled when a run is killed and resumed (a local SIGKILL, a
Dask worker killed mid-sweep), and a point that fails numerically is a failed row with its
message.

"The same dataset" is checked twice: the shard files are equal byte for byte (one Rust writer
for both paths), and the tables read by pyarrow are equal bit for bit in every column (floats
compared as their 64-bit patterns). The sweeps are small (tens of points, each a short
stroboscopic convergence) so the file runs in well under a minute.
"""

import json
import os
import pathlib
import signal
import subprocess
import threading
import time

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import vesicle_ks

REPO = pathlib.Path(__file__).resolve().parents[3]


def cli_path():
    exe = pathlib.Path(os.environ.get("VESICLE_CLI", REPO / "target" / "release" / "vesicle"))
    if not exe.is_file():
        pytest.fail(f"no vesicle binary at {exe}: `cargo build --release -p vesicle-cli` or set VESICLE_CLI")
    return exe


BASE = {
    "vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "eta_mb": 0.0, "shape": "deformable"},
    "flow": {"mean": 0.0, "amplitude": 1.0, "frequency": 0.1},
    "initial": {"alpha": 0.325, "theta": 0.0},
    "time": {"end": 1.0, "samples": 2},
    "integrator": {"method": "dop853", "rtol": 1e-8, "atol": 1e-10},
}


def spec(frequencies=3, thetas=4, shard_size=3, periods=300):
    """A Fig. 4a-like sweep: the attractor reached from each (f, theta_int)."""
    return {
        "name": "test-sweep",
        "base": BASE,
        "axes": [
            {"field": "flow.frequency", "range": {"start": 0.1, "stop": 0.4, "num": frequencies, "scale": "log"}},
            {"field": "initial.theta", "range": {"start": -1.5, "stop": 1.5, "num": thetas}},
        ],
        "analysis": {"kind": "attractor", "periods": periods},
        "shard_size": shard_size,
    }


def write_spec(tmp_path, s, name="spec.json"):
    path = tmp_path / name
    path.write_text(json.dumps(s))
    return path


def shard_files(d):
    return sorted(p.name for p in pathlib.Path(d).glob("shard-*.parquet"))


def assert_same_files(a, b):
    names = shard_files(a)
    assert names and names == shard_files(b)
    for n in names:
        assert (pathlib.Path(a) / n).read_bytes() == (pathlib.Path(b) / n).read_bytes(), n


def assert_same_table(a, b):
    """Bit-for-bit equality of two datasets read by pyarrow (row order = point order)."""
    ta, tb = (pq.read_table(str(d)).sort_by("point") for d in (a, b))
    assert ta.schema.equals(tb.schema), (ta.schema, tb.schema)
    assert ta.num_rows == tb.num_rows
    for name in ta.column_names:
        ca, cb = ta[name].combine_chunks(), tb[name].combine_chunks()
        if pa.types.is_floating(ca.type):
            assert ca.is_null().equals(cb.is_null()), name
            va = np.asarray(ca.fill_null(0.0)).view(np.uint64)
            vb = np.asarray(cb.fill_null(0.0)).view(np.uint64)
            assert np.array_equal(va, vb), name
        else:
            assert ca.equals(cb), name
    return ta


def test_cli_and_python_write_the_same_dataset(tmp_path):
    s = spec()
    path = write_spec(tmp_path, s)
    out = subprocess.run([str(cli_path()), "sweep", str(path), "--out", str(tmp_path / "cli")],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    res = vesicle_ks.sweep(s, tmp_path / "py")
    assert res["points"] == 12 and res["shards"] == 4 and res["computed"] == 4
    assert_same_files(tmp_path / "cli", tmp_path / "py")
    table = assert_same_table(tmp_path / "cli", tmp_path / "py")
    assert table["point"].to_pylist() == list(range(12))
    assert set(table["status"].to_pylist()) == {"ok"}
    # Axis columns hold the grid, last axis fastest.
    f = table["flow.frequency"].to_pylist()
    assert f[0] == 0.1 and f[-1] == 0.4 and f[:4] == [0.1] * 4
    assert table["initial.theta"].to_pylist()[:4] == [-1.5, -0.5, 0.5, 1.5]
    # Provenance on every row.
    assert set(table["method"].to_pylist()) == {"dop853"}
    assert set(table["rtol"].to_pylist()) == {1e-8}
    assert set(table["crate_version"].to_pylist()) == {vesicle_ks.__version__}
    meta = pq.read_metadata(str(tmp_path / "py" / "shard-000000.parquet")).metadata
    assert meta[b"vesicle_sweep.spec_hash"].decode() == res["spec_hash"]
    # A row's document is the JSON the analysis gives; its class is the class column.
    doc = json.loads(table["document"][0].as_py())
    assert doc["attractor"]["class"] == table["class"][0].as_py()
    # A second run computes nothing and leaves the files as they were.
    again = vesicle_ks.sweep(s, tmp_path / "py")
    assert again["computed"] == 0
    assert_same_files(tmp_path / "cli", tmp_path / "py")


def test_spec_errors_name_the_field(tmp_path):
    bad = spec()
    bad["axes"][0]["range"]["num"] = 0
    with pytest.raises(ValueError, match=r"axis `flow.frequency`: invalid range.num = 0"):
        vesicle_ks.sweep(bad, tmp_path / "a")
    bad = spec()
    bad["axes"][1]["field"] = "vesicle.eta_in"
    bad["axes"][1]["range"] = {"start": -1.0, "stop": 1.0, "num": 2}
    with pytest.raises(ValueError, match=r"point 0 .*vesicle.eta_in = -1.*invalid scene field `vesicle.eta_in`"):
        vesicle_ks.sweep(bad, tmp_path / "b")
    bad = spec()
    bad["analysis"] = {"kind": "nonsense"}
    with pytest.raises(ValueError, match=r"field `analysis.kind`: unknown variant `nonsense`"):
        vesicle_ks.sweep(bad, tmp_path / "c")
    # A directory holding another sweep is refused, not mixed.
    vesicle_ks.sweep(spec(frequencies=1, thetas=1, shard_size=1), tmp_path / "d")
    with pytest.raises(OSError, match="holds another sweep"):
        vesicle_ks.sweep(spec(frequencies=1, thetas=2, shard_size=1), tmp_path / "d")


def test_failed_point_is_a_row_with_its_message(tmp_path):
    # integrator.max_steps = 5 cannot reach the end of a period: a numerical failure
    # (too many steps) at those points, a result at the others.
    s = spec(frequencies=1, thetas=1, shard_size=2)
    s["axes"] = [{"field": "integrator.max_steps", "values": [5, 100000]}]
    res = vesicle_ks.sweep(s, tmp_path / "out")
    table = pq.read_table(str(tmp_path / "out")).sort_by("point")
    assert res["points"] == 2 and table.num_rows == 2
    assert table["status"].to_pylist() == ["failed", "ok"]
    message = table["message"][0].as_py()
    assert "failed" in message and "step" in message, message
    assert table["class"][0].as_py() is None and table["document"][0].as_py() is None
    assert table["message"][1].as_py() is None and table["class"][1].as_py() is not None


def test_local_run_killed_and_resumed_equals_uninterrupted(tmp_path):
    # 120 one-point shards: long enough (about a second on free cores) that a kill after the
    # second shard lands mid-run.
    s = spec(frequencies=10, thetas=12, shard_size=1, periods=400)
    path = write_spec(tmp_path, s)
    exe = str(cli_path())
    full = subprocess.run([exe, "sweep", str(path), "--out", str(tmp_path / "full"), "--threads", "1"],
                          capture_output=True, text=True)
    assert full.returncode == 0, full.stderr
    shards = len(shard_files(tmp_path / "full"))
    assert shards == 120
    out = tmp_path / "killed"
    proc = subprocess.Popen([exe, "sweep", str(path), "--out", str(out), "--threads", "1"],
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while len(shard_files(out)) < 2 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    # A shard is complete when its digest (_digests/, written after the shard file) is there
    # too: a kill between the two leaves a shard that the restart verifies and recomputes.
    done = sum(1 for n in shard_files(out) if (out / "_digests" / f"{n}.sha256").is_file())
    assert 0 < done < shards, f"the kill came too late or too early ({done} of {shards} shards)"
    resumed = subprocess.run([exe, "sweep", str(path), "--out", str(out)], capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert f"computed {shards - done} shards" in resumed.stderr, resumed.stderr
    assert_same_files(tmp_path / "full", out)
    assert_same_table(tmp_path / "full", out)


def test_dask_worker_killed_mid_sweep_equals_uninterrupted(tmp_path):
    distributed = pytest.importorskip("distributed")
    s = spec(frequencies=10, thetas=10, shard_size=1, periods=400)
    shards = 100
    vesicle_ks.sweep(s, tmp_path / "local", threads=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        pids = client.run(os.getpid)
        out = tmp_path / "dask"
        result = {}
        runner = threading.Thread(target=lambda: result.update(vesicle_ks.sweep(s, out, client=client)))
        runner.start()
        deadline = time.monotonic() + 120
        while len(shard_files(out)) < 3 and runner.is_alive() and time.monotonic() < deadline:
            time.sleep(0.005)
        victim = sorted(pids.values())[0]
        os.kill(victim, signal.SIGKILL)
        done_at_kill = len(shard_files(out))
        runner.join(timeout=300)
        assert not runner.is_alive(), "the sweep did not finish after the worker was killed"
    assert 0 < done_at_kill < shards, f"the kill came too late or too early ({done_at_kill} of {shards} shards)"
    assert result["shards"] == shards
    assert_same_files(tmp_path / "local", out)
    assert_same_table(tmp_path / "local", out)
