//! Supernodal Cholesky factor A = L Lᵀ of a large symmetric positive definite matrix given
//! in its elimination order, for the warping matrix of large sections: faer's symbolic
//! analysis (elimination tree, column counts, supernodes) and numeric factorization, and
//! the triangular sweeps written here, four right-hand sides a row.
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
//! The matrix comes already permuted to its elimination order (the nested dissection of
//! [`super::ordering`]): the symbolic analysis reads the upper triangle's pattern, the
//! numeric factorization the lower triangle, and neither copies A to permute it. The two are
//! separate steps ([`SymbolicFactor::analyze`], [`SymbolicFactor::factor`]): the analysis
//! needs only the pattern, so it can run while the matrix is being assembled.

use super::skyline::NotPositiveDefinite;
use super::sweep::{self, Rhs, Sweeps};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltError;
use faer::sparse::linalg::cholesky::simplicial::{
    prefactorize_symbolic_cholesky, prefactorize_symbolic_cholesky_scratch,
};
use faer::sparse::linalg::cholesky::supernodal::{
    factorize_supernodal_numeric_llt, factorize_supernodal_numeric_llt_scratch,
    factorize_supernodal_symbolic_cholesky, factorize_supernodal_symbolic_cholesky_scratch,
    SymbolicSupernodalCholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::Par;
use std::mem::MaybeUninit;

/// The pattern of the lower triangle of a symmetric matrix in compressed columns (the rows
/// of a column in any order, each at most once): column j's rows are
/// `row_idx[col_ptr[j]..col_ptr[j + 1]]`, all ≥ j. Its values come in the same order.
#[derive(Clone)]
pub struct LowerPattern {
    /// The dimension.
    pub n: usize,
    /// Column offsets (n + 1).
    pub col_ptr: Vec<usize>,
    /// Row of each entry.
    pub row_idx: Vec<usize>,
}

/// Why the factorization failed.
#[derive(Clone, Debug, PartialEq)]
pub enum FactorError {
    /// The symbolic analysis failed (faer's message: out of memory, index overflow).
    Symbolic(String),
    /// A pivot was not positive: the matrix is not positive definite.
    NotPositiveDefinite(NotPositiveDefinite),
}

/// The symbolic factor of a pattern: its supernodes, and the storage of L with its pages
/// already touched (a fresh page costs a fault on first write; taken here, the faults can
/// fall on another thread than the numeric factorization).
pub struct SymbolicFactor {
    symbolic: SymbolicSupernodalCholesky<usize>,
    lower: SymbolicSparseColMat<usize>,
    values: Vec<f64>,
}

impl SymbolicFactor {
    /// The elimination tree and column counts of the pattern (read through its upper
    /// triangle), then its supernodes.
    pub fn analyze(pattern: LowerPattern) -> Result<Self, FactorError> {
        let n = pattern.n;
        let upper = upper_pattern(&pattern);
        let upper = upper.as_ref();
        let mut etree = vec![0isize; n];
        let mut col_counts = vec![0usize; n];
        let mut scratch = MemBuffer::try_new(
            prefactorize_symbolic_cholesky_scratch::<usize>(n, upper.compute_nnz())
                .or(factorize_supernodal_symbolic_cholesky_scratch::<usize>(n)),
        )
        .map_err(symbolic_error)?;
        let stack = MemStack::new(&mut scratch);
        let etree = prefactorize_symbolic_cholesky(&mut etree, &mut col_counts, upper, stack);
        let symbolic = factorize_supernodal_symbolic_cholesky(
            upper,
            etree,
            &col_counts,
            stack,
            Default::default(),
        )
        .map_err(symbolic_error)?;
        let values = touched_zeros(symbolic.len_val()).map_err(symbolic_error)?;
        let lower = SymbolicSparseColMat::new_unsorted_checked(
            n,
            n,
            pattern.col_ptr,
            None,
            pattern.row_idx,
        );
        Ok(SymbolicFactor {
            symbolic,
            lower,
            values,
        })
    }

    /// The column offsets of the analysed pattern.
    pub fn col_ptr(&self) -> &[usize] {
        self.lower.col_ptr()
    }

    /// The numeric factorization of the matrix whose lower triangle has the entries
    /// `values` at the places of the analysed pattern.
    pub fn factor(self, values: &[f64]) -> Result<SupernodalCholesky, FactorError> {
        let SymbolicFactor {
            symbolic,
            lower,
            values: mut l_values,
        } = self;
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
}

impl SupernodalCholesky {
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

impl Sweeps for SupernodalCholesky {
    /// The two sweeps, each supernode's rows gathered into `w` (its diagonal block's rows,
    /// then its pattern).
    #[inline(always)]
    fn sweeps_with(
        &self,
        x: &mut [Rhs],
        sub: impl Fn(&mut [Rhs], &[f64], &Rhs),
        dot: impl Fn(&[f64], &[Rhs]) -> Rhs,
    ) {
        let symbolic = &self.symbolic;
        debug_assert_eq!(x.len(), symbolic.nrows());
        let mut w: Vec<Rhs> = Vec::with_capacity(self.longest);
        for s in 0..symbolic.n_supernodes() {
            let (begin, c, pattern, block) = self.supernode(s);
            gather(&mut w, x, begin, c, pattern);
            let ld = w.len();
            for (j, col) in block.chunks_exact(ld).enumerate() {
                let (head, below) = w[j..].split_at_mut(1);
                let yj = &mut head[0];
                for v in yj.iter_mut() {
                    *v /= col[j];
                }
                sub(below, &col[j + 1..], yj);
            }
            x[begin..begin + c].copy_from_slice(&w[..c]);
            for (&i, wi) in pattern.iter().zip(&w[c..]) {
                x[i] = *wi;
            }
        }
        let mut below_sums: Vec<Rhs> = Vec::with_capacity(self.longest);
        for s in (0..symbolic.n_supernodes()).rev() {
            let (begin, c, pattern, block) = self.supernode(s);
            gather(&mut w, x, begin, c, pattern);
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
            x[begin..begin + c].copy_from_slice(&w[..c]);
        }
    }
}

/// `w` ← the rows begin..begin + c of `x`, then its rows `pattern`.
fn gather(w: &mut Vec<Rhs>, x: &[Rhs], begin: usize, c: usize, pattern: &[usize]) {
    w.clear();
    w.extend_from_slice(&x[begin..begin + c]);
    w.extend(pattern.iter().map(|&i| x[i]));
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

/// The pattern of the upper triangle of the symmetric matrix whose lower triangle is `a`
/// (column j of the upper triangle holds row j of the lower one).
fn upper_pattern(a: &LowerPattern) -> SymbolicSparseColMat<usize> {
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
    SymbolicSparseColMat::new_unsorted_checked(n, n, col_ptr, None, row_idx)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The five-point Laplacian of an nx × ny grid plus the identity (positive definite), its
    /// lower triangle in the grid's order with the rows of each column reversed (unsorted).
    fn grid(nx: usize, ny: usize) -> (LowerPattern, Vec<f64>) {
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
        let pattern = LowerPattern {
            n,
            col_ptr,
            row_idx,
        };
        (pattern, values)
    }

    fn factor(a: &(LowerPattern, Vec<f64>)) -> Result<SupernodalCholesky, FactorError> {
        SymbolicFactor::analyze(a.0.clone())?.factor(&a.1)
    }

    /// y = A x for the symmetric A of lower triangle `a`.
    fn multiply((a, values): &(LowerPattern, Vec<f64>), x: &[Rhs]) -> Vec<Rhs> {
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
