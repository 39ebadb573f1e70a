//! The model file (docs/model-file.md): reading, checking and turning it into the
//! inputs of the analyses, with every error located by file, line and key.
//!
//! Stages, one module each:
//! - `schema`: serde structures of the file; unknown keys are errors;
//! - `locate`: key paths ↔ lines, from the spans of the parsed document;
//! - `validate`, `shape` (with `names` and `matrix`): each part checked on its own;
//! - `build`, `attach`: names resolved, section meshes generated or read
//!   (`mesh_file`), stations placed on the beam, giving a [`Model`] of the types in
//!   `parts`;
//! - `properties`: a section's properties, analysed or derived from given matrices.
//!
//! Key paths in errors count array entries from 1 in file order: `section[2].layers[1].n` is
//! `n` of the first layer of the second `[[section]]`.
//!
//! Extensions of the contract's file format accepted here:
//! - `[beam] twist = { s = [...], angle_deg = [...] }`: pretwist piecewise linear in arc
//!   length;
//! - `[[support]] name = "..."` (optional; reaction outputs need it), `axis = [x, y, z]` with
//!   `fix = "hinge"`, and dof lists from `u1, u2, u3, theta1, theta2, theta3` (inertial);
//! - `[[support]] motion = "input"` (named; `displacement`, `rotation` start values): the
//!   held dofs follow the FMU inputs `<name>.u[i]`, `<name>.theta[1..3]` (static analysis;
//!   [`Motion`]);
//! - `[[strain_point]] section = "..."` (default: the beam's section);
//! - sections `tube = { inner_radius, circumferential, layers = [...] }` (layers from the
//!   inner surface outwards), `circle = { radius, circumferential, radial, material }` and
//!   `box = { width, height, along_width, along_height, walls = [...] }` (`top`, `bottom`,
//!   `left`, `right` replace `walls` for one wall; layers from the hollow outwards), each
//!   with `element`;
//! - `[solver]` and `[beam]` are optional (the `section` command needs neither); `[solver]`
//!   defaults: `analysis = "dynamic"`, `integrator = "radau2"`, `tolerance = 1e-8`, no `dt`.
//!
//! - `[[distributed_load]]` (name, `from`/`to` stations defaulting to root/tip, `force` and
//!   `moment` per length, `follower`): FMU inputs `<name>.f[i]`, `<name>.m[i]`;
//! - `[beam] quadrature = "reduced" | "full"` (p or p + 1 Gauss points; default reduced);
//! - `[[rigid_body]]` (name, `at` a node, `mass`, `inertia` about the mass centre in the
//!   node's section frame as `[I1, I2, I3]` or 3×3, `offset` of the mass centre);
//! - `[[spring]]` (name, `at` a node, `stiffness` and `damping` of u1, u2, u3, θ1, θ2, θ3 to
//!   the ground, inertial components; `to` a second node for a spring between nodes;
//!   `stiffness`/`damping` as 6 diagonal values or a symmetric 6×6; `frame = { x1, x2 }` the
//!   spring frame, carried by the first node — [`crate::beam::spring`]);
//! - `[solver] gravity = [g1, g2, g3]` (m/s², inertial; acts on the beam and rigid bodies);
//! - `[[node]]` (name, `position`, optional `frame = { x1, x2 }`): joint nodes with six dofs
//!   off the beam (a model may have nodes and no `[beam]`); every `at` (and `to`) may name
//!   one as `{ node = "name" }`, except distributed loads and strain points;
//! - `[[revolute]]` (name, `at` a node, `axis`): rotations about the axes normal to `axis`
//!   held; about it free, driven at `speed` (rad/s), or by the FMU input `<name>.torque`
//!   (start value `torque`), either scaled by `time`;
//! - `time = { sine = { frequency, amplitude, phase_deg, offset } | table = { t, value },
//!   from, until }` on loads, distributed loads and revolutes: a dimensionless factor
//!   ([`crate::time_law`]), zero outside (from, until]; the inputs are its amplitude;
//! - `[initial]` (`static_equilibrium`, `velocity`, `spin = { axis, rate, point }`): initial
//!   conditions of a dynamic analysis (default: at rest in the reference configuration);
//! - `[solver] adaptive = true` (error-controlled Radau steps; `tolerance` relative, `atol`
//!   absolute, default `tolerance`; optional `dt` as the first step, `dt_min`, `dt_max`;
//!   `atol`, `dt_min`, `dt_max` only with `adaptive`);
//! - `[solver] damping = { stiffness = β, mass = α }` (Rayleigh damping, β, α ≥ 0; see
//!   `crate::beam::element::Damping`).
//!
//! A second kind of model file describes a controller FMU: `[model]` and `[controller]`
//! (`controller`, [`parse_controller`]).

mod attach;
mod build;
mod controller;
mod error;
mod joints;
mod locate;
mod matrix;
mod mesh_file;
mod names;
mod parts;
mod properties;
mod schema;
mod shape;
mod validate;
pub use validate::{DEFAULT_MAX_STEPS, MAX_STEPS_LIMIT};

pub use controller::{is_controller, parse_controller, Controller};
pub use error::ModelError;
pub use parts::{
    Analysis, Beam, DistributedLoad, Dof, ErrorNorm, Fixity, Initial, Integrator, Load, Motion,
    Node, RayleighDamping, ReferenceLine, Revolute, RevoluteDrive, RigidBody, Section,
    SectionSource, Sensor, Solver, Spin, Spring, Station, StrainPoint, Support, Twist,
};
pub use properties::from_matrices;

use crate::section::Material;
use error::Fault;
use locate::Locator;
use std::path::Path;

/// A checked model: everything the analyses need, in file order.
#[derive(Clone, Debug)]
pub struct Model {
    /// `[model].name`, a C identifier (the FMU's modelIdentifier).
    pub name: String,
    /// `[model].description`.
    pub description: String,
    /// The `[[material]]`s.
    pub materials: Vec<Material>,
    /// The `[[section]]`s.
    pub sections: Vec<Section>,
    /// The `[beam]`, if the file has one.
    pub beam: Option<Beam>,
    /// The `[[node]]`s (joint nodes off the beam).
    pub nodes: Vec<Node>,
    /// The `[[support]]`s.
    pub supports: Vec<Support>,
    /// The `[[load]]`s.
    pub loads: Vec<Load>,
    /// The `[[distributed_load]]`s.
    pub distributed_loads: Vec<DistributedLoad>,
    /// The `[[rigid_body]]`s.
    pub rigid_bodies: Vec<RigidBody>,
    /// The `[[spring]]`s.
    pub springs: Vec<Spring>,
    /// The `[[revolute]]`s.
    pub revolutes: Vec<Revolute>,
    /// The `[[sensor]]`s.
    pub sensors: Vec<Sensor>,
    /// The `[[strain_point]]`s.
    pub strain_points: Vec<StrainPoint>,
    /// `[energy] name`: the prefix of the energy outputs, if any.
    pub energy: Option<String>,
    /// `[solver]`, with defaults.
    pub solver: Solver,
    /// `[initial]`, with defaults (at rest).
    pub initial: Initial,
    /// Lines of the file's keys, for [`Model::error`].
    locator: Locator,
}

impl Model {
    /// The section called `name`, with its index.
    pub fn section(&self, name: &str) -> Option<(usize, &Section)> {
        self.sections
            .iter()
            .enumerate()
            .find(|(_, s)| s.name == name)
    }

    /// An error about `key` (a key path such as `section[2]`), located in the model file;
    /// for the problems later stages find (a section analysis that fails, say).
    pub fn error(&self, key: &str, message: impl Into<String>) -> ModelError {
        self.locator.error(Fault::new(key, message))
    }
}

/// Reads and checks the model file at `path`; relative paths in it (meshes) start at its
/// directory.
pub fn load(path: &Path) -> Result<Model, ModelError> {
    let file_name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ModelError {
        file: file_name.clone(),
        line: None,
        key: "(file)".to_string(),
        message: format!("cannot read the model file: {e}"),
    })?;
    let base_dir = path.parent().unwrap_or(Path::new("."));
    parse(&text, &file_name, base_dir)
}

/// Checks the model file text `text`; errors name `file_name`, relative paths start at
/// `base_dir`.
pub fn parse(text: &str, file_name: &str, base_dir: &Path) -> Result<Model, ModelError> {
    let (file, locator) = read::<schema::ModelFile>(text, file_name)?;
    build::build(&file, base_dir, locator.clone()).map_err(|fault| locator.error(fault))
}

/// The schema `T` of the file text `text` with the locator of its keys: syntax errors, type
/// errors and non-finite numbers located by line and key.
fn read<T: serde::de::DeserializeOwned>(
    text: &str,
    file_name: &str,
) -> Result<(T, Locator), ModelError> {
    let (document, syntax_errors) = toml::de::DeTable::parse_recoverable(text);
    let locator = Locator::new(file_name, text, &document);
    if let Some(error) = syntax_errors.first() {
        return Err(locator.toml_error(error));
    }
    let file = T::deserialize(toml::de::Deserializer::from(document))
        .map_err(|e| locator.toml_error(&e))?;
    if let Some(fault) = locator.non_finite() {
        return Err(locator.error(fault));
    }
    Ok((file, locator))
}
