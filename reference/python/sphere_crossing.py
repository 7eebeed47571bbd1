"""Investigation (not part of golden): at (gamma_0, eta) = (1, 3) the second cycle's
branch, continued in (alpha, theta), is lost at f ~ 0.05489 because the cycle reaches the
sphere (alpha_min -> 0, where theta is undefined and B ~ 1/alpha). Here the half-map Q is
continued in (X, Y) = alpha (cos 2 theta, sin 2 theta), where the sphere is the origin and
the reflection theta -> -theta is Y -> -Y (the lift index j disappears: Q_0 and Q_1 are the
same map of the plane, told apart only by the side on which the cycle passes the origin).

Field in (X, Y), with c2 = X/alpha, s2 = Y/alpha, w = 1 - (alpha/alpha_max)^2:
    X' = w c (S/alpha) X + gamma Y + gamma (w A1 - alpha B) s2 c2
    Y' = w c (S/alpha) Y - gamma X + gamma (w A1 s2^2 + alpha B c2^2)
S/alpha and alpha B are regular at alpha = 0 (S(0) = 0; alpha B -> 1/(2 (1 + f2(0)(eta-1)))),
so the field is bounded there, but it is regular (continuous) at the origin only if
A1 = alpha B(0); at eta = 3, A1 = 0.2970 and alpha B(0) = 0.3054: the fit model's field has
a bounded jump of gamma * 0.0084 at the sphere. The map Q is still continuous (a trajectory
passing at distance eps spends time O(eps) near the origin) but not smooth on the set of
cycles through the origin. Multipliers by central differences (step 1e-6, rtol 1e-12).

Run: .venv/bin/python reference/python/sphere_crossing.py [max_steps]
"""
import sys, time, math, warnings
sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parent))
import numpy as np
from scipy.integrate import ode
from vesicle_ref.analysis import maps, oscillatory
from vesicle_ref.analysis.continuation import continue_branch, newton
from vesicle_ref.analysis.field import Params, ALPHA_MAX, TWO_PI
A_SQ = math.sqrt(ALPHA_MAX)

def xy_field(p, f):
    inv_f = 1.0 / f
    def fun(s, z):
        X, Y = z
        a = math.hypot(X, Y)
        g = p.amplitude * math.sin(TWO_PI * s)
        if not a < ALPHA_MAX:
            return [math.nan, math.nan]
        a2 = a * a
        w = 1.0 - a2 / ALPHA_MAX**2
        f2 = 0.3185 + 0.6 * a2 + 14.0 * a2**3 + math.exp(124.0 * (a - 0.39))
        den = 1.0 + f2 * (p.eta - 1.0)
        f0 = (1 - a2) / (1 + a2)
        aB = f0 * (2 * a2 / (1 - a2) + (1 - a2) / (2 * den))
        # S/alpha, regular at 0: S = 30 a - 820 a^5 + 1.7 (1/sqrt(am) - 1/sqrt(am - a))
        if a > 1e-8:
            s_a = 30.0 - 820.0 * a2 * a2 + 1.7 * (1 / A_SQ - 1 / math.sqrt(ALPHA_MAX - a)) / a
            c, sn = X / a, Y / a
        else:
            s_a = 30.0 - 0.85 / ALPHA_MAX**1.5
            c, sn = 1.0, 0.0
        r = w * p.c * s_a
        dX = r * X + g * Y + g * (w * p.a1 - aB) * sn * c
        dY = r * Y - g * X + g * (w * p.a1 * sn * sn + aB * c * c)
        return [dX * inv_f, dY * inv_f]
    return fun

def flow_xy(p, f, z0, s_end=0.5):
    r = ode(xy_field(p, f)).set_integrator("dop853", rtol=1e-12, atol=1e-14, nsteps=10**7)
    r.set_initial_value(list(z0), 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        z = r.integrate(s_end)
    if not r.successful():
        raise RuntimeError("xy flow failed")
    return np.array(z)

def qxy(p, f, z):
    z1 = flow_xy(p, f, z)
    return np.array([z1[0], -z1[1]])

def problem_for(p):
    def problem(z, lam):
        f = math.exp(lam)
        q = qxy(p, f, z)
        h = 1e-6
        jac = np.zeros((2, 2))
        for k in range(2):
            e = np.zeros(2); e[k] = h
            jac[:, k] = (qxy(p, f, z + e) - qxy(p, f, z - e)) / (2 * h)
        hl = 1e-6
        gl = (qxy(p, math.exp(lam + hl), z) - qxy(p, math.exp(lam - hl), z)) / (2 * hl)
        return q - z, jac - np.eye(2), gl, jac
    return problem

def alpha_min_xy(p, f, z):
    from scipy.integrate import solve_ivp
    sol = solve_ivp(xy_field(p, f), (0, 0.5), z, method="DOP853", rtol=1e-12, atol=1e-14,
                    dense_output=True)
    zz = sol.sol(np.linspace(0, 0.5, 40001))
    return float(np.min(np.hypot(zz[0], zz[1])))

def main(argv):
    """argv: gamma_0 eta f_start alpha_guess theta_guess f_lo f_hi max_steps (defaults: the
    (1, 3) case, starting on the stable second cycle at f = 0.056)."""
    g0, eta, f0, ag, tg, f_lo, f_hi, nmax = (list(map(float, argv)) +
                                             [1.0, 3.0, 0.056, 0.3354, -0.3646, 0.03, 0.07,
                                              60][len(argv):])
    p = Params(eta=eta, amplitude=g0)
    t0 = time.time()
    y, dm, _ = newton(oscillatory.vesicle_problem(maps.FixedPointMap(p, "Q", 1)),
                      [ag, tg], math.log(f0), max_step=0.01, max_iter=60)
    z0 = np.array([y[0] * math.cos(2 * y[1]), y[0] * math.sin(2 * y[1])])
    print("start (alpha, theta)", y, "DQ_1", sorted(np.linalg.eigvals(dm).real), "z0", z0)
    prob = problem_for(p)
    g, gy, gl, jac = prob(z0, math.log(f0))
    print("xy residual at start", g, "DQ_xy eig", np.linalg.eigvals(jac))
    res = continue_branch(prob, z0, math.log(f0), math.log(f_lo), h0=0.002, h_max=0.01,
                          newton_tol=1e-9, max_newton=8, max_steps=int(nmax),
                          lam_to_param=math.exp, lam_window=(math.log(f_lo), math.log(f_hi)))
    print("status", res["status"], res["lost_reason"], "steps", res["steps"],
          round(time.time() - t0))
    for e in res["events"]:
        print("EVENT", e["type"], e["param"], e["state"], e["multipliers"], e["stable"])
    for lam, z, mx in res["samples"]:
        f = math.exp(lam)
        print(f"f {f:.7f} X {z[0]:.6f} Y {z[1]:.6f} max|mu| {mx:.4f} "
              f"alpha_min {alpha_min_xy(p, f, np.array(z)):.3e}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
