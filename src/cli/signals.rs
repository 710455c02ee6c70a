//! SIGINT and SIGTERM for the commands that run in the foreground (`run`, `plan`, `plot`,
//! `check`; sweeps watch signals in their own runtime): the command stops, leaves no
//! temporary file and exits 130.
//!
//! A thread waits for either signal. It marks the process interrupted and asks the command
//! to stop (`on_signal`, which a run uses to set its watch); a command that returns in time
//! exits 130 from [`exit_code`]. One that is still busy a second later (a long plan, a
//! figure) is ended by the thread: it removes every temporary file still being written,
//! holding the lock that creating and renaming them takes, and exits 130.

use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use super::Exit;

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// How long a command has to stop on its own after a signal.
const GRACE: Duration = Duration::from_millis(900);

/// Starts the watching thread; `on_signal` runs once, on the first signal.
pub fn install(on_signal: impl FnOnce() + Send + 'static) {
    let rt = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
        Ok(rt) => rt,
        Err(_) => return, // no runtime, no handler: the default action (termination) stays
    };
    // The handlers are registered before the command starts, not when the thread gets to it.
    let mut signals = {
        let _guard = rt.enter();
        match crate::runner::StopSignals::register() {
            Ok(s) => s,
            Err(_) => return,
        }
    };
    std::thread::spawn(move || {
        rt.block_on(signals.recv());
        INTERRUPTED.store(true, Ordering::SeqCst);
        on_signal();
        std::thread::sleep(GRACE);
        let _held = crate::output::remove_temporaries();
        eprintln!("interrupted: files not yet complete were removed");
        std::process::exit(Exit::Interrupted.code().into());
    });
}

/// Whether a signal arrived.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// The command's own exit code, or 130 once a signal arrived.
pub fn exit_code(code: ExitCode) -> ExitCode {
    if interrupted() {
        eprintln!("interrupted: files not yet complete were removed");
        Exit::Interrupted.into()
    } else {
        code
    }
}
