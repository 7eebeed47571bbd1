//! Ctrl-C (and any other Python signal handler that raises) stops a running call promptly.
//!
//! The work of a call runs on a worker thread with the GIL released, and the calling thread
//! waits for it, running Python's signal handlers ([`Python::check_signals`]) every
//! [`POLL`]. When a handler raises (`KeyboardInterrupt` for SIGINT), the call sets a [`Stop`]
//! flag and waits for the work to end. The work sees the flag at its next right-hand-side
//! evaluation: the kernel's models run [`Watched`] by the flag (the wrapper of the progress
//! clock, which changes no bit of a run), whose watch unwinds with an [`Interrupted`]
//! payload; sweeps see it at their per-point tick. The unwinding ends at the worker's top
//! ([`interruptible`]); [`crate::errors::guard`] lets it pass, so it is never mistaken for a
//! kernel panic. Nothing is half-written: a trajectory is dropped, and a sweep shard is
//! written (atomically) only after all its points.
//!
//! Only the main thread runs signal handlers (Python's rule); a call from another thread
//! waits without polling. The unwinding uses [`std::panic::resume_unwind`], which does not
//! run the panic hook, so nothing is printed.

use crate::errors::Panic;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;
use vesicle_ks::error::IntegrateError;
use vesicle_ks::integrate::Method;
use vesicle_ks::model::trig::{reduce_mod_pi, unreduce_mod_pi};
use vesicle_ks::model::{Watch, Watched};
use vesicle_ks::scene::{run_model_many, InitialSpec, OutputMode, Scene, Trajectory};

/// How often the waiting thread runs Python's signal handlers.
pub const POLL: Duration = Duration::from_millis(20);

/// The unwinding payload of a stopped computation.
#[derive(Debug)]
pub struct Interrupted;

/// The stop flag of one call.
#[derive(Debug, Default)]
pub struct Stop(AtomicBool);

impl Stop {
    /// Unwinds (with [`Interrupted`]) when the call was interrupted.
    #[inline]
    pub fn check(&self) {
        if self.0.load(Ordering::Relaxed) {
            std::panic::resume_unwind(Box::new(Interrupted));
        }
    }

    fn set(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
}

impl<const N: usize> Watch<N> for Stop {
    #[inline]
    fn evaluated(&self, _t: f64, _y: &[f64; N]) {
        self.check();
    }
}

/// Runs `work(&stop)` on a worker thread with the GIL released, running Python's signal
/// handlers every [`POLL`] meanwhile (module docs). Returns the work's result, or the
/// exception a signal handler raised (the work then stopped at its next check and its result
/// is dropped), or a panic of the work as [`Panic`] (a bug).
pub fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&Stop) -> T + Send,
) -> Result<T, Stopped> {
    let stop = Stop::default();
    let main = is_main_thread(py);
    let (outcome, signal) = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = mpsc::channel::<()>();
            let stop = &stop;
            let handle = std::thread::Builder::new()
                .name("vesicle-ks".into())
                .stack_size(16 << 20)
                .spawn_scoped(s, move || {
                    let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(stop)));
                    let _ = tx.send(());
                    out
                });
            let handle = match handle {
                Ok(h) => h,
                Err(e) => {
                    return (
                        Err(Panic(format!("cannot start a worker thread: {e}"))),
                        None,
                    );
                }
            };
            let mut signal: Option<PyErr> = None;
            loop {
                let wait = if main && signal.is_none() {
                    rx.recv_timeout(POLL)
                } else {
                    rx.recv().map_err(|_| mpsc::RecvTimeoutError::Disconnected)
                };
                match wait {
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if let Err(e) = Python::attach(|py| py.check_signals()) {
                            signal = Some(e);
                            stop.set();
                        }
                    }
                    _ => break,
                }
            }
            let outcome = match handle.join() {
                Ok(Ok(value)) => Ok(value),
                Ok(Err(payload)) | Err(payload) => Err(payload_panic(payload)
                    .unwrap_or_else(|_| Panic("stopped without a signal".into()))),
            };
            (outcome, signal)
        })
    });
    if let Some(e) = signal {
        return Err(Stopped::Signal(e));
    }
    outcome.map_err(Stopped::Panic)
}

/// How an [`interruptible`] call ended without its result.
pub enum Stopped {
    /// A signal handler raised this exception (`KeyboardInterrupt`).
    Signal(PyErr),
    /// The work panicked (a bug).
    Panic(Panic),
}

impl From<Stopped> for PyErr {
    fn from(s: Stopped) -> Self {
        match s {
            Stopped::Signal(e) => e,
            Stopped::Panic(p) => p.into(),
        }
    }
}

/// A caught payload as the panic's message, or (`Err`) the payload of an interrupted call
/// ([`Interrupted`]) as it was.
pub fn payload_panic(
    payload: Box<dyn std::any::Any + Send>,
) -> Result<Panic, Box<dyn std::any::Any + Send>> {
    if payload.is::<Interrupted>() {
        return Err(payload);
    }
    Ok(Panic(
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic payload".into()),
    ))
}

/// Whether this is the interpreter's main thread (the only one that runs signal handlers).
fn is_main_thread(py: Python<'_>) -> bool {
    let check = || -> PyResult<bool> {
        let threading = py.import("threading")?;
        let current = threading.call_method0("current_thread")?;
        let main = threading.call_method0("main_thread")?;
        Ok(current.is(&main))
    };
    check().unwrap_or(true)
}

/// A start with its angle reduced modulo `pi` and the turns to add back, as
/// [`Scene::run_with`] reduces it.
fn reduced<const N: usize>(mut y0: [f64; N]) -> ([f64; N], f64) {
    let (r, k) = reduce_mod_pi(y0[N - 1]);
    y0[N - 1] = r;
    (y0, k)
}

/// `traj` with `k pi` added to every angle, as [`Scene::run_with`] adds it back.
fn with_turns(mut traj: Trajectory, k: f64) -> Trajectory {
    if k != 0.0 {
        let add = |theta: &mut f64| *theta = unreduce_mod_pi(*theta, k);
        traj.samples.theta_mut().iter_mut().for_each(add);
        traj.strobe.samples.theta_mut().iter_mut().for_each(add);
        traj.events.iter_mut().for_each(|hit| add(&mut hit.theta));
    }
    traj
}

/// [`Scene::run_with`] on the scene's model watched by `stop`: the same steps and result, bit
/// for bit (the wrapper forwards every method unchanged), and an unwinding stop at the first
/// evaluation after `stop` is set.
pub fn run_with(scene: &Scene, method: &Method, stop: &Stop) -> Result<Trajectory, IntegrateError> {
    vesicle_ks::with_model!(scene, |model, y0| {
        let (y0, k) = reduced(y0);
        scene
            .run_on(&Watched { model, watch: stop }, y0, method)
            .map(|traj| with_turns(traj, k))
    })
}

/// [`Scene::run_batch`] on the scene's model watched by `stop` (as [`run_with`]): each start's
/// result bit for bit that of `run_batch`, lane groups where `run_batch` makes them.
pub fn run_batch(
    scene: &Scene,
    method: &Method,
    starts: &[InitialSpec],
    stop: &Stop,
) -> Vec<Result<Trajectory, IntegrateError>> {
    use rayon::prelude::*;
    let spec = scene.spec();
    vesicle_ks::with_model!(scene, |model, y0| {
        let watched = Watched { model, watch: stop };
        // Each start's state as `Scene::run_batch` makes it: alpha (the scene's where the
        // start has none), then theta last.
        let (states, turns): (Vec<_>, Vec<_>) = starts
            .iter()
            .map(|s| {
                let alpha = s.alpha.or(spec.initial.alpha).unwrap_or(f64::NAN);
                let mut y = y0;
                let n = y.len();
                y.iter_mut().for_each(|v| *v = alpha);
                y[n - 1] = s.theta;
                reduced(y)
            })
            .unzip();
        let runs = if spec.noise.is_none()
            && scene.output() == OutputMode::Exact
            && scene.events().is_empty()
        {
            run_model_many(&watched, &states, method, scene.times(), &spec.shear())
        } else {
            states
                .par_iter()
                .map(|y0| scene.run_on(&watched, *y0, method))
                .collect()
        };
        runs.into_iter()
            .zip(turns)
            .map(|(run, k)| run.map(|traj| with_turns(traj, k)))
            .collect()
    })
}
