//! Partial derivatives: fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative.
//! Safety: see the module documentation of `fmi3::functions`.

#![allow(unsafe_code)] // the C ABI: raw pointers from the importer
#![allow(non_snake_case)]

use super::*;

/// The arrays of fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative, checked.
///
/// # Safety
/// As the two functions.
#[allow(clippy::too_many_arguments)]
unsafe fn derivative(
    instance: Fmi3Instance,
    func: &'static str,
    unknowns: *const Fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const Fmi3ValueReference,
    n_knowns: usize,
    seed: *const Fmi3Float64,
    n_seed: usize,
    sensitivity: *mut Fmi3Float64,
    n_sensitivity: usize,
) -> Fmi3Status {
    with_instance(instance, Func3::Derivative(func), |i| {
        let f = Func3::Derivative(func);
        // SAFETY: FMI 3.0 §2.2.11: `unknowns` holds `nUnknowns` values (NULL, alignment, size
        // checked).
        let unknowns = arg!(i, f, unsafe { slice_arg(unknowns, n_unknowns, "unknowns") });
        // SAFETY: FMI 3.0 §2.2.11: `knowns` holds `nKnowns` values (checked likewise).
        let knowns = arg!(i, f, unsafe { slice_arg(knowns, n_knowns, "knowns") });
        // SAFETY: FMI 3.0 §2.2.11: `seed` holds `nSeed` values (checked likewise).
        let seed = arg!(i, f, unsafe { slice_arg(seed, n_seed, "seed") });
        // SAFETY: FMI 3.0 §2.2.11: `sensitivity` has room for `nSensitivity` values (checked
        // likewise).
        let sensitivity = arg!(i, f, unsafe {
            slice_mut_arg(sensitivity, n_sensitivity, "sensitivity")
        });
        if func == "fmi3GetAdjointDerivative" {
            i.adjoint_derivative(unknowns, knowns, seed, sensitivity)
        } else {
            i.directional_derivative(unknowns, knowns, seed, sensitivity)
        }
    })
}

/// `fmi3GetDirectionalDerivative`: `sensitivity = J · seed`, J = ∂unknowns/∂knowns
/// (outputs and inputs).
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: Fmi3Instance,
    unknowns: *const Fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const Fmi3ValueReference,
    nKnowns: usize,
    seed: *const Fmi3Float64,
    nSeed: usize,
    sensitivity: *mut Fmi3Float64,
    nSensitivity: usize,
) -> Fmi3Status {
    // SAFETY: the caller's arguments passed on unchanged (see the module documentation).
    unsafe {
        derivative(
            instance,
            "fmi3GetDirectionalDerivative",
            unknowns,
            nUnknowns,
            knowns,
            nKnowns,
            seed,
            nSeed,
            sensitivity,
            nSensitivity,
        )
    }
}

/// `fmi3GetAdjointDerivative`: `sensitivity = seedᵀ · J`, J = ∂unknowns/∂knowns.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: Fmi3Instance,
    unknowns: *const Fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const Fmi3ValueReference,
    nKnowns: usize,
    seed: *const Fmi3Float64,
    nSeed: usize,
    sensitivity: *mut Fmi3Float64,
    nSensitivity: usize,
) -> Fmi3Status {
    // SAFETY: the caller's arguments passed on unchanged (see the module documentation).
    unsafe {
        derivative(
            instance,
            "fmi3GetAdjointDerivative",
            unknowns,
            nUnknowns,
            knowns,
            nKnowns,
            seed,
            nSeed,
            sensitivity,
            nSensitivity,
        )
    }
}
