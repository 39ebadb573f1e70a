//! The instance's life cycle: fmi3GetVersion, the three instantiation functions (only
//! Co-Simulation makes an instance), fmi3FreeInstance, fmi3SetDebugLogging and fmi3Reset.
//! Safety: see the module documentation of `fmi3::functions`.

#![allow(unsafe_code)] // the C ABI: raw pointers from the importer
#![allow(non_snake_case)]

use super::*;

/// The FMI version string.
static VERSION: &[u8] = b"3.0\0";

/// `fmi3GetVersion`: `"3.0"`.
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    VERSION.as_ptr().cast()
}

/// `fmi3InstantiateCoSimulation`: checks the name and token, reads the model file
/// `model.toml` in `resourcePath` (an absolute path; a `file:` URI is accepted too) and
/// builds the model. NULL (with a logged reason) on any failure, if the importer asks for
/// event mode (`hasEventMode` is false) or if a `requiredIntermediateVariables` entry is not
/// an output (only outputs have `intermediateUpdate="true"`). The `intermediateUpdate`
/// callback, if given, is called at every internal step of fmi3DoStep, which returns early
/// where it asks to if `earlyReturnAllowed` (`fmi3::intermediate`).
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: Fmi3String,
    instantiationToken: Fmi3String,
    resourcePath: Fmi3String,
    _visible: Fmi3Boolean,
    loggingOn: Fmi3Boolean,
    eventModeUsed: Fmi3Boolean,
    earlyReturnAllowed: Fmi3Boolean,
    requiredIntermediateVariables: *const Fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: Fmi3InstanceEnvironment,
    logMessage: Option<Fmi3LogMessageCallback>,
    intermediateUpdate: Option<Fmi3IntermediateUpdateCallback>,
) -> Fmi3Instance {
    let logger = || {
        Logger3::new(
            logMessage.map(|l| c_sink(l, instanceEnvironment)),
            loggingOn,
        )
    };
    let made = catch(|| {
        let fail = |m: String| {
            logger().log(
                Fmi3Status::Error,
                "logStatusError",
                &format!("fmi3InstantiateCoSimulation: {m}"),
            );
            None
        };
        if eventModeUsed {
            return fail(
                "eventModeUsed: this FMU has no event mode (hasEventMode=\"false\")".into(),
            );
        }
        // SAFETY: FMI 3.0 §4.2.1: `requiredIntermediateVariables` holds
        // `nRequiredIntermediateVariables` values (NULL, alignment, size checked).
        let required = match unsafe {
            slice_arg(
                requiredIntermediateVariables,
                nRequiredIntermediateVariables,
                "requiredIntermediateVariables",
            )
        } {
            Ok(r) => r.to_vec(),
            Err(m) => return fail(m),
        };
        // SAFETY: FMI 3.0 §2.3.1: instanceName is a NUL-terminated string; str_arg checks NULL.
        let name = match unsafe { str_arg(instanceName, "instanceName") } {
            Ok(n) => n,
            Err(m) => return fail(m),
        };
        // SAFETY: FMI 3.0 §2.3.1: instantiationToken is a NUL-terminated string (NULL checked).
        let token = match unsafe { str_arg(instantiationToken, "instantiationToken") } {
            Ok(t) => t,
            Err(m) => return fail(m),
        };
        // SAFETY: FMI 3.0 §2.3.1: resourcePath is a NUL-terminated string (NULL checked).
        let location = match unsafe { str_arg(resourcePath, "resourcePath") } {
            Ok(l) => l,
            Err(m) => return fail(format!("{m}: this FMU needs its resources/model.toml")),
        };
        let dir = match resource_path(location) {
            Ok(d) => d,
            Err(e) => return fail(format!("resourcePath {e}")),
        };
        let source = match ModelSource::from_resources(&dir) {
            Ok(s) => s,
            Err(m) => return fail(m),
        };
        let kind = crate::MODEL_KINDS(&source);
        // Instance3::new logs its failures
        let instance = Instance3::new(name, Some(token), source, kind, logger(), loggingOn).ok()?;
        let readable = instance.intermediate_outputs();
        if let Some(vr) = required.iter().find(|vr| !readable.contains_key(vr)) {
            return fail(format!(
                "requiredIntermediateVariables: value reference {vr} is not an output (only \
                 outputs have intermediateUpdate=\"true\")"
            ));
        }
        let importer = intermediateUpdate.map(|callback| Importer3 {
            callback,
            environment: instanceEnvironment,
            early_return_allowed: earlyReturnAllowed,
        });
        Some(Handle3::new(instance, importer))
    });
    match made {
        Ok(Some(handle)) => {
            let c: Fmi3Instance = Box::into_raw(Box::new(handle)).cast();
            live().push(c as usize);
            c
        }
        Ok(None) => std::ptr::null_mut(),
        Err(panic) => {
            logger().log(
                Fmi3Status::Fatal,
                "logStatusFatal",
                &format!("fmi3InstantiateCoSimulation: internal error (panic: {panic})"),
            );
            std::ptr::null_mut()
        }
    }
}

/// Logs `message` through a `logMessage` callback given to an instantiation function that
/// makes no instance.
fn refuse_instantiation(
    func: &str,
    env: Fmi3InstanceEnvironment,
    log: Option<Fmi3LogMessageCallback>,
) -> Fmi3Instance {
    let _ = catch(|| {
        Logger3::new(log.map(|l| c_sink(l, env)), true).log(
            Fmi3Status::Error,
            "logStatusError",
            &format!("{func}: this FMU supports Co-Simulation only"),
        );
    });
    std::ptr::null_mut()
}

/// `fmi3InstantiateModelExchange`: NULL (Co-Simulation only).
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instanceName: Fmi3String,
    _instantiationToken: Fmi3String,
    _resourcePath: Fmi3String,
    _visible: Fmi3Boolean,
    _loggingOn: Fmi3Boolean,
    instanceEnvironment: Fmi3InstanceEnvironment,
    logMessage: Option<Fmi3LogMessageCallback>,
) -> Fmi3Instance {
    refuse_instantiation(
        "fmi3InstantiateModelExchange",
        instanceEnvironment,
        logMessage,
    )
}

/// `fmi3InstantiateScheduledExecution`: NULL (Co-Simulation only).
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instanceName: Fmi3String,
    _instantiationToken: Fmi3String,
    _resourcePath: Fmi3String,
    _visible: Fmi3Boolean,
    _loggingOn: Fmi3Boolean,
    instanceEnvironment: Fmi3InstanceEnvironment,
    logMessage: Option<Fmi3LogMessageCallback>,
    _clockUpdate: Unused,
    _lockPreemption: Unused,
    _unlockPreemption: Unused,
) -> Fmi3Instance {
    refuse_instantiation(
        "fmi3InstantiateScheduledExecution",
        instanceEnvironment,
        logMessage,
    )
}

/// `fmi3FreeInstance`: frees the instance and its FMU states. NULL, an already freed or a
/// made-up instance is ignored.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: Fmi3Instance) {
    {
        let mut live = live();
        match live.iter().position(|&p| p == instance as usize) {
            Some(k) => {
                // SAFETY: in LIVE, so a Box<Handle3> not yet freed; only shared references
                // to the handle are made (its mutable parts are in cells).
                let handle = unsafe { &*(instance as *const Handle3) };
                let view = handle.view.try_borrow();
                if let Ok(Some(view)) = view.as_deref() {
                    // inside its own fmi3DoStep's callback: freeing it now would pull the
                    // instance from under the step
                    view.refuse(Func3::FreeInstance);
                    return;
                }
                live.swap_remove(k);
                if live.is_empty() {
                    // the list's memory goes with the last instance
                    *live = Vec::new();
                }
            }
            None => return,
        }
    }
    // SAFETY: it was in LIVE (checked and removed above), so a Box<Handle3> from
    // fmi3InstantiateCoSimulation not yet freed, and it is freed only this once.
    let boxed = unsafe { Box::from_raw(instance as *mut Handle3) };
    // a panic while dropping has no instance left to log through: it is only kept quiet
    let _ = catch(move || drop(boxed));
}

/// `fmi3SetDebugLogging`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: Fmi3Instance,
    loggingOn: Fmi3Boolean,
    nCategories: usize,
    categories: *const Fmi3String,
) -> Fmi3Status {
    with_instance(instance, Func3::SetDebugLogging, |i| {
        let f = Func3::SetDebugLogging;
        // SAFETY: FMI 3.0 §2.3.1: `categories` holds `nCategories` values (NULL, alignment,
        // size checked).
        let list = arg!(i, f, unsafe {
            slice_arg(categories, nCategories, "categories")
        });
        let mut names = Vec::with_capacity(list.len());
        for &s in list {
            // SAFETY: FMI 3.0 §2.3.1: a category is a NUL-terminated string (NULL checked).
            names.push(arg!(i, f, unsafe { str_arg(s, "a category") }));
        }
        i.set_debug_logging(loggingOn, &names)
    })
}

/// `fmi3Reset`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: Fmi3Instance) -> Fmi3Status {
    with_instance(instance, Func3::Reset, |i| i.reset())
}
