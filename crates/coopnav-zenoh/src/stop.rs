//! SIGINT and SIGTERM: a flag that every wait of the world, a vehicle and
//! `launch` checks, so that each role ends cleanly (the world sends its end
//! message and writes what it has, a vehicle says bye within a slot,
//! `launch` forwards the signal and reaps its children).
//!
//! The first signal sets the flag; a second one of the same kind ends the
//! process at once with status 128 + s (for an operator whose clean
//! shutdown takes too long). A child of `launch` (the environment names its
//! parent in [`PARENT_ENV`]) also asks the kernel for SIGTERM when `launch`
//! dies, so that even a `launch` killed with SIGKILL leaves no orphan
//! (Linux; elsewhere `launch` can only forward what it receives).

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use signal_hook::consts::{SIGINT, SIGTERM};

use crate::error::{Error, Result};

/// The environment variable in which `launch` passes its process id to
/// its children.
pub const PARENT_ENV: &str = "COOPNAV_LAUNCH_PARENT";

/// How often a wait looks at the flag.
pub const POLL: Duration = Duration::from_millis(100);

/// The signal received (0: none).
static SIGNAL: OnceLock<Arc<AtomicUsize>> = OnceLock::new();

fn signal_slot() -> &'static Arc<AtomicUsize> {
    SIGNAL.get_or_init(|| Arc::new(AtomicUsize::new(0)))
}

/// Installs the handlers for SIGINT and SIGTERM (once per process).
///
/// # Errors
/// [`Error::Io`] if a handler cannot be registered; [`Error::Stopped`] if
/// this is a child of `launch` whose parent is already gone.
pub fn install() -> Result<()> {
    let slot = signal_slot();
    for sig in [SIGINT, SIGTERM] {
        let again = Arc::new(AtomicBool::new(false));
        // Registered first: on the second signal `again` is already set,
        // and the process exits at once.
        signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&again))?;
        signal_hook::flag::register(sig, again)?;
        signal_hook::flag::register_usize(sig, Arc::clone(slot), sig as usize)?;
    }
    follow_parent()
}

/// A child of `launch`: SIGTERM when `launch` dies.
#[cfg(any(target_os = "linux", target_os = "android"))]
fn follow_parent() -> Result<()> {
    use rustix::process::{Signal, getppid, set_parent_process_death_signal};
    let Some(parent) = std::env::var(PARENT_ENV)
        .ok()
        .and_then(|p| p.parse::<i32>().ok())
    else {
        return Ok(());
    };
    set_parent_process_death_signal(Some(Signal::TERM)).map_err(std::io::Error::from)?;
    // `launch` may have died before the request: then nobody sends it.
    if getppid()
        .map(rustix::process::Pid::as_raw_nonzero)
        .map(i32::from)
        != Some(parent)
    {
        return Err(Error::Stopped(SIGTERM));
    }
    Ok(())
}

#[cfg(not(any(target_os = "linux", target_os = "android")))]
fn follow_parent() -> Result<()> {
    Ok(())
}

/// The signal that asked this process to stop, if any.
pub fn requested() -> Option<i32> {
    match signal_slot().load(Ordering::Relaxed) {
        0 => None,
        s => i32::try_from(s).ok(),
    }
}

/// [`Error::Stopped`] once a signal asked this process to stop.
///
/// # Errors
/// As said.
pub fn check() -> Result<()> {
    match requested() {
        Some(s) => Err(Error::Stopped(s)),
        None => Ok(()),
    }
}

/// Sleeps `d`, in steps of [`POLL`], until a signal asks to stop.
///
/// # Errors
/// [`Error::Stopped`].
pub fn sleep(d: Duration) -> Result<()> {
    let until = std::time::Instant::now() + d;
    loop {
        check()?;
        let left = until.saturating_duration_since(std::time::Instant::now());
        if left.is_zero() {
            return Ok(());
        }
        std::thread::sleep(left.min(POLL));
    }
}
