//! The number types the truth is generic over: `f64` (to compare the formulas with the kernel's
//! double-precision right-hand side) and [`Big`], a correctly rounded binary float of any
//! precision (astro-float), in which the reference solutions are computed.
//!
//! [`Big`]'s precision is a property of the thread, set for a computation by [`with_precision`]
//! (every operation rounds its result to that many bits, to nearest even), so the model and
//! the integrator are written once, with ordinary operators, for both types.

use astro_float::{BigFloat, Consts, Radix, RoundingMode};
use std::cell::{Cell, RefCell};
use std::cmp::Ordering;
use std::fmt;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic the truth's model and integrator need. Every operation of [`Big`] is
/// correctly rounded at the thread's precision; `f64`'s are libm's.
pub trait Real:
    Clone
    + fmt::Debug
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The f64 `x`, exactly (every f64 is representable at 53 bits or more).
    fn of(x: f64) -> Self;
    /// The integer `n`, exactly.
    fn int(n: i64) -> Self {
        Self::of(n as f64)
    }
    /// `pi` rounded to the precision.
    fn pi() -> Self;
    /// Square root.
    fn sqrt(&self) -> Self;
    /// `e^x`.
    fn exp(&self) -> Self;
    /// Natural logarithm.
    fn ln(&self) -> Self;
    /// Sine.
    fn sin(&self) -> Self;
    /// Cosine.
    fn cos(&self) -> Self;
    /// Arctangent.
    fn atan(&self) -> Self;
    /// Hyperbolic tangent.
    fn tanh(&self) -> Self;
    /// Absolute value.
    fn abs(&self) -> Self;
    /// The nearest f64 (for reporting errors and for the step-size controller).
    fn to_f64(&self) -> f64;
    /// Neither NaN nor infinite.
    fn is_finite(&self) -> bool;
    /// `x^n` by repeated multiplication.
    fn powi(&self, n: u32) -> Self {
        let mut r = Self::of(1.0);
        for _ in 0..n {
            r = r * self.clone();
        }
        r
    }
}

impl Real for f64 {
    fn of(x: f64) -> Self {
        x
    }
    fn pi() -> Self {
        std::f64::consts::PI
    }
    fn sqrt(&self) -> Self {
        f64::sqrt(*self)
    }
    fn exp(&self) -> Self {
        f64::exp(*self)
    }
    fn ln(&self) -> Self {
        f64::ln(*self)
    }
    fn sin(&self) -> Self {
        f64::sin(*self)
    }
    fn cos(&self) -> Self {
        f64::cos(*self)
    }
    fn atan(&self) -> Self {
        f64::atan(*self)
    }
    fn tanh(&self) -> Self {
        f64::tanh(*self)
    }
    fn abs(&self) -> Self {
        f64::abs(*self)
    }
    fn to_f64(&self) -> f64 {
        *self
    }
    fn is_finite(&self) -> bool {
        f64::is_finite(*self)
    }
}

const RM: RoundingMode = RoundingMode::ToEven;

thread_local! {
    static PRECISION: Cell<usize> = const { Cell::new(128) };
    static CONSTS: RefCell<Option<Consts>> = const { RefCell::new(None) };
}

/// The thread's precision of [`Big`] in bits.
pub fn precision() -> usize {
    PRECISION.with(Cell::get)
}

/// Runs `f` with [`Big`] rounding to `bits` bits (rounded up to a multiple of 64 by
/// astro-float), restoring the previous precision afterwards.
pub fn with_precision<T>(bits: usize, f: impl FnOnce() -> T) -> T {
    struct Restore(usize);
    impl Drop for Restore {
        fn drop(&mut self) {
            PRECISION.with(|p| p.set(self.0));
        }
    }
    let _restore = Restore(PRECISION.with(|p| p.replace(bits.max(64))));
    f()
}

fn consts<T>(f: impl FnOnce(&mut Consts) -> T) -> T {
    CONSTS.with(|c| {
        let mut c = c.borrow_mut();
        let cc = c.get_or_insert_with(|| Consts::new().expect("astro-float constants cache"));
        f(cc)
    })
}

/// A binary floating-point number of the thread's precision ([`with_precision`]).
#[derive(Clone)]
pub struct Big(BigFloat);

impl Big {
    /// Parses a decimal string (as written in truth files), rounded to the precision.
    pub fn parse(s: &str) -> Option<Big> {
        let x = consts(|cc| BigFloat::parse(s, Radix::Dec, precision(), RM, cc));
        (!x.is_nan()).then_some(Big(x))
    }

    /// The value as a decimal string with `digits` significant digits (scientific notation,
    /// `d.ddd...e±x`, parseable by [`Big::parse`] and, to the nearest f64, by Rust and Python).
    pub fn to_decimal(&self, digits: usize) -> String {
        let s = consts(|cc| self.0.format(Radix::Dec, RM, cc)).unwrap_or_else(|_| "NaN".into());
        round_decimal(&s, digits)
    }
}

/// Rounds astro-float's decimal output (`[-]d.ddde[+-]x` or `[-]0.0`) to `digits`
/// significant digits, half away from zero on the digit string.
fn round_decimal(s: &str, digits: usize) -> String {
    let (neg, body) = match s.strip_prefix('-') {
        Some(b) => (true, b),
        None => (false, s),
    };
    let (mant, exp) = match body.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i64>().unwrap_or(0)),
        None => (body, 0),
    };
    let (int_part, frac_part) = mant.split_once('.').unwrap_or((mant, ""));
    let all: String = format!("{int_part}{frac_part}");
    // position of the decimal point relative to the digit string's start
    let mut point = int_part.len() as i64 + exp;
    let lead = all.bytes().take_while(|b| *b == b'0').count();
    let sig: Vec<u8> = all.bytes().skip(lead).map(|b| b - b'0').collect();
    point -= lead as i64;
    if sig.is_empty() {
        return "0.0".into();
    }
    let mut kept: Vec<u8> = sig.iter().copied().take(digits).collect();
    while kept.len() < digits {
        kept.push(0);
    }
    if sig.len() > digits && sig[digits] >= 5 {
        let mut i = digits;
        loop {
            if i == 0 {
                kept.insert(0, 1);
                kept.truncate(digits);
                point += 1;
                break;
            }
            i -= 1;
            if kept[i] == 9 {
                kept[i] = 0;
            } else {
                kept[i] += 1;
                break;
            }
        }
    }
    let first = kept[0];
    let rest: String = kept[1..].iter().map(|d| char::from(b'0' + d)).collect();
    format!(
        "{}{}.{}e{}",
        if neg { "-" } else { "" },
        first,
        rest,
        point - 1
    )
}

impl fmt::Debug for Big {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.to_decimal(40))
    }
}

impl fmt::Display for Big {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.to_decimal(30))
    }
}

impl PartialEq for Big {
    fn eq(&self, o: &Self) -> bool {
        self.0.cmp(&o.0) == Some(0)
    }
}

impl PartialOrd for Big {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        self.0.cmp(&o.0).map(|c| c.cmp(&0))
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident) => {
        impl $tr for Big {
            type Output = Big;
            #[inline]
            fn $f(self, o: Big) -> Big {
                Big(self.0.$f(&o.0, precision(), RM))
            }
        }
    };
}
binary!(Add, add);
binary!(Sub, sub);
binary!(Mul, mul);
binary!(Div, div);

impl Neg for Big {
    type Output = Big;
    fn neg(self) -> Big {
        Big(self.0.neg())
    }
}

impl Real for Big {
    fn of(x: f64) -> Self {
        Big(BigFloat::from_f64(x, precision().max(64)))
    }
    fn int(n: i64) -> Self {
        Big(BigFloat::from_i64(n, precision()))
    }
    fn pi() -> Self {
        Big(consts(|cc| cc.pi(precision(), RM)))
    }
    fn sqrt(&self) -> Self {
        Big(self.0.sqrt(precision(), RM))
    }
    fn exp(&self) -> Self {
        Big(consts(|cc| self.0.exp(precision(), RM, cc)))
    }
    fn ln(&self) -> Self {
        Big(consts(|cc| self.0.ln(precision(), RM, cc)))
    }
    fn sin(&self) -> Self {
        Big(consts(|cc| self.0.sin(precision(), RM, cc)))
    }
    fn cos(&self) -> Self {
        Big(consts(|cc| self.0.cos(precision(), RM, cc)))
    }
    fn atan(&self) -> Self {
        Big(consts(|cc| self.0.atan(precision(), RM, cc)))
    }
    fn tanh(&self) -> Self {
        Big(consts(|cc| self.0.tanh(precision(), RM, cc)))
    }
    fn abs(&self) -> Self {
        Big(self.0.abs())
    }
    fn to_f64(&self) -> f64 {
        if self.0.is_nan() {
            return f64::NAN;
        }
        if self.0.is_inf_pos() {
            return f64::INFINITY;
        }
        if self.0.is_inf_neg() {
            return f64::NEG_INFINITY;
        }
        // 25 digits, then Rust's correctly rounded parse: the double rounding is off the
        // nearest f64 only when the value lies within 1e-25 relative of a midpoint, far below
        // anything this is used for (error magnitudes and step-size control).
        self.to_decimal(25).parse().unwrap_or(f64::NAN)
    }
    fn is_finite(&self) -> bool {
        !(self.0.is_nan() || self.0.is_inf())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimal_rounding() {
        assert_eq!(round_decimal("1.2345e2", 3), "1.23e2");
        assert_eq!(round_decimal("9.996e-3", 3), "1.00e-2");
        assert_eq!(round_decimal("-0.0015", 2), "-1.5e-3");
        assert_eq!(round_decimal("0.0", 5), "0.0");
    }

    #[test]
    fn f64_round_trip_is_exact() {
        with_precision(128, || {
            for x in [0.1, -1e-300, 3.0e200, std::f64::consts::PI, 0.356] {
                assert_eq!(Big::of(x).to_f64().to_bits(), x.to_bits(), "{x}");
            }
        });
    }

    #[test]
    fn precision_is_scoped() {
        with_precision(192, || {
            assert_eq!(precision(), 192);
            with_precision(256, || assert_eq!(precision(), 256));
            assert_eq!(precision(), 192);
        });
    }

    /// sin^2 + cos^2 = 1 and exp(x) exp(-x) = 1 to the precision's rounding (a few ulp at
    /// 128 bits is 1e-37): a check of the library's functions independent of any table.
    #[test]
    fn identities_hold_to_the_precision() {
        with_precision(128, || {
            for x in [0.3, 2.5, -7.0, 123.456] {
                let b = Big::of(x);
                let one = b.sin() * b.sin() + b.cos() * b.cos() - Big::of(1.0);
                assert!(one.abs().to_f64() < 1e-36, "{x}: {one:?}");
                let e = b.exp() * (-b.clone()).exp() - Big::of(1.0);
                assert!(e.abs().to_f64() < 1e-36, "{x}: {e:?}");
                let s = b.abs().sqrt();
                let r = s.clone() * s - b.abs();
                assert!((r / b.abs()).abs().to_f64() < 1e-37, "{x}");
            }
        });
    }
}
