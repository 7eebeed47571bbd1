//! Inner-loop costs: one RHS evaluation of each model and one RK4 step, so that the RK4
//! overhead (target: step <= 4.5 x RHS) can be read off. Run with `cargo bench --bench kernel`.
//!
//! `rhs/deformable_eq4` is the deformable RHS as it was before issue 14 (`B` by Eq. (4) as
//! printed, three divisions, and `f2` always with its `exp`), kept here so that the cost of
//! the current `rhs/deformable` is measured against it side by side in one run.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vesicle_ks::integrate::diffsol::{Diffsol, Scheme};
use vesicle_ks::integrate::rk4::Rk4;
use vesicle_ks::integrate::Integrator;
use vesicle_ks::integrate::{Explicit, Pair};
use vesicle_ks::model::{
    relaxation_coefficient, shear_coupling, tumbling_factor, Deformable, FixedShape, PaperFitV09,
    ShapeFunctions, ShearProtocol, VectorField, Viscosities,
};

/// The pre-issue-14 deformable RHS (see the module docs), with its coefficients computed
/// once as `Deformable::new` does.
struct Eq4Rhs {
    shear: ShearProtocol,
    v: Viscosities,
    relax: f64,
    coupling: f64,
    inv_alpha_max2: f64,
}

impl Eq4Rhs {
    fn new(v: Viscosities, shear: ShearProtocol) -> Self {
        let am = PaperFitV09.alpha_max();
        Self {
            shear,
            v,
            relax: relaxation_coefficient(v, PaperFitV09.reduced_volume()),
            coupling: shear_coupling(v),
            inv_alpha_max2: 1.0 / (am * am),
        }
    }

    #[inline(always)]
    fn rhs(&self, t: f64, y: &[f64; 2]) -> [f64; 2] {
        let [alpha, theta] = *y;
        let gamma = self.shear.rate(t);
        let (sin2, cos2) = (2.0 * theta).sin_cos();
        let b = tumbling_factor(&PaperFitV09, self.v, alpha).value;
        let wall = 1.0 - alpha * alpha * self.inv_alpha_max2;
        let s = PaperFitV09.restoring_force(alpha).value;
        [
            wall * (self.relax * s + gamma * self.coupling * sin2),
            0.5 * gamma * (b * cos2 - 1.0),
        ]
    }
}

fn bench(c: &mut Criterion) {
    let shear = ShearProtocol::oscillatory(1.0, 0.1);
    let model = Deformable::new(
        PaperFitV09,
        Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        },
        shear,
    );
    let rigid = FixedShape::rigid(
        &PaperFitV09,
        Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        },
        shear,
    );
    // A spread of states so the branch predictor and caches see realistic inputs.
    let states: Vec<[f64; 2]> = (0..64)
        .map(|i| [0.3 + 0.0008 * i as f64, -0.5 + 0.015 * i as f64])
        .collect();
    c.bench_function("rhs/deformable", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & 63;
            black_box(model.rhs(black_box(i as f64 * 0.01), black_box(&states[i])))
        })
    });
    let eq4 = Eq4Rhs::new(
        Viscosities {
            eta_in: 1.0,
            eta_mb: 0.0,
        },
        shear,
    );
    c.bench_function("rhs/deformable_eq4", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & 63;
            black_box(eq4.rhs(black_box(i as f64 * 0.01), black_box(&states[i])))
        })
    });
    c.bench_function("rhs/rigid", |b| {
        let mut i = 0usize;
        b.iter(|| {
            i = (i + 1) & 63;
            black_box(rigid.rhs(black_box(i as f64 * 0.01), black_box(&[states[i][1]])))
        })
    });
    // 10 000 RK4 steps of the TT scene per iteration; criterion reports time per iteration,
    // so ns per step = time / 1e4.
    let rk4 = Rk4::new(5e-4);
    c.bench_function("rk4/deformable_10000_steps", |b| {
        b.iter(|| {
            black_box(
                rk4.integrate(&model, 0.0, black_box([0.325, 0.0]), &[5.0])
                    .unwrap(),
            )
        })
    });

    // One TT solve over 10 periods at rtol 1e-9 per pair: time / RHS evaluations, against
    // rhs/deformable, is the loop's overhead per evaluation.
    for pair in Pair::ALL {
        let m = Explicit::new(pair, 1e-9, 1e-11);
        let evals = m
            .integrate(&model, 0.0, [0.325, 0.0], &[100.0])
            .unwrap()
            .stats
            .rhs_evals;
        c.bench_function(
            &format!("solve/{}_tt_rtol1e-9_{evals}_rhs", pair.name()),
            |b| {
                b.iter(|| {
                    black_box(
                        m.integrate(&model, 0.0, black_box([0.325, 0.0]), &[100.0])
                            .unwrap(),
                    )
                })
            },
        );
    }

    // Issue 14, item 5: diffsol's tsit45 at rtol 1e-12 on the TT scene, to one stop and to
    // the scene's 200 sample stops (`set_stop_time` at each): time / steps against
    // 6 x rhs/deformable (FSAL: six new stages per step) is diffsol's cost per step beyond
    // the RHS; the two stop counts separate the stop handling from the step itself.
    let tsit = Diffsol::new(Scheme::Tsit45, 1e-12, 1e-14);
    let samples: Vec<f64> = (1..=200).map(|k| k as f64 * 0.5).collect();
    for (label, stops) in [("1_stop", vec![100.0]), ("200_stops", samples)] {
        let stats = tsit
            .integrate(&model, 0.0, [0.325, 0.0], &stops)
            .unwrap()
            .stats;
        c.bench_function(
            &format!(
                "solve/tsit45_tt_rtol1e-12_{label}_{}_steps_{}_rhs",
                stats.steps, stats.rhs_evals
            ),
            |b| {
                b.iter(|| {
                    black_box(
                        tsit.integrate(&model, 0.0, black_box([0.325, 0.0]), &stops)
                            .unwrap(),
                    )
                })
            },
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
