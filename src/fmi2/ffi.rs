//! The C types of the FMI 2.0 headers (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`), with
//! the conversions the exported functions need. Nothing here knows about beams.

#![allow(unsafe_code)] // the C ABI: raw pointers from the importer

use std::ffi::{c_char, c_int, c_uint, c_void, CStr};

/// `fmi2Component`: the instance handle given to the importer.
pub type Fmi2Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the importer's pointer, passed back to its callbacks.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: a saved state handle.
pub type Fmi2FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type Fmi2ValueReference = c_uint;
/// `fmi2Real`.
pub type Fmi2Real = f64;
/// `fmi2Integer`.
pub type Fmi2Integer = c_int;
/// `fmi2Boolean` (`fmi2True` = 1, `fmi2False` = 0).
pub type Fmi2Boolean = c_int;
/// `fmi2String`: a NUL-terminated C string.
pub type Fmi2String = *const c_char;
/// `fmi2Byte`.
pub type Fmi2Byte = c_char;

/// `fmi2True`.
pub const FMI2_TRUE: Fmi2Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: Fmi2Boolean = 0;

/// `fmi2Status`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Fmi2Status {
    /// All well.
    Ok = 0,
    /// Things are not quite right, but the computation can continue.
    Warning = 1,
    /// The step could not be computed (co-simulation: only up to `fmi2LastSuccessfulTime`).
    Discard = 2,
    /// The instance cannot continue (apart from a restored state or a reset).
    Error = 3,
    /// The model computations are irreparably corrupted.
    Fatal = 4,
    /// Asynchronous step in progress (never returned here).
    Pending = 5,
}

impl Fmi2Status {
    /// The status name used in log messages.
    pub fn name(self) -> &'static str {
        match self {
            Fmi2Status::Ok => "fmi2OK",
            Fmi2Status::Warning => "fmi2Warning",
            Fmi2Status::Discard => "fmi2Discard",
            Fmi2Status::Error => "fmi2Error",
            Fmi2Status::Fatal => "fmi2Fatal",
            Fmi2Status::Pending => "fmi2Pending",
        }
    }
}

/// `fmi2Type` values (received as a plain `int`, since an out-of-range enum is undefined
/// behaviour in Rust).
pub const FMI2_MODEL_EXCHANGE: c_int = 0;
/// `fmi2CoSimulation`.
pub const FMI2_CO_SIMULATION: c_int = 1;

/// `fmi2StatusKind` values (received as a plain `int`).
pub const FMI2_DO_STEP_STATUS: c_int = 0;
/// `fmi2PendingStatus`.
pub const FMI2_PENDING_STATUS: c_int = 1;
/// `fmi2LastSuccessfulTime`.
pub const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
/// `fmi2Terminated`.
pub const FMI2_TERMINATED: c_int = 3;

/// `fmi2CallbackLogger`: `logger(env, instanceName, status, category, message, ...)`,
/// a printf-style variadic function.
pub type Fmi2CallbackLogger = unsafe extern "C" fn(
    Fmi2ComponentEnvironment,
    Fmi2String,
    Fmi2Status,
    Fmi2String,
    Fmi2String,
    ...
);
/// `fmi2CallbackAllocateMemory`.
pub type Fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory`.
pub type Fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
/// `fmi2StepFinished`.
pub type Fmi2StepFinished = unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status);

/// `fmi2CallbackFunctions`. Function pointers may be NULL (`None`).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct Fmi2CallbackFunctions {
    /// Message sink.
    pub logger: Option<Fmi2CallbackLogger>,
    /// `calloc`-like allocator (unused: the FMU allocates with Rust's allocator).
    pub allocate_memory: Option<Fmi2CallbackAllocateMemory>,
    /// `free`-like deallocator (unused).
    pub free_memory: Option<Fmi2CallbackFreeMemory>,
    /// Asynchronous step completion (unused: steps are synchronous).
    pub step_finished: Option<Fmi2StepFinished>,
    /// Passed back as the first argument of `logger`.
    pub component_environment: Fmi2ComponentEnvironment,
}

/// The Rust string behind a C string argument: `Err` with the reason for NULL or invalid
/// UTF-8.
///
/// # Safety
/// `s` is NULL or points to a NUL-terminated string that stays valid for `'a`.
pub unsafe fn str_arg<'a>(s: Fmi2String, what: &str) -> Result<&'a str, String> {
    if s.is_null() {
        return Err(format!("{what} is NULL"));
    }
    // SAFETY: non-null (checked above) and, by the caller's contract (FMI 2.0: strings are
    // NUL-terminated), a C string valid for `'a`.
    unsafe { CStr::from_ptr(s) }
        .to_str()
        .map_err(|e| format!("{what} is not valid UTF-8: {e}"))
}

/// A slice from a C array argument; a NULL pointer is accepted only for `n == 0`.
///
/// # Safety
/// `p` is NULL or points to `n` valid, initialised elements that stay valid for `'a`.
pub unsafe fn slice_arg<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(format!("{what} is NULL but {n} elements were announced"));
    }
    check_array(p, n, what)?;
    // SAFETY: non-null, aligned and at most isize::MAX bytes (checked above); `n` valid
    // elements by the caller's contract (FMI 2.0: an array argument holds its count).
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice from a C array argument; a NULL pointer is accepted only for `n == 0`.
///
/// # Safety
/// `p` is NULL or points to `n` writable elements, not aliased, valid for `'a`.
pub unsafe fn slice_mut_arg<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(format!("{what} is NULL but {n} elements were announced"));
    }
    check_array(p.cast_const(), n, what)?;
    // SAFETY: non-null, aligned and at most isize::MAX bytes (checked above); `n` writable,
    // unaliased elements by the caller's contract (FMI 2.0: an output array has its count).
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// The checks `std::slice::from_raw_parts` needs that can be made on a non-null pointer:
/// aligned for `T`, and `n` elements spanning at most `isize::MAX` bytes.
fn check_array<T>(p: *const T, n: usize, what: &str) -> Result<(), String> {
    if !p.is_aligned() {
        return Err(format!(
            "{what} is not aligned for its element type ({} bytes)",
            std::mem::align_of::<T>()
        ));
    }
    let fits = n
        .checked_mul(std::mem::size_of::<T>())
        .is_some_and(|bytes| bytes <= isize::MAX as usize);
    if !fits {
        return Err(format!(
            "{what}: {n} elements announced, more than memory can hold"
        ));
    }
    Ok(())
}
