//! The semi-discrete equations of motion of the beam (Wang 2015 eq. 35–38) as an implicit
//! system M(y) ẏ = f(y) for the Radau IIA integrator.
//!
//! Unknowns per free dof, in the node's dof basis: the total translation u (x = x0 + u) and
//! the incremental conformal rotation vector Δc since the last accepted step (Λ = R(Δc) Λ_n:
//! the paper's mixed total/incremental variables), then the velocities v = ẋ and the spatial
//! angular velocities ω. The residual g(y, ẏ) has two blocks:
//!   kinematics:  u̇ − v = 0,   H(Δc) Δċ − ω = 0                      (eq. 34),
//!   dynamics:    M(Λ) [v̇; ω̇] + [ω̃ω̃η; ω̃ιω] + f_int(x, Λ) − f_ext = 0   (eq. 37–38).
//! After every accepted step the increments are folded into the rotations, R_n+1 = R(Δc) R_n,
//! and Δc restarts from 0 (with Δċ = ω, as H(0) = I): rotations of any size, no singularity.
//! Driven nodes have no rotation dofs: their R(t), ω(t), α(t) are prescribed
//! ([`DrivePart`](super::parts::DrivePart)) and enter the inertial and spring forces.

use super::assembly::{BeamModel, BeamState, HELD};
use super::element::NodalState;
use crate::radau::{ImplicitSystem, SystemError};
use crate::rotation::{compose, h_derivative, h_matrix};
use faer::sparse::{SparseColMat, Triplet};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// The beam as an implicit system; its model's state holds the rotations R_n of the chart.
pub struct BeamDynamics {
    model: BeamModel,
    /// Node rotations at the last accepted step (the chart).
    chart: Vec<Vector3<f64>>,
    /// Reference positions x0.
    x0: Vec<Vector3<f64>>,
}

/// Per-node kinematic quantities decoded from (y, ẏ), global components (the positions and
/// rotations are set as the model's state).
struct Decoded {
    dc: Vec<Vector3<f64>>,
    dc_dot: Vec<Vector3<f64>>,
    v: Vec<Vector3<f64>>,
    omega: Vec<Vector3<f64>>,
    acc: Vec<Vector3<f64>>,
    alpha: Vec<Vector3<f64>>,
}

impl BeamDynamics {
    /// Starts from the model's current state (at rest unless velocities are set in y0).
    pub fn new(model: BeamModel) -> Self {
        let chart = model.state().c.clone();
        let x0 = model.geometry().nodes.clone();
        BeamDynamics { model, chart, x0 }
    }

    /// The model (its state is that of the last decoded y).
    pub fn model(&self) -> &BeamModel {
        &self.model
    }

    /// The model, for changing its loads.
    pub fn model_mut(&mut self) -> &mut BeamModel {
        &mut self.model
    }

    /// Number of free dofs (half the dimension).
    fn n(&self) -> usize {
        self.model.n_free
    }

    /// The initial y for the model's current state at rest.
    pub fn rest_state(&self) -> Vec<f64> {
        let nodes = self.x0.len();
        self.initial_state(&vec![(Vector3::zeros(), Vector3::zeros()); nodes])
    }

    /// The initial y for the model's current state with the nodal velocities (ẋ, ω) (global
    /// components; the components of held dofs are dropped).
    pub fn initial_state(&self, velocities: &[(Vector3<f64>, Vector3<f64>)]) -> Vec<f64> {
        let n = self.n();
        let mut y = vec![0.0; 2 * n];
        for (node, (v, w)) in velocities.iter().enumerate() {
            let w = self.model.basis[node].transpose() * w;
            for a in 0..3 {
                for (f, value) in [
                    (self.model.free[node][a], v[a]),
                    (self.model.free[node][3 + a], w[a]),
                ] {
                    if f != HELD {
                        y[n + f] = value;
                    }
                }
            }
        }
        for (node, x) in self.model.state().x.iter().enumerate() {
            let u = x - self.x0[node];
            for a in 0..3 {
                let f = self.model.free[node][a];
                if f != HELD {
                    y[f] = u[a];
                }
            }
        }
        y
    }

    /// Sets the model time and state from y (positions and rotations) and returns all nodal
    /// kinematic quantities.
    fn decode(&mut self, t: f64, y: &[f64], ydot: &[f64]) -> Decoded {
        let n = self.n();
        let nodes = self.x0.len();
        let get = |v: &[f64], node: usize, off: usize, base: usize| -> Vector3<f64> {
            let mut out = Vector3::zeros();
            for a in 0..3 {
                let f = self.model.free[node][off + a];
                if f != HELD {
                    out[a] = v[base + f];
                }
            }
            out
        };
        let mut state = BeamState {
            x: Vec::with_capacity(nodes),
            c: Vec::with_capacity(nodes),
        };
        let mut d = Decoded {
            dc: Vec::with_capacity(nodes),
            dc_dot: Vec::with_capacity(nodes),
            v: Vec::with_capacity(nodes),
            omega: Vec::with_capacity(nodes),
            acc: Vec::with_capacity(nodes),
            alpha: Vec::with_capacity(nodes),
        };
        for node in 0..nodes {
            let b = self.model.basis[node];
            let dc = b * get(y, node, 3, 0);
            state.x.push(self.x0[node] + get(y, node, 0, 0));
            state.c.push(compose(&dc, &self.chart[node]));
            d.dc.push(dc);
            d.dc_dot.push(b * get(ydot, node, 3, 0));
            d.v.push(get(y, node, 0, n));
            d.omega.push(b * get(y, node, 3, n));
            d.acc.push(get(ydot, node, 0, n));
            d.alpha.push(b * get(ydot, node, 3, n));
        }
        self.model.set_time(t);
        self.model.set_state(state);
        for dr in &self.model.drives {
            d.omega[dr.node] = dr.angular_velocity(t);
            d.alpha[dr.node] = dr.angular_acceleration(t);
        }
        d
    }

    /// Node-wise dynamic forces M a + gyroscopic + f_int − f_ext (global components).
    fn dynamic_forces(&self, d: &Decoded) -> Vec<[f64; 6]> {
        let nodes = self.x0.len();
        let mut out = vec![[0.0; 6]; nodes];
        for (e, el) in self.model.elements.iter().enumerate() {
            let idx = &self.model.geometry.elements[e].nodes;
            let (x, c) = self.model.element_state(e);
            let st = NodalState { x: &x, c: &c };
            let pick = |v: &[Vector3<f64>]| idx.iter().map(|&i| v[i]).collect::<Vec<_>>();
            let acc: Vec<_> = idx.iter().map(|&i| d.acc[i] - self.model.gravity).collect();
            let fi = el.inertial_forces(st, &pick(&d.omega), &acc, &pick(&d.alpha));
            let fs = el.internal_forces(st);
            for (k, &node) in idx.iter().enumerate() {
                for a in 0..6 {
                    out[node][a] += fi[6 * k + a] + fs[6 * k + a];
                }
            }
        }
        for b in &self.model.bodies {
            let n = b.node;
            let f = b.forces(
                &self.model.state().c[n],
                &d.omega[n],
                &(d.acc[n] - self.model.gravity),
                &d.alpha[n],
            );
            for a in 0..6 {
                out[n][a] += f[a];
            }
        }
        for sp in &self.model.springs {
            let (a, b) = self.model.spring_ends(sp, Some((&d.v, &d.omega)));
            for (node, f) in BeamModel::spring_nodes(sp, &sp.forces(&a, &b)) {
                if let Some(n) = node {
                    for k in 0..6 {
                        out[n][k] += f[k];
                    }
                }
            }
        }
        let (fext, _) = self.model.external();
        for (o, f) in out.iter_mut().zip(&fext) {
            for a in 0..6 {
                o[a] -= f[a];
            }
        }
        out
    }
}

/// Pushes `m` (3×3) at (row dof block, column dof block) of the free-dof numbering, with row
/// and column offsets into the 2n system; `rb`, `cb`: the bases mapping local to global
/// components of rows and columns (the block is `rbᵀ m cb`).
#[allow(clippy::too_many_arguments)]
fn push3(
    out: &mut Vec<Triplet<usize, usize, f64>>,
    free: &[[usize; 6]],
    (nr, ar, row_off): (usize, usize, usize),
    (nc, ac, col_off): (usize, usize, usize),
    rb: &Matrix3<f64>,
    cb: &Matrix3<f64>,
    m: &Matrix3<f64>,
) {
    let t = rb.transpose() * m * cb;
    for i in 0..3 {
        let fr = free[nr][ar + i];
        if fr == HELD {
            continue;
        }
        for j in 0..3 {
            let fc = free[nc][ac + j];
            if fc != HELD && t[(i, j)] != 0.0 {
                out.push(Triplet::new(row_off + fr, col_off + fc, t[(i, j)]));
            }
        }
    }
}

impl ImplicitSystem for BeamDynamics {
    fn dim(&self) -> usize {
        2 * self.n()
    }

    fn residual(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        out: &mut [f64],
    ) -> Result<(), SystemError> {
        let n = self.n();
        let d = self.decode(t, y, ydot);
        out.fill(0.0);
        for node in 0..self.x0.len() {
            let b = self.model.basis[node];
            // kinematics: u̇ − v and H(Δc) Δċ − ω, in the node's dof basis
            let udot = {
                let mut u = Vector3::zeros();
                for a in 0..3 {
                    let f = self.model.free[node][a];
                    if f != HELD {
                        u[a] = ydot[f];
                    }
                }
                u
            };
            let kin_t = udot - d.v[node];
            let kin_r = b.transpose() * (h_matrix(&d.dc[node]) * d.dc_dot[node] - d.omega[node]);
            for a in 0..3 {
                for (f, v) in [
                    (self.model.free[node][a], kin_t[a]),
                    (self.model.free[node][3 + a], kin_r[a]),
                ] {
                    if f != HELD {
                        out[f] = v;
                    }
                }
            }
        }
        let forces = self.dynamic_forces(&d);
        for (node, f) in forces.iter().enumerate() {
            self.model.scatter(node, f, &mut out[n..]);
        }
        if out.iter().any(|v| !v.is_finite()) {
            return Err(SystemError::new("non-finite residual"));
        }
        Ok(())
    }

    fn jacobians(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        dg_dy: &mut SparseColMat<usize, f64>,
        dg_dydot: &mut SparseColMat<usize, f64>,
    ) -> Result<(), SystemError> {
        let n = self.n();
        let d = self.decode(t, y, ydot);
        let free = self.model.free.clone();
        let basis = self.model.basis.clone();
        let id = Matrix3::identity();
        let (mut jy, mut jyd) = (Vec::new(), Vec::new());
        for (node, &b) in basis.iter().enumerate() {
            let h = h_matrix(&d.dc[node]);
            // kinematics, translations: ∂/∂u̇ = I, ∂/∂v = −I
            push3(&mut jyd, &free, (node, 0, 0), (node, 0, 0), &id, &id, &id);
            push3(&mut jy, &free, (node, 0, 0), (node, 0, n), &id, &id, &(-id));
            // rotations: ∂/∂Δċ = H, ∂/∂Δc = ∂(H Δċ)/∂Δc, ∂/∂ω = −I
            push3(&mut jyd, &free, (node, 3, 0), (node, 3, 0), &b, &b, &h);
            let dh = h_derivative(&d.dc[node], &d.dc_dot[node]);
            push3(&mut jy, &free, (node, 3, 0), (node, 3, 0), &b, &b, &dh);
            push3(&mut jy, &free, (node, 3, 0), (node, 3, n), &b, &b, &(-id));
        }
        // dynamics: mass (∂/∂[v̇, ω̇]), stiffness and inertia derivatives (∂/∂u, ∂/∂Δc via
        // the spatial increments δθ = H(Δc) δΔc), gyroscopic ∂/∂ω
        for (e, el) in self.model.elements.iter().enumerate() {
            let idx = &self.model.geometry.elements[e].nodes;
            let (x, c) = self.model.element_state(e);
            let st = NodalState { x: &x, c: &c };
            let pick = |v: &[Vector3<f64>]| idx.iter().map(|&i| v[i]).collect::<Vec<_>>();
            let a: Vec<_> = idx.iter().map(|&i| d.acc[i] - self.model.gravity).collect();
            let (w, al) = (pick(&d.omega), pick(&d.alpha));
            let mass = el.mass_matrix(st);
            let (_, kt) = el.internal_forces_and_tangent(st);
            let (i_theta, i_omega) = el.inertia_tangent(st, &w, &a, &al);
            let blk = |m: &DMatrix<f64>, r: usize, c: usize| -> Matrix3<f64> {
                Matrix3::from_fn(|i, j| m[(r + i, c + j)])
            };
            for (kr, &nr) in idx.iter().enumerate() {
                for (kc, &nc) in idx.iter().enumerate() {
                    let (br, bc) = (basis[nr], basis[nc]);
                    let hc = h_matrix(&d.dc[nc]);
                    for (ro, rb) in [(0, id), (3, br)] {
                        let r = 6 * kr + ro;
                        // mass: columns v̇ (identity basis) and ω̇ (basis bc)
                        push3(
                            &mut jyd,
                            &free,
                            (nr, ro, n),
                            (nc, 0, n),
                            &rb,
                            &id,
                            &blk(&mass, r, 6 * kc),
                        );
                        push3(
                            &mut jyd,
                            &free,
                            (nr, ro, n),
                            (nc, 3, n),
                            &rb,
                            &bc,
                            &blk(&mass, r, 6 * kc + 3),
                        );
                        // stiffness: ∂/∂u and ∂/∂θ · H(Δc)
                        push3(
                            &mut jy,
                            &free,
                            (nr, ro, n),
                            (nc, 0, 0),
                            &rb,
                            &id,
                            &blk(&kt, r, 6 * kc),
                        );
                        let k_theta = blk(&kt, r, 6 * kc + 3) + blk(&i_theta, r, 3 * kc);
                        push3(
                            &mut jy,
                            &free,
                            (nr, ro, n),
                            (nc, 3, 0),
                            &rb,
                            &bc,
                            &(k_theta * hc),
                        );
                        push3(
                            &mut jy,
                            &free,
                            (nr, ro, n),
                            (nc, 3, n),
                            &rb,
                            &bc,
                            &blk(&i_omega, r, 3 * kc),
                        );
                    }
                }
            }
        }
        for b in &self.model.bodies {
            let nd = b.node;
            let (bb, hc) = (basis[nd], h_matrix(&d.dc[nd]));
            let c = self.model.state().c[nd];
            let mass = b.mass_block(&c);
            let acc = d.acc[nd] - self.model.gravity;
            let (dt, dw) = b.tangents(&c, &d.omega[nd], &acc, &d.alpha[nd]);
            for (ro, rb) in [(0, id), (3, bb)] {
                let m3 = |m: &nalgebra::Matrix6<f64>, c0: usize| {
                    Matrix3::from_fn(|i, j| m[(ro + i, c0 + j)])
                };
                push3(
                    &mut jyd,
                    &free,
                    (nd, ro, n),
                    (nd, 0, n),
                    &rb,
                    &id,
                    &m3(&mass, 0),
                );
                push3(
                    &mut jyd,
                    &free,
                    (nd, ro, n),
                    (nd, 3, n),
                    &rb,
                    &bb,
                    &m3(&mass, 3),
                );
                let t3 = |m: &nalgebra::SMatrix<f64, 6, 3>| Matrix3::from_fn(|i, j| m[(ro + i, j)]);
                push3(
                    &mut jy,
                    &free,
                    (nd, ro, n),
                    (nd, 3, 0),
                    &rb,
                    &bb,
                    &(t3(&dt) * hc),
                );
                push3(&mut jy, &free, (nd, ro, n), (nd, 3, n), &rb, &bb, &t3(&dw));
            }
        }
        for sp in &self.model.springs {
            let (a, b) = self.model.spring_ends(sp, Some((&d.v, &d.omega)));
            let (k_pos, k_vel) = sp.tangents(&a, &b);
            let nodes = [sp.a, Some(sp.b)];
            for (kr, nr) in nodes.iter().enumerate() {
                for (kc, nc) in nodes.iter().enumerate() {
                    let (Some(nr), Some(nc)) = (*nr, *nc) else {
                        continue;
                    };
                    let blk = |m: &nalgebra::SMatrix<f64, 12, 12>, r: usize, c: usize| {
                        Matrix3::from_fn(|i, j| m[(6 * kr + r + i, 6 * kc + c + j)])
                    };
                    let (bc, hc) = (basis[nc], h_matrix(&d.dc[nc]));
                    for (ro, rb) in [(0, id), (3, basis[nr])] {
                        // ∂/∂u, ∂/∂Δc = ∂/∂θ · H(Δc), ∂/∂v, ∂/∂ω
                        for (m, co, off, cb) in [
                            (blk(&k_pos, ro, 0), 0, 0, id),
                            (blk(&k_pos, ro, 3) * hc, 3, 0, bc),
                            (blk(&k_vel, ro, 0), 0, n, id),
                            (blk(&k_vel, ro, 3), 3, n, bc),
                        ] {
                            push3(&mut jy, &free, (nr, ro, n), (nc, co, off), &rb, &cb, &m);
                        }
                    }
                }
            }
        }
        let dim = 2 * n;
        *dg_dy = SparseColMat::try_new_from_triplets(dim, dim, &jy)
            .map_err(|e| SystemError::new(format!("Jacobian assembly: {e:?}")))?;
        *dg_dydot = SparseColMat::try_new_from_triplets(dim, dim, &jyd)
            .map_err(|e| SystemError::new(format!("mass assembly: {e:?}")))?;
        Ok(())
    }

    fn accept(&mut self, t: f64, y: &mut [f64], ydot: &mut [f64]) {
        let n = self.n();
        self.decode(t, y, ydot);
        self.chart.clone_from(&self.model.state().c);
        for node in 0..self.x0.len() {
            for a in 3..6 {
                let f = self.model.free[node][a];
                if f != HELD {
                    y[f] = 0.0;
                    // Δċ = H(0)⁻¹ ω = ω
                    ydot[f] = y[n + f];
                }
            }
        }
    }

    fn save_chart(&self, out: &mut Vec<f64>) {
        for c in &self.chart {
            out.extend(c.iter());
        }
    }

    fn restore_chart(&mut self, data: &[f64]) -> Result<(), SystemError> {
        if data.len() != 3 * self.chart.len() {
            return Err(SystemError::new("chart of another model"));
        }
        for (c, v) in self.chart.iter_mut().zip(data.chunks_exact(3)) {
            *c = Vector3::new(v[0], v[1], v[2]);
        }
        Ok(())
    }
}

impl BeamDynamics {
    /// Velocities (ẋ, ω) of every node from y (global components; driven nodes: ω at the
    /// model's time).
    pub fn velocities(&self, y: &[f64]) -> Vec<(Vector3<f64>, Vector3<f64>)> {
        let n = self.n();
        let t = self.model.time();
        let mut out: Vec<_> = (0..self.x0.len())
            .map(|node| {
                let mut v = Vector3::zeros();
                let mut w = Vector3::zeros();
                for a in 0..3 {
                    let f = self.model.free[node][a];
                    if f != HELD {
                        v[a] = y[n + f];
                    }
                    let f = self.model.free[node][3 + a];
                    if f != HELD {
                        w[a] = y[n + f];
                    }
                }
                (v, self.model.basis[node] * w)
            })
            .collect();
        for dr in &self.model.drives {
            out[dr.node].1 = dr.angular_velocity(t);
        }
        out
    }

    /// Translational accelerations ẍ of every node from ẏ (global components).
    pub fn accelerations(&self, ydot: &[f64]) -> Vec<Vector3<f64>> {
        let n = self.n();
        (0..self.x0.len())
            .map(|node| {
                let mut a = Vector3::zeros();
                for k in 0..3 {
                    let f = self.model.free[node][k];
                    if f != HELD {
                        a[k] = ydot[n + f];
                    }
                }
                a
            })
            .collect()
    }

    /// Node-wise dynamic forces M a + gyroscopic + f_int − f_ext (eq. 37–38, global
    /// components, moments about the node) at (t, y, ẏ), held nodes included: zero at the free
    /// dofs of a solution, the supports' reactions at the held ones. Sets the model state.
    pub fn nodal_forces(&mut self, t: f64, y: &[f64], ydot: &[f64]) -> Vec<[f64; 6]> {
        let d = self.decode(t, y, ydot);
        self.dynamic_forces(&d)
    }

    /// Sets the model time and state from (t, y) (for outputs).
    pub fn sync(&mut self, t: f64, y: &[f64]) {
        let zeros = vec![0.0; y.len()];
        self.decode(t, y, &zeros);
    }
}
