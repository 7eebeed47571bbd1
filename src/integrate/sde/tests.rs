//! Tests shared by every SDE method: adding a method to [`ALL`] runs them on it.

use super::rng::StreamRng;
use super::*;
use crate::integrate::rk4::Rk4;
use crate::integrate::Integrator;
use crate::model::{FixedShape, PaperFitV09, ShearProtocol, Viscosities};

const ALL: &[SdeMethod] = &[SdeMethod::EulerMaruyama, SdeMethod::Heun];

fn rigid(diffusion: f64) -> AdditiveNoise<FixedShape> {
    let shear = ShearProtocol::oscillatory(1.0, 0.1);
    AdditiveNoise {
        model: FixedShape::rigid(
            &PaperFitV09,
            Viscosities {
                eta_in: 1.0,
                eta_mb: 0.0,
            },
            shear,
        ),
        diffusion,
    }
}

fn info(m: SdeMethod) -> &'static SdeMethodInfo {
    SDE_METHODS.iter().find(|i| i.name == m.name()).unwrap()
}

use crate::integrate::convergence_order as slope;

/// Strong order on the same Brownian path: 200 paths of the rigid KS angle (B = 1.70,
/// gamma_0 = 1, f = 0.1, chi = 10) to T = 5. Fine increments at h_ref = T/2^14 are summed
/// into the coarse ones, so every step size sees the same path; the reference is Heun at
/// h_ref. The RMS error at T for h = T/2^5 .. T/2^9 is fitted against h. Error budget: the
/// reference error (~h_ref / h_min = 1/32 of the smallest error) and the sampling spread of
/// 200 paths (a few percent per point, strongly correlated between h) move the slope by
/// < 0.1; the band is +-0.25 around the declared strong order.
#[test]
fn strong_order_on_same_brownian_path() {
    let p = rigid(0.1);
    let t_end = 5.0;
    let fine = 1usize << 14;
    let h_ref = t_end / fine as f64;
    let levels = [5u32, 6, 7, 8, 9];
    for &m in ALL {
        let mut sq = vec![0.0; levels.len()];
        for path in 0..200u64 {
            let mut rng = StreamRng::new(11, path);
            let dw_fine: Vec<f64> = (0..fine).map(|_| rng.normal() * h_ref.sqrt()).collect();
            let mut reference = [0.0];
            let mut it = dw_fine.iter();
            SdeMethod::Heun
                .integrate_path(&p, 0.0, 0.3, &[t_end], h_ref, &mut reference, |_| {
                    *it.next().unwrap()
                })
                .unwrap();
            for (l, &lev) in levels.iter().enumerate() {
                let r = fine >> lev;
                let mut chunks = dw_fine.chunks(r);
                let mut x = [0.0];
                m.integrate_path(
                    &p,
                    0.0,
                    0.3,
                    &[t_end],
                    t_end / (1u64 << lev) as f64,
                    &mut x,
                    |_| chunks.next().unwrap().iter().sum(),
                )
                .unwrap();
                sq[l] += (x[0] - reference[0]).powi(2);
            }
        }
        let h: Vec<f64> = levels.iter().map(|&l| t_end / (1u64 << l) as f64).collect();
        let err: Vec<f64> = sq.iter().map(|s| (s / 200.0).sqrt()).collect();
        let k = slope(&h, &err);
        let order = info(m).strong_order;
        assert!(
            (k - order).abs() <= 0.25,
            "{}: strong slope {k} (declared {order}), errors {err:?}",
            m.name()
        );
    }
}

/// With D = 0 each method is its deterministic counterpart (Euler, Heun = RK2): at h = 0.01
/// over one period (T = 10) the error against RK4 at h = 1e-3 must be below C h^p with
/// p = 1 (Euler) / 2 (Heun); with the drift's Lipschitz constant gamma_0 B = 1.7 and T = 10,
/// C h^p is estimated at about 1e-2 (Euler) and 2e-4 (Heun) (the TT contraction and its
/// reversal amplify local errors up to ~80x), and the bounds are 2e-2 and 1e-4.
#[test]
fn noise_free_limit_is_the_deterministic_method() {
    let p = rigid(0.0);
    let exact = Rk4::new(1e-3)
        .integrate(&p.model, 0.0, [0.3], &[10.0])
        .unwrap()
        .y[0][0];
    for (&m, bound) in ALL.iter().zip([2e-2, 1e-4]) {
        let mut x = [0.0];
        m.integrate_path(&p, 0.0, 0.3, &[10.0], 0.01, &mut x, |_| 0.0)
            .unwrap();
        assert!(
            (x[0] - exact).abs() < bound,
            "{}: {} vs {exact}",
            m.name(),
            x[0]
        );
    }
}

/// The grid lands on every stop: with stops at 5 and 10 and dt = 0.3 (which divides
/// neither) the increments requested sum to exactly the elapsed time.
#[test]
fn grid_lands_on_stops() {
    let p = rigid(0.0);
    let mut total = 0.0;
    let mut out = [0.0; 3];
    let steps = SdeMethod::Heun
        .integrate_path(&p, 0.0, 0.1, &[0.0, 5.0, 10.0], 0.3, &mut out, |h| {
            total += h;
            0.0
        })
        .unwrap();
    assert_eq!(steps, 2 * 17);
    assert!((total - 10.0).abs() < 1e-12);
    assert_eq!(out[0], 0.1);
    assert!(SdeMethod::Heun
        .integrate_path(&p, 0.0, 0.1, &[1.0], f64::NAN, &mut [0.0], |_| 0.0)
        .is_err());
    assert!(SdeMethod::Heun
        .integrate_path(&p, 0.0, 0.1, &[2.0, 1.0], 0.1, &mut [0.0, 0.0], |_| 0.0)
        .is_err());
}

#[test]
fn registry_round_trips() {
    for &m in ALL {
        assert_eq!(SdeMethod::from_name(m.name()), Some(m));
    }
    assert_eq!(SdeMethod::from_name("rk4"), None);
}

/// `SdeMethod`'s dispatch (`with_sde_method!`) runs the integrator its variant names: for each
/// variant, `SdeMethod::integrate_path` and `SdeMethod::integrate_lanes` give the same bits as
/// the free drivers called with that integrator directly, on the same noise (a seeded normal
/// stream for the path, the same stream seeds for the lanes). A variant mapped to the wrong
/// integrator gives other bits (the two methods differ by `O(h)` per step).
#[test]
fn dispatch_runs_the_named_integrator() {
    fn check<I: SdeIntegrator>(m: SdeMethod, direct: &I) {
        assert_eq!(m.name(), direct.name());
        let p = AdditiveNoise {
            model: FixedShape::jeffery(&PaperFitV09, ShearProtocol::oscillatory(1.0, 0.1)),
            diffusion: 0.05,
        };
        let stops = [1.0, 4.5, 10.0];
        let path = |dispatch: bool| {
            let mut rng = StreamRng::new(7, 0);
            let dw = move |h: f64| h.sqrt() * rng.normal();
            let mut out = [0.0; 3];
            let steps = if dispatch {
                m.integrate_path(&p, 0.0, 0.3, &stops, 1e-2, &mut out, dw)
            } else {
                integrate_path(direct, &p, 0.0, 0.3, &stops, 1e-2, &mut out, dw)
            };
            (steps.unwrap(), out.map(f64::to_bits))
        };
        assert_eq!(path(true), path(false), "{}: path", m.name());
        let lanes = |dispatch: bool| {
            let x0 = Lanes(std::array::from_fn(|l| 0.1 * l as f64 - 0.3));
            let mut rngs = std::array::from_fn(|l| StreamRng::new(3, l as u64));
            let mut out = [Lanes::splat(0.0); 3];
            let outcome = if dispatch {
                m.integrate_lanes(&p, 0.0, x0, &stops, 1e-2, &mut out, &mut rngs)
            } else {
                lanes::integrate_lanes(direct, &p, 0.0, x0, &stops, 1e-2, &mut out, &mut rngs)
            };
            (outcome.unwrap().steps, out.map(|v| v.0.map(f64::to_bits)))
        };
        assert_eq!(lanes(true), lanes(false), "{}: lanes", m.name());
    }
    check(SdeMethod::EulerMaruyama, &euler_maruyama::EulerMaruyama);
    check(SdeMethod::Heun, &heun::Heun);
}
