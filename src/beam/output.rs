//! Outputs of the beam at its sensors (on the beam, interpolated, or at joint nodes) and
//! strain points, named as the FMU's output variables (docs/model-file.md; conventions in
//! docs/accuracy.md):
//! - `<sensor>.u[1..3]`: displacement of the reference line (inertial);
//! - `<sensor>.theta[1..3]`: rotation vector φ·n of R (undeformed → deformed section frame),
//!   inertial components, continuous along the path (unwrapped by composition: may exceed π);
//! - `<sensor>.q[1..4]`: unit quaternion (q0 ≥ 0) of the deformed section frame Λ = R R0;
//! - `<sensor>.x[1..3]`: absolute position;
//! - `<point>.eps11 … <point>.gamma12`: 3D strain at a section point (engineering shears,
//!   deformed section frame);
//! - `<support>.F[1..3]`, `<support>.M[1..3]`: reaction of a named support, the force and
//!   the moment about its node that the support exerts on the beam, inertial components
//!   ([`reaction`]).
//!
//! [`OutputTracker::linearized`] gives the derivatives of these outputs along a nodal
//! increment (the static FMU's tangent compliance).

use super::assembly::BeamModel;
use super::build::{Place, SensorPlace, StrainProbe};
use super::element::lagrange;
use super::geometry::BeamGeometry;
use super::parts::NodeConstraint;
use crate::rotation::{
    axial, from_matrix, rotation_vector_increment, to_quaternion, RotationVectorUnwrapper,
};
use crate::section::recovery::to_output_order;
use nalgebra::{Matrix3, Vector3, Vector6};

/// Kinematic outputs at a place.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// Displacement u = x − x0.
    pub u: Vector3<f64>,
    /// Rotation R = Λ Λ0ᵀ from the undeformed to the deformed section frame.
    pub rotation: Matrix3<f64>,
    /// Deformed section frame Λ.
    pub frame: Matrix3<f64>,
    /// Absolute position x.
    pub x: Vector3<f64>,
}

/// The pose at a sensor's place: on the beam, or of a joint node.
pub fn pose(model: &BeamModel, place: &SensorPlace) -> Pose {
    match place {
        SensorPlace::Beam(p) => beam_pose(model, p),
        SensorPlace::Node { node, frame } => {
            let (x, c) = (model.state().x[*node], model.state().c[*node]);
            let rotation = crate::rotation::rotation_matrix(&c);
            Pose {
                u: x - model.geometry().nodes[*node],
                rotation,
                frame: rotation * frame,
                x,
            }
        }
    }
}

/// The rotation of the section at `place` from its reference frame: the `rotation` of
/// [`pose`] alone (the same bits), without the positions and strains.
pub fn rotation(model: &BeamModel, place: &SensorPlace) -> Matrix3<f64> {
    match place {
        SensorPlace::Beam(p) => {
            model.frame_at(p.element, p.xi) * model.reference_frame_at(p.element, p.xi).transpose()
        }
        SensorPlace::Node { node, .. } => crate::rotation::rotation_matrix(&model.state().c[*node]),
    }
}

/// The pose of the beam at `place`.
pub fn beam_pose(model: &BeamModel, place: &Place) -> Pose {
    let s = model.section_at(place.element, place.xi);
    let g = model.geometry();
    let nodes = &g.elements[place.element].nodes;
    let (n, _) = lagrange(nodes.len() - 1, place.xi);
    let x0: Vector3<f64> = nodes.iter().zip(&n).map(|(&i, w)| g.nodes[i] * *w).sum();
    let frame0 = model.reference_frame_at(place.element, place.xi);
    Pose {
        u: s.x - x0,
        rotation: s.frame * frame0.transpose(),
        frame: s.frame,
        x: s.x,
    }
}

/// The 3D strain [eps11, eps22, eps33, gamma23, gamma13, gamma12] at a strain point.
pub fn strain(model: &BeamModel, probe: &StrainProbe) -> [f64; 6] {
    let s = model.section_at(probe.place.element, probe.place.xi);
    to_output_order(&probe.recovery.strain_of(&s.strain))
}

/// Nodal rates for the dynamic outputs: per node (ẋ, ω, ẍ), global components.
pub type NodalRates = [(Vector3<f64>, Vector3<f64>, Vector3<f64>)];

/// Output names of a sensor: u, theta, q, x, and for dynamics v, omega, a.
pub fn sensor_names(name: &str, dynamic: bool) -> Vec<String> {
    let mut out = Vec::new();
    let mut quantities = vec![("u", 3), ("theta", 3), ("q", 4), ("x", 3)];
    if dynamic {
        quantities.extend([("v", 3), ("omega", 3), ("a", 3)]);
    }
    for (q, n) in quantities {
        for i in 1..=n {
            out.push(format!("{name}.{q}[{i}]"));
        }
    }
    out
}

/// Output names of a named support's reaction.
pub fn reaction_names(name: &str) -> Vec<String> {
    ["F", "M"]
        .iter()
        .flat_map(|q| (1..=3).map(move |i| format!("{name}.{q}[{i}]")))
        .collect()
}

/// The reaction of a support from the nodal forces `f` of its node (f_int + inertial −
/// f_ext, [force; moment], global components): the support supplies what the node's
/// equation lacks at the dofs it holds, R = P f with P the projection on the held
/// components of its basis (inertial translations; rotations in `rotation_basis`, e.g. the
/// two normal to a hinge axis), expressed back in inertial components. At the free dofs f
/// is zero to the solver's tolerance; the projection drops that residue.
pub fn reaction(support: &NodeConstraint, f: &[f64; 6]) -> [f64; 6] {
    let b = &support.rotation_basis;
    let local = b.transpose() * Vector3::new(f[3], f[4], f[5]);
    let keep = |a: usize, v: f64| if support.held[a] { v } else { 0.0 };
    let m = b * Vector3::from_fn(|a, _| keep(3 + a, local[a]));
    [
        keep(0, f[0]),
        keep(1, f[1]),
        keep(2, f[2]),
        m[0],
        m[1],
        m[2],
    ]
}

/// Output names of a strain point.
pub fn strain_names(name: &str) -> Vec<String> {
    ["eps11", "eps22", "eps33", "gamma23", "gamma13", "gamma12"]
        .iter()
        .map(|c| format!("{name}.{c}"))
        .collect()
}

/// The energy output names of `[energy] name`.
pub fn energy_names(name: &str) -> Vec<String> {
    ["kinetic_energy", "strain_energy"]
        .iter()
        .map(|q| format!("{name}.{q}"))
        .collect()
}

/// Tracks the outputs along a path (load or time), keeping the rotation vectors continuous.
#[derive(Clone, Debug)]
pub struct OutputTracker {
    dynamic: bool,
    sensors: Vec<(String, SensorPlace)>,
    strain_points: Vec<StrainProbe>,
    reactions: Vec<(String, NodeConstraint)>,
    /// The elements that touch a node of `reactions`: their forces are all the reactions
    /// need.
    reaction_elements: Vec<usize>,
    /// The prefix of the energy outputs, if any.
    energy: Option<String>,
    unwrap: Vec<RotationVectorUnwrapper>,
}

impl OutputTracker {
    /// Starts at the reference configuration (all rotation vectors zero).
    pub fn new(sensors: Vec<(String, SensorPlace)>, strain_points: Vec<StrainProbe>) -> Self {
        let unwrap = sensors
            .iter()
            .map(|_| RotationVectorUnwrapper::default())
            .collect();
        OutputTracker {
            dynamic: false,
            sensors,
            strain_points,
            reactions: Vec::new(),
            reaction_elements: Vec::new(),
            energy: None,
            unwrap,
        }
    }

    /// The same, with the energy outputs `<name>.kinetic_energy`, `<name>.strain_energy`
    /// (last), when `name` is given.
    pub fn with_energy(mut self, name: Option<String>) -> Self {
        self.energy = name;
        self
    }

    /// The same, with the reaction outputs of these named supports (after the strains) of a
    /// beam of geometry `g`.
    pub fn with_reactions(
        mut self,
        reactions: Vec<(String, NodeConstraint)>,
        g: &BeamGeometry,
    ) -> Self {
        self.reaction_elements = (0..g.elements.len())
            .filter(|&e| {
                let nodes = &g.elements[e].nodes;
                reactions.iter().any(|(_, r)| nodes.contains(&r.node))
            })
            .collect();
        self.reactions = reactions;
        self
    }

    /// The elements whose forces the reactions need (those at a supported node).
    pub fn reaction_elements(&self) -> &[usize] {
        &self.reaction_elements
    }

    /// Whether there are reaction outputs (which need the nodal forces).
    pub fn has_reactions(&self) -> bool {
        !self.reactions.is_empty()
    }

    /// The same, with the dynamic outputs (v, omega, a) of every sensor.
    pub fn dynamic(mut self) -> Self {
        self.dynamic = true;
        self
    }

    /// The current continuous rotation vectors, one per sensor.
    pub fn thetas(&self) -> Vec<Vector3<f64>> {
        let mut out = Vec::new();
        self.thetas_into(&mut out);
        out
    }

    /// [`thetas`](Self::thetas) into `out` (its allocation reused).
    pub fn thetas_into(&self, out: &mut Vec<Vector3<f64>>) {
        out.clear();
        out.extend(self.unwrap.iter().map(|u| u.theta()));
    }

    /// Sets the continuous rotation vectors (from [`OutputTracker::thetas`]).
    pub fn set_thetas(&mut self, thetas: &[Vector3<f64>]) {
        for (u, t) in self.unwrap.iter_mut().zip(thetas) {
            *u = RotationVectorUnwrapper::new(*t);
        }
    }

    /// Names of all outputs, in the order of [`OutputTracker::record`].
    pub fn names(&self) -> Vec<String> {
        let mut names = Vec::new();
        for (s, _) in &self.sensors {
            names.extend(sensor_names(s, self.dynamic));
        }
        for p in &self.strain_points {
            names.extend(strain_names(&p.name));
        }
        for (r, _) in &self.reactions {
            names.extend(reaction_names(r));
        }
        if let Some(e) = &self.energy {
            names.extend(energy_names(e));
        }
        names
    }

    /// Advances the rotation-vector unwrapping to the model's current state without
    /// computing outputs: called at every internal step of a dynamic run, so that the
    /// continuous `theta` follows the path at the integrator's resolution and does not depend
    /// on how often the outputs are sampled.
    pub fn follow(&mut self, model: &BeamModel) {
        for ((_, place), unwrap) in self.sensors.iter().zip(&mut self.unwrap) {
            unwrap.update_matrix(&rotation(model, place));
        }
    }

    /// The outputs at the model's current static state (reactions from its static nodal
    /// forces, [`BeamModel::nodal_forces`]); advances the rotation-vector unwrapping, so
    /// call it at every point of the path, in order.
    pub fn record(&mut self, model: &BeamModel) -> Vec<f64> {
        let forces = if self.has_reactions() {
            model.nodal_forces()
        } else {
            Vec::new()
        };
        self.record_with(model, None, &forces)
    }

    /// [`OutputTracker::record`] with the nodal rates for the dynamic outputs (interpolated
    /// with the shape functions at the sensor's place, as the velocities of eq. 33) and the
    /// nodal forces of the reactions (one per node; may be empty without reactions).
    pub fn record_with(
        &mut self,
        model: &BeamModel,
        rates: Option<&NodalRates>,
        forces: &[[f64; 6]],
    ) -> Vec<f64> {
        let mut out = Vec::new();
        self.record_into(model, rates, forces, &mut out);
        out
    }

    /// [`record_with`](Self::record_with) into `out` (cleared; its allocation reused).
    pub fn record_into(
        &mut self,
        model: &BeamModel,
        rates: Option<&NodalRates>,
        forces: &[[f64; 6]],
        out: &mut Vec<f64>,
    ) {
        out.clear();
        for ((_, place), unwrap) in self.sensors.iter().zip(&mut self.unwrap) {
            let p = pose(model, place);
            let theta = unwrap.update(&from_matrix(&p.rotation));
            let q = to_quaternion(&from_matrix(&p.frame));
            out.extend(p.u.iter());
            out.extend(theta.iter());
            out.extend(q.iter());
            out.extend(p.x.iter());
            if self.dynamic {
                let (mut v, mut w, mut a) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
                if let Some(r) = rates {
                    match place {
                        SensorPlace::Beam(p) => {
                            let nodes = &model.geometry().elements[p.element].nodes;
                            let (n, _) = lagrange(nodes.len() - 1, p.xi);
                            for (&i, ni) in nodes.iter().zip(&n) {
                                v += r[i].0 * *ni;
                                w += r[i].1 * *ni;
                                a += r[i].2 * *ni;
                            }
                        }
                        SensorPlace::Node { node, .. } => (v, w, a) = r[*node],
                    }
                }
                out.extend(v.iter());
                out.extend(w.iter());
                out.extend(a.iter());
            }
        }
        for probe in &self.strain_points {
            out.extend(strain(model, probe));
        }
        for (_, support) in &self.reactions {
            out.extend(reaction(support, &forces[support.node]));
        }
        if self.energy.is_some() {
            let kinetic =
                rates.map_or(0.0, |r| model.kinetic_energy(|node| (r[node].0, r[node].1)));
            out.push(kinetic);
            out.push(model.strain_energy());
        }
    }

    /// The derivatives of the outputs (order of [`OutputTracker::names`]) along the nodal
    /// increment `dn` ([δx; δθ] per node, global, δθ spatial), with `dforces` the matching
    /// change of the nodal forces, at the model's current state, which the tracker has
    /// recorded last. Exact linearizations, by dual numbers through the interpolation
    /// ([`BeamModel::section_derivative`]), giving δx and the spatial rotation increment δψ
    /// of the section frame (δΛ Λᵀ = δψ̃):
    /// - u, x: δx at the place; theta: T(θ)⁻¹ δψ at the continuous θ (the rotation-vector
    ///   chain rule, [`rotation_vector_increment`]); q: δq = ½ (0, δψ) ⊗ q, i.e.
    ///   δq₀ = −½ δψ·q⃗, δq⃗ = ½ (q₀ δψ + δψ × q⃗) (Λ ← exp(δψ̃) Λ, Hamilton product);
    /// - strains: the recovery matrix (linear in ε*) times δε*;
    /// - reactions: the projection ([`reaction`], linear) of `dforces`.
    ///
    /// The rate outputs v, omega, a of a dynamic tracker are not differentiated (0).
    pub fn linearized(&self, model: &BeamModel, dn: &[[f64; 6]], dforces: &[[f64; 6]]) -> Vec<f64> {
        let mut out = Vec::new();
        for ((_, place), unwrap) in self.sensors.iter().zip(&self.unwrap) {
            let (frame, dpsi, dx) = match place {
                SensorPlace::Beam(p) => {
                    let s = model.section_derivative(p.element, p.xi, dn);
                    let frame = s.frame.map(|v| v.re);
                    let dpsi = axial(&(s.frame.map(|v| v.eps) * frame.transpose()));
                    (frame, dpsi, s.x.map(|v| v.eps))
                }
                // a joint node: its own increment
                SensorPlace::Node { node, .. } => {
                    let d = &dn[*node];
                    (
                        pose(model, place).frame,
                        Vector3::new(d[3], d[4], d[5]),
                        Vector3::new(d[0], d[1], d[2]),
                    )
                }
            };
            let theta = rotation_vector_increment(&unwrap.theta(), &dpsi);
            let q = to_quaternion(&from_matrix(&frame));
            let qv = Vector3::new(q[1], q[2], q[3]);
            let dqv = (dpsi * q[0] + dpsi.cross(&qv)) * 0.5;
            out.extend(dx.iter());
            out.extend(theta.iter());
            out.push(-0.5 * dpsi.dot(&qv));
            out.extend(dqv.iter());
            out.extend(dx.iter());
            if self.dynamic {
                out.extend([0.0; 9]);
            }
        }
        for probe in &self.strain_points {
            let s = model.section_derivative(probe.place.element, probe.place.xi, dn);
            let de = Vector6::from_fn(|a, _| s.strain[a].eps);
            out.extend(to_output_order(&probe.recovery.strain_of(&de)));
        }
        for (_, support) in &self.reactions {
            out.extend(reaction(support, &dforces[support.node]));
        }
        if self.energy.is_some() {
            // at rest in statics
            out.push(0.0);
            out.push(model.strain_energy_derivative(dn));
        }
        out
    }
}
