//! Envelope (skyline) Cholesky factorization A = L Lᵀ of a symmetric positive definite
//! matrix, for the warping matrix of small sections (Jennings 1966, "A compact storage
//! scheme for the solution of symmetric linear simultaneous equations", Comput. J. 9,
//! 281–285; George & Liu 1981, "Computer solution of large sparse positive definite
//! systems", ch. 4).
//!
//! Column j of L keeps the rows from the diagonal to l_j, the last row of A's columns 0..=j
//! (non-decreasing in j): fill stays inside that envelope. Column by column, right-looking,
//!   L_jj = √A_jj,  L_ij = A_ij / L_jj,  A_ik −= L_ij L_kj  (j < k ≤ i ≤ l_j),
//! the update of column k a contiguous multiply-add of column j's rows k..=l_j, with no
//! dependence between columns k. The columns are taken four at a time (a panel), so that
//! each later column is loaded and stored once for four updates (see
//! [`SkylineCholesky::factor`]). A mesh ordered along its longer side has a narrow
//! envelope; there this costs Σ (l_j − j)²/2 multiply-adds with no symbolic analysis and no
//! per-block overhead, less than a supernodal factorization of a few thousand unknowns
//! needs.

pub use super::sweep::Rhs;
use super::sweep::{self, Sweeps};

/// Columns per panel of the blocked factorization.
const PANEL: usize = 4;

/// The factor L of an envelope matrix, column by column.
pub struct SkylineCholesky {
    /// Last row of column j.
    last: Vec<usize>,
    /// Column j's entries (rows `j..=last[j]`) are `values[start[j]..start[j + 1]]`.
    start: Vec<usize>,
    values: Vec<f64>,
}

/// The matrix is not positive definite: the pivot of this column is not positive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NotPositiveDefinite {
    /// The column.
    pub column: usize,
}

impl SkylineCholesky {
    /// The envelope of a matrix whose column j has its last non-zero (below the diagonal)
    /// in row `last_entry[j]` (`≥ j`): the running maximum, which the fill reaches.
    pub fn envelope(mut last_entry: Vec<usize>) -> Vec<usize> {
        for j in 1..last_entry.len() {
            last_entry[j] = last_entry[j].max(last_entry[j - 1]);
        }
        last_entry
    }

    /// The number of multiply-adds of the factorization of the envelope `last`.
    pub fn factor_flops(last: &[usize]) -> f64 {
        last.iter()
            .enumerate()
            .map(|(j, &l)| 0.5 * ((l - j) as f64).powi(2))
            .sum()
    }

    /// A zero matrix of the envelope `last` (from [`SkylineCholesky::envelope`]).
    pub fn zeros(last: Vec<usize>) -> Self {
        let mut start = Vec::with_capacity(last.len() + 1);
        start.push(0);
        for (j, &l) in last.iter().enumerate() {
            start.push(start[j] + l + 1 - j);
        }
        // zeros written, not calloc'ed: the assembly's first `+=` on a calloc'ed page reads
        // the shared zero page and then copies it (two faults a page instead of one)
        let mut values = Vec::with_capacity(start[last.len()]);
        values.resize(start[last.len()], 0.0);
        SkylineCholesky {
            last,
            start,
            values,
        }
    }

    /// Adds `v` to A_ij (i ≥ j, inside the envelope).
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(j <= i && i <= self.last[j]);
        self.values[self.start[j] + i - j] += v;
    }

    /// Overwrites A with its factor L, by panels of four columns (right-looking,
    /// blocked): the panel's columns are finished among themselves, copied into a dense,
    /// zero-padded buffer of the rows below the panel, and every later column k that they
    /// reach takes their four updates in one pass,
    /// A_ik −= (L_ij L_kj + L_i(j+1) L_k(j+1)) + (L_i(j+2) L_k(j+2) + L_i(j+3) L_k(j+3)),
    /// loading and storing A_ik once for four multiply-adds (the padding stands for the
    /// entries outside a column's envelope, which are zero). AVX2 where the processor has
    /// it (the same operations in the same order: the same factor bit for bit).
    pub fn factor(&mut self) -> Result<(), NotPositiveDefinite> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked on the line above).
            #[allow(unsafe_code)]
            return unsafe { self.factor_avx2() };
        }
        self.factor_panels()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn factor_avx2(&mut self) -> Result<(), NotPositiveDefinite> {
        self.factor_panels_with(|a, p, h, o, f| panel_update_avx2(a, p, h, o, f))
    }

    fn factor_panels(&mut self) -> Result<(), NotPositiveDefinite> {
        self.factor_panels_with(panel_update)
    }

    /// The blocked factorization with the update kernel `update` ([`panel_update`]).
    #[inline(always)]
    fn factor_panels_with(
        &mut self,
        update: impl Fn(&mut [f64], &[f64], usize, usize, [f64; PANEL]),
    ) -> Result<(), NotPositiveDefinite> {
        let n = self.last.len();
        let mut panel: Vec<f64> = Vec::new();
        let mut j = 0;
        while j < n {
            let end = (j + PANEL).min(n);
            // the panel's columns among themselves: finish c, then update the later ones
            for c in j..end {
                let (done, rest) = self.values.split_at_mut(self.start[c + 1]);
                let col_c = &mut done[self.start[c]..];
                finish_column(col_c, c)?;
                for c2 in c + 1..end.min(self.last[c] + 1) {
                    let f = col_c[c2 - c];
                    let col_c2 = &mut rest[self.start[c2] - self.start[c + 1]..];
                    for (a, &l) in col_c2.iter_mut().zip(&col_c[c2 - c..]) {
                        *a -= f * l;
                    }
                }
            }
            let top = self.last[end - 1];
            if top < end {
                j = end;
                continue;
            }
            // rows end..=top of the panel's columns, zero-padded, column by column
            let height = top + 1 - end;
            panel.clear();
            panel.resize(PANEL * height, 0.0);
            for (c, dense) in (j..end).zip(panel.chunks_exact_mut(height)) {
                if self.last[c] >= end {
                    let col = &self.values[self.start[c] + end - c..self.start[c + 1]];
                    dense[..col.len()].copy_from_slice(col);
                }
            }
            for k in end..=top {
                let off = k - end;
                let f = std::array::from_fn(|c| panel[c * height + off]);
                let col_k = &mut self.values[self.start[k]..self.start[k] + height - off];
                update(col_k, &panel, height, off, f);
            }
            j = end;
        }
        Ok(())
    }

    /// Solves L Lᵀ X = B in place, four right-hand sides at a time (`x[i]` is row i). AVX2
    /// where the processor has it (the same operations: the same result bit for bit).
    pub fn solve_in_place(&self, x: &mut [Rhs]) {
        sweep::solve(self, x);
    }

    /// Column j of L (rows `j..=last[j]`).
    fn column(&self, j: usize) -> &[f64] {
        &self.values[self.start[j]..self.start[j + 1]]
    }
}

impl Sweeps for SkylineCholesky {
    /// The two sweeps over the envelope's columns.
    #[inline(always)]
    fn sweeps_with(
        &self,
        x: &mut [Rhs],
        sub: impl Fn(&mut [Rhs], &[f64], &Rhs) + Sync,
        dot: impl Fn(&[f64], &[Rhs]) -> Rhs + Sync,
    ) {
        let n = self.last.len();
        debug_assert_eq!(x.len(), n);
        // L y = b, by columns: y_j /= L_jj, then y_i −= L_ij y_j below
        for j in 0..n {
            let col = self.column(j);
            let (head, below) = x[j..].split_at_mut(1);
            let yj = &mut head[0];
            for v in yj.iter_mut() {
                *v /= col[0];
            }
            sub(&mut below[..col.len() - 1], &col[1..], yj);
        }
        // Lᵀ x = y, by columns: x_j = (y_j − Σ_{i>j} L_ij x_i) / L_jj
        for j in (0..n).rev() {
            let col = self.column(j);
            let (head, below) = x[j..].split_at_mut(1);
            let sum = dot(&col[1..], &below[..col.len() - 1]);
            for c in 0..4 {
                head[0][c] = (head[0][c] - sum[c]) / col[0];
            }
        }
    }
}

/// Finishes column j of the factor once all updates from earlier columns are in:
/// L_jj = √A_jj and L_ij = A_ij / L_jj below it.
fn finish_column(col: &mut [f64], j: usize) -> Result<(), NotPositiveDefinite> {
    let d = col[0];
    if d.is_nan() || d <= 0.0 {
        return Err(NotPositiveDefinite { column: j });
    }
    let d = d.sqrt();
    col[0] = d;
    let inv = 1.0 / d;
    for v in &mut col[1..] {
        *v *= inv;
    }
    Ok(())
}

/// A later column's update by a panel of four: `a_r −= (f0 p0 + f1 p1) + (f2 p2 + f3 p3)` at
/// the panel rows `off + r` (`panel` holds the four columns, `height` rows each; `f` are
/// their entries in the column's diagonal row).
#[inline(always)]
fn panel_update(a: &mut [f64], panel: &[f64], height: usize, off: usize, f: [f64; PANEL]) {
    let p = |c: usize| &panel[c * height + off..(c + 1) * height];
    let cols = p(0).iter().zip(p(1)).zip(p(2)).zip(p(3));
    for (a, (((&x0, &x1), &x2), &x3)) in a.iter_mut().zip(cols) {
        *a -= (f[0] * x0 + f[1] * x1) + (f[2] * x2 + f[3] * x3);
    }
}

/// [`panel_update`] by AVX2, four rows a vector (the same operations, the same results).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn panel_update_avx2(a: &mut [f64], panel: &[f64], height: usize, off: usize, f: [f64; PANEL]) {
    use std::arch::x86_64::*;
    let n = a.len();
    assert!(off + n <= height && PANEL * height <= panel.len());
    // SAFETY: rows r < n of the panel's columns, c height + off + r < PANEL height, lie
    // within `panel` (asserted above), rows r < n within `a`; unaligned loads and stores.
    #[allow(unsafe_code)]
    unsafe {
        let q = panel.as_ptr().add(off);
        let q = [q, q.add(height), q.add(2 * height), q.add(3 * height)];
        let pa = a.as_mut_ptr();
        let body = n - n % 4;
        let v = f.map(|x| _mm256_set1_pd(x));
        let mut k = 0;
        while k < body {
            let t01 = _mm256_add_pd(
                _mm256_mul_pd(v[0], _mm256_loadu_pd(q[0].add(k))),
                _mm256_mul_pd(v[1], _mm256_loadu_pd(q[1].add(k))),
            );
            let t23 = _mm256_add_pd(
                _mm256_mul_pd(v[2], _mm256_loadu_pd(q[2].add(k))),
                _mm256_mul_pd(v[3], _mm256_loadu_pd(q[3].add(k))),
            );
            let r = _mm256_sub_pd(_mm256_loadu_pd(pa.add(k)), _mm256_add_pd(t01, t23));
            _mm256_storeu_pd(pa.add(k), r);
            k += 4;
        }
        // the last one to three rows (a masked store is slow on some processors)
        while k < n {
            let t01 = f[0] * *q[0].add(k) + f[1] * *q[1].add(k);
            let t23 = f[2] * *q[2].add(k) + f[3] * *q[3].add(k);
            *pa.add(k) -= t01 + t23;
            k += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A diagonally dominant (so positive definite) symmetric matrix whose columns reach
    /// one to three rows below the diagonal (fewer at the end).
    fn ragged(n: usize) -> Vec<Vec<f64>> {
        let entry = |i: usize, j: usize| {
            let (hi, lo) = (i.max(j), i.min(j));
            if hi == lo {
                4.0 + lo as f64
            } else if hi < lo + 2 + lo % 3 {
                1.0 / (1.0 + (hi + 2 * lo) as f64)
            } else {
                0.0
            }
        };
        (0..n)
            .map(|i| (0..n).map(|j| entry(i, j)).collect())
            .collect()
    }

    #[test]
    fn factor_and_solve_reproduce_the_right_hand_sides() {
        let n = 23;
        let a = ragged(n);
        let last_entry = (0..n)
            .map(|j| (j..n).filter(|&i| a[i][j] != 0.0).max().unwrap_or(j))
            .collect();
        let mut l = SkylineCholesky::zeros(SkylineCholesky::envelope(last_entry));
        for (i, row) in a.iter().enumerate() {
            for (j, &v) in row.iter().enumerate().take(i + 1) {
                if v != 0.0 {
                    l.add(i, j, v);
                }
            }
        }
        l.factor().expect("positive definite");
        // B = A X for a known X; the solve must return X to round-off
        let x: Vec<Rhs> = (0..n)
            .map(|i| std::array::from_fn(|c| i as f64 + 1.0 - 0.5 * c as f64))
            .collect();
        let mut b = vec![[0.0; 4]; n];
        for i in 0..n {
            for j in 0..n {
                for c in 0..4 {
                    b[i][c] += a[i][j] * x[j][c];
                }
            }
        }
        l.solve_in_place(&mut b);
        for (got, want) in b.iter().flatten().zip(x.iter().flatten()) {
            assert!(
                (got - want).abs() < 1e-13 * want.abs().max(1.0),
                "{got} vs {want}"
            );
        }
    }

    /// A symmetric, diagonally dominant matrix filling the envelope of `last_entry`, as dense
    /// rows, and its envelope factor storage (unfactored).
    fn filled(last_entry: Vec<usize>) -> (Vec<Vec<f64>>, SkylineCholesky) {
        let last = SkylineCholesky::envelope(last_entry);
        let n = last.len();
        // a_ij = a_ji = 1/(1 + i + 3j) for j < i ≤ l_j, the diagonal dominating its row
        let mut a: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        let (hi, lo) = (i.max(j), i.min(j));
                        if hi != lo && hi <= last[lo] {
                            1.0 / (1.0 + (hi + 3 * lo) as f64)
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect();
        for (i, row) in a.iter_mut().enumerate() {
            row[i] = 1.0 + row.iter().sum::<f64>();
        }
        let mut l = SkylineCholesky::zeros(last.clone());
        for (j, &lj) in last.iter().enumerate() {
            for (i, row) in a.iter().enumerate().take(lj + 1).skip(j) {
                l.add(i, j, row[j]);
            }
        }
        (a, l)
    }

    #[test]
    fn panels_factor_every_envelope_shape_and_size() {
        // sizes around the panel width (4), envelopes from diagonal to dense, a block split
        // in the middle (a panel that reaches no later column) and a wide band (the panel's
        // rows reach several panels ahead): L Lᵀ = A and the solve to round-off
        for n in [1, 2, 3, 4, 5, 7, 8, 9, 13, 16, 17] {
            let shapes: [(&str, Vec<usize>); 5] = [
                ("diagonal", (0..n).collect()),
                ("tridiagonal", (0..n).map(|j| (j + 1).min(n - 1)).collect()),
                ("dense", vec![n - 1; n]),
                (
                    "split",
                    (0..n)
                        .map(|j| if j < 8 { 7.min(n - 1) } else { n - 1 })
                        .collect(),
                ),
                ("band 6", (0..n).map(|j| (j + 6).min(n - 1)).collect()),
            ];
            for (name, shape) in shapes {
                let (a, mut l) = filled(shape);
                l.factor().expect("positive definite");
                let scale = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
                let entry = |i: usize, j: usize| {
                    let col = l.column(j);
                    if i >= j && i - j < col.len() {
                        col[i - j]
                    } else {
                        0.0
                    }
                };
                for (i, row) in a.iter().enumerate() {
                    for (k, &aik) in row.iter().enumerate().take(i + 1) {
                        let llt: f64 = (0..=k).map(|j| entry(i, j) * entry(k, j)).sum();
                        assert!(
                            (llt - aik).abs() < 1e-13 * scale,
                            "n = {n}, {name}: (L Lᵀ)[{i}][{k}] = {llt} vs {aik}"
                        );
                    }
                }
                let x: Vec<Rhs> = (0..n)
                    .map(|i| std::array::from_fn(|c| 1.0 + i as f64 - 0.25 * c as f64))
                    .collect();
                let mut b: Vec<Rhs> = (0..n)
                    .map(|i| std::array::from_fn(|c| (0..n).map(|j| a[i][j] * x[j][c]).sum()))
                    .collect();
                l.solve_in_place(&mut b);
                for (got, want) in b.iter().flatten().zip(x.iter().flatten()) {
                    assert!(
                        (got - want).abs() < 1e-12 * want.abs().max(1.0),
                        "n = {n}, {name}"
                    );
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    #[allow(unsafe_code)]
    fn the_avx2_paths_give_the_portable_results_bit_for_bit() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let shape: Vec<usize> = (0..37).map(|j| (j + 9).min(36)).collect();
        let ((_, mut portable), (_, mut avx2)) = (filled(shape.clone()), filled(shape));
        portable.factor_panels().expect("positive definite");
        // SAFETY: the processor supports AVX2 (checked above).
        unsafe { avx2.factor_avx2() }.expect("positive definite");
        let bits = |l: &SkylineCholesky| l.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&portable), bits(&avx2));
        let rhs: Vec<Rhs> = (0..37)
            .map(|i| std::array::from_fn(|c| (i * 4 + c) as f64))
            .collect();
        let (mut x1, mut x2) = (rhs.clone(), rhs);
        sweep::solve_portable(&portable, &mut x1);
        // SAFETY: as above.
        unsafe { sweep::solve_avx2(&portable, &mut x2) };
        let flat = |x: &[Rhs]| x.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(flat(&x1), flat(&x2));
    }

    #[test]
    fn an_indefinite_matrix_names_its_column() {
        // [[1, 2], [2, 1]]: the second pivot is 1 − 4 < 0
        let mut l = SkylineCholesky::zeros(vec![1, 1]);
        l.add(0, 0, 1.0);
        l.add(1, 0, 2.0);
        l.add(1, 1, 1.0);
        assert_eq!(l.factor(), Err(NotPositiveDefinite { column: 1 }));
    }

    #[test]
    fn the_envelope_is_the_running_maximum_and_its_flops() {
        // a column reaching row 3 makes the next ones reach it too
        let last = SkylineCholesky::envelope(vec![3, 1, 2, 3, 4]);
        assert_eq!(last, vec![3, 3, 3, 3, 4]);
        // (3² + 2² + 1² + 0 + 0) / 2
        assert_eq!(SkylineCholesky::factor_flops(&last), 7.0);
    }
}
