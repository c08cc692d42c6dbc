//! The progress bar of simulated time: steps done of a known total, shown as simulated
//! seconds done of the total with indicatif's elapsed time and ETA; hidden under `--quiet`
//! ([`super::progress`]). The library reports steps through callbacks and knows nothing of
//! it.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar over `total_steps` time steps of `dt` seconds each.
pub struct SimulatedBar {
    bar: ProgressBar,
    /// Time step (s).
    dt: f64,
    /// What the bar measures, e.g. "liggghts, 4 runs" or "3 chunks", shown first.
    label: String,
    /// When the bar was made.
    started: std::time::Instant,
}

impl SimulatedBar {
    /// A bar of `total_steps` steps of `dt` (s), labelled `label`.
    pub fn new(total_steps: u64, dt: f64, label: impl Into<String>) -> SimulatedBar {
        let bar = super::progress(ProgressBar::new(total_steps));
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {percent:>3}% {msg} | elapsed {elapsed} | eta {eta}",
            )
            .expect("template"),
        );
        let bar = SimulatedBar {
            bar,
            dt,
            label: label.into(),
            started: std::time::Instant::now(),
        };
        bar.say("");
        bar
    }

    /// Adds `steps` steps done.
    pub fn advance(&self, steps: u64, extra: &str) {
        self.bar.inc(steps);
        self.say(extra);
    }

    /// Sets the steps done to `steps` (at most the total).
    pub fn set_steps(&self, steps: u64, extra: &str) {
        self.bar
            .set_position(steps.min(self.bar.length().unwrap_or(u64::MAX)));
        self.say(extra);
    }

    /// Simulated seconds done so far.
    fn simulated(&self) -> f64 {
        self.bar.position() as f64 * self.dt
    }

    /// Shows "label: simulated X of Y s (Z sim s / wall s)" and `extra`.
    fn say(&self, extra: &str) {
        let total = self.bar.length().unwrap_or(0) as f64 * self.dt;
        let done = self.simulated();
        let speed = done / self.started.elapsed().as_secs_f64().max(1e-9);
        self.bar.set_message(format!(
            "{}: simulated {done:.2} of {total:.2} s ({speed:.2} sim s / wall s){extra}",
            self.label,
        ));
    }

    /// Prints `line` above the bar (a note).
    pub fn suspend(&self, line: impl FnOnce()) {
        self.bar.suspend(line);
    }

    /// Redraws the bar every `interval` even without progress (elapsed time moves).
    pub fn tick_every(&self, interval: std::time::Duration) {
        self.bar.enable_steady_tick(interval);
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// The progress of a plan's chunks ([`bilayer::jobs::execute::Progress`]): a
/// [`SimulatedBar`] while chunks run, notes printed above it (or plainly between bars).
#[derive(Default)]
pub struct ChunkBar {
    bar: std::sync::Mutex<Option<SimulatedBar>>,
}

impl ChunkBar {
    /// The bar being shown, if any.
    fn bar(&self) -> std::sync::MutexGuard<'_, Option<SimulatedBar>> {
        self.bar.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl bilayer::jobs::execute::Progress for ChunkBar {
    fn note(&self, line: &str) {
        match &*self.bar() {
            Some(bar) => bar.suspend(|| super::note!("{line}")),
            None => super::note!("{line}"),
        }
    }

    fn begin(&self, total_steps: u64, dt: f64, label: &str) {
        let bar = SimulatedBar::new(total_steps, dt, label);
        bar.tick_every(std::time::Duration::from_secs(1));
        *self.bar() = Some(bar);
    }

    fn steps(&self, done: u64, message: &str) {
        if let Some(bar) = &*self.bar() {
            bar.set_steps(done, message);
        }
    }

    fn end(&self) {
        if let Some(bar) = self.bar().take() {
            bar.finish();
        }
    }
}
