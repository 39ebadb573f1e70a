//! The functions of FMI 3.0 `fmi3Functions.h`, exported unprefixed from the cdylib beside
//! the FMI 2.0 ones. The Co-Simulation functions check their pointers, convert their
//! arguments and call the [`Instance3`] method of the same name; every other function
//! (Model Exchange, Scheduled Execution, event mode, clocks, configuration mode, variable
//! dependencies, output derivatives) returns fmi3Error with a logged reason (the
//! instantiation functions of the other interfaces return NULL), so that a loader resolves
//! every symbol. Panics are caught here and in [`Instance3::guarded`] (which poisons the
//! instance): no unwinding crosses the C boundary. Here the shared checks; in `lifecycle`
//! version, instantiation, freeing, logging and reset, in `variables` get and set, in
//! `stepping` initialization, steps and termination, in `states` the FMU states, in
//! `derivatives` the partial derivatives, in `unsupported` the functions that only return
//! fmi3Error.
//!
//! FMU state handles are integers unique in the process, owned by the instance that made
//! them, never pointers into memory: a stale or foreign handle is refused with fmi3Error.
//! Instances are checked against the list of live ones: NULL, a freed or a made-up
//! instance gives fmi3Error (fmi3FreeInstance ignores it), never a use after free.
//!
//! # Safety (all functions)
//! The caller follows the FMI 3.0 standard: `instance` is NULL or an instance returned by
//! `fmi3InstantiateCoSimulation`, used from one thread at a time; arrays have the announced
//! lengths; strings are NUL-terminated.

#![allow(unsafe_code)] // the C ABI: raw pointers from the importer
#![allow(non_snake_case)]

use super::ffi::*;
use super::instance::{Func3, Instance3};
use super::intermediate::{Importer3, IntermediateView};
use super::log::{LogSink3, Logger3};
use crate::cosim::ModelSource;
use crate::fmi2::ffi::{slice_arg, slice_mut_arg, str_arg};
use crate::fmi2::panic::catch;
use crate::fmi2::uri::resource_path;
use std::cell::{RefCell, UnsafeCell};
use std::ffi::{c_char, CString};
use std::sync::Mutex;

/// A sink that forwards to the importer's `logMessage` callback with its
/// `instanceEnvironment`.
fn c_sink(log: Fmi3LogMessageCallback, env: Fmi3InstanceEnvironment) -> LogSink3 {
    Box::new(move |status, category, message| {
        let category = CString::new(category.replace('\0', " ")).unwrap_or_default();
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: FMI 3.0 §2.3.1: the importer's fmi3LogMessageCallback, called with its own
        // instanceEnvironment and NUL-terminated strings that live until it returns.
        unsafe { log(env, status, category.as_ptr(), message.as_ptr()) };
    })
}

/// The instances fmi3InstantiateCoSimulation returned and fmi3FreeInstance has not freed.
static LIVE: Mutex<Vec<usize>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<usize>> {
    // the list stays consistent even if a thread panicked while holding the lock
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// What an `fmi3Instance` points to: the instance, the importer's `intermediateUpdate`
/// callback, and while fmi3DoStep is inside that callback the view its calls see
/// (Intermediate Update Mode). The instance is in an `UnsafeCell` so that a call made from
/// inside the callback can read the view through a shared `&Handle3` while fmi3DoStep
/// holds the instance mutably: such a call never touches the instance.
pub(crate) struct Handle3 {
    instance: UnsafeCell<Instance3>,
    importer: Option<Importer3>,
    view: RefCell<Option<IntermediateView>>,
}

impl Handle3 {
    /// A handle of `instance` with the importer's callback, if it gave one.
    pub(crate) fn new(instance: Instance3, importer: Option<Importer3>) -> Handle3 {
        Handle3 {
            instance: UnsafeCell::new(instance),
            importer,
            view: RefCell::new(None),
        }
    }
}

/// Runs `f` on the instance behind `instance`, or `on_view` on the view of Intermediate
/// Update Mode while its fmi3DoStep is inside the importer's callback; NULL or an instance
/// that is not live gives fmi3Error (there is nowhere to log). A panic outside
/// [`Instance3::guarded`] (in an argument conversion) poisons the instance like one inside
/// it.
fn with_instance_or_view(
    instance: Fmi3Instance,
    on_view: impl FnOnce(&IntermediateView) -> Fmi3Status,
    f: impl FnOnce(&mut Instance3, &Handle3) -> Fmi3Status,
) -> Fmi3Status {
    if instance.is_null() || !live().contains(&(instance as usize)) {
        return Fmi3Status::Error;
    }
    // SAFETY: non-null and in LIVE, so a Box<Handle3> from fmi3InstantiateCoSimulation not
    // yet freed; only shared references to the handle itself are made (its mutable parts are
    // in cells).
    let handle = unsafe { &*(instance as *const Handle3) };
    match handle.view.try_borrow() {
        Ok(view) => {
            if let Some(view) = view.as_ref() {
                return catch(|| on_view(view)).unwrap_or_else(|panic| view.panicked(&panic));
            }
        }
        // only while fmi3DoStep sets or clears the view, never during the callback
        Err(_) => return Fmi3Status::Error,
    }
    // SAFETY: no view is set, so no fmi3DoStep of this instance is inside the importer's
    // callback: nothing else holds the instance (an importer never calls one instance from
    // two threads at once, FMI 3.0).
    let i = unsafe { &mut *handle.instance.get() };
    match catch(|| f(&mut *i, handle)) {
        Ok(status) => status,
        Err(panic) => i.poison("an FMI function", &panic),
    }
}

/// [`with_instance_or_view`] for a function that Intermediate Update Mode does not allow
/// (`func`, refused there with fmi3Error).
fn with_instance(
    instance: Fmi3Instance,
    func: Func3,
    f: impl FnOnce(&mut Instance3) -> Fmi3Status,
) -> Fmi3Status {
    with_instance_or_view(instance, |v| v.refuse(func), |i, _| f(i))
}

/// Refuses a call for an argument problem (after the state-machine check).
fn reject(i: &mut Instance3, func: Func3, message: String) -> Fmi3Status {
    i.guarded(func, |_| Err(super::instance::Fault3::Rejected(message)))
}

macro_rules! arg {
    ($inst:ident, $func:expr, $e:expr) => {
        match $e {
            Ok(v) => v,
            Err(m) => return reject($inst, $func, m),
        }
    };
}

mod derivatives;
mod lifecycle;
mod states;
mod stepping;
mod unsupported;
mod variables;

pub use derivatives::*;
pub use lifecycle::*;
pub use states::*;
pub use stepping::*;
pub use unsupported::*;
pub use variables::*;
