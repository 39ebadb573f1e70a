//! The assembled beam: elements on shared nodes, the nodal state (positions and rotations),
//! supports and point loads; residual r(x, λ) = f_int(x) − λ f_ext(x) over the free dofs, its
//! tangent, and the update of the state by an increment.
//!
//! Dofs per node: displacement increments (inertial) and spatial rotation increments δθ
//! (R ← exp(δθ̃) R), in the node's constraint basis; held components are removed.

use super::element::{BeamElement, NodalState, SectionState, MAX_NODES};
use super::geometry::BeamGeometry;
use super::parts::{
    DrivePart, MotionPart, NodeConstraint, PointLoad, PrescribedMotion, RigidBodyPart,
};
use super::spring::{EndState, SpringPart};
use crate::rotation::{compose, from_rotation_vector, rotation_matrix, skew};
use faer::sparse::{SparseColMat, Triplet};
use nalgebra::{Matrix3, Vector3};

/// One element's nodal positions and rotations, element-local order, on the stack.
pub(crate) struct ElementState {
    x: [Vector3<f64>; MAX_NODES],
    c: [Vector3<f64>; MAX_NODES],
    nodes: usize,
}

impl ElementState {
    /// As the element's [`NodalState`].
    pub(crate) fn nodal(&self) -> NodalState<'_> {
        NodalState {
            x: &self.x[..self.nodes],
            c: &self.c[..self.nodes],
        }
    }
}

/// The nodal state: positions and rotations (WM parameters of R from the undeformed frame).
#[derive(Debug, Default, PartialEq)]
pub struct BeamState {
    /// Node positions x_i.
    pub x: Vec<Vector3<f64>>,
    /// Node rotations R_i (|c| ≤ 4).
    pub c: Vec<Vector3<f64>>,
}

impl Clone for BeamState {
    fn clone(&self) -> Self {
        Self {
            x: self.x.clone(),
            c: self.c.clone(),
        }
    }

    /// Into the vectors of `self` (no allocation at the same node count).
    fn clone_from(&mut self, source: &Self) {
        self.x.clone_from(&source.x);
        self.c.clone_from(&source.c);
    }
}

/// [`BeamModel::row`] of the nodes' free-dof indices `free` and bases `basis`.
fn rows(free: &[[usize; 6]], basis: &[Matrix3<f64>]) -> Vec<Option<usize>> {
    free.iter()
        .zip(basis)
        .map(|(f, b)| {
            let in_a_row = f[0] != HELD && (1..6).all(|a| f[a] == f[0] + a);
            (in_a_row && *b == Matrix3::identity()).then_some(f[0])
        })
        .collect()
}

/// The assembled beam.
#[derive(Clone, Debug)]
pub struct BeamModel {
    pub(crate) geometry: BeamGeometry,
    pub(crate) elements: Vec<BeamElement>,
    /// Per node: the free-dof index of each of its 6 components (`HELD` if held).
    pub(crate) free: Vec<[usize; 6]>,
    /// Per node: the rotation-dof basis.
    pub(crate) basis: Vec<Matrix3<f64>>,
    /// Per node: the index of its first dof if all six are free, numbered in a row, in the
    /// identity basis (most nodes: their values are then a contiguous slice).
    pub(crate) row: Vec<Option<usize>>,
    pub(crate) n_free: usize,
    loads: Vec<PointLoad>,
    pub(crate) bodies: Vec<RigidBodyPart>,
    pub(crate) springs: Vec<SpringPart>,
    /// Gravitational acceleration (inertial).
    pub(crate) gravity: Vector3<f64>,
    /// Driven joints: nodes whose rotation is a function of time.
    pub(crate) drives: Vec<DrivePart>,
    /// Motion-driven supports: nodes whose held dofs take prescribed values.
    pub(crate) motions: Vec<MotionPart>,
    /// The time of the loads' time laws and of the drives.
    time: f64,
    state: BeamState,
}

/// Residual, tangent and reference load over the free dofs.
pub struct Linearization {
    /// r = f_int − λ f_ext.
    pub residual: Vec<f64>,
    /// ∂r/∂x.
    pub tangent: SparseColMat<usize, f64>,
    /// f_ext at λ = 1 (∂r/∂λ = −f_ext).
    pub load: Vec<f64>,
}

/// Marks a held component in `BeamModel::free`.
pub(crate) const HELD: usize = usize::MAX;

/// An entry of a free-dof sparse matrix.
pub(crate) type FreeTriplet = Triplet<usize, usize, f64>;

/// Velocities ẋ and ω of every node.
pub(crate) type NodalVelocities<'a> = (&'a [Vector3<f64>], &'a [Vector3<f64>]);

/// A follower load's derivative at a node: (node, ∂force/∂θ, ∂moment/∂θ).
pub(crate) type FollowerBlock = (usize, Matrix3<f64>, Matrix3<f64>);

impl BeamModel {
    /// Assembles `elements` (one per geometry element) with the supports and loads. A node
    /// may appear in several constraints: the held components are united, the rotation basis
    /// is that of the last constraint holding a rotation (see [`NodeConstraint::merged`] for
    /// a checked union). The geometry's nodes beyond the elements' are joint nodes.
    pub fn new(
        geometry: BeamGeometry,
        elements: Vec<BeamElement>,
        constraints: &[NodeConstraint],
        loads: Vec<PointLoad>,
    ) -> Self {
        let n = geometry.nodes.len();
        let mut held = vec![[false; 6]; n];
        let mut basis = vec![Matrix3::identity(); n];
        for c in constraints {
            for (h, &v) in held[c.node].iter_mut().zip(&c.held) {
                *h |= v;
            }
            if c.held[3..].iter().any(|&h| h) {
                basis[c.node] = c.rotation_basis;
            }
        }
        let mut free = vec![[HELD; 6]; n];
        let mut next = 0;
        for (f, h) in free.iter_mut().zip(&held) {
            for a in 0..6 {
                if !h[a] {
                    f[a] = next;
                    next += 1;
                }
            }
        }
        let state = BeamState {
            x: geometry.nodes.clone(),
            c: vec![Vector3::zeros(); n],
        };
        BeamModel {
            geometry,
            elements,
            row: rows(&free, &basis),
            free,
            basis,
            n_free: next,
            loads,
            bodies: Vec::new(),
            springs: Vec::new(),
            gravity: Vector3::zeros(),
            drives: Vec::new(),
            motions: Vec::new(),
            time: 0.0,
            state,
        }
    }

    /// Adds driven joints (their nodes' rotation dofs must be held).
    pub fn set_drives(&mut self, drives: Vec<DrivePart>) {
        self.drives = drives;
        self.apply_drives();
    }

    /// The time of the time laws and drives.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Sets the time: the loads' time laws and the driven rotations follow it.
    pub fn set_time(&mut self, t: f64) {
        self.time = t;
        self.apply_drives();
    }

    /// Whether the model depends on time (time laws or drives).
    pub fn depends_on_time(&self) -> bool {
        !self.drives.is_empty() || self.loads.iter().any(|l| l.time.is_some())
    }

    /// Adds motion-driven supports (their held dofs must be held by the constraints).
    pub fn set_motions(&mut self, motions: Vec<MotionPart>) {
        self.motions = motions;
        self.apply_drives();
    }

    /// The motion-driven supports.
    pub fn motions(&self) -> &[MotionPart] {
        &self.motions
    }

    /// Sets the prescribed motion of motion support `k` and imposes it on the state at the
    /// model's time (the free dofs keep their values).
    pub fn set_motion(&mut self, k: usize, value: PrescribedMotion) {
        if let Some(m) = self.motions.get_mut(k) {
            m.value = value;
        }
        self.apply_drives();
    }

    /// Sets the driven nodes' rotations to their values at the current time, and the held
    /// dofs of the motion-driven supports to their prescribed values.
    fn apply_drives(&mut self) {
        for d in &self.drives {
            self.state.c[d.node] = d.rotation(self.time);
        }
        for m in &self.motions {
            let x0 = self.geometry.nodes[m.node];
            let [u, ..] = m.value.translation(self.time);
            for a in 0..3 {
                if m.held[a] {
                    self.state.x[m.node][a] = x0[a] + u[a];
                }
            }
            if m.held[3] {
                self.state.c[m.node] = m.value.rotation(self.time)[0];
            }
        }
    }

    /// The end states of spring `sp` at the current positions and rotations, with the nodal
    /// velocities `rates` (v, ω per node; none: at rest). A ground end sits at the other
    /// end's reference position.
    pub(crate) fn spring_ends(
        &self,
        sp: &SpringPart,
        rates: Option<NodalVelocities<'_>>,
    ) -> (EndState<f64>, EndState<f64>) {
        let zero = Vector3::zeros();
        let end = |n: usize| EndState {
            x: self.state.x[n],
            c: self.state.c[n],
            v: rates.map_or(zero, |r| r.0[n]),
            w: rates.map_or(zero, |r| r.1[n]),
        };
        let a = match sp.a {
            Some(n) => end(n),
            None => EndState {
                x: self.geometry.nodes[sp.b],
                c: zero,
                v: zero,
                w: zero,
            },
        };
        (a, end(sp.b))
    }

    /// Scatters a spring's end forces [f_a, m_a, f_b, m_b] to node-wise 6-vectors.
    pub(crate) fn spring_nodes(sp: &SpringPart, f: &[f64; 12]) -> [(Option<usize>, [f64; 6]); 2] {
        let half = |k: usize| -> [f64; 6] { std::array::from_fn(|i| f[6 * k + i]) };
        [(sp.a, half(0)), (Some(sp.b), half(1))]
    }

    /// The static spring stiffness ∂f/∂(u, θ) as free-dof triplets.
    pub(crate) fn spring_stiffness(&self, out: &mut Vec<FreeTriplet>) {
        for sp in &self.springs {
            let (a, b) = self.spring_ends(sp, None);
            let (kt, _) = sp.tangents(&a, &b);
            let nodes = [sp.a, Some(sp.b)];
            for (kr, nr) in nodes.iter().enumerate() {
                for (kc, nc) in nodes.iter().enumerate() {
                    if let (Some(nr), Some(nc)) = (nr, nc) {
                        let block = nalgebra::Matrix6::from_fn(|i, j| kt[(6 * kr + i, 6 * kc + j)]);
                        self.push_block(*nr, *nc, &block, out);
                    }
                }
            }
        }
    }

    /// Adds rigid bodies and gravity (acting on the beam and the bodies).
    pub fn set_inertia_parts(&mut self, bodies: Vec<RigidBodyPart>, gravity: Vector3<f64>) {
        self.bodies = bodies;
        self.gravity = gravity;
    }

    /// The round-off level of a Newton correction: 1e-12 of the largest coordinate (plus 1
    /// for the rotation parameters), below which corrections are noise.
    pub fn increment_floor(&self) -> f64 {
        let x_max = self.state.x.iter().map(|x| x.norm()).fold(0.0, f64::max);
        1e-12 * (x_max + self.geometry.length + 1.0)
    }

    /// Adds springs (between nodes or to the ground).
    pub fn set_springs(&mut self, springs: Vec<SpringPart>) {
        self.springs = springs;
    }

    /// Spring forces (static: no velocity) added to `r`, and with `tangent` their stiffness.
    fn add_springs(&self, r: &mut [f64], triplets: Option<&mut Vec<FreeTriplet>>) {
        for sp in &self.springs {
            let (a, b) = self.spring_ends(sp, None);
            for (node, f) in Self::spring_nodes(sp, &sp.forces(&a, &b)) {
                if let Some(n) = node {
                    self.scatter(n, &f, r);
                }
            }
        }
        if let Some(t) = triplets {
            self.spring_stiffness(t);
        }
    }

    /// Inertial forces of the static gravity field, f_I with ẍ = −g (gravity load = −f_I),
    /// node-wise, and with `tangent` their rotation derivatives as free-dof triplets.
    fn gravity_terms(&self, tangent: bool) -> (Vec<[f64; 6]>, Vec<FreeTriplet>) {
        let nodes = self.state.x.len();
        let mut f = vec![[0.0; 6]; nodes];
        let mut triplets = Vec::new();
        if self.gravity == Vector3::zeros() {
            return (f, triplets);
        }
        let g = -self.gravity;
        for (e, el) in self.elements.iter().enumerate() {
            let idx = &self.geometry.elements[e].nodes;
            let es = self.element_state(e);
            let st = es.nodal();
            let zero = vec![Vector3::zeros(); idx.len()];
            let acc = vec![g; idx.len()];
            let fi = el.inertial_forces(st, &zero, &acc, &zero);
            for (k, &node) in idx.iter().enumerate() {
                for a in 0..6 {
                    f[node][a] += fi[6 * k + a];
                }
            }
            if tangent {
                let (dt, _) = el.inertia_tangent(st, &zero, &acc, &zero);
                for (kr, &nr) in idx.iter().enumerate() {
                    for (kc, &nc) in idx.iter().enumerate() {
                        let mut block = nalgebra::Matrix6::zeros();
                        for i in 0..6 {
                            for j in 0..3 {
                                block[(i, 3 + j)] = dt[(6 * kr + i, 3 * kc + j)];
                            }
                        }
                        self.push_block(nr, nc, &block, &mut triplets);
                    }
                }
            }
        }
        let zero = Vector3::zeros();
        for b in &self.bodies {
            let c = self.state.c[b.node];
            let fb = b.forces(&c, &zero, &g, &zero);
            for a in 0..6 {
                f[b.node][a] += fb[a];
            }
            if tangent {
                let (dt, _) = b.tangents(&c, &zero, &g, &zero);
                let mut block = nalgebra::Matrix6::zeros();
                block.fixed_view_mut::<6, 3>(0, 3).copy_from(&dt);
                self.push_block(b.node, b.node, &block, &mut triplets);
            }
        }
        (f, triplets)
    }

    /// Number of free dofs.
    pub fn dofs(&self) -> usize {
        self.n_free
    }

    /// The round-off level of the residual norm: x′ = Σ N_i′ x_i carries a round-off of about
    /// ε p |x| / ℓ_e (|N_i′| ~ p/ℓ_e), the stiffest section term turns it into a force, summed
    /// over the dofs (×√n), with a safety factor of 2 (measured floors: 2.8e-7 for the
    /// roll-up model, 5.3e-6 for 40 quartic elements with EA = 1e7).
    pub fn residual_floor(&self) -> f64 {
        let c_max = self
            .elements
            .iter()
            .map(|e| e.stiffness().diagonal().max())
            .fold(0.0, f64::max);
        let x_max =
            self.state.x.iter().map(|x| x.norm()).fold(0.0, f64::max) + self.geometry.length;
        let (order, shortest) = self
            .geometry
            .elements
            .iter()
            .fold((1, f64::INFINITY), |acc, e| {
                (acc.0.max(e.nodes.len() - 1), acc.1.min(e.length))
            });
        2.0 * f64::EPSILON * c_max * x_max * order as f64 / shortest * (self.n_free as f64).sqrt()
    }

    /// The reference geometry.
    pub fn geometry(&self) -> &BeamGeometry {
        &self.geometry
    }

    /// The current nodal state.
    pub fn state(&self) -> &BeamState {
        &self.state
    }

    /// Takes the nodal state out (leaving it empty until the next [`set_state`](Self::set_state)),
    /// so that a caller can refill its vectors without allocating.
    pub(crate) fn take_state(&mut self) -> BeamState {
        std::mem::take(&mut self.state)
    }

    /// Sets the time and replaces the nodal state (the driven nodes take their prescribed
    /// rotations at `t`): [`set_time`](Self::set_time) then [`set_state`](Self::set_state),
    /// the drives applied once.
    pub(crate) fn set_time_and_state(&mut self, t: f64, s: BeamState) {
        self.time = t;
        self.set_state(s);
    }

    /// Replaces the nodal state (the driven nodes keep their prescribed rotations).
    pub fn set_state(&mut self, s: BeamState) {
        self.state = s;
        self.apply_drives();
    }

    /// The point loads (their values may be changed between evaluations).
    pub fn loads_mut(&mut self) -> &mut [PointLoad] {
        &mut self.loads
    }

    /// The positions and rotations of element `e`'s nodes (on the stack).
    pub(crate) fn element_state(&self, e: usize) -> ElementState {
        let nodes = &self.geometry.elements[e].nodes;
        let mut s = ElementState {
            x: [Vector3::zeros(); MAX_NODES],
            c: [Vector3::zeros(); MAX_NODES],
            nodes: nodes.len(),
        };
        for ((x, c), &i) in s.x.iter_mut().zip(s.c.iter_mut()).zip(nodes) {
            (*x, *c) = (self.state.x[i], self.state.c[i]);
        }
        s
    }

    /// The section state at element `e`, ξ.
    pub fn section_at(&self, e: usize, xi: f64) -> SectionState<f64> {
        self.elements[e].section_at(self.element_state(e).nodal(), xi)
    }

    /// The section frame at element `e`, ξ: that of [`section_at`](Self::section_at) alone.
    pub fn frame_at(&self, e: usize, xi: f64) -> Matrix3<f64> {
        let nodes = &self.geometry.elements[e].nodes;
        let mut c = [Vector3::zeros(); MAX_NODES];
        for (ci, &i) in c.iter_mut().zip(nodes) {
            *ci = self.state.c[i];
        }
        self.elements[e].frame_at(&c[..nodes.len()], xi)
    }

    /// The undeformed section frame at element `e`, ξ.
    pub fn reference_frame_at(&self, e: usize, xi: f64) -> Matrix3<f64> {
        self.elements[e].reference_frame_at(xi)
    }

    /// Maps a node's 6-vector (inertial force, spatial moment) to its free dofs.
    pub(crate) fn scatter(&self, node: usize, v6: &[f64; 6], out: &mut [f64]) {
        if let Some(f) = self.row[node] {
            for (o, v) in out[f..f + 6].iter_mut().zip(v6) {
                *o += v;
            }
            return;
        }
        let b = &self.basis[node];
        let m = b.transpose() * Vector3::new(v6[3], v6[4], v6[5]);
        let local = [v6[0], v6[1], v6[2], m[0], m[1], m[2]];
        for (&f, v) in self.free[node].iter().zip(local) {
            if f != HELD {
                out[f] += v;
            }
        }
    }

    /// External nodal loads at λ = 1 (6 per node) at the current time, and for follower
    /// loads their derivative blocks ∂f/∂θ_node (3×3 for the force and the moment rows).
    pub(crate) fn external(&self) -> (Vec<[f64; 6]>, Vec<FollowerBlock>) {
        let mut f = Vec::new();
        let mut d = Vec::new();
        self.external_into(&mut f, Some(&mut d));
        (f, d)
    }

    /// [`external`](Self::external) into `f` (resized to the node count; its allocation
    /// reused) and, if given, the follower blocks into `d`.
    pub(crate) fn external_into(
        &self,
        f: &mut Vec<[f64; 6]>,
        mut d: Option<&mut Vec<FollowerBlock>>,
    ) {
        f.clear();
        f.resize(self.state.x.len(), [0.0; 6]);
        if let Some(d) = d.as_deref_mut() {
            d.clear();
        }
        for load in &self.loads {
            let s = load.factor(self.time);
            if s == 0.0 {
                continue;
            }
            for &(node, weight) in &load.nodes {
                let w = s * weight;
                let (force, moment) = if load.follower {
                    let r = rotation_matrix(&self.state.c[node]);
                    let (fr, mr) = (r * load.force * w, r * load.moment * w);
                    // δ(R F0) = δθ × R F0 = −(R F0)~ δθ
                    if let Some(d) = d.as_deref_mut() {
                        d.push((node, -skew(&fr), -skew(&mr)));
                    }
                    (fr, mr)
                } else {
                    (load.force * w, load.moment * w)
                };
                for a in 0..3 {
                    f[node][a] += force[a];
                    f[node][3 + a] += moment[a];
                }
            }
        }
    }

    /// The external load vector f_ext over the free dofs at the current state.
    pub fn external_vector(&self) -> Vec<f64> {
        let (fext, _) = self.external();
        let mut out = vec![0.0; self.n_free];
        for (node, v) in fext.iter().enumerate() {
            self.scatter(node, v, &mut out);
        }
        out
    }

    /// r = f_int − λ f_ext over the free dofs.
    pub fn residual(&self, lambda: f64) -> Vec<f64> {
        let mut r = vec![0.0; self.n_free];
        for (e, el) in self.elements.iter().enumerate() {
            let es = self.element_state(e);
            let f = el.internal_forces(es.nodal());
            for (k, &node) in self.geometry.elements[e].nodes.iter().enumerate() {
                let v: [f64; 6] = std::array::from_fn(|a| f[6 * k + a]);
                self.scatter(node, &v, &mut r);
            }
        }
        self.add_springs(&mut r, None);
        let (fext, _) = self.external();
        let (fg, _) = self.gravity_terms(false);
        for (node, (v, w)) in fext.iter().zip(&fg).enumerate() {
            let net: [f64; 6] = std::array::from_fn(|a| lambda * (w[a] - v[a]));
            self.scatter(node, &net, &mut r);
        }
        r
    }

    /// Residual, tangent and reference load at λ.
    pub fn linearize(&self, lambda: f64) -> Linearization {
        let mut r = vec![0.0; self.n_free];
        let mut triplets = Vec::new();
        for (e, el) in self.elements.iter().enumerate() {
            let es = self.element_state(e);
            let (f, kt) = el.internal_forces_and_tangent(es.nodal());
            let nodes = &self.geometry.elements[e].nodes;
            for (k, &node) in nodes.iter().enumerate() {
                let v: [f64; 6] = std::array::from_fn(|a| f[6 * k + a]);
                self.scatter(node, &v, &mut r);
            }
            for (kr, &nr) in nodes.iter().enumerate() {
                for (kc, &nc) in nodes.iter().enumerate() {
                    let block = nalgebra::Matrix6::from_fn(|i, j| kt[(6 * kr + i, 6 * kc + j)]);
                    self.push_block(nr, nc, &block, &mut triplets);
                }
            }
        }
        self.add_springs(&mut r, Some(&mut triplets));
        let (fext, dfollow) = self.external();
        let (fg, dgrav) = self.gravity_terms(true);
        let mut load = vec![0.0; self.n_free];
        for (node, (v, w)) in fext.iter().zip(&fg).enumerate() {
            // f_ref = f_ext + gravity load, the gravity load being −f_I(ẍ = −g)
            let total: [f64; 6] = std::array::from_fn(|a| v[a] - w[a]);
            self.scatter(node, &total, &mut load);
        }
        // ∂r/∂θ = −λ ∂(gravity load)/∂θ = λ ∂f_I/∂θ
        triplets.extend(
            dgrav
                .into_iter()
                .map(|t| Triplet::new(t.row, t.col, lambda * t.val)),
        );
        for (ri, li) in r.iter_mut().zip(&load) {
            *ri -= lambda * li;
        }
        for (node, df, dm) in dfollow {
            // ∂r/∂θ = −λ ∂f_ext/∂θ
            let mut block = nalgebra::Matrix6::zeros();
            block
                .fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&(-lambda * df));
            block
                .fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(-lambda * dm));
            self.push_block(node, node, &block, &mut triplets);
        }
        let tangent = SparseColMat::try_new_from_triplets(self.n_free, self.n_free, &triplets)
            .expect("free-dof indices are below n_free by construction");
        Linearization {
            residual: r,
            tangent,
            load,
        }
    }

    /// Adds the 6×6 block ∂(node nr)/∂(node nc) in global components, transformed to the
    /// nodes' dof bases, to the free-dof triplets.
    pub(crate) fn push_block(
        &self,
        nr: usize,
        nc: usize,
        block: &nalgebra::Matrix6<f64>,
        out: &mut Vec<Triplet<usize, usize, f64>>,
    ) {
        let t = |n: usize| {
            let mut t = nalgebra::Matrix6::identity();
            t.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.basis[n]);
            t
        };
        let b = t(nr).transpose() * block * t(nc);
        for i in 0..6 {
            let fr = self.free[nr][i];
            if fr == HELD {
                continue;
            }
            for j in 0..6 {
                let fc = self.free[nc][j];
                if fc != HELD && b[(i, j)] != 0.0 {
                    out.push(Triplet::new(fr, fc, b[(i, j)]));
                }
            }
        }
    }

    /// A free-dof increment node by node, [δx; δθ] in global components (held ones 0).
    pub fn nodal_increments(&self, dx: &[f64]) -> Vec<[f64; 6]> {
        (0..self.state.x.len())
            .map(|node| {
                let mut local = [0.0; 6];
                for (a, l) in local.iter_mut().enumerate() {
                    let f = self.free[node][a];
                    if f != HELD {
                        *l = dx[f];
                    }
                }
                let dth = self.basis[node] * Vector3::new(local[3], local[4], local[5]);
                [local[0], local[1], local[2], dth[0], dth[1], dth[2]]
            })
            .collect()
    }

    /// state ← state ⊕ dx: x_i += Δu_i, R_i ← exp(Δθ̃_i) R_i.
    pub fn apply(&mut self, dx: &[f64]) {
        for (node, d) in self.nodal_increments(dx).into_iter().enumerate() {
            let dth = Vector3::new(d[3], d[4], d[5]);
            self.state.x[node] += Vector3::new(d[0], d[1], d[2]);
            if dth != Vector3::zeros() {
                self.state.c[node] = compose(&from_rotation_vector(&dth), &self.state.c[node]);
            }
        }
    }

    /// The same beam with no support: every node's six dofs free, in global components
    /// (node i's dofs are 6i..6i + 6), so that its residual and tangent are node-wise.
    pub fn unconstrained(&self) -> BeamModel {
        let nodes = self.state.x.len();
        BeamModel {
            free: (0..nodes)
                .map(|i| std::array::from_fn(|a| 6 * i + a))
                .collect(),
            basis: vec![Matrix3::identity(); nodes],
            row: (0..nodes).map(|i| Some(6 * i)).collect(),
            n_free: 6 * nodes,
            ..self.clone()
        }
    }

    /// The static nodal forces f_int + springs + gravity (as inertial forces) − f_ext of
    /// every node, [force; moment about the node] in global components: zero at the free
    /// dofs of an equilibrium, the supports' reactions at the held ones.
    pub fn nodal_forces(&self) -> Vec<[f64; 6]> {
        self.unconstrained()
            .residual(1.0)
            .chunks_exact(6)
            .map(|c| std::array::from_fn(|a| c[a]))
            .collect()
    }

    /// The section state at element `e`, ξ, in dual numbers whose ε parts are its derivative
    /// along the nodal increment `dn` ([δx; δθ] per node, global): x_i + ε δx_i and
    /// R_i ← exp(ε δθ̃_i) R_i (WM parameters of ε δθ are ε δθ to first order).
    pub fn section_derivative(
        &self,
        e: usize,
        xi: f64,
        dn: &[[f64; 6]],
    ) -> SectionState<num_dual::Dual64> {
        use num_dual::Dual64;
        let nodes = &self.geometry.elements[e].nodes;
        let x: Vec<_> = nodes
            .iter()
            .map(|&i| Vector3::from_fn(|a, _| Dual64::new(self.state.x[i][a], dn[i][a])))
            .collect();
        let c: Vec<_> = nodes
            .iter()
            .map(|&i| {
                let d = Vector3::from_fn(|a, _| Dual64::new(0.0, dn[i][3 + a]));
                compose(&d, &self.state.c[i].map(Dual64::from_re))
            })
            .collect();
        self.elements[e].section_at_generic(&x, &c, xi)
    }
}
