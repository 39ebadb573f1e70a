//! Band LU factorisation of the Newton matrices of beams, in a bandwidth-reducing ordering.
//!
//! The assembled matrices of a beam couple each node with the nodes of its elements only.
//! In the reverse Cuthill–McKee ordering (RCM: Cuthill & McKee 1969, reversed as George 1971)
//! of the symmetric pattern `A + Aᵀ`, a chain of cubic elements with 6 unknowns per node has
//! the half-bandwidth `6·4 − 1 = 23` whatever the node numbering of the model file, and
//! springs, joints and a few beams keep it small. The LU factors of a band matrix with lower
//! and upper half-bandwidths `p`, `q` computed *without pivoting* stay inside the band (Golub &
//! Van Loan, *Matrix Computations*, 4th ed., §4.3.1): `n p q` multiply-adds for the
//! factorisation and `n (p + q)` for a solve, in contiguous row slices: no index indirection,
//! no supernode bookkeeping. For the small beam systems of an FMU this is several times
//! cheaper than a general sparse LU.
//!
//! Why no pivoting: the Newton matrices of the mechanical systems integrated here are, up to
//! the kinematic coupling, `λ² M + λ D + K` with `M` symmetric positive definite and a large
//! `|λ| = |γ|/h`. For the real `λ` they are dominated by `M`; for the complex pair `Im λ² ≠ 0`
//! and, when `D`, `K` are symmetric, `xᴴ (λ² M + λ D + K) x` has the non-zero imaginary part
//! `Im(λ²) xᴴ M x + Im(λ) xᴴ D x` on every leading principal block (for `D` positive
//! semidefinite and `Re λ > 0`), so every leading principal submatrix is nonsingular and the
//! unpivoted LU exists. Gyroscopic, follower and rotation terms make the matrices
//! unsymmetric; therefore every pivot is checked against its row ([`PIVOT_FLOOR`]) and a
//! factorisation that would need pivoting is reported ([`Breakdown`]), for the caller to fall
//! back on a pivoting sparse LU.
//!
//! # Envelope
//!
//! Within the band, the factors of an unpivoted LU stay in the *envelope* of the matrix (row
//! `i` of `L` from the first non-zero of row `i`, column `j` of `U` from the first non-zero of
//! column `j`: George & Liu 1981, §4.2), so the factorisation and the solves skip what lies
//! outside it. Of the given order and the RCM order, the one with the smaller envelope is
//! taken (example 1: `n = 90`, RCM half-bandwidth 28, 2055 non-zeros).
//!
//! # Two halves
//!
//! A band of [`split::SPLIT_MIN`] unknowns or more is cut at a narrow separator in its middle
//! and factored, and solved, in two halves that meet there, on the calling thread and the
//! system's helper thread ([`split`]).
//!
//! # Vector instructions
//!
//! The solves are column sweeps `x[i] −= l_ij x_j` over contiguous slices, real and imaginary
//! parts apart: element-wise operations without reductions or fused multiply-adds, so the
//! AVX2 code compiled for them (used when the processor has AVX2, detected at run time) gives
//! results bit-identical to the baseline SSE2 code, and an FMU replays the same numbers on
//! any x86-64 machine.

use super::kernels::{axpy, caxpy};
#[cfg(target_arch = "x86_64")]
use super::kernels::{axpy_avx2, caxpy_avx2};
use super::linsys::Entry;
use crate::worker::Helper;
use faer::c64;

mod split;

/// The direction of a triangular sweep: `L` forward, then `U` backward.
#[derive(Clone, Copy)]
enum Sweep {
    Forward,
    Backward,
}

/// The positions `(row, column)` in the order `inv` (`inv[old] = new`) of the entries of the
/// compressed-column pattern, in storage order.
fn cells<'a>(
    col_ptr: &'a [usize],
    row_idx: &'a [usize],
    inv: &'a [usize],
) -> impl Iterator<Item = (usize, usize)> + 'a {
    (0..col_ptr.len() - 1).flat_map(move |c| {
        row_idx[col_ptr[c]..col_ptr[c + 1]]
            .iter()
            .map(move |&r| (inv[r], inv[c]))
    })
}

/// A pivot smaller than this fraction of the largest entry of its row in the assembled
/// matrix stops the factorisation (the caller pivots instead).
pub(crate) const PIVOT_FLOOR: f64 = 1e-10;

/// Widest half-bandwidth for which the band form is used; beyond it the matrix is left to the
/// sparse LU (a chain of elements of order 8 with 6 unknowns per node has 53).
const MAX_HALF_BANDWIDTH: usize = 96;

/// A pivot failed the [`PIVOT_FLOOR`] test or was not finite: the matrix needs pivoting.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Breakdown {
    /// Row (in the band ordering) of the failed pivot.
    pub row: usize,
}

/// The band structure of one sparse pattern: ordering, half-bandwidths, and the band
/// position of every stored entry.
#[derive(Debug)]
pub(crate) struct Band {
    n: usize,
    /// Lower half-bandwidth.
    p: usize,
    /// Upper half-bandwidth.
    q: usize,
    /// `perm[new] = old`.
    perm: Vec<usize>,
    /// Envelope: the number of rows below the diagonal that column `j` of `L` may fill
    /// (`l_len[j] ≤ p`), and the number of columns right of the diagonal in row `k` of `U`
    /// (`u_row[k] ≤ q`).
    l_len: Vec<usize>,
    u_row: Vec<usize>,
    /// The lengths of the solves' column updates: `l_len` and the number of rows above the
    /// diagonal in column `j` of `U` (`u_len[j] ≤ q`), rounded up to a multiple of four (the
    /// AVX2 width) where the band allows it. A padded slot holds zero (outside the envelope),
    /// and `x − (0·a − 0·b) = x` for finite `a`, `b`: the same solution (up to the sign of a
    /// zero), without the scalar remainder loops.
    l_run: Vec<usize>,
    u_run: Vec<usize>,
    /// Where column `j` of `L` (`l_run[j]` entries) and of `U` (`u_run[j]`) start in
    /// [`Columns`]: the running sums of the lengths.
    l_start: Vec<usize>,
    u_start: Vec<usize>,
    /// Band storage position (row-major, `p + q + 1` per row) of each stored entry of the
    /// compressed-column pattern (of a half: of its entries [`Band::take`]).
    pos: Vec<usize>,
    /// The pivots eliminated: `n`, or for a half of a split the rows before its separator.
    pivots: usize,
    /// Of a half: the entry of the whole pattern that each of `pos` takes (empty: all, in
    /// order).
    take: Vec<usize>,
    /// A long band in two halves ([`split`]).
    split: Option<Box<split::Split>>,
}

/// Numeric band factors. The factorisation works row by row in the band storage (`vals`);
/// the factors are then transcribed by columns, real and imaginary parts apart
/// ([`Columns`]), so that both triangular solves are column sweeps (`x[i] −= l_ij x_j` over
/// contiguous slices) that the compiler vectorises.
#[derive(Debug, Default)]
pub(crate) struct BandFactors<T> {
    vals: Vec<T>,
    row_max: Vec<f64>,
    re: Columns,
    im: Columns,
    /// Of a split band: the factors of its halves and of the separator.
    split: Option<Box<split::SplitFactors<T>>>,
}

/// One real part of the factors by columns, each as long as the solves read it (the
/// envelope, padded: [`Band::l_run`]): column `j` of `L` below the diagonal (rows
/// `j+1 ..= j+l_run[j]`) at `l[l_start[j]..]`, column `j` of `U` above it (rows
/// `j−u_run[j] .. j`) at `u[u_start[j]..]`, and `1/u_jj`. On a chain of cubic elements the
/// envelope holds two thirds of the band: a solve that streams the factors from memory (1000
/// elements: 13 MB in the band) reads that much less.
#[derive(Debug, Default)]
struct Columns {
    l: Vec<f64>,
    u: Vec<f64>,
    inv: Vec<f64>,
}

impl Columns {
    fn resize(&mut self, n: usize, l: usize, u: usize) {
        self.l.resize(l, 0.0);
        self.u.resize(u, 0.0);
        self.inv.resize(n, 0.0);
    }
}

/// The envelope of a pattern in an ordering (`inv[old] = new`): for each row the first
/// column of its lower part, for each column the first row of its upper part.
struct Envelope {
    first_col: Vec<usize>,
    first_row: Vec<usize>,
}

impl Envelope {
    fn of(n: usize, col_ptr: &[usize], row_idx: &[usize], inv: &[usize]) -> Self {
        Self::of_cells(n, cells(col_ptr, row_idx, inv))
    }

    /// The envelope of the positions `(row, column)`.
    fn of_cells(n: usize, cells: impl Iterator<Item = (usize, usize)>) -> Self {
        let mut first_col: Vec<usize> = (0..n).collect();
        let mut first_row: Vec<usize> = (0..n).collect();
        for (i, j) in cells {
            first_col[i] = first_col[i].min(j);
            first_row[j] = first_row[j].min(i);
        }
        Self {
            first_col,
            first_row,
        }
    }

    /// Stored entries of the factors (the profile): `Σ (i − first_col[i]) + (j − first_row[j])`.
    fn size(&self) -> usize {
        let lower: usize = self.first_col.iter().enumerate().map(|(i, &f)| i - f).sum();
        let upper: usize = self.first_row.iter().enumerate().map(|(j, &f)| j - f).sum();
        lower + upper
    }

    /// For each `j`, the last index `i` with `first[i] ≤ j`, minus `j`: how far column `j`
    /// of `L` (from `first_col`) or row `j` of `U` (from `first_row`) extends past the
    /// diagonal. The factors of an unpivoted LU stay in the envelope of the matrix (George &
    /// Liu, *Computer Solution of Large Sparse Positive Definite Systems*, 1981, §4.2).
    fn reach(first: &[usize]) -> Vec<usize> {
        let n = first.len();
        let mut last = vec![0; n];
        for (i, &f) in first.iter().enumerate() {
            last[f] = last[f].max(i);
        }
        let mut reach = vec![0; n];
        let mut running = 0;
        for j in 0..n {
            running = running.max(last[j]).max(j);
            reach[j] = running - j;
        }
        reach
    }
}

impl Band {
    /// The band form of the `n × n` compressed-column pattern `(col_ptr, row_idx)`, in the
    /// given order or the RCM order, whichever has the smaller envelope; `None` if its
    /// half-bandwidth exceeds [`MAX_HALF_BANDWIDTH`].
    pub fn new(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Option<Self> {
        let inverse = |perm: &[usize]| {
            let mut inv = vec![0; n];
            for (new, &old) in perm.iter().enumerate() {
                inv[old] = new;
            }
            inv
        };
        let natural: Vec<usize> = (0..n).collect();
        let rcm = reverse_cuthill_mckee(n, col_ptr, row_idx);
        let (inv_rcm, inv_nat) = (inverse(&rcm), natural.clone());
        let (env_rcm, env_nat) = (
            Envelope::of(n, col_ptr, row_idx, &inv_rcm),
            Envelope::of(n, col_ptr, row_idx, &inv_nat),
        );
        let (perm, inv, env) = if env_nat.size() <= env_rcm.size() {
            (natural, inv_nat, env_nat)
        } else {
            (rcm, inv_rcm, env_rcm)
        };
        let mut band = Self::of_envelope(n, n, env, cells(col_ptr, row_idx, &inv), perm)?;
        if n >= split::SPLIT_MIN {
            band.split = split::Split::of(&band, col_ptr, row_idx, &inv).map(Box::new);
        }
        if band.split.is_some() {
            // a split band keeps its order only: its halves hold the rest
            for v in [
                &mut band.l_len,
                &mut band.u_row,
                &mut band.l_run,
                &mut band.u_run,
                &mut band.l_start,
                &mut band.u_start,
                &mut band.pos,
            ] {
                *v = Vec::new();
            }
        }
        Some(band)
    }

    /// The band of the positions `cells` (in the band's order) with the envelope `env`,
    /// eliminating the first `pivots` rows; `None` if the half-bandwidth exceeds
    /// [`MAX_HALF_BANDWIDTH`].
    fn of_envelope(
        n: usize,
        pivots: usize,
        env: Envelope,
        cells: impl Iterator<Item = (usize, usize)>,
        perm: Vec<usize>,
    ) -> Option<Self> {
        let l_len = Envelope::reach(&env.first_col);
        let u_row = Envelope::reach(&env.first_row);
        let u_len: Vec<usize> = env
            .first_row
            .iter()
            .enumerate()
            .map(|(j, &f)| j - f)
            .collect();
        let p = l_len.iter().copied().max().unwrap_or(0);
        let q = u_row.iter().copied().max().unwrap_or(0);
        if p.max(q) > MAX_HALF_BANDWIDTH {
            return None;
        }
        let w = p + q + 1;
        let pos = cells.map(|(i, j)| i * w + j + p - i).collect();
        let pad = |len: usize, limit: usize| len.next_multiple_of(4).min(limit).max(len);
        // no columns of L past the pivots (a half's separator: its Schur complement)
        let l_run: Vec<usize> = (0..n)
            .map(|j| {
                if j < pivots {
                    pad(l_len[j], p.min(n - 1 - j))
                } else {
                    0
                }
            })
            .collect();
        let u_run: Vec<usize> = (0..n).map(|j| pad(u_len[j], q.min(j))).collect();
        let starts = |run: &[usize]| {
            let mut start = Vec::with_capacity(n + 1);
            start.push(0);
            for (j, &m) in run.iter().enumerate() {
                start.push(start[j] + m);
            }
            start
        };
        let (l_start, u_start) = (starts(&l_run), starts(&u_run));
        Some(Self {
            n,
            p,
            q,
            perm,
            l_len,
            l_run,
            u_run,
            l_start,
            u_start,
            u_row,
            pos,
            pivots,
            take: Vec::new(),
            split: None,
        })
    }

    /// `(p, q)`: the lower and upper half-bandwidths.
    #[cfg(test)]
    pub fn bandwidths(&self) -> (usize, usize) {
        (self.p, self.q)
    }

    fn width(&self) -> usize {
        self.p + self.q + 1
    }

    /// Assemble the matrix with the values `vals` of the pattern and factor it without
    /// pivoting into `f` (Golub & Van Loan Alg. 4.3.1, row-oriented). Does not allocate once
    /// `f` has grown.
    /// A split band factors its halves on the calling thread and `helper`, if any.
    pub fn factor<T: Entry>(
        &self,
        vals: &[T],
        f: &mut BandFactors<T>,
        helper: Option<&mut Helper>,
    ) -> Result<(), Breakdown> {
        match &self.split {
            Some(split) => split.factor(vals, f, helper),
            None => self.factor_rows(vals, f),
        }
    }

    /// [`factor`](Self::factor) of an unsplit band, or of a half up to its separator.
    fn factor_rows<T: Entry>(&self, vals: &[T], f: &mut BandFactors<T>) -> Result<(), Breakdown> {
        let (n, p, w) = (self.n, self.p, self.width());
        f.vals.clear();
        f.vals.resize(n * w, T::real(0.0));
        f.row_max.clear();
        f.row_max.resize(n, 0.0);
        if self.take.is_empty() {
            for (&v, &at) in vals.iter().zip(&self.pos) {
                f.vals[at] += v;
            }
        } else {
            for (&e, &at) in self.take.iter().zip(&self.pos) {
                f.vals[at] += vals[e];
            }
        }
        for (m, row) in f.row_max.iter_mut().zip(f.vals.chunks_exact(w)) {
            *m = row.iter().fold(0.0, |m, v| m.max(v.abs1()));
        }
        let a = &mut f.vals;
        for k in 0..self.pivots {
            let pivot = a[k * w + p];
            let size = pivot.abs1();
            if !size.is_finite() || !f.row_max[k].is_finite() || size <= PIVOT_FLOOR * f.row_max[k]
            {
                return Err(Breakdown { row: k });
            }
            let inv = T::real(1.0) / pivot;
            let (ul, ll) = (self.u_row[k], self.l_len[k]);
            let (top, below) = a.split_at_mut((k + 1) * w);
            let u_row = &top[k * w + p + 1..=k * w + p + ul];
            for (i, row) in (k + 1..=k + ll).zip(below.chunks_exact_mut(w)) {
                let at = k + p - i;
                let l = row[at] * inv;
                row[at] = l;
                for (r, &u) in row[at + 1..=at + ul].iter_mut().zip(u_row) {
                    *r = *r - l * u;
                }
            }
        }
        self.transcribe(f);
        Ok(())
    }

    /// Copy the factors from the band rows into the column form of the solves.
    fn transcribe<T: Entry>(&self, f: &mut BandFactors<T>) {
        let (n, p, w) = (self.n, self.p, self.width());
        let (l_total, u_total) = (self.l_start[n], self.u_start[n]);
        f.re.resize(n, l_total, u_total);
        f.im.resize(n, l_total, u_total);
        let a = &f.vals;
        let entry = |i: usize, j: usize| a[i * w + j + p - i].parts();
        for j in 0..n {
            for k in 0..self.l_run[j] {
                let (re, im) = entry(j + 1 + k, j);
                f.re.l[self.l_start[j] + k] = re;
                f.im.l[self.l_start[j] + k] = im;
            }
            let m = self.u_run[j];
            for k in 0..m {
                // past the pivots (a separator) the rows of the separator are its Schur
                // complement's, not U's
                let i = j - m + k;
                let (re, im) = if i < self.pivots {
                    entry(i, j)
                } else {
                    (0.0, 0.0)
                };
                f.re.u[self.u_start[j] + k] = re;
                f.im.u[self.u_start[j] + k] = im;
            }
            let (re, im) = if j < self.pivots {
                (T::real(1.0) / a[j * w + p]).parts()
            } else {
                (0.0, 0.0)
            };
            f.re.inv[j] = re;
            f.im.inv[j] = im;
        }
    }

    /// Solve `A x = b` in place (`rhs` = `b` on entry, `x` on return) with the real factors
    /// `f`; `work` has length `n`. Uses AVX2 where the processor has it (module
    /// documentation); a split band sweeps its halves on the calling thread and `helper`.
    pub fn solve_real(
        &self,
        f: &mut BandFactors<f64>,
        rhs: &mut [f64],
        work: &mut [f64],
        helper: Option<&mut Helper>,
    ) {
        if let Some(split) = &self.split {
            split.solve_real(f, rhs, &self.perm, helper);
            return;
        }
        for (x, &old) in work.iter_mut().zip(&self.perm) {
            *x = rhs[old];
        }
        self.real_sweep(f, work, Sweep::Forward);
        self.real_sweep(f, work, Sweep::Backward);
        for (&x, &old) in work.iter().zip(&self.perm) {
            rhs[old] = x;
        }
    }

    /// Solve `A x = b` in place with the complex factors `f` (`rhs` = `b` on entry, `x` on
    /// return); `work` holds the real and imaginary parts, two vectors of length `n`. Uses
    /// AVX2 where the processor has it (module documentation).
    pub fn solve_complex(
        &self,
        f: &mut BandFactors<c64>,
        rhs: &mut [c64],
        work: (&mut [f64], &mut [f64]),
        helper: Option<&mut Helper>,
    ) {
        let (wr, wi) = work;
        if let Some(split) = &self.split {
            for ((a, b), v) in wr.iter_mut().zip(wi.iter_mut()).zip(rhs.iter()) {
                (*a, *b) = (v.re, v.im);
            }
            split.solve_complex(f, (wr, wi), &self.perm, helper);
            for (v, (&a, &b)) in rhs.iter_mut().zip(wr.iter().zip(wi.iter())) {
                *v = c64::new(a, b);
            }
            return;
        }
        for ((a, b), &old) in wr.iter_mut().zip(wi.iter_mut()).zip(&self.perm) {
            (*a, *b) = (rhs[old].re, rhs[old].im);
        }
        self.complex_sweep(f, wr, wi, Sweep::Forward);
        self.complex_sweep(f, wr, wi, Sweep::Backward);
        for ((&a, &b), &old) in wr.iter().zip(wi.iter()).zip(&self.perm) {
            rhs[old] = c64::new(a, b);
        }
    }

    /// [`solve_complex`](Self::solve_complex) of `b = re + i im`, the parts apart (`x` on
    /// return in `re`, `im`): the same sweeps without a complex vector in between.
    pub fn solve_complex_parts(
        &self,
        f: &mut BandFactors<c64>,
        (re, im): (&mut [f64], &mut [f64]),
        work: &mut (Vec<f64>, Vec<f64>),
        helper: Option<&mut Helper>,
    ) {
        if let Some(split) = &self.split {
            split.solve_complex(f, (re, im), &self.perm, helper);
            return;
        }
        let (wr, wi) = (&mut work.0[..self.n], &mut work.1[..self.n]);
        for ((a, b), &old) in wr.iter_mut().zip(wi.iter_mut()).zip(&self.perm) {
            (*a, *b) = (re[old], im[old]);
        }
        self.complex_sweep(f, wr, wi, Sweep::Forward);
        self.complex_sweep(f, wr, wi, Sweep::Backward);
        for ((&a, &b), &old) in wr.iter().zip(wi.iter()).zip(&self.perm) {
            (re[old], im[old]) = (a, b);
        }
    }

    /// One triangular sweep of a real solve in the band order, by AVX2 where the processor
    /// has it.
    fn real_sweep(&self, f: &BandFactors<f64>, x: &mut [f64], sweep: Sweep) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked on the line above).
            #[allow(unsafe_code)]
            unsafe {
                self.real_sweep_avx2(f, x, sweep)
            };
            return;
        }
        self.real_sweep_with(f, x, sweep, axpy);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn real_sweep_avx2(&self, f: &BandFactors<f64>, x: &mut [f64], sweep: Sweep) {
        self.real_sweep_with(f, x, sweep, |y, b, x| axpy_avx2(y, b, x));
    }

    /// A triangular sweep of a real solve, `kernel` the column update `y += b x` (`x`
    /// negated, exactly: the update `y −= b x`), over the padded lengths [`Band::l_run`],
    /// [`Band::u_run`]. Forward: the columns of `L` up to the pivots. Backward: every column
    /// of `U`, those past the pivots (a half's separator, `x` already known there) without
    /// the division by the diagonal.
    #[inline(always)]
    fn real_sweep_with(
        &self,
        f: &BandFactors<f64>,
        work: &mut [f64],
        sweep: Sweep,
        kernel: impl Fn(&mut [f64], &[f64], f64),
    ) {
        let c = &f.re;
        match sweep {
            Sweep::Forward => {
                for j in 0..self.pivots {
                    let (m, at) = (self.l_run[j], self.l_start[j]);
                    let (head, tail) = work.split_at_mut(j + 1);
                    kernel(&mut tail[..m], &c.l[at..at + m], -head[j]);
                }
            }
            Sweep::Backward => {
                for j in (0..self.n).rev() {
                    let (m, at) = (self.u_run[j], self.u_start[j]);
                    let (head, tail) = work.split_at_mut(j);
                    let xj = if j < self.pivots {
                        tail[0] * c.inv[j]
                    } else {
                        tail[0]
                    };
                    tail[0] = xj;
                    kernel(&mut head[j - m..], &c.u[at..at + m], -xj);
                }
            }
        }
    }

    /// One triangular sweep of a complex solve on the parts in the band order, by AVX2
    /// where the processor has it.
    fn complex_sweep(&self, f: &BandFactors<c64>, wr: &mut [f64], wi: &mut [f64], sweep: Sweep) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked on the line above).
            #[allow(unsafe_code)]
            unsafe {
                self.complex_sweep_avx2(f, wr, wi, sweep)
            };
            return;
        }
        self.complex_sweep_with(f, wr, wi, sweep, caxpy);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn complex_sweep_avx2(
        &self,
        f: &BandFactors<c64>,
        wr: &mut [f64],
        wi: &mut [f64],
        sweep: Sweep,
    ) {
        self.complex_sweep_with(f, wr, wi, sweep, |y, b, x| caxpy_avx2(y, b, x));
    }

    /// [`real_sweep_with`](Self::real_sweep_with) of a complex solve, `kernel` the column
    /// update `y += b x` on the parts.
    #[inline(always)]
    fn complex_sweep_with(
        &self,
        f: &BandFactors<c64>,
        wr: &mut [f64],
        wi: &mut [f64],
        sweep: Sweep,
        kernel: impl Fn((&mut [f64], &mut [f64]), (&[f64], &[f64]), (f64, f64)),
    ) {
        let (cr, ci) = (&f.re, &f.im);
        match sweep {
            Sweep::Forward => {
                for j in 0..self.pivots {
                    let m = self.l_run[j];
                    let (hr, tr) = wr.split_at_mut(j + 1);
                    let (hi, ti) = wi.split_at_mut(j + 1);
                    let cols = self.l_start[j]..self.l_start[j] + m;
                    kernel(
                        (&mut tr[..m], &mut ti[..m]),
                        (&cr.l[cols.clone()], &ci.l[cols]),
                        (-hr[j], -hi[j]),
                    );
                }
            }
            Sweep::Backward => {
                for j in (0..self.n).rev() {
                    let m = self.u_run[j];
                    let (hr, tr) = wr.split_at_mut(j);
                    let (hi, ti) = wi.split_at_mut(j);
                    let (vr, vi) = (tr[0], ti[0]);
                    let (xr, xi) = if j < self.pivots {
                        (
                            vr * cr.inv[j] - vi * ci.inv[j],
                            vr * ci.inv[j] + vi * cr.inv[j],
                        )
                    } else {
                        (vr, vi)
                    };
                    (tr[0], ti[0]) = (xr, xi);
                    let cols = self.u_start[j]..self.u_start[j] + m;
                    kernel(
                        (&mut hr[j - m..], &mut hi[j - m..]),
                        (&cr.u[cols.clone()], &ci.u[cols]),
                        (-xr, -xi),
                    );
                }
            }
        }
    }
}

/// Reverse Cuthill–McKee ordering (`perm[new] = old`) of the symmetrised pattern: per
/// connected component, a breadth-first search from a pseudo-peripheral node (George & Liu's
/// level-structure search), neighbours taken in increasing degree; the whole order reversed.
fn reverse_cuthill_mckee(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Vec<usize> {
    let mut adj = vec![Vec::new(); n];
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            if r != c {
                adj[r].push(c);
                adj[c].push(r);
            }
        }
    }
    for a in &mut adj {
        a.sort_unstable();
        a.dedup();
    }
    let degree: Vec<usize> = adj.iter().map(Vec::len).collect();
    let mut order = Vec::with_capacity(n);
    let mut placed = vec![false; n];
    let mut levels = Vec::with_capacity(n);
    let mut seen = vec![usize::MAX; n];
    let mut stamp = 0;
    for first in 0..n {
        if placed[first] {
            continue;
        }
        // pseudo-peripheral start: repeat the BFS from the last level's least-degree node
        // while the level structure gets deeper
        let mut start = first;
        let mut depth = bfs_levels(start, &adj, &mut seen, &mut levels, stamp);
        loop {
            let last_level = &levels[levels.len() - depth.1..];
            let candidate = *last_level
                .iter()
                .min_by_key(|&&v| (degree[v], v))
                .unwrap_or(&start);
            stamp += 1;
            let next = bfs_levels(candidate, &adj, &mut seen, &mut levels, stamp);
            if next.0 <= depth.0 {
                break;
            }
            (start, depth) = (candidate, next);
        }
        stamp += 1;
        let begin = order.len();
        order.push(start);
        placed[start] = true;
        let mut head = begin;
        let mut buf = Vec::new();
        while head < order.len() {
            let v = order[head];
            head += 1;
            buf.clear();
            buf.extend(adj[v].iter().copied().filter(|&u| !placed[u]));
            buf.sort_unstable_by_key(|&u| (degree[u], u));
            for &u in &buf {
                placed[u] = true;
                order.push(u);
            }
        }
    }
    order.reverse();
    order
}

/// Breadth-first level structure from `root` (nodes in `levels`, marks in `seen` with
/// `stamp`): `(number of levels, size of the last level)`.
fn bfs_levels(
    root: usize,
    adj: &[Vec<usize>],
    seen: &mut [usize],
    levels: &mut Vec<usize>,
    stamp: usize,
) -> (usize, usize) {
    levels.clear();
    levels.push(root);
    seen[root] = stamp;
    let (mut begin, mut depth) = (0, 0);
    loop {
        let end = levels.len();
        depth += 1;
        for k in begin..end {
            for &u in &adj[levels[k]] {
                if seen[u] != stamp {
                    seen[u] = stamp;
                    levels.push(u);
                }
            }
        }
        if levels.len() == end {
            return (depth, end - begin);
        }
        begin = end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pseudo-random `n × n` matrix of half-bandwidth `b` in the node order `shuffle`,
    /// diagonally dominant, as compressed columns.
    fn banded(n: usize, b: usize, shuffle: &[usize]) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed % 2001) as f64 / 1000.0 - 1.0
        };
        let mut cols = vec![Vec::new(); n];
        for i in 0..n {
            for j in i.saturating_sub(b)..(i + b + 1).min(n) {
                let v = if i == j { 4.0 * b as f64 } else { next() };
                cols[shuffle[j]].push((shuffle[i], v));
            }
        }
        let (mut ptr, mut rows, mut vals) = (vec![0], Vec::new(), Vec::new());
        for mut col in cols {
            col.sort_by_key(|e| e.0);
            rows.extend(col.iter().map(|e| e.0));
            vals.extend(col.iter().map(|e| e.1));
            ptr.push(rows.len());
        }
        (ptr, rows, vals)
    }

    fn matvec<T: Entry>(ptr: &[usize], rows: &[usize], vals: &[T], x: &[T]) -> Vec<T> {
        let mut y = vec![T::real(0.0); x.len()];
        for (c, &xc) in x.iter().enumerate() {
            for k in ptr[c]..ptr[c + 1] {
                y[rows[k]] += vals[k] * xc;
            }
        }
        y
    }

    #[test]
    fn rcm_recovers_the_band_of_a_shuffled_band_matrix_and_the_lu_solves_it() {
        let (n, b) = (60, 5);
        // a deterministic shuffle of the node numbers: the natural order is not banded
        let shuffle: Vec<usize> = (0..n).map(|i| (i * 37 + 11) % n).collect();
        let (ptr, rows, vals) = banded(n, b, &shuffle);
        let band = Band::new(n, &ptr, &rows).expect("narrow band");
        let (p, q) = band.bandwidths();
        assert!(p <= b && q <= b, "RCM half-bandwidths {p}, {q} > {b}");
        let mut work = vec![0.0; n];
        let mut f = BandFactors::default();
        band.factor(&vals, &mut f, None)
            .expect("dominant diagonal: no pivoting needed");
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let mut rhs = matvec(&ptr, &rows, &vals, &x);
        band.solve_real(&mut f, &mut rhs, &mut work, None);
        let err = rhs
            .iter()
            .zip(&x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-13, "{err}");
        // complex values on the same pattern
        let cv: Vec<c64> = vals
            .iter()
            .enumerate()
            .map(|(k, &v)| c64::new(v, 0.5 * (k as f64).cos()))
            .collect();
        let mut fc = BandFactors::default();
        band.factor(&cv, &mut fc, None).expect("complex factor");
        let xc: Vec<c64> = x.iter().map(|&v| c64::new(v, 1.0 - v)).collect();
        let mut rhs = matvec(&ptr, &rows, &cv, &xc);
        let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
        band.solve_complex(&mut fc, &mut rhs, (&mut wr, &mut wi), None);
        let err = rhs
            .iter()
            .zip(&xc)
            .map(|(a, b)| (*a - *b).abs1())
            .fold(0.0, f64::max);
        assert!(err < 1e-13, "{err}");
        // the solve on the parts apart gives the same bits
        let mut rhs = matvec(&ptr, &rows, &cv, &xc);
        let (mut re, mut im): (Vec<f64>, Vec<f64>) = rhs.iter().map(|v| (v.re, v.im)).unzip();
        band.solve_complex(&mut fc, &mut rhs, (&mut wr, &mut wi), None);
        let mut work = (vec![0.0; n], vec![0.0; n]);
        band.solve_complex_parts(&mut fc, (&mut re, &mut im), &mut work, None);
        assert!(rhs
            .iter()
            .zip(re.iter().zip(&im))
            .all(|(c, (r, i))| c.re == *r && c.im == *i));
    }

    #[test]
    fn a_long_band_is_split_and_solved_alike_on_one_thread_and_two() {
        let (n, b) = (split::SPLIT_MIN + 905, 7);
        let shuffle: Vec<usize> = (0..n).map(|i| (i * 37 + 11) % n).collect();
        let (ptr, rows, vals) = banded(n, b, &shuffle);
        let band = Band::new(n, &ptr, &rows).expect("narrow band");
        let split = band.split.as_deref().expect("a band this long is split");
        assert!(
            split.w <= b,
            "separator of {} rows, half-bandwidth {b}",
            split.w
        );
        assert!(
            split.m.abs_diff(n - split.m - split.w) <= b,
            "unbalanced halves"
        );
        let mut helper = crate::worker::Helper::new("band test");
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let cv: Vec<c64> = vals
            .iter()
            .enumerate()
            .map(|(k, &v)| c64::new(v, 0.5 * (k as f64).cos()))
            .collect();
        let xc: Vec<c64> = x.iter().map(|&v| c64::new(v, 1.0 - v)).collect();
        let mut results = Vec::new();
        for threads in [1, 2, 1] {
            let mut h = if threads == 2 { helper.as_mut() } else { None };
            let mut f = BandFactors::default();
            band.factor(&vals, &mut f, h.as_deref_mut())
                .expect("real factor");
            let mut rhs = matvec(&ptr, &rows, &vals, &x);
            band.solve_real(&mut f, &mut rhs, &mut vec![0.0; n], h.as_deref_mut());
            let err = rhs
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-13, "real: {err}");
            let mut fc = BandFactors::default();
            band.factor(&cv, &mut fc, h.as_deref_mut())
                .expect("complex factor");
            let rc = matvec(&ptr, &rows, &cv, &xc);
            let (mut re, mut im): (Vec<f64>, Vec<f64>) = rc.iter().map(|v| (v.re, v.im)).unzip();
            let mut work = (vec![0.0; n], vec![0.0; n]);
            band.solve_complex_parts(&mut fc, (&mut re, &mut im), &mut work, h.as_deref_mut());
            let err = re
                .iter()
                .zip(&im)
                .zip(&xc)
                .map(|((r, i), v)| (r - v.re).abs() + (i - v.im).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-13, "complex: {err}");
            let mut rc = rc;
            let (mut wr, mut wi) = (vec![0.0; n], vec![0.0; n]);
            band.solve_complex(&mut fc, &mut rc, (&mut wr, &mut wi), h);
            assert!(rc
                .iter()
                .zip(re.iter().zip(&im))
                .all(|(c, (r, i))| c.re == *r && c.im == *i));
            results.push((rhs, re, im));
        }
        assert!(
            results.windows(2).all(|w| w[0] == w[1]),
            "the threads change the bits"
        );
    }

    #[test]
    fn a_long_band_of_two_uncoupled_blocks_is_split_and_solved() {
        // two bands side by side (two beams without a joint): no row couples across the
        // middle, the separator is one row of one block
        let (half, b) = (split::SPLIT_MIN / 2 + 300, 3);
        let identity: Vec<usize> = (0..half).collect();
        let (p1, r1, v1) = banded(half, b, &identity);
        let (mut ptr, mut rows, mut vals) = (p1.clone(), r1.clone(), v1.clone());
        let scale = 1.5;
        for c in 0..half {
            for k in p1[c]..p1[c + 1] {
                rows.push(r1[k] + half);
                vals.push(scale * v1[k]);
            }
            ptr.push(rows.len());
        }
        let n = 2 * half;
        let band = Band::new(n, &ptr, &rows).expect("narrow band");
        let split = band.split.as_deref().expect("split");
        assert_eq!(split.w, 1, "a separator of one row");
        let mut f = BandFactors::default();
        band.factor(&vals, &mut f, None).expect("factor");
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos()).collect();
        let mut rhs = matvec(&ptr, &rows, &vals, &x);
        band.solve_real(&mut f, &mut rhs, &mut vec![0.0; n], None);
        let err = rhs
            .iter()
            .zip(&x)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-13, "{err}");
    }

    #[test]
    fn a_matrix_that_needs_pivoting_is_reported_not_factored() {
        // [[0, 1], [1, 0]]: the first pivot is zero
        let (ptr, rows, vals) = (vec![0, 2, 4], vec![0, 1, 0, 1], vec![0.0, 1.0, 1.0, 0.0]);
        let band = Band::new(2, &ptr, &rows).expect("band");
        let mut f = BandFactors::default();
        assert!(band.factor(&vals, &mut f, None).is_err());
        // a pivot that cancels to round-off during the elimination
        let vals = [1.0, 1.0, 1.0, 1.0 + 1e-15];
        assert!(band.factor(&vals, &mut f, None).is_err());
    }

    #[test]
    fn a_wide_pattern_is_left_to_the_sparse_lu() {
        let n = 2 * MAX_HALF_BANDWIDTH + 10;
        // dense first row and column (an arrow): RCM cannot narrow it below n/2
        let mut ptr = vec![0];
        let mut rows = Vec::new();
        for c in 0..n {
            if c == 0 {
                rows.extend(0..n);
            } else {
                rows.extend([0, c]);
            }
            ptr.push(rows.len());
        }
        assert!(Band::new(n, &ptr, &rows).is_none());
    }
}
