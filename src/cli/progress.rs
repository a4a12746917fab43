//! The progress bar of a long command (`sweep`, `simulate`): on stderr,
//! drawn only when stderr is a terminal and only once the command has run
//! longer than [`PROGRESS_DELAY`], so that piped output and tests never
//! see it (spec §4, "Long runs").

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// The progress bar appears only once a command has run this long.
pub const PROGRESS_DELAY: Duration = Duration::from_secs(1);

/// A progress bar over `total` units of work, labelled `label`.
pub struct Progress {
    bar: Option<ProgressBar>,
    label: &'static str,
    total: usize,
    started: Instant,
    terminal: bool,
}

impl Progress {
    /// A bar not drawn yet.
    pub fn new(label: &'static str, total: usize) -> Progress {
        Progress {
            bar: None,
            label,
            total,
            started: Instant::now(),
            terminal: std::io::stderr().is_terminal(),
        }
    }

    /// `finished` of the total units are done.
    pub fn update(&mut self, finished: usize) {
        if self.bar.is_none() && self.terminal && self.started.elapsed() > PROGRESS_DELAY {
            let bar = ProgressBar::with_draw_target(
                Some(self.total as u64),
                ProgressDrawTarget::stderr(),
            );
            let template = format!("{} {{bar:40}} {{pos}}/{{len}} {{eta}}", self.label);
            if let Ok(style) = ProgressStyle::with_template(&template) {
                bar.set_style(style);
            }
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(finished as u64);
        }
    }

    /// Clears the bar, if it was drawn.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
