//! The vector kernels of the linear algebra: `y += b x` on a contiguous run, real or complex
//! (the parts apart), portable and by AVX2. Element-wise operations without fused
//! multiply-adds: the AVX2 code gives the portable code's results bit for bit, so the
//! products and solves (the Schur blocks' products of [`super::linsys`], the triangular
//! sweeps of [`super::band`], which subtract as `y += b (−x)`: negation is exact) replay the
//! same numbers on any x86-64 processor.

/// `y += b x`.
#[inline(always)]
pub(super) fn axpy(y: &mut [f64], b: &[f64], x: f64) {
    for (yi, &bi) in y.iter_mut().zip(b) {
        *yi += bi * x;
    }
}

/// [`axpy`] by AVX2, four rows at a time (the same operations, the same results).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn axpy_avx2(y: &mut [f64], b: &[f64], x: f64) {
    use std::arch::x86_64::*;
    let n = y.len().min(b.len());
    let body = n - n % 4;
    // SAFETY: every k < body is a multiple of 4 with k + 4 ≤ n, within both slices;
    // unaligned loads and stores.
    #[allow(unsafe_code)]
    unsafe {
        let vx = _mm256_set1_pd(x);
        let (pb, py) = (b.as_ptr(), y.as_mut_ptr());
        let mut k = 0;
        while k < body {
            let a = _mm256_add_pd(
                _mm256_loadu_pd(py.add(k)),
                _mm256_mul_pd(_mm256_loadu_pd(pb.add(k)), vx),
            );
            _mm256_storeu_pd(py.add(k), a);
            k += 4;
        }
    }
    axpy(&mut y[body..n], &b[body..n], x);
}

/// `(yr + i yi) += (br + i bi)(xr + i xi)` with the arithmetic of `c64`.
#[inline(always)]
pub(super) fn caxpy(
    (yr, yi): (&mut [f64], &mut [f64]),
    (br, bi): (&[f64], &[f64]),
    (xr, xi): (f64, f64),
) {
    for (((a, b), &vr), &vi) in yr.iter_mut().zip(yi.iter_mut()).zip(br).zip(bi) {
        *a += vr * xr - vi * xi;
        *b += vr * xi + vi * xr;
    }
}

/// [`caxpy`] by AVX2, four rows at a time (the same operations, the same results).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(super) fn caxpy_avx2(y: (&mut [f64], &mut [f64]), b: (&[f64], &[f64]), x: (f64, f64)) {
    use std::arch::x86_64::*;
    let ((yr, yi), (br, bi), (xr, xi)) = (y, b, x);
    let n = yr.len().min(yi.len()).min(br.len()).min(bi.len());
    let body = n - n % 4;
    // SAFETY: every k < body is a multiple of 4 with k + 4 ≤ n, within every slice;
    // unaligned loads and stores.
    #[allow(unsafe_code)]
    unsafe {
        let (vxr, vxi) = (_mm256_set1_pd(xr), _mm256_set1_pd(xi));
        let (pr, pi) = (br.as_ptr(), bi.as_ptr());
        let (qr, qi) = (yr.as_mut_ptr(), yi.as_mut_ptr());
        let mut k = 0;
        while k < body {
            let r = _mm256_loadu_pd(pr.add(k));
            let i = _mm256_loadu_pd(pi.add(k));
            let re = _mm256_sub_pd(_mm256_mul_pd(r, vxr), _mm256_mul_pd(i, vxi));
            let im = _mm256_add_pd(_mm256_mul_pd(r, vxi), _mm256_mul_pd(i, vxr));
            _mm256_storeu_pd(qr.add(k), _mm256_add_pd(_mm256_loadu_pd(qr.add(k)), re));
            _mm256_storeu_pd(qi.add(k), _mm256_add_pd(_mm256_loadu_pd(qi.add(k)), im));
            k += 4;
        }
    }
    caxpy(
        (&mut yr[body..n], &mut yi[body..n]),
        (&br[body..n], &bi[body..n]),
        (xr, xi),
    );
}
