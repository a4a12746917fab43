//! The one large-stack runner. Recursion over user input (pest's rules, the
//! AST walkers, the symbolic store) is bounded by the syntax's nesting
//! limits, but a deep input within those limits can need more stack than a
//! caller's thread has (a test thread has 2 MiB; an unoptimised build uses
//! tens of kilobytes a level). Shallow input — every example and every
//! ordinary model — runs on the caller's thread; deep input runs on one
//! thread with a [`LARGE_STACK`]. The `vib` binary starts that thread once,
//! at its entry, so nothing under it spawns another.

use std::cell::Cell;

/// Stack of the runner thread.
pub const LARGE_STACK: usize = 256 << 20;

/// Nesting (see [`for_depth`]) up to which work runs on the caller's stack:
/// a quarter of what a 2 MiB stack holds in a debug build (a test checks a
/// model four times as deep on a 2 MiB thread). The deepest example is 5.
pub const SHALLOW_DEPTH: usize = 16;

thread_local! {
    /// True on a thread started by [`with_large_stack`].
    static ON_LARGE_STACK: Cell<bool> = const { Cell::new(false) };
}

/// Runs `task` here when `depth` (nested parentheses plus chained powers of
/// the deepest statement) is at most [`SHALLOW_DEPTH`], else on a large stack.
pub fn for_depth<T: Send>(depth: usize, task: impl FnOnce() -> T + Send) -> T {
    if depth <= SHALLOW_DEPTH {
        task()
    } else {
        with_large_stack(task)
    }
}

/// Runs `task` on a thread with a [`LARGE_STACK`], or here when this thread
/// is already one (or when no thread can be started).
pub fn with_large_stack<T: Send>(task: impl FnOnce() -> T + Send) -> T {
    if ON_LARGE_STACK.get() {
        return task();
    }
    let cell = std::sync::Mutex::new(Some(task));
    let result = std::thread::scope(|scope| {
        let spawned = std::thread::Builder::new()
            .name("vib-large-stack".into())
            .stack_size(LARGE_STACK)
            .spawn_scoped(scope, || {
                ON_LARGE_STACK.set(true);
                let task = cell.lock().ok().and_then(|mut guard| guard.take());
                task.map(|f| f())
            });
        match spawned.map(|handle| handle.join()) {
            Ok(Ok(result)) => result,
            Ok(Err(panic)) => std::panic::resume_unwind(panic),
            Err(_) => None,
        }
    });
    match result {
        Some(result) => result,
        // The thread could not start: run here.
        None => match cell.into_inner() {
            Ok(Some(task)) => task(),
            _ => std::process::abort(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shallow_work_stays_on_this_thread_and_deep_work_moves_once() {
        let here = std::thread::current().id();
        assert_eq!(
            for_depth(SHALLOW_DEPTH, || std::thread::current().id()),
            here
        );
        let (outer, inner) = for_depth(SHALLOW_DEPTH + 1, || {
            let outer = std::thread::current().id();
            (outer, with_large_stack(|| std::thread::current().id()))
        });
        assert_ne!(outer, here);
        assert_eq!(inner, outer, "a large-stack thread starts no other");
    }
}
