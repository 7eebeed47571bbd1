"""Independent reference of the vesicle-ks analyses (issue 12 part 3), written from the
mathematics (MODEL.md), not from the Rust analyses.

Modules: `field` (the V* = 0.9 paper-fit vector field in s = f t, its Jacobian and the
variational system), `maps` (P, Q_j with DOP853 variational equations), `continuation`
(Newton, pseudo-arclength continuation with fold / period-doubling / Neimark-Sacker test
functions), `attractors` (counting with basins), `oscillatory` (second-cycle bifurcations,
fixed points, rotation numbers), `steady` (TT fixed point, Hopf, Lyapunov coefficient, TB
start), `ensemble` (vectorised DP5 for many starts).

`golden(spec)` is the entry point the Rust regeneration command calls through pyo3; it
writes no files and returns plain JSON-able values.
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import attractors, continuation, maps, oscillatory, steady  # noqa: F401

TOLERANCES = {
    "map_rtol": maps.RTOL,
    "map_atol": maps.ATOL,
    "map_integrator": "scipy.integrate.ode dop853 (Hairer), variational equations",
    "newton_tol": 1e-10,
    "event_locate_arclength_tol": 1e-10,
    "continuation_parameter": "ln f",
    "continuation_h_max": 0.1,
    "hopf_eta_xtol": 1e-12,
    "saddle_node_eta_xtol": 1e-10,
    "tb_start_eta_xtol": 1e-6,
    "lyapunov_fd_steps": [2e-4, 1e-3],
    "attractor_ensemble_rtol": 1e-9,
    "attractor_convergence_tol": 1e-8,
    "attractor_cluster_tol": 1e-4,
    "rotation_rtol": 1e-10,
    "second_cycle_search": "Newton on Q_1 from 2 x 16 (alpha, theta) starts per f_from, "
                           "tol 1e-10, abandoned at residual > 1e-2 after 10 iterations",
    "sphere_alpha": oscillatory.SPHERE_ALPHA,
}


def _plain(x):
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (np.floating, float)):
        v = float(x)
        return v if math.isfinite(v) else None
    if isinstance(x, complex):
        return [x.real, x.imag]
    return x


def golden(spec: dict) -> dict:
    """Run every analysis the spec lists (keys: bifurcations, steady, fixed_points,
    rotation_numbers, attractors; each a list of points, see tests/golden/analysis/spec.json)
    and return plain JSON-able results with the tolerances and library versions used.

    bifurcations[i]: {amplitude, eta_in, mean, f_to, f_from_list (the start frequencies
      to try, in order), f_from (the one where the second cycle was found, or null),
      f_from_tried: [{frequency, odd_j_fixed_points, stable, unstable_half_map_multipliers}],
      selection (the rule, with the number of Newton starts),
      followed: {map: "Q", index: 1, start_state, start_half_map_multipliers,
      start_multipliers (of P)}, status: "destabilised"|"reached"|"lost"|"left_window"|
      "max_steps"|"no_second_cycle", reason (no_second_cycle: "no second cycle found at f =
      [...]"), lost_reason ("cycle reaches the sphere (alpha_min -> 0)" when the cycle's
      smallest alpha at the end is below 1e-3, else the corrector's message), and for a
      lost branch corrector_message, end_alpha_min, lost_frequency (sphere case),
      approach_alpha_min [[f, min alpha along the cycle]] over the last samples; steps,
      end: {frequency, state, stable}, events: [{type: "fold"|"pitchfork_of_P"|
      "branch_point", frequency, state [alpha, theta (rad, lifted)], map_multipliers
      [[re, im]] (of DQ_1), P_multipliers [[re, im]], moduli, stable (after the event),
      destabilising, stable_before}], first_destabilising: {type, frequency} | null}
    steady[i]: {shear, eta_B_rest_equals_1, tt_end_type: "hopf"|"saddle_node", eta_tt_end,
      hopf: {eta, state, trace, det, omega, period_2pi_over_omega, lyapunov_l1,
      lyapunov_l1_error, criticality} (Hopf case), tt_end_state (saddle-node case),
      tb_start_type: "cycle_through_sphere"|"saddle_node_on_invariant_circle"|...,
      eta_tb_start, sw_cycle_below / tb_cycle_above or tb_check (the cycles either side),
      tt_points: [{eta_in, alpha, theta, eigenvalues [[re, im]], stable, focus,
      period_2pi_over_omega}]}
    fixed_points[i]: {amplitude, eta_in, mean, frequency, fixed_points: [{period, winding,
      state, theta_mod_pi, multipliers [[re, im]], moduli, stable, symmetric,
      reflection_index, half_map_multipliers, n_starts, basin_fraction}]}
    rotation_numbers[i]: {mean, amplitude, eta_in, frequency, rotation_number (half-turns
      of theta per shear period), error, deviation_bound, halves_difference, ...}
    attractors[i]: {amplitude, eta_in, mean, frequency, n_starts, n_attractors,
      attractors: [... as fixed_points, with points (the cycle's states)],
      unresolved_fraction, lost_fraction, max_periods, periods_used}
    """
    from ..solve import versions

    t0 = time.time()
    out = {"bifurcations": [], "steady": [], "fixed_points": [], "rotation_numbers": [],
           "attractors": []}
    for b in spec.get("bifurcations", []):
        r = oscillatory.bifurcations(b["amplitude"], b["eta_in"], b.get("mean", 0.0),
                                     b.get("f_from", oscillatory.F_FROM_LIST),
                                     b.get("f_to", 0.005))
        out["bifurcations"].append(r)
    for s in spec.get("steady", []):
        r = steady.steady(s["shear"])
        r["tt_points"] = [dict(eta_in=e, **(steady.tt_point(s["shear"], e) or {}))
                          for e in s.get("tt_points", [])]
        out["steady"].append(r)
    for fp in spec.get("fixed_points", []):
        out["fixed_points"].append(oscillatory.fixed_points(
            fp["amplitude"], fp["eta_in"], fp["frequency"], fp.get("mean", 0.0)))
    for rn in spec.get("rotation_numbers", []):
        out["rotation_numbers"].append(oscillatory.rotation_number(
            rn["mean"], rn["amplitude"], rn["eta_in"], rn["frequency"],
            transient=rn.get("transient", 200), periods=rn.get("periods", 1000)))
    for a in spec.get("attractors", []):
        p = oscillatory.Params(eta=a["eta_in"], mean=a.get("mean", 0.0),
                               amplitude=a["amplitude"])
        r = attractors.find_attractors(
            p, a["frequency"], starts=attractors.grid(a.get("n_alpha", 3),
                                                      a.get("n_theta", 20)),
            max_periods=a.get("max_periods", 600))
        r.update(amplitude=a["amplitude"], eta_in=a["eta_in"], mean=a.get("mean", 0.0))
        out["attractors"].append(r)
    out["tolerances"] = TOLERANCES
    out["versions"] = versions()
    out["model"] = "deformable, V* = 0.9 paper-fit, eta_mb = 0 (MODEL.md)"
    out["elapsed_s"] = time.time() - t0
    return _plain(out)
