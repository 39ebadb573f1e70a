//! Get and set of variables of all types: Float64 for real, the other types (which this
//! FMU has none of) refused with fmi3Error. Safety: see the module documentation of
//! `fmi3::functions`.

#![allow(unsafe_code)] // the C ABI: raw pointers from the importer
#![allow(non_snake_case)]

use super::*;

/// `fmi3GetFloat64`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    values: *mut Fmi3Float64,
    nValues: usize,
) -> Fmi3Status {
    let f = Func3::Get("fmi3GetFloat64");
    with_instance_or_view(
        instance,
        |view| {
            // SAFETY: as below.
            let vr = unsafe { slice_arg(valueReferences, nValueReferences, "valueReferences") };
            // SAFETY: as below.
            let out = unsafe { slice_mut_arg(values, nValues, "values") };
            match (vr, out) {
                (Ok(vr), Ok(out)) => view.get_float64(vr, out),
                (Err(m), _) | (_, Err(m)) => view.reject(f, &m),
            }
        },
        |i, _| {
            // SAFETY: FMI 3.0 §2.2.6.2: `valueReferences` holds `nValueReferences` values
            // (NULL, alignment, size checked).
            let vr = arg!(i, f, unsafe {
                slice_arg(valueReferences, nValueReferences, "valueReferences")
            });
            // SAFETY: FMI 3.0 §2.2.6.2: `values` has room for `nValues` values (NULL,
            // alignment, size checked).
            let values = arg!(i, f, unsafe { slice_mut_arg(values, nValues, "values") });
            i.get_float64(vr, values)
        },
    )
}

/// `fmi3SetFloat64`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: Fmi3Instance,
    valueReferences: *const Fmi3ValueReference,
    nValueReferences: usize,
    values: *const Fmi3Float64,
    nValues: usize,
) -> Fmi3Status {
    with_instance(instance, Func3::Set("fmi3SetFloat64"), |i| {
        let f = Func3::Set("fmi3SetFloat64");
        // SAFETY: FMI 3.0 §2.2.6.2: `valueReferences` holds `nValueReferences` values (NULL,
        // alignment, size checked).
        let vr = arg!(i, f, unsafe {
            slice_arg(valueReferences, nValueReferences, "valueReferences")
        });
        // SAFETY: FMI 3.0 §2.2.6.2: `values` holds `nValues` values (NULL, alignment, size
        // checked).
        let values = arg!(i, f, unsafe { slice_arg(values, nValues, "values") });
        i.set_float64(vr, values)
    })
}

/// Typed getters and setters of types this FMU has no variables of: the state machine's
/// check, then fmi3Error for any value reference (fmi3OK for none). The arrays are never
/// read or written.
macro_rules! other_type {
    ($(#[$doc:meta])* $name:ident, $func:ident, $kind:literal, $($arg:ident: $ty:ty),*) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// See the module documentation.
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: Fmi3Instance,
            _valueReferences: *const Fmi3ValueReference,
            nValueReferences: usize,
            $($arg: $ty),*
        ) -> Fmi3Status {
            let f = Func3::$func(stringify!($name));
            with_instance_or_view(
                instance,
                |view| view.other_type(f, $kind, nValueReferences),
                |i, _| i.other_type(f, $kind, nValueReferences),
            )
        }
    };
}

other_type!(/// `fmi3GetFloat32`: no Float32 variables.
    fmi3GetFloat32, Get, "Float32", _values: *mut f32, _nValues: usize);
other_type!(/// `fmi3GetInt8`: no Int8 variables.
    fmi3GetInt8, Get, "Int8", _values: *mut i8, _nValues: usize);
other_type!(/// `fmi3GetUInt8`: no UInt8 variables.
    fmi3GetUInt8, Get, "UInt8", _values: *mut u8, _nValues: usize);
other_type!(/// `fmi3GetInt16`: no Int16 variables.
    fmi3GetInt16, Get, "Int16", _values: *mut i16, _nValues: usize);
other_type!(/// `fmi3GetUInt16`: no UInt16 variables.
    fmi3GetUInt16, Get, "UInt16", _values: *mut u16, _nValues: usize);
other_type!(/// `fmi3GetInt32`: no Int32 variables.
    fmi3GetInt32, Get, "Int32", _values: *mut i32, _nValues: usize);
other_type!(/// `fmi3GetUInt32`: no UInt32 variables.
    fmi3GetUInt32, Get, "UInt32", _values: *mut u32, _nValues: usize);
other_type!(/// `fmi3GetInt64`: no Int64 variables.
    fmi3GetInt64, Get, "Int64", _values: *mut i64, _nValues: usize);
other_type!(/// `fmi3GetUInt64`: no UInt64 variables.
    fmi3GetUInt64, Get, "UInt64", _values: *mut u64, _nValues: usize);
other_type!(/// `fmi3GetBoolean`: no Boolean variables.
    fmi3GetBoolean, Get, "Boolean", _values: *mut Fmi3Boolean, _nValues: usize);
other_type!(/// `fmi3GetString`: no String variables.
    fmi3GetString, Get, "String", _values: *mut Fmi3String, _nValues: usize);
other_type!(/// `fmi3GetBinary`: no Binary variables.
    fmi3GetBinary, Get, "Binary", _valueSizes: *mut usize, _values: *mut Unused, _nValues: usize);
other_type!(/// `fmi3GetClock`: no Clock variables.
    fmi3GetClock, Get, "Clock", _values: *mut Fmi3Boolean);
other_type!(/// `fmi3SetFloat32`: no Float32 variables.
    fmi3SetFloat32, Set, "Float32", _values: *const f32, _nValues: usize);
other_type!(/// `fmi3SetInt8`: no Int8 variables.
    fmi3SetInt8, Set, "Int8", _values: *const i8, _nValues: usize);
other_type!(/// `fmi3SetUInt8`: no UInt8 variables.
    fmi3SetUInt8, Set, "UInt8", _values: *const u8, _nValues: usize);
other_type!(/// `fmi3SetInt16`: no Int16 variables.
    fmi3SetInt16, Set, "Int16", _values: *const i16, _nValues: usize);
other_type!(/// `fmi3SetUInt16`: no UInt16 variables.
    fmi3SetUInt16, Set, "UInt16", _values: *const u16, _nValues: usize);
other_type!(/// `fmi3SetInt32`: no Int32 variables.
    fmi3SetInt32, Set, "Int32", _values: *const i32, _nValues: usize);
other_type!(/// `fmi3SetUInt32`: no UInt32 variables.
    fmi3SetUInt32, Set, "UInt32", _values: *const u32, _nValues: usize);
other_type!(/// `fmi3SetInt64`: no Int64 variables.
    fmi3SetInt64, Set, "Int64", _values: *const i64, _nValues: usize);
other_type!(/// `fmi3SetUInt64`: no UInt64 variables.
    fmi3SetUInt64, Set, "UInt64", _values: *const u64, _nValues: usize);
other_type!(/// `fmi3SetBoolean`: no Boolean variables.
    fmi3SetBoolean, Set, "Boolean", _values: *const Fmi3Boolean, _nValues: usize);
other_type!(/// `fmi3SetString`: no String variables.
    fmi3SetString, Set, "String", _values: *const Fmi3String, _nValues: usize);
other_type!(/// `fmi3SetBinary`: no Binary variables.
    fmi3SetBinary, Set, "Binary", _valueSizes: *const usize, _values: *const Unused, _nValues: usize);
other_type!(/// `fmi3SetClock`: no Clock variables.
    fmi3SetClock, Set, "Clock", _values: *const Fmi3Boolean);
