//! Model parts attached to the beam's nodes: supports (which dofs are held, in which basis)
//! and point loads (dead or follower), distributed consistently to the nodes of the element
//! that contains their station.

use nalgebra::{Matrix3, Vector3};

/// The dofs of one node that a support holds, in a local basis: translations in the inertial
/// frame; rotation increments (spatial) in the basis `rotation_basis` (columns), so that a
/// hinge about `a` holds the two components normal to `a`.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeConstraint {
    /// Global node index.
    pub node: usize,
    /// Held components: [u1, u2, u3, θ_b1, θ_b2, θ_b3] (θ in `rotation_basis`).
    pub held: [bool; 6],
    /// Orthonormal basis of the rotation dofs (identity unless a hinge).
    pub rotation_basis: Matrix3<f64>,
}

impl NodeConstraint {
    /// All six dofs held.
    pub fn clamp(node: usize) -> Self {
        NodeConstraint {
            node,
            held: [true; 6],
            rotation_basis: Matrix3::identity(),
        }
    }

    /// The three displacements held.
    pub fn pin(node: usize) -> Self {
        NodeConstraint {
            node,
            held: [true, true, true, false, false, false],
            rotation_basis: Matrix3::identity(),
        }
    }

    /// Displacements and the rotations about the axes normal to `axis` held: the section may
    /// only turn about `axis` (a fixed inertial direction; spatial increments keep it fixed).
    pub fn hinge(node: usize, axis: &Vector3<f64>) -> Self {
        let a = axis.normalize();
        // any unit vector normal to a, then the third by the cross product
        let trial = if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let p = (trial - a * a.dot(&trial)).normalize();
        let q = a.cross(&p);
        NodeConstraint {
            node,
            held: [true, true, true, false, true, true],
            rotation_basis: Matrix3::from_columns(&[a, p, q]),
        }
    }

    /// The listed inertial components held (0..3 displacements, 3..6 rotations).
    pub fn components(node: usize, held: [bool; 6]) -> Self {
        NodeConstraint {
            node,
            held,
            rotation_basis: Matrix3::identity(),
        }
    }
}

/// A force and moment shared by nodes with weights: a point load at a station with the
/// weights N_i(ξ) of its element (summing to 1), or a load per unit length with the weights
/// ∫ N_i ds over its span (the consistent nodal loads of the test functions of eq. 33).
#[derive(Clone, Debug, PartialEq)]
pub struct PointLoad {
    /// (node, weight) pairs.
    pub nodes: Vec<(usize, f64)>,
    /// Force (N): inertial components if dead, components in the undeformed section frame
    /// rotated with the nodes if follower.
    pub force: Vector3<f64>,
    /// Moment (N·m), as the force.
    pub moment: Vector3<f64>,
    /// Whether the load turns with the section (F = R F0).
    pub follower: bool,
}
