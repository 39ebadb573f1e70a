//! The validated model, in the form the analyses use: names resolved to indices, angles in
//! radians, defaults filled in, sections turned into meshes or given matrices.

use crate::section::{Material, Mesh};
use crate::time_law::TimeLaw;
use nalgebra::{Matrix3, Matrix6, Vector3};
use serde::Deserialize;

/// A named cross-section.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// Its `name`.
    pub name: String,
    /// How its properties are obtained.
    pub source: SectionSource,
}

/// Where a section's properties come from.
// A model has a handful of sections: the inline 6×6 matrices cost less than boxing them.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum SectionSource {
    /// A 2D mesh to analyse; element material indices point into `materials`, which is the
    /// model's whole material list in file order.
    Mesh {
        /// The section mesh (validated).
        mesh: Mesh,
        /// The model's materials.
        materials: Vec<Material>,
    },
    /// Properties given in the model file.
    Direct {
        /// Timoshenko stiffness C*, symmetric positive definite, strain order
        /// `[γ11, 2γ12, 2γ13, κ1, κ2, κ3]`.
        stiffness: Matrix6<f64>,
        /// Sectional mass M*, symmetric positive semi-definite, order `[v, ω]`.
        mass: Matrix6<f64>,
    },
}

/// The beam.
#[derive(Clone, Debug, PartialEq)]
pub struct Beam {
    /// Reference line.
    pub line: ReferenceLine,
    /// Number of elements, ≥ 1.
    pub elements: usize,
    /// Lagrange order, 1..=8.
    pub order: usize,
    /// Index into [`Model::sections`](super::Model::sections).
    pub section: usize,
    /// Direction of the section's x2 axis at the root (unit, normal to the root tangent).
    pub x2: [f64; 3],
    /// Pretwist, if any.
    pub twist: Option<Twist>,
    /// Full (p + 1 points) instead of reduced (p points) Gauss quadrature.
    pub full_quadrature: bool,
}

/// The beam's reference line.
#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceLine {
    /// Straight segments through the points (at least 2, no two consecutive alike).
    Polyline(Vec<[f64; 3]>),
    /// A circular arc from `start`, turning about the axis through `center` along `normal`.
    Arc {
        /// First point.
        start: [f64; 3],
        /// A point of the axis.
        center: [f64; 3],
        /// Turning angle (radians), right-hand rule about `normal`; 0 < |sweep| ≤ 2π.
        sweep: f64,
        /// Unit axis direction.
        normal: [f64; 3],
    },
}

impl ReferenceLine {
    /// Arc length of the whole line (m).
    pub fn length(&self) -> f64 {
        match self {
            ReferenceLine::Polyline(points) => points
                .windows(2)
                .map(|w| (Vector3::from(w[1]) - Vector3::from(w[0])).norm())
                .sum(),
            ReferenceLine::Arc {
                start,
                center,
                sweep,
                normal,
            } => arc_radius(*start, *center, *normal) * sweep.abs(),
        }
    }

    /// Unit tangent at the root, pointing into the beam (NaN for a polyline of fewer than two
    /// points, which validation rejects).
    pub fn root_tangent(&self) -> [f64; 3] {
        let t = match self {
            ReferenceLine::Polyline(points) => match points.as_slice() {
                [a, b, ..] => Vector3::from(*b) - Vector3::from(*a),
                _ => Vector3::zeros(),
            },
            ReferenceLine::Arc {
                start,
                center,
                sweep,
                normal,
            } => {
                let n = Vector3::from(*normal);
                let r = Vector3::from(*start) - Vector3::from(*center);
                sweep.signum() * n.cross(&(r - r.dot(&n) * n))
            }
        };
        t.normalize().into()
    }
}

/// Distance from `start` to the axis through `center` along `normal` (any length ≠ 0).
pub(crate) fn arc_radius(start: [f64; 3], center: [f64; 3], normal: [f64; 3]) -> f64 {
    let r = Vector3::from(start) - Vector3::from(center);
    let n = Vector3::from(normal).normalize();
    (r - r.dot(&n) * n).norm()
}

/// Pretwist: angle about x1, piecewise linear in arc length between the stations, constant
/// outside them.
#[derive(Clone, Debug, PartialEq)]
pub struct Twist {
    /// Stations (m), strictly increasing, within the beam.
    pub s: Vec<f64>,
    /// Angles (radians) at the stations.
    pub angle: Vec<f64>,
}

/// A place on the beam, or a joint node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Station {
    /// s = 0.
    Root,
    /// s = length.
    Tip,
    /// 0 ≤ s ≤ length (m).
    At(f64),
    /// Index into [`Model::nodes`](super::Model::nodes).
    Node(usize),
}

impl Station {
    /// Arc length of the station on a beam of `length`; `None` for a joint node.
    pub fn arc_length(self, length: f64) -> Option<f64> {
        match self {
            Station::Root => Some(0.0),
            Station::Tip => Some(length),
            Station::At(s) => Some(s),
            Station::Node(_) => None,
        }
    }
}

/// A `[[node]]`: a joint node off the beam, with six dofs.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// Name.
    pub name: String,
    /// Reference position (m).
    pub position: [f64; 3],
    /// Reference frame (orthonormal columns x1, x2, x3).
    pub frame: Matrix3<f64>,
}

/// What drives a revolute joint about its axis.
#[derive(Clone, Debug, PartialEq)]
pub enum RevoluteDrive {
    /// Nothing: the rotation about the axis is free.
    Free,
    /// Prescribed speed Ω (rad/s) times the time law: φ = Ω ∫₀ᵗ s.
    Speed(f64),
    /// The FMU input `<name>.torque` (start value, N·m) times the time law.
    Torque(f64),
}

/// A `[[revolute]]`: a revolute joint to the ground at a node.
#[derive(Clone, Debug, PartialEq)]
pub struct Revolute {
    /// Name.
    pub name: String,
    /// The node (a station on a node, or a joint node).
    pub at: Station,
    /// Unit axis (inertial).
    pub axis: [f64; 3],
    /// The drive.
    pub drive: RevoluteDrive,
    /// Time law of the speed or torque.
    pub time: Option<TimeLaw>,
}

/// `[initial]`: initial conditions of a dynamic analysis.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Initial {
    /// Start from the static equilibrium under the loads and gravity at t = 0.
    pub static_equilibrium: bool,
    /// Velocity of every node (m/s).
    pub velocity: [f64; 3],
    /// Rigid spin (unit axis, rate rad/s, point of the axis).
    pub spin: Option<Spin>,
}

/// A rigid spin: v = rate a × (x − point), ω = rate a.
#[derive(Clone, Debug, PartialEq)]
pub struct Spin {
    /// Unit axis.
    pub axis: [f64; 3],
    /// Rate (rad/s).
    pub rate: f64,
    /// A point of the axis.
    pub point: [f64; 3],
}

/// A degree of freedom a support can hold: displacement or rotation component, inertial
/// frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub enum Dof {
    /// Displacement along i1.
    #[serde(rename = "u1")]
    U1,
    /// Displacement along i2.
    #[serde(rename = "u2")]
    U2,
    /// Displacement along i3.
    #[serde(rename = "u3")]
    U3,
    /// Rotation about i1.
    #[serde(rename = "theta1")]
    Theta1,
    /// Rotation about i2.
    #[serde(rename = "theta2")]
    Theta2,
    /// Rotation about i3.
    #[serde(rename = "theta3")]
    Theta3,
}

/// What a support holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Fixity {
    /// All six dofs.
    Clamp,
    /// The three displacements.
    Pin,
    /// The displacements and the rotations about axes normal to `axis` (unit, inertial).
    Hinge {
        /// Axis the section may turn about.
        axis: [f64; 3],
    },
    /// The listed dofs (no repeats, at least one).
    Dofs(Vec<Dof>),
}

/// A `[[support]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Support {
    /// Its name, if given (reaction outputs need one).
    pub name: Option<String>,
    /// Where.
    pub at: Station,
    /// What is held.
    pub fix: Fixity,
    /// The prescribed motion of the held dofs (`motion = "input"`), if any.
    pub motion: Option<Motion>,
}

/// The motion of a motion-driven support (`motion = "input"`): its held displacement
/// components follow the FMU inputs `<name>.u[i]` (m, inertial), its rotation (all three
/// components held) the rotation vector `<name>.theta[1..3]` (rad, inertial) of R = exp(θ̃)
/// from the reference to the current section frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// Start values of the displacement inputs (m; 0 for the free components).
    pub displacement: [f64; 3],
    /// Start values of the rotation inputs (rad; 0 when the rotation is free).
    pub rotation: [f64; 3],
}

/// A `[[load]]`: a point force and moment, each an FMU input port.
#[derive(Clone, Debug, PartialEq)]
pub struct Load {
    /// Name.
    pub name: String,
    /// Where.
    pub at: Station,
    /// Force start values (N).
    pub force: [f64; 3],
    /// Moment start values (N·m).
    pub moment: [f64; 3],
    /// Turns with the section when true, else fixed in the inertial frame.
    pub follower: bool,
    /// Time law: the applied load is s(t) times the input values.
    pub time: Option<TimeLaw>,
}

/// A `[[distributed_load]]`: force and moment per unit length, each an FMU input port.
#[derive(Clone, Debug, PartialEq)]
pub struct DistributedLoad {
    /// Name.
    pub name: String,
    /// Start of the span.
    pub from: Station,
    /// End of the span (after `from`).
    pub to: Station,
    /// Force per length start values (N/m).
    pub force: [f64; 3],
    /// Moment per length start values (N·m/m).
    pub moment: [f64; 3],
    /// Turns with the section when true.
    pub follower: bool,
    /// Time law: the applied load is s(t) times the input values.
    pub time: Option<TimeLaw>,
}

/// A `[[spring]]`: a spring and damper from a node to the ground or to another node.
#[derive(Clone, Debug, PartialEq)]
pub struct Spring {
    /// Name.
    pub name: String,
    /// The (first) node.
    pub at: Station,
    /// The second node; `None`: the ground.
    pub to: Option<Station>,
    /// Stiffness, symmetric positive semi-definite, order [u1, u2, u3, θ1, θ2, θ3] in the
    /// spring frame.
    pub stiffness: Matrix6<f64>,
    /// Damping, symmetric positive semi-definite.
    pub damping: Matrix6<f64>,
    /// Spring frame (orthonormal columns), carried by the first node.
    pub frame: Matrix3<f64>,
}

/// A `[[rigid_body]]`: mass and inertia attached to a node.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    /// Name.
    pub name: String,
    /// The node (a station on a node).
    pub at: Station,
    /// Mass (kg).
    pub mass: f64,
    /// Inertia about the mass centre (kg·m²), section frame of the node, symmetric PSD.
    pub inertia: [[f64; 3]; 3],
    /// Mass centre from the node, section frame (m).
    pub offset: [f64; 3],
}

/// A `[[sensor]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    /// Name.
    pub name: String,
    /// Where.
    pub at: Station,
}

/// A `[[strain_point]]`: where 3D strain is recovered.
#[derive(Clone, Debug, PartialEq)]
pub struct StrainPoint {
    /// Name.
    pub name: String,
    /// Arc length (m), within the beam.
    pub s: f64,
    /// Section coordinates (m), within the section's bounding box.
    pub x2: f64,
    /// See `x2`.
    pub x3: f64,
    /// Index into [`Model::sections`](super::Model::sections): a meshed section.
    pub section: usize,
}

/// Kind of analysis an FMU step performs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Analysis {
    /// Time integration.
    #[default]
    Dynamic,
    /// Equilibrium at each step.
    Static,
}

/// Time integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Integrator {
    /// 2-stage Radau IIA (order 3).
    #[default]
    Radau2,
    /// 3-stage Radau IIA (order 5).
    Radau3,
}

/// `[solver] error_norm`: what the adaptive error control measures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ErrorNorm {
    /// Every component of the state (displacements, rotations and their rates) with its own
    /// weight.
    #[default]
    State,
    /// Displacements and rotations as they are, the rates' errors times the step size (the
    /// displacement-like error a velocity error makes over the step; RADAU5's scaling of
    /// index-2 components): fast vibrations that the tolerance does not see in the
    /// displacements are not resolved (`crate::radau::Options::rates_from`).
    Displacements,
}

/// `[solver]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Solver {
    /// Dynamic or static.
    pub analysis: Analysis,
    /// Integrator.
    pub integrator: Integrator,
    /// Internal step (s) if given, > 0.
    pub dt: Option<f64>,
    /// Newton tolerance, in (0, 1).
    pub tolerance: f64,
    /// Gravitational acceleration (m/s², inertial).
    pub gravity: [f64; 3],
    /// Error-controlled steps (dynamic analysis); `dt` is then the first step, if given.
    pub adaptive: bool,
    /// Absolute tolerance of the adaptive error control, > 0 (default: `tolerance`).
    pub atol: Option<f64>,
    /// Smallest and largest adaptive step (s), `0 < dt_min < dt_max`.
    pub dt_min: Option<f64>,
    /// See `dt_min`.
    pub dt_max: Option<f64>,
    /// Most internal step attempts one communication step (`advance(h)`) may take, in
    /// `1..=MAX_STEPS_LIMIT`; more is refused at once, with the count and the limit.
    pub max_steps: usize,
    /// What the adaptive error control measures.
    pub error_norm: ErrorNorm,
    /// Threads of the element loops of a beam of many elements: 1, or 2 (a helper thread
    /// where the machine has two cores; `crate::beam::dynamics`).
    pub threads: usize,
    /// Rayleigh damping.
    pub damping: RayleighDamping,
}

/// `[solver] damping`: damping forces β K_m(q) q̇ + α M q̇ (β, α ≥ 0; see
/// `crate::beam::element::Damping` for the objective strain-rate form of the β term).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RayleighDamping {
    /// β (s), stiffness-proportional.
    pub stiffness: f64,
    /// α (1/s), mass-proportional.
    pub mass: f64,
}
