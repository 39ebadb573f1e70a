//! The column kernels of the triangular sweeps of a Cholesky factor L with four right-hand
//! sides a row: the forward sweep's `y_i −= L_ij y_j` down a column and the backward sweep's
//! `Σ_i L_ij x_i` (L y = b, then Lᵀ x = y; George & Liu 1981, "Computer solution of large
//! sparse positive definite systems", §2.3), shared by the envelope factor
//! ([`super::skyline`]) and the supernodal one ([`super::supernodal`]).

/// Right-hand sides are solved four at a time (the warping solves have four columns).
pub type Rhs = [f64; 4];

/// A Cholesky factor whose two sweeps, L y = b then Lᵀ x = y, are written over the column
/// kernels `sub` ([`sub_scaled`]) and `dot` ([`dot2`]).
pub(super) trait Sweeps {
    /// The two sweeps in place (`x[i]` is row i), with the kernels given.
    fn sweeps_with(
        &self,
        x: &mut [Rhs],
        sub: impl Fn(&mut [Rhs], &[f64], &Rhs) + Sync,
        dot: impl Fn(&[f64], &[Rhs]) -> Rhs + Sync,
    );
}

/// Solves L Lᵀ X = B in place by `factor`'s sweeps, with the AVX2 kernels where the
/// processor has them (the same operations: the same result bit for bit).
pub(super) fn solve(factor: &impl Sweeps, x: &mut [Rhs]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2 (checked on the line above).
        #[allow(unsafe_code)]
        unsafe {
            solve_avx2(factor, x)
        };
        return;
    }
    solve_portable(factor, x);
}

/// [`solve`] with the portable kernels.
pub(super) fn solve_portable(factor: &impl Sweeps, x: &mut [Rhs]) {
    factor.sweeps_with(x, sub_scaled, dot2);
}

/// [`solve`] with the AVX2 kernels.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) fn solve_avx2(factor: &impl Sweeps, x: &mut [Rhs]) {
    factor.sweeps_with(
        x,
        |y, l, yj| sub_scaled_avx2(y, l, yj),
        |l, x| dot2_avx2(l, x),
    );
}

/// `y_i −= l_i y_j` for the rows `below` of a column `l` (the forward sweep's update).
#[inline(always)]
pub(super) fn sub_scaled(below: &mut [Rhs], l: &[f64], yj: &Rhs) {
    for (yi, &li) in below.iter_mut().zip(l) {
        for c in 0..4 {
            yi[c] -= li * yj[c];
        }
    }
}

/// [`sub_scaled`] by AVX2, the four right-hand sides of a row a vector (the same operations,
/// the same results).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn sub_scaled_avx2(below: &mut [Rhs], l: &[f64], yj: &Rhs) {
    use std::arch::x86_64::*;
    let n = below.len().min(l.len());
    // SAFETY: every k < n is within both slices; a row is four contiguous f64 (one
    // unaligned vector).
    #[allow(unsafe_code)]
    unsafe {
        let vy = _mm256_loadu_pd(yj.as_ptr());
        let (pl, py) = (l.as_ptr(), below.as_mut_ptr());
        for k in 0..n {
            let row = (*py.add(k)).as_mut_ptr();
            let t = _mm256_mul_pd(_mm256_set1_pd(*pl.add(k)), vy);
            _mm256_storeu_pd(row, _mm256_sub_pd(_mm256_loadu_pd(row), t));
        }
    }
}

/// `Σ_i l_i x_i` over the rows `below` of a column `l` (the backward sweep's sum), in two
/// interleaved partial sums (even and odd rows), added at the end.
#[inline(always)]
pub(super) fn dot2(l: &[f64], below: &[Rhs]) -> Rhs {
    let mut acc = [[0.0; 4]; 2];
    let (pairs, rows) = (l.chunks_exact(2), below.chunks_exact(2));
    let (lrest, xrest) = (pairs.remainder(), rows.remainder());
    for (l, xi) in pairs.zip(rows) {
        for c in 0..4 {
            acc[0][c] += l[0] * xi[0][c];
            acc[1][c] += l[1] * xi[1][c];
        }
    }
    for (&l, xi) in lrest.iter().zip(xrest) {
        for c in 0..4 {
            acc[0][c] += l * xi[c];
        }
    }
    std::array::from_fn(|c| acc[0][c] + acc[1][c])
}

/// [`dot2`] by AVX2, the four right-hand sides of a row a vector (the same operations, the
/// same results).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn dot2_avx2(l: &[f64], below: &[Rhs]) -> Rhs {
    use std::arch::x86_64::*;
    let n = below.len().min(l.len());
    let pairs = n / 2;
    let mut out = [0.0; 4];
    // SAFETY: every row index < n is within both slices; a row is four contiguous f64.
    #[allow(unsafe_code)]
    unsafe {
        let (pl, px) = (l.as_ptr(), below.as_ptr());
        let (mut a0, mut a1) = (_mm256_setzero_pd(), _mm256_setzero_pd());
        for k in 0..pairs {
            let (r0, r1) = (2 * k, 2 * k + 1);
            let x0 = _mm256_loadu_pd((*px.add(r0)).as_ptr());
            let x1 = _mm256_loadu_pd((*px.add(r1)).as_ptr());
            a0 = _mm256_add_pd(a0, _mm256_mul_pd(_mm256_set1_pd(*pl.add(r0)), x0));
            a1 = _mm256_add_pd(a1, _mm256_mul_pd(_mm256_set1_pd(*pl.add(r1)), x1));
        }
        if n % 2 == 1 {
            let r = n - 1;
            let x0 = _mm256_loadu_pd((*px.add(r)).as_ptr());
            a0 = _mm256_add_pd(a0, _mm256_mul_pd(_mm256_set1_pd(*pl.add(r)), x0));
        }
        _mm256_storeu_pd(out.as_mut_ptr(), _mm256_add_pd(a0, a1));
    }
    out
}
