"""Parameter sweeps: ``vesicle_ks.sweep(spec, out, client=None)``.

The spec is the JSON of the README's "Parameter sweeps" section (a dict, JSON text, or the
path of a spec file). The dataset is a directory of Parquet files, one per shard, each
written atomically by the same Rust code as ``vesicle sweep SPEC --out DIR``, so both give
the same files. A shard whose file is already there (with this spec's hash in its metadata)
is never recomputed: run the same call again after an interruption and only the missing
shards are computed.

With ``client=None`` the shards run on this machine (a rayon pool, like the CLI). With a
``dask.distributed.Client`` each pending shard is one Dask task that calls the Rust shard
function on a worker; a worker that dies takes its task with it and the scheduler runs it
again elsewhere. The same code serves a ``LocalCluster`` and a multi-machine cluster
(``Client("tcp://scheduler:8786")``); only the client differs, and ``out`` must then be a
directory every worker sees (a shared file system).
"""

import os

from . import _vesicle_ks


def _run_shard(k, canonical, out, threads):
    """One Dask task: compute shard k (skipped if already there); returns (k, computed)."""
    return k, _vesicle_ks._sweep_shard(canonical, out, k, threads)


def _interrupted(interrupt, result, pending):
    """The KeyboardInterrupt of a stopped sweep: says what is on disk, carries ``result``."""
    done = result["shards"] - len(pending) + result["computed"]
    result["complete_shards"] = done
    result["interrupted"] = True
    message = (
        f"sweep interrupted: {done} of {result['shards']} shards are complete in "
        f"{result['out']!r} ({result['computed']} computed by this call); run the same call "
        "again to compute only the missing ones"
    )
    exc = KeyboardInterrupt(message) if isinstance(interrupt, KeyboardInterrupt) else interrupt
    exc.result = result
    return exc


def sweep(spec, out, client=None, threads=None):
    """Run a sweep spec into the directory ``out`` (created if missing).

    spec: a dict, JSON text, or the path of a spec file (the README's "Parameter sweeps").
    client: None (this machine, ``threads`` threads: None for one per core, else 1 to 1024,
    never more than the sweep has points) or a dask.distributed.Client (one task per pending
    shard, each on one thread of its worker, or ``threads`` threads).

    Returns a dict: out, spec_hash, shards, points, computed (shards computed by this call).
    Raises ValueError for an invalid spec (naming the field) or threads, TypeError for a
    client that is not a Dask client (both before anything is created), OSError when ``out``
    holds another sweep or cannot be written. Read the dataset with
    ``pyarrow.parquet.read_table(out)`` (the manifest ``_sweep.json`` and temporary dot files
    are skipped by pyarrow).

    Ctrl-C stops the sweep (between points) and raises KeyboardInterrupt; every shard
    finished before it stays on disk, the message says how many, and the exception's
    ``result`` attribute is the dict above with ``complete_shards`` and ``interrupted``.
    Run the same call again to compute only the missing shards.
    """
    if client is not None and not (
        callable(getattr(client, "map", None)) and callable(getattr(client, "gather", None))
    ):
        raise TypeError(
            "invalid client: allowed None (this machine) or a dask.distributed.Client, "
            f"not {type(client).__name__}"
        )
    _vesicle_ks._sweep_threads(threads)
    out = os.fspath(out)
    canonical, spec_hash, pending, shards, points = _vesicle_ks._sweep_plan(spec, out)
    result = {
        "out": out,
        "spec_hash": spec_hash,
        "shards": shards,
        "points": points,
        "computed": 0,
    }
    if client is None:
        computed, interrupt = _vesicle_ks._sweep_local(canonical, out, threads)
        result["computed"] = computed
        if interrupt is not None:
            raise _interrupted(interrupt, result, pending) from None
    else:
        keys = [f"vesicle-sweep-{spec_hash[:16]}-shard-{k}" for k in pending]
        futures = client.map(
            _run_shard, pending, canonical=canonical, out=out, threads=threads or 1, key=keys
        )
        try:
            results = client.gather(futures)
        except KeyboardInterrupt as interrupt:
            finished = [f for f in futures if f.status == "finished"]
            client.cancel([f for f in futures if f.status != "finished"])
            result["computed"] = sum(1 for f in finished if f.result()[1])
            raise _interrupted(interrupt, result, pending) from None
        result["computed"] = sum(1 for _, did in results if did)
    return result
