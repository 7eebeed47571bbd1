//! Sine and cosine for the right-hand sides: the shear phase `sin(2 pi f t)` and the
//! inclination terms `sin 2theta`, `cos 2theta` (issue 14: libm's `sin` and `sincos` were
//! about 40 % of an explicit run's time).
//!
//! Cody–Waite reduction by quadrants, `x = q pi/2 + r`, `|r| <= pi/4`, with `pi/2` split in
//! three parts (`DP1 + DP2 + DP3`, the first two with 26 significant bits so `q DP1`,
//! `q DP2` are exact), then the minimax polynomials of S. L. Moshier's Cephes library
//! (`sin.c`, "Cephes Mathematical Library", 1984–1992; also the coefficients of A. Fog's
//! vector class library) on `[0, pi/4]`:
//!
//! ```text
//! sin r = r + r z P(z),   cos r = 1 - z/2 + z^2 Q(z),   z = r^2
//! sin x = (+s, +c, -s, -c)[q mod 4],   cos x = (+c, -s, -c, +s)[q mod 4]
//! ```
//! `q` is rounded with the `1.5 * 2^52` shift (no SSE4.1 `round` needed), and `q mod 4` read
//! from the low bits of the shifted value, so [`sin_cos_reduced`] is branch-free and
//! vectorises (the SDE lanes run it on eight values at once, bit for bit the same). Accuracy:
//! about 1 ulp, `|error| <= 4.4e-16` against libm (tests). `|x| > 1e8` and non-finite `x`
//! get libm's value (NaN for NaN and infinities).

/// `pi/2` in three parts, `DP1 + DP2 + DP3` (module docs): Cephes' `pi/4` split, doubled.
const HALF_PI_PARTS: [f64; 3] = [
    2.0 * 7.85398125648498535156e-1,
    2.0 * 3.77489470793079817668e-8,
    2.0 * 2.69515142907905952645e-15,
];

/// Largest `|x|` for which the reduction is exact (`q DP1` exact for `|q| < 2^26`,
/// `q = round(2x/pi)`); beyond it [`sin_cos`] falls back to libm.
pub const REDUCTION_LIMIT: f64 = 1.0e8;

/// `(sin x, cos x)` for `|x| <= REDUCTION_LIMIT` (module docs); any value for larger or
/// non-finite `x` (callers fall back to libm there, as [`sin_cos`] does).
#[inline(always)]
pub fn sin_cos_reduced(x: f64) -> (f64, f64) {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    let [dp1, dp2, dp3] = HALF_PI_PARTS;
    const SIN: [f64; 6] = [
        1.58962301576546568060e-10,
        -2.50507477628578072866e-8,
        2.75573136213857245213e-6,
        -1.98412698295895385996e-4,
        8.33333333332211858878e-3,
        -1.66666666666666307295e-1,
    ];
    const COS: [f64; 6] = [
        -1.13585365213876817300e-11,
        2.08757008419747316778e-9,
        -2.75573141792967388112e-7,
        2.48015872888517045348e-5,
        -1.38888888888730564116e-3,
        4.16666666666665929218e-2,
    ];
    let shifted = x * std::f64::consts::FRAC_2_PI + SHIFT;
    let q = shifted - SHIFT;
    let quadrant = shifted.to_bits();
    let r = ((x - q * dp1) - q * dp2) - q * dp3;
    let z = r * r;
    let mut p = SIN[0];
    let mut c = COS[0];
    for k in 1..6 {
        p = p * z + SIN[k];
        c = c * z + COS[k];
    }
    let s = r + r * z * p;
    let c = (1.0 - 0.5 * z) + z * z * c;
    // odd quadrant: sin and cos swap
    let odd = 0u64.wrapping_sub(quadrant & 1);
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin_bits = (cb & odd) | (sb & !odd);
    let cos_bits = (sb & odd) | (cb & !odd);
    (
        f64::from_bits(sin_bits ^ ((quadrant & 2) << 62)),
        f64::from_bits(cos_bits ^ ((quadrant.wrapping_add(1) & 2) << 62)),
    )
}

/// Whether [`sin_cos_reduced`] does not apply to `x` (libm's value is used instead).
#[inline(always)]
pub fn needs_libm(x: f64) -> bool {
    x.is_nan() || x.abs() > REDUCTION_LIMIT
}

/// `(sin x, cos x)` (module docs).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if needs_libm(x) {
        x.sin_cos()
    } else {
        sin_cos_reduced(x)
    }
}

/// `sin x` ([`sin_cos`]).
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    sin_cos(x).0
}

/// `pi` in three parts, twice [`HALF_PI_PARTS`] (doubling is exact): the first two have 26
/// significant bits, so `k PI_PARTS[0]` and `k PI_PARTS[1]` are exact for `|k| < 2^26`.
const PI_PARTS: [f64; 3] = [
    2.0 * HALF_PI_PARTS[0],
    2.0 * HALF_PI_PARTS[1],
    2.0 * HALF_PI_PARTS[2],
];

/// An angle reduced toward zero modulo `pi`: `(r, k)` with `theta = r + k pi`, `k` a whole
/// number (as `f64`) and `|r| < pi` (up to the last bit), `r` of the sign of `theta`. The
/// model is `pi`-periodic in `theta`, so a run from `r` is the run from `theta` shifted by
/// `k pi` ([`unreduce_mod_pi`]); but a stage value near `theta = 1e6` is rounded to
/// `ulp(1e6) = 1.2e-10`, and that rounding, fed through `sin 2theta` into `d alpha/dt`, is an
/// error estimate no tight tolerance can pass (the step size collapses). `|theta| < pi` gives
/// `k = 0` and `r = theta`, the same bits.
///
/// Cody–Waite with the three parts of `PI_PARTS`: `theta - k PI_PARTS[0]` is exact (both
/// are multiples of `ulp(theta)`'s grid, and the difference is below `4`), so `r` is good to
/// about `ulp(r) + |k| 1e-31`. Valid for `|theta| < 2^26 pi` (`2.1e8`; the scenes' angles are
/// at most `1e6`); larger or non-finite angles come back as `(theta, 0)`.
pub fn reduce_mod_pi(theta: f64) -> (f64, f64) {
    let k = (theta / std::f64::consts::PI).trunc();
    if k == 0.0 || k.is_nan() || k.abs() >= 67_108_864.0 {
        return (theta, 0.0);
    }
    let r = ((theta - k * PI_PARTS[0]) - k * PI_PARTS[1]) - k * PI_PARTS[2];
    (r, k)
}

/// The angle `r + k pi` of a [`reduce_mod_pi`] pair, summed from the smallest part up so that
/// `unreduce_mod_pi(reduce_mod_pi(theta))` is `theta` again (within its last bit); `k = 0`
/// gives `r` itself.
pub fn unreduce_mod_pi(r: f64, k: f64) -> f64 {
    if k == 0.0 {
        return r;
    }
    ((r + k * PI_PARTS[2]) + k * PI_PARTS[1]) + k * PI_PARTS[0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Against libm on 2e5 points in [-200, 200] (the angles and shear phases of the scenes)
    /// and on a few far ones: Cephes states a peak relative error of ~2.2e-16 on
    /// [-pi/4, pi/4]; after the exact reduction, |error| <= 2 ulp of 1 (4.4e-16) is the budget
    /// (either side may be 1 ulp off the true value).
    #[test]
    fn matches_libm() {
        let mut worst: f64 = 0.0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            worst = worst.max((s - es).abs()).max((c - ec).abs());
            assert_eq!(sin(x).to_bits(), s.to_bits());
        };
        for i in 0..50_000 {
            let base = -200.0 + 400.0 * (i as f64) / 50_000.0;
            for x in [base, base + 1e-3, -base * 0.37, base * 1e-4] {
                check(x);
            }
        }
        for x in [1e7 + 0.3, -3e7, 9.9e7, 12345.678] {
            check(x);
        }
        assert!(worst <= 4.5e-16, "worst |error| {worst:e}");
    }

    /// Quadrant signs at exact multiples of pi/2, and libm beyond the reduction range.
    #[test]
    fn quadrants_and_fallback() {
        let signs: Vec<f64> = [0.0, PI / 2.0, PI, -PI / 2.0]
            .iter()
            .map(|&x| sin(x).signum())
            .collect();
        assert_eq!(signs, [1.0, 1.0, 1.0, -1.0]);
        assert!((sin_cos(PI).1 + 1.0).abs() < 1e-15 && (sin(PI / 2.0) - 1.0).abs() < 1e-15);
        assert_eq!(sin(1e12), 1e12f64.sin());
        assert_eq!(sin_cos(-1e9).1, (-1e9f64).cos());
        assert!(sin(f64::NAN).is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }

    /// The reduction against an independent one: `theta - k pi` with `k pi` as an exact
    /// two-product (`fma`) of `k` and `PI`, then `PI`'s tail `1.2246467991473532e-16`, whose
    /// own error (`|k| 2^-53` of the tail) is far below `r`'s last bit. Budget: the two
    /// roundings of `r` on either side, `2 ulp(r)`. `|r| < pi`, `r` has the sign of `theta`,
    /// and the round trip gives the input bits back.
    #[test]
    fn reduce_mod_pi_is_exact_and_round_trips() {
        const PI_TAIL: f64 = 1.2246467991473532e-16;
        for &theta in &[
            -1e6,
            1e6,
            3.5,
            -3.5,
            1000.0 * PI + 1e-3,
            -123456.789,
            7.0e5 + 0.25,
            2.0e8,
        ] {
            let (r, k) = reduce_mod_pi(theta);
            assert!(
                r.abs() < PI && k == k.trunc() && k != 0.0,
                "{theta}: {r} {k}"
            );
            assert!(r.signum() == theta.signum(), "{theta}: r = {r}");
            let p = k * PI;
            let p_err = k.mul_add(PI, -p);
            let reference = ((theta - p) - p_err) - k * PI_TAIL;
            let ulp = f64::EPSILON * r.abs().max(f64::MIN_POSITIVE);
            assert!(
                (r - reference).abs() <= 2.0 * ulp,
                "{theta}: {r} {reference}"
            );
            assert_eq!(unreduce_mod_pi(r, k), theta, "{theta}");
            // the model sees the same angle: sin 2theta from the reduced angle, within 2r's
            // 4 ulp of pi and one ulp of 1 on either side (4e-15), for every theta
            let (s, es) = (sin(2.0 * r), (2.0 * theta).sin());
            assert!((s - es).abs() <= 4e-15, "{theta}: {s} {es}");
        }
        assert_eq!(reduce_mod_pi(3.0), (3.0, 0.0));
        assert_eq!(reduce_mod_pi(-0.0).0.to_bits(), (-0.0f64).to_bits());
        assert_eq!(reduce_mod_pi(f64::NAN).1, 0.0);
        assert_eq!(reduce_mod_pi(1e300), (1e300, 0.0));
    }
}
