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
//! ([`DrivePart`](super::parts::DrivePart)) and enter the inertial and spring forces; so do
//! the held components of motion-driven supports, x(t), ẋ, ẍ and R(t), ω, α
//! ([`PrescribedMotion`](super::parts::PrescribedMotion)).

use super::assembly::{BeamModel, HELD};
use super::element::{Damping, DynamicTangent, NodalRates, NodalState, MAX_NODES};
use crate::radau::{ImplicitSystem, SystemError};
use crate::rotation::{
    compose_inverse, from_rotation_vector, h_derivative, h_matrix, rotation_matrix,
    to_rotation_vector,
};
use crate::worker::Helper;
use faer::sparse::{SparseColMat, Triplet};
use nalgebra::{DMatrix, Matrix3, Vector3};
use std::sync::Mutex;

/// The beam as an implicit system; its model's state holds the rotations R_n of the chart.
pub struct BeamDynamics {
    model: BeamModel,
    /// Node rotations at the last accepted step (the chart).
    chart: Vec<Vector3<f64>>,
    /// Reference positions x0.
    x0: Vec<Vector3<f64>>,
    /// Rayleigh damping of the beam (and, mass-proportional, of the rigid bodies).
    damping: Damping,
    /// The nodal quantities of the last decoded (y, ẏ) (kept: no allocation per residual).
    d: Decoded,
    /// Node-wise dynamic forces (work buffer of the residual).
    forces: Vec<[f64; 6]>,
    /// Node-wise external loads (work buffer of the residual).
    fext: Vec<[f64; 6]>,
    /// Assembly of ∂g/∂y and ∂g/∂ẏ from their triplets.
    assembly: [Assembly; 2],
    /// The integrator's Newton bases ([`ImplicitSystem::stage_basis`]).
    corotation: Corotation,
    /// Zero rates for [`BeamDynamics::sync`] (kept: it runs after every accepted step).
    zero_rates: Vec<f64>,
    /// A helper thread for the element loops and the node pass of a long beam, lent to the
    /// integrator's band factorisations and solves ([`BeamDynamics::set_threads`]).
    parallel: Option<Parallel>,
}

/// From this many elements [`BeamDynamics::set_threads`] with two threads starts a helper.
/// P2 with 100, 300 and 1000 cubic elements, radau2, 200–1000 steps, the best of six runs
/// alternated with one thread: the residual's time −10 %, −23 %, −24 % (the run's −4 %,
/// −12 %, −9 %); the helper spins for a while after each job (`crate::worker`), nearly
/// always busy with few elements.
pub const PARALLEL_ELEMENTS: usize = 256;

/// Elements per chunk of the forces handed out to the two threads.
const CHUNK: usize = 16;

/// Room for one element's nodal forces.
const STRIDE: usize = 6 * MAX_NODES;

/// The helper thread and the element forces it fills.
struct Parallel {
    helper: Helper,
    /// `STRIDE` entries per element.
    forces: Vec<f64>,
}

impl Parallel {
    /// A helper for `model` if it has [`PARALLEL_ELEMENTS`] and the machine two cores.
    fn of(model: &BeamModel) -> Option<Self> {
        let elements = model.elements.len();
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        (elements >= PARALLEL_ELEMENTS && cores >= 2).then_some(())?;
        Some(Self {
            helper: Helper::new("beamfmu beam elements")?,
            forces: vec![0.0; elements * STRIDE],
        })
    }
}

/// The nodal forces of element `e` into `fe` (its state gathered into `m`).
#[inline(always)]
fn element_forces(
    model: &BeamModel,
    d: &Decoded,
    damping: Damping,
    e: usize,
    m: &mut ElementMotion,
    fe: &mut [f64],
) {
    m.fill(model, d, &model.geometry.elements[e].nodes);
    model.elements[e].dynamic_forces(m.state(), &m.rates(), damping, fe);
}

/// The per-node rotations that carry the Newton matrices of the linearisation point to a
/// Newton stage: for node a, P_a = R_a(stage) R_a(lin)ᵀ applied to its translation, rotation,
/// velocity and angular-velocity components. Under a rigid rotation Q of the beam the
/// tangent of the internal, inertial and spring forces transforms as Q̂ K Q̂ᵀ; with one rotation
/// per node this holds up to the deformation's own change over the step. A node with all six
/// dofs free in the identity basis is rotated whole; a node with only its translations free
/// (a joint, a driven node) has its translation and velocity components rotated: its free
/// rotation components are about its joint axis, which its rotation leaves in place, and its
/// translations must turn with the beam ends they are coupled to (a stiff coupling spring
/// from a rotated to an unrotated node would be turned on one side only: measured on the
/// Rotor with error control, the contraction rate grew from 2e-3 after a Jacobian to 0.1–0.2
/// within 5 ms of spin). A node with a held translation is not rotated.
struct Corotation {
    /// Node rotations (WM parameters) at the linearisation point (kept in the chart state).
    lin: Vec<Vector3<f64>>,
    /// Their rotation matrices.
    lin_r: Vec<Matrix3<f64>>,
    /// Per stage, per node: P_a.
    stage: [Vec<Matrix3<f64>>; 3],
    /// The nodes that are rotated.
    nodes: Vec<usize>,
    /// Per rotated node, where its rotated components lie in y.
    index: Vec<NodeDofs>,
}

/// The positions in y of a rotated node's components that its stage basis turns.
enum NodeDofs {
    /// All six dofs free, numbered in a row from `f`, in the identity basis: the position
    /// and rotation components at `y[f..f + 6]`, the velocities at `y[n + f..n + f + 6]`.
    Row(usize),
    /// Otherwise: of the translation and velocity components, then (a node with all six
    /// dofs free, in the identity basis) of the rotation and angular-velocity components,
    /// three each; with how many of the twelve are used.
    Scattered([usize; 12], usize),
}

impl Corotation {
    fn new(model: &BeamModel) -> Self {
        let c = model.state().c.clone();
        let nodes: Vec<usize> = (0..c.len())
            .filter(|&i| model.free[i][..3].iter().all(|&f| f != HELD))
            .collect();
        let id = vec![Matrix3::identity(); c.len()];
        let n = model.n_free;
        let index = nodes
            .iter()
            .map(|&node| {
                if let Some(f) = model.row[node] {
                    return NodeDofs::Row(f);
                }
                let f = &model.free[node];
                let whole =
                    model.basis[node] == Matrix3::identity() && f.iter().all(|&f| f != HELD);
                let mut index = [0; 12];
                for a in 0..3 {
                    (index[a], index[3 + a]) = (f[a], n + f[a]);
                    if whole {
                        (index[6 + a], index[9 + a]) = (f[3 + a], n + f[3 + a]);
                    }
                }
                NodeDofs::Scattered(index, if whole { 12 } else { 6 })
            })
            .collect();
        Corotation {
            lin_r: c.iter().map(rotation_matrix).collect(),
            lin: c,
            stage: [id.clone(), id.clone(), id],
            nodes,
            index,
        }
    }

    fn keep(&mut self, c: &[Vector3<f64>]) {
        self.lin.clear();
        self.lin.extend_from_slice(c);
        self.lin_r.clear();
        self.lin_r.extend(c.iter().map(rotation_matrix));
    }
}

/// A sparse matrix assembled from triplets, with where each triplet went: a later triplet
/// list with the same (row, column) sequence into a matrix of the same pattern is assembled
/// by a scatter, without sorting. The values are always summed in triplet order, so both
/// paths give the same bits.
#[derive(Default)]
struct Assembly {
    keys: Vec<(usize, usize)>,
    positions: Vec<usize>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
}

impl Assembly {
    /// Number of triplets of the last assembly (the capacity the next one needs).
    fn len(&self) -> usize {
        self.keys.len()
    }

    /// `into` ← the `dim × dim` matrix of `triplets` (duplicates summed).
    fn assemble(
        &mut self,
        dim: usize,
        triplets: &[Triplet<usize, usize, f64>],
        into: &mut SparseColMat<usize, f64>,
    ) -> Result<(), SystemError> {
        let same = into.nrows() == dim
            && into.symbolic().col_nnz().is_none()
            && into.symbolic().col_ptr() == self.col_ptr
            && into.symbolic().row_idx() == self.row_idx
            && self.keys.len() == triplets.len()
            && self
                .keys
                .iter()
                .zip(triplets)
                .all(|(&(r, c), t)| r == t.row && c == t.col);
        if !same {
            *into = SparseColMat::try_new_from_triplets(dim, dim, triplets)
                .map_err(|e| SystemError::new(format!("Jacobian assembly: {e:?}")))?;
            let sym = into.symbolic();
            self.keys = triplets.iter().map(|t| (t.row, t.col)).collect();
            self.positions = triplets
                .iter()
                .map(|t| {
                    let range = sym.col_range(t.col);
                    range.start + sym.row_idx()[range].partition_point(|&r| r < t.row)
                })
                .collect();
            self.col_ptr = sym.col_ptr().to_vec();
            self.row_idx = sym.row_idx().to_vec();
        }
        let vals = into.val_mut();
        vals.fill(0.0);
        for (&p, t) in self.positions.iter().zip(triplets) {
            vals[p] += t.val;
        }
        Ok(())
    }
}

/// Per-node kinematic quantities decoded from (y, ẏ), global components (the positions and
/// rotations are set as the model's state).
struct Decoded {
    dc: Vec<Vector3<f64>>,
    dc_dot: Vec<Vector3<f64>>,
    v: Vec<Vector3<f64>>,
    omega: Vec<Vector3<f64>>,
    /// ẍ − g.
    acc: Vec<Vector3<f64>>,
    alpha: Vec<Vector3<f64>>,
    /// The kinematic rows `u̇ − v`, `H(Δc) Δċ − ω` in the node's dof basis.
    kin: Vec<[f64; 6]>,
}

/// An element's nodal state and rates, gathered on the stack.
struct ElementMotion {
    x: [Vector3<f64>; MAX_NODES],
    c: [Vector3<f64>; MAX_NODES],
    v: [Vector3<f64>; MAX_NODES],
    omega: [Vector3<f64>; MAX_NODES],
    acc: [Vector3<f64>; MAX_NODES],
    alpha: [Vector3<f64>; MAX_NODES],
    n: usize,
}

impl ElementMotion {
    fn gather(model: &BeamModel, d: &Decoded, nodes: &[usize]) -> Self {
        let mut m = Self::empty();
        m.fill(model, d, nodes);
        m
    }

    /// No nodes (a buffer for [`fill`](Self::fill)).
    fn empty() -> Self {
        let z = [Vector3::zeros(); MAX_NODES];
        ElementMotion {
            x: z,
            c: z,
            v: z,
            omega: z,
            acc: z,
            alpha: z,
            n: 0,
        }
    }

    /// The motion of `nodes` in place (the entries beyond them are not read).
    fn fill(&mut self, model: &BeamModel, d: &Decoded, nodes: &[usize]) {
        let st = model.state();
        self.n = nodes.len();
        for (k, &i) in nodes.iter().enumerate() {
            self.x[k] = st.x[i];
            self.c[k] = st.c[i];
            self.v[k] = d.v[i];
            self.omega[k] = d.omega[i];
            self.acc[k] = d.acc[i];
            self.alpha[k] = d.alpha[i];
        }
    }

    fn state(&self) -> NodalState<'_> {
        NodalState {
            x: &self.x[..self.n],
            c: &self.c[..self.n],
        }
    }

    fn rates(&self) -> NodalRates<'_> {
        NodalRates {
            v: &self.v[..self.n],
            omega: &self.omega[..self.n],
            acc: &self.acc[..self.n],
            alpha: &self.alpha[..self.n],
        }
    }
}

impl BeamDynamics {
    /// Starts from the model's current state (at rest unless velocities are set in y0).
    pub fn new(model: BeamModel) -> Self {
        let chart = model.state().c.clone();
        let x0 = model.geometry().nodes.clone();
        let nodes = x0.len();
        let zeros = vec![Vector3::zeros(); nodes];
        let d = Decoded {
            dc: zeros.clone(),
            dc_dot: zeros.clone(),
            v: zeros.clone(),
            omega: zeros.clone(),
            acc: zeros.clone(),
            alpha: zeros,
            kin: vec![[0.0; 6]; nodes],
        };
        BeamDynamics {
            chart,
            x0,
            damping: Damping::default(),
            d,
            forces: vec![[0.0; 6]; nodes],
            fext: Vec::with_capacity(nodes),
            assembly: Default::default(),
            corotation: Corotation::new(&model),
            zero_rates: Vec::new(),
            parallel: None,
            model,
        }
    }

    /// Sets the Rayleigh damping (see [`Damping`]).
    pub fn set_damping(&mut self, damping: Damping) {
        self.damping = damping;
    }

    /// The threads of the element loops (forces and tangents), the node pass of the
    /// residual and the integrator's band solves: 1 (the default), or 2 for a beam of
    /// [`PARALLEL_ELEMENTS`] or more on a machine with two cores, the second a helper started
    /// here (where none can be started, one). The elements' forces are added to the nodes in
    /// element order either way, the other work splits alike: the same bits (as long as the calling
    /// thread keeps the floating-point environment the helper inherited here: Rust code
    /// never changes it).
    pub fn set_threads(&mut self, threads: usize) {
        self.parallel = if threads >= 2 {
            self.parallel.take().or_else(|| Parallel::of(&self.model))
        } else {
            None
        };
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

    /// Sets the model time and state from (t, y) (positions and rotations) and all nodal
    /// kinematic quantities in `self.d` from (y, ẏ) (driven nodes: ω, α of the drive at t).
    #[inline(always)]
    fn decode(&mut self, t: f64, y: &[f64], ydot: &[f64]) {
        let n = self.n();
        let gravity = self.model.gravity;
        let Self {
            model,
            chart,
            x0,
            d,
            parallel,
            ..
        } = self;
        // refill the model's own vectors (no allocation per residual)
        let super::assembly::BeamState { mut x, mut c } = model.take_state();
        x.resize(x0.len(), Vector3::zeros());
        c.resize(x0.len(), Vector3::zeros());
        let inputs = nodes::Inputs {
            model,
            chart,
            x0,
            gravity,
            n,
            y,
            ydot,
        };
        nodes::run(
            &inputs,
            nodes::Outputs::of(&mut x, &mut c, d),
            parallel.as_mut().map(|p| &mut p.helper),
        );
        model.set_time_and_state(t, super::assembly::BeamState { x, c });
        for dr in &model.drives {
            d.omega[dr.node] = dr.angular_velocity(t);
            d.alpha[dr.node] = dr.angular_acceleration(t);
        }
        for m in &model.motions {
            let [_, v, a] = m.value.translation(t);
            for k in (0..3).filter(|&k| m.held[k]) {
                d.v[m.node][k] = v[k];
                d.acc[m.node][k] = a[k] - gravity[k];
            }
            if m.held[3] {
                let [_, w, alpha] = m.value.rotation(t);
                d.omega[m.node] = w;
                d.alpha[m.node] = alpha;
            }
        }
        // the kinematic rows of the driven nodes with their prescribed rates
        let driven = model.drives.iter().map(|dr| dr.node);
        for node in driven.chain(model.motions.iter().map(|m| m.node)) {
            d.kin[node] = nodes::kinematic_rows(
                model,
                ydot,
                node,
                [&d.dc[node], &d.dc_dot[node], &d.v[node], &d.omega[node]],
            );
        }
    }

    /// Node-wise dynamic forces M a + gyroscopic + damping + f_int − f_ext (global
    /// components) of the decoded state, into `self.forces`.
    #[inline(always)]
    fn dynamic_forces(&mut self) {
        self.dynamic_forces_of(None);
    }

    /// [`dynamic_forces`](Self::dynamic_forces) of the given elements only (all with `None`),
    /// the rigid bodies, springs and loads.
    #[inline(always)]
    fn dynamic_forces_of(&mut self, only: Option<&[usize]>) {
        let Self {
            model,
            damping,
            d,
            forces,
            fext,
            parallel,
            ..
        } = self;
        for f in forces.iter_mut() {
            *f = [0.0; 6];
        }
        let add = |forces: &mut [[f64; 6]], e: usize, fe: &[f64]| {
            for (k, &node) in model.geometry.elements[e].nodes.iter().enumerate() {
                for a in 0..6 {
                    forces[node][a] += fe[6 * k + a];
                }
            }
        };
        match (only, parallel.as_mut()) {
            (None, Some(p)) => {
                // chunks of elements taken in turn by this thread and the helper, each
                // element's forces kept apart, then added in element order: the same sums
                // in the same order as on one thread
                let (model, d, damping) = (&*model, &*d, *damping);
                debug_assert_eq!(p.forces.len(), model.elements.len() * STRIDE);
                let chunks = Mutex::new(p.forces.chunks_mut(CHUNK * STRIDE).enumerate());
                let work = || {
                    let mut m = ElementMotion::empty();
                    loop {
                        let next = chunks.lock().unwrap_or_else(|p| p.into_inner()).next();
                        let Some((c, part)) = next else { break };
                        for (k, fe) in part.chunks_exact_mut(STRIDE).enumerate() {
                            element_forces(model, d, damping, CHUNK * c + k, &mut m, fe);
                        }
                    }
                };
                p.helper.join(work, work);
                for (e, fe) in p.forces.chunks_exact(STRIDE).enumerate() {
                    add(forces, e, fe);
                }
            }
            _ => {
                let mut fe = [0.0; STRIDE];
                let mut m = ElementMotion::empty();
                for e in 0..model.elements.len() {
                    if only.is_some_and(|o| !o.contains(&e)) {
                        continue;
                    }
                    element_forces(model, d, *damping, e, &mut m, &mut fe);
                    add(forces, e, &fe);
                }
            }
        }
        let alpha_m = damping.mass;
        for b in &model.bodies {
            let n = b.node;
            let f = b.forces(
                &model.state().c[n],
                &d.omega[n],
                &(d.acc[n] + d.v[n] * alpha_m),
                &(d.alpha[n] + d.omega[n] * alpha_m),
            );
            for a in 0..6 {
                forces[n][a] += f[a];
            }
        }
        for sp in &model.springs {
            let (a, b) = model.spring_ends(sp, Some((&d.v, &d.omega)));
            for (node, f) in BeamModel::spring_nodes(sp, &sp.forces(&a, &b)) {
                if let Some(n) = node {
                    for k in 0..6 {
                        forces[n][k] += f[k];
                    }
                }
            }
        }
        model.external_into(fext, None);
        for (o, f) in forces.iter_mut().zip(fext.iter()) {
            for a in 0..6 {
                o[a] -= f[a];
            }
        }
    }
}

/// Visits the entries of the 3×3 block `rbᵀ m cb` placed at node `nr`'s components
/// `ar..ar + 3` (rows) and node `nc`'s `ac..ac + 3` (columns) of the free-dof numbering,
/// held components skipped: `visit(free row, free column, value)`. `rb`, `cb` map the nodes'
/// dof bases to global components.
pub(crate) fn block_entries(
    free: &[[usize; 6]],
    (nr, ar): (usize, usize),
    (nc, ac): (usize, usize),
    (rb, cb): (&Matrix3<f64>, &Matrix3<f64>),
    m: &Matrix3<f64>,
    mut visit: impl FnMut(usize, usize, f64),
) {
    // most nodes have the identity basis: Iᵀ m I = m (up to the sign of zero entries)
    let id = Matrix3::identity();
    let t = if *rb == id && *cb == id {
        *m
    } else {
        rb.transpose() * m * cb
    };
    for i in 0..3 {
        let fr = free[nr][ar + i];
        if fr == HELD {
            continue;
        }
        for j in 0..3 {
            let fc = free[nc][ac + j];
            if fc != HELD {
                visit(fr, fc, t[(i, j)]);
            }
        }
    }
}

/// Which entries of a block [`push3`] puts into the Jacobian's pattern.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Entries {
    /// Every entry, zero or not: the block depends on the state, and an entry that is zero in
    /// one state (H = I at Δc = 0, no gyroscopic terms at rest, a coupling of the straight
    /// beam) must keep its place, so that the Jacobians of every state share one pattern and
    /// one symbolic analysis.
    All,
    /// The nonzero values only: for a block whose zeros are zero in every state of the model
    /// (the translational mass m ∫ N_i N_j I; the η terms of a section with η* = 0; the
    /// velocity columns without damping).
    Nonzero,
}

impl Entries {
    /// `Nonzero` where `constant_zeros`, else `All`.
    fn unless(constant_zeros: bool) -> Self {
        if constant_zeros {
            Entries::Nonzero
        } else {
            Entries::All
        }
    }
}

/// Pushes `m` (3×3) at (row dof block, column dof block) of the free-dof numbering, with row
/// and column offsets into the 2n system; `rb`, `cb`: the bases mapping local to global
/// components of rows and columns (the block is `rbᵀ m cb`); `entries`: which of them.
#[allow(clippy::too_many_arguments)]
fn push3(
    out: &mut Vec<Triplet<usize, usize, f64>>,
    free: &[[usize; 6]],
    (nr, ar, row_off): (usize, usize, usize),
    (nc, ac, col_off): (usize, usize, usize),
    (rb, cb): (&Matrix3<f64>, &Matrix3<f64>),
    m: &Matrix3<f64>,
    entries: Entries,
) {
    block_entries(free, (nr, ar), (nc, ac), (rb, cb), m, |r, c, v| {
        if entries == Entries::All || v != 0.0 {
            out.push(Triplet::new(row_off + r, col_off + c, v));
        }
    });
}

/// Pushes `s I` at node `node`'s components `a..a + 3` (rows, offset `row_off`) and
/// `a..a + 3` (columns, offset `col_off`), held components skipped: the diagonal only, the
/// zeros of a constant multiple of the identity being zero in every state.
fn push_identity(
    out: &mut Vec<Triplet<usize, usize, f64>>,
    free: &[[usize; 6]],
    (node, a): (usize, usize),
    (row_off, col_off): (usize, usize),
    s: f64,
) {
    for f in free[node][a..a + 3].iter().filter(|&&f| f != HELD) {
        out.push(Triplet::new(row_off + f, col_off + f, s));
    }
}

impl BeamDynamics {
    /// Element `e`'s nodal state and rates at the last decoded point.
    fn motion_of(&self, e: usize) -> ElementMotion {
        ElementMotion::gather(&self.model, &self.d, &self.model.geometry.elements[e].nodes)
    }

    /// Visits the 3-row blocks of every element's node pairs, in the order of the Jacobians'
    /// triplets: element, row node, column node, translation rows then rotation rows.
    fn for_each_element_block(&self, mut visit: impl FnMut(&ElementBlock)) {
        let n = self.n();
        let basis = &self.model.basis;
        for (element, (el, g)) in self
            .model
            .elements
            .iter()
            .zip(&self.model.geometry.elements)
            .enumerate()
        {
            let centred = el.mass_centred();
            for (kr, &nr) in g.nodes.iter().enumerate() {
                for (kc, &nc) in g.nodes.iter().enumerate() {
                    for (ro, rb) in [(0, Matrix3::identity()), (3, basis[nr])] {
                        visit(&ElementBlock {
                            element,
                            centred,
                            r: 6 * kr + ro,
                            c: 6 * kc,
                            row: (nr, ro, n),
                            nc,
                            rb,
                            cb: basis[nc],
                            translation: ro == 0,
                        });
                    }
                }
            }
        }
    }

    /// The triplets of `M = ∂g/∂ẏ` (2n system, free-dof numbering) at the last decoded point,
    /// with the elements' consistent mass matrices `element_mass` (eq. 37, spatial): the
    /// kinematics ∂/∂u̇ = I and ∂/∂Δċ = H(Δc), the elements' and the rigid bodies' mass.
    fn mass_triplets(&self, element_mass: &[&DMatrix<f64>]) -> Vec<Triplet<usize, usize, f64>> {
        let n = self.n();
        let d = &self.d;
        let (free, basis) = (&self.model.free, &self.model.basis);
        let id = Matrix3::identity();
        let mut jyd = Vec::with_capacity(self.assembly[1].len());
        for (node, b) in basis.iter().enumerate() {
            let h = h_matrix(&d.dc[node]);
            push_identity(&mut jyd, free, (node, 0), (0, 0), 1.0);
            let (row, col) = ((node, 3, 0), (node, 3, 0));
            push3(&mut jyd, free, row, col, (b, b), &h, Entries::All);
        }
        self.for_each_element_block(|b| {
            let mass = element_mass[b.element];
            // columns v̇ (identity basis) and ω̇ (basis bc); m ∫ N_i N_j I is constant, the η
            // couplings vanish with η*
            let m_t = Entries::unless(b.translation || b.centred);
            let m_r = Entries::unless(b.translation && b.centred);
            let mass_t = block3(mass, b.r, b.c);
            push3(
                &mut jyd,
                free,
                b.row,
                (b.nc, 0, n),
                (&b.rb, &id),
                &mass_t,
                m_t,
            );
            let mass_r = block3(mass, b.r, b.c + 3);
            push3(
                &mut jyd,
                free,
                b.row,
                (b.nc, 3, n),
                (&b.rb, &b.cb),
                &mass_r,
                m_r,
            );
        });
        for b in &self.model.bodies {
            let nd = b.node;
            let bb = basis[nd];
            let mass = b.mass_block(&self.model.state().c[nd]);
            for (ro, rb) in [(0, id), (3, bb)] {
                let m3 = |c0: usize| Matrix3::from_fn(|i, j| mass[(ro + i, c0 + j)]);
                let row = (nd, ro, n);
                let all = Entries::All;
                push3(&mut jyd, free, row, (nd, 0, n), (&rb, &id), &m3(0), all);
                push3(&mut jyd, free, row, (nd, 3, n), (&rb, &bb), &m3(3), all);
            }
        }
        jyd
    }

    /// The triplets of `∂g/∂y` at the last decoded point, with the elements' dynamic
    /// tangents: the kinematics ∂(H Δċ)/∂Δc and −I; stiffness, inertia and damping
    /// derivatives ∂/∂u and ∂/∂Δc (via the spatial increments δθ = H(Δc) δΔc), gyroscopic and
    /// damping ∂/∂[v, ω] of the elements, rigid bodies and springs.
    fn state_triplets(&self, tangents: &[DynamicTangent]) -> Vec<Triplet<usize, usize, f64>> {
        let n = self.n();
        let d = &self.d;
        let (free, basis) = (&self.model.free, &self.model.basis);
        let id = Matrix3::identity();
        let damped = self.damping != Damping::default();
        let mut jy = Vec::with_capacity(self.assembly[0].len());
        for (node, b) in basis.iter().enumerate() {
            // translations: ∂/∂v = −I; rotations: ∂/∂Δc = ∂(H Δċ)/∂Δc, ∂/∂ω = −I
            push_identity(&mut jy, free, (node, 0), (0, n), -1.0);
            let dh = h_derivative(&d.dc[node], &d.dc_dot[node]);
            let (row, col) = ((node, 3, 0), (node, 3, 0));
            push3(&mut jy, free, row, col, (b, b), &dh, Entries::All);
            // bᵀ (−I) b = −I exactly (the integrator's reduced solve relies on it)
            push_identity(&mut jy, free, (node, 3), (0, n), -1.0);
        }
        let h: Vec<Matrix3<f64>> = d.dc.iter().map(h_matrix).collect();
        self.for_each_element_block(|b| {
            let t = &tangents[b.element];
            let (row, nc, rb, cb) = (b.row, b.nc, &b.rb, &b.cb);
            let all = Entries::All;
            // positions: ∂/∂u and ∂/∂θ · H(Δc)
            let k_u = block3(&t.position, b.r, b.c);
            push3(&mut jy, free, row, (nc, 0, 0), (rb, &id), &k_u, all);
            let k_theta = block3(&t.position, b.r, b.c + 3) * h[nc];
            push3(&mut jy, free, row, (nc, 3, 0), (rb, cb), &k_theta, all);
            // rates: ∂/∂v (damping only) and ∂/∂ω (gyroscopic: the translation rows through η
            // only)
            let d_v = block3(&t.velocity, b.r, b.c);
            let v_entries = Entries::unless(!damped);
            push3(&mut jy, free, row, (nc, 0, n), (rb, &id), &d_v, v_entries);
            let d_w = block3(&t.velocity, b.r, b.c + 3);
            let w_entries = Entries::unless(b.translation && b.centred && !damped);
            push3(&mut jy, free, row, (nc, 3, n), (rb, cb), &d_w, w_entries);
        });
        let alpha_m = self.damping.mass;
        for b in &self.model.bodies {
            let nd = b.node;
            let (bb, hc) = (basis[nd], h_matrix(&d.dc[nd]));
            let c = self.model.state().c[nd];
            let mass = b.mass_block(&c);
            let (acc, alpha) = (
                d.acc[nd] + d.v[nd] * alpha_m,
                d.alpha[nd] + d.omega[nd] * alpha_m,
            );
            let (dt, dw) = b.tangents(&c, &d.omega[nd], &acc, &alpha);
            for (ro, rb) in [(0, id), (3, bb)] {
                let row = (nd, ro, n);
                let all = Entries::All;
                let t3 = |m: &nalgebra::SMatrix<f64, 6, 3>| Matrix3::from_fn(|i, j| m[(ro + i, j)]);
                let d_theta = t3(&dt) * hc;
                push3(&mut jy, free, row, (nd, 3, 0), (&rb, &bb), &d_theta, all);
                push3(&mut jy, free, row, (nd, 3, n), (&rb, &bb), &t3(&dw), all);
                if alpha_m != 0.0 {
                    // mass-proportional damping α M [v; ω]
                    for (off, cb) in [(0, id), (3, bb)] {
                        let damp = Matrix3::from_fn(|i, j| mass[(ro + i, off + j)]) * alpha_m;
                        push3(&mut jy, free, row, (nd, off, n), (&rb, &cb), &damp, all);
                    }
                }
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
                            let (row, col) = ((nr, ro, n), (nc, co, off));
                            push3(&mut jy, free, row, col, (&rb, &cb), &m, Entries::All);
                        }
                    }
                }
            }
        }
        jy
    }
}

/// Rows `ro..ro + 3` of node `nr` against node `nc`'s columns in one element's matrices
/// ([`BeamDynamics::for_each_element_block`]).
struct ElementBlock {
    /// The element.
    element: usize,
    /// Its section's mass centre lies on the reference line (η* = 0).
    centred: bool,
    /// First row (`6 kr + ro`) and first column (`6 kc`) in the element's 6n × 6n matrices.
    r: usize,
    c: usize,
    /// `(nr, ro, n)`: the row block in the 2n system (the dynamics rows, offset n).
    row: (usize, usize, usize),
    /// The column node.
    nc: usize,
    /// Dof bases of the rows (identity for the translations) and of the column node.
    rb: Matrix3<f64>,
    cb: Matrix3<f64>,
    /// Translation rows (`ro = 0`).
    translation: bool,
}

/// The 3 × 3 block of `m` at rows `r..r + 3`, columns `c..c + 3`.
fn block3(m: &DMatrix<f64>, r: usize, c: usize) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[(r + i, c + j)])
}

impl BeamDynamics {
    /// [`ImplicitSystem::residual`] compiled for AVX2 (the same operations in the same order,
    /// no fused multiply-adds: the same bits as the baseline code).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn residual_avx2(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        out: &mut [f64],
    ) -> Result<(), SystemError> {
        self.residual_body(t, y, ydot, out)
    }

    /// The residual g(y, ẏ) (module documentation).
    #[inline(always)]
    fn residual_body(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        out: &mut [f64],
    ) -> Result<(), SystemError> {
        let n = self.n();
        self.decode(t, y, ydot);
        out.fill(0.0);
        // the kinematic rows u̇ − v, H(Δc) Δċ − ω of the node pass (module `nodes`)
        for (node, kin) in self.d.kin.iter().enumerate() {
            if let Some(f) = self.model.row[node] {
                out[f..f + 6].copy_from_slice(kin);
                continue;
            }
            for (&f, &v) in self.model.free[node].iter().zip(kin) {
                if f != HELD {
                    out[f] = v;
                }
            }
        }
        self.dynamic_forces();
        for (node, f) in self.forces.iter().enumerate() {
            self.model.scatter(node, f, &mut out[n..]);
        }
        if out.iter().any(|v| !v.is_finite()) {
            return Err(SystemError::new("non-finite residual"));
        }
        Ok(())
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
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked on the line above).
            #[allow(unsafe_code)]
            return unsafe { self.residual_avx2(t, y, ydot, out) };
        }
        self.residual_body(t, y, ydot, out)
    }

    fn jacobians(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        dg_dy: &mut SparseColMat<usize, f64>,
        dg_dydot: &mut SparseColMat<usize, f64>,
    ) -> Result<(), SystemError> {
        self.decode(t, y, ydot);
        let (model, d, damping) = (&self.model, &self.d, self.damping);
        let tangent = |e: usize| {
            let m = ElementMotion::gather(model, d, &model.geometry.elements[e].nodes);
            model.elements[e].dynamic_tangent(m.state(), &m.rates(), damping)
        };
        let count = model.elements.len();
        let tangents: Vec<DynamicTangent> = match self.parallel.as_mut() {
            // two halves (an element's tangent is some hundred times its forces)
            Some(p) => {
                let mut second = Vec::new();
                let mut all = p.helper.join(
                    || {
                        let mut all = Vec::with_capacity(count);
                        all.extend((0..count / 2).map(tangent));
                        all
                    },
                    || second = (count / 2..count).map(tangent).collect(),
                );
                all.append(&mut second);
                all
            }
            None => (0..count).map(tangent).collect(),
        };
        let masses: Vec<&DMatrix<f64>> = tangents.iter().map(|t| &t.mass).collect();
        let jyd = self.mass_triplets(&masses);
        let jy = self.state_triplets(&tangents);
        let dim = 2 * self.n();
        self.assembly[0].assemble(dim, &jy, dg_dy)?;
        self.assembly[1].assemble(dim, &jyd, dg_dydot)
    }

    /// `M = ∂g/∂ẏ` alone: the consistent mass matrices of the elements (eq. 37) without the
    /// dual-number tangents of [`jacobians`](Self::jacobians), with the same values.
    fn mass_matrix(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        dg_dydot: &mut SparseColMat<usize, f64>,
    ) -> Result<(), SystemError> {
        self.decode(t, y, ydot);
        let masses: Vec<DMatrix<f64>> = (0..self.model.elements.len())
            .map(|e| self.model.elements[e].mass_matrix(self.motion_of(e).state()))
            .collect();
        let jyd = self.mass_triplets(&masses.iter().collect::<Vec<_>>());
        self.assembly[1].assemble(2 * self.n(), &jyd, dg_dydot)
    }

    /// Magnitudes by group: every translation gets the largest nodal displacement `U`, every
    /// velocity the largest nodal speed `V`, the rotations and angular velocities `U/L` and
    /// `V/L` (`L` the beam's length): errors are judged against the size of the beam's
    /// response, not of each dof (a small high-frequency ripple of one node, or a rotation
    /// increment Δc ≈ 0, is not resolved more finely than the tolerance relative to it).
    fn magnitudes(&self, y: &[f64], out: &mut [f64]) {
        let n = self.n();
        let length = self.model.geometry().length.max(f64::MIN_POSITIVE);
        let (mut u, mut v) = (0.0f64, 0.0f64);
        for free in &self.model.free {
            let trans = |base: usize| {
                let sq: f64 = free[..3]
                    .iter()
                    .filter(|&&f| f != HELD)
                    .map(|&f| y[base + f] * y[base + f])
                    .sum();
                sq.sqrt()
            };
            u = u.max(trans(0));
            v = v.max(trans(n));
        }
        for free in &self.model.free {
            for (a, &f) in free.iter().enumerate() {
                if f != HELD {
                    let (q, w) = if a < 3 {
                        (u, v)
                    } else {
                        (u / length, v / length)
                    };
                    out[f] = q;
                    out[n + f] = w;
                }
            }
        }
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

    /// The rotation increments of the nodes as rotation vectors (`Δc → θ`): a rotation at a
    /// constant rate about a fixed axis is linear in time in `θ`, not in `Δc = 4 tan(φ/4) n̄`.
    fn flatten(&self, v: &mut [f64]) {
        for (f, b, row) in self.node_dofs() {
            if let Some(r) = row {
                let theta = to_rotation_vector(&vector3(&v[r + 3..r + 6]));
                v[r + 3..r + 6].copy_from_slice(theta.as_slice());
                continue;
            }
            let rot = &f[3..];
            if rot.iter().any(|&r| r != HELD) {
                let theta = to_rotation_vector(&node_rotation(rot, b, v));
                set_node_rotation(rot, b, &theta, v);
            }
        }
    }

    /// Positions, velocities and angular velocities subtract; the rotation increments of a
    /// node compose: `accept` takes the rotation `R(Δc_end) R_chart` as the new chart, so an
    /// increment `Δc` of the old chart is `Δc' = WM(R(Δc) R(Δc_end)ᵀ)` in the new one, with
    /// `Δc = WM(θ)`, `Δc_end = WM(θ_end)` from the rotation vectors. (The difference
    /// `Δc − Δc_end` would be off by `O(|Δc| |Δc_end|)`, on a beam spinning at Ω by about
    /// `(Ωh)³/16` a step: an error the Newton iteration would otherwise remove every step.)
    fn rechart(&self, end: &[f64], stages: &mut [f64]) {
        let n = self.n();
        for v in stages.chunks_exact_mut(2 * n) {
            for (x, e) in v[n..].iter_mut().zip(&end[n..]) {
                *x -= e;
            }
        }
        for (f, b, row) in self.node_dofs() {
            if let Some(r) = row {
                let c_end = from_rotation_vector(&vector3(&end[r + 3..r + 6]));
                for v in stages.chunks_exact_mut(2 * n) {
                    for (x, e) in v[r..r + 3].iter_mut().zip(&end[r..r + 3]) {
                        *x -= e;
                    }
                    let c = from_rotation_vector(&vector3(&v[r + 3..r + 6]));
                    v[r + 3..r + 6].copy_from_slice(compose_inverse(&c, &c_end).as_slice());
                }
                continue;
            }
            for v in stages.chunks_exact_mut(2 * n) {
                for &t in f[..3].iter().filter(|&&t| t != HELD) {
                    v[t] -= end[t];
                }
            }
            let rot = &f[3..];
            if rot.iter().any(|&r| r != HELD) {
                let c_end = from_rotation_vector(&node_rotation(rot, b, end));
                for v in stages.chunks_exact_mut(2 * n) {
                    let c = from_rotation_vector(&node_rotation(rot, b, v));
                    set_node_rotation(rot, b, &compose_inverse(&c, &c_end), v);
                }
            }
        }
    }

    fn keep_linearisation(&mut self) {
        self.corotation.keep(&self.model.state().c);
    }

    fn helper(&mut self) -> Option<&mut crate::worker::Helper> {
        self.parallel.as_mut().map(|p| &mut p.helper)
    }

    fn stage_basis(&mut self, stage: usize) -> bool {
        let co = &mut self.corotation;
        let c = &self.model.state().c;
        for &node in &co.nodes {
            co.stage[stage][node] = rotation_matrix(&c[node]) * co.lin_r[node].transpose();
        }
        !co.nodes.is_empty()
    }

    fn apply_stage_basis(&self, stage: usize, v: &mut [f64], transpose: bool) {
        let co = &self.corotation;
        let n = self.n();
        let turn = |p: &Matrix3<f64>, x: Vector3<f64>| if transpose { p.tr_mul(&x) } else { p * x };
        for (&node, dofs) in co.nodes.iter().zip(&co.index) {
            let p = &co.stage[stage][node];
            match *dofs {
                NodeDofs::Row(f) => {
                    for base in [f, n + f] {
                        for t in v[base..base + 6].chunks_exact_mut(3) {
                            let y = turn(p, vector3(t));
                            t.copy_from_slice(y.as_slice());
                        }
                    }
                }
                NodeDofs::Scattered(index, used) => {
                    for ijk in index[..used].chunks_exact(3) {
                        let (i, j, k) = (ijk[0], ijk[1], ijk[2]);
                        let y = turn(p, Vector3::new(v[i], v[j], v[k]));
                        (v[i], v[j], v[k]) = (y[0], y[1], y[2]);
                    }
                }
            }
        }
    }

    /// The chart: the node rotations R_n, then those of the Newton linearisation point.
    fn save_chart(&self, out: &mut Vec<f64>) {
        for c in self.chart.iter().chain(&self.corotation.lin) {
            out.extend(c.iter());
        }
    }

    fn restore_chart(&mut self, data: &[f64]) -> Result<(), SystemError> {
        let nodes = self.chart.len();
        if data.len() != 6 * nodes {
            return Err(SystemError::new("chart of another model"));
        }
        let (chart, lin) = data.split_at(3 * nodes);
        for (c, v) in self.chart.iter_mut().zip(chart.chunks_exact(3)) {
            *c = Vector3::new(v[0], v[1], v[2]);
        }
        let lin: Vec<_> = lin
            .chunks_exact(3)
            .map(|v| Vector3::new(v[0], v[1], v[2]))
            .collect();
        self.corotation.keep(&lin);
        Ok(())
    }
}

/// The vector of a slice of three.
fn vector3(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// A node's rotation vector or parameters from its rotation dofs `rot` in `x`, in global
/// components (`b` maps the node's dof basis to them; held dofs are zero).
fn node_rotation(rot: &[usize], b: &Matrix3<f64>, x: &[f64]) -> Vector3<f64> {
    b * Vector3::from_fn(|a, _| if rot[a] == HELD { 0.0 } else { x[rot[a]] })
}

/// Writes the free dofs of the node's rotation `r` (global components; `b` orthonormal) to `x`.
fn set_node_rotation(rot: &[usize], b: &Matrix3<f64>, r: &Vector3<f64>, x: &mut [f64]) {
    let local = b.tr_mul(r);
    for (&k, l) in rot.iter().zip(local.iter()) {
        if k != HELD {
            x[k] = *l;
        }
    }
}

impl BeamDynamics {
    /// Per node: its free-dof indices, its rotation-dof basis and its first dof if its six
    /// are in a row ([`BeamModel::row`]).
    fn node_dofs(&self) -> impl Iterator<Item = (&[usize; 6], &Matrix3<f64>, Option<usize>)> {
        let m = &self.model;
        m.free
            .iter()
            .zip(&m.basis)
            .zip(&m.row)
            .map(|((f, b), &r)| (f, b, r))
    }

    /// Velocities (ẋ, ω) of every node from y (global components; driven nodes and the held
    /// components of motion-driven supports: prescribed, at the model's time).
    pub fn velocities(&self, y: &[f64]) -> Vec<(Vector3<f64>, Vector3<f64>)> {
        let mut rates = Vec::new();
        self.rates_into(y, None, &mut rates);
        rates.into_iter().map(|(v, w, _)| (v, w)).collect()
    }

    /// Per node (ẋ, ω, ẍ) into `out` (its allocation reused): the velocities of
    /// [`velocities`](Self::velocities) and the translational accelerations from `ydot` (zero
    /// without it; the held components of motion-driven supports: prescribed), at the model's
    /// time.
    pub fn rates_into(
        &self,
        y: &[f64],
        ydot: Option<&[f64]>,
        out: &mut Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>)>,
    ) {
        let n = self.n();
        let t = self.model.time();
        out.clear();
        out.extend((0..self.x0.len()).map(|node| {
            let free = &self.model.free[node];
            let get = |v: &[f64], a: usize| {
                Vector3::from_fn(|k, _| match free[a + k] {
                    HELD => 0.0,
                    f => v[n + f],
                })
            };
            let acc = ydot.map_or(Vector3::zeros(), |yd| get(yd, 0));
            (get(y, 0), self.model.basis[node] * get(y, 3), acc)
        }));
        for dr in &self.model.drives {
            out[dr.node].1 = dr.angular_velocity(t);
        }
        for m in &self.model.motions {
            let [_, v, a] = m.value.translation(t);
            for k in (0..3).filter(|&k| m.held[k]) {
                out[m.node].0[k] = v[k];
                if ydot.is_some() {
                    out[m.node].2[k] = a[k];
                }
            }
            if m.held[3] {
                out[m.node].1 = m.value.rotation(t)[1];
            }
        }
    }

    /// Computes the node-wise dynamic forces M a + gyroscopic + damping + f_int − f_ext
    /// (eq. 37–38, global components, moments about the node) at (t, y, ẏ), held nodes
    /// included: zero at the free dofs of a solution, the supports' reactions at the held
    /// ones ([`nodal_forces`](Self::nodal_forces)). Sets the model state. With `elements`,
    /// only those elements' forces are added: the sums are then complete (the same bits) at
    /// the nodes that no other element touches.
    pub fn compute_nodal_forces(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        elements: Option<&[usize]>,
    ) {
        self.decode(t, y, ydot);
        self.dynamic_forces_of(elements);
    }

    /// The nodal forces of the last [`compute_nodal_forces`](Self::compute_nodal_forces) (or
    /// residual evaluation).
    pub fn nodal_forces(&self) -> &[[f64; 6]] {
        &self.forces
    }

    /// Sets the model time and state from (t, y) (for outputs).
    pub fn sync(&mut self, t: f64, y: &[f64]) {
        let mut zeros = std::mem::take(&mut self.zero_rates);
        zeros.resize(y.len(), 0.0);
        self.decode(t, y, &zeros);
        self.zero_rates = zeros;
    }
}

mod nodes;
#[cfg(test)]
mod tests;
