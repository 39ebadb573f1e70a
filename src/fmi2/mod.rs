//! The FMI 2.0 Co-Simulation interface: C types (`ffi`), the 34 exported functions
//! (`functions`), the instance with its state machine and logger (`instance`), FMU states
//! (`state`), resource URIs (`uri`) and the interface to the simulation (`model`).
//!
//! The exported functions only translate between C and [`Instance`]; physics modules never
//! see C types.

pub mod ffi;
pub mod functions;
pub mod instance;
pub mod model;
pub mod simulation;
pub mod state;
pub mod uri;

pub use instance::{open, Func, Instance, LogSink, Logger, ModelSource, Opened, Phase};
pub use model::{Builder, CoSimModel};

/// The simulation builder the exported functions (and `beamfmu export`) use.
pub fn builder() -> Builder {
    simulation::build
}
