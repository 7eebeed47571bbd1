//! The conformance problems of `CONFORMANCE.md` as [`VectorField`]s with analytic Jacobians,
//! and their reference values at the end of the span.
//!
//! **B4.** `CONFORMANCE.md` transcribes B4 as `y1' = (-y2 - y1 y3)/r`, `y2' = (y1 - y2 y3)/r`;
//! the published values it quotes belong to the system of Hull, Enright, Fellen and Sedgwick
//! (1972) and Burkardt's `test_ode`, `y1' = -y2 - y1 y3/r`, `y2' = y1 - y2 y3/r`,
//! `y3' = y1/r`, whose solution is closed-form ([`super::exact::b4`]); that system is the one
//! implemented here.

use super::exact;
use std::sync::atomic::{AtomicU64, Ordering};
use vesicle_ks::model::{DomainViolation, VectorField};

/// Where a reference component comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ref {
    /// Computed here from the closed-form solution ([`exact`]).
    Exact(f64),
    /// A value quoted in `CONFORMANCE.md` (its text, so that its printed digits are known).
    Published(&'static str),
    /// A published value that the file calls accurate in absolute terms only (~1e-16).
    PublishedAbsolute(&'static str),
}

impl Ref {
    /// The value.
    pub fn value(&self) -> f64 {
        match self {
            Ref::Exact(v) => *v,
            Ref::Published(s) | Ref::PublishedAbsolute(s) => {
                s.parse().expect("published values are decimal literals")
            }
        }
    }
    /// The reference's own accuracy (absolute): 4 ulp for a closed form evaluated in `f64`,
    /// one unit of the last printed digit for a published value, and additionally 1e-16 for
    /// one the file calls accurate only absolutely.
    pub fn floor(&self) -> f64 {
        match self {
            Ref::Exact(v) => 4.0 * f64::EPSILON * v.abs(),
            Ref::Published(s) => last_digit_unit(s),
            Ref::PublishedAbsolute(s) => last_digit_unit(s) + 1e-16,
        }
    }
    /// `exact`, `published` or `published-absolute`.
    pub fn source(&self) -> &'static str {
        match self {
            Ref::Exact(_) => "exact",
            Ref::Published(_) => "published",
            Ref::PublishedAbsolute(_) => "published-absolute",
        }
    }
}

/// One unit in the last printed digit of a decimal literal (`0.8333360770334713e-13` ->
/// 1e-29).
pub fn last_digit_unit(s: &str) -> f64 {
    let (mantissa, exp) = match s.find(['e', 'E']) {
        Some(i) => (&s[..i], s[i + 1..].parse::<i32>().unwrap_or(0)),
        None => (s, 0),
    };
    let decimals = mantissa.find('.').map_or(0, |i| mantissa.len() - i - 1) as i32;
    10f64.powi(exp - decimals)
}

/// Whether a problem is in the non-stiff (DETEST) or the stiff set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Set {
    /// DETEST, explicit methods.
    NonStiff,
    /// The Bari test set, implicit methods.
    Stiff,
}

/// One initial-value problem on `[0, t_end]`.
pub struct Problem<const N: usize> {
    /// DETEST / test-set name.
    pub id: &'static str,
    /// Which set.
    pub set: Set,
    /// End of the span.
    pub t_end: f64,
    /// Initial state.
    pub y0: [f64; N],
    /// Right-hand side.
    pub f: fn(f64, &[f64; N]) -> [f64; N],
    /// Its Jacobian.
    pub jac: fn(f64, &[f64; N]) -> [[f64; N]; N],
    /// `y(t_end)`.
    pub reference: [Ref; N],
    /// `atol / rtol` for this problem.
    pub atol_per_rtol: f64,
    /// What a reader of the row should know about its reference.
    pub note: &'static str,
}

const NAMES: [&str; 8] = ["y1", "y2", "y3", "y4", "y5", "y6", "y7", "y8"];

/// A problem as a [`VectorField`], counting its right-hand-side and Jacobian evaluations
/// (so that a failed run still reports its work).
pub struct Counted<'a, const N: usize> {
    problem: &'a Problem<N>,
    /// Right-hand-side evaluations so far.
    pub rhs: AtomicU64,
    /// Jacobian evaluations so far.
    pub jac: AtomicU64,
}

impl<'a, const N: usize> Counted<'a, N> {
    /// The problem, counters at zero.
    pub fn new(problem: &'a Problem<N>) -> Self {
        Self {
            problem,
            rhs: AtomicU64::new(0),
            jac: AtomicU64::new(0),
        }
    }
}

impl<const N: usize> VectorField<N> for Counted<'_, N> {
    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        self.rhs.fetch_add(1, Ordering::Relaxed);
        (self.problem.f)(t, y)
    }
    fn jacobian(&self, t: f64, y: &[f64; N]) -> [[f64; N]; N] {
        self.jac.fetch_add(1, Ordering::Relaxed);
        (self.problem.jac)(t, y)
    }
    fn domain_violation(&self, y: &[f64; N]) -> Option<DomainViolation> {
        (!y.iter().all(|v| v.is_finite())).then_some(DomainViolation::NonFinite)
    }
    fn observe(&self, y: &[f64; N]) -> (f64, f64) {
        (y[0], 0.0)
    }
    fn names(&self) -> [&'static str; N] {
        std::array::from_fn(|i| NAMES[i])
    }
}

fn exact<const N: usize>(y: [f64; N]) -> [Ref; N] {
    y.map(Ref::Exact)
}

// ---- DETEST A: scalar ----

/// A1-A5.
pub fn a_problems() -> Vec<Problem<1>> {
    type F = fn(f64, &[f64; 1]) -> [f64; 1];
    type J = fn(f64, &[f64; 1]) -> [[f64; 1]; 1];
    fn p(
        id: &'static str,
        y0: f64,
        f: F,
        jac: J,
        reference: Ref,
        note: &'static str,
    ) -> Problem<1> {
        Problem {
            id,
            set: Set::NonStiff,
            t_end: 20.0,
            y0: [y0],
            f,
            jac,
            reference: [reference],
            atol_per_rtol: 1e-3,
            note,
        }
    }
    vec![
        p(
            "A1",
            1.0,
            |_, y| [-y[0]],
            |_, _| [[-1.0]],
            Ref::Exact((-20f64).exp()),
            "exp(-20); the published table value 2.061153353012535e-09 is off by 2.7e-16",
        ),
        p(
            "A2",
            1.0,
            |_, y| [-0.5 * y[0] * y[0] * y[0]],
            |_, y| [[-1.5 * y[0] * y[0]]],
            Ref::Exact(1.0 / 21f64.sqrt()),
            "1/sqrt(21)",
        ),
        p(
            "A3",
            1.0,
            |t, y| [y[0] * t.cos()],
            |t, _| [[t.cos()]],
            Ref::Exact(20f64.sin().exp()),
            "exp(sin 20)",
        ),
        p(
            "A4",
            1.0,
            |_, y| [y[0] * (20.0 - y[0]) / 80.0],
            |_, y| [[(20.0 - 2.0 * y[0]) / 80.0]],
            Ref::Exact(20.0 / (1.0 + 19.0 * (-5f64).exp())),
            "20/(1 + 19 exp(-5))",
        ),
        p(
            "A5",
            4.0,
            |t, y| [(y[0] - t) / (y[0] + t)],
            |t, y| [[2.0 * t / ((y[0] + t) * (y[0] + t))]],
            Ref::Exact(exact::a5()),
            "ln r + phi = ln 4 + pi/2 (Newton); the published -0.7887826688964196 is off by 1.8e-14",
        ),
    ]
}

/// B1 (2 components).
pub fn b1() -> Problem<2> {
    Problem {
        id: "B1",
        set: Set::NonStiff,
        t_end: 20.0,
        y0: [1.0, 3.0],
        f: |_, y| [2.0 * y[0] * (1.0 - y[1]), -y[1] * (1.0 - y[0])],
        jac: |_, y| [[2.0 * (1.0 - y[1]), -2.0 * y[0]], [y[1], -(1.0 - y[0])]],
        reference: [
            Ref::Published("0.67618760085766066"),
            Ref::Published("0.18608160996400298"),
        ],
        atol_per_rtol: 1e-3,
        note: "published value, mpmath-checked in CONFORMANCE.md",
    }
}

/// B2-B5 (3 components).
pub fn b3_problems() -> Vec<Problem<3>> {
    vec![
        Problem {
            id: "B2",
            set: Set::NonStiff,
            t_end: 20.0,
            y0: [2.0, 0.0, 1.0],
            f: |_, y| [-y[0] + y[1], y[0] - 2.0 * y[1] + y[2], y[1] - y[2]],
            jac: |_, _| [[-1.0, 1.0, 0.0], [1.0, -2.0, 1.0], [0.0, 1.0, -1.0]],
            reference: exact(exact::b2(20.0)),
            atol_per_rtol: 1e-3,
            note: "linear, eigenvalues 0, -1, -3 (closed form)",
        },
        Problem {
            id: "B3",
            set: Set::NonStiff,
            t_end: 20.0,
            y0: [1.0, 0.0, 0.0],
            f: |_, y| [-y[0], y[0] - y[1] * y[1], y[1] * y[1]],
            jac: |_, y| {
                [
                    [-1.0, 0.0, 0.0],
                    [1.0, -2.0 * y[1], 0.0],
                    [0.0, 2.0 * y[1], 0.0],
                ]
            },
            reference: [
                Ref::Exact((-20f64).exp()),
                Ref::PublishedAbsolute("5.257228022048349e-02"),
                Ref::PublishedAbsolute("0.9474277177183630"),
            ],
            atol_per_rtol: 1e-3,
            note: "y1 = exp(-20) exact; y2, y3 published, accurate absolutely only (~1e-16)",
        },
        Problem {
            id: "B4",
            set: Set::NonStiff,
            t_end: 20.0,
            y0: [3.0, 0.0, 0.0],
            f: |_, y| {
                let r = y[0].hypot(y[1]);
                [-y[1] - y[0] * y[2] / r, y[0] - y[1] * y[2] / r, y[0] / r]
            },
            jac: |_, y| {
                let r = y[0].hypot(y[1]);
                let r3 = r * r * r;
                let (a, b, c) = (y[0], y[1], y[2]);
                [
                    [-c * b * b / r3, -1.0 + a * b * c / r3, -a / r],
                    [1.0 + a * b * c / r3, -c * a * a / r3, -b / r],
                    [b * b / r3, -a * b / r3, 0.0],
                ]
            },
            reference: exact(exact::b4(20.0)),
            atol_per_rtol: 1e-3,
            note:
                "Hull et al. form (CONFORMANCE.md's transcription differs): r = 2 + cos t, y3 = sin t; published values off by up to 9.8e-14",
        },
        Problem {
            id: "B5",
            set: Set::NonStiff,
            t_end: 20.0,
            y0: [0.0, 1.0, 1.0],
            f: |_, y| [y[1] * y[2], -y[0] * y[2], -0.51 * y[0] * y[1]],
            jac: |_, y| {
                [
                    [0.0, y[2], y[1]],
                    [-y[2], 0.0, -y[0]],
                    [-0.51 * y[1], -0.51 * y[0], 0.0],
                ]
            },
            reference: exact(exact::jacobi_sn_cn_dn(20.0, 0.51)),
            atol_per_rtol: 1e-3,
            note: "sn, cn, dn (m = 0.51), double-double period reduction",
        },
    ]
}

/// D1-D5, Kepler with eccentricity 0.1 ... 0.9 (4 components).
pub fn d_problems() -> Vec<Problem<4>> {
    [
        ("D1", 0.1),
        ("D2", 0.3),
        ("D3", 0.5),
        ("D4", 0.7),
        ("D5", 0.9),
    ]
    .into_iter()
    .map(|(id, e): (&'static str, f64)| {
        let y0 = [1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt()];
        Problem {
            id,
            set: Set::NonStiff,
            t_end: 20.0,
            y0,
            f: |_, y| {
                let r2 = y[0] * y[0] + y[1] * y[1];
                let r3 = r2 * r2.sqrt();
                [y[2], y[3], -y[0] / r3, -y[1] / r3]
            },
            jac: |_, y| {
                let r2 = y[0] * y[0] + y[1] * y[1];
                let r3 = r2 * r2.sqrt();
                let r5 = r3 * r2;
                let (a, b) = (y[0], y[1]);
                [
                    [0.0, 0.0, 1.0, 0.0],
                    [0.0, 0.0, 0.0, 1.0],
                    [-1.0 / r3 + 3.0 * a * a / r5, 3.0 * a * b / r5, 0.0, 0.0],
                    [3.0 * a * b / r5, -1.0 / r3 + 3.0 * b * b / r5, 0.0, 0.0],
                ]
            },
            reference: exact(exact::kepler_state(y0[0], y0[3], 20.0)),
            atol_per_rtol: 1e-3,
            note: "Kepler's equation by Newton, orbit of the rounded initial state",
        }
    })
    .collect()
}

/// E1-E5 (2 components).
pub fn e_problems() -> Vec<Problem<2>> {
    let e1_y0 = [0.671_396_707_141_803, 0.095_400_514_447_474_46];
    vec![
        Problem {
            id: "E1",
            set: Set::NonStiff,
            t_end: 20.0,
            y0: e1_y0,
            f: |t, y| {
                let x = t + 1.0;
                [y[1], -(1.0 - 0.25 / (x * x)) * y[0] - y[1] / x]
            },
            jac: |t, _| {
                let x = t + 1.0;
                [[0.0, 1.0], [-(1.0 - 0.25 / (x * x)), -1.0 / x]]
            },
            reference: exact(exact::e1(e1_y0, 20.0)),
            atol_per_rtol: 1e-3,
            note:
                "Bessel order 1/2: sqrt(2/(pi x)) (A sin x + B cos x), fitted to the rounded y(0)",
        },
        Problem {
            id: "E2",
            set: Set::NonStiff,
            t_end: 20.0,
            y0: [2.0, 0.0],
            f: |_, y| [y[1], (1.0 - y[0] * y[0]) * y[1] - y[0]],
            jac: |_, y| [[0.0, 1.0], [-2.0 * y[0] * y[1] - 1.0, 1.0 - y[0] * y[0]]],
            reference: [
                Ref::Published("2.0081497621749486"),
                Ref::Published("-0.042508875273202147"),
            ],
            atol_per_rtol: 1e-3,
            note: "published value, mpmath-checked in CONFORMANCE.md",
        },
        Problem {
            id: "E3",
            set: Set::NonStiff,
            t_end: 20.0,
            y0: [0.0, 0.0],
            f: |t, y| {
                [
                    y[1],
                    y[0] * y[0] * y[0] / 6.0 - y[0] + 2.0 * (2.78535 * t).sin(),
                ]
            },
            jac: |_, y| [[0.0, 1.0], [0.5 * y[0] * y[0] - 1.0, 0.0]],
            reference: [
                Ref::Published("-0.10041788586472407"),
                Ref::Published("0.24114001320959556"),
            ],
            atol_per_rtol: 1e-3,
            note: "published value, mpmath-checked in CONFORMANCE.md",
        },
        Problem {
            id: "E4",
            set: Set::NonStiff,
            t_end: 20.0,
            y0: [30.0, 0.0],
            f: |_, y| [y[1], 0.032 - 0.4 * y[1] * y[1]],
            jac: |_, y| [[0.0, 1.0], [0.0, -0.8 * y[1]]],
            reference: exact(exact::e4(0.032, 0.4, 20.0)),
            atol_per_rtol: 1e-3,
            note: "Riccati: y2 = sqrt(a/b) tanh(sqrt(ab) t), y1 = 30 + ln cosh(sqrt(ab) t)/b",
        },
        Problem {
            id: "E5",
            set: Set::NonStiff,
            t_end: 20.0,
            y0: [0.0, 0.0],
            f: |t, y| [y[1], (1.0 + y[1] * y[1]).sqrt() / (25.0 - t)],
            jac: |t, y| {
                [
                    [0.0, 1.0],
                    [0.0, y[1] / ((1.0 + y[1] * y[1]).sqrt() * (25.0 - t))],
                ]
            },
            reference: exact(exact::e5_at_20()),
            atol_per_rtol: 1e-3,
            note: "asinh y2 = ln(25/(25 - t)): y2 = 2.4, y1 = 12.5 ln 5 - 6",
        },
    ]
}

// ---- Stiff (Bari test set) ----

const STIFF_NOTE: &str = "published (Bari test set, quad-precision RADAU5), not rechecked";

/// Robertson to t = 1e11. `atol = 1e-8 rtol` (1e-14 and 1e-16 at rtol 1e-6 and 1e-8): y1 ends
/// at 2e-8 and y2 at 8e-14, so an atol near rtol would leave them uncontrolled.
pub fn robertson() -> Problem<3> {
    Problem {
        id: "Robertson",
        set: Set::Stiff,
        t_end: 1e11,
        y0: [1.0, 0.0, 0.0],
        f: |_, y| {
            let (a, b, c) = (y[0], y[1], y[2]);
            [
                -0.04 * a + 1e4 * b * c,
                0.04 * a - 1e4 * b * c - 3e7 * b * b,
                3e7 * b * b,
            ]
        },
        jac: |_, y| {
            let (b, c) = (y[1], y[2]);
            [
                [-0.04, 1e4 * c, 1e4 * b],
                [0.04, -1e4 * c - 6e7 * b, -1e4 * b],
                [0.0, 6e7 * b, 0.0],
            ]
        },
        reference: [
            Ref::Published("0.2083340149701255e-07"),
            Ref::Published("0.8333360770334713e-13"),
            Ref::Published("0.9999999791665050"),
        ],
        atol_per_rtol: 1e-8,
        note: STIFF_NOTE,
    }
}

/// HIRES on [0, 321.8122]; `atol = 1e-4 rtol` (components down to 6e-5 at the end).
pub fn hires() -> Problem<8> {
    Problem {
        id: "HIRES",
        set: Set::Stiff,
        t_end: 321.8122,
        y0: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057],
        f: |_, y| {
            let f7 = 280.0 * y[5] * y[7] - 1.81 * y[6];
            [
                -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007,
                1.71 * y[0] - 8.75 * y[1],
                -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4],
                8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3],
                -1.745 * y[4] + 0.43 * (y[5] + y[6]),
                -280.0 * y[5] * y[7] + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6],
                f7,
                -f7,
            ]
        },
        jac: |_, y| {
            let mut j = [[0.0; 8]; 8];
            j[0][0] = -1.71;
            j[0][1] = 0.43;
            j[0][2] = 8.32;
            j[1][0] = 1.71;
            j[1][1] = -8.75;
            j[2][2] = -10.03;
            j[2][3] = 0.43;
            j[2][4] = 0.035;
            j[3][1] = 8.32;
            j[3][2] = 1.71;
            j[3][3] = -1.12;
            j[4][4] = -1.745;
            j[4][5] = 0.43;
            j[4][6] = 0.43;
            j[5][3] = 0.69;
            j[5][4] = 1.71;
            j[5][5] = -280.0 * y[7] - 0.43;
            j[5][6] = 0.69;
            j[5][7] = -280.0 * y[5];
            j[6][5] = 280.0 * y[7];
            j[6][6] = -1.81;
            j[6][7] = 280.0 * y[5];
            for k in 0..8 {
                j[7][k] = -j[6][k];
            }
            j
        },
        reference: [
            Ref::Published("0.7371312573325668e-3"),
            Ref::Published("0.1442485726316185e-3"),
            Ref::Published("0.5888729740967575e-4"),
            Ref::Published("0.1175651343283149e-2"),
            Ref::Published("0.2386356198831331e-2"),
            Ref::Published("0.6238968252742796e-2"),
            Ref::Published("0.2849998395185769e-2"),
            Ref::Published("0.2850001604814231e-2"),
        ],
        atol_per_rtol: 1e-4,
        note: STIFF_NOTE,
    }
}

/// Van der Pol with eps = 1e-6 on [0, 2]; `atol = rtol` (states O(1)).
pub fn van_der_pol() -> Problem<2> {
    const EPS: f64 = 1e-6;
    Problem {
        id: "VdP-1e-6",
        set: Set::Stiff,
        t_end: 2.0,
        y0: [2.0, 0.0],
        f: |_, y| [y[1], ((1.0 - y[0] * y[0]) * y[1] - y[0]) / EPS],
        jac: |_, y| {
            [
                [0.0, 1.0],
                [(-2.0 * y[0] * y[1] - 1.0) / EPS, (1.0 - y[0] * y[0]) / EPS],
            ]
        },
        reference: [
            Ref::Published("0.1706167732170483e1"),
            Ref::Published("-0.8928097010247975e0"),
        ],
        atol_per_rtol: 1.0,
        note: STIFF_NOTE,
    }
}

/// OREGO on [0, 360]; `atol = rtol` (states from 1 to 1e5).
pub fn orego() -> Problem<3> {
    Problem {
        id: "OREGO",
        set: Set::Stiff,
        t_end: 360.0,
        y0: [1.0, 2.0, 3.0],
        f: |_, y| {
            [
                77.27 * (y[1] + y[0] * (1.0 - 8.375e-6 * y[0] - y[1])),
                (y[2] - (1.0 + y[0]) * y[1]) / 77.27,
                0.161 * (y[0] - y[2]),
            ]
        },
        jac: |_, y| {
            [
                [
                    77.27 * (1.0 - 2.0 * 8.375e-6 * y[0] - y[1]),
                    77.27 * (1.0 - y[0]),
                    0.0,
                ],
                [-y[1] / 77.27, -(1.0 + y[0]) / 77.27, 1.0 / 77.27],
                [0.161, 0.0, -0.161],
            ]
        },
        reference: [
            Ref::Published("0.1000814870318523e1"),
            Ref::Published("0.1228178521549917e4"),
            Ref::Published("0.1320554942846706e3"),
        ],
        atol_per_rtol: 1.0,
        note: STIFF_NOTE,
    }
}
