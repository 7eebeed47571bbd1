//! Closed-form solutions of the conformance problems, evaluated to (nearly) full `f64`
//! accuracy: what needs more than `f64` (periods, phases, the orbit of a rounded initial
//! state) is done in double-double arithmetic ([`Dd`]), the rest in `f64` where every
//! operation is well conditioned.
//!
//! Each function solves the problem the kernel integrates, with its coefficients and initial
//! values as the `f64` numbers the problem module gives them (e.g. Kepler's orbit is the one
//! of the rounded initial state, not of the decimal eccentricity).

/// A double-double number `hi + lo` (|lo| <= ulp(hi)/2): about 106 significant bits.
/// Only what the closed forms need: sum, product, quotient and square root, each accurate to
/// a few units of 2^-104 (Dekker; Bailey's QD).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dd {
    /// Leading part.
    pub hi: f64,
    /// Trailing part.
    pub lo: f64,
}

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    let lo = (a - (s - bb)) + (b - bb);
    Dd { hi: s, lo }
}

fn quick_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    Dd {
        hi: s,
        lo: b - (s - a),
    }
}

fn two_prod(a: f64, b: f64) -> Dd {
    let p = a * b;
    Dd {
        hi: p,
        lo: a.mul_add(b, -p),
    }
}

impl Dd {
    /// An `f64`, exactly.
    pub const fn of(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
    /// Rounded to the nearest `f64`.
    pub fn f64(self) -> f64 {
        self.hi + self.lo
    }
    /// `self + o`.
    pub fn plus(self, o: Dd) -> Dd {
        let s = two_sum(self.hi, o.hi);
        let t = two_sum(self.lo, o.lo);
        let u = quick_two_sum(s.hi, s.lo + t.hi);
        quick_two_sum(u.hi, u.lo + t.lo)
    }
    /// `-self`.
    pub fn negated(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    /// `self - o`.
    pub fn minus(self, o: Dd) -> Dd {
        self.plus(o.negated())
    }
    /// `self * o`.
    pub fn times(self, o: Dd) -> Dd {
        let p = two_prod(self.hi, o.hi);
        quick_two_sum(p.hi, p.lo + (self.hi * o.lo + self.lo * o.hi))
    }
    /// `self / o` (one Newton correction of the `f64` quotient).
    pub fn over(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.minus(o.times(Dd::of(q1)));
        let q2 = r.hi / o.hi;
        let r = r.minus(o.times(Dd::of(q2)));
        let q3 = r.hi / o.hi;
        quick_two_sum(q1, q2).plus(Dd::of(q3))
    }
    /// `sqrt(self)` (one Newton correction of the `f64` root), `self > 0`.
    pub fn sqrt(self) -> Dd {
        let x = self.hi.sqrt();
        let r = self.minus(two_prod(x, x));
        quick_two_sum(x, r.hi / (2.0 * x))
    }
    /// `floor(self)` as an `f64` (an integer).
    fn floor(self) -> f64 {
        let f = self.hi.floor();
        if f == self.hi {
            f + self.lo.floor()
        } else {
            f
        }
    }
}

/// pi as a double-double (pi = 3.14159265358979323846264338327950288...).
pub const PI: Dd = Dd {
    hi: std::f64::consts::PI,
    lo: 1.224_646_799_147_353_2e-16,
};

/// ln 5 as a double-double (ln 5 = 1.6094379124341003746007593332261876..., mpmath at 40
/// digits: a mathematical constant, not a solver's output).
pub const LN_5: Dd = Dd {
    hi: 1.609_437_912_434_100_3,
    lo: 9.280_081_691_085_902e-17,
};

/// `x mod period`, in `[0, period)`, in double-double.
fn reduce(x: Dd, period: Dd) -> Dd {
    let k = x.over(period).floor();
    let r = x.minus(period.times(Dd::of(k)));
    if r.hi < 0.0 {
        r.plus(period)
    } else {
        r
    }
}

/// A5, `y' = (y - t)/(y + t)`, `y(0) = 4`, at `t = 20`. In polar coordinates `(t, y) = r (cos
/// phi, sin phi)` the equation is `d(ln r + phi) = 0`, so `ln r + phi = ln 4 + pi/2`; at
/// `t = 20`, `r^2 = 400 + y^2`, and `y` solves
/// `g(y) = 1/2 ln1p(y^2/400) + atan(y/20) - (pi/2 - ln 5) = 0`
/// (`ln r - ln 4 = ln 5 + 1/2 ln1p(y^2/400)`). The constant is formed in double-double
/// (pi/2 and ln 5 cancel to -0.0386) so that `g` is evaluated to ~1e-17 and Newton's root
/// (`g' = (y + 20)/(400 + y^2)`, about 0.048) is accurate to a few 1e-16.
pub fn a5() -> f64 {
    let c = PI.times(Dd::of(0.5)).minus(LN_5).f64();
    let g = |y: f64| 0.5 * (y * y / 400.0).ln_1p() + (y / 20.0).atan() - c;
    let mut y = -0.8_f64;
    for _ in 0..60 {
        let dy = g(y) * (400.0 + y * y) / (y + 20.0);
        y -= dy;
        if dy.abs() <= 1e-17 {
            break;
        }
    }
    y
}

/// B2, the linear chain `y' = A y` with eigenvalues 0, -1, -3: from `y(0) = (2, 0, 1)`,
/// `y(t) = (1, 1, 1) + e^-t/2 (1, 0, -1) + e^-3t/2 (1, -2, 1)`.
pub fn b2(t: f64) -> [f64; 3] {
    let (e1, e3) = ((-t).exp(), (-3.0 * t).exp());
    [
        1.0 + 0.5 * e1 + 0.5 * e3,
        1.0 - e3,
        1.0 - 0.5 * e1 + 0.5 * e3,
    ]
}

/// B4 of Hull, Enright, Fellen and Sedgwick (1972): in polar coordinates of `(y1, y2)` the
/// system is `r' = -y3`, `phi' = 1`, `y3' = cos phi`, so from `(3, 0, 0)`:
/// `phi = t`, `y3 = sin t`, `r = 2 + cos t`.
pub fn b4(t: f64) -> [f64; 3] {
    let (s, c) = t.sin_cos();
    let r = 2.0 + c;
    [r * c, r * s, s]
}

/// B5, `(sn, cn, dn)(u | m)` for `0 <= m < 1` (the problem's `m` is the `f64` 0.51).
///
/// The quarter period `K = pi/(2 AGM(1, sqrt(1 - m)))` and the reduction of `u` to `[0, K]`
/// (by `sn(u + 2K) = -sn u`, `cn(u + 2K) = -cn u`, `dn(u + 2K) = dn u` and the reflection
/// `u -> 2K - u`) are done in double-double, so that `u = 20` costs no accuracy; the reduced
/// argument is then evaluated in `f64` by the descending AGM (Abramowitz & Stegun 16.4).
pub fn jacobi_sn_cn_dn(u: f64, m: f64) -> [f64; 3] {
    let one = Dd::of(1.0);
    let kp = one.minus(Dd::of(m)).sqrt();
    let (mut a, mut b) = (one, kp);
    for _ in 0..40 {
        let an = a.plus(b).times(Dd::of(0.5));
        let bn = a.times(b).sqrt();
        let done = (an.minus(bn)).hi.abs() <= 1e-32;
        a = an;
        b = bn;
        if done {
            break;
        }
    }
    let k = PI.over(a.times(Dd::of(2.0)));
    let two_k = k.times(Dd::of(2.0));
    let mut w = reduce(Dd::of(u), two_k.times(Dd::of(2.0)));
    let (mut s_sign, mut c_sign) = (1.0, 1.0);
    if w.minus(two_k).hi >= 0.0 {
        w = w.minus(two_k);
        s_sign = -s_sign;
        c_sign = -c_sign;
    }
    if w.minus(k).hi > 0.0 {
        w = two_k.minus(w);
        c_sign = -c_sign;
    }
    let [s, c, d] = sn_cn_dn_agm(w.f64(), m);
    [s_sign * s, c_sign * c, d]
}

/// `(sn, cn, dn)(u | m)` by the descending AGM (A&S 16.4.2-16.4.4), for moderate `u`.
fn sn_cn_dn_agm(u: f64, m: f64) -> [f64; 3] {
    if m == 0.0 {
        return [u.sin(), u.cos(), 1.0];
    }
    let mut a = vec![1.0_f64];
    let mut c = vec![m.sqrt()];
    let mut b = (1.0 - m).sqrt();
    while c.last().copied().unwrap_or(0.0).abs() > f64::EPSILON * 1e-3 && a.len() < 30 {
        let an = 0.5 * (a[a.len() - 1] + b);
        let cn = 0.5 * (a[a.len() - 1] - b);
        b = (a[a.len() - 1] * b).sqrt();
        a.push(an);
        c.push(cn);
    }
    let n = a.len() - 1;
    let mut phi = 2f64.powi(n as i32) * a[n] * u;
    for i in (1..=n).rev() {
        phi = 0.5 * (phi + (c[i] / a[i] * phi.sin()).asin());
    }
    let (s, co) = phi.sin_cos();
    // dn = sqrt(1 - m sn^2) (dn > 0 for m < 1): better conditioned than A&S's
    // cos(phi_0)/cos(phi_1 - phi_0).
    [s, co, (1.0 - m * s * s).sqrt()]
}

/// The Kepler problem D1-D5 at time `t` from the perihelion state
/// `(x0, 0, 0, v0)`, the rounded `f64` initial state of the problem ([`kepler_state`]).
///
/// The orbit's elements are computed from the state in double-double: energy
/// `E = v0^2/2 - 1/x0`, semi-major axis `a = -1/(2E)`, eccentricity `e = 1 - x0/a`, mean
/// motion `n = a^(-3/2)`; the mean anomaly `M = n t` is reduced mod 2 pi in double-double,
/// and Kepler's equation `E - e sin E = M` is solved by Newton in `f64` to its last bit
/// (`|dE| <= ulp(M)/(1 - e cos E)`). Then
/// `x = a (cos E - e)`, `y = a sqrt(1 - e^2) sin E`,
/// `x' = -a n sin E/(1 - e cos E)`, `y' = a n sqrt(1 - e^2) cos E/(1 - e cos E)`.
///
/// The rounding of `1 - e` and `sqrt((1 + e)/(1 - e))` changes the orbit: at `t = 20` the
/// solution from the rounded state differs from the one of the decimal eccentricity by up to
/// 1.4e-14 (D5), far more than the round-off of either; [`kepler_decimal`] gives the latter.
pub fn kepler_state(x0: f64, v0: f64, t: f64) -> [f64; 4] {
    kepler(Dd::of(x0), Dd::of(v0), t)
}

/// The Kepler problem with the decimal eccentricity `tenths / 10` exactly (`a = 1`, `n = 1`),
/// the problem the published D values solve.
pub fn kepler_decimal(tenths: u32, t: f64) -> [f64; 4] {
    let one = Dd::of(1.0);
    let e = Dd::of(f64::from(tenths)).over(Dd::of(10.0));
    let x0 = one.minus(e);
    let v0 = one.plus(e).over(x0).sqrt();
    kepler(x0, v0, t)
}

fn kepler(x0: Dd, v0: Dd, t: f64) -> [f64; 4] {
    let energy = v0.times(v0).times(Dd::of(0.5)).minus(Dd::of(1.0).over(x0));
    let a = Dd::of(-1.0).over(energy.times(Dd::of(2.0)));
    let e = Dd::of(1.0).minus(x0.over(a));
    let n = Dd::of(1.0).over(a.times(a.sqrt()));
    let mean = reduce(n.times(Dd::of(t)), PI.times(Dd::of(2.0))).f64();
    let (af, ef, nf) = (a.f64(), e.f64(), n.f64());
    let mut big_e = if ef > 0.8 { std::f64::consts::PI } else { mean };
    for _ in 0..100 {
        let (s, c) = big_e.sin_cos();
        let d = (big_e - ef * s - mean) / (1.0 - ef * c);
        big_e -= d;
        if d.abs() <= 1e-17 * big_e.abs().max(1.0) {
            break;
        }
    }
    let (s, c) = big_e.sin_cos();
    let q = Dd::of(1.0).minus(e.times(e)).sqrt().f64();
    let den = 1.0 - ef * c;
    [
        af * (c - ef),
        af * q * s,
        -af * nf * s / den,
        af * nf * q * c / den,
    ]
}

/// E1, `y'' + y'/x + (1 - 1/(4 x^2)) y = 0` with `x = t + 1`: Bessel's equation of order 1/2,
/// solved by `s(x) = g sin x`, `c(x) = g cos x`, `g = sqrt(2/(pi x))`. The coefficients of the
/// rounded initial values (`y(0) = J_1/2(1)` to 16 digits) are fitted at `x = 1` through the
/// Wronskian `s c' - s' c = -g^2`; returns `(y, y')` at `t`.
pub fn e1(y0: [f64; 2], t: f64) -> [f64; 2] {
    let basis = |x: f64| {
        let g = (2.0 / (std::f64::consts::PI * x)).sqrt();
        let dg = -g / (2.0 * x);
        let (sn, cs) = x.sin_cos();
        // (s, s', c, c')
        (g * sn, dg * sn + g * cs, g * cs, dg * cs - g * sn)
    };
    let (s, ds, c, dc) = basis(1.0);
    let w = s * dc - ds * c;
    let ca = (y0[0] * dc - y0[1] * c) / w;
    let cb = (s * y0[1] - ds * y0[0]) / w;
    let (s, ds, c, dc) = basis(t + 1.0);
    [ca * s + cb * c, ca * ds + cb * dc]
}

/// E4, `y1' = y2`, `y2' = a - b y2^2` from `(30, 0)`: `y2 = sqrt(a/b) tanh(sqrt(a b) t)`,
/// `y1 = 30 + ln cosh(sqrt(a b) t)/b`.
pub fn e4(a: f64, b: f64, t: f64) -> [f64; 2] {
    let w = (a * b).sqrt() * t;
    [30.0 + w.cosh().ln() / b, (a / b).sqrt() * w.tanh()]
}

/// E5 at `t = 20`: `asinh(y2)' = 1/(25 - t)`, so `y2 = (u - 1/u)/2` with `u = 25/(25 - t) = 5`
/// (`y2 = 2.4`) and `y1 = 12.5 ln 5 - 6` (formed in double-double).
pub fn e5_at_20() -> [f64; 2] {
    let y1 = LN_5.times(Dd::of(12.5)).minus(Dd::of(6.0)).f64();
    [y1, 2.4]
}
