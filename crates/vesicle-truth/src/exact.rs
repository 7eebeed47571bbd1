//! Closed-form solutions, at any precision, that the truth's integrator must meet to 1e-25.
//!
//! **The fixed-shape models.** With `B` constant, `d theta/dt = gamma(t)/2 (-1 + B cos 2 theta)`
//! depends on time only through `s = Gamma(t) = int_0^t gamma`. With `u = tan theta`,
//! `du/ds = ((B - 1) - (B + 1) u^2) / 2`, so
//!
//! ```text
//! B > 1 (tank-treading, |u0| < k):  u = k tanh(q s + atanh(u0/k)),   k = sqrt((B-1)/(B+1)), q = sqrt(B^2-1)/2
//! B < 1 (tumbling):                 u = -k' tan(q' s + c),            k' = sqrt((1-B)/(1+B)), q' = sqrt(1-B^2)/2,
//!                                                                     c = atan(-u0/k')
//! ```
//!
//! and in the tumbling case `theta` is unwrapped by subtracting `pi` each time the phase
//! `q' s + c` passes `pi/2` modulo `pi` (where `u` jumps from `-inf` to `+inf`).
//!
//! **DETEST** (Hull, Enright, Fellen & Sedgwick 1972; `CONFORMANCE.md`): A1 `y' = -y`,
//! A2 `y' = -y^3/2`, A3 `y' = y cos t`, A4 `y' = y (20 - y)/80`, all from `y(0) = 1`, and the
//! Kepler orbits D1–D5 (`e = 0.1 ... 0.9`, from perihelion with semi-major axis 1), whose
//! solution at time `t` follows from Kepler's equation `E - e sin E = t`.

use crate::model::Shear;
use crate::real::Real;

/// `theta(t)` of a fixed-shape model with constant `b`, from `theta(0) = theta0`.
pub fn fixed_shape_theta<R: Real>(b: &R, shear: &Shear, theta0: &R, t: &R) -> R {
    let one = R::of(1.0);
    let two = R::of(2.0);
    let s = shear.integral(t);
    let u0 = theta0.sin() / theta0.cos();
    if b.clone() > one {
        let k = ((b.clone() - one.clone()) / (b.clone() + one.clone())).sqrt();
        let q = (b.clone() * b.clone() - one.clone()).sqrt() / two.clone();
        let x = u0 / k.clone();
        assert!(
            x.clone().abs() < one,
            "fixed_shape_theta: |tan theta0| >= k is not implemented"
        );
        let atanh = ((one.clone() + x.clone()) / (one - x)).ln() / two;
        (k * (q * s + atanh).tanh()).atan()
    } else {
        let kp = ((one.clone() - b.clone()) / (one.clone() + b.clone())).sqrt();
        let qp = (one.clone() - b.clone() * b.clone()).sqrt() / two;
        let c = (-u0 / kp.clone()).atan();
        let phi = qp * s + c.clone();
        let pi = R::pi();
        let turns = |p: &R| {
            ((p.clone() + pi.clone() / R::of(2.0)) / pi.clone())
                .to_f64()
                .floor() as i64
        };
        let n = turns(&phi) - turns(&c);
        (-kp * phi.sin() / phi.cos()).atan() - R::int(n) * pi
    }
}

/// One DETEST problem with a closed-form solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Detest {
    /// `y' = -y`.
    A1,
    /// `y' = -y^3/2`.
    A2,
    /// `y' = y cos t`.
    A3,
    /// `y' = y (20 - y)/80`.
    A4,
    /// Kepler orbit of eccentricity `e`.
    Kepler(f64),
}

impl Detest {
    /// The problems: A1–A4 and D1–D5.
    pub const ALL: [Detest; 9] = [
        Detest::A1,
        Detest::A2,
        Detest::A3,
        Detest::A4,
        Detest::Kepler(0.1),
        Detest::Kepler(0.3),
        Detest::Kepler(0.5),
        Detest::Kepler(0.7),
        Detest::Kepler(0.9),
    ];

    /// Name as in the DETEST tables.
    pub fn name(&self) -> String {
        match self {
            Detest::A1 => "A1".into(),
            Detest::A2 => "A2".into(),
            Detest::A3 => "A3".into(),
            Detest::A4 => "A4".into(),
            Detest::Kepler(e) => format!("D{}", ((e * 10.0 + 1.0) / 2.0).round() as i64),
        }
    }

    /// `y(0)`.
    pub fn initial<R: Real>(&self) -> Vec<R> {
        match self {
            Detest::Kepler(e) => {
                let e = R::of(*e);
                let one = R::of(1.0);
                vec![
                    one.clone() - e.clone(),
                    R::of(0.0),
                    R::of(0.0),
                    ((one.clone() + e.clone()) / (one - e)).sqrt(),
                ]
            }
            _ => vec![R::of(1.0)],
        }
    }

    /// `y'(t, y)`.
    pub fn rhs<R: Real>(&self, t: &R, y: &[R], dy: &mut [R]) {
        match self {
            Detest::A1 => dy[0] = -y[0].clone(),
            Detest::A2 => dy[0] = -y[0].powi(3) / R::of(2.0),
            Detest::A3 => dy[0] = y[0].clone() * t.cos(),
            Detest::A4 => dy[0] = y[0].clone() * (R::of(20.0) - y[0].clone()) / R::of(80.0),
            Detest::Kepler(_) => {
                let r2 = y[0].clone() * y[0].clone() + y[1].clone() * y[1].clone();
                let r3 = r2.clone() * r2.sqrt();
                dy[0] = y[2].clone();
                dy[1] = y[3].clone();
                dy[2] = -y[0].clone() / r3.clone();
                dy[3] = -y[1].clone() / r3;
            }
        }
    }

    /// The exact `y(t)`.
    pub fn exact<R: Real>(&self, t: &R) -> Vec<R> {
        let one = R::of(1.0);
        match self {
            Detest::A1 => vec![(-t.clone()).exp()],
            Detest::A2 => vec![one.clone() / (one + t.clone()).sqrt()],
            Detest::A3 => vec![t.sin().exp()],
            Detest::A4 => {
                let e = (-t.clone() / R::of(4.0)).exp();
                vec![R::of(20.0) / (one + R::of(19.0) * e)]
            }
            Detest::Kepler(ecc) => {
                // Kepler's equation E - e sin E = M with M = t (mean motion 1), by Newton
                let e = R::of(*ecc);
                let mut big_e = t.clone();
                for _ in 0..200 {
                    let g = big_e.clone() - e.clone() * big_e.sin() - t.clone();
                    let step = g / (one.clone() - e.clone() * big_e.cos());
                    big_e = big_e - step.clone();
                    if step.abs().to_f64() < 1e-70 {
                        break;
                    }
                }
                let (s, c) = (big_e.sin(), big_e.cos());
                let root = (one.clone() - e.clone() * e.clone()).sqrt();
                let denom = one - e.clone() * c.clone();
                vec![
                    c.clone() - e,
                    root.clone() * s.clone(),
                    -s / denom.clone(),
                    root * c / denom,
                ]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gbs::{solve, Options};
    use crate::model::{Kind, Model};
    use crate::real::{with_precision, Big};

    /// The truth's integrator meets every closed-form DETEST problem to 1e-25 at t = 20
    /// (192 bits, tolerance 1e-28: the global error of 20 time units of steps each within
    /// 1e-28 stays far below the 1e-25 demanded).
    #[test]
    fn detest_closed_forms_to_1e25() {
        with_precision(192, || {
            for p in Detest::ALL {
                let t = Big::of(20.0);
                let sol = solve(
                    |t: &Big, y: &[Big], dy: &mut [Big]| {
                        p.rhs(t, y, dy);
                        Ok(())
                    },
                    Big::of(0.0),
                    p.initial(),
                    std::slice::from_ref(&t),
                    Options::new(1e-28),
                )
                .unwrap();
                let exact = p.exact(&t);
                for (i, (a, b)) in sol.states[0].iter().zip(&exact).enumerate() {
                    let e = (a.clone() - b.clone()).abs().to_f64();
                    assert!(e < 1e-25, "{} y{i}: error {e:e}", p.name());
                }
            }
        });
    }

    /// The rigid and Jeffery models of the golden scenes (rigid-f0.1: B > 1 from theta = 0.3;
    /// jeffery-f0.1: B < 1, tumbling, from theta = 0) against their closed forms to 1e-25 at
    /// every sample of t in [0, 100].
    #[test]
    fn fixed_shape_closed_forms_to_1e25() {
        with_precision(192, || {
            for (kind, theta0) in [
                (Kind::Rigid, 0.3),
                (Kind::Jeffery, 0.0),
                (Kind::Jeffery, 1.2),
            ] {
                let model = Model {
                    kind,
                    eta_in: 1.0,
                    eta_mb: 0.0,
                    reduced_volume: 0.9,
                    shear: Shear {
                        mean: 0.3,
                        amplitude: 1.0,
                        frequency: 0.1,
                    },
                    alpha_rest: None,
                };
                let rhs = model.prepare::<Big>();
                let stops: Vec<Big> = (1..=20).map(|i| Big::of(5.0 * i as f64)).collect();
                let sol = solve(
                    |t, y, dy| rhs.rhs(t, y, dy),
                    Big::of(0.0),
                    vec![Big::of(theta0)],
                    &stops,
                    Options::new(1e-28),
                )
                .unwrap();
                let b = model.fixed_b::<Big>();
                for (t, y) in stops.iter().zip(&sol.states) {
                    let exact = fixed_shape_theta(&b, &model.shear, &Big::of(theta0), t);
                    let e = (y[0].clone() - exact).abs().to_f64();
                    assert!(e < 1e-25, "{kind:?} theta0 = {theta0} t = {t}: {e:e}");
                }
            }
        });
    }

    /// The Kepler solution satisfies the ODE: D1's published y(20) (CONFORMANCE.md, 16 digits)
    /// is met to 1e-15.
    #[test]
    fn kepler_matches_published_d1() {
        let y: Vec<f64> = Detest::Kepler(0.1).exact(&20.0);
        let published = [
            0.2198835352008397,
            0.9427076846341813,
            -0.9787659841058176,
            0.3287977990962036,
        ];
        for (a, b) in y.iter().zip(published) {
            assert!((a - b).abs() < 1e-15, "{a} {b}");
        }
    }
}
