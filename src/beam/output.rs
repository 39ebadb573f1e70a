//! Outputs of the beam at its sensors (on the beam, interpolated, or at joint nodes) and
//! strain points, named as the FMU's output variables (CONTRACT.md, PRECISIONS.md):
//! - `<sensor>.u[1..3]`: displacement of the reference line (inertial);
//! - `<sensor>.theta[1..3]`: rotation vector φ·n of R (undeformed → deformed section frame),
//!   inertial components, continuous along the path (unwrapped by composition: may exceed π);
//! - `<sensor>.q[1..4]`: unit quaternion (q0 ≥ 0) of the deformed section frame Λ = R R0;
//! - `<sensor>.x[1..3]`: absolute position;
//! - `<point>.eps11 … <point>.gamma12`: 3D strain at a section point (engineering shears,
//!   deformed section frame).

use super::assembly::BeamModel;
use super::build::{Place, SensorPlace, StrainProbe};
use super::element::lagrange;
use crate::rotation::{from_matrix, to_quaternion, RotationVectorUnwrapper};
use crate::section::recovery::to_output_order;
use nalgebra::{Matrix3, Vector3};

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

/// Output names of a strain point.
pub fn strain_names(name: &str) -> Vec<String> {
    ["eps11", "eps22", "eps33", "gamma23", "gamma13", "gamma12"]
        .iter()
        .map(|c| format!("{name}.{c}"))
        .collect()
}

/// Tracks the outputs along a path (load or time), keeping the rotation vectors continuous.
#[derive(Clone, Debug)]
pub struct OutputTracker {
    dynamic: bool,
    sensors: Vec<(String, SensorPlace)>,
    strain_points: Vec<StrainProbe>,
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
            unwrap,
        }
    }

    /// The same, with the dynamic outputs (v, omega, a) of every sensor.
    pub fn dynamic(mut self) -> Self {
        self.dynamic = true;
        self
    }

    /// The current continuous rotation vectors, one per sensor.
    pub fn thetas(&self) -> Vec<Vector3<f64>> {
        self.unwrap.iter().map(|u| u.theta()).collect()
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
        names
    }

    /// The outputs at the model's current state; advances the rotation-vector unwrapping,
    /// so call it at every point of the path, in order.
    pub fn record(&mut self, model: &BeamModel) -> Vec<f64> {
        self.record_with(model, None)
    }

    /// [`OutputTracker::record`] with the nodal rates for the dynamic outputs (interpolated
    /// with the shape functions at the sensor's place, as the velocities of eq. 33).
    pub fn record_with(&mut self, model: &BeamModel, rates: Option<&NodalRates>) -> Vec<f64> {
        let mut out = Vec::new();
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
        out
    }
}
