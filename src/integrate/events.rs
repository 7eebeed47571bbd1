//! Events: roots of event functions `g(t, y, y')` located on the dense output
//! ([`super::dense`]) while the solve runs, with a direction filter and optional termination.
//!
//! **Detection.** After each accepted step `[t_n, t_n + h]`, `g` is evaluated at the step's
//! end from the stepped state and its FSAL derivative (free); a sign change against the value
//! at `t_n` brackets a root (a root exactly on a node is reported once, by the step that ends
//! there; a zero at `t0` is not an event). As in Hairer's and SciPy's codes, a pair of roots
//! inside one step (no sign change) is not seen: steps are short against the events' time
//! scales in every scene.
//!
//! **Location.** The bracket is closed with the Illinois variant of regula falsi (Dowell &
//! Jarratt, BIT 11 (1971) 168–174: the retained end's value is halved when the same end is
//! kept twice, which restores superlinear convergence, order ~1.44) on
//! `phi(t) = g(t, u(t), v(t, u(t)))`, `u` the step's interpolant, down to a bracket of
//! `4 eps max(1, |t|)`. The located time is therefore as accurate as the interpolant itself:
//! the state error there is the dense output's, within the integrator's local tolerance, and
//! the time error is that divided by `|phi'|`. Event kinds that use `y'` cost one RHS
//! evaluation per iteration (counted in [`super::Stats::rhs_evals`]).
//!
//! Built-in event functions ([`EventKind`]):
//! * `ThetaCrossing { angle }`: `g = sin(theta - angle)`, zero at `theta = angle (mod pi)` (the
//!   shape is symmetric under `theta -> theta + pi`); the reported direction is that of theta.
//! * `AlphaExtremum`: `g = d alpha / dt`; `Rising` is a minimum of alpha, `Falling` a maximum.
//! * `ThetaExtremum`: `g = d theta / dt`; `Rising` is a minimum of theta, `Falling` a maximum.
//! * `AlphaLevel { level }`: `g = alpha - level`; [`Event::alpha_near_zero`] and
//!   [`Event::alpha_near_max`] build the "alpha comes within `d` of 0 / of alpha_max" events.
//! * `Custom(g)`: any `fn(t, y, y') -> f64` on the state slice.

use super::dense::Segment;
use crate::error::IntegrateError;
use crate::model::VectorField;
use serde::{Deserialize, Serialize};

/// Which sign changes of `g` count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// `g` goes from negative to positive.
    Rising,
    /// `g` goes from positive to negative.
    Falling,
    /// Either.
    #[default]
    Either,
}

/// An event function.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub enum EventKind {
    /// `theta = angle (mod pi)`; direction = theta's.
    ThetaCrossing {
        /// The angle in radians.
        angle: f64,
    },
    /// `d alpha/dt = 0` (Rising: minimum, Falling: maximum).
    AlphaExtremum,
    /// `d theta/dt = 0` (Rising: minimum, Falling: maximum).
    ThetaExtremum,
    /// `alpha = level`.
    AlphaLevel {
        /// The level.
        level: f64,
    },
    /// A user function `g(t, y, y')` of the state and its derivative.
    Custom(fn(f64, &[f64], &[f64]) -> f64),
}

impl EventKind {
    /// Whether `g` reads `y'` (then each location iteration costs an RHS evaluation).
    fn needs_derivative(&self) -> bool {
        matches!(
            self,
            EventKind::AlphaExtremum | EventKind::ThetaExtremum | EventKind::Custom(_)
        )
    }
}

/// One event to look for.
#[derive(Debug, Clone, Copy)]
pub struct Event {
    /// The event function.
    pub kind: EventKind,
    /// Which crossings count.
    pub direction: Direction,
    /// Whether the first counted crossing ends the run.
    pub terminal: bool,
}

impl Event {
    /// A non-terminal event of either direction.
    pub fn new(kind: EventKind) -> Self {
        Self {
            kind,
            direction: Direction::Either,
            terminal: false,
        }
    }
    /// The same event with a direction filter.
    pub fn direction(self, direction: Direction) -> Self {
        Self { direction, ..self }
    }
    /// The same event, ending the run at its first occurrence.
    pub fn terminal(self) -> Self {
        Self {
            terminal: true,
            ..self
        }
    }
    /// The first time alpha falls to within `distance` of 0 (a sphere), terminal.
    pub fn alpha_near_zero(distance: f64) -> Self {
        Self::new(EventKind::AlphaLevel { level: distance })
            .direction(Direction::Falling)
            .terminal()
    }
    /// The first time alpha rises to within `distance` of `alpha_max` (the wall), terminal.
    pub fn alpha_near_max(alpha_max: f64, distance: f64) -> Self {
        Self::new(EventKind::AlphaLevel {
            level: alpha_max - distance,
        })
        .direction(Direction::Rising)
        .terminal()
    }
}

/// An event found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EventRecord<const N: usize> {
    /// Index of the event in the list given to the solve.
    pub event: usize,
    /// Time of the root.
    pub t: f64,
    /// The dense state there.
    #[serde(serialize_with = "serialize_state")]
    pub y: [f64; N],
    /// The crossing's direction (`Rising` or `Falling`; for `ThetaCrossing`, theta's).
    pub direction: Direction,
}

fn serialize_state<S: serde::Serializer, const N: usize>(
    y: &[f64; N],
    s: S,
) -> Result<S::Ok, S::Error> {
    s.collect_seq(y.iter())
}

/// Where `alpha` and `theta` sit in a model's state.
#[derive(Debug, Clone, Copy)]
struct Layout {
    alpha: Option<usize>,
    theta: Option<usize>,
}

/// Evaluates one event function.
#[inline]
fn value<const N: usize>(
    kind: &EventKind,
    layout: Layout,
    t: f64,
    y: &[f64; N],
    f: &[f64; N],
) -> f64 {
    // The layout was checked when the scanner was built.
    let a = layout.alpha.unwrap_or(0);
    let th = layout.theta.unwrap_or(0);
    match *kind {
        EventKind::ThetaCrossing { angle } => (y[th] - angle).sin(),
        EventKind::AlphaExtremum => f[a],
        EventKind::ThetaExtremum => f[th],
        EventKind::AlphaLevel { level } => y[a] - level,
        EventKind::Custom(g) => g(t, y, f),
    }
}

/// Tracks the sign of every event function across the steps of one solve.
pub(crate) struct EventScanner<'e, const N: usize> {
    events: &'e [Event],
    layout: Layout,
    /// `g` at the end of the last accepted step.
    g_prev: [f64; MAX_EVENTS],
}

/// Most events one solve can track.
pub const MAX_EVENTS: usize = 16;

impl<'e, const N: usize> EventScanner<'e, N> {
    /// Checks the events against the model's state layout and evaluates them at `(t0, y0)`.
    pub fn new<M: VectorField<N>>(
        model: &M,
        events: &'e [Event],
        t0: f64,
        y0: &[f64; N],
        f0: &[f64; N],
    ) -> Result<Self, IntegrateError> {
        if events.len() > MAX_EVENTS {
            return Err(IntegrateError::InvalidSetting {
                field: "events",
                value: events.len().to_string(),
                allowed: "at most 16 events per run",
            });
        }
        let names = model.names();
        let layout = Layout {
            alpha: names.iter().position(|n| *n == "alpha"),
            theta: names.iter().position(|n| *n == "theta"),
        };
        let mut g_prev = [0.0; MAX_EVENTS];
        for (i, e) in events.iter().enumerate() {
            let missing = match e.kind {
                EventKind::ThetaCrossing { angle } if !angle.is_finite() => {
                    return Err(IntegrateError::InvalidSetting {
                        field: "events.angle",
                        value: angle.to_string(),
                        allowed: "a finite angle in radians",
                    })
                }
                EventKind::AlphaLevel { level } if !level.is_finite() => {
                    return Err(IntegrateError::InvalidSetting {
                        field: "events.level",
                        value: level.to_string(),
                        allowed: "a finite alpha level",
                    })
                }
                EventKind::ThetaCrossing { .. } | EventKind::ThetaExtremum => {
                    layout.theta.is_none()
                }
                EventKind::AlphaExtremum | EventKind::AlphaLevel { .. } => layout.alpha.is_none(),
                EventKind::Custom(_) => false,
            };
            if missing {
                return Err(IntegrateError::InvalidSetting {
                    field: "events",
                    value: format!("{:?}", e.kind),
                    allowed: "an event on a state variable of the model (alpha events need the deformable model)",
                });
            }
            g_prev[i] = value(&e.kind, layout, t0, y0, f0);
        }
        Ok(Self {
            events,
            layout,
            g_prev,
        })
    }

    /// Scans one accepted step (segment `seg`, ending in `(y1, f1)`), appends the events found
    /// in time order to `out`, and returns the first terminal one `(index, t, y)`, after which
    /// nothing is recorded.
    pub fn scan<M: VectorField<N>>(
        &mut self,
        model: &M,
        seg: &Segment<N>,
        y1: &[f64; N],
        f1: &[f64; N],
        out: &mut Vec<EventRecord<N>>,
        evals: &mut u64,
    ) -> Option<(usize, f64, [f64; N])> {
        if self.events.is_empty() {
            return None;
        }
        let t1 = seg.t + seg.h;
        let first_new = out.len();
        for (i, e) in self.events.iter().enumerate() {
            let g0 = self.g_prev[i];
            let g1 = value(&e.kind, self.layout, t1, y1, f1);
            self.g_prev[i] = g1;
            let crossed = (g0 < 0.0 && g1 >= 0.0) || (g0 > 0.0 && g1 <= 0.0);
            if !crossed {
                continue;
            }
            let rising = g1 > g0;
            let (t, y) = if g1 == 0.0 {
                (t1, *y1)
            } else {
                locate(model, e, self.layout, seg, g0, g1, evals)
            };
            let mut direction = if rising {
                Direction::Rising
            } else {
                Direction::Falling
            };
            if let EventKind::ThetaCrossing { angle } = e.kind {
                let th = self.layout.theta.unwrap_or(0);
                if (y[th] - angle).cos() < 0.0 {
                    direction = if rising {
                        Direction::Falling
                    } else {
                        Direction::Rising
                    };
                }
            }
            if e.direction != Direction::Either && e.direction != direction {
                continue;
            }
            out.push(EventRecord {
                event: i,
                t,
                y,
                direction,
            });
        }
        if out.len() == first_new {
            return None;
        }
        out[first_new..].sort_by(|a, b| a.t.total_cmp(&b.t));
        let term = out[first_new..]
            .iter()
            .position(|r| self.events[r.event].terminal)?;
        let hit = out[first_new + term];
        out.truncate(first_new + term + 1);
        Some((hit.event, hit.t, hit.y))
    }
}

/// The root of `phi(t) = g(t, u(t), v(t, u(t)))` in the step, bracketed by `g0 = phi(t_n)` and
/// `g1 = phi(t_n + h)` of opposite signs (Illinois; module docs).
fn locate<const N: usize, M: VectorField<N>>(
    model: &M,
    e: &Event,
    layout: Layout,
    seg: &Segment<N>,
    g0: f64,
    g1: f64,
    evals: &mut u64,
) -> (f64, [f64; N]) {
    let phi = |t: f64, evals: &mut u64| {
        let y = seg.eval(t);
        let f = if e.kind.needs_derivative() {
            *evals += 1;
            model.rhs(t, &y)
        } else {
            [0.0; N]
        };
        (value(&e.kind, layout, t, &y, &f), y)
    };
    let (mut a, mut fa) = (seg.t, g0);
    let (mut b, mut fb) = (seg.t + seg.h, g1);
    let mut yb = seg.eval(b);
    for iter in 0..200 {
        if (b - a).abs() <= 4.0 * f64::EPSILON * b.abs().max(1.0) {
            break;
        }
        let mut c = b - fb * (b - a) / (fb - fa);
        let (lo, hi) = (a.min(b), a.max(b));
        if !(c > lo && c < hi) || iter >= 60 {
            c = 0.5 * (a + b);
        }
        let (fc, yc) = phi(c, evals);
        if fc == 0.0 {
            return (c, yc);
        }
        if (fc < 0.0) != (fb < 0.0) {
            a = b;
            fa = fb;
        } else {
            fa *= 0.5;
        }
        b = c;
        fb = fc;
        yb = yc;
    }
    (b, yb)
}
