//! The constrained warping solve `E V = F` of the section problem.
//!
//! The section energy matrix E = ∫(Γh S)ᵀ D (Γh S) is singular: the three rigid translations
//! and the rigid rotation about x1 (the columns of Ψ) strain nothing. Yu's method constrains
//! the warping to be orthogonal to them, Ψᵀ H V = 0 with H = ∫Sᵀ S, which fixes the 1D
//! displacement and twist as section averages. With Lagrange multipliers λ the system
//! [E HΨ; (HΨ)ᵀ 0][V; λ] = [F; 0] is equivalent to
//!   1. F̃ = F − HΨ (ΨᵀHΨ)⁻¹ Ψᵀ F   (the multipliers remove the load's rigid-mode content),
//!   2. E V = F̃ solved with four dofs pinned (F̃ ⊥ ker E, so the pins carry no reaction),
//!   3. V ← V − Ψ (ΨᵀHΨ)⁻¹ (HΨ)ᵀ V (the unique solution satisfying the constraints).
//!
//! The pinned E is symmetric positive definite and factored once: for small sections by the
//! envelope Cholesky of [`super::skyline`] in the order along the section's longer side, for
//! the others by the supernodal Cholesky of [`super::supernodal`] in the nested-dissection
//! order of the node graph ([`super::ordering`]), E assembled into node blocks and its
//! lower triangle formed in that order (no copy of E is permuted).
//! Where no material couples the antiplane warping w1 with the in-plane (w2, w3) (isotropic
//! materials, orthotropic ones with an axis along x1), E is block diagonal and its two
//! blocks are factored apart (by the supernodal Cholesky, on two threads: the (w2, w3)
//! block here, the w1 block, some eight times fewer flops, on a helper).

use super::ordering::{nested_dissection, sweep_order, NodeGraph};
use super::pattern::Layout;
use super::skyline::{NotPositiveDefinite, Rhs, SkylineCholesky};
use super::supernodal::{FactorError, Pattern, SupernodalCholesky, SymbolicFactor};
use nalgebra::{DMatrix, Matrix4};
use std::sync::mpsc::{self, Receiver};
use std::sync::Arc;
use std::thread::JoinHandle;

/// Why the warping system could not be solved.
#[derive(Clone, Debug, PartialEq)]
pub struct WarpingError(pub String);

/// The factored, constrained warping system.
pub struct WarpingSolver {
    /// Free-dof number of each dof, or `usize::MAX` for the four pinned ones.
    free: Vec<usize>,
    /// The row of the factor of each free dof.
    row: Vec<usize>,
    factor: Factor,
    /// Nodal values of the rigid modes Ψ (dofs × 4).
    psi: DMatrix<f64>,
    /// HΨ (dofs × 4).
    h_psi: DMatrix<f64>,
    /// (ΨᵀHΨ)⁻¹.
    gram_inv: Matrix4<f64>,
}

/// The Cholesky factor of the pinned E.
enum Factor {
    /// The envelope factor in the order along the section's longer side.
    Skyline(SkylineCholesky),
    /// The supernodal factor in nested-dissection order, one per block of E (decoupled, the
    /// (w2, w3) block then the w1 block), their rows following one another.
    Supernodal(Vec<SupernodalCholesky>),
}

impl Factor {
    fn solve_in_place(&self, x: &mut [Rhs]) {
        match self {
            Factor::Skyline(l) => l.solve_in_place(x),
            Factor::Supernodal(blocks) => {
                let mut rest = x;
                for l in blocks {
                    let (block, after) = rest.split_at_mut(l.n());
                    l.solve_in_place(block);
                    rest = after;
                }
            }
        }
    }
}

/// The envelope factorization is taken when it costs at most this many multiply-adds: up to
/// there it beats the supernodal one, whose symbolic analysis and per-supernode dense
/// kernels cost more than the flops of small sections. Measured (`cargo bench --bench
/// section`, layered rectangles of Q8, each section forced down either path, four
/// interleaved runs of the best of 4–50 analyses, on a loaded 2-core host): the paper's
/// 192 Q8 (1.85e6 multiply-adds) 1.1–1.6 ms by the envelope against 1.7–2.7 supernodal;
/// 432 Q8 3.6–4.5 against 4.4–7.6 ms; 768 Q8 (2.5e7) 8.4–15.3 against 7.9–16.6 ms, a tie;
/// 1 728 Q8 (1.2e8) 39–53 against 23–42 ms; 3 072 Q8 113–163 against 53–86 ms. The
/// crossover lies between 2.5e7 and 1.2e8 multiply-adds.
const SKYLINE_MAX_FLOPS: f64 = 2.0e7;

/// The message for a factorization that meets a non-positive pivot.
fn not_positive_definite(detail: &str) -> WarpingError {
    WarpingError(format!(
        "the section energy matrix is not positive definite once the rigid modes are \
         removed ({detail}); check for materials with zero shear stiffness or elements \
         joined at a single node"
    ))
}

/// What E's pattern depends on: the free-dof numbering and the pairs of nodes that share an
/// element (the node adjacency, computed once from the mesh).
struct Topology {
    free: Vec<usize>,
    n_free: usize,
    /// Node coordinates (x2, x3), for the ordering.
    coords: Vec<[f64; 2]>,
    /// Whether E couples no antiplane warping w1 with in-plane warping (w2, w3).
    decoupled: bool,
    /// The neighbours m ≥ a of node a (sorted, a itself first) are `nbr[nbr_ptr[a]..nbr_ptr[a + 1]]`.
    nbr_ptr: Vec<usize>,
    nbr: Vec<usize>,
}

/// Accumulates E over the free dofs: straight into the envelope matrix of the order along the
/// section's longer side when its factorization is cheap (at most 2e7 multiply-adds), else as
/// 3×3 node blocks, one per pair of nodes that share an element, turned into the
/// compressed-column lower triangle for the supernodal factorization. Its symbolic
/// analysis (the nested-dissection order, then the elimination tree and supernodes from
/// the node graph, `pattern.rs`) needs only the pattern, so it runs on a thread of its
/// own while the elements are integrated and, once the layout is sent over, the lower
/// triangle is formed: the same work either way, in the same order, so the same factor bit
/// for bit.
pub struct EnergyAssembly {
    topology: Arc<Topology>,
    storage: Storage,
}

/// Where [`EnergyAssembly`] puts E.
enum Storage {
    /// The envelope matrix; `row[f]` is the row of free dof f.
    Skyline { l: SkylineCholesky, row: Vec<usize> },
    /// The block E[3a..3a+3, 3m..3m+3] of each (a, m) of `nbr`, and the symbolic analysis.
    Blocks {
        blocks: Vec<[[f64; 3]; 3]>,
        analysis: Analysis,
    },
}

/// The supernodal factor's symbolic analysis: running on its own thread, or, where no thread
/// could be started, left for [`EnergyAssembly::factor`].
enum Analysis {
    Running(AnalysisThread),
    Deferred,
}

/// The thread of the symbolic analysis: it sends E's layout in the nested-dissection order
/// of the nodes as soon as it has it, then finds the supernodes from the node graph.
/// Dropped before it is joined (an assembly dropped on an error or a panic), it still waits
/// for the thread: no thread of the library runs on after the call that made it has
/// returned (an importer may unload the library then).
struct AnalysisThread {
    layout: Receiver<Arc<Layout>>,
    thread: Option<JoinHandle<Result<Vec<SymbolicFactor>, WarpingError>>>,
}

impl AnalysisThread {
    /// Starts the analysis of `topology`, or gives `None` where no thread can be started.
    fn start(topology: Arc<Topology>) -> Option<Self> {
        let (send, layout) = mpsc::channel();
        // the library's helper threads are named "beamfmu …": under an FMI call their
        // panics print nothing and come back through the join (fmi2::panic)
        let thread = std::thread::Builder::new()
            .name("beamfmu section ordering".into())
            .spawn(move || {
                let layout = Arc::new(topology.layout()?);
                // cannot fail: the receiver lives until the thread is joined
                let _ = send.send(Arc::clone(&layout));
                topology.symbolic(&layout)
            })
            .ok()?;
        Some(AnalysisThread {
            layout,
            thread: Some(thread),
        })
    }

    /// The symbolic factors; a panic there (a bug) comes back as an error, with its message.
    fn join(mut self) -> Result<Vec<SymbolicFactor>, WarpingError> {
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(symbolic)) => symbolic,
            Some(Err(panic)) => Err(analysis_panicked(panic.as_ref())),
            None => Err(WarpingError(
                "the symbolic analysis of E was joined twice".into(),
            )),
        }
    }
}

impl Drop for AnalysisThread {
    fn drop(&mut self) {
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The four dofs pinned to remove the rigid modes: all of node `a`, and at node `b` (the
/// node farthest from `a`) the in-plane component that the rotation about `a` moves most.
fn pinned_dofs(nodes: &[[f64; 2]]) -> [usize; 4] {
    let a = 0;
    let pa = nodes[a];
    let d2 = |p: &[f64; 2]| (p[0] - pa[0]).powi(2) + (p[1] - pa[1]).powi(2);
    let (b, pb) =
        nodes.iter().enumerate().fold(
            (a, pa),
            |best, (i, p)| if d2(p) > d2(&best.1) { (i, *p) } else { best },
        );
    // rotation θ about a moves node b by θ (−(x3b − x3a), x2b − x2a)
    let dof_b = if (pb[0] - pa[0]).abs() >= (pb[1] - pa[1]).abs() {
        3 * b + 2
    } else {
        3 * b + 1
    };
    [3 * a, 3 * a + 1, 3 * a + 2, dof_b]
}

/// Whether dof components `i` and `j` of a node (0: w1; 1, 2: w2, w3) can couple in E.
fn coupled(decoupled: bool, i: usize, j: usize) -> bool {
    !decoupled || (i == 0) == (j == 0)
}

impl EnergyAssembly {
    /// Prepares the assembly for a mesh with these node coordinates and element node lists.
    /// With `decoupled`, the w1–(w2, w3) entries of E are known to vanish and are left out, so
    /// that E factors as two independent blocks (a third of the flops of the coupled matrix).
    pub fn new(nodes: &[[f64; 2]], elements: &[&[usize]], decoupled: bool) -> Self {
        Self::with_envelope_limit(nodes, elements, decoupled, SKYLINE_MAX_FLOPS)
    }

    /// [`EnergyAssembly::new`] with the envelope factorization taken up to `max_flops`
    /// multiply-adds (0: the supernodal one unless E is diagonal; infinity: always the
    /// envelope).
    pub fn with_envelope_limit(
        nodes: &[[f64; 2]],
        elements: &[&[usize]],
        decoupled: bool,
        max_flops: f64,
    ) -> Self {
        let n = 3 * nodes.len();
        let pinned = pinned_dofs(nodes);
        let mut free = vec![0; n];
        let mut next = 0;
        for (i, f) in free.iter_mut().enumerate() {
            if pinned.contains(&i) {
                *f = usize::MAX;
            } else {
                *f = next;
                next += 1;
            }
        }
        // upper node adjacency (including the node itself), sorted: every element's pairs
        // (a, m ≥ a) counted, placed, then each node's list sorted and deduplicated in place
        let mut count = vec![0; nodes.len() + 1];
        for el in elements {
            for &a in *el {
                count[a + 1] += el.iter().filter(|&&m| m >= a).count();
            }
        }
        for a in 0..nodes.len() {
            count[a + 1] += count[a];
        }
        let mut fill = count.clone();
        let mut pairs = vec![0; count[nodes.len()]];
        for el in elements {
            for &a in *el {
                for &m in el.iter().filter(|&&m| m >= a) {
                    pairs[fill[a]] = m;
                    fill[a] += 1;
                }
            }
        }
        let mut nbr_ptr = Vec::with_capacity(nodes.len() + 1);
        nbr_ptr.push(0);
        let mut kept = 0;
        for a in 0..nodes.len() {
            pairs[count[a]..count[a + 1]].sort_unstable();
            let mut prev = usize::MAX;
            for i in count[a]..count[a + 1] {
                // kept ≤ i: the write lands on entries already read
                let m = pairs[i];
                if m != prev {
                    pairs[kept] = m;
                    kept += 1;
                    prev = m;
                }
            }
            nbr_ptr.push(kept);
        }
        pairs.truncate(kept);
        let topology = Arc::new(Topology {
            free,
            n_free: next,
            coords: nodes.to_vec(),
            decoupled,
            nbr_ptr,
            nbr: pairs,
        });
        let storage = match topology.skyline(&sweep_order(nodes), max_flops) {
            Some(skyline) => skyline,
            None => {
                let analysis = AnalysisThread::start(Arc::clone(&topology))
                    .map_or(Analysis::Deferred, Analysis::Running);
                // zeros written, not calloc'ed (one fault a page instead of two, see
                // `SkylineCholesky::zeros`)
                let mut blocks = Vec::with_capacity(topology.nbr.len());
                blocks.resize(topology.nbr.len(), [[0.0; 3]; 3]);
                Storage::Blocks { blocks, analysis }
            }
        };
        EnergyAssembly { topology, storage }
    }

    /// Adds `block` to the 3×3 block E[3a..3a+3, 3b..3b+3] of the nodes `a` and `b` (which
    /// share an element), and so its transpose to E[3b.., 3a..]. For a = b only the upper
    /// triangle of `block` is used.
    #[inline(always)]
    pub fn add_block(&mut self, a: usize, b: usize, block: &[[f64; 3]; 3]) {
        let t = &*self.topology;
        let blocks = match &mut self.storage {
            Storage::Skyline { l, row } => {
                for (i, block_row) in block.iter().enumerate() {
                    for (j, &v) in block_row.iter().enumerate() {
                        if (a == b && j < i) || !coupled(t.decoupled, i, j) {
                            continue;
                        }
                        let (fa, fb) = (t.free[3 * a + i], t.free[3 * b + j]);
                        if fa != usize::MAX && fb != usize::MAX {
                            let (r, c) = (row[fa], row[fb]);
                            l.add(r.max(c), r.min(c), v);
                        }
                    }
                }
                return;
            }
            Storage::Blocks { blocks, .. } => blocks,
        };
        let (lo, hi) = (a.min(b), a.max(b));
        let start = t.nbr_ptr[lo];
        let Ok(k) = t.nbr[start..t.nbr_ptr[lo + 1]].binary_search(&hi) else {
            return;
        };
        let stored = &mut blocks[start + k];
        for i in 0..3 {
            for j in 0..3 {
                if a <= b {
                    stored[i][j] += block[i][j];
                } else {
                    stored[j][i] += block[i][j];
                }
            }
        }
    }

    /// Factors the pinned system; `psi` and `h_psi` are the rigid modes and their H-products.
    /// The envelope matrix is factored in place; the node blocks are turned into the lower
    /// triangle in nested-dissection order (while the analysis thread, once it has sent the
    /// layout, finds the supernodes) and factored by the supernodal Cholesky.
    pub fn factor(
        self,
        psi: DMatrix<f64>,
        h_psi: DMatrix<f64>,
    ) -> Result<WarpingSolver, WarpingError> {
        let EnergyAssembly { topology, storage } = self;
        let (factor, row) = match storage {
            Storage::Skyline { mut l, row } => {
                l.factor()
                    .map_err(|p| topology.not_positive_definite(&row, p))?;
                (Factor::Skyline(l), row)
            }
            Storage::Blocks { blocks, analysis } => {
                let (layout, thread) = match analysis {
                    Analysis::Running(thread) => match thread.layout.recv() {
                        Ok(layout) => (layout, Some(thread)),
                        // the thread ended without a layout: its error (or panic)
                        Err(_) => {
                            thread.join()?;
                            return Err(WarpingError(
                                "the symbolic analysis of E sent no layout".into(),
                            ));
                        }
                    },
                    Analysis::Deferred => (Arc::new(topology.layout()?), None),
                };
                let lower = topology.lower(&layout, &blocks);
                drop(blocks);
                let starts = layout.group_starts();
                let lowers = split_blocks(lower, &starts, |(lower, values), at| {
                    let tail = values.split_off(lower.col_ptr[at]);
                    (lower.split_off(at), tail)
                });
                let symbolic = match thread {
                    Some(thread) => thread.join()?,
                    None => topology.symbolic(&layout)?,
                };
                let row = layout.row();
                let factors = factor_blocks(
                    symbolic
                        .into_iter()
                        .zip(lowers)
                        .map(|(s, (l, v))| (s, l, v))
                        .collect(),
                );
                let starts = std::iter::once(0).chain(starts);
                let blocks = factors
                    .into_iter()
                    .zip(starts)
                    .map(|(l, start)| l.map_err(|e| topology.factor_error(row, e.shifted(start))))
                    .collect::<Result<_, _>>()?;
                (Factor::Supernodal(blocks), row.to_vec())
            }
        };
        let gram = tr_mul(&psi, &h_psi);
        let gram = Matrix4::from_fn(|i, j| gram[(i, j)]);
        let gram_inv = gram
            .try_inverse()
            .ok_or_else(|| WarpingError("the rigid-mode Gram matrix is singular".into()))?;
        Ok(WarpingSolver {
            free: topology.free.clone(),
            row,
            factor,
            psi,
            h_psi,
            gram_inv,
        })
    }
}

/// `whole` split into E's blocks at their first rows `starts` (ascending) by `split_off`,
/// which keeps the rows before its argument and returns the others: the blocks in order.
fn split_blocks<T>(
    mut whole: T,
    starts: &[usize],
    mut split_off: impl FnMut(&mut T, usize) -> T,
) -> Vec<T> {
    let mut blocks: Vec<T> = starts
        .iter()
        .rev()
        .map(|&at| split_off(&mut whole, at))
        .collect();
    blocks.push(whole);
    blocks.reverse();
    blocks
}

/// A block of E: its symbolic factor, its lower triangle's pattern and values.
type Block = (SymbolicFactor, Pattern, Vec<f64>);

/// Factors the blocks of E, the first (the largest) on this thread and the others on a
/// helper thread ("beamfmu section factor"), or all here where none can be started: the same
/// operations either way, so the same bits.
fn factor_blocks(blocks: Vec<Block>) -> Vec<Result<SupernodalCholesky, FactorError>> {
    let factor = |(symbolic, lower, values): Block| symbolic.factor(lower, &values);
    let mut blocks = blocks.into_iter();
    let Some(first) = blocks.next() else {
        return Vec::new();
    };
    let mut rest = Some(blocks.collect::<Vec<_>>()).filter(|r| !r.is_empty());
    if rest.is_none() {
        return vec![factor(first)];
    }
    let mut factors = Vec::new();
    std::thread::scope(|scope| {
        let helper = std::thread::Builder::new()
            .name("beamfmu section factor".into())
            .spawn_scoped(scope, || {
                rest.take()
                    .map(|r| r.into_iter().map(factor).collect::<Vec<_>>())
            });
        factors.push(factor(first));
        if let Ok(helper) = helper {
            match helper.join() {
                Ok(others) => factors.extend(others.into_iter().flatten()),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
    });
    // no helper could be started
    factors.extend(rest.into_iter().flatten().map(factor));
    factors
}

/// The error of an analysis thread that panicked (a bug), with the panic's message.
fn analysis_panicked(panic: &(dyn std::any::Any + Send)) -> WarpingError {
    let what = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into());
    WarpingError(format!("the symbolic analysis of E failed: {what}"))
}

impl Topology {
    /// The error of a failed supernodal factorization in the free dofs' rows `row`.
    fn factor_error(&self, row: &[usize], e: FactorError) -> WarpingError {
        match e {
            FactorError::Symbolic(e) => WarpingError(format!("symbolic factorization failed: {e}")),
            FactorError::NotPositiveDefinite(p) => self.not_positive_definite(row, p),
        }
    }

    /// The error of a pivot that is not positive, named by its node (index and coordinates:
    /// a Gmsh file's node tags are not known here) and warping component (the factor's
    /// column, in the free dofs' rows `row`, means nothing to a user). It is where the
    /// elimination order first meets the deficiency, not necessarily its cause.
    fn not_positive_definite(&self, row: &[usize], p: NotPositiveDefinite) -> WarpingError {
        let dof = self
            .free
            .iter()
            .position(|&f| f != usize::MAX && row.get(f) == Some(&p.column));
        not_positive_definite(&match dof {
            Some(g) => {
                let [x2, x3] = self.coords[g / 3];
                format!(
                    "first met at the warping w{} of node {} at (x2, x3) = ({x2}, {x3})",
                    g % 3 + 1,
                    g / 3
                )
            }
            None => format!("first met at column {} of the factor", p.column),
        })
    }

    /// The envelope matrix of the node order `sweep`, if its factorization costs at most
    /// `max_flops` multiply-adds. A lower bound from the node envelope rules large meshes out
    /// before the dof envelope is built: a node's columns reach at least two dofs per node
    /// of its envelope, less the four pinned ones.
    fn skyline(&self, sweep: &[usize], max_flops: f64) -> Option<Storage> {
        let position = inverse(sweep);
        let mut node_last: Vec<usize> = (0..sweep.len()).collect();
        for (a, &pa) in position.iter().enumerate() {
            for &m in &self.nbr[self.nbr_ptr[a]..self.nbr_ptr[a + 1]] {
                let pm = position[m];
                node_last[pa.min(pm)] = node_last[pa.min(pm)].max(pa.max(pm));
            }
        }
        let bound: f64 = SkylineCholesky::envelope(node_last)
            .iter()
            .enumerate()
            .map(|(p, &l)| ((2 * (l - p)).saturating_sub(4) as f64).powi(2))
            .sum();
        if bound > max_flops {
            return None;
        }
        let row = inverse(&self.dof_order(sweep));
        let last = SkylineCholesky::envelope(self.last_entries(&row));
        (SkylineCholesky::factor_flops(&last) <= max_flops).then(|| Storage::Skyline {
            l: SkylineCholesky::zeros(last),
            row,
        })
    }

    /// The last row of each column of E's lower triangle over the free dofs renumbered by
    /// `row`.
    fn last_entries(&self, row: &[usize]) -> Vec<usize> {
        let mut last: Vec<usize> = (0..row.len()).collect();
        for a in 0..self.nbr_ptr.len() - 1 {
            for &m in &self.nbr[self.nbr_ptr[a]..self.nbr_ptr[a + 1]] {
                for i in 0..3 {
                    for j in (0..3).filter(|&j| coupled(self.decoupled, i, j)) {
                        let (fa, fm) = (self.free[3 * a + i], self.free[3 * m + j]);
                        if fa != usize::MAX && fm != usize::MAX {
                            let (r, c) = (row[fa], row[fm]);
                            last[r.min(c)] = last[r.min(c)].max(r.max(c));
                        }
                    }
                }
            }
        }
        last
    }

    /// E's layout in the nested-dissection order of the nodes.
    fn layout(&self) -> Result<Layout, WarpingError> {
        Layout::new(
            &self.dissection_order(),
            self.groups(),
            &self.free,
            self.n_free,
            (&self.nbr_ptr, &self.nbr),
        )
        .map_err(|e| WarpingError(format!("the section mesh is too large: {}", e.0)))
    }

    /// The symbolic factors of E's blocks in `layout` (decoupled, the (w2, w3) block and the
    /// w1 block; else E whole): their elimination trees, and their supernodes from their
    /// reach.
    fn symbolic(&self, layout: &Layout) -> Result<Vec<SymbolicFactor>, WarpingError> {
        let starts = layout.group_starts();
        let blocks = split_blocks((layout.reach(), layout.tree()), &starts, |(r, t), at| {
            (r.split_off(at), t.split_off(at))
        });
        blocks
            .into_iter()
            .zip(std::iter::once(0).chain(starts.iter().copied()))
            .map(|((reach, tree), start)| {
                SymbolicFactor::analyze(reach, tree)
                    .map_err(|e| self.factor_error(layout.row(), e.shifted(start)))
            })
            .collect()
    }

    /// E's lower triangle in `layout` from its node `blocks` (pattern and values), the blocks
    /// read in their order (the layout's node order would read them at random: a cache miss
    /// each); each column's entries in the order of [`Topology::for_each_entry`].
    fn lower(&self, layout: &Layout, blocks: &[[[f64; 3]; 3]]) -> (Pattern, Vec<f64>) {
        let col_ptr = layout.lower_col_ptr();
        let n = self.n_free;
        let mut next = col_ptr[..n].to_vec();
        let (mut row_idx, mut values) = (vec![0; col_ptr[n]], vec![0.0; col_ptr[n]]);
        self.for_each_entry(layout.row(), |r, c, (k, i, j)| {
            row_idx[next[c]] = r;
            values[next[c]] = blocks[k][i][j];
            next[c] += 1;
        });
        let pattern = Pattern {
            n,
            col_ptr,
            row_idx,
        };
        (pattern, values)
    }

    /// Visits every entry (r ≥ c) of the lower triangle of E in the numbering `row` of the
    /// free dofs, with its place (k, i, j) in the node blocks (block k = the pair (a, nbr[k])
    /// of nodes a ≤ nbr[k], entry i, j): each entry once (of the diagonal blocks, their
    /// upper triangles).
    #[inline(always)]
    fn for_each_entry(
        &self,
        row: &[usize],
        mut visit: impl FnMut(usize, usize, (usize, usize, usize)),
    ) {
        for a in 0..self.nbr_ptr.len() - 1 {
            for k in self.nbr_ptr[a]..self.nbr_ptr[a + 1] {
                let m = self.nbr[k];
                for i in 0..3 {
                    let fa = self.free[3 * a + i];
                    if fa == usize::MAX {
                        continue;
                    }
                    for j in 0..3 {
                        let fm = self.free[3 * m + j];
                        if fm != usize::MAX && (m != a || j >= i) && coupled(self.decoupled, i, j) {
                            let (r, c) = (row[fa], row[fm]);
                            visit(r.max(c), r.min(c), (k, i, j));
                        }
                    }
                }
            }
        }
    }

    /// The groups of components that E couples: all three, or, decoupled, (w2, w3) and w1
    /// (the larger block first).
    fn groups(&self) -> &'static [&'static [usize]] {
        if self.decoupled {
            &[&[1, 2], &[0]]
        } else {
            &[&[0, 1, 2]]
        }
    }

    /// The free dofs in the order of the nodes `perm` (old index at each new position),
    /// each node's dofs kept together; decoupled, all (w2, w3) dofs come first, then all w1,
    /// so that the two blocks of E factor apart.
    fn dof_order(&self, perm: &[usize]) -> Vec<usize> {
        self.groups()
            .iter()
            .flat_map(|comps| {
                perm.iter()
                    .flat_map(move |&a| comps.iter().map(move |&i| self.free[3 * a + i]))
            })
            .filter(|&f| f != usize::MAX)
            .collect()
    }

    /// The nested-dissection order of the nodes, on the full adjacency (without the node
    /// itself) built from the upper one.
    fn dissection_order(&self) -> Vec<usize> {
        let n_nodes = self.nbr_ptr.len() - 1;
        let upper = |a: usize| {
            self.nbr[self.nbr_ptr[a]..self.nbr_ptr[a + 1]]
                .iter()
                .copied()
                .filter(move |&m| m != a)
        };
        let mut adj_ptr = vec![0; n_nodes + 1];
        for a in 0..n_nodes {
            for m in upper(a) {
                adj_ptr[a + 1] += 1;
                adj_ptr[m + 1] += 1;
            }
        }
        for a in 0..n_nodes {
            adj_ptr[a + 1] += adj_ptr[a];
        }
        let mut next = adj_ptr.clone();
        let mut adj = vec![0; adj_ptr[n_nodes]];
        for a in 0..n_nodes {
            for m in upper(a) {
                adj[next[a]] = m;
                next[a] += 1;
                adj[next[m]] = a;
                next[m] += 1;
            }
        }
        nested_dissection(&NodeGraph {
            coords: &self.coords,
            adj_ptr: &adj_ptr,
            adj: &adj,
        })
    }
}

/// The inverse of the permutation `order` (old index at each new position).
fn inverse(order: &[usize]) -> Vec<usize> {
    let mut inv = vec![0; order.len()];
    for (new, &old) in order.iter().enumerate() {
        inv[old] = new;
    }
    inv
}

impl WarpingSolver {
    /// Solves E V = F under the constraints Ψᵀ H V = 0 (F: dofs × k), in F's storage.
    pub fn solve(&self, mut f: DMatrix<f64>) -> DMatrix<f64> {
        let k = f.ncols();
        let gi = DMatrix::from_fn(4, 4, |i, j| self.gram_inv[(i, j)]);
        let content = &gi * tr_mul(&self.psi, &f);
        sub_mul(&mut f, &self.h_psi, &content);
        // F̃ is replaced by V, four columns at a time, its rows in the factor's order; the
        // pinned dofs' rows of V are zero
        let mut x = vec![[0.0; 4]; self.row.len()];
        for c0 in (0..k).step_by(4) {
            let cols = c0..k.min(c0 + 4);
            for (g, &fr) in self.free.iter().enumerate() {
                if fr != usize::MAX {
                    let xr = &mut x[self.row[fr]];
                    *xr = [0.0; 4];
                    for j in cols.clone() {
                        xr[j - c0] = f[(g, j)];
                    }
                }
            }
            self.factor.solve_in_place(&mut x);
            for (g, &fr) in self.free.iter().enumerate() {
                for j in cols.clone() {
                    f[(g, j)] = if fr == usize::MAX {
                        0.0
                    } else {
                        x[self.row[fr]][j - c0]
                    };
                }
            }
        }
        let correction = &gi * tr_mul(&self.h_psi, &f);
        sub_mul(&mut f, &self.psi, &correction);
        f
    }
}

/// aᵀ b for tall matrices a, b (dofs × a few), as dot products of their columns.
pub fn tr_mul(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(a.ncols(), b.ncols(), |i, j| a.column(i).dot(&b.column(j)))
}

/// a ← a − b m for tall matrices a, b and a small m, column by column.
fn sub_mul(a: &mut DMatrix<f64>, b: &DMatrix<f64>, m: &DMatrix<f64>) {
    for j in 0..a.ncols() {
        for i in 0..b.ncols() {
            a.column_mut(j).axpy(-m[(i, j)], &b.column(i), 1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::section::generate;
    use crate::section::supernodal::tests::{faer_tree, upper_pattern};
    use crate::section::ElementKind;

    /// The assembly of a 7 × 5 mesh with every node block filled with distinct values; with
    /// `shuffled`, its nodes renumbered at random (as a Gmsh file may number them).
    fn filled(
        kind: ElementKind,
        decoupled: bool,
        shuffled: bool,
    ) -> (Arc<Topology>, Vec<[[f64; 3]; 3]>) {
        let mut mesh = generate::rectangle(0.04, 0.02, 7, 5, kind, 0);
        if shuffled {
            // a fixed pseudo-random permutation (Fisher–Yates on a linear congruential stream)
            let n = mesh.nodes.len();
            let mut new: Vec<usize> = (0..n).collect();
            let mut seed = 12345u64;
            for i in (1..n).rev() {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                new.swap(i, (seed >> 33) as usize % (i + 1));
            }
            let mut nodes = vec![[0.0; 2]; n];
            for (a, &p) in new.iter().enumerate() {
                nodes[p] = mesh.nodes[a];
            }
            mesh.nodes = nodes;
            for el in &mut mesh.elements {
                for a in &mut el.nodes {
                    *a = new[*a];
                }
            }
        }
        let elements: Vec<&[usize]> = mesh.elements.iter().map(|e| e.nodes.as_slice()).collect();
        let assembly = EnergyAssembly::with_envelope_limit(&mesh.nodes, &elements, decoupled, 0.0);
        let topology = Arc::clone(&assembly.topology);
        let blocks = (0..topology.nbr.len())
            .map(|k| std::array::from_fn(|i| std::array::from_fn(|j| (k * 9 + i * 3 + j) as f64)))
            .collect();
        (topology, blocks)
    }

    #[test]
    fn the_node_graph_gives_the_dofs_tree_column_counts_and_supernodes() {
        // against faer's walk over E's whole upper triangle (the transpose of the lower one),
        // coupled and decoupled, with the four pinned dofs (a whole node and one component of
        // another) left out, the nodes as generated and renumbered at random; the reach
        // pattern has the tree of the whole triangle (faer's own tree of it) and gives the same
        // supernodes
        let kinds = [
            ElementKind::T3,
            ElementKind::Q4,
            ElementKind::T6,
            ElementKind::Q8,
        ];
        for (kind, decoupled, shuffled) in kinds
            .into_iter()
            .flat_map(|k| [(k, false), (k, true)])
            .flat_map(|(k, d)| [(k, d, false), (k, d, true)])
        {
            let case = format!("{kind:?}, decoupled {decoupled}, shuffled {shuffled}");
            let (topology, blocks) = filled(kind, decoupled, shuffled);
            let layout = topology.layout().expect("layout");
            let upper = upper_pattern(&topology.lower(&layout, &blocks).0);
            let (ours, faers) = (layout.tree(), faer_tree(&upper));
            assert_eq!(ours.parent, faers.parent, "{case}");
            assert_eq!(ours.col_counts, faers.col_counts, "{case}");
            let of_reach = faer_tree(&layout.reach());
            assert_eq!(of_reach.parent, ours.parent, "{case}");
            assert_eq!(of_reach.col_counts, ours.col_counts, "{case}");
            let reach = SymbolicFactor::analyze(layout.reach(), layout.tree()).expect("reach");
            let whole = SymbolicFactor::analyze(upper, faers).expect("whole");
            assert_eq!(reach.structure(), whole.structure(), "{case}");
        }
    }

    #[test]
    fn groups_free_at_different_nodes_get_their_own_trees() {
        // decoupled, with the w1 dof of a few nodes pinned besides the four rigid-mode pins:
        // the two groups no longer have free dofs at the same nodes (each its own node walk)
        for kind in [ElementKind::Q4, ElementKind::T6] {
            let (t, blocks) = filled(kind, true, true);
            let mut free = t.free.clone();
            for a in [3, 11, 12] {
                free[3 * a] = usize::MAX;
            }
            let mut n_free = 0;
            for f in free.iter_mut().filter(|f| **f != usize::MAX) {
                *f = n_free;
                n_free += 1;
            }
            let t = Topology {
                free,
                n_free,
                coords: t.coords.clone(),
                decoupled: true,
                nbr_ptr: t.nbr_ptr.clone(),
                nbr: t.nbr.clone(),
            };
            let layout = t.layout().expect("layout");
            let upper = upper_pattern(&t.lower(&layout, &blocks).0);
            let (ours, faers) = (layout.tree(), faer_tree(&upper));
            assert_eq!(ours.parent, faers.parent, "{kind:?}");
            assert_eq!(ours.col_counts, faers.col_counts, "{kind:?}");
        }
    }

    #[test]
    fn the_lower_triangle_holds_the_entries_of_e_at_their_rows() {
        // E's entries read straight from the node blocks, in the layout's rows: the lower
        // triangle must hold each one (r ≥ c) once, with its value
        for kind in [ElementKind::Q8, ElementKind::T6] {
            for decoupled in [false, true] {
                let (t, blocks) = filled(kind, decoupled, true);
                let layout = t.layout().expect("layout");
                let row = layout.row();
                let mut want = std::collections::BTreeMap::new();
                for (k, (&m, block)) in t.nbr.iter().zip(&blocks).enumerate() {
                    // the node a whose upper neighbours hold block k
                    let a = t.nbr_ptr.partition_point(|&p| p <= k) - 1;
                    for (i, block_row) in block.iter().enumerate() {
                        for (j, &value) in block_row.iter().enumerate() {
                            let (fa, fm) = (t.free[3 * a + i], t.free[3 * m + j]);
                            if fa == usize::MAX
                                || fm == usize::MAX
                                || (m == a && j < i)
                                || !coupled(decoupled, i, j)
                            {
                                continue;
                            }
                            let (r, c) = (row[fa], row[fm]);
                            want.insert((r.max(c), r.min(c)), value);
                        }
                    }
                }
                let (lower, values) = t.lower(&layout, &blocks);
                let mut got = std::collections::BTreeMap::new();
                for c in 0..lower.n {
                    let rows = &lower.row_idx[lower.col_ptr[c]..lower.col_ptr[c + 1]];
                    for (e, &r) in rows.iter().enumerate() {
                        assert!(got.insert((r, c), values[lower.col_ptr[c] + e]).is_none());
                    }
                }
                assert_eq!(got, want, "{kind:?}, decoupled {decoupled}");
            }
        }
    }

    #[test]
    fn a_pivot_that_is_not_positive_is_named_by_its_node_and_component() {
        // E = I but for a negative w1 or w2 diagonal at node 7 (no pinned dof): both
        // factorizations, coupled and decoupled (the supernodal one then factors the
        // (w2, w3) and the w1 blocks apart), must name that dof, not a column of their orders
        let mesh = generate::rectangle(0.04, 0.02, 4, 3, ElementKind::Q8, 0);
        let elements: Vec<&[usize]> = mesh.elements.iter().map(|e| e.nodes.as_slice()).collect();
        let n = 3 * mesh.nodes.len();
        for max_flops in [f64::INFINITY, 0.0] {
            for decoupled in [false, true] {
                for component in [0, 1] {
                    let mut a = EnergyAssembly::with_envelope_limit(
                        &mesh.nodes,
                        &elements,
                        decoupled,
                        max_flops,
                    );
                    for k in 0..mesh.nodes.len() {
                        let mut block = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
                        if k == 7 {
                            block[component][component] = -1.0;
                        }
                        a.add_block(k, k, &block);
                    }
                    let e = a
                        .factor(DMatrix::zeros(n, 4), DMatrix::zeros(n, 4))
                        .err()
                        .expect("not positive definite");
                    let want = format!("at the warping w{} of node 7", component + 1);
                    assert!(
                        e.0.contains(&want),
                        "{max_flops}, decoupled {decoupled}: {}",
                        e.0
                    );
                }
            }
        }
    }
}
