"""An independent mpmath check of the extended-precision truth (issue 28, items 2 and 3).

`crates/vesicle-truth` writes `tests/golden/truth/NAME.json`: the solution of each golden
scene at every sample and stroboscopic time, as 32-digit decimal strings, computed by
Gragg-Bulirsch-Stoer extrapolation at 128 and 192 bits with its own right-hand side (RHS).
Its self-check (the difference of those two runs) says how well that solver solved *its*
equations; it cannot say whether they are the equations of `docs/model.md`. This module
answers that with code that shares nothing with the truth crate, the Rust kernel or the
Python reference's solvers:

1. **Its own RHS** (`Rates`), written from `docs/model.md` in mpmath at `mp.dps = 40`
   (136 bits): the paper fit (S, f2, alpha_max = 0.356), the deformable model, rigid KS
   (B frozen at the file's `alpha_rest`) and Jeffery (B = f0 f1 at `alpha_rest`), with
   gamma(t) = gamma_m + gamma_0 sin(2 pi f t). It solves the *stated problem* of the truth
   file (`problem`): every number of the scene, every constant of the fit (0.356, 1.7,
   0.3185, 0.6, 0.39) and the fixed shape `alpha_rest` are the f64 values the kernel uses,
   taken exactly (`mpmath.mpf(float)` is exact); pi, sin, cos, exp and sqrt are exact to the
   working precision. It evaluates at whatever precision mpmath is set to, as
   `mpmath.odefun` needs (below).

2. **Its own solver**, `mpmath.odefun` (Taylor series: at each expansion point it takes
   `degree` Euler steps of length 2^-(prec+10) at prec * (degree + 1) bits, turns their
   finite differences into Taylor coefficients, and steps by half the radius in which the
   last coefficient is below 2^-(prec+10)), from the scene's t0 over a short span (`span`:
   the first few sample times, at most one time unit; see `SPAN`), compared with the truth
   file at every file time inside it: `short_span`. What the difference measures: the truth's
   error there (its RHS, its solver, the 32-digit strings) plus mpmath's (below 1e-40
   where the closed form can tell, below). The bound the self-test applies is 1e-25: the
   strings alone carry 5e-33 relative; the truth's self-check is at most 7.7e-22 over
   *whole* runs (up to 2600 time units), and over the first time unit its error is far
   smaller (observed 5e-33 to 1.4e-28); while any slip in the problem statement (a constant
   taken as the decimal instead of the f64, a dropped term) shows at 1e-18 or more from the
   first sample on (item 4). For the rigid and Jeffery scenes the exact solution is known in
   closed form (`fixed_shape_exact`: the shear enters only through its integral Gamma(t),
   and tan(theta) solves a Riccati equation with constant coefficients in Gamma), so there a
   third party says which side is right.

3. **The Python reference's f64 RHS against this one** (`rhs_agreement`): at 1000 random
   states (t, alpha, theta) and parameter sets (half the golden scenes' problems, half drawn
   at random: eta_in in [0.5, 10], gamma_m in [-10, 10], gamma_0 in [0, 10], f in [0, 2];
   alpha from the sphere (1e-6) to the wall (alpha_max - 1e-9), theta in [-30, 30], t in
   [0, 300]) the value of `vesicle_ref.models.NumpyRhs(model).fun` (what SciPy integrates)
   is compared with this RHS. The budget is derived per state, not guessed: `F64` re-traces
   models.py's float64 expression *in the same operation order* with a running error bound
   (value, bound): each +, -, *, / and sqrt rounds once (relative error at most
   u = 2^-53, so it adds u (|exact| + propagated) to the propagated error); each libm call
   (exp, sin, cos, pow) is taken as at most 1 ulp (<= 2u relative; glibc's table of known
   maximum errors lists at most 1 ulp for double exp, sin, cos and pow on x86-64), NumPy's
   SIMD exp (only in the fixed-shape B that `Model.build` computes with NumPy) is allowed
   4 ulp (an allowance, not a documented bound: the exp term of f2 is 3.1e-4 at alpha_rest,
   against f2 = 0.40, so the allowance moves B's budget by about 1e-19); errors propagate through each operation by a
   bound that holds beyond first order (for example |d(exp)| <= exp(a) (exp(e) - 1),
   |d(sin)| <= min(e, |cos a| e + e^2/2), |d(x/y)| <= (e_x + |x/y| e_y) / (|y| - e_y));
   math.pi and math.sqrt(0.356) enter with their exact rounding errors. The check is
   |f64 - mpmath| <= bound + 1e-35 (1 + |v|) (the last term mpmath's own rounding at 40
   digits). The bound is a worst case: the observed error is typically 20 times below it
   (median ratio 0.05, worst 0.72 at seed 28). A component at a cancellation (theta' near a
   TT fixed point, alpha' near the rest shape) has a large error in ulps of its *value*
   (up to 1e8 here) but not against the bound, which is why no fixed ulp count is used. The
   exact value that `F64` carries along (models.py's expression evaluated in mpmath) must
   equal this module's RHS to 1e-30 relative: it is the same function, so the budget is
   the budget of the quantity compared (the two trees coincide operation for operation, so
   in practice the gap is 0).

4. **A negative control**: the same short-span comparison on one scene with the fit's
   constants taken as the decimals (0.356 instead of the f64 0.35599999999999998...) must
   *fail* the 1e-25 bound by orders of magnitude: the check can see a problem-statement slip
   of one f64 rounding.

The truth crate's own RHS is not called here (nothing new is exposed from Rust): it is
compared through its trajectories, item 2.

Run `.venv/bin/python reference/python/truth_mpmath.py [NAME ...]` for a report;
`truth_selftest.py` asserts the bounds.
"""

from __future__ import annotations

import json
import math
import random
import sys
import time
from pathlib import Path

import mpmath
from mpmath import mp, mpf

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
TRUTH_DIR = REPO / "tests" / "golden" / "truth"

#: Working precision of every mpmath computation here (digits).
DPS = 40
#: The short span: the first `SPAN_SAMPLES` file times after t0, but none past t0 + `SPAN`
#: (and at least the first one). Chosen so one scene takes a few seconds.
SPAN = 1.0
SPAN_SAMPLES = 3
#: Taylor degree for mpmath.odefun. Its default (3 + 1.5 dps = 63) works at 64 x 136 bits;
#: a lower degree takes shorter steps at a lower working precision, about twice as fast here
#: for the same accuracy (the step is chosen from the last coefficient either way).
DEGREE = 30

# The paper fit's constants (docs/model.md "Shape functions"), as the f64 values the kernel
# uses: the floats below converted exactly.
ALPHA_MAX = 0.356
FIT_S1, FIT_S5, FIT_SW = 30, 820, 1.7
FIT_F0, FIT_F2, FIT_F6, FIT_E, FIT_EC = 0.3185, 0.6, 14, 124, 0.39

U = 2.0**-53  # unit roundoff of float64


def load(name_or_path) -> dict:
    """A truth file by scene name or path."""
    path = Path(name_or_path)
    if path.suffix != ".json":
        path = TRUTH_DIR / f"{name_or_path}.json"
    return json.loads(path.read_text())


def truth_files() -> list[Path]:
    return sorted(TRUTH_DIR.glob("*.json"))


# --------------------------------------------------------------------------------------
# The right-hand side, from docs/model.md, at mpmath's current precision.
# --------------------------------------------------------------------------------------


class Rates:
    """The model's RHS for a truth file's `problem`, in mpmath at the current precision.

    Call as `rates(t, y)` with `y = [alpha, theta]` (deformable) or `[theta]`. Constants
    that depend only on the problem (c, A1, 1.7 / sqrt(alpha_max), the frozen B) are
    computed once per working precision, since `mpmath.odefun` raises it during each
    Taylor expansion.
    """

    def __init__(self, problem: dict, decimal_constants: bool = False):
        # `decimal_constants` is the negative control (module doc, 4): the fit's constants as
        # the decimals of docs/model.md instead of the f64 values the stated problem holds.
        conv = (lambda x: mpf(repr(x))) if decimal_constants else mpf
        self.am, self.sw = conv(ALPHA_MAX), conv(FIT_SW)
        self.fc0, self.fc2, self.fec = conv(FIT_F0), conv(FIT_F2), conv(FIT_EC)
        self.kind = problem["model"]
        if self.kind not in ("deformable", "rigid", "jeffery"):
            raise ValueError(f"unknown model {self.kind!r}")
        if problem["eta_mb"] != 0.0 or problem["reduced_volume"] != 0.9:
            raise ValueError("the paper fit needs V* = 0.9 and eta_mb = 0")
        self.eta_in = mpf(problem["eta_in"])
        self.v_star = mpf(problem["reduced_volume"])
        self.mean = mpf(problem["mean"])
        self.amplitude = mpf(problem["amplitude"])
        self.frequency = mpf(problem["frequency"])
        self.alpha_rest = None if problem.get("alpha_rest") is None else mpf(problem["alpha_rest"])
        if self.kind != "deformable" and self.alpha_rest is None:
            raise ValueError("a fixed-shape problem needs alpha_rest")
        self._cache: dict[int, tuple] = {}

    # shape functions (docs/model.md "Shape functions", paper-fit)
    def restoring_force(self, a, inv_sqrt_wall):
        """S = 30 a - 820 a^5 - 1.7 / sqrt(alpha_max - a) + 1.7 / sqrt(alpha_max)."""
        return FIT_S1 * a - FIT_S5 * a**5 - self.sw / mp.sqrt(self.am - a) + self.sw * inv_sqrt_wall

    def f2(self, a):
        """f2 = 0.3185 + 0.6 a^2 + 14 a^6 + exp(124 (a - 0.39))."""
        return self.fc0 + self.fc2 * a**2 + FIT_F6 * a**6 + mp.exp(FIT_E * (a - self.fec))

    @staticmethod
    def f0(a):
        return (1 - a * a) / (1 + a * a)

    @staticmethod
    def f1(a):
        return 2 * a / (1 - a * a)

    def tumbling_factor(self, a):
        """B = f0 (f1 + 1 / (f1 (1 + f2 (eta_in - 1)))) (eta_mb = 0)."""
        f1 = self.f1(a)
        return self.f0(a) * (f1 + 1 / (f1 * (1 + self.f2(a) * (self.eta_in - 1))))

    def constants(self):
        key = mp.prec
        got = self._cache.get(key)
        if got is None:
            visc = 32 + 23 * self.eta_in  # + 16 eta_mb, eta_mb = 0
            a1 = mpf(30) / visc
            c = mpf(45) / (8 * mp.pi * visc * self.v_star)
            inv_sqrt_wall = 1 / mp.sqrt(self.am)
            if self.kind == "rigid":
                b = self.tumbling_factor(self.alpha_rest)
            elif self.kind == "jeffery":
                b = self.f0(self.alpha_rest) * self.f1(self.alpha_rest)
            else:
                b = None
            got = (a1, c, inv_sqrt_wall, b, 2 * mp.pi * self.frequency)
            self._cache[key] = got
        return got

    def shear(self, t, omega):
        if self.amplitude == 0:
            return self.mean
        return self.mean + self.amplitude * mp.sin(omega * t)

    def __call__(self, t, y):
        a1, c, inv_sqrt_wall, b, omega = self.constants()
        g = self.shear(t, omega)
        if self.kind == "deformable":
            a, th = y
            if not 0 < a < self.am:
                raise ValueError(f"alpha = {a} left (0, alpha_max) at t = {t}")
            cos2, sin2 = mp.cos_sin(2 * th)
            wall = 1 - (a / self.am) ** 2
            return [
                wall * (c * self.restoring_force(a, inv_sqrt_wall) + g * a1 * sin2),
                g / 2 * (-1 + self.tumbling_factor(a) * cos2),
            ]
        (th,) = y
        return [g / 2 * (-1 + b * mp.cos(2 * th))]


# --------------------------------------------------------------------------------------
# Closed form of the fixed-shape models.
# --------------------------------------------------------------------------------------


def fixed_shape_exact(problem: dict, t) -> mpf:
    """theta(t) of the rigid or Jeffery model in closed form, at the current precision.

    d theta/dt = gamma(t)/2 (-1 + B cos 2 theta). With Gamma(t) = int_t0^t gamma/2 and
    u = tan theta: du/dGamma = (B - 1) - (B + 1) u^2, a Riccati equation with constant
    coefficients. B > 1 (tank-treading), |u0| < k = sqrt((B-1)/(B+1)):
    u = k tanh(k (B+1) Gamma + atanh(u0/k)). B < 1 (tumbling), m = sqrt((1-B)/(1+B)):
    u = m tan(phi), phi = atan(u0/m) - m (1+B) Gamma, and the unwrapped angle is
    theta = phi + atan((m - 1) sin phi cos phi / (cos^2 phi + m sin^2 phi)) (continuous in
    phi, as the denominator is positive). theta0 is taken in (-pi/2, pi/2) plus n pi.
    """
    r = Rates(problem)
    _, _, _, b, omega = r.constants()
    t0, t = mpf(problem["t0"]), mpf(t)
    theta0 = mpf(problem["initial"][0])
    n = mp.floor(theta0 / mp.pi + mpf(0.5))
    base = theta0 - n * mp.pi
    gam = r.mean * (t - t0)
    if r.amplitude != 0 and r.frequency != 0:
        gam += r.amplitude * (mp.cos(omega * t0) - mp.cos(omega * t)) / omega
    gam /= 2
    u0 = mp.tan(base)
    if b > 1:
        k = mp.sqrt((b - 1) / (b + 1))
        if not abs(u0) < k:
            raise ValueError("closed form implemented for |tan theta0| < k only")
        theta = mp.atan(k * mp.tanh(k * (b + 1) * gam + mp.atanh(u0 / k)))
    elif b < 1:
        m = mp.sqrt((1 - b) / (1 + b))
        phi = mp.atan(u0 / m) - m * (1 + b) * gam
        s, c = mp.sin(phi), mp.cos(phi)
        theta = phi + mp.atan((m - 1) * s * c / (c * c + m * s * s))
    else:
        raise ValueError("B = 1 exactly")
    return theta + n * mp.pi


# --------------------------------------------------------------------------------------
# Short span: mpmath.odefun against the truth file.
# --------------------------------------------------------------------------------------


def span_times(truth: dict, span: float = SPAN, samples: int = SPAN_SAMPLES) -> list[int]:
    """Indices of the file times compared: the first `samples` after t0 within t0 + span
    (at least the first one)."""
    t0 = truth["problem"]["t0"]
    later = [i for i, t in enumerate(truth["t"]) if t > t0]
    chosen = [i for i in later[:samples] if truth["t"][i] <= t0 + span]
    return [i for i, t in enumerate(truth["t"]) if t == t0] + (chosen or later[:1])


def short_span(truth: dict, span: float = SPAN, samples: int = SPAN_SAMPLES,
               degree: int = DEGREE, decimal_constants: bool = False) -> dict:
    """mpmath.odefun from t0 to the first file times; max |mpmath - truth| per component.

    Returns name, model, times (the compared file times), max_diff per component, max_diff
    overall, and for fixed-shape models exact_vs_truth and exact_vs_mpmath (the closed
    form against each side), and seconds.
    """
    start = time.perf_counter()
    with mp.workdps(DPS):
        problem = truth["problem"]
        rates = Rates(problem, decimal_constants)
        y0 = [mpf(x) for x in problem["initial"]]
        solution = mpmath.odefun(rates, mpf(problem["t0"]), y0, degree=degree)
        comps = truth["components"]
        worst = {c: mpf(0) for c in comps}
        exact_truth = exact_mp = mpf(0) if rates.kind != "deformable" else None
        idx = span_times(truth, span, samples)
        for i in idx:
            t = truth["t"][i]
            y = solution(mpf(t))
            ref = [mpf(s) for s in truth["values"][i]]
            for c, a, b in zip(comps, y, ref):
                worst[c] = max(worst[c], abs(a - b))
            if exact_truth is not None:
                e = fixed_shape_exact(problem, t)
                exact_truth = max(exact_truth, abs(e - ref[0]))
                exact_mp = max(exact_mp, abs(e - y[0]))
        out = {
            "name": truth["name"],
            "model": rates.kind,
            "times": [truth["t"][i] for i in idx],
            "max_diff": {c: float(v) for c, v in worst.items()},
            "max_diff_all": float(max(worst.values())),
            "truth_self_check": truth["self_check"],
        }
        if exact_truth is not None:
            out["exact_vs_truth"] = float(exact_truth)
            out["exact_vs_mpmath"] = float(exact_mp)
    out["seconds"] = time.perf_counter() - start
    return out


# --------------------------------------------------------------------------------------
# models.py's float64 expression with a running error bound.
# --------------------------------------------------------------------------------------


class F64:
    """The exact value `v` of a float64 expression and a bound `e` on |fl - v|, where fl
    is what float64 arithmetic computes for it (see the module doc for the rules)."""

    __slots__ = ("v", "e")

    def __init__(self, v, e=0):
        self.v = mpf(v)
        self.e = mpf(e)

    @staticmethod
    def of(x) -> "F64":
        return x if isinstance(x, F64) else F64(x)

    @staticmethod
    def _round(v, prop, ulps=None) -> "F64":
        # one rounding of a result whose exact value is v and whose input error is prop
        rel = U if ulps is None else 2 * U * ulps
        return F64(v, prop + rel * (abs(v) + prop))

    def __add__(self, o):
        o = F64.of(o)
        return F64._round(self.v + o.v, self.e + o.e)

    __radd__ = __add__

    def __sub__(self, o):
        o = F64.of(o)
        return F64._round(self.v - o.v, self.e + o.e)

    def __rsub__(self, o):
        return F64.of(o) - self

    def __neg__(self):
        return F64(-self.v, self.e)

    def __mul__(self, o):
        o = F64.of(o)
        prop = abs(self.v) * o.e + abs(o.v) * self.e + self.e * o.e
        return F64._round(self.v * o.v, prop)

    __rmul__ = __mul__

    def __truediv__(self, o):
        o = F64.of(o)
        if not o.e < abs(o.v):
            raise ArithmeticError("divisor not bounded away from 0")
        v = self.v / o.v
        prop = (self.e + abs(v) * o.e) / (abs(o.v) - o.e)
        return F64._round(v, prop)

    def __rtruediv__(self, o):
        return F64.of(o) / self

    def __pow__(self, n):
        # Python float ** int calls libm pow: 1 ulp
        a = abs(self.v) + self.e
        prop = n * a ** (n - 1) * self.e
        return F64._round(self.v**n, prop, ulps=1)

    def sqrt(self):
        if not self.e < self.v:
            raise ArithmeticError("sqrt argument not bounded away from 0")
        v = mp.sqrt(self.v)
        return F64._round(v, self.e / (v + mp.sqrt(self.v - self.e)))

    def exp(self, ulps=1):
        v = mp.exp(self.v)
        return F64._round(v, v * mp.expm1(self.e), ulps=ulps)

    def sin(self):
        v = mp.sin(self.v)
        prop = min(self.e, abs(mp.cos(self.v)) * self.e + self.e**2 / 2)
        return F64._round(v, prop, ulps=1)

    def cos(self):
        v = mp.cos(self.v)
        prop = min(self.e, abs(mp.sin(self.v)) * self.e + self.e**2 / 2)
        return F64._round(v, prop, ulps=1)


def _rounded(x: float, exact) -> F64:
    """A float64 constant that stands for `exact` (math.pi, math.sqrt(0.356))."""
    return F64(exact, abs(mpf(x) - exact))


def f64_shear(t, mean, amplitude, frequency):
    """models.shear_rate: mean + amplitude * sin(2.0 * math.pi * frequency * t)."""
    pi = _rounded(math.pi, mp.pi)
    two_pi = F64(2 * pi.v, 2 * pi.e)  # 2.0 * math.pi is exact
    return F64(mean) + F64(amplitude) * (((two_pi * F64(frequency)) * F64(t)).sin())


def f64_f2(alpha, exp_ulps=1):
    """models.f2: 0.3185 + 0.6 alpha^2 + 14 alpha^6 + exp(124 (alpha - 0.39))."""
    a = F64(alpha)
    growth = (F64(124.0) * (a - F64(0.39))).exp(exp_ulps)
    return ((F64(0.3185) + F64(0.6) * a**2) + F64(14.0) * a**6) + growth


def f64_b(alpha, eta_in, exp_ulps=1):
    """models.tank_treading_factor = ks_factor(alpha, 1 + f2 (eta_in - 1))."""
    a = F64(alpha)
    d = F64(1.0) + f64_f2(alpha, exp_ulps) * (F64(eta_in) - F64(1.0))
    fo = (F64(1.0) - a**2) / (F64(1.0) + a**2)
    fi = (F64(2.0) * a) / (F64(1.0) - a**2)
    return fo * (fi + F64(1.0) / (fi * d))


def f64_jeffery(alpha):
    a = F64(alpha)
    fo = (F64(1.0) - a**2) / (F64(1.0) + a**2)
    fi = (F64(2.0) * a) / (F64(1.0) - a**2)
    return fo * fi


def f64_deformable(t, alpha, theta, eta_in, mean, amplitude, frequency):
    """models.deformable_rates with Model.build's c and A1, traced with error bounds."""
    pi = _rounded(math.pi, mp.pi)
    eta = F64(eta_in)
    visc = (F64(32.0) + F64(23.0) * eta) + F64(16.0) * F64(0.0)
    c = F64(45.0) / (((F64(8.0) * pi) * visc) * F64(0.9))
    a1 = F64(30.0) / visc
    g = f64_shear(t, mean, amplitude, frequency)
    a = F64(alpha)
    sqrt_wall = _rounded(math.sqrt(ALPHA_MAX), mp.sqrt(mpf(ALPHA_MAX)))
    s = (F64(30.0) * a - F64(820.0) * a**5) - F64(1.7) / (F64(ALPHA_MAX) - a).sqrt()
    s = s + F64(1.7) / sqrt_wall
    b = f64_b(alpha, eta_in)
    two_theta = F64(2.0) * F64(theta)
    wall = F64(1.0) - (a / F64(ALPHA_MAX)) ** 2
    da = wall * (c * s + (g * a1) * two_theta.sin())
    dth = (F64(0.5) * g) * (F64(-1.0) + b * two_theta.cos())
    return [da, dth]


def f64_fixed(t, theta, b: F64, mean, amplitude, frequency):
    """models.fixed_shape_rate = theta_rate(theta, B, shear_rate(t))."""
    g = f64_shear(t, mean, amplitude, frequency)
    return [(F64(0.5) * g) * (F64(-1.0) + b * (F64(2.0) * F64(theta)).cos())]


# --------------------------------------------------------------------------------------
# RHS agreement with vesicle_ref.models.
# --------------------------------------------------------------------------------------


def _python_rhs(problem: dict):
    sys.path.insert(0, str(HERE))
    from vesicle_ref import models

    vesicle = models.Vesicle(problem["reduced_volume"], problem["eta_in"], problem["eta_mb"],
                             problem["model"])
    shear = models.Shear(problem["mean"], problem["amplitude"], problem["frequency"])
    model = models.Model.build(vesicle, shear)
    if model.fixed_alpha is not None and problem.get("alpha_rest") is not None:
        if model.fixed_alpha != problem["alpha_rest"]:
            raise AssertionError(
                f"models.rest_shape() = {model.fixed_alpha!r} is not the truth's alpha_rest "
                f"{problem['alpha_rest']!r}"
            )
    return model, models.NumpyRhs(model)


def random_states(n: int = 1000, seed: int = 28) -> list[tuple[dict, float, list[float]]]:
    """(problem, t, y) triples: every other one on a golden scene's problem, the rest on a
    random parameter set; a tenth of the alphas near the wall, a tenth near the sphere."""
    rng = random.Random(seed)
    scenes = [load(p)["problem"] for p in truth_files()]
    rest = next(p["alpha_rest"] for p in scenes if p.get("alpha_rest") is not None)
    out = []
    for k in range(n):
        if k % 2 == 0 and scenes:
            problem = dict(scenes[(k // 2) % len(scenes)])
        else:
            kind = rng.choice(["deformable", "deformable", "rigid", "jeffery"])
            problem = {
                "model": kind, "eta_in": rng.uniform(0.5, 10.0), "eta_mb": 0.0,
                "reduced_volume": 0.9, "mean": rng.uniform(-10, 10),
                "amplitude": rng.choice([0.0, rng.uniform(0, 10)]),
                "frequency": rng.choice([0.0, rng.uniform(0, 2)]),
                "alpha_rest": rest if kind != "deformable" else None,
            }
        t = rng.uniform(0, 300)
        theta = rng.uniform(-30, 30)
        if problem["model"] == "deformable":
            r = rng.random()
            if r < 0.1:
                alpha = ALPHA_MAX - 10 ** rng.uniform(-9, -2)
            elif r < 0.2:
                alpha = 10 ** rng.uniform(-6, -2)
            else:
                alpha = rng.uniform(1e-3, ALPHA_MAX - 1e-3)
            out.append((problem, t, [alpha, theta]))
        else:
            out.append((problem, t, [theta]))
    return out


def rhs_agreement(n: int = 1000, seed: int = 28) -> dict:
    """This RHS against vesicle_ref.models' f64 RHS at `n` random states (module doc, 3).

    Returns n, the count over budget, the worst |f64 - mpmath| / budget, the median of that
    ratio, the worst error in ulps of the value, the worst absolute error and budget, the
    worst relative gap between models.py's exact expression tree and this RHS, and seconds.
    """
    start = time.perf_counter()
    ratios, over, worst_ulps, worst_abs, worst_budget, tree_gap = [], [], 0.0, 0.0, 0.0, mpf(0)
    built = {}
    with mp.workdps(DPS):
        for problem, t, y in random_states(n, seed):
            key = tuple(sorted((k, v) for k, v in problem.items() if k != "statement"
                               and not isinstance(v, list)))
            if key not in built:
                built[key] = (_python_rhs(problem), Rates(problem))
            (model, rhs), rates = built[key]
            f64 = [float(v) for v in rhs.fun(t, y)]
            mine = rates(mpf(t), [mpf(v) for v in y])
            if problem["model"] == "deformable":
                traced = f64_deformable(t, y[0], y[1], problem["eta_in"], problem["mean"],
                                        problem["amplitude"], problem["frequency"])
            else:
                # Model.build computes B with NumPy (exp through its SIMD kernels: 4 ulp)
                b = (f64_b(model.fixed_alpha, problem["eta_in"], exp_ulps=4)
                     if problem["model"] == "rigid" else f64_jeffery(model.fixed_alpha))
                if float(model.parameters[0]) != model.parameters[0]:
                    raise AssertionError("B is not a float")
                traced = f64_fixed(t, y[0], b, problem["mean"], problem["amplitude"],
                                   problem["frequency"])
            for x, m, tr in zip(f64, mine, traced):
                err = abs(mpf(x) - m)
                budget = tr.e + mpf(10) ** -35 * (1 + abs(m))
                ratio = float(err / budget)
                ratios.append(ratio)
                if ratio > 1:
                    over.append((problem["model"], t, y, x, float(m), float(budget)))
                if m != 0:
                    ulp = math.ulp(abs(float(m))) if float(m) != 0 else 5e-324
                    worst_ulps = max(worst_ulps, float(err) / ulp)
                worst_abs = max(worst_abs, float(err))
                worst_budget = max(worst_budget, float(budget))
                tree_gap = max(tree_gap, abs(tr.v - m) / max(abs(m), mpf(10) ** -30))
    ratios.sort()
    return {
        "n": n,
        "components": len(ratios),
        "over_budget": over,
        "worst_ratio": ratios[-1],
        "median_ratio": ratios[len(ratios) // 2],
        "worst_ulps": worst_ulps,
        "worst_abs": worst_abs,
        "worst_budget": worst_budget,
        "tree_gap": float(tree_gap),
        "seconds": time.perf_counter() - start,
    }


def main(argv: list[str]) -> int:
    names = argv or [p.stem for p in truth_files()]
    for name in names:
        r = short_span(load(name))
        extra = ""
        if "exact_vs_truth" in r:
            extra = (f"  closed form: vs truth {r['exact_vs_truth']:.1e}, "
                     f"vs mpmath {r['exact_vs_mpmath']:.1e}")
        print(f"{r['name']:22s} t0..{r['times'][-1]:<5g} ({len(r['times'])} times)  "
              f"max|mpmath - truth| {r['max_diff_all']:.2e}  ({r['seconds']:.1f} s){extra}")
    a = rhs_agreement()
    print(f"RHS vs vesicle_ref.models: {a['components']} components at {a['n']} states, "
          f"{len(a['over_budget'])} over budget, worst error/budget {a['worst_ratio']:.3f}, "
          f"median {a['median_ratio']:.3g}, worst {a['worst_ulps']:.1f} ulp of the value, "
          f"tree gap {a['tree_gap']:.1e} ({a['seconds']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
