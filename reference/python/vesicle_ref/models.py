"""The generalized Keller-Skalak (KS) models of a fluid vesicle in shear flow, in float64.

This is the independent reference for the Rust kernel; `/work/shared/MODEL.md` (the
project's MODEL.md) is the specification. Reduced units: time in units of the shape
relaxation time, so the shear rate and frequency below are the paper's gamma* and f*.

State and equations (Noguchi 2010, Eqs. (thetb), (KS-B) and (ald), with MODEL.md's two
corrections: the sign of the fit S and c = A0 / V*):

    d theta/dt = gamma(t)/2 * (-1 + B(alpha) cos 2 theta)
    d alpha/dt = (1 - (alpha/alpha_max)^2) * (c S(alpha) + gamma(t) A1 sin 2 theta)
    gamma(t)   = gamma_m + gamma_0 sin(2 pi f t)

B = f0 (f1 + 1/(f1 (1 + f2 (eta_in - 1) + f2 f3 eta_mb))), A1 = 30/(32 + 23 eta_in + 16 eta_mb)
and c = 45/(8 pi (32 + 23 eta_in + 16 eta_mb) V*) (MODEL.md "Equations").

Three models share these formulas:

- ``deformable``: state ``[alpha, theta]``, both equations.
- ``rigid``: state ``[theta]``; the shape is frozen at the rest shape alpha_0 (the zero of
  S), so B = B(alpha_0; eta_in) is a constant.
- ``jeffery``: state ``[theta]``; Jeffery's solid ellipsoid, the limit eta_in -> infinity
  of the rigid model: B = f0(alpha_0) f1(alpha_0).

Two sources of the shape functions S(alpha), f2(alpha), f3(alpha) and alpha_max
(``vesicle.shape_functions``, as in the Rust kernel):

- ``paper-fit``: the paper's fits for V* = 0.9 (below); eta_mb must be 0 (they have no f3).
  The default when V* == 0.9 and eta_mb == 0.
- ``ellipsoid``: computed from the ellipsoid family of any V* in [0.6, 0.99] and
  interpolated (`geometry.ShapeTables`); the default otherwise. The deformable model's
  parameter vector then carries the table (`geometry.table_values` reads it), so its
  formulas stay plain arithmetic in ``xp`` and one compiled diffrax solve serves every V*.

Every formula takes an array namespace ``xp`` (``numpy`` by default, ``math`` for fast
scalar evaluation, ``jax.numpy`` in `jax_models`), so the three models are written once and
the SciPy and diffrax references integrate the same expressions.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from . import geometry

#: Largest Taylor deformation of the V* = 0.9 fit; S(alpha) diverges there.
ALPHA_MAX = 0.356
#: The reduced volume the paper's fit functions describe.
PAPER_FIT_REDUCED_VOLUME = 0.9
#: The three model kinds, in the order `vesicle.shape` names them.
MODEL_KINDS = ("deformable", "rigid", "jeffery")
#: The sources of S, f2, f3 that `vesicle.shape_functions` names.
SHAPE_FUNCTIONS = ("paper-fit", "ellipsoid")
#: Index of the table vector (`geometry.ShapeTables.vector`) in the parameters of the
#: deformable model with ellipsoid shape functions (after eta_in, c, A1, flow, eta_mb).
TABLE_OFFSET = 7


# --------------------------------------------------------------------------------------
# Shape functions of the V* = 0.9 fit (MODEL.md "Equations").
# --------------------------------------------------------------------------------------


def restoring_force(alpha, xp=np):
    """Bending restoring force S(alpha) = -(1/kappa) dF/d alpha of the V* = 0.9 fit.

        S = 30 alpha - 820 alpha^5 - 1.7 / sqrt(alpha_max - alpha) + 1.7 / sqrt(alpha_max)

    The paper prints this as +(1/kappa) dF/d alpha; MODEL.md correction 1 explains why it
    is the restoring force (with this sign every start relaxes to alpha_0 = 0.32483).
    """
    return (
        30.0 * alpha
        - 820.0 * alpha**5
        - 1.7 / xp.sqrt(ALPHA_MAX - alpha)
        + 1.7 / math.sqrt(ALPHA_MAX)
    )


def restoring_force_derivative(alpha):
    """dS/d alpha = 30 - 4100 alpha^4 - 0.85 (alpha_max - alpha)^(-3/2)."""
    return 30.0 - 4100.0 * alpha**4 - 0.85 / (ALPHA_MAX - alpha) ** 1.5


def f0(alpha):
    """f0 = 2 / (a1/a2 + a2/a1) = (1 - alpha^2) / (1 + alpha^2)."""
    return (1.0 - alpha**2) / (1.0 + alpha**2)


def f0_derivative(alpha):
    """df0/d alpha = -4 alpha / (1 + alpha^2)^2."""
    return -4.0 * alpha / (1.0 + alpha**2) ** 2


def f1(alpha):
    """f1 = (a1/a2 - a2/a1) / 2 = 2 alpha / (1 - alpha^2)."""
    return 2.0 * alpha / (1.0 - alpha**2)


def f1_derivative(alpha):
    """df1/d alpha = 2 (1 + alpha^2) / (1 - alpha^2)^2."""
    return 2.0 * (1.0 + alpha**2) / (1.0 - alpha**2) ** 2


def f2(alpha, xp=np):
    """Fit of f2 = g (alpha_1^2 + alpha_2^2) / 2 for V* = 0.9.

    f2 = 0.3185 + 0.6 alpha^2 + 14 alpha^6 + exp(124 (alpha - 0.39))
    """
    return 0.3185 + 0.6 * alpha**2 + 14.0 * alpha**6 + xp.exp(124.0 * (alpha - 0.39))


def f2_derivative(alpha, xp=np):
    """df2/d alpha = 1.2 alpha + 84 alpha^5 + 124 exp(124 (alpha - 0.39))."""
    return 1.2 * alpha + 84.0 * alpha**5 + 124.0 * xp.exp(124.0 * (alpha - 0.39))


def ks_factor(alpha, d):
    """The KS factor B of Eq. (KS-B) given its viscous denominator D:

        B = f0 (f1 + 1 / (f1 D)),   D = 1 + f2 (eta_in - 1) + f2 f3 eta_mb.

    B > 1 gives a tank-treading fixed point theta = arccos(1/B) / 2; B < 1 tumbling.
    """
    fo, fi = f0(alpha), f1(alpha)
    return fo * (fi + 1.0 / (fi * d))


def ks_factor_derivative(alpha, d, dd):
    """dB/d alpha of `ks_factor` given D and dD/d alpha, by the product and quotient rules.

    With q = 1 / (f1 D):  dB/d alpha = f0' (f1 + q) + f0 (f1' - q^2 (f1' D + f1 D')).
    """
    fo, fi = f0(alpha), f1(alpha)
    q = 1.0 / (fi * d)
    dfi = f1_derivative(alpha)
    return f0_derivative(alpha) * (fi + q) + fo * (dfi - q**2 * (dfi * d + fi * dd))


def viscous_denominator(f2_value, f3_value, eta_in, eta_mb):
    """D = 1 + f2 (eta_in - 1) + f2 f3 eta_mb of Eq. (KS-B)."""
    return 1.0 + f2_value * (eta_in - 1.0) + f2_value * f3_value * eta_mb


def viscous_denominator_derivative(f2_value, df2, f3_value, df3, eta_in, eta_mb):
    """dD/d alpha = f2' (eta_in - 1) + (f2' f3 + f2 f3') eta_mb."""
    return df2 * (eta_in - 1.0) + (df2 * f3_value + f2_value * df3) * eta_mb


def tank_treading_factor(alpha, eta_in, xp=np):
    """B of the V* = 0.9 fit, at eta_mb* = 0 (the fits have no f3):

        B = f0 (f1 + 1 / (f1 (1 + f2 (eta_in - 1))))
    """
    return ks_factor(alpha, 1.0 + f2(alpha, xp) * (eta_in - 1.0))


def tank_treading_factor_derivative(alpha, eta_in, xp=np):
    """dB/d alpha of `tank_treading_factor`: `ks_factor_derivative` with D' = f2' (eta_in - 1)."""
    d = 1.0 + f2(alpha, xp) * (eta_in - 1.0)
    return ks_factor_derivative(alpha, d, f2_derivative(alpha, xp) * (eta_in - 1.0))


def jeffery_factor(alpha):
    """Jeffery's B of a solid ellipsoid, the eta_in -> infinity limit: B = f0 f1."""
    return f0(alpha) * f1(alpha)


def relaxation_coefficient(eta_in, eta_mb, reduced_volume):
    """Coefficient c = A0 / V* of the restoring force in the shape equation (ald).

        c = 45 / (8 pi (32 + 23 eta_in + 16 eta_mb) V*)

    MODEL.md correction 2: the paper's A0 is read as 45 / (8 pi (...)); of the three
    readings this one puts the Sec. IV saddle-node closest to the paper's f = 0.11.
    """
    return 45.0 / (8.0 * math.pi * (32.0 + 23.0 * eta_in + 16.0 * eta_mb) * reduced_volume)


def shear_coefficient(eta_in, eta_mb):
    """Coefficient A1 = 30 / (32 + 23 eta_in + 16 eta_mb) of the shear term in Eq. (ald)."""
    return 30.0 / (32.0 + 23.0 * eta_in + 16.0 * eta_mb)


def wall_factor(alpha, alpha_max):
    """Factor W = 1 - (alpha/alpha_max)^2 of Eq. (ald), which stops alpha at alpha_max."""
    return 1.0 - (alpha / alpha_max) ** 2


@functools.lru_cache(maxsize=None)
def rest_shape():
    """Rest shape alpha_0: the zero of S, found by Brent's method on (1e-6, alpha_max).

    The bracket is (1e-6, alpha_max (1 - 1e-12)): S > 0 just above the sphere and
    S -> -infinity at the wall. Gives alpha_0 = 0.32483 (MODEL.md check).
    """
    return brentq(
        restoring_force,
        1e-6,
        ALPHA_MAX * (1.0 - 1e-12),
        xtol=1e-15,
        rtol=4.0 * np.finfo(float).eps,
    )


# --------------------------------------------------------------------------------------
# Right-hand sides, shared by the three models and by NumPy, math and JAX.
# --------------------------------------------------------------------------------------


def shear_rate(t, mean, amplitude, frequency, xp=np):
    """Reduced shear rate gamma(t) = gamma_m + gamma_0 sin(2 pi f t)."""
    return mean + amplitude * xp.sin(2.0 * math.pi * frequency * t)


def theta_rate(theta, b, gamma, xp=np):
    """Eq. (thetb): d theta/dt = gamma/2 (-1 + B cos 2 theta)."""
    return 0.5 * gamma * (-1.0 + b * xp.cos(2.0 * theta))


def alpha_rate(alpha, theta, gamma, s, c, a1, alpha_max, xp=np):
    """Eq. (ald) given S = S(alpha):

        d alpha/dt = (1 - (alpha/alpha_max)^2) (c S + gamma A1 sin 2 theta)
    """
    return wall_factor(alpha, alpha_max) * (c * s + gamma * a1 * xp.sin(2.0 * theta))


def rates_jacobian(alpha, theta, gamma, s, ds, b, db, c, a1, alpha_max, xp=np):
    """Jacobian [[d alpha'/d alpha, d alpha'/d theta], [d theta'/d alpha, d theta'/d theta]]
    of Eqs. (ald) and (thetb), given S, S' = dS/d alpha, B and B' = dB/d alpha at alpha:

    d alpha'/d alpha = W' (c S + gamma A1 sin 2 theta) + W c S',   W' = -2 alpha / alpha_max^2
    d alpha'/d theta = 2 W gamma A1 cos 2 theta
    d theta'/d alpha = gamma/2 B' cos 2 theta
    d theta'/d theta = -gamma B sin 2 theta
    """
    sin2, cos2 = xp.sin(2.0 * theta), xp.cos(2.0 * theta)
    w = wall_factor(alpha, alpha_max)
    dw = -2.0 * alpha / alpha_max**2
    return (
        (dw * (c * s + gamma * a1 * sin2) + w * c * ds, 2.0 * w * gamma * a1 * cos2),
        (0.5 * gamma * db * cos2, -gamma * b * sin2),
    )


def deformable_rates(t, alpha, theta, p, xp=np):
    """(d alpha/dt, d theta/dt) of the deformable model with the V* = 0.9 fit functions.

    ``p = (eta_in, c, A1, gamma_m, gamma_0, f)``, the vector `Model.parameters` builds.
    Valid only for 0 < alpha < alpha_max; the callers check the domain.
    """
    eta_in, c, a1, mean, amplitude, frequency = p
    gamma = shear_rate(t, mean, amplitude, frequency, xp)
    b = tank_treading_factor(alpha, eta_in, xp)
    s = restoring_force(alpha, xp)
    return alpha_rate(alpha, theta, gamma, s, c, a1, ALPHA_MAX, xp), theta_rate(theta, b, gamma, xp)


def deformable_jacobian(t, alpha, theta, p, xp=np):
    """`rates_jacobian` of `deformable_rates` (the V* = 0.9 fits)."""
    eta_in, c, a1, mean, amplitude, frequency = p
    gamma = shear_rate(t, mean, amplitude, frequency, xp)
    return rates_jacobian(
        alpha,
        theta,
        gamma,
        restoring_force(alpha, xp),
        restoring_force_derivative(alpha),
        tank_treading_factor(alpha, eta_in, xp),
        tank_treading_factor_derivative(alpha, eta_in, xp),
        c,
        a1,
        ALPHA_MAX,
        xp,
    )


def ellipsoid_rates(t, alpha, theta, p, xp=np):
    """(d alpha/dt, d theta/dt) of the deformable model with ellipsoid shape functions.

    ``p = (eta_in, c, A1, gamma_m, gamma_0, f, eta_mb, *table)``: the table vector
    (`geometry.ShapeTables.vector`, alpha_max first) from index TABLE_OFFSET on.
    """
    eta_in, c, a1, mean, amplitude, frequency, eta_mb = p[:TABLE_OFFSET]
    table = p[TABLE_OFFSET:]
    gamma = shear_rate(t, mean, amplitude, frequency, xp)
    s, f2_value, f3_value = geometry.table_values(alpha, table, xp)
    b = ks_factor(alpha, viscous_denominator(f2_value, f3_value, eta_in, eta_mb))
    return (
        alpha_rate(alpha, theta, gamma, s, c, a1, table[0], xp),
        theta_rate(theta, b, gamma, xp),
    )


def ellipsoid_jacobian(t, alpha, theta, p, xp=np):
    """`rates_jacobian` of `ellipsoid_rates` (table slopes from `geometry`)."""
    eta_in, c, a1, mean, amplitude, frequency, eta_mb = p[:TABLE_OFFSET]
    table = p[TABLE_OFFSET:]
    gamma = shear_rate(t, mean, amplitude, frequency, xp)
    s, ds, f2_value, df2, f3_value, df3 = geometry.table_values_and_slopes(alpha, table, xp)
    d = viscous_denominator(f2_value, f3_value, eta_in, eta_mb)
    dd = viscous_denominator_derivative(f2_value, df2, f3_value, df3, eta_in, eta_mb)
    return rates_jacobian(
        alpha, theta, gamma, s, ds, ks_factor(alpha, d), ks_factor_derivative(alpha, d, dd),
        c, a1, table[0], xp,
    )


def fixed_shape_rate(t, theta, p, xp=np):
    """d theta/dt of the rigid and Jeffery models (Eq. (thetb) with a constant B).

    ``p = (B, gamma_m, gamma_0, f)``, the vector `Model.parameters` builds.
    """
    b, mean, amplitude, frequency = p
    return theta_rate(theta, b, shear_rate(t, mean, amplitude, frequency, xp), xp)


def fixed_shape_jacobian(t, theta, p, xp=np):
    """d theta'/d theta = -gamma B sin 2 theta for a constant B."""
    b, mean, amplitude, frequency = p
    return -shear_rate(t, mean, amplitude, frequency, xp) * b * xp.sin(2.0 * theta)


# --------------------------------------------------------------------------------------
# Parameters and the model value.
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Vesicle:
    """Vesicle parameters: V*, eta_in* = eta_in/eta_0, eta_mb*, the model kind and the source
    of the shape functions.

    ``shape_functions`` None selects the default, as the Rust kernel does: "paper-fit" when
    V* == 0.9 and eta_mb == 0, else "ellipsoid"; after construction it holds the choice.
    "paper-fit" requires V* = 0.9 and eta_mb = 0 (the fits describe V* = 0.9 and have no f3).
    """

    reduced_volume: float
    eta_in: float
    eta_mb: float
    shape: str
    shape_functions: str | None = None

    def __post_init__(self):
        v, eta_mb = self.reduced_volume, self.eta_mb
        lo, hi = geometry.MIN_REDUCED_VOLUME, geometry.MAX_REDUCED_VOLUME
        if not (math.isfinite(v) and lo <= v <= hi):
            raise ValueError(f"vesicle.reduced_volume = {v!r} must be in [{lo}, {hi}]")
        if not (math.isfinite(self.eta_in) and self.eta_in > 0.0):
            raise ValueError(f"vesicle.eta_in = {self.eta_in!r} must be finite and > 0")
        if not (math.isfinite(eta_mb) and eta_mb >= 0.0):
            raise ValueError(f"vesicle.eta_mb = {eta_mb!r} must be finite and >= 0")
        if self.shape not in MODEL_KINDS:
            raise ValueError(
                f"vesicle.shape = {self.shape!r} is not one of {', '.join(MODEL_KINDS)}"
            )
        source = self.shape_functions
        if source is None:
            paper = v == PAPER_FIT_REDUCED_VOLUME and eta_mb == 0.0
            source = "paper-fit" if paper else "ellipsoid"
        if source not in SHAPE_FUNCTIONS:
            raise ValueError(
                f"vesicle.shape_functions = {source!r} is not one of {', '.join(SHAPE_FUNCTIONS)}"
            )
        if source == "paper-fit" and v != PAPER_FIT_REDUCED_VOLUME:
            raise ValueError(
                f"vesicle.reduced_volume = {v!r} must be {PAPER_FIT_REDUCED_VOLUME} with "
                "vesicle.shape_functions = paper-fit (the paper's fits describe V* = 0.9 only;"
                ' use "ellipsoid")'
            )
        if source == "paper-fit" and eta_mb != 0.0:
            raise ValueError(
                f"vesicle.eta_mb = {eta_mb!r} must be 0 with vesicle.shape_functions = "
                'paper-fit (the fits have no membrane-viscosity factor f3; use "ellipsoid")'
            )
        object.__setattr__(self, "shape_functions", source)


@dataclass(frozen=True)
class Shear:
    """Shear protocol gamma(t) = mean + amplitude sin(2 pi frequency t)."""

    mean: float
    amplitude: float
    frequency: float

    def __post_init__(self):
        for name in ("mean", "amplitude", "frequency"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"flow.{name} = {getattr(self, name)!r} must be finite")
        if self.frequency < 0.0:
            raise ValueError(f"flow.frequency = {self.frequency!r} must be >= 0")


@dataclass(frozen=True)
class Model:
    """One of the three models with its parameters fixed.

    `parameters` is the float64 vector the right-hand side takes (see `deformable_rates`,
    `ellipsoid_rates` and `fixed_shape_rate`); keeping parameters out of the function lets
    the diffrax reference compile once per vector field (`field`) and reuse it for every
    scene, whatever its V*.
    """

    kind: str
    parameters: np.ndarray
    #: alpha of the frozen shape (rigid, jeffery); None for the deformable model.
    fixed_alpha: float | None
    #: "paper-fit" or "ellipsoid" (`Vesicle.shape_functions`).
    shape_functions: str = "paper-fit"
    #: Upper end of the domain of alpha (the fold of the shape family).
    alpha_max: float = ALPHA_MAX

    @staticmethod
    def build(vesicle: Vesicle, shear: Shear) -> "Model":
        """The model `vesicle.shape` names, with c, A1 or the constant B worked out.

        Rigid: B = B(alpha_0) of the selected shape functions (with the f2 f3 eta_mb term);
        Jeffery: B = f0 f1 at alpha_0. The paper-fit path is the original one, unchanged.
        """
        flow = (shear.mean, shear.amplitude, shear.frequency)
        source = vesicle.shape_functions
        tables = geometry.shape_tables(vesicle.reduced_volume) if source == "ellipsoid" else None
        alpha_max = ALPHA_MAX if tables is None else tables.alpha_max
        if vesicle.shape == "deformable":
            c = relaxation_coefficient(vesicle.eta_in, vesicle.eta_mb, vesicle.reduced_volume)
            a1 = shear_coefficient(vesicle.eta_in, vesicle.eta_mb)
            parameters = (vesicle.eta_in, c, a1) + flow
            if tables is not None:
                parameters += (vesicle.eta_mb,) + tables.vector
            return Model("deformable", np.array(parameters), None, source, alpha_max)
        if tables is None:
            alpha_0 = rest_shape()
            if vesicle.shape == "rigid":
                b = tank_treading_factor(alpha_0, vesicle.eta_in)
            else:
                b = jeffery_factor(alpha_0)
        else:
            alpha_0 = tables.alpha_rest
            if vesicle.shape == "rigid":
                _, f2_value, f3_value = geometry.table_values(alpha_0, tables.vector, math)
                d = viscous_denominator(f2_value, f3_value, vesicle.eta_in, vesicle.eta_mb)
                b = ks_factor(alpha_0, d)
            else:
                b = jeffery_factor(alpha_0)
        return Model(vesicle.shape, np.array((b,) + flow), alpha_0, source, alpha_max)

    @property
    def field(self) -> str:
        """Name of the vector field: "deformable-ellipsoid" or the kind itself."""
        if self.kind == "deformable" and self.shape_functions == "ellipsoid":
            return "deformable-ellipsoid"
        return self.kind

    @property
    def state_size(self) -> int:
        return 2 if self.kind == "deformable" else 1

    def initial_state(self, alpha, theta) -> np.ndarray:
        """State vector at t = 0: [alpha, theta] (deformable) or [theta]."""
        if self.kind == "deformable":
            return np.array([alpha, theta], dtype=np.float64)
        return np.array([theta], dtype=np.float64)


def in_domain(alpha, alpha_max=ALPHA_MAX) -> bool:
    """True where 0 < alpha < alpha_max, the domain of the deformable model."""
    return 0.0 < alpha < alpha_max


class NumpyRhs:
    """Right-hand side ``fun(t, y)`` and Jacobian ``jac(t, y)`` of a `Model` for SciPy.

    Outside the domain 0 < alpha < alpha_max the deformable model is meaningless (S is
    complex past the wall, B ~ 1/alpha at the sphere), so the right-hand side returns NaN
    there, which makes an adaptive step fail its error test instead of silently continuing,
    and remembers the first such evaluation (`first_exit`, as (t, alpha)) for the error
    message. Scalars are evaluated with `math` (the same float64 formulas, several times
    faster than NumPy on 0-d values).
    """

    def __init__(self, model: Model):
        self.model = model
        self.parameters = tuple(float(x) for x in model.parameters)
        self.first_exit: tuple[float, float] | None = None
        if model.kind == "deformable":
            self.fun, self.jac = self._deformable, self._deformable_jacobian
            self._rates, self._jacobian = {
                "deformable": (deformable_rates, deformable_jacobian),
                "deformable-ellipsoid": (ellipsoid_rates, ellipsoid_jacobian),
            }[model.field]
        else:
            self.fun, self.jac = self._fixed_shape, self._fixed_shape_jacobian

    def _out_of_domain(self, t, alpha) -> bool:
        if in_domain(alpha, self.model.alpha_max):
            return False
        if self.first_exit is None:
            self.first_exit = (float(t), alpha)
        return True

    def _deformable(self, t, y):
        alpha, theta = float(y[0]), float(y[1])
        if self._out_of_domain(t, alpha):
            return np.full(2, np.nan)
        return np.array(self._rates(t, alpha, theta, self.parameters, math))

    def _deformable_jacobian(self, t, y):
        alpha, theta = float(y[0]), float(y[1])
        if self._out_of_domain(t, alpha):
            return np.full((2, 2), np.nan)
        return np.array(self._jacobian(t, alpha, theta, self.parameters, math))

    def _fixed_shape(self, t, y):
        return np.array([fixed_shape_rate(t, float(y[0]), self.parameters, math)])

    def _fixed_shape_jacobian(self, t, y):
        return np.array([[fixed_shape_jacobian(t, float(y[0]), self.parameters, math)]])
