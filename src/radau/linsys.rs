//! Sparse Newton matrices `λ M + μ J` (real `λ`, or complex `λ` for the conjugate pair) on the
//! union pattern of `J = ∂g/∂y` and `M = ∂g/∂ẏ`.
//!
//! The union pattern (plus the diagonal, so that it is never structurally singular) is built
//! once per Jacobian pattern, with index maps from the entries of `J` and `M` to the union, so
//! that assembling a matrix is a scatter. One symbolic LU (fill-reducing COLAMD ordering and,
//! the supernodal structure up to `FORCE_SUPERNODAL_MAX_DIM` unknowns, faer's automatic
//! choice beyond; faer `factorize_symbolic_lu`) serves every
//! numeric factorisation, real (`f64`) and complex (`c64`): the symbolic analysis does not
//! depend on the values. The numeric factors and the workspace are kept and reused, so a
//! refactorisation or a solve does not allocate once the buffers have grown. faer runs
//! sequentially here (`Par::Seq`): results must not depend on the thread count (FMU replays).
//!
//! The complex pair `α ± iβ` is handled by one complex `n × n` factorisation of
//! `((α + iβ)/h) M + J` rather than the equivalent real `2n × 2n` system
//! `[[α/h M + J, −β/h M], [β/h M, α/h M + J]]`: same information, half the dimension, and
//! a fill pattern equal to that of the real matrix.

use faer::c64;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::lu::{
    factorize_symbolic_lu, LuRef, LuSymbolicParams, NumericLu, SymbolicLu,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};

/// Failure of the sparse linear algebra (structurally singular pattern, allocation, …).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LinearError(pub String);

/// Which real factorisation: the real Newton block (`s = 3`) or the error-estimator filter
/// (`s = 2`), both of the form `λ M + J`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RealSlot {
    /// `(γ/h) M + J` (`s = 3`), also used for `M` alone when computing a consistent `ẏ₀`.
    Newton = 0,
    /// `(√6/h) M + J` (`s = 2` error estimator).
    Estimator = 1,
}

/// Copy of a sparsity pattern, to detect a change of the Jacobian pattern.
#[derive(Clone, Debug, PartialEq)]
struct Pattern {
    nrows: usize,
    ncols: usize,
    col_ptr: Vec<usize>,
    col_nnz: Option<Vec<usize>>,
    row_idx: Vec<usize>,
}

impl Pattern {
    fn of(m: SymbolicSparseColMatRef<'_, usize>) -> Self {
        Self {
            nrows: m.nrows(),
            ncols: m.ncols(),
            col_ptr: m.col_ptr().to_vec(),
            col_nnz: m.col_nnz().map(|c| c.to_vec()),
            row_idx: m.row_idx().to_vec(),
        }
    }

    fn matches(&self, m: SymbolicSparseColMatRef<'_, usize>) -> bool {
        self.nrows == m.nrows()
            && self.ncols == m.ncols()
            && self.col_ptr == m.col_ptr()
            && self.col_nnz.as_deref() == m.col_nnz()
            && self.row_idx == m.row_idx()
    }
}

/// Union pattern, symbolic LU, numeric factors and workspace.
pub(crate) struct NewtonMatrices {
    n: usize,
    j_pattern: Pattern,
    m_pattern: Pattern,
    pattern: SymbolicSparseColMat<usize>,
    /// `(storage position in J, position in the union)` for every entry of `J`.
    j_map: Vec<(usize, usize)>,
    /// Same for `M`.
    m_map: Vec<(usize, usize)>,
    symbolic: SymbolicLu<usize>,
    real_vals: Vec<f64>,
    cplx_vals: Vec<c64>,
    real_lu: [NumericLu<usize, f64>; 2],
    real_ok: [bool; 2],
    cplx_lu: NumericLu<usize, c64>,
    cplx_ok: bool,
    cbuf: Vec<c64>,
    mem: MemBuffer,
}

impl NewtonMatrices {
    /// Build the union pattern of `j` and `m` (both `n × n`) and its symbolic LU.
    pub fn new(
        j: &SparseColMat<usize, f64>,
        m: &SparseColMat<usize, f64>,
    ) -> Result<Self, LinearError> {
        let n = j.nrows();
        let (col_ptr, row_idx) = union_pattern(n, j.symbolic(), m.symbolic());
        let j_map = entry_map(j.symbolic(), &col_ptr, &row_idx);
        let m_map = entry_map(m.symbolic(), &col_ptr, &row_idx);
        let nnz = row_idx.len();
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let params = LuSymbolicParams {
            supernodal_flop_ratio_threshold: lu_threshold(n),
            ..Default::default()
        };
        let symbolic = factorize_symbolic_lu(pattern.as_ref(), params)
            .map_err(|e| LinearError(format!("symbolic LU: {e:?}")))?;
        let par = Par::Seq;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_lu_scratch::<f64>(par, Default::default()),
            symbolic.factorize_numeric_lu_scratch::<c64>(par, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, par),
            symbolic.solve_in_place_scratch::<c64>(1, par),
        ]);
        let mem = MemBuffer::try_new(req).map_err(|_| LinearError("out of memory".into()))?;
        Ok(Self {
            n,
            j_pattern: Pattern::of(j.symbolic()),
            m_pattern: Pattern::of(m.symbolic()),
            pattern,
            j_map,
            m_map,
            symbolic,
            real_vals: vec![0.0; nnz],
            cplx_vals: vec![c64::new(0.0, 0.0); nnz],
            real_lu: [NumericLu::new(), NumericLu::new()],
            real_ok: [false; 2],
            cplx_lu: NumericLu::new(),
            cplx_ok: false,
            cbuf: vec![c64::new(0.0, 0.0); n],
            mem,
        })
    }

    /// Whether `j` and `m` have the patterns this structure was built for.
    pub fn matches(&self, j: &SparseColMat<usize, f64>, m: &SparseColMat<usize, f64>) -> bool {
        self.j_pattern.matches(j.symbolic()) && self.m_pattern.matches(m.symbolic())
    }

    /// Factorise `lambda · M + mu · J` into `slot`.
    pub fn factor_real(
        &mut self,
        slot: RealSlot,
        lambda: f64,
        mu: f64,
        j: &SparseColMat<usize, f64>,
        m: &SparseColMat<usize, f64>,
    ) -> Result<(), LinearError> {
        let k = slot as usize;
        self.real_ok[k] = false;
        self.real_vals.fill(0.0);
        let (jv, mv) = (j.val(), m.val());
        for &(q, p) in &self.j_map {
            self.real_vals[p] += mu * jv[q];
        }
        for &(q, p) in &self.m_map {
            self.real_vals[p] += lambda * mv[q];
        }
        let mat = SparseColMatRef::new(self.pattern.as_ref(), &self.real_vals);
        self.symbolic
            .factorize_numeric_lu(
                &mut self.real_lu[k],
                mat,
                Par::Seq,
                MemStack::new(&mut self.mem),
                Default::default(),
            )
            .map_err(|e| LinearError(format!("real LU: {e:?}")))?;
        self.real_ok[k] = true;
        Ok(())
    }

    /// Factorise `lambda · M + J` with complex `lambda`.
    pub fn factor_complex(
        &mut self,
        lambda: c64,
        j: &SparseColMat<usize, f64>,
        m: &SparseColMat<usize, f64>,
    ) -> Result<(), LinearError> {
        self.cplx_ok = false;
        self.cplx_vals.fill(c64::new(0.0, 0.0));
        let (jv, mv) = (j.val(), m.val());
        for &(q, p) in &self.j_map {
            self.cplx_vals[p].re += jv[q];
        }
        for &(q, p) in &self.m_map {
            self.cplx_vals[p] += lambda * mv[q];
        }
        let mat = SparseColMatRef::new(self.pattern.as_ref(), &self.cplx_vals);
        self.symbolic
            .factorize_numeric_lu(
                &mut self.cplx_lu,
                mat,
                Par::Seq,
                MemStack::new(&mut self.mem),
                Default::default(),
            )
            .map_err(|e| LinearError(format!("complex LU: {e:?}")))?;
        self.cplx_ok = true;
        Ok(())
    }

    /// Solve in place with the real factorisation in `slot`.
    pub fn solve_real(&mut self, slot: RealSlot, rhs: &mut [f64]) -> Result<(), LinearError> {
        let k = slot as usize;
        if !self.real_ok[k] || rhs.len() != self.n {
            return Err(LinearError("real factorisation not available".into()));
        }
        let lu = LuRef::new_unchecked(&self.symbolic, &self.real_lu[k]);
        let n = self.n;
        lu.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            MemStack::new(&mut self.mem),
        );
        Ok(())
    }

    /// Solve `(λ M + J)(x + i y) = re + i im` in place with the complex factorisation.
    pub fn solve_complex(&mut self, re: &mut [f64], im: &mut [f64]) -> Result<(), LinearError> {
        if !self.cplx_ok || re.len() != self.n || im.len() != self.n {
            return Err(LinearError("complex factorisation not available".into()));
        }
        for ((c, &r), &i) in self.cbuf.iter_mut().zip(re.iter()).zip(im.iter()) {
            *c = c64::new(r, i);
        }
        let lu = LuRef::new_unchecked(&self.symbolic, &self.cplx_lu);
        let n = self.n;
        lu.solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut self.cbuf, n, 1),
            Par::Seq,
            MemStack::new(&mut self.mem),
        );
        for ((c, r), i) in self.cbuf.iter().zip(re.iter_mut()).zip(im.iter_mut()) {
            *r = c.re;
            *i = c.im;
        }
        Ok(())
    }
}

/// Largest dimension for which the supernodal LU is forced.
///
/// faer's automatic choice (a flop-ratio heuristic) picks the simplicial LU for the small,
/// banded beam matrices. Forcing the supernodal factorisation (dense kernels on the
/// supernodes, block triangular solves) made example 1 (dimension 180) about 30 % faster in
/// `cargo bench --bench beam`, was no faster at dimension 360 and slower at 3600, so the
/// automatic choice is kept beyond this small size.
const FORCE_SUPERNODAL_MAX_DIM: usize = 300;

/// The supernodal threshold of the symbolic LU for dimension `n`.
fn lu_threshold(n: usize) -> SupernodalThreshold {
    if n <= FORCE_SUPERNODAL_MAX_DIM {
        SupernodalThreshold::FORCE_SUPERNODAL
    } else {
        SupernodalThreshold::AUTO
    }
}

/// Rows of the entries of column `j` of `m`.
fn col_rows<'a>(m: SymbolicSparseColMatRef<'a, usize>, j: usize) -> &'a [usize] {
    &m.row_idx()[m.col_range(j)]
}

/// Sorted union of the patterns of `a`, `b` and the diagonal, as `(col_ptr, row_idx)`.
fn union_pattern(
    n: usize,
    a: SymbolicSparseColMatRef<'_, usize>,
    b: SymbolicSparseColMatRef<'_, usize>,
) -> (Vec<usize>, Vec<usize>) {
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(a.compute_nnz() + b.compute_nnz() + n);
    let mut col = Vec::new();
    col_ptr.push(0);
    for j in 0..n {
        col.clear();
        col.extend_from_slice(col_rows(a, j));
        col.extend_from_slice(col_rows(b, j));
        col.push(j);
        col.sort_unstable();
        col.dedup();
        row_idx.extend_from_slice(&col);
        col_ptr.push(row_idx.len());
    }
    (col_ptr, row_idx)
}

/// `(storage position, position in the union pattern)` of every entry of `m`.
fn entry_map(
    m: SymbolicSparseColMatRef<'_, usize>,
    col_ptr: &[usize],
    row_idx: &[usize],
) -> Vec<(usize, usize)> {
    let mut map = Vec::with_capacity(m.compute_nnz());
    for j in 0..m.ncols() {
        let union_col = &row_idx[col_ptr[j]..col_ptr[j + 1]];
        for q in m.col_range(j) {
            // Every row of `m` is in the union by construction.
            let pos = union_col.partition_point(|&r| r < m.row_idx()[q]);
            map.push((q, col_ptr[j] + pos));
        }
    }
    map
}
