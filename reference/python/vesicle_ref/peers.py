"""Peer solvers of the work-precision benchmark (`vesicle bench work-precision`).

The Rust side calls `run_peer` and `run_peer_batch` through pyo3 (keep their signatures):
each integrates a scene with one peer library's solver, each in the fastest right-hand-side
form that library offers, so the benchmark compares the Rust kernel with what a careful user
of that library gets, not with Python call overhead:

- SciPy (RK45, DOP853, Radau, LSODA): `models.NumpyRhs` (scalar float64 `math` formulas
  returning NumPy arrays, several times faster than 0-d NumPy), with the analytic Jacobian
  for the implicit Radau and LSODA.
- diffrax (Tsit5, Dopri8, Kvaerno5): the jitted solve of `solve` (float64, PIDController,
  SaveAt(ts)), compiled ahead of time here so that the compile is excluded from the wall
  times and reported separately as ``compile_seconds``; `jax.vmap` over initial states for
  a batch.
- SUNDIALS CVODE BDF and Adams (scikit-sundae): scikit-sundae calls a Python callable per
  evaluation; numba-compiled callables (`peer_models`) with the analytic dense Jacobian are
  about 2x faster than plain `math` ones (measured: TT scene at rtol 1e-9, Adams 31 ms
  against 58 ms), so those are used; the numba compile is ``compile_seconds``.
- numbalsoda (LSODA, Hairer's DOP853): a numba ``cfunc`` (`peer_models`), called as a C
  function pointer; a batch runs in one numba-compiled loop.

The model, the scene format and the argument checks are those of `solve` (same formulas,
from `models`). Every peer's samples are checked like `solve`'s: finite and, for the
deformable model, 0 < alpha < alpha_max (SciPy's and numbalsoda's LSODA step past the wall
and return NaN while reporting success). A failing peer gives a row with ``error`` set and
no arrays; only bad arguments raise (ValueError).
"""

from __future__ import annotations

import importlib.metadata
import statistics
import time

import numpy as np

from . import solve as _ref
from .models import NumpyRhs
from .solve import _check_samples, _exit_note, _sample_times, _tolerance, parse_scene

#: Every peer `run_peer` knows, as "<library>-<solver>".
PEERS = [
    "scipy-RK45",
    "scipy-DOP853",
    "scipy-Radau",
    "scipy-LSODA",
    "diffrax-Tsit5",
    "diffrax-Dopri8",
    "diffrax-Kvaerno5",
    "sundials-CVODE-BDF",
    "sundials-CVODE-Adams",
    "numbalsoda-LSODA",
    "numbalsoda-DOP853",
]

#: Step budget of every peer (diffrax: in total; CVODE: per output interval; numbalsoda:
#: its ``mxstep``). Ample for the benchmark scenes (at most 10 periods; the TT scene takes
#: about 3e4 Tsit5 steps at rtol 1e-11) and it bounds a stalled solver (diffrax Kvaerno5 on
#: the SW scene at rtol 1e-3 ran to 2e6 steps) to seconds; a peer over it is a failed row.
PEER_MAX_STEPS = 10**6

#: What to install for each optional library, for the "not installed" rows.
_INSTALL_HINT = (
    "install it with `bash ci/setup-bench.sh` (reference/python/requirements-bench.txt; "
    "numbalsoda builds from source and needs gfortran)"
)


def versions() -> dict:
    """Versions of Python and of every peer library (None where one is not installed).

    Read from the installed distributions' metadata, so asking imports nothing heavy.
    """
    result = dict(_ref.versions())
    for name in ("numba", "llvmlite", "numbalsoda", "scikit-sundae"):
        try:
            result[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            result[name] = None
    return result


class PeerNotInstalled(RuntimeError):
    """A peer's library (or one it needs, such as numba) cannot be imported."""


#: Seconds the first `import numbalsoda` took: it compiles its solve_ivp driver eagerly
#: (numba, about 7 s here), a one-time JIT cost counted in its ``compile_seconds``.
_IMPORT_SECONDS: dict = {}


def _import_optional(what: str):
    """Import numba-side modules of a peer, turning ImportError into PeerNotInstalled."""
    try:
        if what == "numbalsoda":
            start = time.perf_counter()
            import numbalsoda

            _IMPORT_SECONDS.setdefault("numbalsoda", time.perf_counter() - start)
            from . import peer_models

            return numbalsoda, peer_models
        if what == "sundials":
            import sksundae

            from . import peer_models

            return sksundae, peer_models
    except ImportError as error:
        raise PeerNotInstalled(f"{what} peer is not installed ({error}); {_INSTALL_HINT}") from None
    raise ValueError(what)


# --------------------------------------------------------------------------------------
# One prepared solve per peer: `solve_once()` is what is timed, `finish(raw)` checks it.
# --------------------------------------------------------------------------------------


class _Prepared:
    """A peer set up for one (scene, tolerances, sample times).

    ``solve_once()`` does only the integration (what the wall times measure) and returns
    the library's raw result; ``finish(raw)`` turns it into an array of shape
    (state_size, samples) or raises RuntimeError naming the peer, the time and the reason;
    ``stats()`` gives {"nfev", "njev", "steps", "rejected"} (None where the library does
    not tell), from an extra untimed run where counting would slow the timed one down.
    """

    compile_seconds: float | None = None

    def solve_once(self):
        raise NotImplementedError

    def finish(self, raw) -> np.ndarray:
        raise NotImplementedError

    def stats(self, raw) -> dict:
        raise NotImplementedError


def _with_start(ts: np.ndarray) -> tuple[np.ndarray, int]:
    """Output times starting at t = 0 (for solvers that start at their first output)."""
    if ts[0] == 0.0:
        return ts, 0
    return np.concatenate(([0.0], ts)), 1


class _Scipy(_Prepared):
    def __init__(self, model, y0, solver, rtol, atol, ts):
        from scipy.integrate import solve_ivp

        self.solve_ivp = solve_ivp
        self.model, self.y0, self.solver = model, y0, solver
        self.rtol, self.atol, self.ts = rtol, atol, ts
        self.label = f"scipy {solver}"

    def solve_once(self):
        rhs = NumpyRhs(self.model)
        options = {"jac": rhs.jac} if self.solver in ("Radau", "LSODA") else {}
        sol = self.solve_ivp(
            rhs.fun,
            (0.0, float(self.ts[-1])),
            self.y0,
            method=self.solver,
            t_eval=self.ts,
            rtol=self.rtol,
            atol=self.atol,
            **options,
        )
        return sol, rhs

    def finish(self, raw):
        sol, rhs = raw
        if sol.status != 0 or sol.y.shape[1] != self.ts.size:
            reached = float(sol.t[-1]) if sol.t.size else 0.0
            raise RuntimeError(
                f"{self.label} failed after t = {reached!r} (last sample reached): "
                f"{sol.message}{_exit_note(rhs.first_exit)}"
            )
        _check_samples(self.label, self.model, self.ts, sol.y, _exit_note(rhs.first_exit))
        return sol.y

    def stats(self, raw):
        # The step count needs solve's per-step event, which costs time: one extra run.
        sol, _ = raw
        _, _, counted = _ref._solve_scipy(
            self.model, self.y0, self.solver, self.rtol, self.atol, self.ts
        )
        return {"nfev": int(sol.nfev), "njev": int(sol.njev), "steps": counted["steps"],
                "rejected": None}


#: Ahead-of-time compiled diffrax solves: key -> (compiled, compile seconds, evaluations).
_DIFFRAX_AOT: dict = {}


def _diffrax_arrays(model, y0, rtol, atol, ts):
    from . import jax_models  # noqa: F401, I001  (float64 before any JAX array)
    import jax.numpy as jnp

    return (
        jnp.asarray(y0),
        jnp.asarray(ts),
        jnp.asarray(model.parameters),
        jnp.asarray(rtol),
        jnp.asarray(atol),
    )


def _diffrax_compiled(field, solver, samples, batch, args):
    """The AOT-compiled solve for one key (batch None: one trajectory; else vmapped).

    ``field`` is `models.Model.field` (the vector field).
    """
    key = (field, solver, samples, batch)
    if key not in _DIFFRAX_AOT:
        import jax

        start = time.perf_counter()
        jitted, evaluations = _ref._compiled_diffrax(field, solver, samples, PEER_MAX_STEPS)
        if batch is not None:
            jitted = jax.jit(jax.vmap(jitted, in_axes=(0, None, None, None, None)))
        compiled = jitted.lower(*args).compile()
        _DIFFRAX_AOT[key] = (compiled, time.perf_counter() - start, evaluations)
    return _DIFFRAX_AOT[key]


class _Diffrax(_Prepared):
    def __init__(self, model, y0, solver, rtol, atol, ts, batch_y0=None):
        import jax

        self.jax = jax
        self.model, self.ts, self.label = model, ts, f"diffrax {solver}"
        self.args = _diffrax_arrays(model, y0 if batch_y0 is None else batch_y0, rtol, atol, ts)
        batch = None if batch_y0 is None else batch_y0.shape[0]
        self.compiled, self.compile_seconds, self.evaluations = _diffrax_compiled(
            model.field, solver, ts.size, batch, self.args
        )

    def solve_once(self):
        return self.jax.block_until_ready(self.compiled(*self.args))

    def _check(self, out_ts, out_ys, result, accepted, rejected, where=""):
        """out_ys: (state, samples + 1); raises like solve's diffrax reference."""
        import diffrax

        if out_ys.dtype != np.float64:
            raise RuntimeError(f"{self.label} computed in {out_ys.dtype}, not float64")
        if not bool(result == diffrax.RESULTS.successful):
            finite = out_ts[np.isfinite(out_ts)]
            reached = float(finite[-1]) if finite.size else 0.0
            raise RuntimeError(
                f"{self.label} failed{where} at t = {reached!r} after {int(accepted)} "
                f"accepted and {int(rejected)} rejected steps: {diffrax.RESULTS[result]}"
            )
        _check_samples(self.label + where, self.model, self.ts, out_ys[:, :-1])
        return out_ys[:, :-1]

    def finish(self, raw):
        out_ts, out_ys, result, _, accepted, rejected = raw
        return self._check(np.asarray(out_ts), np.asarray(out_ys).T, result, accepted, rejected)

    def finish_batch(self, raw, thetas):
        """Final states (state, n) of a vmapped solve; raises on the first failed start."""
        import jax

        out_ts, out_ys, result, _, accepted, rejected = raw
        out_ts, out_ys = np.asarray(out_ts), np.asarray(out_ys)  # (n, samples + 1[, state])
        import diffrax

        successful = np.asarray(result == diffrax.RESULTS.successful)  # (n,)
        failures = []
        for i in range(out_ys.shape[0]):
            if successful[i] and np.all(np.isfinite(out_ys[i, :-1])):
                if self.model.kind != "deformable":
                    continue
                alpha = out_ys[i, :-1, 0]
                if np.all((alpha > 0.0) & (alpha < self.model.alpha_max)):
                    continue
            # A failed start: build its message (the RESULTS item holds one code per start).
            result_i = jax.tree_util.tree_map(lambda x, i=i: x[i], result)
            try:
                self._check(out_ts[i], out_ys[i].T, result_i, accepted[i], rejected[i],
                            f" (start theta = {thetas[i]!r})")
            except RuntimeError as error:
                failures.append(str(error))
        if failures:
            raise RuntimeError(f"{len(failures)} of {len(thetas)} starts failed; first: "
                               f"{failures[0]}")
        return out_ys[:, -2, :].T  # the last t_eval sample (the slot after it is t1)

    def stats(self, raw):
        _, _, _, attempts, accepted, rejected = raw
        nfev = None
        if self.evaluations is not None:
            nfev = int(attempts) * self.evaluations[0] + self.evaluations[1]
        return {"nfev": nfev, "njev": None, "steps": int(accepted), "rejected": int(rejected)}


#: Vector fields (`models.Model.field`) that `peer_models` compiles: the paper-fit
#: deformable model, and the rigid and Jeffery models (a precomputed B, either source).
_COMPILED_FIELDS = ("deformable", "rigid", "jeffery")


def _require_compiled_kernels(model) -> None:
    """Raise RuntimeError (a failed row) for a model `peer_models` has no kernel for."""
    if model.field not in _COMPILED_FIELDS:
        raise RuntimeError(
            f"vesicle.shape_functions = {model.shape_functions} (deformable) is not compiled "
            "for the numba peers: peer_models has the paper-fit deformable kernels only"
        )


class _Sundials(_Prepared):
    def __init__(self, model, y0, method, rtol, atol, ts):
        _require_compiled_kernels(model)
        sksundae, peer_models = _import_optional("sundials")
        self.model, self.y0, self.label = model, y0, f"sundials CVODE {method}"
        self.ts_out, self.skip = _with_start(ts)
        self.t_end = float(ts[-1])
        # scikit-sundae treats a 2-point tspan as (t0, t_end) with output at every internal
        # step; a midpoint keeps it in its normal mode (interpolated samples, same steps).
        self.ts_solve, self.drop = self.ts_out, None
        if self.ts_out.size == 2:
            self.ts_solve = np.array([self.ts_out[0], self.ts_out.mean(), self.ts_out[1]])
            self.drop = 1
        rhs, jac = peer_models.sundials_functions(model.kind)
        userdata = tuple(float(x) for x in model.parameters)
        self.compile_seconds = peer_models.compile_kernels(model.kind, model.parameters)
        self.solver = sksundae.cvode.CVODE(
            rhs,
            userdata=userdata,
            jacfn=jac,
            method=method,
            rtol=rtol,
            atol=atol,
            linsolver="dense",
            max_num_steps=PEER_MAX_STEPS,
        )

    def solve_once(self):
        return self.solver.solve(self.ts_solve, self.y0)

    def finish(self, res):
        if not res.success or res.y.shape[0] != self.ts_solve.size:
            reached = float(np.atleast_1d(res.t)[-1]) if np.size(res.t) else 0.0
            raise RuntimeError(
                f"{self.label} failed at t = {reached!r} (status {res.status}): {res.message}"
            )
        ys = np.asarray(res.y)
        if self.drop is not None:
            ys = np.delete(ys, self.drop, axis=0)
        ys = ys[self.skip:].T
        _check_samples(self.label, self.model, self.ts_out[self.skip:], ys)
        return ys

    def stats(self, res):
        # CVODE's step count is not exposed by scikit-sundae: count one-step calls in an
        # extra run (the same step sequence as the timed normal mode, which also stops at
        # t_end as its tstop).
        self.solver.init_step(0.0, self.y0)
        steps, t = 0, 0.0
        while t < self.t_end and steps <= PEER_MAX_STEPS * self.ts_out.size:
            step = self.solver.step(self.t_end, method="onestep", tstop=self.t_end)
            if not step.success:
                steps = None
                break
            steps, t = steps + 1, float(step.t)
        return {"nfev": int(res.nfev), "njev": int(res.njev), "steps": steps, "rejected": None}


class _Numbalsoda(_Prepared):
    def __init__(self, model, y0, method, rtol, atol, ts):
        _require_compiled_kernels(model)
        numbalsoda, peer_models = _import_optional("numbalsoda")
        self.model, self.y0, self.label = model, y0, f"numbalsoda {method}"
        self.ts_out, self.skip = _with_start(ts)
        self.rtol, self.atol = rtol, atol
        self.integrate = numbalsoda.dop853 if method == "DOP853" else numbalsoda.lsoda
        self.method = method
        self.peer_models = peer_models
        kernel_seconds = peer_models.compile_kernels(model.kind, model.parameters)
        plain, counting, cfunc_seconds = peer_models.numbalsoda_rhs(model.kind)
        self.address, self.counting_address = plain.address, counting.address
        self.slot = peer_models.COUNTER_SLOT[model.kind]
        # Parameters plus the counter slot the counting cfunc writes to.
        self.data = np.concatenate((model.parameters, [0.0]))
        self.compile_seconds = (
            _IMPORT_SECONDS["numbalsoda"]
            + kernel_seconds
            + cfunc_seconds
            + _numbalsoda_driver_compile(self.integrate, self.address, y0, self.data)
        )

    def solve_once(self):
        return self.integrate(self.address, self.y0, self.ts_out, self.data,
                              self.rtol, self.atol, PEER_MAX_STEPS)

    def finish(self, raw):
        usol, success = raw
        ys = np.asarray(usol)[self.skip:].T
        if not success:
            # numbalsoda reports neither where nor why (its samples after the stop are
            # uninitialised memory); the causes its drivers flag are these.
            raise RuntimeError(
                f"{self.label} reported failure: the integrator stopped before "
                f"t = {float(self.ts_out[-1])!r} (step size too small, too stiff, or more "
                f"than {PEER_MAX_STEPS} steps)"
            )
        _check_samples(self.label, self.model, self.ts_out[self.skip:], ys)
        return ys

    def stats(self, raw):
        data = self.data.copy()
        data[self.slot] = 0.0
        self.integrate(self.counting_address, self.y0, self.ts_out, data, self.rtol,
                       self.atol, PEER_MAX_STEPS)
        return {"nfev": int(data[self.slot]), "njev": None, "steps": None, "rejected": None}


#: Output times of the short dummy solves that make numba compile a driver or loop.
_DUMMY_TIMES = np.array([0.0, 1e-3])
#: numba compile seconds of numbalsoda's drivers (njit, compiled on first call), by driver.
_DRIVER_SECONDS: dict = {}


def _numbalsoda_driver_compile(integrate, address, y0, data) -> float:
    """Compile numbalsoda's njit driver once (a short dummy solve) and return its seconds."""
    if integrate not in _DRIVER_SECONDS:
        start = time.perf_counter()
        integrate(address, y0.copy(), _DUMMY_TIMES, data.copy(), 1e-3, 1e-6, 10**4)
        _DRIVER_SECONDS[integrate] = time.perf_counter() - start
    return _DRIVER_SECONDS[integrate]


def _prepare(peer, model, y0, rtol, atol, ts) -> _Prepared:
    library, _, solver = peer.partition("-")
    if library == "scipy":
        return _Scipy(model, y0, solver, rtol, atol, ts)
    if library == "diffrax":
        try:
            return _Diffrax(model, y0, solver, rtol, atol, ts)
        except ImportError as error:
            raise PeerNotInstalled(f"diffrax peer is not installed ({error})") from None
    if library == "sundials":
        return _Sundials(model, y0, solver.removeprefix("CVODE-"), rtol, atol, ts)
    return _Numbalsoda(model, y0, solver, rtol, atol, ts)


# --------------------------------------------------------------------------------------
# Argument checks (the only errors that raise).
# --------------------------------------------------------------------------------------


def _check_peer(peer) -> str:
    if peer not in PEERS:
        raise ValueError(f"peer must be one of {', '.join(PEERS)}, got {peer!r}")
    return peer


def _check_repeats(repeats) -> int:
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise ValueError(f"repeats must be an integer >= 1, got {repeats!r}")
    return repeats


def _check_thetas(thetas) -> np.ndarray:
    values = np.asarray(thetas, dtype=np.float64)
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)):
        raise ValueError("thetas must be a non-empty list of finite initial angles")
    return values


def _error_row(peer: str, error: BaseException) -> dict:
    message = str(error)
    if not isinstance(error, (RuntimeError, PeerNotInstalled)) or not message:
        message = f"{type(error).__name__}: {message}"
    return {"peer": peer, "error": f"{peer}: {message}"}


def _timed(solve_once, repeats: int, budget: float | None = None):
    """(last raw result, wall times) of ``repeats`` calls, timed with perf_counter; with a
    ``budget`` (seconds), no further call starts once the timed calls have taken that long
    (at least one call), so a slow configuration costs about ``budget``, not ``repeats``
    times its run."""
    walls = []
    raw = None
    for _ in range(repeats):
        if walls and budget is not None and sum(walls) >= budget:
            break
        start = time.perf_counter()
        raw = solve_once()
        walls.append(time.perf_counter() - start)
    return raw, walls


# --------------------------------------------------------------------------------------
# Entry points
# --------------------------------------------------------------------------------------


def run_peer(
    scene_json: str,
    peer: str,
    rtol: float,
    atol: float,
    t_eval: list[float],
    repeats: int,
    time_limit: float | None = None,
    repeat_budget: float | None = None,
) -> dict:
    """Integrate a scene from t = 0 with one peer, sampled at ``t_eval``, and time it.

    One warm-up call (checked: a failing peer is not timed; one slower than ``time_limit``
    seconds, if given, is a failure row saying so and is not repeated), then ``repeats``
    timed calls of just the solve (fewer when they exceed ``repeat_budget`` seconds; the
    count is returned as ``repeats``). Returns plain Python values::

        {"peer", "t", "alpha", "theta", "wall_min", "wall_median", "wall_max" (seconds),
         "compile_seconds" (one-time JIT cost of this peer's compiled pieces in this
         process, measured when first built; None for SciPy),
         "stats": {"nfev", "njev", "steps", "rejected"} (None where the library does not
         tell), "error": None}

    ``theta`` is unwrapped; for the rigid and Jeffery models ``alpha`` repeats alpha_0.
    A peer that fails (exception, failed status, non-finite samples, alpha leaving
    (0, alpha_max)) or is not installed returns ``{"peer", "error": message}`` (plus
    ``"timed_out": True`` for the time limit) and no
    arrays. Raises ValueError only for a bad scene or argument.
    """
    peer = _check_peer(peer)
    model, y0 = parse_scene(scene_json)
    rtol, atol = _tolerance(rtol, "rtol"), _tolerance(atol, "atol")
    ts = _sample_times(t_eval)
    repeats = _check_repeats(repeats)
    try:
        prepared = _prepare(peer, model, y0, rtol, atol, ts)
        start = time.perf_counter()
        prepared.finish(prepared.solve_once())  # warm-up, and fail before timing
        warm = time.perf_counter() - start
        if time_limit is not None and warm > time_limit:
            row = _error_row(
                peer,
                TimeoutError(
                    f"exceeded the per-configuration time limit of {time_limit:g} s "
                    f"(the warm-up run took {warm:.2f} s); not repeated"
                ),
            )
            return {**row, "timed_out": True}
        raw, walls = _timed(prepared.solve_once, repeats, repeat_budget)
        ys = prepared.finish(raw)
        stats = prepared.stats(raw)
    except Exception as error:  # noqa: BLE001  (a peer's failure is a row, never a raise)
        return _error_row(peer, error)
    if model.kind == "deformable":
        alpha, theta = ys[0].tolist(), ys[1].tolist()
    else:
        alpha, theta = [model.fixed_alpha] * ts.size, ys[0].tolist()
    return {
        "peer": peer,
        "t": ts.tolist(),
        "alpha": alpha,
        "theta": theta,
        "wall_min": min(walls),
        "wall_median": statistics.median(walls),
        "wall_max": max(walls),
        "repeats": len(walls),
        "compile_seconds": prepared.compile_seconds,
        "stats": stats,
        "error": None,
    }


def run_peer_batch(
    scene_json: str,
    peer: str,
    rtol: float,
    atol: float,
    thetas: list[float],
    t_eval: list[float],
    repeats: int,
) -> dict:
    """Integrate a scene once per initial angle in ``thetas`` (alpha from the scene).

    The batch case of the benchmark (many starts of one scene): diffrax solves all starts
    in one `jax.vmap`-ped, AOT-compiled call; numbalsoda in one numba-compiled loop; SciPy
    and CVODE in a plain Python loop. Each trajectory is sampled at ``t_eval`` (so one that
    leaves the domain is caught, as in `run_peer`) but only final states are returned::

        {"peer", "wall_min", "wall_median", "compile_seconds",
         "theta_final": [...], "alpha_final": [...], "error": None}

    Timing as in `run_peer` (one warm-up batch, then ``repeats`` timed batches). If any
    start fails the row is an error naming how many failed and the first reason.
    """
    peer = _check_peer(peer)
    model, y0 = parse_scene(scene_json)
    rtol, atol = _tolerance(rtol, "rtol"), _tolerance(atol, "atol")
    ts = _sample_times(t_eval)
    starts = _check_thetas(thetas)
    repeats = _check_repeats(repeats)
    y0s = np.array([model.initial_state(y0[0], th) if model.kind == "deformable"
                    else model.initial_state(None, th) for th in starts])
    try:
        run_batch, finish, compile_seconds = _prepare_batch(peer, model, y0s, rtol, atol, ts,
                                                            starts)
        finish(run_batch())
        raw, walls = _timed(run_batch, repeats)
        finals = finish(raw)  # (state, n)
    except Exception as error:  # noqa: BLE001
        return _error_row(peer, error)
    if model.kind == "deformable":
        alpha, theta = finals[0].tolist(), finals[1].tolist()
    else:
        alpha, theta = [model.fixed_alpha] * starts.size, finals[0].tolist()
    return {
        "peer": peer,
        "wall_min": min(walls),
        "wall_median": statistics.median(walls),
        "compile_seconds": compile_seconds,
        "theta_final": theta,
        "alpha_final": alpha,
        "error": None,
    }


def _prepare_batch(peer, model, y0s, rtol, atol, ts, starts):
    """(run_batch, finish, compile seconds) for one peer over the initial states y0s."""
    library, _, solver = peer.partition("-")
    if library == "diffrax":
        prepared = _Diffrax(model, y0s[0], solver, rtol, atol, ts, batch_y0=y0s)
        return (prepared.solve_once, lambda raw: prepared.finish_batch(raw, starts.tolist()),
                prepared.compile_seconds)
    if library == "numbalsoda":
        return _numbalsoda_batch(model, y0s, solver, rtol, atol, ts, starts)
    # SciPy and CVODE: one prepared solver, re-run from each initial state.
    prepared = _prepare(peer, model, y0s[0], rtol, atol, ts)

    def run_batch():
        raws = []
        for y0 in y0s:
            prepared.y0 = y0
            raws.append(prepared.solve_once())
        return raws

    def finish(raws):
        finals = []
        for theta, raw in zip(starts, raws):
            try:
                finals.append(prepared.finish(raw)[:, -1])
            except RuntimeError as error:
                bad = sum(1 for r in raws if not _finishes(prepared, r))
                raise RuntimeError(f"{bad} of {len(raws)} starts failed; first (start theta "
                                   f"= {float(theta)!r}): {error}") from None
        return np.array(finals).T

    return run_batch, finish, prepared.compile_seconds


def _finishes(prepared, raw) -> bool:
    try:
        prepared.finish(raw)
        return True
    except RuntimeError:
        return False


def _numbalsoda_batch(model, y0s, method, rtol, atol, ts, starts):
    numbalsoda, peer_models = _import_optional("numbalsoda")
    prepared = _Numbalsoda(model, y0s[0], method, rtol, atol, ts)
    loop, loop_seconds = peer_models.numbalsoda_batch_loop(method)
    ts_out, skip = prepared.ts_out, prepared.skip

    def run_batch():
        return loop(prepared.address, y0s, ts_out, prepared.data, rtol, atol, PEER_MAX_STEPS)

    def finish(raw):
        usols, success = raw  # (n, samples, state), (n,)
        failures = []
        for i in range(usols.shape[0]):
            ys = usols[i, skip:].T
            try:
                if not success[i]:
                    raise RuntimeError(f"{prepared.label} reported failure")
                _check_samples(prepared.label, model, ts_out[skip:], ys)
            except RuntimeError as error:
                failures.append(f"(start theta = {float(starts[i])!r}) {error}")
        if failures:
            raise RuntimeError(f"{len(failures)} of {usols.shape[0]} starts failed; first "
                               f"{failures[0]}")
        return usols[:, -1, :].T

    # Compile the loop (numba) with a one-start dummy batch, outside the timed calls.
    if loop_seconds is None:
        start = time.perf_counter()
        loop(prepared.address, y0s[:1].copy(), _DUMMY_TIMES, prepared.data.copy(),
             1e-3, 1e-6, 10**4)
        loop_seconds = time.perf_counter() - start
        peer_models.BATCH_LOOP_SECONDS[method] = loop_seconds
    return run_batch, finish, prepared.compile_seconds + loop_seconds

