//! The one source of every numeric setting's allowed range.
//!
//! Each [`Range`] names its field, its bounds (open or closed) and a note; the scene
//! validation, the integrators' own checks, the command line's flags and the README's table
//! all read these constants, so a range is written once. `vesicle list` prints them, and a
//! test checks that the README states each one as written here.

use serde::Serialize;

/// One bound of a [`Range`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Bound {
    /// `value >= x` (lower) or `value <= x` (upper).
    Closed(f64),
    /// `value > x` (lower) or `value < x` (upper).
    Open(f64),
}

/// The allowed values of one numeric field: finite, between `lo` and `hi`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    /// The field's name as a user writes it (dotted scene path, e.g. `vesicle.eta_in`).
    pub field: &'static str,
    /// Lower bound.
    pub lo: Bound,
    /// Upper bound.
    pub hi: Bound,
    /// The range as text, `lo <= name <= hi` (equal to [`Range::describe`], checked by a
    /// test; kept as a constant so errors with a `&'static str` can carry it).
    pub allowed: &'static str,
    /// What the field means, or a remark on its range (may be empty).
    pub note: &'static str,
}

pub use crate::error::short;

impl Range {
    /// Whether `v` is allowed.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && match self.lo {
                Bound::Closed(x) => v >= x,
                Bound::Open(x) => v > x,
            }
            && match self.hi {
                Bound::Closed(x) => v <= x,
                Bound::Open(x) => v < x,
            }
    }

    /// The range as `lo <= name <= hi` with the last segment of the field's name.
    pub fn describe(&self) -> String {
        let name = self.field.rsplit('.').next().unwrap_or(self.field);
        let (lo, lo_op) = match self.lo {
            Bound::Closed(x) => (x, "<="),
            Bound::Open(x) => (x, "<"),
        };
        let (hi, hi_op) = match self.hi {
            Bound::Closed(x) => (x, "<="),
            Bound::Open(x) => (x, "<"),
        };
        format!("{} {lo_op} {name} {hi_op} {}", short(lo), short(hi))
    }

    /// `Ok(v)` if allowed, else the scene error naming the field, the value and the range.
    pub fn check(&self, v: f64) -> Result<f64, crate::error::SceneError> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(crate::error::SceneError::invalid(
                self.field,
                short(v),
                self.describe(),
            ))
        }
    }
}

const fn range(
    field: &'static str,
    lo: Bound,
    hi: Bound,
    allowed: &'static str,
    note: &'static str,
) -> Range {
    Range {
        field,
        lo,
        hi,
        allowed,
        note,
    }
}

use Bound::{Closed, Open};

/// Viscosity contrast `eta_in / eta_0`.
pub const ETA_IN: Range = range(
    "vesicle.eta_in",
    Open(0.0),
    Closed(1e6),
    "0 < eta_in <= 1e6",
    "viscosity contrast",
);
/// Reduced membrane viscosity.
pub const ETA_MB: Range = range(
    "vesicle.eta_mb",
    Closed(0.0),
    Closed(1e6),
    "0 <= eta_mb <= 1e6",
    "reduced membrane viscosity; 0 with paper-fit",
);
/// Mean shear rate `gamma_m`.
pub const MEAN: Range = range(
    "flow.mean",
    Closed(-1e6),
    Closed(1e6),
    "-1e6 <= mean <= 1e6",
    "mean shear rate",
);
/// Shear amplitude `gamma_0`.
pub const AMPLITUDE: Range = range(
    "flow.amplitude",
    Closed(0.0),
    Closed(1e6),
    "0 <= amplitude <= 1e6",
    "shear amplitude",
);
/// Shear frequency `f` (0: steady).
pub const FREQUENCY: Range = range(
    "flow.frequency",
    Closed(0.0),
    Closed(1e6),
    "0 <= frequency <= 1e6",
    "0 means steady shear",
);
/// Initial angle (radians).
pub const THETA: Range = range(
    "initial.theta",
    Closed(-1e6),
    Closed(1e6),
    "-1e6 <= theta <= 1e6",
    "radians",
);
/// End time of a run.
pub const END: Range = range(
    "time.end",
    Open(0.0),
    Closed(1e7),
    "0 < end <= 1e7",
    "also end * frequency <= 1e7 shear periods",
);
/// Relative tolerance of every adaptive integrator.
pub const RTOL: Range = range(
    "integrator.rtol",
    Closed(1e-14),
    Closed(0.1),
    "1e-14 <= rtol <= 0.1",
    "adaptive methods",
);
/// Absolute tolerance of every adaptive integrator.
pub const ATOL: Range = range(
    "integrator.atol",
    Closed(1e-16),
    Closed(0.1),
    "1e-16 <= atol <= 0.1",
    "adaptive methods",
);
/// Step of the fixed-step integrators.
pub const DT: Range = range(
    "integrator.dt",
    Open(0.0),
    Closed(1.0),
    "0 < dt <= 1",
    "fixed-step methods",
);
/// Steady shear rate of `vesicle steady` / `steady-boundaries`.
pub const STEADY_SHEAR: Range = range(
    "shear",
    Open(0.0),
    Closed(1e4),
    "0 < shear <= 1e4",
    "steady shear rate",
);

/// Every range, in the README's order.
pub const ALL: &[Range] = &[
    ETA_IN,
    ETA_MB,
    MEAN,
    AMPLITUDE,
    FREQUENCY,
    THETA,
    END,
    RTOL,
    ATOL,
    DT,
    STEADY_SHEAR,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_open_and_closed() {
        assert!(ETA_IN.contains(1e6) && !ETA_IN.contains(0.0) && !ETA_IN.contains(f64::NAN));
        assert!(RTOL.contains(1e-14) && !RTOL.contains(1e-15) && !RTOL.contains(0.2));
        assert_eq!(ETA_IN.describe(), "0 < eta_in <= 1e6");
        assert_eq!(RTOL.describe(), "1e-14 <= rtol <= 0.1");
        assert_eq!(short(1e300), "1e300");
        for r in ALL {
            assert_eq!(r.allowed, r.describe(), "{}", r.field);
        }
        assert_eq!(short(0.325), "0.325");
        let err = AMPLITUDE.check(-1.0).unwrap_err().to_string();
        assert!(
            err.contains("flow.amplitude")
                && err.contains("-1")
                && err.contains("0 <= amplitude <= 1e6"),
            "{err}"
        );
    }
}
