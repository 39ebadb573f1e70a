//! Panics under an FMI call. FMI 2.0.2 §2.1.3: a function of the FMU returns a status, so
//! no panic may unwind into the importer (undefined behaviour across `extern "C"`), and the
//! importer hears of problems through its logger callback only, not on its process's
//! stderr. [`catch`] runs a closure and turns a panic into `Err` with its message and
//! location; while it runs, the process-wide panic hook it installs records the message
//! instead of printing it (panics outside an FMI call still reach the hook that was
//! installed before, so a Rust host keeps its own reporting). The caller logs the message
//! and poisons the instance (fmi2Fatal).
//!
//! The library's own helper threads (the section analysis in `fmi2Instantiate`) are named
//! `beamfmu …` and joined before the call that started them returns; a panic on one comes
//! back to that call through the join, as an error with the panic's message. So while an
//! FMI call runs, the hook prints nothing for them either.
//!
//! This needs unwinding: `panic = "abort"` must never be set in Cargo.toml's profiles.

use std::any::Any;
use std::cell::{Cell, RefCell};
use std::panic::{self, AssertUnwindSafe, PanicHookInfo};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Once;

thread_local! {
    /// How many [`catch`] calls are running on this thread.
    static DEPTH: Cell<usize> = const { Cell::new(0) };
    /// The message of the last panic the hook recorded on this thread.
    static MESSAGE: RefCell<Option<String>> = const { RefCell::new(None) };
}

static HOOK: Once = Once::new();

/// How many [`catch`] calls are running in the process, on any thread.
static RUNNING: AtomicUsize = AtomicUsize::new(0);

/// The start of the names of the library's helper threads (module documentation).
const HELPER: &str = "beamfmu ";

/// What the hook does with a panic.
#[derive(Debug, PartialEq)]
enum Route {
    /// Record its message for the [`catch`] running on its thread.
    Record,
    /// Nothing: a helper thread's panic returns through its join.
    Silence,
    /// Hand it to the hook installed before.
    Forward,
}

/// The route of a panic on a thread named `thread`, with `depth` [`catch`] calls running on
/// that thread and `running` in the process.
fn route(depth: usize, running: usize, thread: Option<&str>) -> Route {
    if depth > 0 {
        Route::Record
    } else if running > 0 && thread.is_some_and(|name| name.starts_with(HELPER)) {
        Route::Silence
    } else {
        Route::Forward
    }
}

/// Installs (once per process) the hook that records the panics inside [`catch`] and
/// forwards the others to the previous hook.
fn install_hook() {
    HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            let depth = DEPTH.try_with(Cell::get).unwrap_or(0);
            let running = RUNNING.load(Ordering::SeqCst);
            // the thread's name only where it decides (a thread whose locals are being
            // destroyed may have none to give)
            let thread = (depth == 0 && running > 0).then(std::thread::current);
            match route(depth, running, thread.as_ref().and_then(|t| t.name())) {
                Route::Record => {
                    let text = describe(info);
                    let _ = MESSAGE.try_with(|m| *m.borrow_mut() = Some(text));
                }
                Route::Silence => {}
                Route::Forward => previous(info),
            }
        }));
    });
}

/// Gives back the hook [`install_hook`] installed (with the previous hook it holds) and
/// leaves the default one: run when the library is unloaded, so that the boxed hook, which
/// lives in this library's own copy of the standard library, is freed rather than lost.
#[cfg(all(target_os = "linux", not(test)))]
extern "C" fn release_hook() {
    if HOOK.is_completed() && !std::thread::panicking() {
        drop(panic::take_hook());
    }
}

/// [`release_hook`] among the library's termination functions (`.fini_array`: run by
/// `dlclose` and at process exit, after every other use of the library has ended).
#[cfg(all(target_os = "linux", not(test)))]
#[used]
#[link_section = ".fini_array"]
#[allow(unsafe_code)]
static RELEASE_HOOK: extern "C" fn() = release_hook;

/// `payload at file:line:column`.
fn describe(info: &PanicHookInfo<'_>) -> String {
    let what = payload_text(info.payload());
    match info.location() {
        Some(l) => format!("{what} at {}:{}:{}", l.file(), l.line(), l.column()),
        None => what,
    }
}

fn payload_text(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string())
}

/// Decrements the depth and the running count when [`catch`] ends, however it ends.
struct Depth;

impl Drop for Depth {
    fn drop(&mut self) {
        let _ = DEPTH.try_with(|d| d.set(d.get().saturating_sub(1)));
        RUNNING.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Runs `f`; a panic inside it is caught, printed nowhere, and returned as `Err` with its
/// message and location.
pub fn catch<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    install_hook();
    let _ = DEPTH.try_with(|d| d.set(d.get() + 1));
    RUNNING.fetch_add(1, Ordering::SeqCst);
    let _depth = Depth;
    panic::catch_unwind(AssertUnwindSafe(f)).map_err(|payload| {
        MESSAGE
            .try_with(|m| m.borrow_mut().take())
            .ok()
            .flatten()
            .unwrap_or_else(|| payload_text(payload.as_ref()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_its_message_and_location() {
        let e = catch(|| -> u32 { panic!("boom {}", 7) }).unwrap_err();
        assert!(e.starts_with("boom 7 at src/fmi2/panic.rs:"), "{e}");
        assert_eq!(catch(|| 3), Ok(3));
        let nested = catch(|| catch(|| -> u8 { panic!("inner") }).unwrap_err()).unwrap();
        assert!(nested.starts_with("inner at "), "{nested}");
        assert_eq!(DEPTH.with(Cell::get), 0);
    }

    #[test]
    fn a_helper_threads_panic_is_silent_only_while_an_fmi_call_runs() {
        assert_eq!(route(1, 1, Some("main")), Route::Record);
        assert_eq!(route(1, 3, Some("beamfmu section ordering")), Route::Record);
        assert_eq!(
            route(0, 1, Some("beamfmu section ordering")),
            Route::Silence
        );
        // another thread of the host, or no FMI call running (the library used from Rust)
        assert_eq!(route(0, 1, Some("host worker")), Route::Forward);
        assert_eq!(route(0, 1, None), Route::Forward);
        assert_eq!(
            route(0, 0, Some("beamfmu section ordering")),
            Route::Forward
        );
    }
}
