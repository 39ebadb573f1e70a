//! The FMI 2.0 Co-Simulation interface: C types (`ffi`), the 34 exported functions
//! (`functions`), the instance with its state machine and logger (`instance`), FMU states
//! (`state`), panics caught at the C boundary (`panic`), resource URIs (`uri`) and the interface to the simulation (`model`), with its
//! two kinds of model file: the beam (`simulation`) and the PID controller (`controller`).
//!
//! The exported functions only translate between C and [`Instance`]; physics modules never
//! see C types.

pub mod controller;
pub mod ffi;
pub mod functions;
pub mod instance;
pub mod model;
pub mod panic;
pub mod simulation;
pub mod state;
pub mod uri;

pub use instance::{open, Func, Instance, LogSink, Logger, ModelSource, Opened, Phase};
pub use model::{Builder, CoSimModel, ModelKind};

/// The simulation builder the exported functions (and `beamfmu export`) use.
pub fn builder() -> Builder {
    simulation::build
}

/// The kind of the model file `source` (what the exported functions and `beamfmu export`
/// use): a controller if the file has a `[controller]` table, else a beam model.
pub fn kind_of(source: &ModelSource) -> Box<dyn ModelKind> {
    if crate::model::is_controller(&source.text) {
        Box::new(controller::ControllerKind)
    } else {
        Box::new(builder())
    }
}
