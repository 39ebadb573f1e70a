//! Stepping: fmi3EnterInitializationMode, fmi3ExitInitializationMode, fmi3DoStep and
//! fmi3Terminate. Safety: see the module documentation of `fmi3::functions`.

#![allow(unsafe_code)] // the C ABI: raw pointers from the importer
#![allow(non_snake_case)]

use super::*;
use crate::fmi3::intermediate::stops_early;
use std::rc::Rc;

/// `fmi3EnterInitializationMode`: the experiment's tolerance (not used), start and stop
/// time.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: Fmi3Instance,
    toleranceDefined: Fmi3Boolean,
    tolerance: Fmi3Float64,
    startTime: Fmi3Float64,
    stopTimeDefined: Fmi3Boolean,
    stopTime: Fmi3Float64,
) -> Fmi3Status {
    with_instance(instance, Func3::EnterInitializationMode, |i| {
        i.enter_initialization_mode(
            toleranceDefined.then_some(tolerance),
            startTime,
            stopTimeDefined.then_some(stopTime),
        )
    })
}

/// `fmi3ExitInitializationMode`: Step Mode.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: Fmi3Instance) -> Fmi3Status {
    with_instance(instance, Func3::ExitInitializationMode, |i| {
        i.exit_initialization_mode()
    })
}

/// `fmi3Terminate`.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: Fmi3Instance) -> Fmi3Status {
    with_instance(instance, Func3::Terminate, |i| i.terminate())
}

/// `fmi3DoStep`; with the importer's `intermediateUpdate` callback, the callback after
/// every internal step in Intermediate Update Mode and an early return where it asks for
/// one (`fmi3::intermediate`). Writes `eventHandlingNeeded` and `terminateSimulation`
/// (false), `earlyReturn` and `lastSuccessfulTime` where the pointers are not NULL.
///
/// # Safety
/// See the module documentation.
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: Fmi3Instance,
    currentCommunicationPoint: Fmi3Float64,
    communicationStepSize: Fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: Fmi3Boolean,
    eventHandlingNeeded: *mut Fmi3Boolean,
    terminateSimulation: *mut Fmi3Boolean,
    earlyReturn: *mut Fmi3Boolean,
    lastSuccessfulTime: *mut Fmi3Float64,
) -> Fmi3Status {
    let (tc, h) = (currentCommunicationPoint, communicationStepSize);
    with_instance_or_view(
        instance,
        |v| v.refuse(Func3::DoStep),
        |i, handle| {
            let mut last = i.time();
            let mut early = false;
            let status = match handle.importer {
                None => i.do_step(tc, h, &mut last),
                Some(importer) => {
                    let readable = Rc::new(i.intermediate_outputs());
                    let logger = i.logger_copy();
                    let mut observe = |t: f64, outputs: &[f64]| {
                        *handle.view.borrow_mut() = Some(IntermediateView {
                            time: t,
                            outputs: outputs.to_vec(),
                            readable: Rc::clone(&readable),
                            logger: logger.clone(),
                        });
                        let answer = importer.call(t);
                        *handle.view.borrow_mut() = None;
                        stops_early(answer, importer.early_return_allowed, tc, h)
                    };
                    i.do_step_observed(tc, h, &mut last, &mut early, &mut observe)
                }
            };
            for (flag, value) in [
                (eventHandlingNeeded, false),
                (terminateSimulation, false),
                (earlyReturn, early),
            ] {
                if !flag.is_null() {
                    // SAFETY: non-null; FMI 3.0 §4.2.1: a writable fmi3Boolean output argument.
                    unsafe { *flag = value };
                }
            }
            if !lastSuccessfulTime.is_null() {
                // SAFETY: non-null; FMI 3.0 §4.2.1: a writable fmi3Float64 output argument.
                unsafe { *lastSuccessfulTime = last };
            }
            status
        },
    )
}
