//! Supernodal Cholesky factor A = L Lᵀ of a large symmetric positive definite matrix given
//! in its elimination order, for the warping matrix of large sections: faer's supernodes
//! (from an elimination tree and column counts given, `pattern.rs`) and numeric
//! factorization, and the triangular sweeps written here, four right-hand sides a row.
//!
//! A supernode is a run of columns j₀..j₀+c of L with one pattern below its diagonal block
//! (George & Liu 1981, "Computer solution of large sparse positive definite systems", §5.4;
//! Ng & Peyton 1993, "Block sparse Cholesky algorithms on advanced uniprocessor computers",
//! SIAM J. Sci. Comput. 14, 1034–1056). faer stores it column-major as a dense
//! (c + m) × c block: the c rows of the diagonal block, then the m rows of the pattern. So
//! the rows j₀..j₀+c of the solution followed by its pattern rows, gathered into one
//! contiguous buffer, meet each column of the block as one contiguous column of an envelope
//! factor, and the sweeps are the envelope factor's column kernels (`sweep.rs`):
//!   forward, L y = b:  y_j ← y_j / L_jj,  y_i −= L_ij y_j  (i below j in the block);
//!   backward, Lᵀ x = y: x_j = (y_j − Σ_{i in pattern} L_ij x_i − Σ_{i in block, i>j} L_ij x_i)
//!   / L_jj, supernodes in reverse order; the pattern sums of all the block's columns first,
//!   in the columns' memory order (so that L streams forward in both sweeps).
//! One vector operation per entry of L and sweep, with no per-supernode dense-kernel
//! dispatch: faer's own solve, which calls its matrix kernels for every supernode (and
//! permutes the right-hand sides), took 93–108 ms against this one's 58–66 ms on the
//! 181 799 unknowns of a 20 000-Q8 section (four right-hand sides, three runs each), where
//! streaming the 151 MB of L twice sets the floor.
//!
//! A large factor's sweeps run on two threads (`Split`): two parts of the elimination
//! forest that share no row of L, each a run of supernodes (a postorder: a subtree is a run
//! ending at its root), below the supernodes of their common ancestors. Forward, each part
//! updates its own rows and, in a buffer of its own, the ancestors' rows; the buffers are
//! added to those rows in a fixed order, then the ancestors are swept. Backward, the
//! ancestors first, then the two parts, which only read the ancestors' rows. The same
//! operations whether or not the helper thread starts, so the same bits; against one thread
//! the ancestors' rows sum their updates in another order (round-off). The 20 000-Q8
//! section, w1 and (w2, w3) then in one factor (the w1 block and part of the other against
//! the rest, 11.3 and 6.9 million entries, 0.6 million in the ancestors): 63–76 ms a solve
//! on one thread, 36–42 ms on two. (The warping solve now factors the two blocks apart, each
//! split for its sweeps.)
//!
//! The matrix comes already permuted to its elimination order (the nested dissection of
//! [`super::ordering`]): the symbolic analysis reads a pattern with the upper triangle's
//! elimination reach, the numeric factorization the lower triangle, and neither copies A to
//! permute it. The two are separate steps ([`SymbolicFactor::analyze`],
//! [`SymbolicFactor::factor`]) on patterns made apart: the analysis needs no values, so it
//! can run while the matrix is being assembled and its lower triangle formed.

use super::skyline::NotPositiveDefinite;
use super::sweep::{self, Rhs, Sweeps};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltError;
use faer::sparse::linalg::cholesky::simplicial::EliminationTreeRef;
use faer::sparse::linalg::cholesky::supernodal::{
    factorize_supernodal_numeric_llt, factorize_supernodal_numeric_llt_scratch,
    factorize_supernodal_symbolic_cholesky, factorize_supernodal_symbolic_cholesky_scratch,
    SymbolicSupernodalCholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::Par;
use std::mem::MaybeUninit;

/// The pattern of one triangle of a symmetric matrix, or of part of one (a reach pattern,
/// [`SymbolicFactor::analyze`]), in compressed columns (the rows of a column in any order,
/// each at most once): column j's rows are `row_idx[col_ptr[j]..col_ptr[j + 1]]`, all ≥ j
/// in the lower triangle, all ≤ j in the upper one. Its values come in the same order.
#[derive(Clone, Debug, PartialEq)]
pub struct Pattern {
    /// The dimension.
    pub n: usize,
    /// Column offsets (n + 1).
    pub col_ptr: Vec<usize>,
    /// Row of each entry.
    pub row_idx: Vec<usize>,
}

impl Pattern {
    /// Splits off the columns from `at` on, renumbered from 0 (`at` becomes 0), as the
    /// second block of a block-diagonal matrix: its entries must lie in rows ≥ `at` (and
    /// this pattern's in rows < `at`). The entries' values split at `col_ptr[at]`.
    pub fn split_off(&mut self, at: usize) -> Pattern {
        let base = self.col_ptr[at];
        debug_assert!(
            self.row_idx[..base].iter().all(|&r| r < at)
                && self.row_idx[base..].iter().all(|&r| r >= at),
            "an entry crosses the blocks' boundary"
        );
        let col_ptr = self.col_ptr[at..].iter().map(|&p| p - base).collect();
        self.col_ptr.truncate(at + 1);
        let row_idx = self
            .row_idx
            .split_off(base)
            .into_iter()
            .map(|r| r - at)
            .collect();
        let n = self.n - at;
        self.n = at;
        Pattern {
            n,
            col_ptr,
            row_idx,
        }
    }
}

/// The elimination tree of a symmetric pattern and the column counts of its Cholesky factor.
#[derive(Clone, Debug, PartialEq)]
pub struct EliminationTree {
    /// The parent of each column (the first row below the diagonal of its column of L), or
    /// −1 for a root.
    pub parent: Vec<isize>,
    /// The number of entries of each column of L, its diagonal included.
    pub col_counts: Vec<usize>,
}

impl EliminationTree {
    /// Splits off the columns from `at` on, renumbered from 0, as [`Pattern::split_off`]:
    /// the tree of the second block of a block-diagonal matrix (no parent crosses `at`).
    pub fn split_off(&mut self, at: usize) -> EliminationTree {
        debug_assert!(
            self.parent[..at].iter().all(|&p| p < at as isize)
                && self.parent[at..].iter().all(|&p| p < 0 || p >= at as isize),
            "a parent crosses the blocks' boundary"
        );
        let parent = self
            .parent
            .split_off(at)
            .into_iter()
            .map(|p| if p < 0 { p } else { p - at as isize })
            .collect();
        EliminationTree {
            parent,
            col_counts: self.col_counts.split_off(at),
        }
    }

    /// Whether it is a forest of n columns whose parents come after their children and
    /// whose columns hold at least their diagonal and at most the rows from it to n: the
    /// invariants faer's supernodal analysis indexes by without checks.
    fn is_well_formed(&self, n: usize) -> bool {
        self.parent.len() == n
            && self.col_counts.len() == n
            && self
                .parent
                .iter()
                .enumerate()
                .all(|(j, &p)| p == -1 || (p > j as isize && (p as usize) < n))
            && self
                .col_counts
                .iter()
                .enumerate()
                .all(|(j, &c)| c >= 1 && c <= n - j)
    }
}

/// Why the factorization failed.
#[derive(Clone, Debug, PartialEq)]
pub enum FactorError {
    /// The symbolic analysis failed (faer's message: out of memory, index overflow).
    Symbolic(String),
    /// A pivot was not positive: the matrix is not positive definite.
    NotPositiveDefinite(NotPositiveDefinite),
}

impl FactorError {
    /// The error of a block whose rows start at row `start` of the whole matrix, in the
    /// whole matrix's rows.
    pub fn shifted(self, start: usize) -> FactorError {
        match self {
            FactorError::NotPositiveDefinite(p) => {
                FactorError::NotPositiveDefinite(NotPositiveDefinite {
                    column: p.column + start,
                })
            }
            e => e,
        }
    }
}

/// The symbolic factor of a pattern: its supernodes, and the storage of L with its pages
/// already touched (a fresh page costs a fault on first write; taken here, the faults can
/// fall on another thread than the numeric factorization).
pub struct SymbolicFactor {
    symbolic: SymbolicSupernodalCholesky<usize>,
    values: Vec<f64>,
}

impl SymbolicFactor {
    /// The supernodes of the matrix of elimination tree and column counts `tree`, read
    /// through `reach`: a pattern with the elimination reach of the matrix's upper triangle
    /// (the upper triangle itself, or fewer entries with the same reach, as the warping
    /// solve builds from the node graph). A tree that is not a forest whose parents follow
    /// their children is refused; one that is, but is not the tree of `reach`, may make
    /// faer panic (a bug of the caller, never memory unsafety).
    pub fn analyze(reach: Pattern, tree: EliminationTree) -> Result<Self, FactorError> {
        let n = reach.n;
        if !tree.is_well_formed(n) {
            return Err(FactorError::Symbolic(
                "the elimination tree is not a forest of its columns".into(),
            ));
        }
        let reach =
            SymbolicSparseColMat::new_unsorted_checked(n, n, reach.col_ptr, None, reach.row_idx);
        let mut scratch =
            MemBuffer::try_new(factorize_supernodal_symbolic_cholesky_scratch::<usize>(n))
                .map_err(symbolic_error)?;
        // SAFETY: faer's documentation asks for the array of `prefactorize_symbolic_cholesky`;
        // what faer 0.24.4 relies on without checks (`EliminationTreeRef::as_bound`, read in
        // its source) is only that each parent is −1 or a column below n, which
        // `is_well_formed` guarantees for any tree given here (every other index faer derives
        // from the tree and counts is bounds-checked). Re-read on any upgrade of faer (pinned
        // in Cargo.toml for that reason). The warping solve's tree is faer's own tree of its
        // reach pattern (tests of `warping`).
        #[allow(unsafe_code)]
        let etree = unsafe { EliminationTreeRef::<usize>::from_inner(&tree.parent) };
        let symbolic = factorize_supernodal_symbolic_cholesky(
            reach.as_ref(),
            etree,
            &tree.col_counts,
            MemStack::new(&mut scratch),
            Default::default(),
        )
        .map_err(symbolic_error)?;
        let values = touched_zeros(symbolic.len_val()).map_err(symbolic_error)?;
        Ok(SymbolicFactor { symbolic, values })
    }

    /// The supernodes' first columns and the rows of their patterns.
    #[cfg(test)]
    pub fn structure(&self) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
        let s = &self.symbolic;
        (
            s.supernode_begin().to_vec(),
            s.col_ptr_for_row_idx().to_vec(),
            s.row_idx().to_vec(),
        )
    }

    /// The numeric factorization of the analysed matrix, whose lower triangle has the
    /// pattern `lower` (whose transpose has the analysed reach) and the entries `values`.
    pub fn factor(self, lower: Pattern, values: &[f64]) -> Result<SupernodalCholesky, FactorError> {
        let SymbolicFactor {
            symbolic,
            values: mut l_values,
        } = self;
        let n = lower.n;
        if n != symbolic.nrows() {
            return Err(FactorError::Symbolic(format!(
                "a matrix of {n} rows given to the analysis of {}",
                symbolic.nrows()
            )));
        }
        let lower =
            SymbolicSparseColMat::new_unsorted_checked(n, n, lower.col_ptr, None, lower.row_idx);
        let lower = SparseColMatRef::new(lower.as_ref(), values);
        let mut scratch =
            MemBuffer::try_new(factorize_supernodal_numeric_llt_scratch::<usize, f64>(
                &symbolic,
                Par::Seq,
                Default::default(),
            ))
            .map_err(symbolic_error)?;
        factorize_supernodal_numeric_llt(
            &mut l_values,
            lower,
            Default::default(),
            &symbolic,
            Par::Seq,
            MemStack::new(&mut scratch),
            Default::default(),
        )
        .map_err(|LltError::NonPositivePivot { index }| {
            FactorError::NotPositiveDefinite(NotPositiveDefinite { column: index })
        })?;
        let longest = (0..symbolic.n_supernodes())
            .map(|s| {
                let (begin, end) = (symbolic.supernode_begin()[s], symbolic.supernode_end()[s]);
                end - begin + symbolic.supernode(s).pattern().len()
            })
            .max()
            .unwrap_or(0);
        Ok(SupernodalCholesky {
            split: split(&symbolic, SPLIT_MIN),
            symbolic,
            values: l_values,
            longest,
        })
    }
}

/// The supernodal factor L.
pub struct SupernodalCholesky {
    symbolic: SymbolicSupernodalCholesky<usize>,
    values: Vec<f64>,
    /// The longest supernode, rows of its diagonal block and pattern (the sweeps' buffer).
    longest: usize,
    /// Where the sweeps split in two, for a large factor whose tree branches.
    split: Option<Split>,
}

/// Two parts of the supernodes that share no row of L: the supernodes `0..a` and `a..b` are
/// each a run of whole subtrees of the elimination forest whose roots' parents lie in `b..`
/// (or that are roots of the forest), `b..` the rest. In the forward sweep each part updates
/// only its own rows and the later ones, in the backward sweep it reads only those: the two
/// run on two threads, the forward one with a buffer of its updates of the later rows each.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Split {
    a: usize,
    b: usize,
}

/// Below this many entries of L (8 MiB) the sweeps run on one thread (a thread costs some
/// 50 µs to start; a sweep over 8 MiB some 3 ms).
const SPLIT_MIN: usize = 1 << 20;

/// The split of the sweeps of `symbolic` (none below `min_len` entries of L): of the cuts
/// between the subtrees at the top of the elimination forest, the one of the shortest
/// critical path, max(part a, part b) + later supernodes, in entries of L. The top subtrees
/// are refined from the last: its root joins the later supernodes and its children's
/// subtrees take its place (supernodes come in a postorder: a subtree is a run of them that
/// ends at its root, so the parts stay runs). `None` where no cut beats one thread by a
/// tenth.
fn split(symbolic: &SymbolicSupernodalCholesky<usize>, min_len: usize) -> Option<Split> {
    let n_s = symbolic.n_supernodes();
    if symbolic.len_val() < min_len || n_s < 2 {
        return None;
    }
    let begin = symbolic.supernode_begin();
    let supernode_of = |row: usize| begin.partition_point(|&b| b <= row) - 1;
    // children (the parent: the supernode of the first pattern row), each subtree's first
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n_s];
    let mut top: Vec<usize> = Vec::new();
    let mut first = (0..n_s).collect::<Vec<_>>();
    for s in 0..n_s {
        match symbolic.supernode(s).pattern().first() {
            Some(&row) => {
                let p = supernode_of(row);
                if p <= s {
                    return None;
                }
                children[p].push(s);
                first[p] = first[p].min(first[s]);
            }
            None => top.push(s),
        }
    }
    let ptr = symbolic.col_ptr_for_val();
    let entries = |from: usize, to: usize| ptr[to] - ptr[from];
    let total = entries(0, n_s);
    let (mut best, mut best_path) = (None, total - total / 10);
    let mut later = n_s;
    loop {
        // the subtrees must tile 0..later in order
        let tiles = top.first().is_some_and(|&k| first[k] == 0)
            && top.windows(2).all(|k| first[k[1]] == k[0] + 1)
            && top.last() == Some(&(later - 1));
        if !tiles {
            return best;
        }
        for &k in &top[..top.len() - 1] {
            let a = k + 1;
            let path = entries(0, a).max(entries(a, later)) + entries(later, n_s);
            if path < best_path {
                (best, best_path) = (Some(Split { a, b: later }), path);
            }
        }
        let Some(last) = top.pop() else {
            return best;
        };
        later = last;
        top.append(&mut children[last]);
    }
}

impl SupernodalCholesky {
    /// The number of rows.
    pub fn n(&self) -> usize {
        self.symbolic.nrows()
    }

    /// Solves L Lᵀ X = B in place, four right-hand sides at a time (`x[i]` is row i). AVX2
    /// where the processor has it (the same operations: the same result bit for bit).
    pub fn solve_in_place(&self, x: &mut [Rhs]) {
        sweep::solve(self, x);
    }

    /// Supernode s: its first column, its number of columns, the rows of its pattern and its
    /// values (column-major, the diagonal block's rows then the pattern's).
    fn supernode(&self, s: usize) -> (usize, usize, &[usize], &[f64]) {
        let symbolic = &self.symbolic;
        let ptr = symbolic.col_ptr_for_val();
        let begin = symbolic.supernode_begin()[s];
        (
            begin,
            symbolic.supernode_end()[s] - begin,
            symbolic.supernode(s).pattern(),
            &self.values[ptr[s]..ptr[s + 1]],
        )
    }
}

/// The rows of the solution that one part of a sweep works on: its own rows `own`, from row
/// `first`, and the rows from `top` on in `rest` (the later parts' rows: a buffer of their
/// updates in the forward sweep, their final values in the backward one). A supernode's rows
/// and pattern lie in these two ranges.
struct Rows<'a, R> {
    own: &'a mut [Rhs],
    first: usize,
    rest: R,
    top: usize,
}

impl<R: AsRef<[Rhs]>> Rows<'_, R> {
    /// `w` ← the rows begin..begin + c, then the rows `pattern`.
    fn gather(&self, w: &mut Vec<Rhs>, begin: usize, c: usize, pattern: &[usize]) {
        w.clear();
        w.extend_from_slice(&self.own[begin - self.first..begin - self.first + c]);
        let rest = self.rest.as_ref();
        w.extend(pattern.iter().map(|&i| {
            if i < self.top {
                self.own[i - self.first]
            } else {
                rest[i - self.top]
            }
        }));
    }
}

impl SupernodalCholesky {
    /// The forward sweep L y = b over the supernodes `range`.
    #[inline(always)]
    fn forward(
        &self,
        range: std::ops::Range<usize>,
        x: &mut Rows<'_, &mut [Rhs]>,
        w: &mut Vec<Rhs>,
        sub: &impl Fn(&mut [Rhs], &[f64], &Rhs),
    ) {
        for s in range {
            let (begin, c, pattern, block) = self.supernode(s);
            x.gather(w, begin, c, pattern);
            let ld = w.len();
            for (j, col) in block.chunks_exact(ld).enumerate() {
                let (head, below) = w[j..].split_at_mut(1);
                let yj = &mut head[0];
                for v in yj.iter_mut() {
                    *v /= col[j];
                }
                sub(below, &col[j + 1..], yj);
            }
            let first = x.first;
            x.own[begin - first..begin - first + c].copy_from_slice(&w[..c]);
            for (&i, wi) in pattern.iter().zip(&w[c..]) {
                if i < x.top {
                    x.own[i - first] = *wi;
                } else {
                    x.rest[i - x.top] = *wi;
                }
            }
        }
    }

    /// The backward sweep Lᵀ x = y over the supernodes `range`, in reverse.
    #[inline(always)]
    fn backward(
        &self,
        range: std::ops::Range<usize>,
        x: &mut Rows<'_, &[Rhs]>,
        w: &mut Vec<Rhs>,
        dot: &impl Fn(&[f64], &[Rhs]) -> Rhs,
    ) {
        let mut below_sums: Vec<Rhs> = Vec::with_capacity(self.longest);
        for s in range.rev() {
            let (begin, c, pattern, block) = self.supernode(s);
            x.gather(w, begin, c, pattern);
            let ld = w.len();
            // the pattern rows' part of each column's sum first, the columns in memory order
            // (a forward stream of L), then the diagonal block's columns in reverse
            below_sums.clear();
            below_sums.extend(block.chunks_exact(ld).map(|col| dot(&col[c..], &w[c..])));
            for (j, col) in block.chunks_exact(ld).enumerate().rev() {
                let (head, below) = w[j..c].split_at_mut(1);
                let top = dot(&col[j + 1..c], below);
                for k in 0..4 {
                    head[0][k] = (head[0][k] - (below_sums[j][k] + top[k])) / col[j];
                }
            }
            let first = x.first;
            x.own[begin - first..begin - first + c].copy_from_slice(&w[..c]);
        }
    }
}

impl Sweeps for SupernodalCholesky {
    /// The two sweeps, each supernode's rows gathered into `w` (its diagonal block's rows,
    /// then its pattern). With a [`Split`], its two parts on two threads (module
    /// documentation).
    #[inline(always)]
    fn sweeps_with(
        &self,
        x: &mut [Rhs],
        sub: impl Fn(&mut [Rhs], &[f64], &Rhs) + Sync,
        dot: impl Fn(&[f64], &[Rhs]) -> Rhs + Sync,
    ) {
        let symbolic = &self.symbolic;
        let (n, n_s) = (symbolic.nrows(), symbolic.n_supernodes());
        debug_assert_eq!(x.len(), n);
        let mut w: Vec<Rhs> = Vec::with_capacity(self.longest);
        let Some(Split { a, b }) = self.split else {
            let mut rows = Rows {
                own: x,
                first: 0,
                rest: &mut [][..],
                top: n,
            };
            self.forward(0..n_s, &mut rows, &mut w, &sub);
            let mut rows = Rows {
                own: rows.own,
                first: 0,
                rest: &[][..],
                top: n,
            };
            self.backward(0..n_s, &mut rows, &mut w, &dot);
            return;
        };
        let begin = symbolic.supernode_begin();
        let (ra, rb) = (begin[a], if b < n_s { begin[b] } else { n });
        let (xa, rest) = x.split_at_mut(ra);
        let (xb, xt) = rest.split_at_mut(rb - ra);
        // forward: the two parts apart, each with its own buffer of updates to the later rows,
        // added to them in a fixed order; then the rest
        let (mut da, mut db) = (vec![[0.0; 4]; n - rb], vec![[0.0; 4]; n - rb]);
        let mut part_a = Rows {
            own: xa,
            first: 0,
            rest: &mut da[..],
            top: rb,
        };
        let mut part_b = Rows {
            own: xb,
            first: ra,
            rest: &mut db[..],
            top: rb,
        };
        self.in_parallel(
            |w| self.forward(0..a, &mut part_a, w, &sub),
            |w| self.forward(a..b, &mut part_b, w, &sub),
        );
        let (xa, xb) = (part_a.own, part_b.own);
        for ((xi, ai), bi) in xt.iter_mut().zip(&da).zip(&db) {
            for k in 0..4 {
                xi[k] += ai[k];
                xi[k] += bi[k];
            }
        }
        let mut later = Rows {
            own: xt,
            first: rb,
            rest: &mut [][..],
            top: n,
        };
        self.forward(b..n_s, &mut later, &mut w, &sub);
        // backward: the later rows first, then the two parts apart, reading them
        let mut later = Rows {
            own: later.own,
            first: rb,
            rest: &[][..],
            top: n,
        };
        self.backward(b..n_s, &mut later, &mut w, &dot);
        let xt: &[Rhs] = later.own;
        let mut part_a = Rows {
            own: xa,
            first: 0,
            rest: xt,
            top: rb,
        };
        let mut part_b = Rows {
            own: xb,
            first: ra,
            rest: xt,
            top: rb,
        };
        self.in_parallel(
            |w| self.backward(0..a, &mut part_a, w, &dot),
            |w| self.backward(a..b, &mut part_b, w, &dot),
        );
    }
}

impl SupernodalCholesky {
    /// Runs `first` here and `second` on a helper thread (each with a buffer of its own), or
    /// both here where no thread can be started: the same operations either way. A panic of
    /// the helper is raised again here with its own payload.
    fn in_parallel(
        &self,
        first: impl FnOnce(&mut Vec<Rhs>),
        second: impl FnOnce(&mut Vec<Rhs>) + Send,
    ) {
        let longest = self.longest;
        let buffer = move || Vec::with_capacity(longest);
        let mut second = Some(second);
        std::thread::scope(|scope| {
            let helper = std::thread::Builder::new()
                .name("beamfmu section sweeps".into())
                .spawn_scoped(scope, || {
                    if let Some(f) = second.take() {
                        f(&mut buffer())
                    }
                });
            first(&mut buffer());
            if let Ok(Err(panic)) = helper.map(|h| h.join()) {
                std::panic::resume_unwind(panic)
            }
        });
        // no helper could be started
        if let Some(f) = second.take() {
            f(&mut buffer())
        }
    }
}

/// Below this many entries (4 MiB) the pages of a new array are touched on one thread.
const TOUCH_ALONE: usize = 1 << 19;

/// `len` zeros with every page already written: the allocation's fresh pages fault on
/// their first write (2.9 µs each here, 37 000 of them for the 151 MB factor of a 20 000-Q8
/// section), on two threads for a large array (half the pages each).
fn touched_zeros(len: usize) -> Result<Vec<f64>, std::collections::TryReserveError> {
    let mut values: Vec<f64> = Vec::new();
    values.try_reserve_exact(len)?;
    let zero = |part: &mut [MaybeUninit<f64>]| part.fill(MaybeUninit::new(0.0));
    let half = len / 2;
    let spare = &mut values.spare_capacity_mut()[..len];
    if len < TOUCH_ALONE {
        zero(spare);
    } else {
        let (first, second) = spare.split_at_mut(half);
        let helped = std::thread::scope(|scope| {
            let helper = std::thread::Builder::new()
                .name("beamfmu section pages".into())
                .spawn_scoped(scope, move || zero(second));
            zero(first);
            match helper.map(|h| h.join()) {
                // the helper's own panic, not the scope's "a scoped thread panicked"
                Ok(Err(panic)) => std::panic::resume_unwind(panic),
                joined => joined.is_ok(),
            }
        });
        if !helped {
            zero(&mut values.spare_capacity_mut()[half..len]);
        }
    }
    // SAFETY: the first `len` elements were all written above (both halves, the second by
    // the helper thread, joined at the end of the scope, or here without one).
    #[allow(unsafe_code)]
    unsafe {
        values.set_len(len)
    };
    Ok(values)
}

/// faer's error of the symbolic analysis or of a workspace allocation.
fn symbolic_error(e: impl std::fmt::Debug) -> FactorError {
    FactorError::Symbolic(format!("{e:?}"))
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use faer::sparse::linalg::cholesky::simplicial::{
        prefactorize_symbolic_cholesky, prefactorize_symbolic_cholesky_scratch,
    };

    /// The five-point Laplacian of an nx × ny grid plus the identity (positive definite), its
    /// lower triangle in the grid's order with the rows of each column reversed (unsorted).
    fn grid(nx: usize, ny: usize) -> (Pattern, Vec<f64>) {
        let n = nx * ny;
        let mut col_ptr = vec![0];
        let (mut row_idx, mut values) = (Vec::new(), Vec::new());
        for j in 0..n {
            let mut col = vec![(j, 5.0 + (j % 7) as f64 * 0.1)];
            if j % nx + 1 < nx {
                col.push((j + 1, -1.0));
            }
            if j + nx < n {
                col.push((j + nx, -1.0 - 0.01 * (j % 3) as f64));
            }
            for (i, v) in col.into_iter().rev() {
                row_idx.push(i);
                values.push(v);
            }
            col_ptr.push(row_idx.len());
        }
        let pattern = Pattern {
            n,
            col_ptr,
            row_idx,
        };
        (pattern, values)
    }

    /// The pattern of the upper triangle of the symmetric matrix whose lower triangle is `a`
    /// (column j of the upper triangle holds row j of the lower one).
    pub(in crate::section) fn upper_pattern(a: &Pattern) -> Pattern {
        let n = a.n;
        let mut col_ptr = vec![0; n + 1];
        for &i in &a.row_idx {
            col_ptr[i + 1] += 1;
        }
        for i in 0..n {
            col_ptr[i + 1] += col_ptr[i];
        }
        let mut next = col_ptr.clone();
        let mut row_idx = vec![0; a.row_idx.len()];
        for j in 0..n {
            for &i in &a.row_idx[a.col_ptr[j]..a.col_ptr[j + 1]] {
                row_idx[next[i]] = j;
                next[i] += 1;
            }
        }
        Pattern {
            n,
            col_ptr,
            row_idx,
        }
    }

    /// faer's elimination tree and column counts of the pattern `upper`.
    pub(in crate::section) fn faer_tree(upper: &Pattern) -> EliminationTree {
        let n = upper.n;
        let upper = SymbolicSparseColMat::new_unsorted_checked(
            n,
            n,
            upper.col_ptr.clone(),
            None,
            upper.row_idx.clone(),
        );
        let mut parent = vec![0isize; n];
        let mut col_counts = vec![0usize; n];
        let mut scratch = MemBuffer::new(prefactorize_symbolic_cholesky_scratch::<usize>(
            n,
            upper.compute_nnz(),
        ));
        prefactorize_symbolic_cholesky(
            &mut parent,
            &mut col_counts,
            upper.as_ref(),
            MemStack::new(&mut scratch),
        );
        EliminationTree { parent, col_counts }
    }

    fn factor(a: &(Pattern, Vec<f64>)) -> Result<SupernodalCholesky, FactorError> {
        let upper = upper_pattern(&a.0);
        let tree = faer_tree(&upper);
        SymbolicFactor::analyze(upper, tree)?.factor(a.0.clone(), &a.1)
    }

    /// y = A x for the symmetric A of lower triangle `a`.
    fn multiply((a, values): &(Pattern, Vec<f64>), x: &[Rhs]) -> Vec<Rhs> {
        let mut y = vec![[0.0; 4]; a.n];
        for j in 0..a.n {
            let entries = a.col_ptr[j]..a.col_ptr[j + 1];
            for (&i, &v) in a.row_idx[entries.clone()].iter().zip(&values[entries]) {
                for k in 0..4 {
                    y[i][k] += v * x[j][k];
                    if i != j {
                        y[j][k] += v * x[i][k];
                    }
                }
            }
        }
        y
    }

    #[test]
    fn a_block_diagonal_pattern_and_tree_split_into_their_blocks() {
        // two grids side by side: the columns from the second grid's first on, renumbered,
        // are the second grid's pattern and tree; what is left is the first grid's
        let ((a, _), (b, _)) = (grid(3, 2), grid(2, 4));
        let mut both = a.clone();
        for j in 0..b.n {
            let rows = &b.row_idx[b.col_ptr[j]..b.col_ptr[j + 1]];
            both.row_idx.extend(rows.iter().map(|r| r + a.n));
            both.col_ptr.push(both.row_idx.len());
        }
        both.n += b.n;
        let mut tree = faer_tree(&upper_pattern(&both));
        let second_tree = tree.split_off(a.n);
        assert_eq!(second_tree, faer_tree(&upper_pattern(&b)));
        assert_eq!(tree, faer_tree(&upper_pattern(&a)));
        let second = both.split_off(a.n);
        assert_eq!((both, second), (a, b));
    }

    #[test]
    fn the_solve_returns_the_vectors_whose_products_it_is_given() {
        // grids from one row to many (supernodes of one to many columns, wide patterns);
        // B = A X for a known X, the solve must return X to round-off
        for (nx, ny) in [(1, 1), (1, 9), (7, 1), (5, 6), (12, 17), (31, 8)] {
            let a = grid(nx, ny);
            let l = factor(&a).expect("positive definite");
            let x: Vec<Rhs> = (0..a.0.n)
                .map(|i| std::array::from_fn(|k| (i as f64 * 0.37 + k as f64).sin() + 0.5))
                .collect();
            let mut b = multiply(&a, &x);
            l.solve_in_place(&mut b);
            for (got, want) in b.iter().flatten().zip(x.iter().flatten()) {
                assert!((got - want).abs() < 1e-13, "{nx} x {ny}: {got} vs {want}");
            }
        }
    }

    /// Two grids that share no entry (rows 0..120 and 120..237) and seven rows coupled to
    /// both and to each other, last: a tree with two subtrees under a chain, diagonally
    /// dominant.
    fn two_grids_and_a_separator() -> (Pattern, Vec<f64>) {
        let (ga, gb) = (grid(12, 10), grid(9, 13));
        let (na, nb, ns) = (ga.0.n, gb.0.n, 7);
        let n = na + nb + ns;
        let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        for ((g, values), offset) in [(&ga, 0), (&gb, na)] {
            for j in 0..g.n {
                let entries = g.col_ptr[j]..g.col_ptr[j + 1];
                for (&i, &v) in g.row_idx[entries.clone()].iter().zip(&values[entries]) {
                    cols[j + offset].push((i + offset, v));
                }
            }
        }
        for r in 0..ns {
            let sep = na + nb + r;
            cols[na - 1 - 3 * r].push((sep, -0.5));
            cols[na + nb - 1 - 5 * r].push((sep, -0.5));
            cols[sep].push((sep, 6.0));
            if r + 1 < ns {
                cols[sep].push((sep + 1, -0.3));
            }
        }
        let mut pattern = Pattern {
            n,
            col_ptr: vec![0],
            row_idx: Vec::new(),
        };
        let mut values = Vec::new();
        for col in cols {
            for (i, v) in col {
                pattern.row_idx.push(i);
                values.push(v);
            }
            pattern.col_ptr.push(pattern.row_idx.len());
        }
        (pattern, values)
    }

    #[test]
    fn the_sweeps_split_in_two_solve_as_the_whole() {
        // the same solve with its two parts apart (as on two threads) and in one piece:
        // both return X from A X, and agree to round-off (the later rows' updates are summed
        // in another order)
        let a = two_grids_and_a_separator();
        let mut l = factor(&a).expect("positive definite");
        assert_eq!(l.split, None, "a small factor stays on one thread");
        let x: Vec<Rhs> = (0..a.0.n)
            .map(|i| std::array::from_fn(|k| (i as f64 * 0.53 + k as f64).cos() + 0.25))
            .collect();
        let b = multiply(&a, &x);
        let mut whole = b.clone();
        l.solve_in_place(&mut whole);
        l.split = split(&l.symbolic, 0);
        let Some(Split { a: cut, b: top }) = l.split else {
            panic!("the tree branches below the separator");
        };
        assert!(0 < cut && cut < top && top < l.symbolic.n_supernodes());
        let mut parts = b.clone();
        l.solve_in_place(&mut parts);
        let mut portable = b;
        sweep::solve_portable(&l, &mut portable);
        for ((p, w), (q, want)) in parts
            .iter()
            .flatten()
            .zip(whole.iter().flatten())
            .zip(portable.iter().flatten().zip(x.iter().flatten()))
        {
            assert!(
                (p - want).abs() < 1e-13 && (w - want).abs() < 1e-13,
                "{p} {w} {want}"
            );
            assert!(
                (p - w).abs() < 1e-14 && p.to_bits() == q.to_bits(),
                "{p} {w} {q}"
            );
        }
    }

    #[test]
    fn the_portable_and_the_avx2_sweeps_agree_bit_for_bit() {
        let a = grid(9, 11);
        let n = a.0.n;
        let l = factor(&a).expect("positive definite");
        let b: Vec<Rhs> = (0..n)
            .map(|i| std::array::from_fn(|k| 1.0 / (1.0 + i as f64 + k as f64)))
            .collect();
        let mut portable = b.clone();
        sweep::solve_portable(&l, &mut portable);
        let mut dispatched = b;
        l.solve_in_place(&mut dispatched);
        let bits = |x: &[Rhs]| x.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&portable), bits(&dispatched));
    }

    #[test]
    fn a_matrix_that_is_not_positive_definite_is_refused() {
        let mut a = grid(4, 4);
        // the diagonal entry of column 5 (the last of its reversed rows) made negative
        a.1[a.0.col_ptr[6] - 1] = -3.0;
        // the pivot named by its column in the matrix's own order (5: its leading 5 × 5
        // block is positive definite)
        assert!(matches!(
            factor(&a),
            Err(FactorError::NotPositiveDefinite(NotPositiveDefinite {
                column: 5
            }))
        ));
    }
}
