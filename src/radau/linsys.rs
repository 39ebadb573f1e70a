//! Sparse Newton matrices `λ M + μ J` (real `λ`, or complex `λ` for the conjugate pair) of
//! `J = ∂g/∂y` and `M = ∂g/∂ẏ`, their LU factorisations and solves.
//!
//! # Full systems
//!
//! The union pattern of `J` and `M` (plus the diagonal, so that it is never structurally
//! singular) is built once per Jacobian pattern, with index maps from the entries of `J` and
//! `M` to the union, so that assembling a matrix is a scatter. A pattern that is narrow in
//! its RCM ordering (every beam model) is factored by the band LU of [`super::band`]
//! (unpivoted, in its envelope, vectorised solves); a matrix that fails its pivot test, or a
//! wide pattern, goes to faer's sparse LU with partial pivoting: one symbolic LU (fill-reducing
//! COLAMD ordering and, the supernodal structure up to `FORCE_SUPERNODAL_MAX_DIM` unknowns,
//! faer's automatic choice beyond; faer `factorize_symbolic_lu`) serves every numeric
//! factorisation, real (`f64`) and complex (`c64`): the symbolic analysis does not depend on
//! the values. The numeric factors and the workspace are kept and reused, so a
//! refactorisation or a solve does not allocate once the buffers have grown. faer runs
//! sequentially here (`Par::Seq`): results must not depend on the thread count (FMU replays).
//!
//! The complex pair `α ± iβ` is handled by one complex `n × n` factorisation of
//! `((α + iβ)/h) M + J` rather than the equivalent real `2n × 2n` system
//! `[[α/h M + J, −β/h M], [β/h M, α/h M + J]]`: same information, half the dimension, and
//! a fill pattern equal to that of the real matrix.
//!
//! # Second-order systems: the reduced (Schur complement) solve
//!
//! Mechanical systems written in first-order form, `y = [q; w]` (positions, velocities, `n/2`
//! each) with the kinematic equations first, `g_q = A(q) q̇ − w`, have `∂g_q/∂w = −I` and
//! `∂g_q/∂ẇ = 0`. This is detected from the patterns (and checked on the values at every
//! factorisation). With `μ = 1` the Newton matrix is then
//!
//! ```text
//! λ M + J = ⎡ A  −I ⎤,   A = λ M_qq + J_qq,  B = λ M_wq + J_wq,  C = λ M_ww + J_ww,
//!           ⎣ B   C ⎦
//! ```
//!
//! and `[A −I; B C] [x; z] = [r₁; r₂]` is solved by `z = A x − r₁` and the `n/2 × n/2` system
//!
//! ```text
//! S x = r₂ + C r₁,   S = B + C A.
//! ```
//!
//! For a beam, `A` is block diagonal (the kinematics of each node), so `S` has the pattern of
//! the element matrices over the position dofs: half the dimension and half the bandwidth of
//! the full system, about a quarter of the factor entries (solves) and an eighth of the
//! factorisation work. Both forms are exact (the same Newton step up to round-off); the
//! reduced one is used whenever the structure holds, the full one otherwise. `M` alone (the
//! consistent `ẏ₀`) is factored on its own pattern ([`MassMatrix`]).

use super::band::{Band, BandFactors};
use super::kernels::{axpy, caxpy};
#[cfg(target_arch = "x86_64")]
use super::kernels::{axpy_avx2, caxpy_avx2};
use crate::worker::Helper;
use faer::c64;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::lu::{
    factorize_symbolic_lu, LuRef, LuSymbolicParams, NumericLu, SymbolicLu,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::traits::ComplexField;
use faer::{Conj, MatMut, Par};
use std::ops::{Add, AddAssign, Div, Mul, Sub};

/// Failure of the sparse linear algebra (structurally singular pattern, allocation, …).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LinearError(pub String);

/// Which real factorisation: the real Newton block (`s = 3`) or the error-estimator filter
/// (`s = 2`), both of the form `λ M + J`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RealSlot {
    /// `(γ/h) M + J` (`s = 3`).
    Newton = 0,
    /// `(√6/h) M + J` (`s = 2` error estimator).
    Estimator = 1,
}

/// Matrix entries: `f64` and `c64`.
pub(crate) trait Entry:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + AddAssign
    + Send
    + Sync
    + Default
{
    /// The entry of real value `x`.
    fn real(x: f64) -> Self;
    /// `|re| + |im|` (LAPACK's `cabs1`): a cheap magnitude for pivot tests.
    fn abs1(self) -> f64;
    /// `(re, im)`.
    fn parts(self) -> (f64, f64);
}

impl Entry for f64 {
    fn real(x: f64) -> Self {
        x
    }
    fn abs1(self) -> f64 {
        self.abs()
    }
    fn parts(self) -> (f64, f64) {
        (self, 0.0)
    }
}

impl Entry for c64 {
    fn real(x: f64) -> Self {
        c64::new(x, 0.0)
    }
    fn abs1(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    fn parts(self) -> (f64, f64) {
        (self.re, self.im)
    }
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

/// A compressed-column pattern `(col_ptr, row_idx)`.
type Csc = (Vec<usize>, Vec<usize>);

/// `(storage position in J or M, position in a target pattern)`.
type EntryMap = Vec<(usize, usize)>;

/// `out = λ M + μ J` on a target pattern through the entry maps of `J` and `M`.
fn assemble<T: Entry>(out: &mut [T], lambda: T, mu: f64, jv: &[f64], mv: &[f64], maps: &Maps) {
    for o in out.iter_mut() {
        *o = T::real(0.0);
    }
    for &(q, p) in &maps.j {
        out[p] += T::real(mu * jv[q]);
    }
    for &(q, p) in &maps.m {
        out[p] += lambda * T::real(mv[q]);
    }
}

/// Entry maps of `J` and `M` into one target pattern.
#[derive(Default)]
struct Maps {
    j: EntryMap,
    m: EntryMap,
}

/// The factorisations of one pattern: the band LU ([`Band`]) when the pattern is narrow in
/// its RCM ordering and the matrix needs no pivoting, otherwise faer's pivoting sparse LU
/// ([`SparseLu`], analysed when first needed), for the two real slots and the complex one.
struct Lu {
    pattern: SymbolicSparseColMat<usize>,
    band: Option<Band>,
    band_real: [BandFactors<f64>; 2],
    band_cplx: BandFactors<c64>,
    /// Whether the real slots and the complex factorisation are held by the band LU.
    real_on_band: [bool; 2],
    cplx_on_band: bool,
    sparse: Option<SparseLu>,
    work: (Vec<f64>, Vec<f64>),
    /// Right-hand side of the sparse complex solve of [`Lu::solve_complex_parts`].
    cwork: Vec<c64>,
}

impl Lu {
    fn new(n: usize, (col_ptr, row_idx): Csc) -> Result<Self, LinearError> {
        let band = Band::new(n, &col_ptr, &row_idx);
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        let sparse = if band.is_none() {
            Some(SparseLu::new(pattern.as_ref())?)
        } else {
            None
        };
        Ok(Self {
            pattern,
            band,
            band_real: Default::default(),
            band_cplx: BandFactors::default(),
            real_on_band: [false; 2],
            cplx_on_band: false,
            sparse,
            work: (vec![0.0; n], vec![0.0; n]),
            cwork: Vec::with_capacity(n),
        })
    }

    #[cfg(test)]
    fn nnz(&self) -> usize {
        self.pattern.row_idx().len()
    }

    /// The sparse LU (analysed at the first call) and the pattern.
    fn sparse(
        &mut self,
    ) -> Result<(&mut SparseLu, SymbolicSparseColMatRef<'_, usize>), LinearError> {
        if self.sparse.is_none() {
            self.sparse = Some(SparseLu::new(self.pattern.as_ref())?);
        }
        match &mut self.sparse {
            Some(lu) => Ok((lu, self.pattern.as_ref())),
            None => Err(LinearError("no sparse LU".into())),
        }
    }

    fn factor_real(
        &mut self,
        k: usize,
        vals: &[f64],
        helper: Option<&mut Helper>,
    ) -> Result<(), LinearError> {
        self.real_on_band[k] = false;
        if let Some(band) = &self.band {
            if band.factor(vals, &mut self.band_real[k], helper).is_ok() {
                self.real_on_band[k] = true;
                return Ok(());
            }
        }
        let (lu, pattern) = self.sparse()?;
        numeric_lu(&lu.symbolic, pattern, vals, &mut lu.real_lu[k], &mut lu.mem)
    }

    fn factor_complex(
        &mut self,
        vals: &[c64],
        helper: Option<&mut Helper>,
    ) -> Result<(), LinearError> {
        self.cplx_on_band = false;
        if let Some(band) = &self.band {
            if band.factor(vals, &mut self.band_cplx, helper).is_ok() {
                self.cplx_on_band = true;
                return Ok(());
            }
        }
        let (lu, pattern) = self.sparse()?;
        numeric_lu(&lu.symbolic, pattern, vals, &mut lu.cplx_lu, &mut lu.mem)
    }

    fn solve_real(&mut self, k: usize, rhs: &mut [f64], helper: Option<&mut Helper>) {
        match (&self.band, &mut self.sparse) {
            (Some(band), _) if self.real_on_band[k] => {
                band.solve_real(&mut self.band_real[k], rhs, &mut self.work.0, helper)
            }
            (_, Some(lu)) => solve_lu(&lu.symbolic, &lu.real_lu[k], rhs, &mut lu.mem),
            _ => {}
        }
    }

    fn solve_complex(&mut self, rhs: &mut [c64], helper: Option<&mut Helper>) {
        match (&self.band, &mut self.sparse) {
            (Some(band), _) if self.cplx_on_band => {
                let (wr, wi) = &mut self.work;
                band.solve_complex(&mut self.band_cplx, rhs, (wr, wi), helper)
            }
            (_, Some(lu)) => solve_lu(&lu.symbolic, &lu.cplx_lu, rhs, &mut lu.mem),
            _ => {}
        }
    }

    /// [`solve_complex`](Self::solve_complex) of `re + i im`, the parts kept apart: the band
    /// solve works on them directly (no complex vector in between).
    fn solve_complex_parts(&mut self, re: &mut [f64], im: &mut [f64], helper: Option<&mut Helper>) {
        match &self.band {
            Some(band) if self.cplx_on_band => {
                band.solve_complex_parts(&mut self.band_cplx, (re, im), &mut self.work, helper)
            }
            _ => {
                let mut rhs = std::mem::take(&mut self.cwork);
                rhs.clear();
                rhs.extend(re.iter().zip(im.iter()).map(|(&r, &i)| c64::new(r, i)));
                self.solve_complex(&mut rhs, helper);
                for ((c, r), i) in rhs.iter().zip(re.iter_mut()).zip(im.iter_mut()) {
                    (*r, *i) = (c.re, c.im);
                }
                self.cwork = rhs;
            }
        }
    }
}

/// faer's sparse LU with partial pivoting: one symbolic analysis (COLAMD), the numeric
/// factors of the two real slots and the complex one, and the workspace.
struct SparseLu {
    symbolic: SymbolicLu<usize>,
    real_lu: [NumericLu<usize, f64>; 2],
    cplx_lu: NumericLu<usize, c64>,
    mem: MemBuffer,
}

impl SparseLu {
    fn new(pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<Self, LinearError> {
        let params = LuSymbolicParams {
            supernodal_flop_ratio_threshold: lu_threshold(pattern.nrows()),
            ..Default::default()
        };
        let symbolic = factorize_symbolic_lu(pattern, params)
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
            symbolic,
            real_lu: [NumericLu::new(), NumericLu::new()],
            cplx_lu: NumericLu::new(),
            mem,
        })
    }
}

/// Numeric LU of the matrix of `pattern` with `vals` into `lu` (sequential).
fn numeric_lu<T: ComplexField>(
    symbolic: &SymbolicLu<usize>,
    pattern: SymbolicSparseColMatRef<'_, usize>,
    vals: &[T],
    lu: &mut NumericLu<usize, T>,
    mem: &mut MemBuffer,
) -> Result<(), LinearError> {
    let mat = SparseColMatRef::new(pattern, vals);
    symbolic
        .factorize_numeric_lu(lu, mat, Par::Seq, MemStack::new(mem), Default::default())
        .map(|_| ())
        .map_err(|e| LinearError(format!("LU: {e:?}")))
}

/// Solve in place with the factors `lu` (sequential).
fn solve_lu<T: ComplexField>(
    symbolic: &SymbolicLu<usize>,
    lu: &NumericLu<usize, T>,
    rhs: &mut [T],
    mem: &mut MemBuffer,
) {
    let n = rhs.len();
    LuRef::new_unchecked(symbolic, lu).solve_in_place_with_conj(
        Conj::No,
        MatMut::from_column_major_slice_mut(rhs, n, 1),
        Par::Seq,
        MemStack::new(mem),
    );
}

/// The full `n × n` Newton matrix on the union pattern.
struct Full {
    maps: Maps,
    lu: Lu,
    real_vals: Vec<f64>,
    cplx_vals: Vec<c64>,
}

impl Full {
    /// On the union pattern of `J` (if given) and `M`.
    fn new(
        j: Option<&SparseColMat<usize, f64>>,
        m: &SparseColMat<usize, f64>,
    ) -> Result<Self, LinearError> {
        let n = m.nrows();
        let mut patterns = vec![m.symbolic()];
        patterns.extend(j.map(|j| j.symbolic()));
        let (col_ptr, row_idx) = union_pattern(n, &patterns, 0..n, 0..n);
        let maps = Maps {
            j: j.map_or_else(Vec::new, |j| {
                entry_map(j.symbolic(), &col_ptr, &row_idx, 0..n, 0..n)
            }),
            m: entry_map(m.symbolic(), &col_ptr, &row_idx, 0..n, 0..n),
        };
        let nnz = row_idx.len();
        Ok(Self {
            maps,
            lu: Lu::new(n, (col_ptr, row_idx))?,
            real_vals: vec![0.0; nnz],
            cplx_vals: vec![c64::new(0.0, 0.0); nnz],
        })
    }
}

/// The factorisation of `M` alone (the consistent `ẏ₀`), on the pattern of `M`: for a
/// mechanical system `M` is block diagonal (kinematics, mass), far narrower than its union
/// with `J` that the Newton matrices need, and it is factored once, at the start.
pub(crate) struct MassMatrix(Full);

impl MassMatrix {
    /// Factorise `m`.
    pub fn factor(m: &SparseColMat<usize, f64>) -> Result<Self, LinearError> {
        let mut f = Full::new(None, m)?;
        assemble(&mut f.real_vals, 1.0, 0.0, &[], m.val(), &f.maps);
        let vals = std::mem::take(&mut f.real_vals);
        f.lu.factor_real(0, &vals, None)?;
        Ok(Self(f))
    }

    /// Solve `M x = b` in place.
    pub fn solve(&mut self, rhs: &mut [f64]) {
        self.0.lu.solve_real(0, rhs, None);
    }
}

/// Values of `A` and `C` of one factorisation of the reduced form (needed by its solves).
struct BlockValues<T> {
    a: Vec<T>,
    c: Vec<T>,
}

impl<T: Entry> BlockValues<T> {
    fn new(a: usize, c: usize) -> Self {
        Self {
            a: vec![T::real(0.0); a],
            c: vec![T::real(0.0); c],
        }
    }
}

/// Empty rows inside a column beyond which a run of [`Runs`] is split in two.
const RUN_GAP: usize = 8;

/// Runs are padded with zeros to a multiple of this length (the AVX2 width).
const RUN_WIDTH: usize = 4;

/// A block is laid out in runs if they hold at most this many slots per entry of its
/// pattern (in eighths); a sparser block keeps the pattern's entries, one slot each.
const RUN_SLOTS_PER_ENTRY_8: usize = 12;

/// The layout of one block's pattern (`A` or `C` of the reduced form) for the products of
/// the solves. A column's entries are grouped where no more than [`RUN_GAP`] empty rows lie
/// between them, and each group is a run: a slot for every row from its first to its last
/// (the empty ones holding zero), padded to a multiple of [`RUN_WIDTH`] rows. A beam's
/// column is one or two runs (the nodes of its elements are numbered in a row), so a product
/// is a contiguous multiply-add per run, which vectorises, instead of an indexed update per
/// entry. A block whose runs would hold too many zeros ([`RUN_SLOTS_PER_ENTRY_8`]) keeps its
/// pattern's entries instead: the block diagonal `A`, and `C` of a section with its mass
/// centre on the reference line, whose translational columns couple every sixth row only
/// (there the padded runs cost more instructions than the indexed updates, measured on P2
/// with 5 and 1000 elements).
///
/// Multiplying a stored zero changes no result (`x + 0·y = x`), and each row still receives
/// the columns' terms in increasing column order (a column gives a row one term), as a
/// product over the pattern would: the results are those of the sparse product bit for bit,
/// by the vectorised and the portable products alike.
struct Runs {
    /// `(column, first row, start in the values, length)` of each run, columns ascending;
    /// empty if the block keeps its pattern.
    runs: Vec<(usize, usize, usize, usize)>,
    /// The pattern `(ptr, rows)` of a block that keeps it (its values in pattern order);
    /// empty otherwise.
    pattern: Csc,
    /// The slot of each entry of the pattern.
    slots: Vec<usize>,
    /// Number of slots.
    len: usize,
    /// The rows of the two halves of a product on two threads: `0 .. split_row` and
    /// `split_row ..`; and the runs clipped to each (the second's rows from `split_row`).
    split_row: usize,
    halves: [Vec<(usize, usize, usize, usize)>; 2],
}

impl Runs {
    /// The layout of the pattern `(ptr, rows)` (rows ascending in each column) of a block
    /// with `nrows` rows.
    fn new((ptr, rows): &Csc, nrows: usize) -> Self {
        let columns = || ptr.windows(2).map(|r| &rows[r[0]..r[1]]);
        let groups = |col| run_groups(col, nrows);
        let run_slots: usize = columns()
            .flat_map(groups)
            .map(|(entries, run)| run.map_or(entries.len(), |(_, padded)| padded))
            .sum();
        let split_row = nrows / 2;
        if 8 * run_slots > RUN_SLOTS_PER_ENTRY_8 * rows.len() {
            return Self {
                runs: Vec::new(),
                pattern: (ptr.clone(), rows.clone()),
                slots: (0..rows.len()).collect(),
                len: rows.len(),
                split_row,
                halves: Default::default(),
            };
        }
        let (mut runs, mut slots, mut len) = (Vec::new(), Vec::with_capacity(rows.len()), 0);
        for (c, col) in columns().enumerate() {
            for (entries, run) in groups(col) {
                // a group the block is too short to pad stays unpadded
                let (lo, n) = run.unwrap_or((
                    col[entries.start],
                    col[entries.end - 1] + 1 - col[entries.start],
                ));
                runs.push((c, lo, len, n));
                slots.extend(col[entries].iter().map(|&r| len + r - lo));
                len += n;
            }
        }
        let mut halves: [Vec<_>; 2] = Default::default();
        for &(c, lo, start, n) in &runs {
            if lo < split_row {
                halves[0].push((c, lo, start, n.min(split_row - lo)));
            }
            if lo + n > split_row {
                let skip = split_row.saturating_sub(lo);
                halves[1].push((c, lo + skip - split_row, start + skip, n - skip));
            }
        }
        Self {
            runs,
            pattern: Default::default(),
            slots,
            len,
            split_row,
            halves,
        }
    }

    /// `y += B x` for a real block `B` of values `b` in this layout.
    fn mul_add(&self, b: &RunValues, x: &[f64], y: &mut [f64]) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked on the line above).
            #[allow(unsafe_code)]
            unsafe {
                self.mul_add_avx2(b, x, y)
            };
            return;
        }
        self.mul_add_portable(b, x, y);
    }

    fn mul_add_portable(&self, b: &RunValues, x: &[f64], y: &mut [f64]) {
        self.mul_add_with(b, x, y, axpy);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn mul_add_avx2(&self, b: &RunValues, x: &[f64], y: &mut [f64]) {
        self.mul_add_with(b, x, y, |y, b, x| axpy_avx2(y, b, x));
    }

    /// The real product with `kernel` (`y += b x` on a run) on the runs.
    #[inline(always)]
    fn mul_add_with(
        &self,
        b: &RunValues,
        x: &[f64],
        y: &mut [f64],
        kernel: impl Fn(&mut [f64], &[f64], f64),
    ) {
        for &(col, row, start, len) in &self.runs {
            kernel(&mut y[row..row + len], &b.re[start..start + len], x[col]);
        }
        Self::mul_add_pattern(b, x, y);
    }

    /// The product over the non-zero entries of a block that keeps its pattern.
    #[inline(always)]
    fn mul_add_pattern(b: &RunValues, x: &[f64], y: &mut [f64]) {
        let (ptr, rows) = &b.nonzero;
        for (col, r) in ptr.windows(2).enumerate() {
            let xj = x[col];
            for (&row, &v) in rows[r[0]..r[1]].iter().zip(&b.re[r[0]..r[1]]) {
                y[row] += v * xj;
            }
        }
    }

    /// `y += B x` for a complex block `B` of values `b` (real and imaginary parts) in this
    /// layout, the parts apart: `(yr, yi) += (Br + i Bi)(xr + i xi)` with the arithmetic of
    /// `c64`.
    /// With a helper, the rows `split_row ..` are computed on it: each row receives the
    /// same terms in the same order, the same bits.
    fn mul_add_complex(
        &self,
        b: &RunValues,
        x: (&[f64], &[f64]),
        y: (&mut [f64], &mut [f64]),
        helper: Option<&mut Helper>,
    ) {
        if let Some(h) = helper {
            let r0 = self.split_row;
            let (yr0, yr1) = y.0.split_at_mut(r0);
            let (yi0, yi1) = y.1.split_at_mut(r0);
            h.join(
                || self.mul_add_complex_half(0, b, x, (yr0, yi0)),
                || self.mul_add_complex_half(1, b, x, (yr1, yi1)),
            );
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked on the line above).
            #[allow(unsafe_code)]
            unsafe {
                self.mul_add_complex_avx2(b, x, y)
            };
            return;
        }
        self.mul_add_complex_portable(b, x, y);
    }

    fn mul_add_complex_portable(
        &self,
        b: &RunValues,
        x: (&[f64], &[f64]),
        y: (&mut [f64], &mut [f64]),
    ) {
        self.mul_add_complex_with(b, x, y, caxpy);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn mul_add_complex_avx2(
        &self,
        b: &RunValues,
        x: (&[f64], &[f64]),
        y: (&mut [f64], &mut [f64]),
    ) {
        self.mul_add_complex_with(b, x, y, |y, b, x| caxpy_avx2(y, b, x));
    }

    /// The complex product with `kernel` (`y += b x` on a run, the parts apart) on the runs.
    #[inline(always)]
    fn mul_add_complex_with(
        &self,
        b: &RunValues,
        (xr, xi): (&[f64], &[f64]),
        (yr, yi): (&mut [f64], &mut [f64]),
        kernel: impl Fn((&mut [f64], &mut [f64]), (&[f64], &[f64]), (f64, f64)),
    ) {
        for &(col, row, start, len) in &self.runs {
            let (rows, vals) = (row..row + len, start..start + len);
            kernel(
                (&mut yr[rows.clone()], &mut yi[rows]),
                (&b.re[vals.clone()], &b.im[vals]),
                (xr[col], xi[col]),
            );
        }
        Self::mul_add_complex_pattern(b, (xr, xi), (yr, yi));
    }

    /// Half `k` of the complex product (rows `0 .. split_row` or `split_row ..`, `y` those
    /// rows), by AVX2 where the processor has it.
    fn mul_add_complex_half(
        &self,
        k: usize,
        b: &RunValues,
        x: (&[f64], &[f64]),
        y: (&mut [f64], &mut [f64]),
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked on the line above).
            #[allow(unsafe_code)]
            unsafe {
                self.mul_add_complex_half_avx2(k, b, x, y)
            };
            return;
        }
        self.mul_add_complex_half_with(k, b, x, y, caxpy);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn mul_add_complex_half_avx2(
        &self,
        k: usize,
        b: &RunValues,
        x: (&[f64], &[f64]),
        y: (&mut [f64], &mut [f64]),
    ) {
        self.mul_add_complex_half_with(k, b, x, y, |y, b, x| caxpy_avx2(y, b, x));
    }

    /// [`mul_add_complex_with`](Self::mul_add_complex_with) of the rows of half `k`: the
    /// runs clipped to them, and of each column of a block that keeps its pattern the
    /// entries before or from [`RunValues::mid`].
    #[inline(always)]
    fn mul_add_complex_half_with(
        &self,
        k: usize,
        b: &RunValues,
        (xr, xi): (&[f64], &[f64]),
        (yr, yi): (&mut [f64], &mut [f64]),
        kernel: impl Fn((&mut [f64], &mut [f64]), (&[f64], &[f64]), (f64, f64)),
    ) {
        for &(col, row, start, len) in &self.halves[k] {
            let (rows, vals) = (row..row + len, start..start + len);
            kernel(
                (&mut yr[rows.clone()], &mut yi[rows]),
                (&b.re[vals.clone()], &b.im[vals]),
                (xr[col], xi[col]),
            );
        }
        let (ptr, rows) = &b.nonzero;
        let off = if k == 0 { 0 } else { self.split_row };
        for (col, r) in ptr.windows(2).enumerate() {
            let (ar, ai) = (xr[col], xi[col]);
            let range = if k == 0 {
                r[0]..b.mid[col]
            } else {
                b.mid[col]..r[1]
            };
            let vals = b.re[range.clone()].iter().zip(&b.im[range.clone()]);
            for (&row, (&vr, &vi)) in rows[range].iter().zip(vals) {
                yr[row - off] += vr * ar - vi * ai;
                yi[row - off] += vr * ai + vi * ar;
            }
        }
    }

    /// The complex product over the non-zero entries of a block that keeps its pattern.
    #[inline(always)]
    fn mul_add_complex_pattern(
        b: &RunValues,
        (xr, xi): (&[f64], &[f64]),
        (yr, yi): (&mut [f64], &mut [f64]),
    ) {
        let (ptr, rows) = &b.nonzero;
        for (col, r) in ptr.windows(2).enumerate() {
            let (ar, ai) = (xr[col], xi[col]);
            let vals = b.re[r[0]..r[1]].iter().zip(&b.im[r[0]..r[1]]);
            for (&row, (&vr, &vi)) in rows[r[0]..r[1]].iter().zip(vals) {
                yr[row] += vr * ar - vi * ai;
                yi[row] += vr * ai + vi * ar;
            }
        }
    }
}

/// The groups of a column's entries (rows ascending) in a block of `nrows` rows: entries
/// `g..e` with no more than [`RUN_GAP`] empty rows between two, and the first row and length
/// of the group's run padded to [`RUN_WIDTH`] rows (past its end, or before its start where
/// the block ends; none if the block is too short).
fn run_groups(
    col: &[usize],
    nrows: usize,
) -> impl Iterator<Item = (std::ops::Range<usize>, Option<(usize, usize)>)> + '_ {
    let mut g = 0;
    std::iter::from_fn(move || {
        (g < col.len()).then(|| {
            let mut e = g + 1;
            while e < col.len() && col[e] <= col[e - 1] + RUN_GAP + 1 {
                e += 1;
            }
            let (first, end) = (col[g], col[e - 1] + 1);
            let padded = (end - first).next_multiple_of(RUN_WIDTH);
            let lo = if first + padded <= nrows {
                Some(first)
            } else {
                end.checked_sub(padded)
            };
            let group = (g..e, lo.map(|lo| (lo, padded)));
            g = e;
            group
        })
    })
}

/// One block's values in its [`Runs`] layout: real, or the real and imaginary parts of
/// complex ones apart. A block that keeps its pattern keeps only its non-zero entries, with
/// their pattern: skipping `y + 0·x` changes no result (up to the sign of a zero), and a
/// section with its mass centre on the reference line has half of its `C` entries zero
/// (translations uncoupled from rotations and between components).
#[derive(Default)]
struct RunValues {
    re: Vec<f64>,
    /// Imaginary parts (complex blocks; empty for real ones).
    im: Vec<f64>,
    /// The non-zero entries' pattern `(ptr, rows)` of a block that keeps its pattern (empty
    /// for a block in runs).
    nonzero: Csc,
    /// Of each column of `nonzero`: where its rows from [`Runs::split_row`] start.
    mid: Vec<usize>,
}

impl RunValues {
    /// The non-zero entries (`is_zero` false) of the values of a layout that keeps its
    /// pattern, with `push` storing one of them; `false` for a layout in runs.
    fn keep_nonzero<T: Copy>(
        &mut self,
        layout: &Runs,
        values: &[T],
        is_zero: impl Fn(T) -> bool,
        mut push: impl FnMut(&mut Self, T),
    ) -> bool {
        let (ptr, rows) = &layout.pattern;
        if ptr.is_empty() {
            return false;
        }
        let mut nonzero = std::mem::take(&mut self.nonzero);
        nonzero.0.clear();
        nonzero.1.clear();
        self.re.clear();
        self.im.clear();
        // room for the whole pattern: entries that turn non-zero at a later factorisation
        // (after a Jacobian) need no allocation
        nonzero.0.reserve(ptr.len());
        nonzero.1.reserve(rows.len());
        self.re.reserve(rows.len());
        nonzero.0.push(0);
        self.mid.clear();
        self.mid.reserve(ptr.len());
        for r in ptr.windows(2) {
            let mut mid = None;
            for (&row, &v) in rows[r[0]..r[1]].iter().zip(&values[r[0]..r[1]]) {
                if !is_zero(v) {
                    if row >= layout.split_row && mid.is_none() {
                        mid = Some(nonzero.1.len());
                    }
                    nonzero.1.push(row);
                    push(self, v);
                }
            }
            self.mid.push(mid.unwrap_or(nonzero.1.len()));
            nonzero.0.push(nonzero.1.len());
        }
        self.nonzero = nonzero;
        true
    }

    /// The real `values` of the pattern of `layout`.
    ///
    /// The slots of a layout in runs outside the pattern are zeroed when first sized and
    /// never written (a `RunValues` serves one layout).
    fn set_real(&mut self, layout: &Runs, values: &[f64]) {
        if self.keep_nonzero(layout, values, |v| v == 0.0, |b, v| b.re.push(v)) {
            return;
        }
        if self.re.len() != layout.len {
            self.re = vec![0.0; layout.len];
        }
        for (&slot, &v) in layout.slots.iter().zip(values) {
            self.re[slot] = v;
        }
    }

    /// The complex `values` of the pattern of `layout` (see [`set_real`](Self::set_real)).
    fn set_complex(&mut self, layout: &Runs, values: &[c64]) {
        let is_zero = |v: c64| v.re == 0.0 && v.im == 0.0;
        let push = |b: &mut Self, v: c64| {
            b.re.push(v.re);
            b.im.push(v.im);
        };
        // (cleared by keep_nonzero: the capacity stays)
        self.im.reserve(layout.pattern.1.len());
        if self.keep_nonzero(layout, values, is_zero, push) {
            return;
        }
        if self.re.len() != layout.len || self.im.len() != layout.len {
            (self.re, self.im) = (vec![0.0; layout.len], vec![0.0; layout.len]);
        }
        for (&slot, v) in layout.slots.iter().zip(values) {
            (self.re[slot], self.im[slot]) = (v.re, v.im);
        }
    }
}

/// The values of `A` and `C` of one factorisation of the reduced form in their [`Runs`]
/// layouts, for its solves: real values, or the real and imaginary parts of complex ones
/// apart, so the products `C r₁`, `A x` run on the parts of the right-hand side as they
/// come, with the arithmetic of `c64` (`(a + ib)(x + iy) = (ax − by) + i(ay + bx)`) and its
/// results bit for bit.
#[derive(Default)]
struct Products {
    a: RunValues,
    c: RunValues,
}

/// The reduced form `S = B + C A` (module documentation) of a second-order system.
struct Reduced {
    /// `n/2`.
    h: usize,
    a_maps: Maps,
    b_maps: Maps,
    c_maps: Maps,
    /// Storage positions in `J` of the `−I` block `∂g_q/∂w` (row `i`'s entry at `i`).
    minus_identity: Vec<usize>,
    /// The run layouts of `A` and `C` for the products of the solves.
    a_runs: Runs,
    c_runs: Runs,
    /// `S[s] += C[c] A[a]` for every `(c, a, s)`.
    product: Vec<(usize, usize, usize)>,
    /// `S[s] += B[b]` for every `(b, s)`.
    b_to_s: Vec<(usize, usize)>,
    lu: Lu,
    /// Values of `A` and `C` while a factorisation is assembled.
    real: BlockValues<f64>,
    cplx: BlockValues<c64>,
    /// What the solves with the two real factorisations and the complex one need.
    real_products: [Products; 2],
    cplx_products: Products,
    b_vals: (Vec<f64>, Vec<c64>),
    s_vals: (Vec<f64>, Vec<c64>),
}

impl Reduced {
    /// The reduced form if `J` and `M` have the second-order structure.
    fn new(
        j: &SparseColMat<usize, f64>,
        m: &SparseColMat<usize, f64>,
    ) -> Result<Option<Self>, LinearError> {
        let n = j.nrows();
        if !n.is_multiple_of(2) || n == 0 {
            return Ok(None);
        }
        let h = n / 2;
        // ∂g_q/∂ẇ = 0 and ∂g_q/∂w = −I (pattern: exactly the entries (i, i + h), i < h)
        let (js, ms) = (j.symbolic(), m.symbolic());
        if (h..n).any(|c| ms.row_idx()[ms.col_range(c)].iter().any(|&r| r < h)) {
            return Ok(None);
        }
        let mut minus_identity = Vec::with_capacity(h);
        for c in h..n {
            let upper: Vec<usize> = js.col_range(c).filter(|&q| js.row_idx()[q] < h).collect();
            if upper.len() != 1 || js.row_idx()[upper[0]] != c - h {
                return Ok(None);
            }
            minus_identity.push(upper[0]);
        }
        let pats = [js, ms];
        let a_pat = union_pattern(h, &pats, 0..h, 0..h);
        let b_pat = union_pattern(h, &pats, h..n, 0..h);
        let c_pat = union_pattern(h, &pats, h..n, h..n);
        let maps = |p: &Csc, rows: std::ops::Range<usize>, cols: std::ops::Range<usize>| Maps {
            j: entry_map(js, &p.0, &p.1, rows.clone(), cols.clone()),
            m: entry_map(ms, &p.0, &p.1, rows, cols),
        };
        let a_maps = maps(&a_pat, 0..h, 0..h);
        let b_maps = maps(&b_pat, h..n, 0..h);
        let c_maps = maps(&c_pat, h..n, h..n);
        // S = B + C A: column j of S collects B[:, j] and C[:, k] for every A[k, j]
        let mut s_ptr = vec![0];
        let mut s_rows = Vec::new();
        let mut col = Vec::new();
        for jc in 0..h {
            col.clear();
            col.extend_from_slice(&b_pat.1[b_pat.0[jc]..b_pat.0[jc + 1]]);
            for &k in &a_pat.1[a_pat.0[jc]..a_pat.0[jc + 1]] {
                col.extend_from_slice(&c_pat.1[c_pat.0[k]..c_pat.0[k + 1]]);
            }
            col.push(jc);
            col.sort_unstable();
            col.dedup();
            s_rows.extend_from_slice(&col);
            s_ptr.push(s_rows.len());
        }
        let find = |jc: usize, r: usize| {
            let rows = &s_rows[s_ptr[jc]..s_ptr[jc + 1]];
            s_ptr[jc] + rows.partition_point(|&x| x < r)
        };
        let mut product = Vec::new();
        let mut b_to_s = Vec::new();
        for jc in 0..h {
            for b in b_pat.0[jc]..b_pat.0[jc + 1] {
                b_to_s.push((b, find(jc, b_pat.1[b])));
            }
            for a in a_pat.0[jc]..a_pat.0[jc + 1] {
                let k = a_pat.1[a];
                for c in c_pat.0[k]..c_pat.0[k + 1] {
                    product.push((c, a, find(jc, c_pat.1[c])));
                }
            }
        }
        let (na, nb, nc, ns) = (a_pat.1.len(), b_pat.1.len(), c_pat.1.len(), s_rows.len());
        Ok(Some(Self {
            h,
            a_maps,
            b_maps,
            c_maps,
            minus_identity,
            product,
            b_to_s,
            lu: Lu::new(h, (s_ptr, s_rows))?,
            a_runs: Runs::new(&a_pat, h),
            c_runs: Runs::new(&c_pat, h),
            real: BlockValues::new(na, nc),
            cplx: BlockValues::new(na, nc),
            real_products: Default::default(),
            cplx_products: Products::default(),
            b_vals: (vec![0.0; nb], vec![c64::new(0.0, 0.0); nb]),
            s_vals: (vec![0.0; ns], vec![c64::new(0.0, 0.0); ns]),
        }))
    }

    /// Whether `∂g_q/∂w` is exactly `−I` in these values of `J`.
    fn applies(&self, j: &SparseColMat<usize, f64>) -> bool {
        self.minus_identity.iter().all(|&q| j.val()[q] == -1.0)
    }

    /// `A`, `C` into `blocks`, `B` into `b`, and `S = B + C A` into `s`.
    #[allow(clippy::too_many_arguments)]
    fn assemble_s<T: Entry>(
        &self,
        lambda: T,
        j: &SparseColMat<usize, f64>,
        m: &SparseColMat<usize, f64>,
        blocks: &mut BlockValues<T>,
        b: &mut [T],
        s: &mut [T],
    ) {
        let (jv, mv) = (j.val(), m.val());
        assemble(&mut blocks.a, lambda, 1.0, jv, mv, &self.a_maps);
        assemble(b, lambda, 1.0, jv, mv, &self.b_maps);
        assemble(&mut blocks.c, lambda, 1.0, jv, mv, &self.c_maps);
        for v in s.iter_mut() {
            *v = T::real(0.0);
        }
        for &(bp, sp) in &self.b_to_s {
            s[sp] += b[bp];
        }
        for &(cp, ap, sp) in &self.product {
            s[sp] += blocks.c[cp] * blocks.a[ap];
        }
    }

    /// With `x` = `v[..h]`, `z` = `v[h..]` on entry `[r₁; r₂]`: `x ← r₂ + C r₁` (the caller
    /// then solves `S x = …` in place).
    fn reduce_rhs(&self, p: &Products, v: &mut [f64]) {
        let (r1, r2) = v.split_at_mut(self.h);
        self.c_runs.mul_add(&p.c, r1, r2);
        // order [S-rhs; r₁] for the solve of the first half
        r1.swap_with_slice(r2);
    }

    /// After the solve of `v[..h]` (= x) with `v[h..]` = r₁: `v[h..] ← A x − r₁`.
    fn expand(&self, p: &Products, v: &mut [f64]) {
        let (x, z) = v.split_at_mut(self.h);
        for zi in z.iter_mut() {
            *zi = 0.0 - *zi;
        }
        self.a_runs.mul_add(&p.a, x, z);
    }

    /// The complex solve of the reduced form on `re + i im` in place, the parts apart:
    /// [`reduce_rhs`](Self::reduce_rhs), the solve of `S`, [`expand`](Self::expand), with the
    /// operations of `c64` in the same order.
    fn solve_complex_parts(
        &mut self,
        re: &mut [f64],
        im: &mut [f64],
        mut helper: Option<&mut Helper>,
    ) {
        let h = self.h;
        let p = &self.cplx_products;
        {
            let (r1, r2) = re.split_at_mut(h);
            let (i1, i2) = im.split_at_mut(h);
            self.c_runs
                .mul_add_complex(&p.c, (r1, i1), (r2, i2), helper.as_deref_mut());
            r1.swap_with_slice(r2);
            i1.swap_with_slice(i2);
        }
        self.lu
            .solve_complex_parts(&mut re[..h], &mut im[..h], helper.as_deref_mut());
        let (xr, zr) = re.split_at_mut(h);
        let (xi, zi) = im.split_at_mut(h);
        for (r, i) in zr.iter_mut().zip(zi.iter_mut()) {
            (*r, *i) = (0.0 - *r, 0.0 - *i);
        }
        self.a_runs
            .mul_add_complex(&p.a, (xr, xi), (zr, zi), helper);
    }
}

/// Which form a factorisation used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Form {
    None,
    Full,
    Reduced,
}

/// Newton matrices of one Jacobian pattern: the full form (built when first needed) and, for
/// second-order systems, the reduced form.
pub(crate) struct NewtonMatrices {
    n: usize,
    j_pattern: Pattern,
    m_pattern: Pattern,
    full: Option<Full>,
    reduced: Option<Reduced>,
    real_form: [Form; 2],
    cplx_form: Form,
    cbuf: Vec<c64>,
}

impl NewtonMatrices {
    /// Analyse the patterns of `j` and `m` (both `n × n`): the reduced form's symbolic LU if
    /// the system is second order.
    pub fn new(
        j: &SparseColMat<usize, f64>,
        m: &SparseColMat<usize, f64>,
    ) -> Result<Self, LinearError> {
        let n = j.nrows();
        Ok(Self {
            n,
            j_pattern: Pattern::of(j.symbolic()),
            m_pattern: Pattern::of(m.symbolic()),
            full: None,
            reduced: Reduced::new(j, m)?,
            real_form: [Form::None; 2],
            cplx_form: Form::None,
            cbuf: vec![c64::new(0.0, 0.0); n],
        })
    }

    /// Whether the system has the second-order structure `y = [q; w]`, `g_q = A(q) q̇ − w`
    /// (module documentation): the first half are positions, the second their velocities.
    pub fn second_order(&self) -> bool {
        self.reduced.is_some()
    }

    /// Whether `j` and `m` have the patterns this structure was built for.
    pub fn matches(&self, j: &SparseColMat<usize, f64>, m: &SparseColMat<usize, f64>) -> bool {
        self.j_pattern.matches(j.symbolic()) && self.m_pattern.matches(m.symbolic())
    }

    /// Number of stored entries of the matrix factorised by the reduced form (0 without it)
    /// and of the full form (0 until it is needed).
    #[cfg(test)]
    pub fn sizes(&self) -> (usize, usize) {
        (
            self.reduced.as_ref().map_or(0, |r| r.lu.nnz()),
            self.full.as_ref().map_or(0, |f| f.lu.nnz()),
        )
    }

    /// The reduced form if it applies to a factorisation with coefficient `mu` of `J`.
    fn reduced_for(&mut self, mu: f64, j: &SparseColMat<usize, f64>) -> Option<&mut Reduced> {
        self.reduced.as_mut().filter(|r| mu == 1.0 && r.applies(j))
    }

    fn full(
        &mut self,
        j: &SparseColMat<usize, f64>,
        m: &SparseColMat<usize, f64>,
    ) -> Result<&mut Full, LinearError> {
        if self.full.is_none() {
            self.full = Some(Full::new(Some(j), m)?);
        }
        self.full
            .as_mut()
            .ok_or_else(|| LinearError("no full matrix".into()))
    }

    /// Factorise `lambda · M + mu · J` into `slot` (a long band on this thread and
    /// `helper`).
    pub fn factor_real(
        &mut self,
        slot: RealSlot,
        lambda: f64,
        mu: f64,
        j: &SparseColMat<usize, f64>,
        m: &SparseColMat<usize, f64>,
        helper: Option<&mut Helper>,
    ) -> Result<(), LinearError> {
        let k = slot as usize;
        self.real_form[k] = Form::None;
        if let Some(r) = self.reduced_for(mu, j) {
            let mut blocks = std::mem::replace(&mut r.real, BlockValues::new(0, 0));
            let (mut b, mut s) = (
                std::mem::take(&mut r.b_vals.0),
                std::mem::take(&mut r.s_vals.0),
            );
            r.assemble_s(lambda, j, m, &mut blocks, &mut b, &mut s);
            let result = r.lu.factor_real(k, &s, helper);
            r.real_products[k].a.set_real(&r.a_runs, &blocks.a);
            r.real_products[k].c.set_real(&r.c_runs, &blocks.c);
            r.real = blocks;
            r.b_vals.0 = b;
            r.s_vals.0 = s;
            result?;
            self.real_form[k] = Form::Reduced;
        } else {
            let f = self.full(j, m)?;
            assemble(&mut f.real_vals, lambda, mu, j.val(), m.val(), &f.maps);
            let vals = std::mem::take(&mut f.real_vals);
            let result = f.lu.factor_real(k, &vals, helper);
            f.real_vals = vals;
            result?;
            self.real_form[k] = Form::Full;
        }
        Ok(())
    }

    /// Factorise `lambda · M + J` with complex `lambda` (a long band on this thread and
    /// `helper`).
    pub fn factor_complex(
        &mut self,
        lambda: c64,
        j: &SparseColMat<usize, f64>,
        m: &SparseColMat<usize, f64>,
        helper: Option<&mut Helper>,
    ) -> Result<(), LinearError> {
        self.cplx_form = Form::None;
        if let Some(r) = self.reduced_for(1.0, j) {
            let mut blocks = std::mem::replace(&mut r.cplx, BlockValues::new(0, 0));
            let (mut b, mut s) = (
                std::mem::take(&mut r.b_vals.1),
                std::mem::take(&mut r.s_vals.1),
            );
            r.assemble_s(lambda, j, m, &mut blocks, &mut b, &mut s);
            let result = r.lu.factor_complex(&s, helper);
            r.cplx_products.a.set_complex(&r.a_runs, &blocks.a);
            r.cplx_products.c.set_complex(&r.c_runs, &blocks.c);
            r.cplx = blocks;
            r.b_vals.1 = b;
            r.s_vals.1 = s;
            result?;
            self.cplx_form = Form::Reduced;
        } else {
            let f = self.full(j, m)?;
            assemble(&mut f.cplx_vals, lambda, 1.0, j.val(), m.val(), &f.maps);
            let vals = std::mem::take(&mut f.cplx_vals);
            let result = f.lu.factor_complex(&vals, helper);
            f.cplx_vals = vals;
            result?;
            self.cplx_form = Form::Full;
        }
        Ok(())
    }

    /// Solve in place with the real factorisation in `slot` (a long band on this thread and
    /// `helper`).
    pub fn solve_real(
        &mut self,
        slot: RealSlot,
        rhs: &mut [f64],
        helper: Option<&mut Helper>,
    ) -> Result<(), LinearError> {
        let k = slot as usize;
        if rhs.len() != self.n {
            return Err(LinearError("wrong right-hand side length".into()));
        }
        match (self.real_form[k], &mut self.reduced, &mut self.full) {
            (Form::Reduced, Some(r), _) => {
                let p = std::mem::take(&mut r.real_products[k]);
                r.reduce_rhs(&p, rhs);
                r.lu.solve_real(k, &mut rhs[..r.h], helper);
                r.expand(&p, rhs);
                r.real_products[k] = p;
            }
            (Form::Full, _, Some(f)) => f.lu.solve_real(k, rhs, helper),
            _ => return Err(LinearError("real factorisation not available".into())),
        }
        Ok(())
    }

    /// Solve `(λ M + J)(x + i y) = re + i im` in place with the complex factorisation (a
    /// long band on this thread and `helper`).
    pub fn solve_complex(
        &mut self,
        re: &mut [f64],
        im: &mut [f64],
        helper: Option<&mut Helper>,
    ) -> Result<(), LinearError> {
        if re.len() != self.n || im.len() != self.n {
            return Err(LinearError("wrong right-hand side length".into()));
        }
        if let (Form::Reduced, Some(r)) = (self.cplx_form, &mut self.reduced) {
            r.solve_complex_parts(re, im, helper);
            return Ok(());
        }
        for ((c, &r), &i) in self.cbuf.iter_mut().zip(re.iter()).zip(im.iter()) {
            *c = c64::new(r, i);
        }
        match (self.cplx_form, &mut self.full) {
            (Form::Full, Some(f)) => f.lu.solve_complex(&mut self.cbuf, helper),
            _ => return Err(LinearError("complex factorisation not available".into())),
        }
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

/// Sorted union of the patterns of `mats` restricted to `rows × cols` (shifted to start at
/// 0), plus the diagonal of the `dim × dim` result, as `(col_ptr, row_idx)`.
fn union_pattern(
    dim: usize,
    mats: &[SymbolicSparseColMatRef<'_, usize>],
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
) -> Csc {
    let mut col_ptr = Vec::with_capacity(dim + 1);
    let mut row_idx = Vec::new();
    let mut col = Vec::new();
    col_ptr.push(0);
    for (jc, c) in cols.enumerate() {
        col.clear();
        for m in mats {
            col.extend(
                m.row_idx()[m.col_range(c)]
                    .iter()
                    .filter(|r| rows.contains(r))
                    .map(|r| r - rows.start),
            );
        }
        col.push(jc);
        col.sort_unstable();
        col.dedup();
        row_idx.extend_from_slice(&col);
        col_ptr.push(row_idx.len());
    }
    (col_ptr, row_idx)
}

/// `(storage position, position in the target pattern)` of every entry of `m` in
/// `rows × cols` (target indices shifted to start at 0).
fn entry_map(
    m: SymbolicSparseColMatRef<'_, usize>,
    col_ptr: &[usize],
    row_idx: &[usize],
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
) -> EntryMap {
    let mut map = Vec::new();
    for (jc, c) in cols.enumerate() {
        let target = &row_idx[col_ptr[jc]..col_ptr[jc + 1]];
        for q in m.col_range(c) {
            let r = m.row_idx()[q];
            if rows.contains(&r) {
                // Every row of `m` is in the union by construction.
                let pos = target.partition_point(|&x| x < r - rows.start);
                map.push((q, col_ptr[jc] + pos));
            }
        }
    }
    map
}

#[cfg(test)]
mod tests;
