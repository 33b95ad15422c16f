//! Ctrl-C, SIGTERM and SIGHUP (`docs/checkpoints.md`): while a run that
//! stops on request is going ([`Listening`]), the first signal asks it to
//! stop at the next sample with a checkpoint ([`STOP`], which its
//! `RunOptions::stop` points to); a second one, or one at any other time,
//! ends the process at once with status 130.

use std::sync::atomic::{AtomicBool, Ordering};

/// Whether a run listens for Ctrl-C.
static LISTENING: AtomicBool = AtomicBool::new(false);

/// Set by the first Ctrl-C during a listening run: the run's stop request.
pub(super) static STOP: AtomicBool = AtomicBool::new(false);

/// What the binary's handler of Ctrl-C (SIGINT), SIGTERM and SIGHUP
/// calls: the first signal during a run that stops on request asks it to
/// stop at the next sample with a checkpoint; otherwise (no run listening,
/// or a second signal) the process ends at once with status 130, after
/// removing the temporary files it is writing and the output folder's lock
/// ([`crate::output::exit_abandoning`]).
pub fn on_interrupt() {
    if LISTENING.load(Ordering::SeqCst) && !STOP.swap(true, Ordering::SeqCst) {
        eprintln!(
            "\ninterrupt: stopping at the next sample with a checkpoint (Ctrl-C again to quit at once)"
        );
    } else {
        crate::output::exit_abandoning(130);
    }
}

/// Marks a run as listening for Ctrl-C while it lives.
pub(super) struct Listening;

impl Listening {
    /// Starts listening.
    pub(super) fn start() -> Self {
        LISTENING.store(true, Ordering::SeqCst);
        Self
    }
}

impl Drop for Listening {
    fn drop(&mut self) {
        LISTENING.store(false, Ordering::SeqCst);
    }
}
