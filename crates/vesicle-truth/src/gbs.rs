//! Gragg–Bulirsch–Stoer extrapolation with step-size and order control, generic over the
//! number type.
//!
//! Why this family: none of the project's double-precision integrators (RK4, the embedded
//! Runge–Kutta pairs DOP853 / Verner / Tsit5, the BDF and SDIRK methods of diffsol, and the
//! references SciPy DOP853 and diffrax Dopri8) is an extrapolation method, so its errors are
//! not correlated with theirs; it is explicit (no Newton iteration in extended precision);
//! and its order grows with the number of columns, so a 1e-25 tolerance costs tens, not
//! thousands, of evaluations per unit of time. Taylor series would need the model's jets
//! (sqrt, exp, sin of series) written by hand, Gauss–Legendre a nonlinear solve per step.
//!
//! One step of size `H` from `(t0, y0)` (Hairer, Nørsett & Wanner, *Solving ODEs I*, II.9):
//! for each `n_j = 2 j` (`j = 1, 2, ...`) Gragg's midpoint rule with `h = H / n_j`,
//!
//! ```text
//! z_0 = y0,  z_1 = z_0 + h f(t0, z_0),  z_{m+1} = z_{m-1} + 2 h f(t0 + m h, z_m),
//! T_{j,1} = z_{n_j}
//! ```
//!
//! whose error expands in even powers of `h`, then the Aitken–Neville extrapolation to `h = 0`
//!
//! ```text
//! T_{j,k+1} = T_{j,k} + (T_{j,k} - T_{j-1,k}) / ((n_j / n_{j-k})^2 - 1)
//! ```
//!
//! `T_{j,j}` has order `2 j`; `|T_{j,j} - T_{j,j-1}|` estimates the error of `T_{j,j-1}` and
//! is the controller's error (the step keeps the more accurate `T_{j,j}`: local
//! extrapolation). Step size `H_j = H 0.94 (0.65 / err_j)^(1/(2j-1))`; the column count `k`
//! moves by one towards the least work per unit step, `A_k / H_k` with `A_k` the evaluations
//! of `k` columns. Every stop time is landed on exactly (the step is shortened to it).
//! A stage outside the model's domain rejects the step and halves it.

use crate::real::Real;
use crate::TruthError;

/// Options of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Absolute tolerance per step on every component (the states are of order one; an
    /// absolute target keeps the truth's accuracy independent of how far theta has turned).
    pub tol: f64,
    /// Smallest column count (order `2 k_min`).
    pub k_min: usize,
    /// Largest column count.
    pub k_max: usize,
    /// Step limit over the whole solve.
    pub max_steps: usize,
}

impl Options {
    /// Defaults for a tolerance: columns 4 to 18.
    pub fn new(tol: f64) -> Self {
        Self {
            tol,
            k_min: 4,
            k_max: 18,
            max_steps: 2_000_000,
        }
    }
}

/// Counters of a solve.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error or domain).
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
    /// Largest column count used.
    pub max_columns: u64,
}

/// The state at every stop time.
#[derive(Debug, Clone)]
pub struct Solution<R> {
    /// One state per stop time, in order.
    pub states: Vec<Vec<R>>,
    /// Counters.
    pub stats: Stats,
}

fn step_count(j: usize) -> usize {
    2 * j
}

/// Solves `y' = f(t, y)` from `(t0, y0)` onto every time of `stops` (non-decreasing, `>= t0`).
pub fn solve<R: Real>(
    mut f: impl FnMut(&R, &[R], &mut [R]) -> Result<(), String>,
    t0: R,
    y0: Vec<R>,
    stops: &[R],
    opts: Options,
) -> Result<Solution<R>, TruthError> {
    let n = y0.len();
    let k_max = opts.k_max.max(opts.k_min).max(2);
    // work A_k of k columns: 1 shared evaluation + sum of n_j
    let mut work = vec![0.0; k_max + 2];
    work[1] = (step_count(1) + 1) as f64;
    for j in 2..=k_max + 1 {
        work[j] = work[j - 1] + step_count(j) as f64;
    }
    let mut stats = Stats::default();
    let mut t = t0;
    let mut y = y0;
    let mut k = opts.k_min.max(2).min(k_max);
    // starting step: the span to the first stop, reduced by the first attempts if too large
    let mut h = 0.5;
    let mut states = Vec::with_capacity(stops.len());
    let mut f0 = vec![R::of(0.0); n];
    let mut fz = vec![R::of(0.0); n];
    f(&t, &y, &mut f0).map_err(|w| TruthError::Domain {
        t: t.to_f64(),
        why: w,
    })?;
    stats.evaluations += 1;
    for stop in stops {
        if stop.clone() < t {
            return Err(TruthError::Invalid(
                "stop times must be non-decreasing".into(),
            ));
        }
        loop {
            let left = (stop.clone() - t.clone()).to_f64();
            if left <= 0.0 {
                break;
            }
            let lands = h >= left * (1.0 - 1e-12);
            let hh = if lands {
                stop.clone() - t.clone()
            } else {
                R::of(h)
            };
            if stats.steps + stats.rejected >= opts.max_steps as u64 {
                return Err(TruthError::TooMuchWork {
                    t: t.to_f64(),
                    steps: stats.steps,
                });
            }
            let hf = hh.to_f64();
            // the extrapolation table, one row at a time
            let mut table: Vec<Vec<Vec<R>>> = Vec::with_capacity(k + 1);
            let mut errs = vec![f64::INFINITY; k + 2];
            let mut domain_failure = None;
            let mut accepted_col = None;
            let upto = (k + 1).min(k_max);
            for j in 1..=upto {
                let nj = step_count(j);
                let hj = hh.clone() / R::int(nj as i64);
                let two_h = R::of(2.0) * hj.clone();
                let mut zprev = y.clone();
                let mut z: Vec<R> = (0..n)
                    .map(|i| y[i].clone() + hj.clone() * f0[i].clone())
                    .collect();
                let mut ok = true;
                for m in 1..nj {
                    let tm = t.clone() + hj.clone() * R::int(m as i64);
                    if let Err(w) = f(&tm, &z, &mut fz) {
                        domain_failure = Some(w);
                        ok = false;
                        break;
                    }
                    stats.evaluations += 1;
                    for i in 0..n {
                        let next = zprev[i].clone() + two_h.clone() * fz[i].clone();
                        zprev[i] = std::mem::replace(&mut z[i], next);
                    }
                }
                if !ok || z.iter().any(|v| !v.is_finite()) {
                    domain_failure.get_or_insert_with(|| "non-finite stage".into());
                    break;
                }
                // Aitken-Neville on row j
                let mut row: Vec<Vec<R>> = vec![z];
                for c in 1..j {
                    // 1 / ((n_j / n_{j-c})^2 - 1) = n_{j-c}^2 / (n_j^2 - n_{j-c}^2), exactly
                    // rounded at the precision (an f64 ratio would floor the error at 1e-16 of
                    // the differences)
                    let nc = step_count(j - c) as i64;
                    let weight = R::int(nc * nc) / R::int(nj as i64 * nj as i64 - nc * nc);
                    let prev = &table[j - 2][c - 1];
                    let cur = &row[c - 1];
                    let next: Vec<R> = (0..n)
                        .map(|i| {
                            cur[i].clone() + (cur[i].clone() - prev[i].clone()) * weight.clone()
                        })
                        .collect();
                    row.push(next);
                }
                if j >= 2 {
                    let e = (0..n)
                        .map(|i| {
                            ((row[j - 1][i].clone() - row[j - 2][i].clone()).to_f64() / opts.tol)
                                .powi(2)
                        })
                        .sum::<f64>();
                    errs[j] = (e / n as f64).sqrt();
                }
                table.push(row);
                if j >= k && errs[j] <= 1.0 {
                    accepted_col = Some(j);
                    break;
                }
                // hopeless at column k: more columns will not converge (Hairer's test, simplified)
                if j == k && errs[j] > (1e4f64).max(1.0) {
                    break;
                }
            }
            let hopt = |j: usize| -> f64 {
                let e = errs[j].max(1e-300);
                let fac = 0.94 * (0.65 / e).powf(1.0 / (2 * j - 1) as f64);
                hf * fac.clamp(0.02, 4.0)
            };
            if domain_failure.is_some() {
                stats.rejected += 1;
                h = hf * 0.5;
                if h < 1e-18 * (1.0 + t.to_f64().abs()) {
                    return Err(TruthError::Domain {
                        t: t.to_f64(),
                        why: domain_failure.unwrap_or_default(),
                    });
                }
                continue;
            }
            match accepted_col {
                Some(j) => {
                    let ynew = table[j - 1][j - 1].clone();
                    let tnew = if lands {
                        stop.clone()
                    } else {
                        t.clone() + hh.clone()
                    };
                    if let Err(w) = f(&tnew, &ynew, &mut f0) {
                        // the accepted end point left the domain: reject
                        stats.rejected += 1;
                        h = hf * 0.5;
                        if h < 1e-18 {
                            return Err(TruthError::Domain {
                                t: tnew.to_f64(),
                                why: w,
                            });
                        }
                        continue;
                    }
                    stats.evaluations += 1;
                    stats.steps += 1;
                    stats.max_columns = stats.max_columns.max(j as u64);
                    t = tnew;
                    y = ynew;
                    // order and step for the next step: least work per unit step among k-1, k
                    let kk = j.min(k_max);
                    let w_k = work[kk] / hopt(kk);
                    let w_km1 = if kk > 2 && kk > opts.k_min {
                        work[kk - 1] / hopt(kk - 1)
                    } else {
                        f64::INFINITY
                    };
                    if w_km1 < 0.9 * w_k {
                        k = kk - 1;
                        h = hopt(kk - 1);
                    } else if kk < k_max && w_k < 0.9 * w_km1 {
                        k = kk + 1;
                        h = hopt(kk) * work[kk + 1] / work[kk];
                    } else {
                        k = kk;
                        h = hopt(kk);
                    }
                    if lands {
                        // a landing step may be short: do not shrink the next one for it
                        h = h.max(hf);
                    }
                }
                None => {
                    stats.rejected += 1;
                    let last = table.len().max(2);
                    h = hopt(last.min(k + 1)).min(hf * 0.9);
                    if last >= k_max && k < k_max {
                        k += 1;
                    }
                    if h < 1e-18 * (1.0 + t.to_f64().abs()) {
                        return Err(TruthError::StepUnderflow { t: t.to_f64() });
                    }
                }
            }
        }
        states.push(y.clone());
    }
    Ok(Solution { states, stats })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::real::{with_precision, Big};

    /// y' = -y to t = 1 at 128 bits: within 1e-30 of exp(-1) at tolerance 1e-32.
    #[test]
    fn exponential_decay() {
        with_precision(128, || {
            let sol = solve(
                |_t: &Big, y: &[Big], dy: &mut [Big]| {
                    dy[0] = -y[0].clone();
                    Ok(())
                },
                Big::of(0.0),
                vec![Big::of(1.0)],
                &[Big::of(0.5), Big::of(1.0)],
                Options::new(1e-32),
            )
            .unwrap();
            let e = (sol.states[1][0].clone() - Big::of(-1.0).exp())
                .abs()
                .to_f64();
            assert!(e < 1e-30, "{e:e} {:?}", sol.stats);
        });
    }
}
