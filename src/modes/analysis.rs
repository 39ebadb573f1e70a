//! The modal analysis of a model file: the state to linearize about (its initial state with
//! its initial velocities, or its static equilibrium at rest), the spin and drive speeds,
//! and the named modes sorted by frequency.
//!
//! The state: `initial` is what a dynamic analysis starts from (the static equilibrium at
//! t = 0 if `[initial] static_equilibrium`, the reference state otherwise; the velocities of
//! `[initial] velocity` and `spin`, the speed-driven revolutes at their speeds); `static` is
//! the static equilibrium under the loads and gravity at t = 0, at rest (drives stopped).
//! A speed Ω given to [`ModalAnalysis::modes`] replaces the spin's rate and every drive's
//! speed (the spin about the `[initial] spin` axis, or else about the first driven revolute's
//! axis through its node), on top of either state.
//!
//! The frame is inertial, where a body of revolution spinning on its axis (a rotor) has
//! constant coefficients and its whirl is named. A model spinning with a node off the spin
//! axis (a rotor blade) is refused: its steady spin is a pre-stressed relative equilibrium
//! with constant coefficients only in the frame turning with it, which is not made here.

use super::classify::{Classifier, ModeName};
use super::eigen::{self, Mode};
use super::linearization::linearize;
use super::ModesError;
use crate::beam::assembly::BeamModel;
use crate::beam::build::build;
use crate::beam::dynamics::BeamDynamics;
use crate::beam::element::Damping;
use crate::beam::initial::{initial_velocities, massless_dof, static_equilibrium};
use crate::model::{Initial, Model, Spin};
use nalgebra::Vector3;

/// The state the equations are linearized about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum About {
    /// The model's initial state with its initial velocities.
    Initial,
    /// The static equilibrium under the loads and gravity, at rest.
    Static,
}

/// A model prepared for modal analysis.
pub struct ModalAnalysis {
    /// The assembled beam at the state (positions and rotations).
    beam: BeamModel,
    about: About,
    initial: Initial,
    damping: Damping,
    /// The spin axis (unit) and a point on it, if the model can spin.
    axis: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// A named mode.
#[derive(Clone, Debug)]
pub struct NamedMode {
    /// Eigenvalue and shape.
    pub mode: Mode,
    /// Its name.
    pub name: ModeName,
}

/// The modes at one speed.
pub struct Modes {
    /// The speed Ω (rad/s) of the spin and drives (0 at rest).
    pub speed: f64,
    /// The modes, by damped frequency.
    pub modes: Vec<NamedMode>,
    /// The beam at the linearization state (the shapes' reference).
    pub beam: BeamModel,
}

impl ModalAnalysis {
    /// Builds `model`'s beam and puts it in the state `about`.
    pub fn new(model: &Model, about: About) -> Result<Self, ModesError> {
        let mut beam = build(model)
            .map_err(|e| ModesError::Analysis(e.to_string()))?
            .model;
        if let Some((node, dof)) = massless_dof(&beam) {
            let component = ["u1", "u2", "u3", "theta1", "theta2", "theta3"][dof];
            return Err(ModesError::Analysis(format!(
                "node {node} has no mass on its free dof {component}: the modes need mass on \
                 every free dof (a [[rigid_body]] with mass and inertia, or hold the dof)"
            )));
        }
        if about == About::Static || model.initial.static_equilibrium {
            static_equilibrium(&mut beam, model.solver.tolerance).map_err(|e| {
                ModesError::Analysis(format!(
                    "the static equilibrium at t = 0 was not found: {e}"
                ))
            })?;
        }
        let axis = match (&model.initial.spin, beam.drives.first()) {
            (Some(s), _) => Some((Vector3::from(s.axis), Vector3::from(s.point))),
            (None, Some(d)) => Some((d.axis, beam.state().x[d.node])),
            (None, None) => None,
        };
        let initial = match about {
            About::Initial => model.initial.clone(),
            About::Static => Initial::default(),
        };
        if about == About::Static {
            for d in &mut beam.drives {
                d.speed = 0.0;
            }
        }
        Ok(ModalAnalysis {
            beam,
            about,
            initial,
            damping: Damping {
                stiffness: model.solver.damping.stiffness,
                mass: model.solver.damping.mass,
            },
            axis,
        })
    }

    /// The state the analysis linearizes about.
    pub fn about(&self) -> About {
        self.about
    }

    /// Whether the model can be spun (it has a spin axis: `[initial] spin` or a driven
    /// revolute).
    pub fn can_spin(&self) -> bool {
        self.axis.is_some()
    }

    /// The modes at the model's own speeds (`None`) or with the spin and drives at `speed`
    /// (rad/s).
    pub fn modes(&self, speed: Option<f64>) -> Result<Modes, ModesError> {
        let mut beam = self.beam.clone();
        let mut initial = self.initial.clone();
        if let Some(s) = speed {
            let (axis, point) = self.axis.ok_or_else(|| {
                ModesError::Analysis(
                    "a speed needs a spinning model: an [initial] spin or a speed-driven \
                     [[revolute]]"
                        .into(),
                )
            })?;
            initial.spin = Some(Spin {
                axis: axis.into(),
                rate: s,
                point: point.into(),
            });
            for d in &mut beam.drives {
                d.speed = s;
            }
        }
        let spin = initial
            .spin
            .as_ref()
            .map(|s| Vector3::from(s.axis) * s.rate);
        let spin = spin
            .or_else(|| beam.drives.first().map(|d| d.angular_velocity(0.0)))
            .filter(|w| w.norm() > 0.0);
        if spin.is_some() && off_axis(&beam, &initial, &self.axis) {
            return Err(ModesError::Analysis(
                "the model spins with nodes off the spin axis (a structure turning about an \
                 axis, like a rotor blade): only bodies of revolution spinning on their axis \
                 (rotors) are analysed while spinning"
                    .into(),
            ));
        }
        let velocities = initial_velocities(&beam, &initial);
        let mut system = BeamDynamics::new(beam);
        system.set_damping(self.damping);
        let y = system.initial_state(&velocities);
        let first_order = linearize(&mut system, 0.0, &y)?;
        let modes = eigen::modes(&first_order)?;
        let beam = system.model().clone();
        let scale = modes
            .iter()
            .map(|m| m.eigenvalue.norm())
            .fold(0.0, f64::max);
        let classifier = Classifier::new(&beam, spin);
        let modes = modes
            .into_iter()
            .map(|mode| NamedMode {
                name: classifier.name(&beam, &mode, scale),
                mode,
            })
            .collect();
        Ok(Modes {
            speed: spin.map_or(0.0, |w| w.norm()),
            modes,
            beam,
        })
    }
}

/// Whether a node of `beam` lies off the spin axis (farther than 1e-9 of the beam's length).
fn off_axis(
    beam: &BeamModel,
    initial: &Initial,
    axis: &Option<(Vector3<f64>, Vector3<f64>)>,
) -> bool {
    let (a, p) = match (&initial.spin, axis) {
        (Some(s), _) => (Vector3::from(s.axis), Vector3::from(s.point)),
        (None, Some(ap)) => *ap,
        (None, None) => return false,
    };
    let a = a.normalize();
    let tol = 1e-9 * beam.geometry().length.max(1.0);
    beam.state().x.iter().any(|x| {
        let r = x - p;
        (r - a * a.dot(&r)).norm() > tol
    })
}
