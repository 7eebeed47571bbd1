//! The one place that configures integrators by name: every entry of [`METHODS`] at given
//! settings ([`all`]), one entry ([`adaptive`], [`fixed`]), and the tolerance ladders that
//! `vesicle verify`, the benchmark and the tests sweep ([`Ladder`]).
//!
//! **Adding an integrator** (e.g. another embedded pair): its file, its variant in [`Pair`]
//! (with its arm in `Pair::name` and `Pair::ALL`) or [`Scheme`], and its line in
//! [`METHODS`]. Nothing here changes: [`adaptive`] looks the name up in `Pair` and `Scheme`,
//! so the scene schema, `vesicle list`, verify, the benchmark and the tests all pick it up.

use super::diffsol::{Diffsol, Scheme};
use super::rk4::{self, Rk4};
use super::{Explicit, Method, MethodInfo, Pair, METHODS};
use serde::Serialize;

/// The tolerances of one adaptive run: the local error per step is held below
/// `atol + rtol |y|` (componentwise).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
}

impl Tolerances {
    /// `(rtol, atol)`.
    pub const fn new(rtol: f64, atol: f64) -> Self {
        Self { rtol, atol }
    }
}

/// A tolerance ladder: the settings a sweep runs every integrator of the registry at. Each
/// adaptive method runs at every `rtol` with `atol = rtol * atol_per_rtol` (the states are
/// O(1), so a fixed ratio keeps the absolute part below the relative one); the fixed-step
/// method runs at every `dt`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ladder {
    /// Relative tolerances, loosest first.
    pub rtols: &'static [f64],
    /// `atol / rtol` at every rung.
    pub atol_per_rtol: f64,
    /// Step sizes of the fixed-step methods, largest first.
    pub dts: &'static [f64],
}

impl Ladder {
    /// `vesicle verify` and the integrator-agreement tests: every integrator once, RK4 at the
    /// paper's step 5e-4, the adaptive methods at rtol 1e-8, atol 1e-10.
    pub const VERIFY: Ladder = Ladder {
        rtols: &[1e-8],
        atol_per_rtol: 1e-2,
        dts: &[5e-4],
    };

    /// The work-precision benchmark (`vesicle bench`): rtol 1e-3 ... 1e-13 (issue 14: far
    /// enough that every pair of ours reaches an error of 1e-9 on every bench scene; the
    /// biased-TB scene needs rtol below 1e-11 for it), dt 2e-2 ... 5e-4.
    pub const BENCH: Ladder = Ladder {
        rtols: &[
            1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13,
        ],
        atol_per_rtol: 1e-2,
        dts: &[2e-2, 1e-2, 5e-3, 2e-3, 1e-3, 5e-4],
    };

    /// `vesicle bench --quick`: three tolerances, two steps.
    pub const BENCH_QUICK: Ladder = Ladder {
        rtols: &[1e-4, 1e-6, 1e-9],
        atol_per_rtol: 1e-2,
        dts: &[1e-2, 1e-3],
    };

    /// The tolerances of each rung, loosest first.
    pub fn tolerances(&self) -> impl Iterator<Item = Tolerances> + '_ {
        self.rtols
            .iter()
            .map(|&r| Tolerances::new(r, r * self.atol_per_rtol))
    }

    /// Every integrator at every rung: the fixed-step ones at each `dt`, then, rung by rung,
    /// every adaptive one in registry order.
    pub fn methods(&self) -> Vec<Method> {
        let mut m: Vec<Method> = self
            .dts
            .iter()
            .flat_map(|&dt| METHODS.iter().filter_map(move |i| fixed(i.name, dt)))
            .collect();
        for tol in self.tolerances() {
            m.extend(METHODS.iter().filter_map(|i| adaptive(i.name, tol)));
        }
        m
    }
}

impl Method {
    /// The same integrator with another bound on the number of steps.
    pub fn with_max_steps(self, max_steps: u64) -> Method {
        match self {
            Method::Rk4(m) => Method::Rk4(Rk4 { max_steps, ..m }),
            Method::Adaptive(m) => Method::Adaptive(Diffsol { max_steps, ..m }),
            Method::Explicit(m) => Method::Explicit(Explicit { max_steps, ..m }),
        }
    }
}

/// Name of the integrator the analyses use unless told otherwise
/// ([`crate::analysis::default_method`], which says why).
pub const ANALYSIS_METHOD: &str = "dop853";

/// The tolerances of [`ANALYSIS_METHOD`] in the analyses.
pub const ANALYSIS_TOLERANCES: Tolerances = Tolerances::new(1e-10, 1e-12);

/// [`ANALYSIS_METHOD`] at [`ANALYSIS_TOLERANCES`].
pub fn analysis() -> Method {
    adaptive(ANALYSIS_METHOD, ANALYSIS_TOLERANCES).expect("dop853 is one of our pairs")
}

/// Every integrator of [`METHODS`], in registry order: the fixed-step ones with step `dt`,
/// the adaptive ones at `tol` (default step bound and controller).
pub fn all(tol: Tolerances, dt: f64) -> Vec<Method> {
    METHODS.iter().map(|i| build(i, tol, dt)).collect()
}

/// The registry entry `info` with step `dt` (fixed step) or tolerances `tol` (adaptive).
pub fn build(info: &MethodInfo, tol: Tolerances, dt: f64) -> Method {
    if info.adaptive {
        adaptive(info.name, tol)
    } else {
        fixed(info.name, dt)
    }
    .expect("every registry entry is a fixed-step method, a pair or a diffsol scheme")
}

/// The adaptive integrator called `name` at `tol`: one of our pairs ([`Pair`]) or a diffsol
/// scheme ([`Scheme`]); `None` if no adaptive method has that name.
pub fn adaptive(name: &str, tol: Tolerances) -> Option<Method> {
    if let Some(pair) = Pair::from_name(name) {
        return Some(Method::Explicit(Explicit::new(pair, tol.rtol, tol.atol)));
    }
    Scheme::from_name(name).map(|s| Method::Adaptive(Diffsol::new(s, tol.rtol, tol.atol)))
}

/// The fixed-step integrator called `name` with step `dt`; `None` if none has that name.
pub fn fixed(name: &str, dt: f64) -> Option<Method> {
    (name == rk4::INFO.name).then(|| Method::Rk4(Rk4::new(dt)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_registry_entry_builds_under_its_own_name() {
        let methods = all(Tolerances::new(1e-8, 1e-10), 5e-4);
        let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
        let registry: Vec<&str> = METHODS.iter().map(|i| i.name).collect();
        assert_eq!(names, registry);
        for (m, i) in methods.iter().zip(METHODS) {
            assert_eq!(m.tolerances().is_some(), i.adaptive, "{}", i.name);
        }
    }

    #[test]
    fn verify_ladder_is_the_registry_once() {
        let ladder = Ladder::VERIFY.methods();
        assert_eq!(ladder, all(Tolerances::new(1e-8, 1e-10), 5e-4));
        let bench = Ladder::BENCH.methods();
        let fixed = METHODS.iter().filter(|i| !i.adaptive).count();
        assert_eq!(
            bench.len(),
            fixed * Ladder::BENCH.dts.len() + (METHODS.len() - fixed) * Ladder::BENCH.rtols.len()
        );
    }
}
