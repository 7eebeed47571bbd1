"""vesicle_ks: generalized Keller-Skalak dynamics of fluid vesicles in steady and oscillatory
shear flow, from Python (the Rust kernel of the vesicle-ks workspace, built with maturin).

Two state variables, the Taylor deformation ``alpha`` and the inclination angle ``theta``,
driven by the shear ``gamma(t) = gamma_m + gamma_0 sin(2 pi f t)``. A scene (the JSON schema
of the repository's README, as a dict, a JSON string, a path or a :class:`Scene`) describes
one experiment::

    import vesicle_ks
    traj = vesicle_ks.run({
        "vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "shape": "deformable"},
        "flow": {"amplitude": 1.0, "frequency": 0.1},
        "initial": {"alpha": 0.325, "theta": 0.0},
        "time": {"end": 100.0, "samples": 201},
        "integrator": {"method": "dop853", "rtol": 1e-9, "atol": 1e-11},
    })
    traj.theta[-1], traj.strobe_theta, traj.stats

Functions: :func:`run`, :func:`run_many` (parallel, GIL released, input order, the same bits
for any thread count), :func:`steady`, :func:`geometry`, and the analyses
:func:`strobe_fixed_points`, :func:`attractors`, :func:`rotation_number`, :func:`fold`,
:func:`distribution` (each returns the matching CLI command's JSON document as Python
objects, computed by the same Rust code, with the GIL released), and :func:`sweep`
(a parameter sweep into Parquet shards, on this machine or on a Dask cluster). Classes: :class:`Scene`,
:class:`Trajectory` (both pickle). Errors: ``ValueError`` for invalid input (the CLI's
messages), :class:`IntegrationError` (a ``RuntimeError`` with ``t`` and ``state``) for a
numerical failure, :class:`WorkLimitError` (a ``ValueError``) when a call's estimated work
exceeds its ``max_work`` bound (default 1e8 integrator steps, a few minutes). Every
trajectory carries the estimate of its global error (``Trajectory.accuracy``) and its
``warnings``; a warning is also issued as :class:`AccuracyWarning`.
"""

from ._vesicle_ks import (
    AccuracyWarning,
    IntegrationError,
    WorkLimitError,
    Scene,
    Trajectory,
    __version__,
    attractors,
    distribution,
    fold,
    geometry,
    rotation_number,
    run,
    run_many,
    steady,
    strobe_fixed_points,
)
from ._sweep import sweep

__all__ = [
    "AccuracyWarning",
    "IntegrationError",
    "WorkLimitError",
    "Scene",
    "Trajectory",
    "__version__",
    "attractors",
    "distribution",
    "fold",
    "geometry",
    "rotation_number",
    "run",
    "run_many",
    "steady",
    "strobe_fixed_points",
    "sweep",
]
