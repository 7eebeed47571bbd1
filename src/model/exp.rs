//! The exponential of the shape fit's `f2` term `exp(124 (alpha - 0.39))` (issue 14: libm's
//! `exp` is a call per value, so the batch kernel's lanes could not vectorise it).
//!
//! Reduction by `ln 2`, `x = n ln 2 + r`, `|r| <= ln 2 / 2`, with `ln 2` split in two parts
//! (Cody–Waite: `LN2_HI` has 17 significant bits, so `n LN2_HI` is exact for `|n| < 2^36`),
//! then the Taylor polynomial of degree 13 of `exp r` in Horner form, and the scale `2^n` put
//! into the exponent bits:
//!
//! ```text
//! exp x = 2^n (1 + r + r^2/2! + ... + r^13/13!),   n = round(x / ln 2)
//! ```
//! The truncation error is below `(ln 2/2)^14 / 14! = 4e-18` relative, so the result is within
//! about 1 ulp of `exp x` (tested against libm: at most 2 ulp apart). `n` is rounded with the
//! `1.5 * 2^52` shift, so [`exp_reduced`] is branch-free and vectorises; [`exp`] takes libm's
//! value where the reduction does not apply (`|x| > 700`, NaN), and the lane version does
//! the same per lane, so both give the same bits.

/// Largest `|x|` handled by [`exp_reduced`] (`2^n` stays a normal number).
pub const REDUCTION_LIMIT: f64 = 700.0;

/// The coefficients `1/k!`, `k = 0..=13`.
const INV_FACTORIAL: [f64; 14] = {
    let mut c = [1.0; 14];
    let mut k = 1;
    while k < 14 {
        c[k] = c[k - 1] / k as f64;
        k += 1;
    }
    c
};

/// `exp x` for `|x| <= REDUCTION_LIMIT` (module docs); any value beyond (callers fall back to
/// libm there, as [`exp`] does).
#[inline(always)]
pub fn exp_reduced(x: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0; // 1.5 * 2^52
    const LN2_HI: f64 = 0.693145751953125;
    const LN2_LO: f64 = 1.428606820309417232e-6;
    let shifted = x * std::f64::consts::LOG2_E + SHIFT;
    let n = shifted - SHIFT;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    let mut p = INV_FACTORIAL[13];
    for k in (0..13).rev() {
        p = p * r + INV_FACTORIAL[k];
    }
    // 2^n from the low bits of the shifted value (n is an integer in [-1010, 1010]).
    let n_bits = shifted.to_bits().wrapping_sub(SHIFT.to_bits()) as i64;
    let scale = f64::from_bits((n_bits + 1023).clamp(0, 2046) as u64 * (1u64 << 52));
    p * scale
}

/// Whether [`exp_reduced`] does not apply to `x` (libm's value is used instead).
#[inline(always)]
pub fn needs_libm(x: f64) -> bool {
    x.is_nan() || x.abs() > REDUCTION_LIMIT
}

/// `exp x` (module docs).
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    if needs_libm(x) {
        x.exp()
    } else {
        exp_reduced(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against libm on 2e5 points of [-700, 700] and densely on the fit's range [-50, 0]:
    /// each side may be 1 ulp off the true value, so at most 2 ulp apart (relative
    /// `2 * 2^-52 = 4.4e-16`) is the budget.
    #[test]
    fn matches_libm() {
        let mut worst: f64 = 0.0;
        let mut check = |x: f64| {
            let (a, e) = (exp(x), x.exp());
            worst = worst.max(((a - e) / e).abs());
        };
        for i in 0..100_000 {
            check(-700.0 + 1400.0 * i as f64 / 100_000.0);
            check(-50.0 + 50.0 * i as f64 / 100_000.0);
        }
        for x in [
            0.0,
            -0.0,
            1e-300,
            -1e-20,
            0.5 * std::f64::consts::LN_2,
            699.99,
        ] {
            check(x);
        }
        assert!(worst <= 4.5e-16, "worst relative difference {worst:e}");
        assert_eq!(exp(0.0), 1.0);
    }

    /// libm beyond the reduction range, NaN and the infinities.
    #[test]
    fn fallback() {
        assert_eq!(exp(-745.0), (-745.0f64).exp());
        assert_eq!(exp(709.0), 709.0f64.exp());
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
    }
}
