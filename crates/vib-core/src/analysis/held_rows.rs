//! The rows of a simulation whose notes are still being worked out on
//! another thread (the mode search behind [`super::simulation::Note::CoarseRows`],
//! when the modes decide nothing else): the run starts at once and its first
//! rows are held, then handed on after the notes and the header, so that the
//! sink sees exactly what it would have seen had the run waited.

use super::simulation::{Note, RowSink};
use std::sync::{Arc, Mutex};
use std::thread::{Scope, ScopedJoinHandle};

/// Rows held at most (beyond them the run waits for the notes): a bound on
/// the memory held, far beyond what the search takes on models it finishes
/// quickly.
const HELD_ROWS: usize = 1 << 14;

/// The slowest and fastest ω_n at the equilibrium nearest the start
/// ([`super::simulation`]'s mode range; None: no oscillating mode there, or
/// no equilibrium found).
pub type ModeRange = Option<(f64, f64)>;

/// The mode search: waiting for its thread, running on it, or done.
enum Search<'scope> {
    /// Not started: it starts once `ready` says so (the rhs's machine
    /// code is done, so that the two do not share the spare core).
    Waiting(Box<dyn FnOnce() -> ModeRange + Send + 'scope>),
    Running(ScopedJoinHandle<'scope, ModeRange>),
    Done,
}

/// A sink in front of `sink` that holds the rows until the search ends.
pub(crate) struct HeldRows<'a, 'scope, 'env> {
    sink: &'a mut dyn RowSink,
    scope: &'scope Scope<'scope, 'env>,
    search: Search<'scope>,
    /// True when the search may start on its thread.
    ready: &'a dyn Fn() -> bool,
    /// The notes, given the search's outcome.
    notes: &'a dyn Fn(ModeRange) -> Vec<Note>,
    header: Vec<String>,
    t_end: f64,
    /// The rows held, one after the other, `width` values each.
    held: Vec<f64>,
    width: usize,
    /// The notes said (the run's, for [`super::simulation::Run`]).
    said: Vec<Note>,
}

impl<'a, 'scope, 'env> HeldRows<'a, 'scope, 'env> {
    /// Holds the rows of `sink` until `search` has run (on a thread of
    /// `scope` once `ready`); `notes` turns its outcome into the run's
    /// notes, said before the header.
    pub(crate) fn new(
        sink: &'a mut dyn RowSink,
        scope: &'scope Scope<'scope, 'env>,
        search: Box<dyn FnOnce() -> ModeRange + Send + 'scope>,
        ready: &'a dyn Fn() -> bool,
        notes: &'a dyn Fn(ModeRange) -> Vec<Note>,
        header: Vec<String>,
        t_end: f64,
    ) -> HeldRows<'a, 'scope, 'env> {
        let width = header.len();
        let mut held = HeldRows {
            sink,
            scope,
            search: Search::Waiting(search),
            ready,
            notes,
            header,
            t_end,
            held: Vec::new(),
            width,
            said: Vec::new(),
        };
        held.start_when_ready();
        held
    }

    /// Starts the search on its thread once `ready` (here when no thread
    /// can be started).
    fn start_when_ready(&mut self) {
        if matches!(self.search, Search::Waiting(_)) && (self.ready)() {
            let Search::Waiting(search) = std::mem::replace(&mut self.search, Search::Done) else {
                return;
            };
            // The thread takes the search from here; a failed spawn leaves it.
            let slot = Arc::new(Mutex::new(Some(search)));
            let theirs = Arc::clone(&slot);
            // The search recurses as deep as the derivation (large stack).
            let spawned = std::thread::Builder::new()
                .name("vib-modes".to_string())
                .stack_size(crate::stack::LARGE_STACK)
                .spawn_scoped(self.scope, move || {
                    let search = theirs.lock().ok().and_then(|mut s| s.take());
                    search.and_then(|search| search())
                });
            match spawned {
                Ok(handle) => self.search = Search::Running(handle),
                Err(_) => {
                    // No thread: the search runs here, now.
                    let search = slot.lock().ok().and_then(|mut s| s.take());
                    self.finish(search.map(|search| search()));
                }
            }
        }
    }

    /// Says the notes of `modes` (None: the search did not run to its end)
    /// and the header, and hands on the rows held.
    fn finish(&mut self, found: Option<ModeRange>) {
        if let Some(modes) = found {
            self.sink.found_modes(modes);
        }
        self.said = (self.notes)(found.flatten());
        self.sink.before_run(&self.said);
        self.sink.header(&self.header, self.t_end);
        for row in self.held.chunks(self.width.max(1)) {
            self.sink.row(row);
        }
        self.held = Vec::new();
    }

    /// Runs or waits for the search, says the notes and the header, and
    /// hands on the rows held (a no-op once done); the notes said.
    pub(crate) fn release(&mut self) -> Vec<Note> {
        match std::mem::replace(&mut self.search, Search::Done) {
            Search::Waiting(search) => self.finish(Some(search())),
            // A search that panicked found no modes, as one that failed.
            Search::Running(handle) => self.finish(handle.join().ok()),
            Search::Done => {}
        }
        self.said.clone()
    }

    /// One row: held while the search runs (and fewer than [`HELD_ROWS`]
    /// are held), handed on otherwise.
    pub(crate) fn row(&mut self, values: &[f64]) {
        self.start_when_ready();
        let running = match &self.search {
            Search::Waiting(_) => true,
            Search::Running(handle) => !handle.is_finished(),
            Search::Done => false,
        };
        if running && self.held.len() < HELD_ROWS * self.width && values.len() == self.width {
            self.held.extend_from_slice(values);
            return;
        }
        self.release();
        self.sink.row(values);
    }
}
