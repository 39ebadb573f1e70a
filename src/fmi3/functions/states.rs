//! FMU states: fmi3GetFMUState, fmi3SetFMUState, fmi3FreeFMUState and their
//! serialization. Handles are integers, never pointers. Safety: see the module
//! documentation of `fmi3::functions`.

#![allow(unsafe_code)] // the C ABI: raw pointers from the importer
#![allow(non_snake_case)]

use super::*;

fn handle(state: Fmi3FmuState) -> u64 {
    state as usize as u64
}

fn to_state(id: u64) -> Fmi3FmuState {
    id as usize as Fmi3FmuState
}

/// `fmi3GetFMUState`: `*FMUState` NULL makes a new state, else that state is overwritten.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: Fmi3Instance,
    FMUState: *mut Fmi3FmuState,
) -> Fmi3Status {
    with_instance(instance, Func3::FmuState("fmi3GetFMUState"), |i| {
        if FMUState.is_null() {
            return reject(
                i,
                Func3::FmuState("fmi3GetFMUState"),
                "FMUState is NULL".into(),
            );
        }
        // SAFETY: non-null (checked above); FMI 3.0 §2.2.7: a writable fmi3FMUState slot.
        let slot = unsafe { &mut *FMUState };
        let mut id = handle(*slot);
        let status = i.get_fmu_state(&mut id);
        if status == Fmi3Status::Ok {
            *slot = to_state(id);
        }
        status
    })
}

/// `fmi3SetFMUState`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: Fmi3Instance,
    FMUState: Fmi3FmuState,
) -> Fmi3Status {
    with_instance(instance, Func3::FmuState("fmi3SetFMUState"), |i| {
        i.set_fmu_state(handle(FMUState))
    })
}

/// `fmi3FreeFMUState`: frees `*FMUState` and sets it to NULL; NULL is ignored.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: Fmi3Instance,
    FMUState: *mut Fmi3FmuState,
) -> Fmi3Status {
    with_instance(instance, Func3::FmuState("fmi3FreeFMUState"), |i| {
        if FMUState.is_null() {
            return reject(
                i,
                Func3::FmuState("fmi3FreeFMUState"),
                "FMUState is NULL".into(),
            );
        }
        // SAFETY: non-null (checked above); FMI 3.0 §2.2.7: a writable fmi3FMUState slot.
        let slot = unsafe { &mut *FMUState };
        if slot.is_null() {
            return Fmi3Status::Ok;
        }
        let status = i.free_fmu_state(handle(*slot));
        if status == Fmi3Status::Ok {
            *slot = std::ptr::null_mut();
        }
        status
    })
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: Fmi3Instance,
    FMUState: Fmi3FmuState,
    size: *mut usize,
) -> Fmi3Status {
    with_instance(
        instance,
        Func3::FmuState("fmi3SerializedFMUStateSize"),
        |i| {
            if size.is_null() {
                let f = Func3::FmuState("fmi3SerializedFMUStateSize");
                return reject(i, f, "size is NULL".into());
            }
            let mut n = 0;
            let status = i.serialized_size(handle(FMUState), &mut n);
            // SAFETY: non-null (checked above); FMI 3.0 §2.2.7: `size` is a writable size_t.
            unsafe { *size = n };
            status
        },
    )
}

/// `fmi3SerializeFMUState`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: Fmi3Instance,
    FMUState: Fmi3FmuState,
    serializedState: *mut Fmi3Byte,
    size: usize,
) -> Fmi3Status {
    with_instance(instance, Func3::FmuState("fmi3SerializeFMUState"), |i| {
        let f = Func3::FmuState("fmi3SerializeFMUState");
        // SAFETY: FMI 3.0 §2.2.7: `serializedState` has room for `size` bytes (NULL and size
        // checked).
        let out = arg!(i, f, unsafe {
            slice_mut_arg(serializedState, size, "serializedState")
        });
        i.serialize(handle(FMUState), out)
    })
}

/// `fmi3DeserializeFMUState`: checks the bytes and makes a new state of them.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: Fmi3Instance,
    serializedState: *const Fmi3Byte,
    size: usize,
    FMUState: *mut Fmi3FmuState,
) -> Fmi3Status {
    with_instance(instance, Func3::FmuState("fmi3DeserializeFMUState"), |i| {
        let f = Func3::FmuState("fmi3DeserializeFMUState");
        // SAFETY: FMI 3.0 §2.2.7: `serializedState` holds `size` bytes (NULL and size checked).
        let bytes = arg!(i, f, unsafe {
            slice_arg(serializedState, size, "serializedState")
        });
        if FMUState.is_null() {
            return reject(i, f, "FMUState is NULL".into());
        }
        let mut id = 0;
        let status = i.deserialize(bytes, &mut id);
        if status == Fmi3Status::Ok {
            // SAFETY: non-null (checked above); FMI 3.0 §2.2.7: a writable fmi3FMUState slot.
            unsafe { *FMUState = to_state(id) };
        }
        status
    })
}
