//! SIGINT and SIGTERM while a bag is being written: the first one asks the
//! writer to stop at the end of its tick and close the bag properly
//! (summary, `metadata.yaml`); a second one ends the process at once
//! (status 130), as a user who presses Ctrl-C twice expects.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

static STOP: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// The flag the signals set, the handlers installed on the first call.
/// If they cannot be installed the flag is never set and the signals keep
/// their default action (the process ends; a rerun cleans up).
pub fn stop_flag() -> &'static AtomicBool {
    STOP.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            // The shutdown hook first: it sees the flag before this
            // signal sets it, so only a second signal ends the process.
            let _ =
                signal_hook::flag::register_conditional_shutdown(signal, 130, Arc::clone(&flag));
            let _ = signal_hook::flag::register(signal, Arc::clone(&flag));
        }
        flag
    })
}

/// Whether a stop was asked (false before [`stop_flag`] was first called).
pub fn stop_requested() -> bool {
    STOP.get().is_some_and(|f| f.load(Ordering::Relaxed))
}
