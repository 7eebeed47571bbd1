"""diffrax reference for one path of the fixed-shape SDE, driven by given Brownian increments.

The Rust kernel's SDE integrators (src/integrate/sde/) are cross-checked path by path: the
Rust side draws the Brownian increments dW_k ~ N(0, dt) from its own generator, integrates
them, and hands the SAME increments here, where diffrax integrates them with its `Euler`
(= Euler-Maruyama) or `Heun` (= stochastic Heun for additive noise) solver. The equation
(MODEL.md "Thermal noise"; rigid and Jeffery models only, state theta):

    d theta = v(theta, t) dt + sqrt(2 D) dW,   v = gamma(t)/2 (-1 + B cos 2 theta),
    gamma(t) = gamma_m + gamma_0 sin(2 pi f t)

The drift is `jax_models.fixed_shape_vector_field` with B from `models.Model.build`, i.e.
the Python reference's own formulas, not the Rust kernel's. In diffrax the SDE is
``MultiTerm(ODETerm(v), ControlTerm(g, W))``: a `ControlTerm` step adds ``g(t, y) . dW``
with ``dW = W.evaluate(t_k, t_{k+1})``, so g = sqrt(2 D) and W is the Brownian path itself
(not sqrt(2 D) W). The noise is additive, so Ito (Euler) and Stratonovich (Heun) agree.

Steps: one per increment, on the grid t_k = t0 + k dt (computed from k, as the Rust kernel's
a + k h between stops), imposed with ``StepTo(ts=grid)``. ``ConstantStepSize`` with
``dt0 = dt`` makes the same grid up to ulps when t0 = 0, but it takes
ceil((t1 - t0)/nextafter(dt)) steps, one too many for e.g. t0 = 0.5, n = 2, dt = 1e-3 (t1 - t0
rounds up), so it cannot promise one step per increment. The path `GivenIncrements`
returns increment k exactly for the step [t_k, t_k+1] and the interpolated cumulative sum
for any other interval.
"""

from __future__ import annotations

import json
import math

import numpy as np

from . import models
from .solve import parse_scene, versions

#: diffrax solvers `solve_sde_path` takes, by name.
SDE_SOLVERS = ("Euler", "Heun")

#: Compiled solves by (solver, number of steps).
_COMPILED: dict = {}


def _finite(value, name: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    """A finite number (not a bool) as float, else ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if positive and not value > 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    if nonnegative and not value >= 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return float(value)


def _fixed_shape_model(scene_json: str) -> tuple[models.Model, float]:
    """The rigid or Jeffery model of a scene and its initial theta.

    A ``noise`` block of the scene (read by the Rust kernel's `vesicle distribution`) is
    accepted and ignored: the diffusion constant is an explicit argument here.
    """
    try:
        scene = json.loads(scene_json)
    except json.JSONDecodeError as error:
        raise ValueError(f"scene is not valid JSON: {error}") from None
    if isinstance(scene, dict) and "noise" in scene:
        if not isinstance(scene["noise"], dict):
            raise ValueError("scene field noise must be an object")
        scene = {k: v for k, v in scene.items() if k != "noise"}
    model, y0 = parse_scene(json.dumps(scene))
    if model.kind not in ("rigid", "jeffery"):
        raise ValueError(
            f"scene field vesicle.shape = {model.kind!r}: the SDE reference takes only the "
            "fixed-shape models rigid and jeffery (MODEL.md, Thermal noise)"
        )
    return model, float(y0[0])


def _compiled(solver_name: str, n: int):
    """The jitted diffrax solve of n steps with one solver, compiled once per (solver, n)."""
    key = (solver_name, n)
    if key not in _COMPILED:
        # jax_models switches JAX to float64 before any array is made (see solve.py).
        from . import jax_models  # noqa: I001
        import diffrax
        import jax
        import jax.numpy as jnp

        class GivenIncrements(diffrax.AbstractPath):
            """Brownian path through given increments dws[k] on the grid t0 + k dt.

            ``evaluate(s, u)`` is dws[k] exactly when [s, u] is grid step k (up to ulps),
            else W(u) - W(s) with W the piecewise-linear interpolation of the cumulative
            sums (W(t0) = 0); ``evaluate(s)`` is W(s).
            """

            t0: jax.Array
            t1: jax.Array
            dt: jax.Array
            dws: jax.Array
            ws: jax.Array
            grid: jax.Array

            def __init__(self, t0, dt, dws):
                self.t0 = t0
                self.grid = t0 + dt * jnp.arange(dws.size + 1)
                self.t1 = self.grid[-1]
                self.dt = dt
                self.dws = dws
                self.ws = jnp.concatenate([jnp.zeros(1), jnp.cumsum(dws)])

            def _w(self, t):
                return jnp.interp(t, self.grid, self.ws)

            def evaluate(self, t0, t1=None, left=True):
                del left
                if t1 is None:
                    return self._w(t0)
                k0 = jnp.round((t0 - self.t0) / self.dt).astype(jnp.int32)
                k1 = jnp.round((t1 - self.t0) / self.dt).astype(jnp.int32)
                one_step = (
                    (k1 == k0 + 1)
                    & (k0 >= 0)
                    & (k0 < self.dws.size)
                    & (jnp.abs(t0 - self.grid[k0]) <= 1e-6 * self.dt)
                    & (jnp.abs(t1 - self.grid[k1]) <= 1e-6 * self.dt)
                )
                exact = self.dws[jnp.clip(k0, 0, self.dws.size - 1)]
                return jnp.where(one_step, exact, self._w(t1) - self._w(t0))

        solver = {"Euler": diffrax.Euler, "Heun": diffrax.Heun}[solver_name]()

        def run(theta0, t0, dt, dws, parameters, sigma):
            path = GivenIncrements(t0, dt, dws)
            terms = diffrax.MultiTerm(
                diffrax.ODETerm(jax_models.fixed_shape_vector_field),
                diffrax.ControlTerm(lambda t, y, args: jnp.full((1,), sigma), path),
            )
            sol = diffrax.diffeqsolve(
                terms,
                solver,
                t0=path.grid[0],
                t1=path.grid[-1],
                dt0=None,
                y0=jnp.stack([theta0]),
                args=parameters,
                saveat=diffrax.SaveAt(t0=True, steps=True),
                stepsize_controller=diffrax.StepTo(ts=path.grid),
                max_steps=n,
                throw=False,
            )
            return sol.ts, sol.ys[:, 0], sol.result, sol.stats["num_steps"]

        _COMPILED[key] = jax.jit(run)
    return _COMPILED[key]


def solve_sde_path(
    scene_json: str,
    solver: str,
    dt: float,
    increments: list[float],
    t0: float,
    diffusion: float,
) -> dict:
    """Integrate d theta = v dt + sqrt(2 D) dW with diffrax on given Brownian increments.

    ``scene_json``: a rigid or Jeffery scene (vesicle, flow, initial.theta as in
    `solve.parse_scene`). ``solver``: "Euler" or "Heun". ``increments[k]`` is the Brownian
    increment W(t0 + (k+1) dt) - W(t0 + k dt) (~ N(0, dt), not multiplied by sqrt(2 D)).
    ``diffusion`` is D >= 0. One step of ``dt`` per increment, from ``t0``. Returns::

        {"t": [t0, t0 + dt, ...], "theta": [theta_0, theta_1, ...],   (n + 1 values each)
         "steps": n, "solver": str, "sigma": sqrt(2 D), "b": B, "versions": versions()}

    Raises ValueError naming the field for bad input, RuntimeError when diffrax fails,
    takes another number of steps than increments, or returns a non-finite value.
    """
    if solver not in SDE_SOLVERS:
        raise ValueError(f"solver must be one of {', '.join(SDE_SOLVERS)}, got {solver!r}")
    dt = _finite(dt, "dt", positive=True)
    t0 = _finite(t0, "t0")
    diffusion = _finite(diffusion, "diffusion", nonnegative=True)
    if not isinstance(increments, (list, tuple)) or len(increments) == 0:
        raise ValueError("increments must be a non-empty list of numbers")
    for k, dw in enumerate(increments):
        _finite(dw, f"increments[{k}]")
    model, theta0 = _fixed_shape_model(scene_json)
    n = len(increments)
    sigma = math.sqrt(2.0 * diffusion)

    import diffrax
    import jax.numpy as jnp

    run = _compiled(solver, n)
    ts, ys, result, steps = run(
        jnp.asarray(theta0),
        jnp.asarray(t0),
        jnp.asarray(dt),
        jnp.asarray(np.asarray(increments, dtype=np.float64)),
        jnp.asarray(model.parameters),
        jnp.asarray(sigma),
    )
    label = f"diffrax {solver}"
    ts, ys = np.asarray(ts), np.asarray(ys)
    if ys.dtype != np.float64:
        raise RuntimeError(f"{label} computed in {ys.dtype}, not float64")
    if not bool(result == diffrax.RESULTS.successful):
        raise RuntimeError(f"{label} failed: {diffrax.RESULTS[result]}")
    if int(steps) != n:
        raise RuntimeError(f"{label} took {int(steps)} steps for {n} increments (dt = {dt!r})")
    if not np.all(np.isfinite(ys)):
        k = int(np.argmax(~np.isfinite(ys)))
        raise RuntimeError(f"{label} returned a non-finite theta at t = {float(ts[k])!r}")
    return {
        "t": ts.tolist(),
        "theta": ys.tolist(),
        "steps": n,
        "solver": solver,
        "sigma": sigma,
        "b": float(model.parameters[0]),
        "versions": versions(),
    }
