//! The 34 functions of FMI 2.0 Co-Simulation (25 common, 9 co-simulation), exported
//! unprefixed from the cdylib: here the instance's life cycle, in `variables` get and set,
//! in `states` the FMU states, in `stepping` derivatives, steps and status queries. Each
//! checks its pointers, converts its arguments and calls the [`Instance`] method of the same
//! name; panics are caught there (and, as a last resort, here, which poisons the instance
//! too), so that no unwinding crosses the C boundary; their messages go to the importer's
//! logger ([`super::panic`]).
//!
//! FMU state handles (`fmi2FMUstate`) are integers unique in the process, owned by the
//! instance that made them, never pointers into memory: a stale or foreign handle is
//! refused with fmi2Error, not dereferenced.
//!
//! Components are checked against the list of live instances: NULL, a freed or a made-up
//! component gives fmi2Error (fmi2FreeInstance ignores it), never a use after free.
//!
//! # Safety (all functions)
//! The caller follows the FMI 2.0 standard: `c` is NULL or a component returned by
//! `fmi2Instantiate`, used from one thread at a time; arrays have the announced lengths;
//! strings are NUL-terminated.

#![allow(unsafe_code)] // the C ABI: raw pointers from the importer
#![allow(non_snake_case)]

use super::ffi::*;
use super::instance::{Func, Instance, LogSink, Logger};
use super::panic::catch;
use super::uri::resource_path;
use crate::cosim::ModelSource;
use std::ffi::{c_char, CString};
use std::sync::Mutex;

/// The platform types string.
static TYPES_PLATFORM: &[u8] = b"default\0";
/// The FMI version string.
static VERSION: &[u8] = b"2.0\0";

/// A sink that forwards to the importer's C logger, passing the instance name and
/// `componentEnvironment` and the message as the argument of a `"%s"` format.
fn c_sink(logger: Fmi2CallbackLogger, env: Fmi2ComponentEnvironment, name: &str) -> LogSink {
    let name = CString::new(name.replace('\0', " ")).unwrap_or_default();
    Box::new(move |status, category, message| {
        let category = CString::new(category.replace('\0', " ")).unwrap_or_default();
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: FMI 2.0 §2.1.5: the importer's fmi2CallbackLogger, called with its own
        // componentEnvironment and NUL-terminated strings that live until it returns.
        unsafe {
            logger(
                env,
                name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    })
}

/// The components fmi2Instantiate returned and fmi2FreeInstance has not freed yet.
static LIVE: Mutex<Vec<usize>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<usize>> {
    // the list stays consistent even if a thread panicked while holding the lock
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Whether `c` is a live component. A freed or made-up pointer is not: calls on it return
/// fmi2Error instead of touching freed memory (FMI 2.0.2 §2.1.5 makes such calls illegal;
/// there is no instance to log through).
fn is_live(c: Fmi2Component) -> bool {
    live().contains(&(c as usize))
}

/// Runs `f` on the instance behind `c`; NULL or a component that is not live gives
/// fmi2Error (there is nowhere to log). A panic outside [`Instance::guarded`] (in an
/// argument conversion) poisons the instance like one inside it.
unsafe fn with_instance(
    c: Fmi2Component,
    f: impl FnOnce(&mut Instance) -> Fmi2Status,
) -> Fmi2Status {
    if c.is_null() || !is_live(c) {
        return Fmi2Status::Error;
    }
    // SAFETY: `c` is non-null and in LIVE, so it is a Box<Instance> from fmi2Instantiate not
    // yet freed; an importer never calls one instance from two threads at once (FMI 2.0).
    let instance = unsafe { &mut *(c as *mut Instance) };
    match catch(|| f(&mut *instance)) {
        Ok(status) => status,
        Err(panic) => instance.poison("an FMI function", &panic),
    }
}

/// Refuses a call for an argument problem (after the state-machine check).
fn reject(i: &mut Instance, func: Func, message: String) -> Fmi2Status {
    i.guarded(func, |_| Err(super::instance::Fault::Rejected(message)))
}

macro_rules! arg {
    ($inst:ident, $func:expr, $e:expr) => {
        match $e {
            Ok(v) => v,
            Err(m) => return reject($inst, $func, m),
        }
    };
}

/// `fmi2GetTypesPlatform`: `"default"`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    TYPES_PLATFORM.as_ptr().cast()
}

/// `fmi2GetVersion`: `"2.0"`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    VERSION.as_ptr().cast()
}

/// `fmi2Instantiate`: checks the name, type and GUID, decodes the resource location, reads
/// `resources/model.toml` (a beam model, or a controller's) and runs the section analysis.
/// NULL (with a logged reason) on any failure.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: Fmi2String,
    fmuType: std::ffi::c_int,
    fmuGUID: Fmi2String,
    fmuResourceLocation: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    loggingOn: Fmi2Boolean,
) -> Fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-null (checked above) and, FMI 2.0 §2.1.5, a valid fmi2CallbackFunctions;
    // copied so the importer may free its struct.
    let callbacks = unsafe { *functions };
    let logger = || {
        // SAFETY: FMI 2.0 §2.1.5: instanceName is a NUL-terminated string; str_arg checks NULL.
        let name = unsafe { str_arg(instanceName, "instanceName") }.unwrap_or("?");
        let sink = callbacks
            .logger
            .map(|l| c_sink(l, callbacks.component_environment, name));
        Logger::new(sink, loggingOn != FMI2_FALSE)
    };
    let made = catch(|| {
        // SAFETY: the caller's arguments passed on unchanged; `instantiate` checks each pointer
        // (str_arg) before reading it.
        unsafe {
            instantiate(
                instanceName,
                fmuType,
                fmuGUID,
                fmuResourceLocation,
                logger(),
                loggingOn,
            )
        }
    });
    match made {
        Ok(Ok(instance)) => {
            let c: Fmi2Component = Box::into_raw(Box::new(instance)).cast();
            live().push(c as usize);
            c
        }
        Ok(Err(Logged)) => std::ptr::null_mut(),
        Err(panic) => {
            logger().log(
                Fmi2Status::Fatal,
                "logStatusFatal",
                &format!("fmi2Instantiate: internal error (panic: {panic})"),
            );
            std::ptr::null_mut()
        }
    }
}

/// A failure whose reason was logged.
struct Logged;

/// The body of [`fmi2Instantiate`]: `Err` once the reason is logged.
///
/// # Safety
/// As [`fmi2Instantiate`].
unsafe fn instantiate(
    instance_name: Fmi2String,
    fmu_type: std::ffi::c_int,
    fmu_guid: Fmi2String,
    resource_location: Fmi2String,
    logger: Logger,
    logging_on: Fmi2Boolean,
) -> Result<Instance, Logged> {
    let fail = |logger: &Logger, m: String| {
        logger.log(
            Fmi2Status::Error,
            "logStatusError",
            &format!("fmi2Instantiate: {m}"),
        );
        Logged
    };
    // SAFETY: FMI 2.0 §2.1.5: instanceName is a NUL-terminated string; str_arg checks NULL.
    let name = match unsafe { str_arg(instance_name, "instanceName") } {
        Ok(n) if !n.is_empty() => n,
        Ok(_) => return Err(fail(&logger, "instanceName is empty".into())),
        Err(m) => return Err(fail(&logger, m)),
    };
    if fmu_type != FMI2_CO_SIMULATION {
        return Err(fail(
            &logger,
            format!(
                "fmuType {fmu_type} is not fmi2CoSimulation ({FMI2_CO_SIMULATION}): this FMU \
                 supports co-simulation only"
            ),
        ));
    }
    // SAFETY: FMI 2.0 §2.1.5: fmuGUID is a NUL-terminated string; str_arg checks NULL.
    let guid = unsafe { str_arg(fmu_guid, "fmuGUID") }.map_err(|m| fail(&logger, m))?;
    // SAFETY: FMI 2.0 §2.1.5: fmuResourceLocation is a NUL-terminated string (NULL checked).
    let location = unsafe { str_arg(resource_location, "fmuResourceLocation") }
        .map_err(|m| fail(&logger, m))?;
    let dir =
        resource_path(location).map_err(|m| fail(&logger, format!("fmuResourceLocation {m}")))?;
    let event = |m: String| {
        logger.log(
            Fmi2Status::Ok,
            "logEvents",
            &format!("fmi2Instantiate: {m}"),
        )
    };
    event(format!(
        "resource location {location} resolves to {}",
        dir.display()
    ));
    let source = ModelSource::from_resources(&dir).map_err(|m| fail(&logger, m))?;
    event(format!(
        "read the model file {} ({} bytes)",
        source.file_name,
        source.text.len()
    ));
    let kind = crate::MODEL_KINDS(&source);
    // Instance::of_kind logs its failures and the time of the build (section analysis)
    Instance::of_kind(
        name,
        Some(guid),
        source,
        kind,
        logger,
        logging_on != FMI2_FALSE,
    )
    .map_err(|_| Logged)
}

/// `fmi2FreeInstance`: frees the instance and its FMU states. NULL, an already freed or a
/// made-up component is ignored.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    {
        let mut live = live();
        match live.iter().position(|&p| p == c as usize) {
            Some(k) => {
                live.swap_remove(k);
                if live.is_empty() {
                    // give the list's memory back with the last instance: nothing of the
                    // FMU stays allocated once its instances are freed
                    *live = Vec::new();
                }
            }
            None => return,
        }
    }
    // SAFETY: `c` was in LIVE (checked and removed above), so it is a Box<Instance> from
    // fmi2Instantiate not yet freed, and it is freed only this once.
    let instance = unsafe { Box::from_raw(c as *mut Instance) };
    // a panic while dropping has no instance left to log through: it is only kept quiet
    let _ = catch(move || drop(instance));
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    loggingOn: Fmi2Boolean,
    nCategories: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    with_instance(c, |i| {
        let f = Func::SetDebugLogging;
        // SAFETY: FMI 2.0 §2.1.5: `categories` holds `nCategories` values
        // (NULL, alignment, size checked).
        let list = arg!(i, f, unsafe {
            slice_arg(categories, nCategories, "categories")
        });
        let mut names = Vec::with_capacity(list.len());
        for &s in list {
            // SAFETY: FMI 2.0 §2.1.5: a category is a NUL-terminated string; str_arg checks NULL.
            names.push(arg!(i, f, unsafe { str_arg(s, "a category") }));
        }
        i.set_debug_logging(loggingOn != FMI2_FALSE, &names)
    })
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    toleranceDefined: Fmi2Boolean,
    tolerance: Fmi2Real,
    startTime: Fmi2Real,
    stopTimeDefined: Fmi2Boolean,
    stopTime: Fmi2Real,
) -> Fmi2Status {
    with_instance(c, |i| {
        i.setup_experiment(
            (toleranceDefined != FMI2_FALSE).then_some(tolerance),
            startTime,
            (stopTimeDefined != FMI2_FALSE).then_some(stopTime),
        )
    })
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with_instance(c, |i| i.enter_initialization_mode())
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with_instance(c, |i| i.exit_initialization_mode())
}

/// `fmi2Terminate`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    with_instance(c, |i| i.terminate())
}

/// `fmi2Reset`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    with_instance(c, |i| i.reset())
}

mod states;
mod stepping;
mod variables;

pub use states::*;
pub use stepping::*;
pub use variables::*;
