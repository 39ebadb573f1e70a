//! beamfmu: geometrically exact beams with cross-sections from the variational asymptotic
//! method (Wang 2015, Yu 2002), for FMI 2.0 and 3.0 Co-Simulation.
//!
//! Data flow: model file → section properties → beam model → solver → FMU instance. A
//! second kind of model file makes a controller FMU (`pid`) with the same FMI layer.
//!
//! # Example: the section of a rectangle
//!
//! A 0.3 × 2 steel rectangle meshed by 2 × 3 Q8: the Timoshenko stiffness has
//! `EA = E b h` and `EI₂ = E b h³/12` (Euler–Bernoulli, exact for Q8 on a rectangle).
//!
//! ```
//! use beamfmu::section::{analyze, generate, ElementKind, Material};
//!
//! let (e, b, h) = (2.1e11, 0.3, 2.0);
//! let steel = Material::isotropic("steel", e, 0.3, 7850.0).expect("valid material");
//! let mesh = generate::rectangle(b, h, 2, 3, ElementKind::Q8, 0);
//! let c = analyze(&mesh, &[steel]).expect("section analysis").properties().stiffness;
//! assert!((c[(0, 0)] / (e * b * h) - 1.0).abs() < 1e-12); // EA
//! assert!((c[(4, 4)] / (e * b * h.powi(3) / 12.0) - 1.0).abs() < 1e-12); // EI₂
//! ```

// Every unsafe block says why it is sound (the FMI rule or the check that guarantees its
// pointers and lengths).
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod beam;
pub mod codec;
pub mod cosim;
#[cfg(feature = "cli")]
pub mod export;
pub mod fmi2;
pub mod fmi3;
pub mod model;
pub mod models;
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
pub mod worker;

/// The kinds of model file the exported FMI functions serve: the one registration point
/// between the model-agnostic FMI layer and the models (a beam or a controller model file,
/// [`models::kind_of`]).
pub const MODEL_KINDS: cosim::KindOf = models::kind_of;
