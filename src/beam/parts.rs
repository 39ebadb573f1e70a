//! Model parts attached to the beam's nodes: supports and revolute joints (which dofs are
//! held, in which basis), driven joints (rotations prescribed in time), point loads (dead or
//! follower, optionally scaled by a time law), distributed consistently to the nodes of the
//! element that contains their station, and rigid bodies.

use crate::time_law::TimeLaw;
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

    /// A revolute joint to the ground about `axis`: the rotations about the axes normal to
    /// it held, the displacements free (bearings are springs); `driven` holds the rotation
    /// about the axis as well (it is prescribed, see [`DrivePart`]).
    pub fn revolute(node: usize, axis: &Vector3<f64>, driven: bool) -> Self {
        let mut c = Self::hinge(node, axis);
        c.held = [false, false, false, driven, true, true];
        c
    }

    /// Whether any rotation component is held.
    fn holds_rotation(&self) -> bool {
        self.held[3..].iter().any(|&h| h)
    }

    /// The union of two constraints on the same node: the held components of both, in the
    /// rotation basis of the one holding rotations. `None` when both hold some but not all
    /// rotations in different bases (no common basis describes the union).
    pub fn merged(&self, other: &NodeConstraint) -> Option<NodeConstraint> {
        let mut held = self.held;
        for (h, &o) in held.iter_mut().zip(&other.held) {
            *h |= o;
        }
        let all = |c: &NodeConstraint| c.held[3..].iter().all(|&h| h);
        let rotation_basis = if !other.holds_rotation() || all(self) {
            self.rotation_basis
        } else if !self.holds_rotation()
            || all(other)
            || (self.rotation_basis - other.rotation_basis).norm() < 1e-12
        {
            other.rotation_basis
        } else {
            return None;
        };
        Some(NodeConstraint {
            node: self.node,
            held,
            rotation_basis,
        })
    }
}

/// A revolute joint driven at a prescribed speed: the node's rotation is the rotation about
/// the fixed (inertial) unit `axis` by the angle φ(t) = Ω ∫₀ᵗ s dτ, with ω = Ω s(t) a and
/// α = Ω ṡ(t) a, Ω = `speed`, s the time law (1 without one). All three rotation dofs of the
/// node are held; the node's rotation is set from φ(t) whenever the time changes.
#[derive(Clone, Debug, PartialEq)]
pub struct DrivePart {
    /// Global node.
    pub node: usize,
    /// Unit axis.
    pub axis: Vector3<f64>,
    /// Speed Ω (rad/s).
    pub speed: f64,
    /// Time law of the speed.
    pub law: Option<TimeLaw>,
}

impl DrivePart {
    /// φ(t).
    pub fn angle(&self, t: f64) -> f64 {
        self.speed * self.law.as_ref().map_or(t, |l| l.integral(t))
    }

    /// The node's rotation R(t) (WM parameters).
    pub fn rotation(&self, t: f64) -> Vector3<f64> {
        crate::rotation::from_rotation_vector(&(self.axis * self.angle(t)))
    }

    /// ω(t).
    pub fn angular_velocity(&self, t: f64) -> Vector3<f64> {
        self.axis * (self.speed * self.law.as_ref().map_or(1.0, |l| l.value(t)))
    }

    /// α(t).
    pub fn angular_acceleration(&self, t: f64) -> Vector3<f64> {
        self.axis * (self.speed * self.law.as_ref().map_or(0.0, |l| l.rate(t)))
    }
}

/// A motion-driven support's node: the held inertial components of its displacement are
/// x = X0 + u(t), and with its rotation held (all three components) R(t); the free components
/// evolve as unknowns. The values ([`PrescribedMotion`]) are set from the FMU inputs and
/// imposed whenever the state or the time is set.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionPart {
    /// Global node.
    pub node: usize,
    /// The driven components [u1, u2, u3, θ1, θ2, θ3] (the rotations all or none).
    pub held: [bool; 6],
    /// The prescribed motion (only the held components act).
    pub value: PrescribedMotion,
}

/// A prescribed motion over a communication step from its start `start` = t_k: the
/// displacement is the quadratic u(t) = u_k + v_k τ + a_k τ²/2, τ = t − t_k, and the rotation
/// R(t) = exp(φ̃(τ)) exp(θ̃_k) with the spatial rotation vector φ(τ) = ω_k τ + α_k τ²/2, whose
/// angular velocity and acceleration are those of [`crate::rotation::angular_rates`]
/// (ω(t_k) = ω_k, α(t_k) = α_k; about a fixed axis exactly ω_k + α_k τ and α_k). In statics
/// the rates are zero and the motion is (u_k, θ_k).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PrescribedMotion {
    /// u_k (m).
    pub displacement: Vector3<f64>,
    /// v_k (m/s).
    pub velocity: Vector3<f64>,
    /// a_k (m/s²).
    pub acceleration: Vector3<f64>,
    /// θ_k, the rotation vector at t_k (rad).
    pub rotation: Vector3<f64>,
    /// ω_k, spatial (rad/s).
    pub angular_velocity: Vector3<f64>,
    /// α_k (rad/s²).
    pub angular_acceleration: Vector3<f64>,
    /// t_k (s).
    pub start: f64,
}

impl PrescribedMotion {
    /// (u, u̇, ü) at time t.
    pub fn translation(&self, t: f64) -> [Vector3<f64>; 3] {
        let tau = t - self.start;
        let a = self.acceleration;
        let v = self.velocity + a * tau;
        [self.displacement + (self.velocity + v) * (0.5 * tau), v, a]
    }

    /// The rotation R(t) (WM parameters) with its spatial ω and α at time t.
    pub fn rotation(&self, t: f64) -> [Vector3<f64>; 3] {
        use crate::rotation::{angular_rates, compose, from_rotation_vector};
        let tau = t - self.start;
        let alpha = self.angular_acceleration;
        let rate = self.angular_velocity + alpha * tau;
        let phi = (self.angular_velocity + rate) * (0.5 * tau);
        let (w, a) = angular_rates(&phi, &rate, &alpha);
        let start = from_rotation_vector(&self.rotation);
        // (statics, and every step's start: R(t_k) exactly)
        let c = if phi == Vector3::zeros() {
            start
        } else {
            compose(&from_rotation_vector(&phi), &start)
        };
        [c, w, a]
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
    /// The time law s(t) scaling force and moment (applied: s(t) F, s(t) M); none: s = 1.
    pub time: Option<TimeLaw>,
}

impl PointLoad {
    /// The factor s(t) of the time law at `t`.
    pub fn factor(&self, t: f64) -> f64 {
        self.time.as_ref().map_or(1.0, |l| l.value(t))
    }
}

/// A rigid body attached to a node: its mass, the first moment η* = m d and the inertia ι*
/// about the node (ι* = J + m (|d|² I − d dᵀ), Huygens–Steiner), in the node's undeformed
/// section frame R0; the same inertial forces as a section (eq. 38), concentrated:
///   f = m a + α × η + ω × (ω × η),   m = η × a + ι α + ω × (ι ω),
/// with η = Λ η*, ι = Λ ι* Λᵀ, Λ = R R0, a the node's acceleration minus gravity.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBodyPart {
    /// Global node.
    pub node: usize,
    /// Mass.
    pub mass: f64,
    /// η* = m d.
    pub eta: Vector3<f64>,
    /// ι* about the node.
    pub iota: Matrix3<f64>,
    /// The node's undeformed section frame.
    pub frame0: Matrix3<f64>,
}

impl RigidBodyPart {
    /// A body of `mass`, inertia `j` about its mass centre and mass-centre offset `d` (both in
    /// the section frame `frame0` of `node`).
    pub fn new(
        node: usize,
        mass: f64,
        j: Matrix3<f64>,
        d: Vector3<f64>,
        frame0: Matrix3<f64>,
    ) -> Self {
        let iota = j + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * mass;
        RigidBodyPart {
            node,
            mass,
            eta: d * mass,
            iota,
            frame0,
        }
    }

    /// Inertial force and moment [f; m] for the node rotation `c` (R), angular velocity
    /// `omega`, acceleration minus gravity `acc` and angular acceleration `alpha`.
    pub fn forces<T: nalgebra::RealField + Copy>(
        &self,
        c: &Vector3<T>,
        omega: &Vector3<T>,
        acc: &Vector3<T>,
        alpha: &Vector3<T>,
    ) -> [T; 6] {
        let k = |x: f64| -> T { nalgebra::convert(x) };
        let frame = crate::rotation::rotation_matrix(c) * self.frame0.map(k);
        let eta = frame * self.eta.map(k);
        let iota = frame * self.iota.map(k) * frame.transpose();
        let f = acc * k(self.mass) + alpha.cross(&eta) + omega.cross(&omega.cross(&eta));
        let m = eta.cross(acc) + iota * alpha + omega.cross(&(iota * omega));
        [f[0], f[1], f[2], m[0], m[1], m[2]]
    }

    /// The 6×6 mass block [[m I, η̃ᵀ], [η̃, ι]] at the node rotation `c`.
    pub fn mass_block(&self, c: &Vector3<f64>) -> nalgebra::Matrix6<f64> {
        let frame = crate::rotation::rotation_matrix(c) * self.frame0;
        let et = crate::rotation::skew(&(frame * self.eta));
        let mut m = nalgebra::Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * self.mass));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&et.transpose());
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&et);
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(frame * self.iota * frame.transpose()));
        m
    }

    /// ∂[f; m]/∂θ (spatial rotation increment) and ∂[f; m]/∂ω, each 6×3, by dual numbers.
    pub fn tangents(
        &self,
        c: &Vector3<f64>,
        omega: &Vector3<f64>,
        acc: &Vector3<f64>,
        alpha: &Vector3<f64>,
    ) -> (nalgebra::SMatrix<f64, 6, 3>, nalgebra::SMatrix<f64, 6, 3>) {
        use num_dual::Dual64;
        let lift = |v: &Vector3<f64>| v.map(Dual64::from_re);
        let (cd, wd, ad, ald) = (lift(c), lift(omega), lift(acc), lift(alpha));
        let mut d_theta = nalgebra::SMatrix::<f64, 6, 3>::zeros();
        let mut d_omega = nalgebra::SMatrix::<f64, 6, 3>::zeros();
        for a in 0..3 {
            let mut d = Vector3::<Dual64>::zeros();
            d[a].eps = 1.0;
            let f = self.forces(&crate::rotation::compose(&d, &cd), &wd, &ad, &ald);
            let mut w = wd;
            w[a].eps = 1.0;
            let g = self.forces(&cd, &w, &ad, &ald);
            for r in 0..6 {
                d_theta[(r, a)] = f[r].eps;
                d_omega[(r, a)] = g[r].eps;
            }
        }
        (d_theta, d_omega)
    }
}
