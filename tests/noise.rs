//! Cross-validation of the thermal-noise layer (paper Sec. VII): ensembles against the
//! Fokker–Planck solver, limits chi -> 0 and chi -> infinity, weak order, reproducibility
//! across thread counts, the Fokker–Planck integrator's order and mode convergence, and the
//! scene's noise block.

use approx::{abs_diff_eq, assert_abs_diff_eq};
use std::f64::consts::PI;
use vesicle_ks::analysis::distribution::{self, UNIFORM_WIDTH};
use vesicle_ks::analysis::ensemble::{self, EnsembleConfig, InitialDistribution};
use vesicle_ks::analysis::fokker_planck::{evolve_converged, modes_for, FokkerPlanck, FpState};
use vesicle_ks::error::SceneError;
use vesicle_ks::integrate::rk4::Rk4;
use vesicle_ks::integrate::sde::rng::StreamRng;
use vesicle_ks::integrate::sde::{AdditiveNoise, SdeMethod};
use vesicle_ks::integrate::Integrator;
use vesicle_ks::model::{FixedShape, PaperFitV09, ShearProtocol, Viscosities};
use vesicle_ks::scene::{Scene, SceneFile};

fn rigid(f: f64) -> FixedShape {
    FixedShape::rigid(
        &PaperFitV09,
        Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        },
        ShearProtocol::oscillatory(1.0, f),
    )
}
fn jeffery(f: f64) -> FixedShape {
    FixedShape::jeffery(&PaperFitV09, ShearProtocol::oscillatory(1.0, f))
}
fn config(n: usize, dt: f64, initial: InitialDistribution) -> EnsembleConfig {
    EnsembleConfig {
        trajectories: n,
        seed: 42,
        initial,
        method: SdeMethod::Heun,
        dt,
    }
}

/// The ensemble does not depend on the thread count: 1- and 2-thread rayon pools give the
/// same angles bit for bit.
#[test]
fn ensemble_is_bit_identical_across_thread_counts() {
    let p = AdditiveNoise {
        model: rigid(0.1),
        diffusion: 0.05,
    };
    let cfg = config(3000, 1e-2, InitialDistribution::Uniform);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| ensemble::run(&p, &cfg, &[2.5, 5.0], &|_| {}).unwrap())
    };
    let (a, b) = (run(1), run(2));
    for (x, y) in a.theta.iter().flatten().zip(b.theta.iter().flatten()) {
        assert_eq!(x.to_bits(), y.to_bits());
    }
    assert_eq!(a.theta[1].len(), 3000);
}

/// Nor on the SIMD lanes: trajectory i runs in lane i mod LANES (8) of an ensemble, and
/// alone in lane 0 (ensemble::trajectory) with the same bits; an ensemble of 11 (second
/// group padded) gives its trajectories the bits an ensemble of 16 gives them; and the
/// paths really are different (distinct streams), for both methods and both initial
/// distributions.
#[test]
fn ensemble_is_bit_identical_across_lanes_and_sizes() {
    let p = AdditiveNoise {
        model: jeffery(0.1),
        diffusion: 0.05,
    };
    let stops = [1.25, 3.0];
    for method in [SdeMethod::Heun, SdeMethod::EulerMaruyama] {
        for initial in [
            InitialDistribution::Uniform,
            InitialDistribution::Point(0.2),
        ] {
            let mut cfg = config(16, 1e-2, initial);
            cfg.method = method;
            let big = ensemble::run(&p, &cfg, &stops, &|_| {}).unwrap();
            cfg.trajectories = 11;
            let small = ensemble::run(&p, &cfg, &stops, &|_| {}).unwrap();
            assert_eq!(small.theta[1].len(), 11);
            for i in 0..11 {
                let alone = ensemble::trajectory(&p, &cfg, i, &stops).unwrap();
                for s in 0..stops.len() {
                    assert_eq!(big.theta[s][i].to_bits(), small.theta[s][i].to_bits());
                    assert_eq!(alone[s].to_bits(), big.theta[s][i].to_bits(), "{i} {s}");
                }
            }
            assert!(big.theta[1].windows(2).all(|w| w[0] != w[1]));
        }
    }
}

/// Histograms of 40000 stochastic-Heun paths (dt = 2e-3) against the Fokker–Planck density
/// averaged over each bin, from a uniform start, at t = 1/f and (1 + 1/2)/f, for the rigid
/// vesicle (chi = 10) and Jeffery's ellipsoid (chi = 30). Error budget: each bin count is
/// binomial (its standard error is the histogram's `error`); Heun's weak error at dt = 2e-3
/// is O(dt^2) ~ 1e-5 of the density and the FP solution is converged to 1e-9, both far below
/// the sampling error (~0.02). A bin may deviate by 4.5 standard errors (false alarm < 1e-4
/// over all 80 bins); the width by 4 of its delta-method errors.
#[test]
fn ensemble_matches_fokker_planck() {
    for (model, chi) in [(rigid(0.1), 10.0), (jeffery(0.1), 30.0)] {
        let d = 1.0 / chi;
        let stops = [10.0, 15.0];
        let ens = ensemble::run(
            &AdditiveNoise {
                model,
                diffusion: d,
            },
            &config(40_000, 2e-3, InitialDistribution::Uniform),
            &stops,
            &|_| {},
        )
        .unwrap();
        let (fp, _) = evolve_converged(&model, d, chi, None, &stops).unwrap();
        for (th, st) in ens.theta.iter().zip(&fp) {
            let h = distribution::histogram(th, 20);
            for ((&u, &dens), &err) in h.theta_over_pi.iter().zip(&h.density).zip(&h.error) {
                let avg: f64 = (0..20)
                    .map(|j| PI * st.density(PI * (u - 0.025 + (j as f64 + 0.5) * 0.0025)))
                    .sum::<f64>()
                    / 20.0;
                assert!(
                    abs_diff_eq!(dens, avg, epsilon = 4.5 * err.max(1e-3)),
                    "chi {chi} bin {u}: ensemble {dens} +- {err}, FP {avg}"
                );
            }
            let de = distribution::from_samples(th, 50);
            let df = distribution::from_fourier(st, 100);
            assert!(
                abs_diff_eq!(de.width, df.width, epsilon = 4.0 * de.width_error),
                "chi {chi}: width {} +- {} vs FP {}",
                de.width,
                de.width_error,
                df.width
            );
        }
    }
}

/// chi -> 0: at chi = 0.01 (D = 100) the diffusion erases the drift's structure: the FP
/// periodic density deviates from uniform by O(gamma_0 B / (8 D)) ~ 2e-3, so its width is
/// within 1e-3 of 1/(2 sqrt 3); 20000 ensemble paths agree within 4 standard errors.
#[test]
fn small_peclet_gives_the_uniform_distribution() {
    let model = rigid(0.1);
    let (fp, st, _, _) =
        FokkerPlanck::with_converged_modes(&model, 100.0, 0.01, 1e-10, 100).unwrap();
    assert!(fp.modes >= 2);
    let d = distribution::from_fourier(&st, 100);
    assert!(
        abs_diff_eq!(d.width, UNIFORM_WIDTH, epsilon = 1e-3),
        "FP width {}",
        d.width
    );
    assert!(d.histogram.density.iter().all(|p| (p - 1.0).abs() < 1e-2));
    let ens = ensemble::run(
        &AdditiveNoise {
            model,
            diffusion: 100.0,
        },
        &config(20_000, 1e-3, InitialDistribution::Point(0.3)),
        &[10.0],
        &|_| {},
    )
    .unwrap();
    let de = distribution::from_samples(&ens.theta[0], 50);
    assert!(
        abs_diff_eq!(de.width, UNIFORM_WIDTH, epsilon = 4.0 * de.width_error),
        "ensemble width {} +- {}",
        de.width,
        de.width_error
    );
}

/// chi -> infinity: at D = 1e-16 every path from theta_0 = 0.3 ends within 1e-4 of the
/// deterministic RK4 angle after one period. Budget: noise injected while the TT flow has
/// contracted the angles is amplified on the reversal by up to e^{sqrt(B^2-1)/(pi f)} ~ 80
/// (at D = 1e-12 this gave a measured 1.5e-4 deviation), so the final deviation is
/// <~ 80 sqrt(2 D t) = 3.6e-6; Heun's own error, amplified likewise, is ~1e-5 at dt = 2.5e-4
/// (measured 1.7e-4 at dt = 1e-3, scaling as dt^2).
#[test]
fn large_peclet_gives_the_deterministic_angle() {
    let model = rigid(0.1);
    let exact = Rk4::new(1e-3)
        .integrate(&model, 0.0, [0.3], &[10.0])
        .unwrap()
        .y[0][0];
    let ens = ensemble::run(
        &AdditiveNoise {
            model,
            diffusion: 1e-16,
        },
        &config(200, 2.5e-4, InitialDistribution::Point(0.3)),
        &[10.0],
        &|_| {},
    )
    .unwrap();
    for th in &ens.theta[0] {
        assert!(abs_diff_eq!(*th, exact, epsilon = 1e-4), "{th} vs {exact}");
    }
}

/// Weak order on E[cos 2 theta(T)], T = 1/f = 10, theta_0 = 0.3, chi = 10, Jeffery (no
/// exponential TT contraction, which amplifies per-path errors ~80x and drowned the Heun
/// bias in sampling noise for the rigid model). With common random numbers the difference
/// d(h) = mean f(X_h) - mean f(X_{h_ref}) over the same 400000 paths has sampling error
/// ~ (strong error)/sqrt(N), computed and required to be < d(h)/4 at every h, so it moves
/// the slope by < 0.15; h in [0.2, 0.8] for Heun and [0.05, 0.2] for EM (h L <= 0.5, L = gamma_0 B = 0.59),
/// h_ref = h_min/8
/// biases it by < 0.1 (EM) and < 0.01 (Heun). The reference
/// itself must match the Fokker–Planck mean (converged to 1e-9) within 4 standard errors.
/// Slopes must lie within +-0.3 of the declared weak orders (1 for EM, 2 for Heun).
#[test]
fn weak_order_against_fokker_planck() {
    let model = jeffery(0.1);
    let d = 0.1;
    let p = AdditiveNoise {
        model,
        diffusion: d,
    };
    let (fp, _) = evolve_converged(&model, d, 10.0, Some(0.3), &[10.0]).unwrap();
    let exact = fp[0].mean_cos2();
    let n_paths = 400_000u64;
    // EM leaves its asymptotic regime above h = 0.2 (measured d(0.8)/d(0.4) = 5.2)
    for (method, hs) in [
        (SdeMethod::EulerMaruyama, [0.2, 0.1, 0.05]),
        (SdeMethod::Heun, [0.8, 0.4, 0.2]),
    ] {
        let h_ref: f64 = hs[2] / 8.0;
        let fine = (10.0 / h_ref).round() as usize;
        let (sums, sq_ref, sq_diff): (Vec<f64>, f64, Vec<f64>) = {
            use rayon::prelude::*;
            let per: Vec<(Vec<f64>, f64)> = (0..n_paths)
                .into_par_iter()
                .map(|i| {
                    let mut rng = StreamRng::new(99, i);
                    let dw: Vec<f64> = (0..fine).map(|_| rng.normal() * h_ref.sqrt()).collect();
                    let mut out = [0.0];
                    let mut it = dw.iter();
                    method
                        .integrate_path(&p, 0.0, 0.3, &[10.0], h_ref, &mut out, |_| {
                            *it.next().unwrap()
                        })
                        .unwrap();
                    let f_ref = (2.0 * out[0]).cos();
                    let mut v = Vec::new();
                    for &h in &hs {
                        let r = (h / h_ref).round() as usize;
                        let mut ch = dw.chunks(r);
                        method
                            .integrate_path(&p, 0.0, 0.3, &[10.0], h, &mut out, |_| {
                                ch.next().unwrap().iter().sum()
                            })
                            .unwrap();
                        v.push((2.0 * out[0]).cos() - f_ref);
                    }
                    v.push(f_ref);
                    (v, f_ref * f_ref)
                })
                .collect();
            let mut s = vec![0.0; hs.len() + 1];
            let mut sd = vec![0.0; hs.len()];
            let mut q = 0.0;
            for (v, qq) in per {
                for (a, b) in sd.iter_mut().zip(&v) {
                    *a += b * b;
                }
                for (a, b) in s.iter_mut().zip(v) {
                    *a += b;
                }
                q += qq;
            }
            (s, q, sd)
        };
        let nf = n_paths as f64;
        let mean_ref = sums[hs.len()] / nf;
        let se = ((sq_ref / nf - mean_ref * mean_ref) / nf).sqrt();
        assert!(
            abs_diff_eq!(mean_ref, exact, epsilon = 4.0 * se + 1e-4),
            "{}: reference mean {mean_ref} +- {se} vs FP {exact}",
            method.name()
        );
        let diffs: Vec<f64> = sums[..hs.len()].iter().map(|s| (s / nf).abs()).collect();
        let errs: Vec<f64> = sq_diff
            .iter()
            .zip(&sums)
            .map(|(q, s)| ((q / nf - (s / nf).powi(2)) / nf).sqrt())
            .collect();
        for (d, e) in diffs.iter().zip(&errs) {
            assert!(
                *e < 0.25 * d,
                "{}: d(h) = {diffs:?} has sampling errors {errs:?}",
                method.name()
            );
        }
        let xs: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
        let ys: Vec<f64> = diffs.iter().map(|v| v.ln()).collect();
        let k = xs.len() as f64;
        let (mx, my) = (xs.iter().sum::<f64>() / k, ys.iter().sum::<f64>() / k);
        let slope = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x - mx) * (y - my))
            .sum::<f64>()
            / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
        let order = vesicle_ks::integrate::sde::SDE_METHODS
            .iter()
            .find(|m| m.name == method.name())
            .unwrap()
            .weak_order;
        assert!(
            abs_diff_eq!(slope, order, epsilon = 0.3),
            "{}: weak slope {slope} (declared {order}), d(h) = {diffs:?}",
            method.name()
        );
    }
}

/// The FP integrator (SDIRK4 with fixed steps) converges with order 4: one period of the
/// Jeffery density at chi = 100 from theta_0 = 0.3 with h = T/50 .. T/400 against
/// h = T/3200. Budget: the error constants vary by < 20% over this range (asymptotic
/// regime), moving the fitted slope by < 0.2; band +-0.3.
#[test]
fn fokker_planck_integrator_has_order_four() {
    let model = jeffery(0.1);
    let run = |h: f64| {
        let mut fp = FokkerPlanck::new(&model, 0.01, 64).unwrap();
        fp.fixed_step = Some(h);
        let mut st = FpState::point(0.0, 64, 0.3);
        fp.advance(&mut st, &[10.0], |_, _| {}).unwrap();
        st
    };
    let reference = run(10.0 / 3200.0);
    let hs = [10.0 / 50.0, 10.0 / 100.0, 10.0 / 200.0, 10.0 / 400.0];
    let errs: Vec<f64> = hs
        .iter()
        .map(|&h| {
            run(h)
                .coeffs
                .iter()
                .zip(&reference.coeffs)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
        })
        .collect();
    let slope = (errs[0] / errs[3]).ln() / (hs[0] / hs[3]).ln();
    assert!(
        abs_diff_eq!(slope, 4.0, epsilon = 0.3),
        "slope {slope}, errors {errs:?}"
    );
}

/// Mode convergence: the width from the rule's K = modes_for(chi) agrees with 2K to 1e-9
/// (the rule leaves a spectral tail below 1e-10), at chi = 1000 for Jeffery, f = 0.1.
#[test]
fn fokker_planck_modes_are_converged() {
    let model = jeffery(0.1);
    let k = modes_for(1000.0);
    let width = |modes| {
        let fp = FokkerPlanck::new(&model, 1e-3, modes).unwrap();
        let (st, _, _) = fp.periodic_state(1e-9, 500).unwrap();
        (distribution::from_fourier(&st, 100).width, st.tail())
    };
    let (w1, tail) = width(k);
    let (w2, _) = width(2 * k);
    assert!(tail < 1e-10, "tail {tail}");
    assert!(abs_diff_eq!(w1, w2, epsilon = 1e-9), "{w1} vs {w2}");
}

const SCENE: &str = r#"{"vesicle": {"reduced_volume": 0.9, "eta_in": 1.0, "shape": "rigid"},
 "flow": {"amplitude": 1.0, "frequency": 0.1}, "initial": {"theta": 0.0},
 "time": {"end": 10.0, "samples": 2}, "integrator": {"method": "rk4", "dt": 0.001}NOISE}"#;

fn scene(noise: &str) -> Result<Scene, SceneError> {
    Scene::new(SceneFile::parse(&SCENE.replace("NOISE", noise), "<test>")?)
}

/// The noise block: parsed, validated with named-field errors, rejected by a deterministic
/// run, and absent scenes unchanged (same hash as without the field).
#[test]
fn scene_noise_block() {
    let ok =
        scene(r#", "noise": {"peclet": 100, "trajectories": 10, "seed": 3, "initial": "point"}"#)
            .unwrap();
    let setup = ok.noise_setup().unwrap();
    assert_abs_diff_eq!(setup.problem.diffusion, 0.01, epsilon = 1e-15);
    assert_eq!(setup.ensemble.initial, InitialDistribution::Point(0.0));
    assert!(
        ok.run().is_err(),
        "a deterministic run must refuse a noise block"
    );
    let plain = scene("").unwrap();
    assert!(plain.run().is_ok());
    assert!(plain.noise_setup().is_err());
    for (noise, field) in [
        (
            r#", "noise": {"peclet": -1, "trajectories": 10, "seed": 3}"#,
            "noise.peclet",
        ),
        (
            r#", "noise": {"peclet": 1, "trajectories": 0, "seed": 3}"#,
            "noise.trajectories",
        ),
        (
            r#", "noise": {"peclet": 1, "trajectories": 1, "seed": 3, "dt": 0}"#,
            "noise.dt",
        ),
        (
            r#", "noise": {"peclet": 1, "trajectories": 1, "seed": 3, "method": "rk4"}"#,
            "noise.method",
        ),
    ] {
        match scene(noise) {
            Err(SceneError::Invalid { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{noise}: expected an error on {field}, got {other:?}"),
        }
    }
    assert!(matches!(
        scene(r#", "noise": {"peclet": 1, "trajectories": 1, "seed": 3, "sigma": 2}"#),
        Err(SceneError::Schema { .. })
    ));
    let deformable = SCENE
        .replace("\"rigid\"", "\"deformable\"")
        .replace("{\"theta\": 0.0}", "{\"alpha\": 0.3, \"theta\": 0.0}");
    let d = Scene::new(
        SceneFile::parse(
            &deformable.replace(
                "NOISE",
                r#", "noise": {"peclet": 1, "trajectories": 1, "seed": 3}"#,
            ),
            "<t>",
        )
        .unwrap(),
    );
    assert!(
        matches!(d, Err(SceneError::Invalid { ref field, .. }) if field == "vesicle.shape"),
        "{d:?}"
    );
}
