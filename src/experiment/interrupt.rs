//! Ctrl-C and SIGTERM during a sweep whose runs are kept (`experiment::keep`). The first
//! signal asks the runner to start no further job: the replicates running then finish and
//! are kept, and the command says where the finished runs are and how to continue. It also
//! restores the system's default action, so a second signal ends the process at once (the
//! runs kept so far stay usable: see `keep`'s log).
//! May import: std and crates only.

use std::sync::atomic::{AtomicI32, Ordering};

/// The signal that asked to stop (0: none).
static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// Catch SIGINT and SIGTERM from now on (once per process).
pub fn catch() {
    #[cfg(unix)]
    for signal in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: `note` only stores to an atomic and calls `write(2)`, both
        // async-signal-safe; the `sigaction` struct is fully initialised (zeroed, then an
        // empty mask and the handler set).
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = note as *const () as libc::sighandler_t;
            action.sa_flags = libc::SA_RESETHAND;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
}

#[cfg(unix)]
extern "C" fn note(signal: libc::c_int) {
    SIGNAL.store(signal, Ordering::SeqCst);
    let say = b"\nswarm: interrupted: the running replicates finish and are kept (interrupt again to stop at once)\n";
    // SAFETY: `write(2)` to standard error with a valid buffer and its length.
    unsafe {
        libc::write(2, say.as_ptr().cast(), say.len());
    }
}

/// The signal that asked the sweep to stop, if one did.
pub fn requested() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        signal => Some(signal),
    }
}

/// The exit code of a process that stopped because of `signal` (the shell's 128 + N).
pub fn exit_code(signal: i32) -> i32 {
    128 + signal
}
