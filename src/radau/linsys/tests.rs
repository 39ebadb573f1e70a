//! Tests of the Newton matrices.
use super::*;
use faer::sparse::Triplet;
use nalgebra::{DMatrix, DVector};

/// A second-order system's `J` and `M` (`n = 2h`): `∂g_q/∂w = −I·scale`, `∂g_q/∂ẇ = 0`,
/// the other blocks sparse with deterministic pseudo-random entries.
fn system(h: usize, scale: f64) -> (SparseColMat<usize, f64>, SparseColMat<usize, f64>) {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % 2001) as f64 / 1000.0 - 1.0
    };
    let (mut j, mut m) = (Vec::new(), Vec::new());
    for i in 0..h {
        j.push(Triplet::new(i, h + i, -scale));
        m.push(Triplet::new(i, i, 1.0 + 0.1 * next()));
        m.push(Triplet::new(h + i, h + i, 2.0 + 0.1 * next()));
        for d in [0usize, 1, 2] {
            if i + d < h {
                j.push(Triplet::new(i, i + d, 0.2 * next()));
                j.push(Triplet::new(h + i, i + d, 3.0 * next()));
                j.push(Triplet::new(h + i + d, i, 3.0 * next()));
                j.push(Triplet::new(h + i, h + i + d, next()));
                m.push(Triplet::new(h + i, i + d, 0.1 * next()));
                m.push(Triplet::new(h + i + d, h + i, 0.3 * next()));
            }
        }
    }
    let n = 2 * h;
    (
        SparseColMat::try_new_from_triplets(n, n, &j).expect("J"),
        SparseColMat::try_new_from_triplets(n, n, &m).expect("M"),
    )
}

fn dense(a: &SparseColMat<usize, f64>) -> DMatrix<f64> {
    let mut d = DMatrix::zeros(a.nrows(), a.ncols());
    let s = a.symbolic();
    for c in 0..a.ncols() {
        for p in s.col_range(c) {
            d[(s.row_idx()[p], c)] += a.val()[p];
        }
    }
    d
}

/// Max |(λ M + μ J) x − b| over real solves and |(λ M + J)(x + i y) − (b + i b')| over
/// complex ones, relative to |b|.
fn residuals(
    lin: &mut NewtonMatrices,
    j: &SparseColMat<usize, f64>,
    m: &SparseColMat<usize, f64>,
) -> f64 {
    let n = j.nrows();
    let (jd, md) = (dense(j), dense(m));
    let b = DVector::from_fn(n, |i, _| (i as f64 * 0.7).sin() + 0.3);
    let b2 = DVector::from_fn(n, |i, _| (i as f64 * 1.3).cos());
    let mut worst = 0.0f64;
    for (lambda, mu) in [(2.3, 1.0), (0.7, 0.0)] {
        lin.factor_real(RealSlot::Newton, lambda, mu, j, m)
            .expect("real LU");
        let mut x = b.as_slice().to_vec();
        lin.solve_real(RealSlot::Newton, &mut x).expect("solve");
        let r = (&md * lambda + &jd * mu) * DVector::from_vec(x) - &b;
        worst = worst.max(r.norm() / b.norm());
    }
    let lambda = c64::new(1.7, 0.9);
    lin.factor_complex(lambda, j, m).expect("complex LU");
    let (mut x, mut y) = (b.as_slice().to_vec(), b2.as_slice().to_vec());
    lin.solve_complex(&mut x, &mut y).expect("solve");
    let (x, y) = (DVector::from_vec(x), DVector::from_vec(y));
    let re = (&md * lambda.re + &jd) * &x - &md * lambda.im * &y - &b;
    let im = &md * lambda.im * &x + (&md * lambda.re + &jd) * &y - &b2;
    worst.max((re.norm() + im.norm()) / b.norm())
}

#[test]
fn a_matrix_the_band_lu_cannot_take_unpivoted_is_solved_by_the_sparse_lu() {
    // [[0, 2, 0], [1, 0, 0], [0, 0, 3]]: zero first pivot, banded pattern
    let pattern = (vec![0, 2, 4, 5], vec![0, 1, 0, 1, 2]);
    let mut lu = Lu::new(3, pattern).expect("analysis");
    assert!(lu.band.is_some() && lu.sparse.is_none());
    lu.factor_real(0, &[0.0, 1.0, 2.0, 0.0, 3.0])
        .expect("factor");
    assert!(!lu.real_on_band[0] && lu.sparse.is_some());
    let mut x = vec![4.0, 1.0, 6.0];
    lu.solve_real(0, &mut x);
    assert_eq!(x, vec![1.0, 2.0, 2.0]);
    // a matrix of the same pattern with a dominant diagonal stays on the band
    lu.factor_real(1, &[4.0, 1.0, 2.0, 5.0, 3.0])
        .expect("factor");
    assert!(lu.real_on_band[1]);
    let mut x = vec![8.0, 11.0, 3.0];
    lu.solve_real(1, &mut x);
    assert!((x[0] - 1.0).abs() < 1e-15 && (x[1] - 2.0).abs() < 1e-15 && x[2] == 1.0);
}

#[test]
fn the_complex_solve_by_parts_equals_the_complex_solve_on_the_band_and_the_sparse_lu() {
    // [[0, 2, 0], [1, 0, 0], [0, 0, 3]] (+ i on the diagonal for the second matrix)
    let pattern = (vec![0, 2, 4, 5], vec![0, 1, 0, 1, 2]);
    let c = |re: f64, im: f64| c64::new(re, im);
    for (vals, on_band) in [
        (
            [
                c(0.0, 0.0),
                c(1.0, 0.5),
                c(2.0, -1.0),
                c(0.0, 0.0),
                c(3.0, 1.0),
            ],
            false,
        ),
        (
            [
                c(4.0, 1.0),
                c(1.0, 0.5),
                c(2.0, -1.0),
                c(5.0, 1.0),
                c(3.0, 1.0),
            ],
            true,
        ),
    ] {
        let mut lu = Lu::new(3, pattern.clone()).expect("analysis");
        lu.factor_complex(&vals).expect("factor");
        assert_eq!(lu.cplx_on_band, on_band);
        let mut rhs = vec![c(4.0, -1.0), c(1.0, 2.0), c(6.0, 0.5)];
        let (mut re, mut im): (Vec<f64>, Vec<f64>) = rhs.iter().map(|v| (v.re, v.im)).unzip();
        lu.solve_complex(&mut rhs);
        lu.solve_complex_parts(&mut re, &mut im);
        for ((v, r), i) in rhs.iter().zip(&re).zip(&im) {
            assert_eq!((v.re, v.im), (*r, *i));
        }
        // and it solves: residual of row 2 (3 + i) x₂ = 6 + 0.5i
        let x2 = c(re[2], im[2]) * c(3.0, 1.0);
        assert!((x2.re - 6.0).abs() < 1e-14 && (x2.im - 0.5).abs() < 1e-14);
    }
}

#[test]
fn reduced_and_full_solves_solve_the_newton_systems() {
    // exact −I: the reduced form (half the dimension) serves μ = 1, the full one μ = 0
    let (j, m) = system(12, 1.0);
    let mut lin = NewtonMatrices::new(&j, &m).expect("analysis");
    assert!(residuals(&mut lin, &j, &m) < 1e-12);
    let (reduced, full) = lin.sizes();
    assert!(
        reduced > 0 && full > 0 && reduced < full / 2,
        "{reduced} {full}"
    );
    // −I off by a factor: the structure does not hold, the full form solves everything
    let (j, m) = system(12, 1.0 + 1e-9);
    let mut lin = NewtonMatrices::new(&j, &m).expect("analysis");
    assert!(residuals(&mut lin, &j, &m) < 1e-12);
    assert!(lin.sizes().1 > 0);
    // an odd dimension: no reduced form
    let odd = SparseColMat::try_new_from_triplets(3, 3, &[Triplet::new(0, 0, 1.0)]).expect("m");
    assert_eq!(
        NewtonMatrices::new(&odd, &odd).expect("analysis").sizes().0,
        0
    );
}
