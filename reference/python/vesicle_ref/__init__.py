"""Python reference of vesicle-ks: the generalized Keller-Skalak models in NumPy and JAX,
integrated by SciPy and diffrax, for the Rust kernel's golden and cross-check tests.

`solve.solve` is the entry point the Rust bridge calls; `models` holds the equations.

Importing the package pins the SIMD level that NumPy's and XLA's elementary functions
dispatch to (`SIMD_LEVEL`), before either library is imported. Their vectorised sin/cos/exp
differ by an ulp or so between instruction sets (NumPy uses other kernels on AVX-512
machines than on AVX2 ones), so without the pin the same scene, the same package versions
and the same script give golden files that differ in the last digit, and in the solvers'
step counts, from one machine kind to the next. With it, every x86-64 machine that has
AVX2 and FMA (x86-64-v3) computes the same floats; the level is part of every result's
`versions`, so a golden made elsewhere says so.
"""

import os as _os
import platform as _platform


def _pin_simd_level() -> str:
    """Restrict NumPy's CPU dispatch to x86-64-v3 and XLA's to AVX2 where the CPU has them.

    A value the user set already (`NPY_ENABLE_CPU_FEATURES`, `--xla_cpu_max_isa` in
    `XLA_FLAGS`) is kept. Returns a short description of the level in force.
    """
    if _platform.machine().lower() not in ("x86_64", "amd64"):
        return f"native ({_platform.machine()})"
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            flags = next((line.split(":", 1)[1].split() for line in f if line.startswith("flags")), [])
    except OSError:
        flags = []
    if not {"avx2", "fma"} <= set(flags):
        return "native (no AVX2+FMA)"
    _os.environ.setdefault("NPY_ENABLE_CPU_FEATURES", "X86_V3")
    xla = _os.environ.get("XLA_FLAGS", "")
    if "--xla_cpu_max_isa" not in xla:
        _os.environ["XLA_FLAGS"] = f"{xla} --xla_cpu_max_isa=AVX2".strip()
    numpy_level = _os.environ["NPY_ENABLE_CPU_FEATURES"]
    xla_level = next(
        (a.split("=", 1)[1] for a in _os.environ["XLA_FLAGS"].split() if a.startswith("--xla_cpu_max_isa=")),
        "?",
    )
    return f"numpy {numpy_level}, xla {xla_level}"


#: The SIMD level NumPy and XLA were pinned to (see the module docs).
SIMD_LEVEL = _pin_simd_level()
