//! The truth's own right-hand side (crates/vesicle-truth, written from docs/model.md) against
//! the kernel's f64 right-hand side at 2000 random states of the paper-fit deformable model and
//! 1000 of the fixed-shape models, over the parameter ranges the golden scenes use and beyond.
//!
//! Error budget (derived, per component): the truth is evaluated at 128 bits on the f64
//! inputs, so it is exact to 1e-37 and the difference is the kernel's rounding. The kernel
//! evaluates each term with at most ~20 correctly rounded operations, libm's exp/sqrt (within
//! 1 ulp) and its own sin/cos (within 2 ulp of libm, `model::trig`); a term's rounding is then
//! at most about 32 eps of its magnitude, and a sum's at most 32 eps of the sum of the
//! magnitudes of its terms (cancellation cannot make an absolute error larger than that):
//! * theta' = gamma/2 (-1 + B cos 2theta): 64 eps * |gamma|/2 * (1 + |B|) (B itself carries
//!   about 20 eps, through f2's exp(124 (a - 0.39)) whose argument's rounding is 48 eps
//!   absolute, and 1/f1);
//! * alpha' = w (c S + gamma A1 sin 2theta): 64 eps * (c (30 a + 820 a^5 + 1.7/sqrt(a_max) +
//!   1.7/sqrt(a_max - a) * (1 + a_max/(a_max - a))) + |gamma| A1), the last factor the
//!   amplification of the rounding of `a_max - a` near the wall.
//!
//! * and the shear rate's own rounding, which both carry: the phase `2 pi f t` is rounded to
//!   about 4 eps of its size before the sine sees it, so `|d gamma| <= gamma_0 4 eps
//!   (2 pi f t + 1)`; it enters theta' as `|d gamma|/2 (1 + |B|)` and alpha' as `|d gamma| A1`
//!   (this term grows with t: it is a genuine rounding of the f64 problem, about 1e-13 at
//!   t = 200, f = 2).
//!
//! 64 eps is about 1.4e-14 relative: a wrong formula (a sign, a factor, a misread constant)
//! moves the value by far more than that.

use vesicle_ks::model::{
    Deformable, FixedShape, PaperFitV09, ShearProtocol, VectorField, Viscosities,
};
use vesicle_truth::{with_precision, Big, Kind, Model, Real, Shear};

/// A small deterministic generator (SplitMix64), so failures are reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

const EPS: f64 = f64::EPSILON;

/// `gamma_0 4 eps (2 pi f t + 1)`: the shear rate's error from its phase's rounding.
fn phase_rounding(shear: &Shear, t: f64) -> f64 {
    shear.amplitude * 4.0 * EPS * (2.0 * std::f64::consts::PI * shear.frequency * t + 1.0)
}

#[test]
fn deformable_rhs_agrees_with_the_kernel_within_the_rounding_budget() {
    let mut rng = Rng(20_261_224);
    let am = PaperFitV09::ALPHA_MAX;
    let mut worst = [0.0f64; 2];
    for case in 0..2000 {
        let eta = [1.0, 0.3, 6.0, 8.0, rng.range(0.1, 20.0)][case % 5];
        let shear = Shear {
            mean: [0.0, 1.0, rng.range(-10.0, 10.0)][case % 3],
            amplitude: rng.range(0.0, 10.0),
            frequency: rng.range(0.001, 2.0),
        };
        let a = rng.range(1e-3, am * (1.0 - 1e-6));
        let theta = rng.range(-10.0, 10.0);
        let t = rng.range(0.0, 200.0);
        let kernel = Deformable::new(
            PaperFitV09,
            Viscosities {
                eta_in: eta,
                eta_mb: 0.0,
            },
            ShearProtocol {
                mean: shear.mean,
                amplitude: shear.amplitude,
                frequency: shear.frequency,
            },
        );
        let k = kernel.rhs(t, &[a, theta]);
        let model = Model {
            kind: Kind::Deformable,
            eta_in: eta,
            eta_mb: 0.0,
            reduced_volume: 0.9,
            shear,
            alpha_rest: None,
        };
        let (truth, b, gamma) = with_precision(128, || {
            let p = model.prepare::<Big>();
            let mut dy = vec![Big::of(0.0), Big::of(0.0)];
            p.rhs(&Big::of(t), &[Big::of(a), Big::of(theta)], &mut dy)
                .unwrap();
            (
                [dy[0].to_f64(), dy[1].to_f64()],
                model.tumbling_factor(&Big::of(a)).to_f64(),
                shear.rate(&Big::of(t)).to_f64(),
            )
        });
        let d = 32.0 + 23.0 * eta;
        let c = 45.0 / (8.0 * std::f64::consts::PI * d * 0.9);
        let gap = am - a;
        let s_terms =
            30.0 * a + 820.0 * a.powi(5) + 1.7 / am.sqrt() + 1.7 / gap.sqrt() * (1.0 + am / gap);
        let dgamma = phase_rounding(&shear, t);
        let budget = [
            64.0 * EPS * (c * s_terms + gamma.abs() * 30.0 / d) + dgamma * 30.0 / d,
            (64.0 * EPS * gamma.abs() + dgamma) / 2.0 * (1.0 + b.abs()),
        ];
        for i in 0..2 {
            let e = (k[i] - truth[i]).abs();
            assert!(
                e <= budget[i].max(f64::MIN_POSITIVE),
                "case {case}: component {i} at eta {eta}, {shear:?}, a {a}, theta {theta}, t {t}: kernel {} truth {} (diff {e:e} > {:e})",
                k[i],
                truth[i],
                budget[i]
            );
            worst[i] = worst[i].max(e / budget[i].max(f64::MIN_POSITIVE));
        }
    }
    eprintln!(
        "largest difference / budget: alpha' {:.3}, theta' {:.3}",
        worst[0], worst[1]
    );
}

#[test]
fn fixed_shape_rhs_agrees_with_the_kernel_within_the_rounding_budget() {
    let mut rng = Rng(7);
    for case in 0..1000 {
        let eta = rng.range(0.1, 20.0);
        let shear = Shear {
            mean: rng.range(-5.0, 5.0),
            amplitude: rng.range(0.0, 10.0),
            frequency: rng.range(0.001, 2.0),
        };
        let protocol = ShearProtocol {
            mean: shear.mean,
            amplitude: shear.amplitude,
            frequency: shear.frequency,
        };
        let jeffery = case % 2 == 1;
        let kernel = if jeffery {
            FixedShape::jeffery(&PaperFitV09, protocol)
        } else {
            FixedShape::rigid(
                &PaperFitV09,
                Viscosities {
                    eta_in: eta,
                    eta_mb: 0.0,
                },
                protocol,
            )
        };
        let theta = rng.range(-10.0, 10.0);
        let t = rng.range(0.0, 200.0);
        let k = kernel.rhs(t, &[theta])[0];
        let model = Model {
            kind: if jeffery { Kind::Jeffery } else { Kind::Rigid },
            eta_in: eta,
            eta_mb: 0.0,
            reduced_volume: 0.9,
            shear,
            alpha_rest: Some(kernel.alpha),
        };
        let (truth, b, gamma) = with_precision(128, || {
            let p = model.prepare::<Big>();
            let mut dy = vec![Big::of(0.0)];
            p.rhs(&Big::of(t), &[Big::of(theta)], &mut dy).unwrap();
            (
                dy[0].to_f64(),
                model.fixed_b::<Big>().to_f64(),
                shear.rate(&Big::of(t)).to_f64(),
            )
        });
        // the kernel's B is its own f64 (rounded once more than the truth's): 64 eps as above
        let budget = (64.0 * EPS * gamma.abs() + phase_rounding(&shear, t)) / 2.0 * (1.0 + b.abs());
        assert!(
            (k - truth).abs() <= budget.max(f64::MIN_POSITIVE),
            "case {case} ({}): kernel {k} truth {truth} budget {budget:e}; B kernel {} truth {b}",
            if jeffery { "jeffery" } else { "rigid" },
            kernel.b
        );
    }
}

/// The kernel's f64 rest shape is the fit's zero to within the f64 rounding of the root
/// (|S'| ~ 100 near it, S's rounding ~ 1e-15: the root is good to ~1e-16).
#[test]
fn kernel_rest_shape_is_the_fit_zero() {
    let kernel = FixedShape::jeffery(&PaperFitV09, ShearProtocol::steady(1.0));
    let own = with_precision(192, || {
        vesicle_truth::PaperFit::rest_shape::<Big>().to_f64()
    });
    assert!(
        (kernel.alpha - own).abs() < 1e-15,
        "kernel {} truth {own}",
        kernel.alpha
    );
}
