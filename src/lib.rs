//! beamfmu: geometrically exact beams with cross-sections from the variational asymptotic
//! method (Wang 2015, Yu 2002), for FMI 2.0 Co-Simulation.
//!
//! Data flow: model file → section properties → beam model → solver → FMU instance. A
//! second kind of model file makes a controller FMU (`pid`) with the same FMI layer.

pub mod beam;
#[cfg(feature = "cli")]
pub mod export;
pub mod fmi2;
pub mod model;
pub mod modes;
pub mod pid;
pub mod progress;
pub mod radau;
pub mod rotation;
pub mod section;
pub mod simulation;
pub mod statics;
pub mod time_law;
pub mod units;
pub mod variables;
#[cfg(feature = "cli")]
pub mod viz;
