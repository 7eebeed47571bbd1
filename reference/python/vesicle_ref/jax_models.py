"""The KS vector fields in JAX (float64), in diffrax's ``f(t, y, args)`` form.

The formulas are the ones in `models` (called with ``xp=jax.numpy``), so the SciPy and
diffrax references integrate the same expressions. ``args`` is `models.Model.parameters`,
a traced array, so one compiled solve serves every scene of a model kind.

Importing this module turns on JAX's float64 mode (``jax_enable_x64``); it has to happen
before any JAX array is created, otherwise JAX silently computes in float32.
"""

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402  (after the x64 switch, on purpose)

from . import models  # noqa: E402


def _guarded(rates, t, y, args, alpha_max):
    """[d alpha/dt, d theta/dt] of ``rates``; NaN outside 0 < alpha < alpha_max.

    The NaN makes diffrax reject the step (it treats a NaN error estimate as infinite) and
    shrink it, rather than continue with a meaningless state; a trajectory that really
    leaves the domain then ends in a failed solve that `solve` reports. The formulas are
    evaluated at a safe alpha where the state is out of the domain so that neither value
    nor derivative produces a NaN that JAX would propagate through ``where``.
    """
    alpha, theta = y[0], y[1]
    inside = (alpha > 0.0) & (alpha < alpha_max)
    safe_alpha = jnp.where(inside, alpha, 0.5 * alpha_max)
    rates = jnp.stack(rates(t, safe_alpha, theta, args, jnp))
    return jnp.where(inside, rates, jnp.nan)


def deformable_vector_field(t, y, args):
    """The deformable model with the V* = 0.9 fit functions (`models.deformable_rates`)."""
    return _guarded(models.deformable_rates, t, y, args, models.ALPHA_MAX)


def ellipsoid_vector_field(t, y, args):
    """The deformable model with ellipsoid shape functions (`models.ellipsoid_rates`).

    The Chebyshev tables travel in ``args`` (alpha_max at index `models.TABLE_OFFSET`), so
    one compiled solve serves every reduced volume.
    """
    return _guarded(models.ellipsoid_rates, t, y, args, args[models.TABLE_OFFSET])


def fixed_shape_vector_field(t, y, args):
    """[d theta/dt] of the rigid and Jeffery models (a constant B in ``args``)."""
    return jnp.stack([models.fixed_shape_rate(t, y[0], args, jnp)])


#: Vector field by `models.Model.field` (rigid and jeffery differ only in their B).
VECTOR_FIELDS = {
    "deformable": deformable_vector_field,
    "deformable-ellipsoid": ellipsoid_vector_field,
    "rigid": fixed_shape_vector_field,
    "jeffery": fixed_shape_vector_field,
}
