"""Reference solutions of a vesicle-ks scene with SciPy or diffrax.

The Rust side calls `solve` through pyo3; keep its signature. A scene is the project's JSON
scene (see `parse_scene`); the reference integrates the model the scene names from t = 0 to
``t_eval[-1]`` with an adaptive solver of another library and returns the samples at
``t_eval`` as plain Python values.

Everything is float64 and deterministic: the same call gives the same floats.
"""

from __future__ import annotations

import importlib.metadata
import json
import math
import platform

import numpy as np

from . import SIMD_LEVEL, models
from .models import Model, NumpyRhs, Shear, Vesicle

#: Solvers of each library, by the name `solve` takes.
SCIPY_SOLVERS = ("DOP853", "Radau", "LSODA")
DIFFRAX_SOLVERS = ("Tsit5", "Dopri8", "Kvaerno5")
#: Step budget of a diffrax solve (static in the compiled loop; memory does not grow with
#: it since only the t_eval samples are stored). The 1000-period gamma_0 = 10 scene takes
#: 5.6e5 Tsit5 and 1.0e5 Dopri8 step attempts at rtol 1e-12.
DIFFRAX_MAX_STEPS = 10**7
#: Smallest diffrax step, relative to max(1, t_end): about 100 ulp of t_end, below which
#: SciPy also gives up ("step size is less than spacing between numbers").
DIFFRAX_DTMIN = 1e-14


def versions() -> dict:
    """Versions of Python and of the libraries the reference depends on.

    Read from the installed distributions' metadata, so asking does not import JAX.
    """
    result = {"python": platform.python_version()}
    for name in ("numpy", "scipy", "jax", "jaxlib", "diffrax", "equinox"):
        result[name] = importlib.metadata.version(name)
    # the instruction set the elementary functions ran on (see the package docs)
    result["simd"] = SIMD_LEVEL
    return result


# --------------------------------------------------------------------------------------
# Scene parsing: strict, unknown fields are errors.
# --------------------------------------------------------------------------------------

_TOP_FIELDS = {"name", "description", "vesicle", "flow", "initial", "time", "integrator"}


def _block(obj, where: str, required: set, optional: set = frozenset()) -> dict:
    """Check that ``obj`` is a JSON object with the required keys and no unknown ones.

    ``where`` is the block's path in the scene ("" for the top level), used in messages.
    """

    def path(key):
        return f"{where}.{key}" if where else key

    if not isinstance(obj, dict):
        raise ValueError(
            f"scene field {where or '(top level)'} must be an object, got {type(obj).__name__}"
        )
    unknown = sorted(set(obj) - set(required) - set(optional))
    if unknown:
        allowed = ", ".join(sorted(set(required) | set(optional)))
        raise ValueError(
            f"unknown scene field(s) {', '.join(map(path, unknown))} "
            f"(allowed in {where or 'the top level'}: {allowed})"
        )
    missing = sorted(set(required) - set(obj))
    if missing:
        raise ValueError(f"missing scene field(s) {', '.join(map(path, missing))}")
    return obj


def _number(block: dict, key: str, where: str) -> float:
    """A finite JSON number (not a bool) as float."""
    value = block[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"scene field {where}.{key} must be a number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"scene field {where}.{key} must be finite, got {value!r}")
    return float(value)


def parse_scene(scene_json: str) -> tuple[Model, np.ndarray]:
    """The model and the initial state of a scene.

    Scene fields (all others are rejected)::

        {"name": str?, "description": str?,
         "vesicle": {"reduced_volume", "eta_in", "eta_mb"?, "shape", "shape_functions"?},
         "flow": {"mean", "amplitude", "frequency"},
         "initial": {"alpha"?, "theta"},
         "time": {"end"?, "samples"?}?,
         "integrator": {...}?}

    ``vesicle.eta_mb`` defaults to 0; ``vesicle.shape_functions`` ("paper-fit" or
    "ellipsoid") defaults as in `models.Vesicle`. ``initial.alpha`` is required for the
    deformable model (0 < alpha < alpha_max of the shape functions) and ignored otherwise
    (the shape is frozen at alpha_0). ``time`` is only checked:
    the sample times are handed to `solve` explicitly. ``integrator`` configures the Rust
    kernel and is ignored here (its contents are not checked).
    """
    try:
        scene = json.loads(scene_json)
    except json.JSONDecodeError as error:
        raise ValueError(f"scene is not valid JSON: {error}") from None
    scene = _block(scene, "", {"vesicle", "flow", "initial"}, _TOP_FIELDS)
    for key in ("name", "description"):
        if key in scene and not isinstance(scene[key], str):
            raise ValueError(f"scene field {key} must be a string")

    v = _block(
        scene["vesicle"],
        "vesicle",
        {"reduced_volume", "eta_in", "shape"},
        {"eta_mb", "shape_functions"},
    )
    for key in ("shape", "shape_functions"):
        if key in v and not isinstance(v[key], str):
            raise ValueError(f"scene field vesicle.{key} must be a string, got {v[key]!r}")
    vesicle = Vesicle(
        reduced_volume=_number(v, "reduced_volume", "vesicle"),
        eta_in=_number(v, "eta_in", "vesicle"),
        eta_mb=_number(v, "eta_mb", "vesicle") if "eta_mb" in v else 0.0,
        shape=v["shape"],
        shape_functions=v.get("shape_functions"),
    )

    f = _block(scene["flow"], "flow", {"mean", "amplitude", "frequency"})
    shear = Shear(*(_number(f, k, "flow") for k in ("mean", "amplitude", "frequency")))

    i = _block(scene["initial"], "initial", {"theta"}, {"alpha"})
    theta = _number(i, "theta", "initial")
    alpha = None
    if vesicle.shape == "deformable":
        if "alpha" not in i:
            raise ValueError("missing scene field initial.alpha (needed by the deformable model)")
        alpha = _number(i, "alpha", "initial")
    elif "alpha" in i:
        _number(i, "alpha", "initial")

    if "time" in scene:
        tb = _block(scene["time"], "time", set(), {"end", "samples"})
        for key in tb:
            _number(tb, key, "time")

    if "integrator" in scene and not isinstance(scene["integrator"], dict):
        raise ValueError("scene field integrator must be an object")

    model = Model.build(vesicle, shear)
    if alpha is not None and not models.in_domain(alpha, model.alpha_max):
        raise ValueError(
            f"scene field initial.alpha = {alpha!r} is outside (0, {model.alpha_max})"
        )
    return model, model.initial_state(alpha, theta)


def _sample_times(t_eval) -> np.ndarray:
    """t_eval as float64, checked: finite, strictly increasing, from t >= 0 to t > 0."""
    ts = np.asarray(t_eval, dtype=np.float64)
    if ts.ndim != 1 or ts.size == 0:
        raise ValueError("t_eval must be a non-empty list of times")
    if not np.all(np.isfinite(ts)) or ts[0] < 0.0 or ts[-1] <= 0.0:
        raise ValueError("t_eval must be finite, start at t >= 0 and end at t > 0")
    if np.any(np.diff(ts) <= 0.0):
        raise ValueError("t_eval must be strictly increasing")
    return ts


def _tolerance(value, name: str) -> float:
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        or not (math.isfinite(value) and value > 0.0)
    ):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def _check_samples(
    label: str, model: Model, ts: np.ndarray, ys: np.ndarray, note: str = ""
) -> None:
    """Raise if a sample is non-finite or (deformable) alpha is outside (0, alpha_max).

    ``ys`` has shape (state_size, len(ts)). Guards against solvers that report success
    after stepping out of the domain (SciPy's LSODA does, see TOOLCHAIN.md).
    """
    bad = ~np.all(np.isfinite(ys), axis=0)
    if model.kind == "deformable":
        bad |= ~((ys[0] > 0.0) & (ys[0] < model.alpha_max))
    if np.any(bad):
        k = int(np.argmax(bad))
        raise RuntimeError(
            f"{label} failed at t = {float(ts[k])!r} (first bad sample): the solution left "
            f"the model's domain (state {ys[:, k].tolist()}, need finite values"
            + (f" and 0 < alpha < {model.alpha_max})" if model.kind == "deformable" else ")")
            + note
        )


def _exit_note(rhs_exit) -> str:
    if rhs_exit is None:
        return ""
    t, alpha = rhs_exit
    return f"; the right-hand side was first asked for alpha = {alpha!r} at t = {t!r}"


# --------------------------------------------------------------------------------------
# SciPy
# --------------------------------------------------------------------------------------


class _StepMonitor:
    """A solve_ivp event that never fires, used to count accepted steps.

    solve_ivp evaluates every event once at t0 and once after each accepted step (root
    finding calls only the events that changed sign), so ``calls - 1`` is the number of
    accepted steps and ``t`` is the time of the last accepted step.
    """

    terminal = False
    direction = 0.0

    def __init__(self):
        self.calls = 0
        self.t = 0.0

    def __call__(self, t, y):
        self.calls += 1
        self.t = float(t)
        return 1.0


def _sphere_event(t, y):
    """alpha -> 0: the vesicle becomes a sphere, where B ~ 1/alpha and theta is undefined."""
    return y[0]


_sphere_event.terminal = True
_sphere_event.direction = -1.0


def _wall_event(alpha_max: float):
    """Event alpha -> alpha_max: the shape reaches the wall (the fold of the family)."""

    def wall(t, y):
        return alpha_max - y[0]

    wall.terminal = True
    wall.direction = -1.0
    return wall


def _solve_scipy(model, y0, solver, rtol, atol, ts):
    """Integrate with ``scipy.integrate.solve_ivp``; analytic Jacobian for Radau and LSODA."""
    from scipy.integrate import solve_ivp

    label = f"scipy {solver}"
    rhs = NumpyRhs(model)
    monitor = _StepMonitor()
    events = [monitor]
    if model.kind == "deformable":
        events += [_sphere_event, _wall_event(model.alpha_max)]
    options = {}
    if solver in ("Radau", "LSODA"):
        options["jac"] = rhs.jac
    sol = solve_ivp(
        rhs.fun,
        (0.0, float(ts[-1])),
        y0,
        method=solver,
        t_eval=ts,
        dense_output=False,
        events=events,
        rtol=rtol,
        atol=atol,
        **options,
    )
    if sol.status == -1:
        raise RuntimeError(
            f"{label} failed at t = {monitor.t!r} (last accepted step): {sol.message}"
            + _exit_note(rhs.first_exit)
        )
    if sol.status == 1:
        for k, why in (
            (1, "alpha reached 0 (the vesicle became a sphere, where the model is singular)"),
            (2, f"alpha reached alpha_max = {model.alpha_max}"),
        ):
            if len(sol.t_events[k]):
                raise RuntimeError(
                    f"{label} failed at t = {float(sol.t_events[k][0])!r}: {why}"
                    + _exit_note(rhs.first_exit)
                )
        raise RuntimeError(f"{label} stopped early at t = {monitor.t!r}: {sol.message}")
    if sol.t.shape != ts.shape:
        raise RuntimeError(
            f"{label} failed at t = {monitor.t!r}: returned {sol.t.size} of "
            f"{ts.size} samples ({sol.message})"
        )
    _check_samples(label, model, sol.t, sol.y, _exit_note(rhs.first_exit))
    stats = {"nfev": int(sol.nfev), "steps": monitor.calls - 1, "rejected": None}
    return sol.t, sol.y, stats


# --------------------------------------------------------------------------------------
# diffrax
# --------------------------------------------------------------------------------------

#: Compiled diffrax solves by (vector field, solver, number of samples, max_steps).
_DIFFRAX_COMPILED: dict = {}


def _diffrax_solver(name: str):
    import diffrax

    return {"Tsit5": diffrax.Tsit5, "Dopri8": diffrax.Dopri8, "Kvaerno5": diffrax.Kvaerno5}[name]()


def _diffrax_evaluations_per_step(solver) -> tuple[int, int] | None:
    """(evaluations per step attempt, fixed evaluations) of an explicit RK solver, else None.

    diffrax evaluates every stage once per attempt (accepted or rejected) and reuses the
    first stage of an FSAL tableau, after a rejected step too; dense output for SaveAt(ts)
    costs nothing. A counting ``io_callback`` on diffrax 0.7.2 gives exactly
    ``attempts * (stages - fsal) + fsal`` for Tsit5 and Dopri8, with dt0 chosen or given
    (the initial step selection adds no separate count there). An implicit solver's count
    depends on its Newton iterations, which diffrax does not report: None.
    """
    import diffrax

    if not isinstance(solver, diffrax.AbstractERK):
        return None
    stages = len(solver.tableau.c) + 1
    fsal = int(bool(solver.tableau.fsal))
    return stages - fsal, fsal


def _compiled_diffrax(field: str, solver_name: str, samples: int, max_steps: int):
    """The jitted solve of one (vector field, solver, sample count), compiled once.

    ``field`` is `models.Model.field`. Model parameters, initial state, sample times and
    tolerances are arguments, so the compiled loop is reused by every scene of the same
    field and sample count.
    """
    key = (field, solver_name, samples, max_steps)
    if key not in _DIFFRAX_COMPILED:
        import diffrax
        import jax
        import jax.numpy as jnp

        from . import jax_models

        term = diffrax.ODETerm(jax_models.VECTOR_FIELDS[field])
        solver = _diffrax_solver(solver_name)

        def run(y0, ts, args, rtol, atol):
            # SaveAt(t1=True) adds one slot for the final time; on failure diffrax writes the
            # time reached right after the last sample saved (the rest stays inf).
            # dtmin (an error, not a clip) stops a solve that shrinks its step to nothing,
            # as one running into alpha = 0 does, instead of spinning to max_steps.
            controller = diffrax.PIDController(
                rtol=rtol,
                atol=atol,
                dtmin=DIFFRAX_DTMIN * jnp.maximum(1.0, ts[-1]),
                force_dtmin=False,
            )
            sol = diffrax.diffeqsolve(
                term,
                solver,
                t0=0.0,
                t1=ts[-1],
                dt0=None,
                y0=y0,
                args=args,
                saveat=diffrax.SaveAt(ts=ts, t1=True),
                stepsize_controller=controller,
                max_steps=max_steps,
                throw=False,
            )
            return (
                sol.ts,
                sol.ys,
                sol.result,
                sol.stats["num_steps"],
                sol.stats["num_accepted_steps"],
                sol.stats["num_rejected_steps"],
            )

        _DIFFRAX_COMPILED[key] = (jax.jit(run), _diffrax_evaluations_per_step(solver))
    return _DIFFRAX_COMPILED[key]


def _solve_diffrax(model, y0, solver, rtol, atol, ts):
    """Integrate with diffrax (float64, PIDController, SaveAt(ts)); compiled once per key."""
    # jax_models switches JAX to float64; that must happen before diffrax, or anything
    # else, creates a JAX array, so it is imported first.
    from . import jax_models  # noqa: F401, I001
    import diffrax
    import jax.numpy as jnp

    label = f"diffrax {solver}"
    run, evaluations = _compiled_diffrax(model.field, solver, ts.size, DIFFRAX_MAX_STEPS)
    out_ts, out_ys, result, attempts, accepted, rejected = run(
        jnp.asarray(y0),
        jnp.asarray(ts),
        jnp.asarray(model.parameters),
        jnp.asarray(rtol),
        jnp.asarray(atol),
    )
    out_ts, out_ys = np.asarray(out_ts), np.asarray(out_ys).T  # (state, samples + 1)
    if out_ys.dtype != np.float64:  # someone made a JAX array before jax_enable_x64
        raise RuntimeError(
            f"{label} computed in {out_ys.dtype}, not float64: import "
            "vesicle_ref.jax_models before creating any JAX array"
        )
    if not bool(result == diffrax.RESULTS.successful):
        t_reached = float(out_ts[np.isfinite(out_ts)][-1])
        raise RuntimeError(
            f"{label} failed at t = {t_reached!r} after {int(accepted)} accepted and "
            f"{int(rejected)} rejected steps: {diffrax.RESULTS[result]}"
        )
    _check_samples(label, model, ts, out_ys[:, :-1])
    nfev = None
    if evaluations is not None:
        nfev = int(attempts) * evaluations[0] + evaluations[1]
    stats = {"nfev": nfev, "steps": int(accepted), "rejected": int(rejected)}
    return ts, out_ys[:, :-1], stats


# --------------------------------------------------------------------------------------
# Entry point
# --------------------------------------------------------------------------------------

_LIBRARIES = {"scipy": (SCIPY_SOLVERS, _solve_scipy), "diffrax": (DIFFRAX_SOLVERS, _solve_diffrax)}


def solve(
    scene_json: str, library: str, solver: str, rtol: float, atol: float, t_eval: list[float]
) -> dict:
    """Integrate a scene from t = 0 and sample it at ``t_eval``.

    ``library`` is "scipy" (solvers DOP853, Radau, LSODA; `scipy.integrate.solve_ivp`) or
    "diffrax" (Tsit5, Dopri8, Kvaerno5; PIDController(rtol, atol)). Returns::

        {"t": [...], "alpha": [...], "theta": [...],
         "stats": {"nfev": int | None, "steps": int, "rejected": int | None},
         "library": str, "solver": str, "versions": versions()}

    ``theta`` is unwrapped, in radians; for the rigid and Jeffery models ``alpha`` repeats
    the frozen alpha_0. ``steps`` counts accepted steps; SciPy does not report rejected
    steps and diffrax does not report the evaluations of an implicit solver (None).

    Raises ValueError for a bad scene or argument, RuntimeError (naming the library, the
    solver, the time and the reason) when the solve fails or leaves 0 < alpha < alpha_max.
    """
    if library not in _LIBRARIES:
        raise ValueError(f"library must be one of {', '.join(_LIBRARIES)}, got {library!r}")
    solvers, integrate = _LIBRARIES[library]
    if solver not in solvers:
        raise ValueError(f"{library} solver must be one of {', '.join(solvers)}, got {solver!r}")
    model, y0 = parse_scene(scene_json)
    rtol, atol = _tolerance(rtol, "rtol"), _tolerance(atol, "atol")
    ts = _sample_times(t_eval)

    t, ys, stats = integrate(model, y0, solver, rtol, atol, ts)
    if model.kind == "deformable":
        alpha, theta = ys[0].tolist(), ys[1].tolist()
    else:
        alpha, theta = [model.fixed_alpha] * ts.size, ys[0].tolist()
    return {
        "t": np.asarray(t, dtype=np.float64).tolist(),
        "alpha": alpha,
        "theta": theta,
        "stats": stats,
        "library": library,
        "solver": solver,
        "versions": versions(),
    }
