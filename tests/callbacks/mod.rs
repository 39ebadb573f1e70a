//! The FMI 2.0 callback structure of the tests that call the C API directly.

#![allow(unsafe_code)]

use beamfmu::fmi2::ffi::*;
use beamfmu::fmi2::functions::fmi2Instantiate;
use std::ffi::{c_char, c_void, CString};

/// A logger with the format's one `%s` argument spelled out. On x86-64 and AArch64 Linux a
/// variadic call with these (pointer) arguments passes them exactly as such a function
/// expects, so it can stand in for a C variadic logger.
pub type FixedLogger = unsafe extern "C" fn(
    Fmi2ComponentEnvironment,
    Fmi2String,
    Fmi2Status,
    Fmi2String,
    Fmi2String,
    *const c_char,
);

/// Callbacks with `logger` as the importer's logger and `env` as the component environment
/// (no memory callbacks: FMI 2.0.2 lets a co-simulation importer leave them out).
pub fn with_logger(logger: FixedLogger, env: usize) -> Fmi2CallbackFunctions {
    Fmi2CallbackFunctions {
        // SAFETY: see `FixedLogger`: the FMU calls it with one pointer argument after the
        // format, which this calling convention passes as the sixth argument.
        logger: Some(unsafe { std::mem::transmute::<FixedLogger, Fmi2CallbackLogger>(logger) }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: env as *mut c_void,
    }
}

/// fmi2Instantiate of a co-simulation instance (null when refused); `callbacks` must outlive
/// the instance.
pub fn instantiate(
    name: &str,
    location: &str,
    guid: &str,
    callbacks: &Fmi2CallbackFunctions,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let (n, g, l) = (
        CString::new(name).unwrap(),
        CString::new(guid).unwrap(),
        CString::new(location).unwrap(),
    );
    // SAFETY: valid C strings for the call; the callbacks outlive the instance (caller).
    unsafe {
        fmi2Instantiate(
            n.as_ptr(),
            FMI2_CO_SIMULATION,
            g.as_ptr(),
            l.as_ptr(),
            callbacks,
            0,
            logging_on,
        )
    }
}
