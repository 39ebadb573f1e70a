//! The FMI 3.0 Co-Simulation interface, exported by the same cdylib as FMI 2.0 and made
//! from the same model files: C types (`ffi`), the exported `fmi3*` functions
//! (`functions`), the instance with its state machine (`instance`), its variable access
//! and derivatives (`values`) and FMU states (`states`), Intermediate Update Mode and early
//! return (`intermediate`), the FMI 3.0 variables with arrays (`layout`) and the logger
//! (`log`).
//!
//! It uses the model side of the 2.0 layer through its public items only: the kinds of
//! model file ([`crate::MODEL_KINDS`], [`crate::cosim::ModelKind`],
//! [`crate::cosim::CoSimModel`]), the panic guard, the resource-URI decoder and the FMU-state
//! format.

pub mod ffi;
pub mod functions;
pub mod instance;
pub mod intermediate;
pub mod layout;
pub mod log;
pub mod states;
pub mod values;

pub use instance::{Fault3, Func3, Instance3, Phase3};
pub use layout::{Layout, Variable3, TIME_REFERENCE};
pub use log::{LogSink3, Logger3};
