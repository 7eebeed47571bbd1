"""Self-test of the Python reference vesicle_ref.

Run from the repository root: `.venv/bin/python reference/python/selftest.py`.

Checks, each with the tolerance its error budget allows:
  (a) MODEL.md's model checks: alpha_0 = 0.32483 (5e-6), B(alpha_0; eta=1) = 1.70 (5e-3),
      Jeffery B = f0 f1 = 0.588 (5e-4), steady TT angle 0.150 pi, eta_c = 5.27 (B = 1).
  (b) TT scene: SciPy DOP853 and diffrax Dopri8 at rtol 1e-12, atol 1e-14 agree to 1e-8
      in alpha and theta at every sample (two independent 8th-order codes, each ~1e-11).
  (c) Rigid scene (mean shear 0): theta is a function of the accumulated strain, which is
      periodic, so theta returns to theta_0 after each period: to 1e-9 (contraction per half
      period here exp(-sqrt(B^2-1) gamma_0 / (pi f)) = 0.012, far above machine precision).
  (d) Determinism: the same call twice gives identical floats (both libraries).
  (e) Analytic Jacobians (used by Radau and LSODA) against central differences (1e-6).
  (f) Steady shear: the TT fixed point is theta = arccos(1/B(alpha_ss)) / 2 at the
      sheared shape alpha_ss (1e-9).
  (g) Errors: a solver that steps out of 0 < alpha < alpha_max (SciPy LSODA at rtol 1e-3
      near the wall) or runs out of steps (diffrax with a budget of 100) raises
      RuntimeError naming the library, the solver and t; bad scenes raise ValueError
      naming the field.
  (h) Ellipsoid geometry (vesicle_ref.geometry): Gauss-Legendre moments; sphere limits
      (A = 4 pi, F/kappa = 8 pi, f2 = 0.4, f3 = 1.2); spheroids against closed forms (area)
      and 1-D integrals (F/kappa, E_s); g by R_D against direct quadrature, and its
      near-oblate quadrature branch; the family's end points (oblate a1 = a2, prolate
      a2 = a3, fold); S(alpha_0) = 0 with S > 0 below and < 0 above, S against a finite
      difference of F, the fold limit sqrt(alpha_max - alpha) S; V* = 0.9 against the
      paper's fits (alpha_max, alpha_0, f2) with MODEL.md's tolerances.
  (i) Ellipsoid tables and models: interpolated S, f2, f3 and their slopes against direct
      evaluation; the default shape_functions; the ellipsoid Jacobian against central
      differences; the JAX vector field against the NumPy one; B(alpha_0) of the rigid
      model with eta_mb; a short ellipsoid scene with SciPy DOP853 and LSODA.
Prints timings; exits 1 if any check fails.
"""

import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402

from vesicle_ref import models  # noqa: E402
from vesicle_ref.solve import solve, versions  # noqa: E402

FAILURES = []


def check(name: str, ok: bool, detail: str) -> None:
    print(f"[{'ok' if ok else 'FAIL'}] {name}: {detail}")
    if not ok:
        FAILURES.append(name)


def scene(
    shape="deformable",
    eta_in=1.0,
    mean=0.0,
    amplitude=1.0,
    frequency=0.1,
    alpha=0.325,
    theta=0.0,
    end=100.0,
    samples=201,
    **vesicle,
):
    """A scene JSON in the project's format, with the TT scene's values as defaults."""
    initial = {"theta": theta} if alpha is None else {"alpha": alpha, "theta": theta}
    return json.dumps(
        {
            "name": "selftest",
            "vesicle": {
                "reduced_volume": 0.9,
                "eta_in": eta_in,
                "eta_mb": 0.0,
                "shape": shape,
                **vesicle,
            },
            "flow": {"mean": mean, "amplitude": amplitude, "frequency": frequency},
            "initial": initial,
            "time": {"end": end, "samples": samples},
            "integrator": {"method": "rk4", "dt": 0.0005},
        }
    )


def timed(*args):
    start = time.perf_counter()
    result = solve(*args)
    return result, time.perf_counter() - start


def check_model_values():
    alpha_0 = models.rest_shape()
    check("rest shape", abs(alpha_0 - 0.32483) < 5e-6, f"alpha_0 = {alpha_0:.8f} (0.32483)")
    b = models.tank_treading_factor(alpha_0, 1.0)
    check("B(alpha_0; eta=1)", abs(b - 1.70) < 5e-3, f"B = {b:.6f} (1.70)")
    angle = 0.5 * math.acos(1.0 / b) / math.pi
    check("steady TT angle", abs(angle - 0.150) < 5e-4, f"theta_0 = {angle:.6f} pi (0.150 pi)")
    b_j = models.jeffery_factor(alpha_0)
    check("Jeffery B", abs(b_j - 0.588) < 5e-4, f"B = f0 f1 = {b_j:.6f} (0.588)")
    from scipy.optimize import brentq

    eta_c = brentq(lambda eta: models.tank_treading_factor(alpha_0, eta) - 1.0, 1.0, 20.0)
    check("TT-TB transition", abs(eta_c - 5.27) < 5e-3, f"eta_c = {eta_c:.5f} (5.27)")


def check_tt_scene():
    tt = scene()
    t_eval = np.linspace(0.0, 100.0, 201).tolist()
    runs = {}
    for library, solver in (("scipy", "DOP853"), ("diffrax", "Dopri8")):
        first, first_s = timed(tt, library, solver, 1e-12, 1e-14, t_eval)
        again, again_s = timed(tt, library, solver, 1e-12, 1e-14, t_eval)
        runs[solver] = first
        print(
            f"       {library} {solver}: first call {first_s:.3f} s, second {again_s:.3f} s, "
            f"stats {first['stats']}"
        )
        same = all(first[k] == again[k] for k in ("t", "alpha", "theta", "stats"))
        check(f"determinism {library} {solver}", same, "two calls give identical floats")
    d_alpha = np.max(np.abs(np.subtract(runs["DOP853"]["alpha"], runs["Dopri8"]["alpha"])))
    d_theta = np.max(np.abs(np.subtract(runs["DOP853"]["theta"], runs["Dopri8"]["theta"])))
    check(
        "TT scene DOP853 vs Dopri8",
        d_alpha < 1e-8 and d_theta < 1e-8,
        f"max |d alpha| = {d_alpha:.2e}, max |d theta| = {d_theta:.2e} (< 1e-8)",
    )


def check_rigid_reversibility():
    theta_0 = 0.3
    rigid = scene(shape="rigid", alpha=None, theta=theta_0)
    t_eval = np.linspace(0.0, 100.0, 201)
    periods = np.flatnonzero(np.isclose(np.mod(t_eval, 10.0), 0.0))  # t = 0, 10, ..., 100
    for library, solver in (("scipy", "DOP853"), ("diffrax", "Dopri8")):
        result, seconds = timed(rigid, library, solver, 1e-12, 1e-14, t_eval.tolist())
        error = np.max(np.abs(np.asarray(result["theta"])[periods] - theta_0))
        alpha_ok = result["alpha"] == [models.rest_shape()] * t_eval.size
        check(
            f"rigid reversibility {library} {solver}",
            error < 1e-9 and alpha_ok,
            f"max |theta(kT) - theta_0| over {periods.size - 1} periods = {error:.2e} (< 1e-9),"
            f" alpha fixed at alpha_0: {alpha_ok} ({seconds:.3f} s)",
        )


def check_jacobians():
    parameters = (
        2.0,
        models.relaxation_coefficient(2.0, 0.0, 0.9),
        models.shear_coefficient(2.0, 0.0),
        0.3,
        1.5,
        0.2,
    )
    worst = 0.0
    for alpha, theta, t in ((0.30, 0.4, 1.3), (0.05, -1.0, 2.0), (0.355, 2.0, 0.7)):
        jacobian = np.array(models.deformable_jacobian(t, alpha, theta, parameters, math))

        def rates(a, th, t=t):
            return np.array(models.deformable_rates(t, a, th, parameters, math))

        h = 1e-7 * alpha
        numeric = np.column_stack(
            [
                (rates(alpha + h, theta) - rates(alpha - h, theta)) / (2 * h),
                (rates(alpha, theta + h) - rates(alpha, theta - h)) / (2 * h),
            ]
        )
        worst = max(worst, np.max(np.abs(jacobian - numeric)) / np.max(np.abs(jacobian)))
    fixed = (1.7, 0.3, 1.5, 0.2)
    h = 1e-7
    numeric = (
        models.fixed_shape_rate(0.7, 0.4 + h, fixed, math)
        - models.fixed_shape_rate(0.7, 0.4 - h, fixed, math)
    ) / (2 * h)
    analytic = models.fixed_shape_jacobian(0.7, 0.4, fixed, math)
    worst = max(worst, abs(analytic - numeric) / abs(analytic))
    check(
        "analytic Jacobians",
        worst < 1e-6,
        f"worst relative error vs central differences {worst:.1e} (< 1e-6)",
    )


def check_steady_shear():
    steady = scene(mean=1.0, amplitude=0.0, frequency=0.0, end=200.0, samples=3)
    result = solve(steady, "scipy", "DOP853", 1e-12, 1e-14, [0.0, 199.0, 200.0])
    alpha_ss, theta_ss = result["alpha"][-1], result["theta"][-1]
    expected = 0.5 * math.acos(1.0 / models.tank_treading_factor(alpha_ss, 1.0))
    check(
        "steady TT fixed point",
        abs(theta_ss - expected) < 1e-9,
        f"alpha_ss = {alpha_ss:.6f}, theta = {theta_ss:.10f}, arccos(1/B)/2 = {expected:.10f}",
    )


def check_errors():
    near_wall = scene(amplitude=10.0, frequency=0.25, alpha=0.35, end=20.0)
    try:
        solve(near_wall, "scipy", "LSODA", 1e-3, 1e-5, np.linspace(0.0, 20.0, 41).tolist())
        check("LSODA out of domain is an error", False, "no error raised")
    except RuntimeError as error:
        text = str(error)
        check("LSODA out of domain is an error", "scipy LSODA" in text and "t = " in text, text)

    from vesicle_ref import solve as solve_module

    budget, solve_module.DIFFRAX_MAX_STEPS = solve_module.DIFFRAX_MAX_STEPS, 100
    try:
        solve(scene(), "diffrax", "Tsit5", 1e-12, 1e-14, np.linspace(0.0, 100.0, 21).tolist())
        check("diffrax failure is an error", False, "no error raised")
    except RuntimeError as error:
        text = str(error)
        check("diffrax failure is an error", "diffrax Tsit5" in text and "t = " in text, text)
    finally:
        solve_module.DIFFRAX_MAX_STEPS = budget

    bad_scenes = {
        "reduced_volume": scene(reduced_volume=0.5),
        "vesicle.reduced_volume = 0.8 must be 0.9": scene(
            reduced_volume=0.8, shape_functions="paper-fit"
        ),
        "eta_mb": scene(eta_mb=-1.0),
        "vesicle.eta_mb = 0.5 must be 0": scene(eta_mb=0.5, shape_functions="paper-fit"),
        "shape_functions": scene(shape_functions="fit"),
        "shape": scene(shape="oblate"),
        "vesicle.colour": scene(colour="red"),
        "initial.alpha": scene(alpha=0.4),
        "initial.alpha = 0.3": scene(reduced_volume=0.95, alpha=0.3),
    }
    for field, text in bad_scenes.items():
        try:
            solve(text, "scipy", "DOP853", 1e-6, 1e-8, [0.0, 1.0])
            check(f"bad scene ({field})", False, "no error raised")
        except ValueError as error:
            check(f"bad scene ({field})", field in str(error), str(error))


def check_geometry():
    from scipy.integrate import quad

    from vesicle_ref import geometry as geo

    t, w = geo.gauss_legendre(128)
    moments = max(abs(np.dot(w, t**k) - 2.0 / (k + 1)) for k in (0, 4, 10, 40))
    check("Gauss-Legendre 128", moments < 1e-15, f"max |sum w t^k - 2/(k+1)| = {moments:.1e}")

    sphere = [  # (function, value at the sphere of radius R)
        (geo.area, lambda r: 4 * math.pi * r * r),
        (geo.bending_energy, lambda r: 8 * math.pi),
        (geo.dissipation_factor, lambda r: 0.4),
        (geo.membrane_factor, lambda r: 1.2),
    ]
    worst = max(abs(f(np.full(3, r)) / want(r) - 1) for f, want in sphere for r in (1.0, 2.0))
    quad_area = geo.surface_rule().integrals(np.ones(3))[0]
    check("sphere limits", worst < 1e-14 and abs(quad_area / (4 * math.pi) - 1) < 1e-14,
          f"A, F/kappa, f2, f3 at R = 1, 2: worst relative error {worst:.1e} (< 1e-14)")

    def spheroid(a, b, axis):
        """(A, F/kappa, E) of the spheroid with semi-axis a along x_axis (axis 0 or 2) and b."""
        def h(th):
            return math.sqrt(a * a * math.sin(th) ** 2 + b * b * math.cos(th) ** 2)

        def da(th):
            return 2 * math.pi * b * math.sin(th) * h(th)

        def energy(th):  # meridional a b/h^3 and parallel a/(b h) curvatures
            return 0.5 * (a * b / h(th) ** 3 + a / (b * h(th))) ** 2 * da(th)

        def shear(th):  # <2 (1 - n1^2)(1 - n2^2)> over the azimuth
            n_axis, n_perp = (b * math.cos(th) / h(th)) ** 2, (a * math.sin(th) / h(th)) ** 2
            if axis == 0:  # n1 along the axis, n2 = n_perp cos(phi)
                return 2 * (1 - n_axis) * (1 - n_perp / 2) * da(th)
            return 2 * (1 - n_perp + n_perp**2 / 8) * da(th)  # n1, n2 = n_perp (cos, sin)

        opts = {"epsabs": 0.0, "epsrel": 1e-13, "limit": 200}
        return tuple(quad(f, 0.0, math.pi, **opts)[0] for f in (da, energy, shear))

    worst = 0.0
    for a, b, axis in ((1.8, 0.75, 0), (0.45, 1.4, 2), (1.0, 1.3, 0)):
        axes = np.array([b, b, b])
        axes[axis] = a
        e = math.sqrt(abs(1 - min(a, b) ** 2 / max(a, b) ** 2))
        if a > b:  # prolate
            closed = 2 * math.pi * b * b * (1 + a / (b * e) * math.asin(e))
        else:  # oblate
            closed = 2 * math.pi * b * b * (1 + (1 - e * e) / e * math.atanh(e))
        ref = spheroid(a, b, axis)
        got = geo.surface_rule().integrals(axes)
        worst = max(worst, abs(geo.area(axes) / closed - 1), abs(ref[0] / closed - 1),
                    *(abs(g / r - 1) for g, r in zip(got, ref)))
    check("spheroids", worst < 1e-12,
          f"area (R_G, quadrature) vs closed form, F/kappa and E vs 1-D integrals: {worst:.1e}")

    def g_quad(axes):
        x, y, z = (np.asarray(axes) / np.cbrt(np.prod(axes))) ** 2
        f = lambda s: (x + s) ** -1.5 * (y + s) ** -1.5 * (z + s) ** -0.5  # noqa: E731
        return quad(f, 0.0, np.inf, epsabs=0.0, epsrel=1e-13, limit=200)[0]

    worst = max(abs(geo.keller_skalak_g(ax) / g_quad(ax) - 1)
                for ax in ((2.0, 0.7, 0.714), (1.3, 1.25, 0.6154), (0.5, 0.5, 4.0),
                           (1.57, 1.5699, 0.4055), (2.9, 0.47, 0.73)))
    # the two branches at the switch |y - x| = G_SWITCH (x + y)/2, on an elongated shape
    x = 1.0
    y = x * (1 + geo.G_SWITCH / 2) / (1 - geo.G_SWITCH / 2)
    jump = max(abs(geo.g_carlson(x, y, z) / geo.g_quadrature(x, y, z) - 1) for z in (0.1, 1.0, 8.0))
    check("g via R_D", worst < 1e-12 and jump < 1e-14,
          f"against direct quadrature {worst:.1e} (< 1e-12, both branches); R_D and "
          f"Gauss-Legendre branches at the switch differ by {jump:.1e} (< 1e-14)")

    fam = geo.shape_family(0.9)
    oblate, prolate, fold = (fam.axes(mu) for mu in (fam.mu_oblate, 0.0, fam.mu_fold))
    area_error = max(abs(geo.area(ax) / fam.target_area - 1) for ax in (oblate, prolate, fold))
    ends = (abs(oblate[0] / oblate[1] - 1) < 1e-12 and oblate[1] > oblate[2]
            and abs(prolate[1] / prolate[2] - 1) < 1e-14 and prolate[0] > prolate[1]
            and fold[0] > fold[2] > fold[1] and area_error < 1e-14
            and abs(fam.alpha_slope(fam.mu_fold)) < 1e-12)
    check("family end points", ends,
          f"oblate {np.round(oblate, 6)}, prolate {np.round(prolate, 6)}, fold "
          f"{np.round(fold, 6)}; area error {area_error:.1e}; dalpha/dmu at the fold "
          f"{fam.alpha_slope(fam.mu_fold):.1e}")

    a0 = fam.alpha_rest
    s_rest = fam.point(prolate).restoring_force
    s_below, s_above = (fam.at_alpha(a).restoring_force for a in (a0 - 0.01, a0 + 0.01))
    check("S(alpha_0) = 0", abs(s_rest) < 1e-12 and s_below > 0.0 > s_above,
          f"S(alpha_0) = {s_rest:.1e}, S(alpha_0 -+ 0.01) = {s_below:+.4f}, {s_above:+.4f}")

    mu, h = 0.2, 1e-3  # S = -(dF/dmu)/(dalpha/dmu) by 5-point differences in mu
    stencil = [fam.point(fam.axes(mu + k * h)) for k in (-2, -1, 1, 2)]
    diff = lambda v: (v[0] - 8 * v[1] + 8 * v[2] - v[3]) / (12 * h)  # noqa: E731
    s_fd = -diff([p.bending for p in stencil]) / diff([p.alpha for p in stencil])
    s_cs = fam.point(fam.axes(mu)).restoring_force
    check("S by complex step", abs(s_cs / s_fd - 1) < 1e-8,
          f"against a 5-point difference of F(mu)/alpha(mu): {abs(s_cs / s_fd - 1):.1e} (< 1e-8)")

    limits = [math.sqrt(fam.alpha_max - a) * fam.at_alpha(a).restoring_force
              for a in (fam.alpha_max * (1 - 1e-4), fam.alpha_max * (1 - 1e-6))]
    check("fold limit", limits[1] < 0.0 and abs(limits[0] / limits[1] - 1) < 2e-2,
          f"sqrt(alpha_max - alpha) S = {limits[0]:.4f}, {limits[1]:.4f} at 1e-4, 1e-6 "
          "below alpha_max (paper fit: -1.7)")

    f2_rest = fam.point(prolate).f2
    f2_fit = max(abs(fam.at_alpha(a).f2 - models.f2(a)) for a in np.linspace(0.01, 0.35, 12))
    paper = (abs(fam.alpha_max - models.ALPHA_MAX) < 5e-4 and abs(a0 - 0.32482) < 1e-5
             and abs(f2_rest - 0.39863) < 1e-5 and f2_fit < 1.5e-3)
    check("V* = 0.9 vs the paper", paper,
          f"alpha_max {fam.alpha_max:.6f} (fit 0.356), alpha_0 {a0:.6f} (0.32482), "
          f"a1/a2 = {prolate[0] / prolate[1]:.4f} (1.9622), f2(alpha_0) {f2_rest:.5f} (0.39863), "
          f"max |f2 - fit| {f2_fit:.1e} (< 1.5e-3)")


def check_ellipsoid_models():
    from vesicle_ref import geometry as geo
    from vesicle_ref.solve import parse_scene

    geo.shape_tables.cache_clear()
    start = time.perf_counter()
    tables = geo.shape_tables(0.85)
    seconds = time.perf_counter() - start
    fam = geo.shape_family(0.85)
    worst = np.zeros(3)
    for a in (1e-4, 0.05, 0.2, fam.alpha_rest - 0.05, 0.39, fam.alpha_max * (1 - 1e-4)):
        point = fam.at_alpha(a)
        got = geo.table_values(a, tables.vector, math)
        want = (point.restoring_force, point.f2, point.f3)
        worst = np.maximum(worst, [abs(g / v - 1) for g, v in zip(got, want)])
    slopes = 0.0
    for a in (0.01, 0.2, 0.4):
        h = 1e-6 * a
        values = geo.table_values_and_slopes(a, tables.vector, math)
        up, down = (geo.table_values(a + d, tables.vector, math) for d in (h, -h))
        for k in range(3):
            slopes = max(slopes, abs((up[k] - down[k]) / (2 * h) / values[2 * k + 1] - 1))
    check("ellipsoid tables", worst[0] < 1e-9 and max(worst[1:]) < 1e-12 and slopes < 1e-6
          and seconds < 2.0,
          f"V* = 0.85 built in {seconds:.2f} s; vs direct: S {worst[0]:.1e}, f2 {worst[1]:.1e},"
          f" f3 {worst[2]:.1e}; slopes vs central differences {slopes:.1e}")

    defaults = [models.Vesicle(v, 1.0, m, "deformable").shape_functions
                for v, m in ((0.9, 0.0), (0.9, 0.5), (0.85, 0.0))]
    check("default shape_functions", defaults == ["paper-fit", "ellipsoid", "ellipsoid"],
          f"(0.9, 0), (0.9, 0.5), (0.85, 0): {defaults}")

    model, _ = parse_scene(scene(reduced_volume=0.85, eta_in=2.0, eta_mb=0.7, mean=0.3,
                                 amplitude=1.5, frequency=0.2))
    p = tuple(float(x) for x in model.parameters)
    worst = 0.0
    for alpha, theta, t in ((0.30, 0.4, 1.3), (0.02, -1.0, 2.0), (0.43, 2.0, 0.7)):
        jacobian = np.array(models.ellipsoid_jacobian(t, alpha, theta, p, math))
        h = 1e-7 * alpha
        rates = lambda a, th, t=t: np.array(models.ellipsoid_rates(t, a, th, p, math))  # noqa: E731
        numeric = np.column_stack([(rates(alpha + h, theta) - rates(alpha - h, theta)) / (2 * h),
                                   (rates(alpha, theta + h) - rates(alpha, theta - h)) / (2 * h)])
        worst = max(worst, np.max(np.abs(jacobian - numeric)) / np.max(np.abs(jacobian)))
    check("ellipsoid Jacobian", worst < 1e-6,
          f"worst relative error vs central differences {worst:.1e} (< 1e-6)")

    from vesicle_ref import jax_models

    y = np.array([0.3, 0.4])
    got = np.asarray(jax_models.VECTOR_FIELDS[model.field](1.3, y, model.parameters))
    want = np.array(models.ellipsoid_rates(1.3, 0.3, 0.4, p, math))
    outside = np.asarray(jax_models.VECTOR_FIELDS[model.field](1.3, np.array([0.5, 0.4]),
                                                               model.parameters))
    check("JAX ellipsoid field", np.max(np.abs(got - want)) < 1e-14 and np.all(np.isnan(outside)),
          f"|jax - numpy| = {np.max(np.abs(got - want)):.1e}; NaN beyond alpha_max: "
          f"{bool(np.all(np.isnan(outside)))}")

    rigid, _ = parse_scene(scene(shape="rigid", alpha=None, reduced_volume=0.85, eta_mb=0.7,
                                 eta_in=2.0))
    point = fam.point(fam.axes(0.0))
    d = 1.0 + point.f2 * (2.0 - 1.0) + point.f2 * point.f3 * 0.7
    b_direct = models.ks_factor(fam.alpha_rest, d)
    check("rigid B with eta_mb", abs(rigid.parameters[0] / b_direct - 1) < 1e-12
          and rigid.fixed_alpha == fam.alpha_rest,
          f"B(alpha_0) = {rigid.parameters[0]:.12f}, direct {b_direct:.12f}")

    short = scene(reduced_volume=0.85, eta_mb=0.5, end=10.0, samples=11)
    t_eval = np.linspace(0.0, 10.0, 11).tolist()
    runs = [solve(short, "scipy", solver, 1e-11, 1e-13, t_eval) for solver in ("DOP853", "LSODA")]
    diff = max(np.max(np.abs(np.subtract(runs[0][k], runs[1][k]))) for k in ("alpha", "theta"))
    check("ellipsoid scene", diff < 1e-8 and max(runs[0]["alpha"]) < fam.alpha_max,
          f"V* = 0.85, eta_mb = 0.5: SciPy DOP853 vs LSODA {diff:.1e} (< 1e-8)")


def main() -> int:
    print("vesicle_ref self-test;", ", ".join(f"{k} {v}" for k, v in versions().items()))
    start = time.perf_counter()
    for group in (
        check_model_values,
        check_jacobians,
        check_tt_scene,
        check_rigid_reversibility,
        check_steady_shear,
        check_errors,
        check_geometry,
        check_ellipsoid_models,
    ):
        group_start = time.perf_counter()
        group()
        print(f"       ({group.__name__}: {time.perf_counter() - group_start:.2f} s)")
    total = time.perf_counter() - start
    if FAILURES:
        print(f"selftest: {len(FAILURES)} check(s) failed in {total:.1f} s: {', '.join(FAILURES)}")
        return 1
    print(f"selftest: all checks passed in {total:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
