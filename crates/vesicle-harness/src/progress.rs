//! Progress bars for long work: drawn on a terminal, hidden when stderr is not one (CI, pipes).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use vesicle_ks::model::Clock;

/// A bar of `len` steps labelled `what`; hidden unless stderr is a terminal.
pub fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
    if std::io::stderr().is_terminal() {
        pb.set_draw_target(ProgressDrawTarget::stderr());
    }
    let style =
        ProgressStyle::with_template("{msg:>18} [{bar:40}] {pos}/{len} ({elapsed}, eta {eta})")
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| ProgressStyle::default_bar());
    pb.set_style(style);
    pb.set_message(what.to_string());
    pb
}

/// Runs `work` with a [`Clock`] it hands to the integration (e.g.
/// [`vesicle_ks::scene::Scene::run_clocked`]) and, on a terminal, a bar of the clock's
/// time against `end`, redrawn every 100 ms from a second thread until `work` returns. Off a
/// terminal no thread is started and nothing is drawn.
pub fn clocked<T>(end: f64, what: &str, work: impl FnOnce(&Clock) -> T) -> T {
    let clock = Clock::new();
    if !std::io::stderr().is_terminal() || end.is_nan() || end <= 0.0 {
        return work(&clock);
    }
    const STEPS: u64 = 1000;
    let pb = bar(STEPS, what);
    let done = AtomicBool::new(false);
    let out = std::thread::scope(|s| {
        s.spawn(|| {
            while !done.load(Ordering::Relaxed) {
                let at = (clock.time() / end).clamp(0.0, 1.0) * STEPS as f64;
                // Stage times of rejected steps may run ahead: the bar never moves back.
                pb.set_position(pb.position().max(at as u64));
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
        });
        let out = work(&clock);
        done.store(true, Ordering::Relaxed);
        out
    });
    pb.finish_and_clear();
    out
}
