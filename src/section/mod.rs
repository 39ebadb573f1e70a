//! Cross-section analysis: materials, 2D meshes, and the variational asymptotic method
//! (Wang 2015 §2.3, Yu 2002) giving the Timoshenko stiffness C*, the sectional mass M* and
//! the recovery of 3D warping and strain. No beam, no FFI.

pub mod element;
pub mod generate;
pub mod gmsh;
pub mod material;
pub mod mesh;
pub mod shape;

pub use material::{Material, MaterialError};
pub use mesh::{Element, Mesh, MeshError};
pub use shape::ElementKind;
pub mod operators;
pub mod ordering;
mod pattern;
pub mod recovery;
pub mod skyline;
pub mod supernodal;
mod sweep;
pub mod vam;
pub mod warping;

pub use recovery::RecoveryPoint;
pub use vam::{analyze, SectionAnalysis, SectionError, SectionProperties};
