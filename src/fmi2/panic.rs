//! Panics under an FMI call. FMI 2.0.2 §2.1.3: a function of the FMU returns a status, so
//! no panic may unwind into the importer (undefined behaviour across `extern "C"`), and the
//! importer hears of problems through its logger callback only, not on its process's
//! stderr. [`catch`] runs a closure and turns a panic into `Err` with its message and
//! location; while it runs, the process-wide panic hook it installs records the message
//! instead of printing it (panics outside an FMI call still reach the hook that was
//! installed before, so a Rust host keeps its own reporting). The caller logs the message
//! and poisons the instance (fmi2Fatal).
//!
//! This needs unwinding: `panic = "abort"` must never be set in Cargo.toml's profiles.

use std::any::Any;
use std::cell::{Cell, RefCell};
use std::panic::{self, AssertUnwindSafe, PanicHookInfo};
use std::sync::Once;

thread_local! {
    /// How many [`catch`] calls are running on this thread.
    static DEPTH: Cell<usize> = const { Cell::new(0) };
    /// The message of the last panic the hook recorded on this thread.
    static MESSAGE: RefCell<Option<String>> = const { RefCell::new(None) };
}

static HOOK: Once = Once::new();

/// Installs (once per process) the hook that records the panics inside [`catch`] and
/// forwards the others to the previous hook.
fn install_hook() {
    HOOK.call_once(|| {
        let previous = panic::take_hook();
        panic::set_hook(Box::new(move |info| {
            if DEPTH.try_with(Cell::get).unwrap_or(0) > 0 {
                let text = describe(info);
                let _ = MESSAGE.try_with(|m| *m.borrow_mut() = Some(text));
            } else {
                previous(info);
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

/// Decrements the depth when [`catch`] ends, however it ends.
struct Depth;

impl Drop for Depth {
    fn drop(&mut self) {
        let _ = DEPTH.try_with(|d| d.set(d.get().saturating_sub(1)));
    }
}

/// Runs `f`; a panic inside it is caught, printed nowhere, and returned as `Err` with its
/// message and location.
pub fn catch<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    install_hook();
    let _ = DEPTH.try_with(|d| d.set(d.get() + 1));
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
}
