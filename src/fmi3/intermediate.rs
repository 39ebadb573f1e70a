//! Intermediate Update Mode (FMI 3.0, Co-Simulation, "State: Intermediate Update Mode", the
//! `intermediateUpdate` callback): the importer's callback and what its calls see while
//! fmi3DoStep is inside it.
//!
//! fmi3DoStep calls the callback after every accepted internal step of the model
//! ([`crate::cosim::CoSimModel::advance_observed`]) with `intermediateUpdateTime` = that
//! step's time, `intermediateStepFinished` = true (only accepted steps are shown),
//! `intermediateVariableGetAllowed` = true, `intermediateVariableSetRequested` = false (the
//! inputs stay held over the communication step) and `canReturnEarly` = the importer's
//! `earlyReturnAllowed`. During the callback the instance is in Intermediate Update Mode:
//! fmi3GetFloat64 of outputs (all of them have `intermediateUpdate="true"`) gives the values
//! of that internal step, from an [`IntermediateView`] copied for it; every other call is
//! refused with fmi3Error and a logged reason ([`Func3::allowed`] in
//! [`Phase3::IntermediateUpdateMode`]), and never touches the stepping instance.
//!
//! An early return (`earlyReturnRequested`, allowed by `earlyReturnAllowed`) ends the step
//! at the internal step just shown, whatever `earlyReturnTime` in `[tc, tc + h)` (the
//! standard lets the FMU compute up to `earlyReturnTime`, it does not oblige it): that is an
//! accepted state the importer has seen, equal to a run with a communication point there
//! (bit for bit with fixed steps on the grid), and never a partial step that could still fail after the return was
//! promised. An importer that wants `earlyReturnTime` itself reaches it with one more
//! fmi3DoStep (with fixed steps a step shorter than `dt`, off the grid, as any such
//! communication point). A request with `earlyReturnTime` at or beyond the end of the step
//! does not shorten it; without `earlyReturnAllowed` a request is ignored.

#![allow(unsafe_code)] // the C ABI: the importer's callback

use super::ffi::{Fmi3Boolean, Fmi3Float64, Fmi3InstanceEnvironment};
use super::ffi::{Fmi3IntermediateUpdateCallback, Fmi3Status};
use super::instance::{Func3, Instance3, Phase3};
use super::layout::TIME_REFERENCE;
use super::log::Logger3;
use crate::variables::Role;
use std::collections::HashMap;
use std::ops::ControlFlow;
use std::rc::Rc;

/// The importer's `intermediateUpdate` callback with its `instanceEnvironment` and
/// `earlyReturnAllowed`, from fmi3InstantiateCoSimulation.
#[derive(Clone, Copy)]
pub struct Importer3 {
    /// The callback.
    pub callback: Fmi3IntermediateUpdateCallback,
    /// The importer's pointer, passed back to the callback.
    pub environment: Fmi3InstanceEnvironment,
    /// Whether the importer may ask for an early return (`canReturnEarly`).
    pub early_return_allowed: bool,
}

/// What the importer answered at an internal step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answer3 {
    /// `earlyReturnRequested`.
    pub early_return_requested: bool,
    /// `earlyReturnTime`.
    pub early_return_time: f64,
}

impl Importer3 {
    /// Calls the callback at internal time `t` (Intermediate Update Mode: the caller has set
    /// the view its calls see).
    pub fn call(&self, t: f64) -> Answer3 {
        let mut requested: Fmi3Boolean = false;
        let mut time: Fmi3Float64 = t;
        // SAFETY: FMI 3.0 (Intermediate Update Mode): the importer's callback, called with
        // its own instanceEnvironment and two writable output arguments that outlive the call.
        unsafe {
            (self.callback)(
                self.environment,
                t,
                false,
                true,
                true,
                self.early_return_allowed,
                &mut requested,
                &mut time,
            )
        };
        Answer3 {
            early_return_requested: requested,
            early_return_time: time,
        }
    }
}

/// Whether fmi3DoStep from `tc` by `h` ends at internal time `t` after `answer`: only with
/// `earlyReturnAllowed`, and only for an `earlyReturnTime` before the step's end (NaN counts
/// as "as soon as possible").
pub fn stops_early(answer: Answer3, allowed: bool, tc: f64, h: f64) -> ControlFlow<()> {
    let t = answer.early_return_time;
    let before_end = t.is_nan() || t < tc + h;
    if allowed && answer.early_return_requested && before_end {
        ControlFlow::Break(())
    } else {
        ControlFlow::Continue(())
    }
}

/// The outputs one can read in Intermediate Update Mode: value reference → output indices of
/// its elements (every output variable; `intermediateUpdate="true"` in
/// modelDescription.xml).
pub type Readable = HashMap<u32, Vec<usize>>;

impl Instance3 {
    /// The outputs readable in Intermediate Update Mode ([`Readable`]).
    pub fn intermediate_outputs(&self) -> Readable {
        self.layout
            .variables
            .iter()
            .filter_map(|v| {
                let outputs: Option<Vec<usize>> = v
                    .members
                    .iter()
                    .map(|&k| match self.table.variables[k].role {
                        Role::Output(i) => Some(i),
                        _ => None,
                    })
                    .collect();
                outputs.map(|o| (v.value_reference, o))
            })
            .collect()
    }

    /// A logger sharing this instance's sink and settings (for the view).
    pub fn logger_copy(&self) -> Logger3 {
        self.logger.clone()
    }
}

/// What the importer's calls see in Intermediate Update Mode: the internal step's time and
/// outputs, which outputs can be read, and the instance's logger.
pub struct IntermediateView {
    /// `intermediateUpdateTime`.
    pub time: f64,
    /// The outputs at that internal step.
    pub outputs: Vec<f64>,
    /// The readable outputs.
    pub readable: Rc<Readable>,
    /// The instance's logger.
    pub logger: Logger3,
}

impl IntermediateView {
    fn error(&self, func: Func3, message: &str) -> Fmi3Status {
        self.logger.log(
            Fmi3Status::Error,
            "logStatusError",
            &format!("{}: {message}", func.name()),
        );
        Fmi3Status::Error
    }

    /// `func` called from inside the callback: fmi3Error, as the state table says
    /// ([`Func3::allowed`]).
    pub fn refuse(&self, func: Func3) -> Fmi3Status {
        self.error(
            func,
            &format!(
                "illegal call sequence: not allowed in state {} (inside the \
                 intermediateUpdate callback at t = {})",
                Phase3::IntermediateUpdateMode.name(),
                self.time
            ),
        )
    }

    /// A call refused for its arguments.
    pub fn reject(&self, func: Func3, message: &str) -> Fmi3Status {
        if !func.allowed(Phase3::IntermediateUpdateMode) {
            return self.refuse(func);
        }
        self.error(func, message)
    }

    /// fmi3GetFloat64 in Intermediate Update Mode: outputs only, at the internal step.
    pub fn get_float64(&self, vrs: &[u32], values: &mut [f64]) -> Fmi3Status {
        let func = Func3::Get("fmi3GetFloat64");
        let mut elements = Vec::with_capacity(values.len());
        for &vr in vrs {
            match self.readable.get(&vr) {
                Some(outputs) => elements.extend(outputs.iter().copied()),
                None if vr == TIME_REFERENCE => {
                    return self.reject(
                        func,
                        "`time` is not an intermediate variable: the callback's \
                         intermediateUpdateTime is the time",
                    )
                }
                None => {
                    return self.reject(
                        func,
                        &format!(
                            "value reference {vr} is not an output (only outputs have \
                             intermediateUpdate=\"true\" and can be read in {})",
                            Phase3::IntermediateUpdateMode.name()
                        ),
                    )
                }
            }
        }
        if elements.len() != values.len() {
            return self.reject(
                func,
                &format!(
                    "nValues is {} but the {} value references have {} elements",
                    values.len(),
                    vrs.len(),
                    elements.len()
                ),
            );
        }
        for (out, &k) in values.iter_mut().zip(&elements) {
            *out = self.outputs[k];
        }
        Fmi3Status::Ok
    }

    /// A typed getter or setter of a type this FMU has no variables of.
    pub fn other_type(&self, func: Func3, kind: &str, nvr: usize) -> Fmi3Status {
        if !func.allowed(Phase3::IntermediateUpdateMode) {
            return self.refuse(func);
        }
        if nvr == 0 {
            return Fmi3Status::Ok;
        }
        self.error(
            func,
            &format!("this FMU has no {kind} variables (all are Float64)"),
        )
    }

    /// A panic while serving a call from inside the callback: fmi3Fatal for that call, with
    /// the message logged.
    pub fn panicked(&self, panic: &str) -> Fmi3Status {
        self.logger.log(
            Fmi3Status::Fatal,
            "logStatusFatal",
            &format!(
                "a call inside the intermediateUpdate callback: internal error (panic: {panic})"
            ),
        );
        Fmi3Status::Fatal
    }
}
