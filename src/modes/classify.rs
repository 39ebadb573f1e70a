//! Names of the modes from their kinetic energy: each node's motion [δx; δθ] in its section
//! frame (x1 along the beam), weighted by the node's diagonal mass block (beam elements'
//! consistent mass and rigid bodies): axial m |δx₁|², bending in the x1-x2 plane
//! m |δx₂|² + J₃₃ |δθ₃|², bending in the x1-x3 plane m |δx₃|² + J₂₂ |δθ₂|², torsion
//! J₁₁ |δθ₁|²; the largest names the mode. A spinning model's bending modes also get their
//! whirl, from the sense in which the nodes' centres orbit the spin axis a: for the motion
//! Re(p e^{iωt}) of a node in the plane (e₂, e₃) normal to a (e₂ × e₃ = a), the mean angular
//! momentum about a is ∝ ω Im(p₂ p̄₃); summed over the nodes with their masses against
//! Σ m |p|² / 2, forward whirl above +0.2 (the same sense as the spin), backward below −0.2.

use super::eigen::{Mode, RIGID};
use crate::beam::assembly::BeamModel;
use faer::c64;
use nalgebra::{Matrix3, Matrix6, Vector3};
use std::fmt;

/// What kind of motion dominates a mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// λ ≈ 0: a rigid-body motion (or a mechanism).
    Rigid,
    /// Extension along x1.
    Axial,
    /// Rotation about x1.
    Torsion,
    /// Bending in the x1-x2 plane (δx₂, δθ₃).
    Bending12,
    /// Bending in the x1-x3 plane (δx₃, δθ₂).
    Bending13,
}

/// The sense of a bending mode's whirl relative to the spin.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Whirl {
    /// The centres orbit in the sense of the spin.
    Forward,
    /// Against it.
    Backward,
}

/// A mode's name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ModeName {
    /// The dominant motion.
    pub kind: Kind,
    /// The whirl of a bending mode of a spinning model (none: not whirling, or no spin).
    pub whirl: Option<Whirl>,
}

impl fmt::Display for ModeName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.kind, self.whirl) {
            (Kind::Bending12 | Kind::Bending13, Some(Whirl::Forward)) => {
                f.write_str("bending, forward whirl")
            }
            (Kind::Bending12 | Kind::Bending13, Some(Whirl::Backward)) => {
                f.write_str("bending, backward whirl")
            }
            (Kind::Rigid, _) => f.write_str("rigid"),
            (Kind::Axial, _) => f.write_str("axial"),
            (Kind::Torsion, _) => f.write_str("torsion"),
            (Kind::Bending12, None) => f.write_str("bending x1-x2"),
            (Kind::Bending13, None) => f.write_str("bending x1-x3"),
        }
    }
}

/// The whirl ratio beyond which a bending mode whirls.
const WHIRL_RATIO: f64 = 0.2;

/// Per node: its section frame and diagonal mass block, to name the modes of one model.
pub struct Classifier {
    /// Section frame (columns x1, x2, x3) of each node; a joint node takes its nearest beam
    /// node's (the identity without a beam).
    frames: Vec<Matrix3<f64>>,
    /// Diagonal 6×6 mass block of each node (global components).
    masses: Vec<Matrix6<f64>>,
    /// The spin (rad/s, inertial) whose whirl is named.
    spin: Option<Vector3<f64>>,
}

impl Classifier {
    /// The classifier of `model` at its current state; `spin`: the angular velocity of a
    /// spinning model, in whose sense the whirl is named (none: no whirl names).
    pub fn new(model: &BeamModel, spin: Option<Vector3<f64>>) -> Self {
        let nodes = model.state().x.len();
        let mut masses = vec![Matrix6::zeros(); nodes];
        let mut frames: Vec<Option<Matrix3<f64>>> = vec![None; nodes];
        for (e, el) in model.elements.iter().enumerate() {
            let es = model.element_state(e);
            let m = el.mass_matrix(es.nodal());
            let idx = &model.geometry.elements[e].nodes;
            let order = (idx.len() - 1).max(1) as f64;
            for (k, &node) in idx.iter().enumerate() {
                masses[node] += Matrix6::from_fn(|i, j| m[(6 * k + i, 6 * k + j)]);
                if frames[node].is_none() {
                    frames[node] = Some(model.reference_frame_at(e, -1.0 + 2.0 * k as f64 / order));
                }
            }
        }
        for b in &model.bodies {
            masses[b.node] += b.mass_block(&model.state().c[b.node]);
        }
        let x0 = &model.geometry.nodes;
        let beam_nodes: Vec<usize> = (0..nodes).filter(|&i| frames[i].is_some()).collect();
        let frames = (0..nodes)
            .map(|i| {
                frames[i].unwrap_or_else(|| {
                    beam_nodes
                        .iter()
                        .min_by(|&&a, &&b| {
                            (x0[a] - x0[i]).norm().total_cmp(&(x0[b] - x0[i]).norm())
                        })
                        .and_then(|&j| frames[j])
                        .unwrap_or_else(Matrix3::identity)
                })
            })
            .collect();
        Classifier {
            frames,
            masses,
            spin: spin.filter(|w| w.norm() > 0.0),
        }
    }

    /// The name of `mode` of `model` (the model this classifier was made for); `scale`: the
    /// largest |λ| of the model's modes, against which λ ≈ 0 is judged.
    pub fn name(&self, model: &BeamModel, mode: &Mode, scale: f64) -> ModeName {
        if mode.eigenvalue.norm() <= RIGID * scale {
            return ModeName {
                kind: Kind::Rigid,
                whirl: None,
            };
        }
        let re: Vec<f64> = mode.shape.iter().map(|v| v.re).collect();
        let im: Vec<f64> = mode.shape.iter().map(|v| v.im).collect();
        let (re, im) = (model.nodal_increments(&re), model.nodal_increments(&im));
        let mut energy = [0.0; 4];
        let (mut orbit, mut radial) = (0.0, 0.0);
        let axes = self.spin.map(|w| {
            let a = w.normalize();
            let e2 = a
                .cross(&Vector3::x())
                .try_normalize(1e-6)
                .unwrap_or_else(|| a.cross(&Vector3::y()).normalize());
            (e2, a.cross(&e2))
        });
        for (node, (r, i)) in re.iter().zip(&im).enumerate() {
            let v = |off: usize| Vector3::from_fn(|a, _| c64::new(r[off + a], i[off + a]));
            let (dx, dth) = (v(0), v(3));
            let frame = &self.frames[node];
            let local = |d: &Vector3<c64>, k: usize| {
                let e = frame.column(k);
                d[0] * e[0] + d[1] * e[1] + d[2] * e[2]
            };
            let m = &self.masses[node];
            let mass = (m[(0, 0)] + m[(1, 1)] + m[(2, 2)]) / 3.0;
            let j = frame.transpose() * m.fixed_view::<3, 3>(3, 3) * frame;
            let t: [c64; 3] = std::array::from_fn(|k| local(&dx, k));
            let q: [c64; 3] = std::array::from_fn(|k| local(&dth, k));
            energy[0] += mass * t[0].norm_sqr();
            energy[1] += j[(0, 0)] * q[0].norm_sqr();
            energy[2] += mass * t[1].norm_sqr() + j[(2, 2)] * q[2].norm_sqr();
            energy[3] += mass * t[2].norm_sqr() + j[(1, 1)] * q[1].norm_sqr();
            if let Some((e2, e3)) = axes {
                let p2 = dx[0] * e2[0] + dx[1] * e2[1] + dx[2] * e2[2];
                let p3 = dx[0] * e3[0] + dx[1] * e3[1] + dx[2] * e3[2];
                orbit += mass * (p2 * p3.conj()).im;
                radial += mass * (p2.norm_sqr() + p3.norm_sqr());
            }
        }
        let largest = (0..4)
            .max_by(|&a, &b| energy[a].total_cmp(&energy[b]))
            .unwrap_or(0);
        let kind = [Kind::Axial, Kind::Torsion, Kind::Bending12, Kind::Bending13][largest];
        let bending = matches!(kind, Kind::Bending12 | Kind::Bending13);
        let whirl = if bending && axes.is_some() && radial > 0.0 {
            let ratio = 2.0 * orbit / radial * mode.eigenvalue.im.signum();
            if ratio > WHIRL_RATIO {
                Some(Whirl::Forward)
            } else if ratio < -WHIRL_RATIO {
                Some(Whirl::Backward)
            } else {
                None
            }
        } else {
            None
        };
        ModeName { kind, whirl }
    }
}
