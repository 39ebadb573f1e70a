//! The co-simulation interface between the models and the FMI layers, free of any FMI
//! version: what a simulation offers a co-simulation master ([`CoSimModel`]), how a kind of
//! model file opens and rebuilds one ([`ModelKind`]), and the model file an instance reads
//! ([`ModelSource`]), and the store of saved FMU states ([`StateStore`]). The models implement it (`crate::models`); an FMI layer (`crate::fmi2`)
//! drives it and names no model.

pub mod model;
pub mod source;
pub mod states;

pub use model::{CoSimModel, ModelKind, StepObserver};
pub use source::{ModelSource, RESOURCE_MODEL_FILE};
pub use states::StateStore;

/// Picks the kind of a model file from its text: the registration point through which the
/// exported FMI functions learn the models they serve ([`crate::MODEL_KINDS`]).
pub type KindOf = fn(&ModelSource) -> Box<dyn ModelKind>;
