//! The FMI 2.0 callback structure of the tests that call the C API directly.

use beamfmu::fmi2::ffi::*;
use std::ffi::{c_char, c_void};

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
