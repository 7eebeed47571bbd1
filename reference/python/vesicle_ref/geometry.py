"""Ellipsoid geometry of the KS model for any reduced volume V* in [0.6, 0.99], in float64.

An independent Python cross-check of the Rust ``src/model/geometry`` (same definitions,
different algorithms): the paper (Noguchi 2010, Sec. II) models the vesicle as an
ellipsoid ``(x1/a1)^2 + (x2/a2)^2 + (x3/a3)^2 = 1`` with a1, a2 in the shear plane, and
needs along the family of ellipsoids of one reduced volume

    S(alpha)  = -(1/kappa) dF/d alpha      (bending restoring force),
    f2(alpha) = 0.5 g (alpha_1^2 + alpha_2^2)   (Keller-Skalak dissipation factor),
    f3(alpha) = 0.5 E_s R_S / (f1^2 V)     (membrane-viscosity factor),

as functions of the Taylor deformation alpha = alpha_D = (a1 - a2)/(a1 + a2). The paper fits
S and f2 at V* = 0.9 only (`models`); this module computes them from the ellipsoid.

Units and normalisation: a1 a2 a3 = 1 (R_V = 1, V = 4 pi/3), so the reduced volume
V* = (R_V/R_S)^3 fixes the area A = 4 pi R_S^2 = 4 pi V*^(-2/3). F/kappa, f2, f3 and S are
scale invariant, so nothing depends on this choice.

Tools (all float64; none is a port of the Rust algorithms):

- area: Carlson R_G (`scipy.special.elliprg`), see `area`;
- g: Carlson R_D (`scipy.special.elliprd`), a divided difference, with a Gauss-Legendre
  quadrature of the same integral where that difference cancels, see `keller_skalak_g`;
- F/kappa and E_s: Gauss-Legendre in the cosine of the polar angle times the trapezoid
  rule in the azimuth, on the unit sphere mapped to the ellipsoid, see `SurfaceRule`;
- derivatives along the family: complex-step differentiation (Squire & Trapp 1998):
  d/dh f(L + i h d) / h = directional derivative to O(h^2) with no subtractive
  cancellation, so with h = 1e-30 it is exact to rounding; `elliprg` and every integrand
  here are analytic and accept complex arguments;
- the family, its fold alpha_max and the rest shape: `ShapeFamily`;
- interpolants cheap enough for an ODE right-hand side: `ShapeTables`, cached per V* by
  `shape_tables`.

Accuracy (measured; selftest.py pins the cheap ones): sphere A = 4 pi, F/kappa = 8 pi,
f2 = 0.4, f3 = 1.2 to 2e-16; spheroids against closed-form areas and 1-D integrals of the
principal curvatures to 7e-16; g against `scipy.integrate.quad` to 1e-14 (both branches);
S by complex step against a 5-point finite difference of F to 5e-12 (the difference's own
error). Against the Rust kernel (`vesicle geometry`, V* = 0.6 ... 0.99, 9 alphas each):
alpha_max, alpha_0 to 7e-15, F/kappa to 7e-14, f2, f3 and the axes to 1e-12, S to 4e-12,
except within alpha_max (1 - 1e-6) of the fold, where both agree only to the conditioning
of S(alpha) there (|dS/S| = |dalpha| / (2 (alpha_max - alpha)), 5e-9 at V* = 0.99, from the
two alpha_max differing by 3e-15 relative). Cost: one family member (all functions) about
1-3 ms; `shape_tables` for one V* 0.05-0.1 s.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq
from scipy.special import elliprd, elliprg

#: Range of reduced volumes the family is computed for (as in the Rust kernel).
MIN_REDUCED_VOLUME = 0.6
MAX_REDUCED_VOLUME = 0.99

#: Complex-step size: the derivative is Im f(x + i h) / h; any h far below sqrt(eps) |x|
#: gives the derivative to rounding (the O(h^2) term is ~1e-60 relative).
COMPLEX_STEP = 1e-30

#: Gauss-Legendre nodes in t on [-1, 1] and trapezoid nodes in the azimuth of `SurfaceRule`.
#: Measured over 60 shapes along the family of V* = 0.6 (the most elongated modelled) against
#: a 256 x 256 rule: 64 x 64 gives F/kappa to 1.7e-9 and dF/dmu to 4.7e-8, 96 x 64 to 6e-12
#: and 9e-10, 128 x 96 to 6.6e-16 and 5.9e-15 (rounding), E to 2.8e-16; at V* = 0.9 every
#: size from 64 x 64 on is at rounding.
SURFACE_NODES = (128, 96)

#: Relative separation |y - x| / ((x + y)/2) of alpha_1^2, alpha_2^2 below which
#: `keller_skalak_g` integrates by Gauss-Legendre instead of the R_D divided difference
#: (which loses about log10(2/separation) digits: at most one digit at the switch).
G_SWITCH = 0.2
#: Gauss-Legendre nodes of that quadrature (an even integrand on [-1, 1]): rounding up to a
#: ratio max/min of the alpha_i^2 of 100, 1e-12 at 1000 (the flattest shape it meets, the
#: oblate end of V* = 0.6, has 15, where 48 nodes already give rounding).
G_NODES = 96

#: Chebyshev coefficients per interpolant of `ShapeTables` (one series on the whole of
#: u = sqrt(alpha_max - alpha) in [0, sqrt(alpha_max)]).
TABLE_SIZE = 40
#: Table nodes with u^2 < NEAR_FOLD alpha_max get u from `ShapeFamily.fold_gap`.
NEAR_FOLD = 0.05
#: Gauss-Legendre nodes of `ShapeFamily.fold_gap`.
FOLD_GAP_NODES = 16


# --------------------------------------------------------------------------------------
# Quadrature rules.
# --------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the n-point Gauss-Legendre rule on [-1, 1], accurate to rounding.

    Newton's method on P_n (three-term recurrence) from Tricomi's initial guess
    cos(pi (k - 1/4)/(n + 1/2)), carried out in ``numpy.longdouble`` (80-bit extended on
    x86-64) and rounded to float64; weights w_k = 2 / ((1 - x_k^2) P_n'(x_k)^2).
    `numpy.polynomial.legendre.leggauss` and `scipy.special.roots_legendre` are not used
    because for n >= 100 their moments are off by 1e-14 (e.g. sum w t^4 - 2/5 = 1e-14 to
    3.5e-14 at n = 128), which would be the error floor of `SurfaceRule`; this rule
    integrates t^4, t^10, t^40 to 1e-16 at every n up to 256 (where long double is only
    double, the accuracy is that of the double-precision Newton iteration).
    """
    ld = np.longdouble
    k = np.arange(1, n + 1, dtype=ld)
    x = np.cos(np.pi * (k - ld(0.25)) / (n + ld(0.5)))

    def legendre(x):
        p_prev, p = np.ones_like(x), x.copy()
        for j in range(2, n + 1):
            p_prev, p = p, ((2 * j - 1) * x * p - (j - 1) * p_prev) / j
        return p, n * (x * p - p_prev) / (x * x - 1)

    for _ in range(100):
        p, dp = legendre(x)
        step = p / dp
        x = x - step
        if np.max(np.abs(step)) < 1e-18:
            break
    p, dp = legendre(x)
    w = 2 / ((1 - x * x) * dp * dp)
    return x.astype(np.float64)[::-1].copy(), w.astype(np.float64)[::-1].copy()


class SurfaceRule:
    """Product rule for integrals over an ellipsoid, written on the unit sphere.

    Map the unit sphere onto the ellipsoid by x_i = a_i u_i and take polar coordinates
    about the axis x_p: u_p = t, u_j = sqrt(1 - t^2) cos phi, u_k = sqrt(1 - t^2) sin phi,
    dOmega = dt dphi. The polar axis p is chosen per ellipsoid as the one whose two other
    semi-axes are closest in ratio (x3 near the oblate end, x1 near the prolate and the
    fold): the azimuthal rule resolves the ratio a_j/a_k and is the slow direction
    (measured at V* = 0.6 near the oblate end, axes 1.57 : 1.57 : 0.41: polar axis x1 needs
    128 azimuthal nodes for 6e-14 in F, and dF/dmu is still off by 5e-9; polar axis x3
    gives 2e-16 with 64). The surface element is

        dA = |x_t x x_phi| dt dphi = a1 a2 a3 sqrt(Q) dOmega,   Q = sum_i u_i^2 / a_i^2

    (the cross product is a1 a2 a3 (u1/a1, u2/a2, u3/a3)). Every integrand used here is a
    function of u_i^2, i.e. of t and of (1 - t^2) cos^2 phi, (1 - t^2) sin^2 phi: a smooth
    function of t on [-1, 1] (Gauss-Legendre in t converges exponentially) and an analytic
    2 pi-periodic one in phi (the trapezoid rule converges exponentially). Convergence is
    set by the complex zeros of Q, which approach the real sphere as the axes become
    unequal; see `SURFACE_NODES` for the measured rates.
    """

    def __init__(self, n_t: int, n_phi: int):
        t, wt = gauss_legendre(n_t)
        phi = 2.0 * math.pi * np.arange(n_phi) / n_phi
        tt, pp = np.meshgrid(t, phi, indexing="ij")
        s = np.sqrt(1.0 - tt**2)
        #: (u_p^2, u_j^2, u_k^2) at the nodes, shape (3, n_t * n_phi).
        self.rows = np.stack([tt**2, (s * np.cos(pp)) ** 2, (s * np.sin(pp)) ** 2]).reshape(3, -1)
        #: weights of dOmega, summing to 4 pi.
        self.weights = np.outer(wt, np.full(n_phi, 2.0 * math.pi / n_phi)).ravel()

    def u_squared(self, axes) -> np.ndarray:
        """u_i^2 at the nodes (shape (3, nodes)), with the polar axis chosen for ``axes``."""
        log_a = np.log(np.real(np.asarray(axes)))
        spread = [abs(log_a[(i + 1) % 3] - log_a[(i + 2) % 3]) for i in range(3)]
        p = int(np.argmin(spread))
        return self.rows[[(i - p) % 3 for i in range(3)]]

    def integrals(self, axes) -> tuple:
        """(A, F/kappa, E) of the ellipsoid with semi-axes ``axes`` (real or complex).

        A = int dA (a check on `area`), F/kappa = 1/2 int (C1 + C2)^2 dA (Helfrich bending
        energy, no spontaneous curvature) and E = int 2 (1 - n1^2)(1 - n2^2) dA
        (`membrane_factor`).

        Mean curvature: the ellipsoid is the level set f = sum x_i^2/a_i^2 = 1, whose sum
        of principal curvatures (outward normal) is the divergence of the unit normal,

            C1 + C2 = div(grad f / |grad f|) = (|grad f|^2 lap f - grad f . Hess f . grad f)
                                                / |grad f|^3
                    = sum_i (x_i^2 / a_i^4) s_i / N^3,   s_i = sum_{j != i} a_j^-2,
                      N^2 = sum_i x_i^2 / a_i^4

        (R. Goldman, Comput. Aided Geom. Des. 22, 632 (2005), Eq. (3.1) with grad f =
        2 x_i/a_i^2, Hess f = 2 diag(a_i^-2)). It equals the classical form
        (a1^2 + a2^2 + a3^2 - |x|^2) / (a1^2 a2^2 a3^2 N^3) on the surface (expand
        sum_j a_j^2 = sum_j a_j^2 sum_i x_i^2/a_i^2). With x_i = a_i u_i: N^2 = Q and the
        numerator is W = sum_i (u_i^2/a_i^2) s_i, a sum of positive terms (no cancellation).
        Sphere of radius R: C1 + C2 = 2/R, F/kappa = 8 pi for every R. The unit normal is
        n_i = (x_i/a_i^2)/N, so n_i^2 = u_i^2 / (a_i^2 Q).
        """
        a = np.asarray(axes).reshape(3, 1)
        r = self.u_squared(axes) / a**2  # u_i^2 / a_i^2
        q = r.sum(axis=0)
        inv2 = 1.0 / a[:, 0] ** 2
        s = (inv2.sum() - inv2).reshape(3, 1)
        mean2 = (r * s).sum(axis=0) / (q * np.sqrt(q))  # C1 + C2
        da = self.weights * (a[0, 0] * a[1, 0] * a[2, 0]) * np.sqrt(q)
        shear = 2.0 * (1.0 - r[0] / q) * (1.0 - r[1] / q)
        return da.sum(), 0.5 * (mean2**2 * da).sum(), (shear * da).sum()


@functools.lru_cache(maxsize=None)
def surface_rule(n_t: int = SURFACE_NODES[0], n_phi: int = SURFACE_NODES[1]) -> SurfaceRule:
    """The cached `SurfaceRule` of that size."""
    return SurfaceRule(n_t, n_phi)


# --------------------------------------------------------------------------------------
# One ellipsoid.
# --------------------------------------------------------------------------------------


def area(axes):
    """Surface area A = 4 pi a1 a2 a3 R_G(a1^-2, a2^-2, a3^-2) (real or complex axes).

    From the surface element dA = a1 a2 a3 sqrt(Q) dOmega of `SurfaceRule`:
    A = a1 a2 a3 int sqrt(sum u_i^2 / a_i^2) dOmega, and Carlson's R_G is the mean of
    sqrt(x u1^2 + y u2^2 + z u3^2) over the unit sphere (DLMF 19.23.3 with 19.16.3), so
    A = 4 pi a1 a2 a3 R_G(a1^-2, a2^-2, a3^-2). Sphere R: 4 pi R^3 R_G(R^-2, ...) = 4 pi R^2.
    Checked against the prolate and oblate spheroid closed forms in selftest.py.
    """
    a1, a2, a3 = axes
    return 4.0 * math.pi * a1 * a2 * a3 * elliprg(a1**-2, a2**-2, a3**-2)


def keller_skalak_g(axes) -> float:
    """g = int_0^inf (x+s)^(-3/2) (y+s)^(-3/2) (z+s)^(-1/2) ds, x, y, z = alpha_1^2, ..^2, ..^2.

    alpha_i = a_i / (a1 a2 a3)^(1/3). Partial fractions, 1/((x+s)(y+s)) =
    [1/(x+s) - 1/(y+s)]/(y - x), split the integrand into two with a single power -3/2, and
    R_D(u, v, w) = (3/2) int (u+s)^(-1/2) (v+s)^(-1/2) (w+s)^(-3/2) ds (DLMF 19.16.5) gives

        g = (2/3) [R_D(y, z, x) - R_D(x, z, y)] / (y - x)          (x != y).

    (Equivalently g = 8 d^2 R_F/dx dy, since dR_F/dx = -R_D(y, z, x)/6.) The difference
    cancels as x -> y (the oblate end, alpha -> 0: |y - x|/m ~ 4 alpha), losing about
    log10(m/|y - x|) digits, so for |y - x| < G_SWITCH (x + y)/2 the integral is computed
    directly instead: with m + s = m/t^2,

        g = m^(-5/2) int_{-1}^{1} t^4 prod_i (1 - e_i t^2)^(-p_i) dt,   e_i = 1 - x_i/m,

    p = (3/2, 3/2, 1/2), an even integrand analytic on [-1, 1] for any m > 0, by
    `G_NODES`-point Gauss-Legendre. Its singularities are at t^2 = 1/e_i: real, beyond 1,
    for x_i < m, imaginary for x_i > m; m = sqrt(min x_i max x_i) puts the nearest of each
    kind at the same Bernstein-ellipse parameter rho = (sqrt(r) - 1)^(-1/2) (1 + r^(1/4)),
    r = max/min (rho = 1.75 at the flattest shape met, r = 15; with m = max x_i it would
    be 1.30). Sphere: g = int (1+s)^(-7/2) = 2/5.
    """
    a = np.asarray(axes, dtype=np.float64)
    x, y, z = (a / np.cbrt(a.prod())) ** 2
    if abs(y - x) >= G_SWITCH * 0.5 * (x + y):
        return g_carlson(x, y, z)
    return g_quadrature(x, y, z)


def g_carlson(x, y, z) -> float:
    """g = (2/3) [R_D(y, z, x) - R_D(x, z, y)] / (y - x) (`keller_skalak_g`; x != y)."""
    return (2.0 / 3.0) * (elliprd(y, z, x) - elliprd(x, z, y)) / (y - x)


def g_quadrature(x, y, z) -> float:
    """g = m^(-5/2) int_{-1}^{1} t^4 prod_i (1 - e_i t^2)^(-p_i) dt (`keller_skalak_g`)."""
    m = math.sqrt(min(x, y, z) * max(x, y, z))
    t, w = gauss_legendre(G_NODES)
    t2 = t * t
    e = 1.0 - np.array([x, y, z]) / m
    integrand = t2 * t2 * ((1.0 - e[0] * t2) * (1.0 - e[1] * t2)) ** -1.5 / np.sqrt(1.0 - e[2] * t2)
    return m**-2.5 * np.dot(w, integrand)


def dissipation_factor(axes) -> float:
    """f2 = 0.5 g (alpha_1^2 + alpha_2^2) (paper Sec. II); sphere 0.4."""
    a = np.asarray(axes, dtype=np.float64)
    scaled = a / np.cbrt(a.prod())
    return 0.5 * keller_skalak_g(a) * (scaled[0] ** 2 + scaled[1] ** 2)


def bending_energy(axes) -> float:
    """F/kappa = 1/2 int (C1 + C2)^2 dA by `SurfaceRule` (sphere: 8 pi)."""
    return float(np.real(surface_rule().integrals(axes)[1]))


def membrane_factor(axes) -> float:
    """f3 = 0.5 E_s R_S / (f1^2 V), the membrane-viscosity factor of Eq. (KS-B).

    E_s / (omega^2 f1^2) = int 2 (1 - n1^2)(1 - n2^2) dA: the KS membrane flow
    v = omega(-(a1/a2) x2, (a2/a1) x1, 0) has the constant rate of strain -omega f1 M,
    M = e1 e2^T + e2 e1^T, and the deviatoric part of its tangential projection P M P
    (P = 1 - n n^T) has |dev(P M P)|^2 = 2 (1 - n1^2)(1 - n2^2); so f1 cancels and f3 is
    finite at alpha = 0. V = 4 pi a1 a2 a3 / 3, R_S = sqrt(A/4 pi) with A from `area`.
    Sphere: <2 (1 - n1^2)(1 - n2^2)> = 4/5 over the sphere, so f3 = 0.5 (4/5)(4 pi R^2) R /
    (4 pi R^3/3) = 1.2.
    """
    a = np.asarray(axes, dtype=np.float64)
    volume = 4.0 * math.pi / 3.0 * a.prod()
    r_s = math.sqrt(area(a) / (4.0 * math.pi))
    e = float(np.real(surface_rule().integrals(a)[2]))
    return 0.5 * e * r_s / volume


def taylor_deformation(axes) -> float:
    """alpha_D = (a1 - a2)/(a1 + a2)."""
    return (axes[0] - axes[1]) / (axes[0] + axes[1])


# --------------------------------------------------------------------------------------
# The family of one reduced volume.
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class FamilyPoint:
    """One ellipsoid of the family with the shape functions there.

    ``mu`` is the family parameter (see `ShapeFamily`); ``axes`` (a1, a2, a3) with
    a1 a2 a3 = 1; ``alpha`` = alpha_D; ``bending`` = F/kappa; ``restoring_force`` =
    S = -(1/kappa) dF/d alpha (0 at the oblate end alpha = 0, where S vanishes by the
    symmetry a1 <-> a2, -inf at the fold); ``f2``, ``f3``.
    """

    mu: float
    axes: tuple
    alpha: float
    bending: float
    restoring_force: float
    f2: float
    f3: float


class ShapeFamily:
    """The ellipsoids of one reduced volume, from the oblate shape to the fold.

    Parametrisation. With L_i = ln a_i and L1 + L2 + L3 = 0 (a1 a2 a3 = 1), take

        mu = L2 - L3 = ln(a2/a3),    L2 = (mu - L1)/2,    L3 = -(mu + L1)/2,

    and for each mu solve the area constraint A(e^L) = A* = 4 pi V*^(-2/3) for L1 (Brent,
    on the root with a1 the largest axis, L1 >= |mu|/3). log A is a convex function of L
    (A = int || (u1 a2 a3, u2 a1 a3, u3 a1 a2) || dOmega, a norm of exponentials of linear
    functions of L, is log-convex), so {A <= A*} is convex and the root is unique; the
    family is a convex closed curve in the log-axis plane, and mu runs monotonically along
    the arc where a1 is largest:

        mu = mu_o = 3 ln a (a1 = a2 = a > a3, the oblate end, alpha = 0)
        mu = 0        (a2 = a3: the prolate rest shape, the minimum of F)
        mu = mu_f < 0 (the fold: alpha = alpha_max)
        mu = -mu_o    (a1 = a3 > a2, the second oblate shape; not part of the model).

    alpha = tanh((L1 - L2)/2) = tanh((3 L1 - mu)/4).

    Derivatives along the family. Differentiating the constraint, grad A . dL/dmu = 0 with
    dL/dmu = (L1', (1 - L1')/2, -(1 + L1')/2) gives

        L1' = -(A_2 - A_3) / (2 A_1 - A_2 - A_3),      A_i = dA/dL_i,
        dalpha/dmu = (1 - alpha^2)(3 L1' - 1)/4,
        S = -(dF/dmu) / (dalpha/dmu),   dF/dmu = grad F . dL/dmu,

    with A_i and the directional derivative dF/dmu by complex steps (module docstring) of
    `area` and of the bending quadrature: exact to rounding, no finite-difference error.
    At mu = 0, A_2 = A_3 by the symmetry a2 <-> a3, so L1' = 0 and dF/dmu = (F_2 - F_3)/2
    = 0: S(alpha_0) = 0 exactly at the prolate spheroid. The fold is where dalpha/dmu = 0,
    i.e. L1' = 1/3 (Brent on mu in (-mu_o, 0)); there dF/dmu stays finite, so S diverges
    like 1/sqrt(alpha_max - alpha) (alpha - alpha_max is quadratic in mu - mu_f).
    """

    def __init__(self, reduced_volume: float):
        v = float(reduced_volume)
        if not (MIN_REDUCED_VOLUME <= v <= MAX_REDUCED_VOLUME):
            raise ValueError(
                f"reduced volume {v!r} is outside [{MIN_REDUCED_VOLUME}, {MAX_REDUCED_VOLUME}]"
            )
        self.reduced_volume = v
        #: Area of every member (a1 a2 a3 = 1).
        self.target_area = 4.0 * math.pi * v ** (-2.0 / 3.0)
        #: mu at the oblate end: the oblate spheroid (a, a, a^-2) of area A*.
        self.mu_oblate = 3.0 * self._root(lambda s: area(np.exp([s, s, -2.0 * s])), 0.0)
        #: mu at the fold (alpha_max).
        self.mu_fold = brentq(
            lambda mu: 3.0 * self._slope(mu)[0] - 1.0,
            -self.mu_oblate * (1.0 - 1e-9),
            0.0,
            xtol=1e-15,
            rtol=4.0 * np.finfo(float).eps,
        )
        self.alpha_max = taylor_deformation(self.axes(self.mu_fold))
        #: Rest shape alpha_0: the prolate spheroid (mu = 0), where S = 0.
        self.alpha_rest = taylor_deformation(self.axes(0.0))

    # -- shapes ------------------------------------------------------------------------

    def _root(self, area_of, lower: float) -> float:
        """The s >= lower with area_of(s) = A*, where area_of increases from below A* at lower.

        (``lower`` itself where area_of(lower) >= A* already: the end points of the family,
        the oblate shape and the fold, sit on the bracket's lower end up to rounding.)
        """
        f = lambda s: area_of(s) - self.target_area  # noqa: E731
        if f(lower) >= 0.0:
            return lower
        step = 0.25
        while f(lower + step) <= 0.0:
            step *= 2.0
        return brentq(f, lower, lower + step, xtol=1e-16, rtol=4.0 * np.finfo(float).eps)

    @staticmethod
    def _log_axes(mu: float, l1: float) -> np.ndarray:
        return np.array([l1, 0.5 * (mu - l1), -0.5 * (mu + l1)])

    def axes(self, mu: float) -> np.ndarray:
        """(a1, a2, a3) of the member with parameter mu (a1 largest, a1 a2 a3 = 1)."""
        l1 = self._root(lambda l1: area(np.exp(self._log_axes(mu, l1))), abs(mu) / 3.0)
        return np.exp(self._log_axes(mu, l1))

    def axes_at_alpha(self, alpha: float) -> np.ndarray:
        """(a1, a2, a3) of the member with Taylor deformation alpha in [0, alpha_max].

        Along the line L1 - L2 = l = 2 artanh(alpha) of the log-axis plane (L2 = L1 - l,
        L3 = l - 2 L1, mu = 3 L1 - 2 l) the area is convex, below A* between the two
        members with this alpha and above outside; the fold's mu_f lies between them, so
        the member on the oblate side is the root with mu >= mu_f.
        """
        ell = 2.0 * math.atanh(alpha)
        log_axes = lambda l1: np.array([l1, l1 - ell, ell - 2.0 * l1])  # noqa: E731
        l1 = self._root(lambda l1: area(np.exp(log_axes(l1))), (self.mu_fold + 2.0 * ell) / 3.0)
        return np.exp(log_axes(l1))

    # -- derivatives along the family ---------------------------------------------------

    @staticmethod
    def _area_gradient(log_axes: np.ndarray) -> np.ndarray:
        """dA/dL_i by three complex steps of `area` (one vectorised R_G call)."""
        steps = log_axes + 1j * COMPLEX_STEP * np.eye(3)  # row i: step in L_i
        a = np.exp(steps)
        return np.imag(area((a[:, 0], a[:, 1], a[:, 2]))) / COMPLEX_STEP

    def _slope(self, mu: float, axes=None):
        """(L1', dL/dmu) at mu from the area constraint (class docstring)."""
        log_axes = np.log(self.axes(mu) if axes is None else axes)
        g = self._area_gradient(log_axes)
        l1p = -(g[1] - g[2]) / (2.0 * g[0] - g[1] - g[2])
        return l1p, np.array([l1p, 0.5 * (1.0 - l1p), -0.5 * (1.0 + l1p)])

    def point(self, axes) -> FamilyPoint:
        """Every shape function at the member with these axes (from `axes`/`axes_at_alpha`)."""
        axes = np.asarray(axes, dtype=np.float64)
        log_axes = np.log(axes)
        mu = log_axes[1] - log_axes[2]
        alpha = taylor_deformation(axes)
        l1p, direction = self._slope(mu, axes)
        dalpha = (1.0 - alpha**2) * (3.0 * l1p - 1.0) / 4.0
        stepped = np.exp(log_axes + 1j * COMPLEX_STEP * direction)
        _, energy, _ = surface_rule().integrals(stepped)
        d_energy = np.imag(energy) / COMPLEX_STEP
        with np.errstate(divide="ignore"):
            force = -d_energy / dalpha if alpha != 0.0 else 0.0
        return FamilyPoint(
            mu=float(mu),
            axes=tuple(float(a) for a in axes),
            alpha=float(alpha),
            bending=float(np.real(energy)),
            restoring_force=float(force),
            f2=float(dissipation_factor(axes)),
            f3=float(membrane_factor(axes)),
        )

    def alpha_slope(self, mu: float) -> float:
        """dalpha/dmu = (1 - alpha^2)(3 L1' - 1)/4 at the member with parameter mu."""
        axes = self.axes(mu)
        alpha = taylor_deformation(axes)
        return (1.0 - alpha**2) * (3.0 * self._slope(mu, axes)[0] - 1.0) / 4.0

    def fold_gap(self, mu: float) -> float:
        """alpha_max - alpha(mu) for mu in [mu_f, mu_o], accurate to rounding relative to itself.

        The difference alpha_max - alpha loses relative accuracy eps alpha/(alpha_max - alpha)
        near the fold; written as the integral - int_{mu_f}^{mu} (dalpha/dmu) dmu' of an
        analytic function (`FOLD_GAP_NODES`-point Gauss-Legendre) it keeps it, so
        u = sqrt(alpha_max - alpha) of a member next to the fold is accurate.
        """
        t, w = gauss_legendre(FOLD_GAP_NODES)
        half = 0.5 * (mu - self.mu_fold)
        slopes = [self.alpha_slope(self.mu_fold + half * (1.0 + tk)) for tk in t]
        return -half * float(np.dot(w, slopes))

    def at_alpha(self, alpha: float) -> FamilyPoint:
        """`point` at Taylor deformation alpha in [0, alpha_max)."""
        if not (0.0 <= alpha < self.alpha_max):
            raise ValueError(f"alpha = {alpha!r} is outside [0, alpha_max = {self.alpha_max!r})")
        return self.point(self.axes_at_alpha(alpha))


# --------------------------------------------------------------------------------------
# Interpolants for the ODE right-hand side.
# --------------------------------------------------------------------------------------


def chebyshev_nodes(n: int) -> np.ndarray:
    """Chebyshev points of the first kind x_k = cos(pi (k + 1/2)/n) (no end points)."""
    return np.cos(math.pi * (np.arange(n) + 0.5) / n)


#: Layout of the flat table vector ``q`` (`ShapeTables.vector`): alpha_max, 2/sqrt(alpha_max),
#: then TABLE_SIZE coefficients each of P(u) = u S/alpha, f2(u) and f3(u).
_P, _F2, _F3 = (2 + k * TABLE_SIZE for k in range(3))


def _clenshaw(q, x, with_slope: bool):
    """The three series P, f2, f3 of the table vector ``q`` at x (and their x-derivatives).

    Each is sum_j c_j T_j(x), c_j = q[start + j], j < TABLE_SIZE, by Clenshaw's recurrence
    b_k = c_k + 2 x b_{k+1} - b_{k+2}, value c_0 + x b_1 - b_2, and its derivative
    d_k = 2 b_{k+1} + 2 x d_{k+1} - d_{k+2}, slope b_1 + x d_1 - d_2; the three share one
    loop. Plain arithmetic only, so it runs on floats, NumPy arrays and JAX tracers alike.
    Returns (P, f2, f3) or (P, P_x, f2, f2_x, f3, f3_x).
    """
    two_x = 2.0 * x
    zero = 0.0 * x
    p1 = p2 = g1 = g2 = h1 = h2 = zero  # b_{k+1}, b_{k+2} of P, f2, f3
    dp1 = dp2 = dg1 = dg2 = dh1 = dh2 = zero  # d_{k+1}, d_{k+2}
    for k in range(TABLE_SIZE - 1, 0, -1):
        if with_slope:
            dp1, dp2 = 2.0 * p1 + two_x * dp1 - dp2, dp1
            dg1, dg2 = 2.0 * g1 + two_x * dg1 - dg2, dg1
            dh1, dh2 = 2.0 * h1 + two_x * dh1 - dh2, dh1
        p1, p2 = q[_P + k] + two_x * p1 - p2, p1
        g1, g2 = q[_F2 + k] + two_x * g1 - g2, g1
        h1, h2 = q[_F3 + k] + two_x * h1 - h2, h1
    values = (q[_P] + x * p1 - p2, q[_F2] + x * g1 - g2, q[_F3] + x * h1 - h2)
    if not with_slope:
        return values
    slopes = (p1 + x * dp1 - dp2, g1 + x * dg1 - dg2, h1 + x * dh1 - dh2)
    return values[0], slopes[0], values[1], slopes[1], values[2], slopes[2]


def table_values(alpha, q, xp=np):
    """(S, f2, f3) at alpha in (0, alpha_max) from the flat table vector ``q``.

    u = sqrt(alpha_max - alpha), x = 2 u / sqrt(alpha_max) - 1 in [-1, 1], S = alpha P(u)/u.
    """
    u = xp.sqrt(q[0] - alpha)
    p, f2, f3 = _clenshaw(q, q[1] * u - 1.0, False)
    return alpha * p / u, f2, f3


def table_values_and_slopes(alpha, q, xp=np):
    """(S, dS/dalpha, f2, df2/dalpha, f3, df3/dalpha) from the flat table vector ``q``.

    With du/dalpha = -1/(2u) and dx/du = q[1]:
        dS/dalpha   = P/u - alpha (u P_u - P)/(2 u^3),
        df/dalpha   = -f_u/(2u)                    (f = f2, f3).
    """
    u = xp.sqrt(q[0] - alpha)
    p, p_x, f2, f2_x, f3, f3_x = _clenshaw(q, q[1] * u - 1.0, True)
    p_u = q[1] * p_x
    s = alpha * p / u
    ds = p / u - alpha * (u * p_u - p) / (2.0 * u**3)
    return s, ds, f2, -q[1] * f2_x / (2.0 * u), f3, -q[1] * f3_x / (2.0 * u)


@dataclass(frozen=True)
class ShapeTables:
    """Chebyshev interpolants of S, f2, f3 of one reduced volume, for the ODE right-hand side.

    In u = sqrt(alpha_max - alpha) in [0, sqrt(alpha_max)] the three functions

        P(u) = u S(alpha) / alpha,    f2(u),    f3(u)

    are analytic on the closed interval: u is an analytic coordinate through the fold
    (alpha_max - alpha is quadratic in mu - mu_f there, so u is linear), which removes the
    1/sqrt(alpha_max - alpha) of S and the square-root branch point that f2, f3 have in
    alpha; and S is odd in alpha (the mirror image a1 <-> a2 continues the family past
    the oblate end), so S/alpha is analytic at alpha = 0 and S keeps its relative accuracy
    there. Each is one Chebyshev series of TABLE_SIZE terms on the whole interval, fitted
    at the first-kind Chebyshev points (no end point, so neither the fold, where S is
    infinite, nor alpha = 0, where S/alpha is 0/0, is evaluated). Measured against direct
    evaluation (V* = 0.6, 0.8, 0.9, 0.99; 84 alphas each, u uniform): |dS/S| <= 7e-12
    (where |S| is at least a tenth of its scale; near its zero |dS| <= 3e-13), |df2/f2| <=
    1.2e-14, |df3/f3| <= 3e-14; in u down to u = 1e-5 sqrt(alpha_max) from the fold, where
    the direct S itself loses digits (dalpha/dmu -> 0), |dS/S| <= 2.5e-10. Slopes agree
    with central differences of the tables to the ~1e-7 such differences resolve.
    Evaluation: three Clenshaw sums of TABLE_SIZE terms (about 5 us in `math` per right-hand
    side, against 1.6 us for the fits).

    ``vector`` is the flat float tuple (alpha_max, 2/sqrt(alpha_max), coefficients of P,
    f2, f3) that `table_values` reads; `models` puts it into the model parameters, so one
    compiled diffrax solve serves every V*.
    """

    reduced_volume: float
    alpha_max: float
    alpha_rest: float
    vector: tuple

    def values(self, alpha, xp=np):
        """(S, f2, f3) at alpha in (0, alpha_max) (`table_values`)."""
        return table_values(alpha, self.vector, xp)


@functools.lru_cache(maxsize=None)
def shape_family(reduced_volume: float) -> ShapeFamily:
    """The cached `ShapeFamily` of a reduced volume."""
    return ShapeFamily(reduced_volume)


@functools.lru_cache(maxsize=None)
def shape_tables(reduced_volume: float) -> ShapeTables:
    """The `ShapeTables` of a reduced volume, built once per process (TABLE_SIZE shapes).

    Nodes: one member of the family near each first-kind Chebyshev point u_k. Next to the
    fold (u_k^2 < NEAR_FOLD alpha_max) alpha_max - alpha is ill-conditioned (an error
    eps alpha in alpha is a relative error eps alpha / u^2 in u^2, 1e-9 at the first node
    of V* = 0.99), and such an error at one node spreads over the whole interpolant; there
    the member is taken at its mu (a well-conditioned root) and its exact u from
    `ShapeFamily.fold_gap`. The series then interpolates at these slightly moved nodes
    (a square Chebyshev-Vandermonde solve, as well conditioned as at the Chebyshev points).
    """
    family = shape_family(reduced_volume)
    u_max = math.sqrt(family.alpha_max)
    us, rows = [], []
    for uk in 0.5 * u_max * (chebyshev_nodes(TABLE_SIZE) + 1.0):
        axes = family.axes_at_alpha(family.alpha_max - uk * uk)
        if uk * uk < NEAR_FOLD * family.alpha_max:
            mu = math.log(axes[1] / axes[2])
            axes = family.axes(mu)
            u = math.sqrt(family.fold_gap(mu))
        else:
            u = math.sqrt(family.alpha_max - taylor_deformation(axes))
        point = family.point(axes)
        us.append(u)
        rows.append((u * point.restoring_force / point.alpha, point.f2, point.f3))
    vander = np.polynomial.chebyshev.chebvander(2.0 * np.array(us) / u_max - 1.0, TABLE_SIZE - 1)
    coefficients = np.linalg.solve(vander, np.array(rows))  # one column per function
    vector = (family.alpha_max, 2.0 / u_max) + tuple(float(c) for c in coefficients.T.ravel())
    return ShapeTables(float(reduced_volume), family.alpha_max, family.alpha_rest, vector)
