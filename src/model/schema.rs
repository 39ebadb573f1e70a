//! The model file as written: serde structures for every table of docs/model-file.md, with
//! unknown keys rejected (`deny_unknown_fields`) so that typos are caught. Values are checked by
//! [`validate`](super::validate) and turned into the analysis inputs by [`build`](super::build).

use super::parts::{Analysis, Dof, ErrorNorm, Integrator};
use serde::Deserialize;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ModelFile {
    /// `[model]`.
    pub model: ModelInfo,
    /// `[[material]]`.
    #[serde(default)]
    pub material: Vec<MaterialEntry>,
    /// `[[section]]`.
    #[serde(default)]
    pub section: Vec<SectionEntry>,
    /// `[beam]`; the `section` command does not need it.
    pub beam: Option<BeamEntry>,
    /// `[[support]]`.
    #[serde(default)]
    pub support: Vec<SupportEntry>,
    /// `[[load]]`.
    #[serde(default)]
    pub load: Vec<LoadEntry>,
    /// `[[distributed_load]]`.
    #[serde(default)]
    pub distributed_load: Vec<DistributedLoadEntry>,
    /// `[[rigid_body]]`.
    #[serde(default)]
    pub rigid_body: Vec<RigidBodyEntry>,
    /// `[[spring]]`.
    #[serde(default)]
    pub spring: Vec<SpringEntry>,
    /// `[[node]]`: joint nodes off the beam.
    #[serde(default)]
    pub node: Vec<NodeEntry>,
    /// `[[revolute]]`.
    #[serde(default)]
    pub revolute: Vec<RevoluteEntry>,
    /// `[initial]`.
    pub initial: Option<InitialEntry>,
    /// `[[sensor]]`.
    #[serde(default)]
    pub sensor: Vec<SensorEntry>,
    /// `[[strain_point]]`.
    #[serde(default)]
    pub strain_point: Vec<StrainPointEntry>,
    /// `[solver]`.
    #[serde(default)]
    pub solver: SolverEntry,
    /// `[energy]`: the energy outputs.
    pub energy: Option<EnergyEntry>,
}

/// `[energy]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EnergyEntry {
    /// Name: the FMU outputs `<name>.kinetic_energy`, `<name>.strain_energy`.
    pub name: String,
}

/// `[model]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ModelInfo {
    /// The FMU's modelIdentifier: a C identifier.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
}

/// `[[material]]`: isotropic when `E` and `nu` are numbers, orthotropic when they (and `G`)
/// are arrays of 3.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MaterialEntry {
    /// Name, referred to by layers, rectangles and Gmsh physical groups.
    pub name: String,
    /// `E` or `[E1, E2, E3]` (Pa).
    #[serde(rename = "E")]
    pub e: Constants,
    /// `[G23, G13, G12]` (Pa), orthotropic only.
    #[serde(rename = "G")]
    pub g: Option<[f64; 3]>,
    /// `nu` or `[nu23, nu13, nu12]`.
    pub nu: Constants,
    /// Density (kg/m³).
    pub rho: f64,
}

/// One number (isotropic) or three (orthotropic).
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "a number (isotropic) or an array of 3 numbers (orthotropic)"
)]
pub(crate) enum Constants {
    /// Isotropic.
    One(f64),
    /// Orthotropic, material axes 1, 2, 3 (for `G` and `nu`: 23, 13, 12).
    Three([f64; 3]),
}

/// `[[section]]`: exactly one of `rectangle`, `tube`, `circle`, `box`, `mesh`,
/// `stiffness` + `mass`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SectionEntry {
    /// Name, referred to by `[beam]` and strain points.
    pub name: String,
    /// Element family for generated meshes (default Q8).
    pub element: Option<ElementName>,
    /// A generated rectangle: layered (`width`, `nx` with `layers`) or homogeneous
    /// (`width`, `height`, `nx`, `ny`, `material`).
    pub rectangle: Option<RectangleEntry>,
    /// Layers of a layered rectangle, bottom (−x3) to top (+x3).
    pub layers: Option<Vec<LayerEntry>>,
    /// A generated circular tube.
    pub tube: Option<TubeEntry>,
    /// A generated solid circle.
    pub circle: Option<CircleEntry>,
    /// A generated thin-walled rectangular box.
    #[serde(rename = "box")]
    pub boxed: Option<BoxEntry>,
    /// A Gmsh `.msh` file, relative to the model file.
    pub mesh: Option<String>,
    /// Timoshenko stiffness 6×6, given directly (row by row).
    pub stiffness: Option<[[f64; 6]; 6]>,
    /// Sectional mass 6×6, given directly with `stiffness`.
    pub mass: Option<[[f64; 6]; 6]>,
}

/// Element names of the model file.
#[derive(Clone, Copy, Debug, Deserialize)]
pub(crate) enum ElementName {
    /// 4-node quadrilateral.
    Q4,
    /// 8-node quadrilateral.
    Q8,
    /// 3-node triangle.
    T3,
    /// 6-node triangle.
    T6,
}

/// `rectangle = {...}`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RectangleEntry {
    /// Extent along x2 (m).
    pub width: f64,
    /// Elements along x2.
    pub nx: usize,
    /// Extent along x3 (m), homogeneous rectangles only.
    pub height: Option<f64>,
    /// Elements along x3, homogeneous rectangles only.
    pub ny: Option<usize>,
    /// Material, homogeneous rectangles only.
    pub material: Option<String>,
}

/// `tube = { inner_radius, circumferential, layers = [...] }`: layers from the inner surface
/// outwards.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TubeEntry {
    /// Inner radius (m).
    pub inner_radius: f64,
    /// Elements around.
    pub circumferential: usize,
    /// The wall's layers, inner surface first.
    pub layers: Vec<LayerEntry>,
}

/// `circle = { radius, circumferential, radial, material }`: a homogeneous solid disk.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CircleEntry {
    /// Radius (m).
    pub radius: f64,
    /// Elements around (rounded up to a multiple of 4).
    pub circumferential: usize,
    /// Elements across the ring around the square core.
    pub radial: usize,
    /// Material name.
    pub material: String,
}

/// `box = { width, height, along_width, along_height, walls = [...] }`, where `top`,
/// `bottom`, `left`, `right` may replace `walls` for a single wall; each wall's layers are
/// listed from the hollow outwards.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BoxEntry {
    /// Outer width along x2 (m).
    pub width: f64,
    /// Outer height along x3 (m).
    pub height: f64,
    /// Elements along the top and bottom walls between the corners.
    pub along_width: usize,
    /// Elements along the left and right walls between the corners.
    pub along_height: usize,
    /// Layup of every wall not given on its own.
    pub walls: Option<Vec<LayerEntry>>,
    /// Top wall (+x3).
    pub top: Option<Vec<LayerEntry>>,
    /// Bottom wall (−x3).
    pub bottom: Option<Vec<LayerEntry>>,
    /// Left wall (−x2).
    pub left: Option<Vec<LayerEntry>>,
    /// Right wall (+x2).
    pub right: Option<Vec<LayerEntry>>,
}

/// One entry of `layers = [...]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LayerEntry {
    /// Material name.
    pub material: String,
    /// Thickness (m).
    pub thickness: f64,
    /// Elements through the thickness.
    pub n: usize,
    /// Ply angle (degrees), default 0.
    #[serde(default)]
    pub angle: f64,
}

/// `[beam]`: exactly one of `points`, `arc`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BeamEntry {
    /// Polyline of the reference line.
    pub points: Option<Vec<[f64; 3]>>,
    /// Circular arc reference line.
    pub arc: Option<ArcEntry>,
    /// Number of beam elements.
    pub elements: usize,
    /// Lagrange order of the elements (default 3).
    #[serde(default = "default_order")]
    pub order: usize,
    /// Section name.
    pub section: String,
    /// Direction of the section's x2 axis at the root.
    pub x2: [f64; 3],
    /// Pretwist law.
    pub twist: Option<TwistEntry>,
    /// Gauss quadrature along the elements: "reduced" (p points, default) or "full" (p + 1).
    #[serde(default)]
    pub quadrature: QuadratureEntry,
}

/// `quadrature = "reduced" | "full"`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum QuadratureEntry {
    /// p Gauss points for order p.
    #[default]
    Reduced,
    /// p + 1 Gauss points.
    Full,
}

fn default_order() -> usize {
    3
}

/// `arc = {...}`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ArcEntry {
    /// First point.
    pub start: [f64; 3],
    /// A point of the axis the arc turns about.
    pub center: [f64; 3],
    /// Turning angle (degrees), right-hand rule about `normal`.
    pub sweep_deg: f64,
    /// Direction of the axis.
    pub normal: [f64; 3],
}

/// `twist = { s = [...], angle_deg = [...] }`: the section turned about x1 by an angle that
/// is piecewise linear in arc length between the given stations (constant beyond them).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TwistEntry {
    /// Stations (m of arc length), increasing.
    pub s: Vec<f64>,
    /// Twist angle at each station (degrees).
    pub angle_deg: Vec<f64>,
}

/// `at = "root" | "tip" | { s = ... } | { node = "..." }`.
#[derive(Clone, Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "\"root\", \"tip\" or { s = arc length } on the beam, or a joint node \
                 { node = \"name\" }"
)]
pub(crate) enum StationEntry {
    /// One end of the beam.
    End(BeamEnd),
    /// A station by arc length.
    At(ArcLength),
    /// A joint node by name.
    Node(NodeRef),
}

/// `{ node = "..." }`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NodeRef {
    /// The `[[node]]`'s name.
    pub node: String,
}

/// `"root"` or `"tip"`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum BeamEnd {
    /// s = 0.
    Root,
    /// s = length.
    Tip,
}

/// `{ s = ... }`.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ArcLength {
    /// Arc length (m).
    pub s: f64,
}

/// `[[support]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SupportEntry {
    /// Optional name (for reaction outputs).
    pub name: Option<String>,
    /// Where.
    pub at: StationEntry,
    /// What is held.
    pub fix: FixEntry,
    /// Hinge axis (inertial frame), with `fix = "hinge"` only.
    pub axis: Option<[f64; 3]>,
    /// `"input"`: the held dofs follow the FMU inputs `<name>.u[i]`, `<name>.theta[i]`.
    pub motion: Option<MotionKind>,
    /// Start values of the displacement inputs (m), with `motion` only; default 0.
    pub displacement: Option<[f64; 3]>,
    /// Start values of the rotation-vector inputs (rad), with `motion` only; default 0.
    pub rotation: Option<[f64; 3]>,
}

/// `motion = "input"`: what drives a support's held dofs.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum MotionKind {
    /// The FMU inputs (displacement and rotation of the node).
    Input,
}

/// `fix = "clamp" | "pin" | "hinge" | ["u1", ...]`.
#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "\"clamp\", \"pin\", \"hinge\" or a list of dofs from \
                 [\"u1\", \"u2\", \"u3\", \"theta1\", \"theta2\", \"theta3\"]"
)]
pub(crate) enum FixEntry {
    /// A named kind.
    Kind(FixKind),
    /// Listed degrees of freedom.
    Dofs(Vec<Dof>),
}

/// The named kinds of support.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum FixKind {
    /// All six dofs.
    Clamp,
    /// The three displacements.
    Pin,
    /// Displacements and the rotations about axes normal to `axis`.
    Hinge,
}

/// `[[load]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LoadEntry {
    /// Name: the FMU inputs `<name>.F[i]`, `<name>.M[i]`.
    pub name: String,
    /// Where.
    pub at: StationEntry,
    /// Start values of the force inputs (N), default 0.
    #[serde(default)]
    pub force: [f64; 3],
    /// Start values of the moment inputs (N·m), default 0.
    #[serde(default)]
    pub moment: [f64; 3],
    /// Follows the section's rotation when true.
    #[serde(default)]
    pub follower: bool,
    /// Time law scaling the load (the inputs are its amplitude).
    pub time: Option<TimeEntry>,
}

/// `[[spring]]`: a 6-dof spring and damper from a node to the ground, or between two nodes.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SpringEntry {
    /// Name.
    pub name: String,
    /// The (first) node.
    pub at: StationEntry,
    /// The second node; none: the ground.
    pub to: Option<StationEntry>,
    /// `[k_u1, k_u2, k_u3, k_θ1, k_θ2, k_θ3]` (N/m, N·m/rad) or a symmetric 6×6, in the
    /// spring frame.
    pub stiffness: SpringMatrix,
    /// As `stiffness` (N·s/m, N·m·s/rad), default 0.
    pub damping: Option<SpringMatrix>,
    /// The spring frame (default: the inertial axes), carried by the first node.
    pub frame: Option<FrameEntry>,
}

/// Six diagonal values or a 6×6 matrix.
#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "6 numbers (the diagonal) or a 6×6 array of numbers (row by row)"
)]
pub(crate) enum SpringMatrix {
    /// The diagonal.
    Diagonal([f64; 6]),
    /// Row by row.
    Full(Box<[[f64; 6]; 6]>),
}

/// `frame = { x1 = [...], x2 = [...] }`: axes x1, x2 (x2 made normal to x1), x3 = x1 × x2.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FrameEntry {
    /// Direction of x1 (inertial).
    pub x1: [f64; 3],
    /// A direction in the (x1, x2) plane, not along x1.
    pub x2: [f64; 3],
}

/// `[[node]]`: a joint node with its own position, not on the beam.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NodeEntry {
    /// Name, referred to as `{ node = "name" }`.
    pub name: String,
    /// Reference position (m).
    pub position: [f64; 3],
    /// Reference frame (rigid-body inertia and follower loads); default the inertial axes.
    pub frame: Option<FrameEntry>,
}

/// `[[revolute]]`: a revolute joint to the ground at a node: rotations about the axes normal
/// to `axis` held; about `axis` driven at `speed`, driven by the input `<name>.torque`, or
/// free.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RevoluteEntry {
    /// Name.
    pub name: String,
    /// The node.
    pub at: StationEntry,
    /// Joint axis (inertial).
    pub axis: [f64; 3],
    /// Prescribed speed (rad/s) about the axis (times `time` if given).
    pub speed: Option<f64>,
    /// Start value of the torque input `<name>.torque` (N·m) about the axis.
    pub torque: Option<f64>,
    /// Time law scaling the speed or the torque.
    pub time: Option<TimeEntry>,
}

/// `time = { sine = {...} | table = {...}, from = t0, until = t1 }`: a dimensionless law.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TimeEntry {
    /// offset + amplitude sin(2π frequency t + phase).
    pub sine: Option<SineEntry>,
    /// Piecewise linear in time.
    pub table: Option<TableEntry>,
    /// Start of the active window (s); default none.
    pub from: Option<f64>,
    /// End of the active window (s); default none.
    pub until: Option<f64>,
}

/// `sine = { frequency, amplitude = 1, phase_deg = 0, offset = 0 }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SineEntry {
    /// Hz, ≥ 0.
    pub frequency: f64,
    /// Default 1.
    #[serde(default = "one")]
    pub amplitude: f64,
    /// Degrees, default 0.
    #[serde(default)]
    pub phase_deg: f64,
    /// Default 0.
    #[serde(default)]
    pub offset: f64,
}

fn one() -> f64 {
    1.0
}

/// `table = { t = [...], value = [...] }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TableEntry {
    /// Times (s), increasing.
    pub t: Vec<f64>,
    /// One value per time.
    pub value: Vec<f64>,
}

/// `[initial]`: initial conditions of a dynamic analysis.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct InitialEntry {
    /// Start from the static equilibrium under the loads and gravity at t = 0.
    #[serde(default)]
    pub static_equilibrium: bool,
    /// Velocity of every node (m/s), default 0.
    #[serde(default)]
    pub velocity: [f64; 3],
    /// A rigid spin added to it.
    pub spin: Option<SpinEntry>,
}

/// `spin = { axis, rate, point = [0, 0, 0] }`: v = rate a × (x − point), ω = rate a.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SpinEntry {
    /// Spin axis (inertial).
    pub axis: [f64; 3],
    /// Rate (rad/s).
    pub rate: f64,
    /// A point of the axis (m).
    #[serde(default)]
    pub point: [f64; 3],
}

/// `[[rigid_body]]`: a point mass or rigid body attached to a node.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RigidBodyEntry {
    /// Name.
    pub name: String,
    /// The node it is attached to.
    pub at: StationEntry,
    /// Mass (kg), ≥ 0.
    pub mass: f64,
    /// Inertia about its mass centre (kg·m²) in the node's section frame: `[I1, I2, I3]` or a
    /// symmetric 3×3; default 0 (a point mass).
    pub inertia: Option<Inertia>,
    /// Position of its mass centre from the node, section frame (m); default 0.
    #[serde(default)]
    pub offset: [f64; 3],
}

/// Principal moments or a full tensor.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum Inertia {
    /// `[I1, I2, I3]`.
    Diagonal([f64; 3]),
    /// 3×3, symmetric.
    Full([[f64; 3]; 3]),
}

/// `[[distributed_load]]`: force and moment per unit length over `[from, to]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DistributedLoadEntry {
    /// Name: the FMU inputs `<name>.f[i]`, `<name>.m[i]`.
    pub name: String,
    /// Start of the loaded span (default: the root).
    pub from: Option<StationEntry>,
    /// End of the loaded span (default: the tip).
    pub to: Option<StationEntry>,
    /// Start values of the force per length (N/m), default 0.
    #[serde(default)]
    pub force: [f64; 3],
    /// Start values of the moment per length (N·m/m), default 0.
    #[serde(default)]
    pub moment: [f64; 3],
    /// Follows the section's rotation when true.
    #[serde(default)]
    pub follower: bool,
    /// Time law scaling the load.
    pub time: Option<TimeEntry>,
}

/// `[[sensor]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SensorEntry {
    /// Name: the FMU outputs `<name>.u[i]`, ...
    pub name: String,
    /// Where.
    pub at: StationEntry,
}

/// `[[strain_point]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StrainPointEntry {
    /// Name: the FMU outputs `<name>.eps11`, ...
    pub name: String,
    /// Arc length (m).
    pub s: f64,
    /// Section coordinate x2 (m).
    pub x2: f64,
    /// Section coordinate x3 (m).
    pub x3: f64,
    /// Section to recover in (default: the beam's).
    pub section: Option<String>,
}

/// `[solver]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SolverEntry {
    /// Dynamic or static.
    #[serde(default)]
    pub analysis: Analysis,
    /// Radau IIA variant.
    #[serde(default)]
    pub integrator: Integrator,
    /// Internal step (s).
    pub dt: Option<f64>,
    /// Newton tolerance.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
    /// Gravitational acceleration (m/s², inertial frame), default none.
    #[serde(default)]
    pub gravity: [f64; 3],
    /// Error-controlled time steps instead of the fixed `dt`.
    #[serde(default)]
    pub adaptive: bool,
    /// Absolute tolerance of the adaptive error control (default: `tolerance`).
    pub atol: Option<f64>,
    /// Smallest adaptive step (s).
    pub dt_min: Option<f64>,
    /// Largest adaptive step (s).
    pub dt_max: Option<f64>,
    /// Most internal step attempts one communication step may take (an integer).
    pub max_steps: Option<f64>,
    /// What the adaptive error control measures.
    #[serde(default)]
    pub error_norm: ErrorNorm,
    /// Threads of a long beam's element loops, 1 or 2 (an integer).
    pub threads: Option<f64>,
    /// Rayleigh damping, default none.
    #[serde(default)]
    pub damping: DampingEntry,
}

/// `[solver] damping = { stiffness = β, mass = α }`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DampingEntry {
    /// β (s).
    #[serde(default)]
    pub stiffness: f64,
    /// α (1/s).
    #[serde(default)]
    pub mass: f64,
}

fn default_tolerance() -> f64 {
    1e-8
}

impl Default for SolverEntry {
    fn default() -> Self {
        SolverEntry {
            analysis: Analysis::default(),
            integrator: Integrator::default(),
            dt: None,
            tolerance: default_tolerance(),
            gravity: [0.0; 3],
            adaptive: false,
            atol: None,
            dt_min: None,
            dt_max: None,
            max_steps: None,
            threads: None,
            error_norm: ErrorNorm::default(),
            damping: DampingEntry::default(),
        }
    }
}
