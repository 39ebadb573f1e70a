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
        lin.factor_real(RealSlot::Newton, lambda, mu, j, m, None)
            .expect("real LU");
        let mut x = b.as_slice().to_vec();
        lin.solve_real(RealSlot::Newton, &mut x, None)
            .expect("solve");
        let r = (&md * lambda + &jd * mu) * DVector::from_vec(x) - &b;
        worst = worst.max(r.norm() / b.norm());
    }
    let lambda = c64::new(1.7, 0.9);
    lin.factor_complex(lambda, j, m, None).expect("complex LU");
    let (mut x, mut y) = (b.as_slice().to_vec(), b2.as_slice().to_vec());
    lin.solve_complex(&mut x, &mut y, None).expect("solve");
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
    lu.factor_real(0, &[0.0, 1.0, 2.0, 0.0, 3.0], None)
        .expect("factor");
    assert!(!lu.real_on_band[0] && lu.sparse.is_some());
    let mut x = vec![4.0, 1.0, 6.0];
    lu.solve_real(0, &mut x, None);
    assert_eq!(x, vec![1.0, 2.0, 2.0]);
    // a matrix of the same pattern with a dominant diagonal stays on the band
    lu.factor_real(1, &[4.0, 1.0, 2.0, 5.0, 3.0], None)
        .expect("factor");
    assert!(lu.real_on_band[1]);
    let mut x = vec![8.0, 11.0, 3.0];
    lu.solve_real(1, &mut x, None);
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
        lu.factor_complex(&vals, None).expect("factor");
        assert_eq!(lu.cplx_on_band, on_band);
        let mut rhs = vec![c(4.0, -1.0), c(1.0, 2.0), c(6.0, 0.5)];
        let (mut re, mut im): (Vec<f64>, Vec<f64>) = rhs.iter().map(|v| (v.re, v.im)).unzip();
        lu.solve_complex(&mut rhs, None);
        lu.solve_complex_parts(&mut re, &mut im, None);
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

/// A pattern of `ncols` columns over `nrows` rows with groups of every kind: contiguous
/// entries, gaps below and above `RUN_GAP` (mostly contiguous unless `sparse`), entries in
/// the last rows (padding before the run) and empty columns; with values, some of them zero.
fn run_pattern(nrows: usize, ncols: usize, sparse: bool) -> (Csc, Vec<f64>) {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = |m: u64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed % m
    };
    let (mut ptr, mut rows, mut vals) = (vec![0], Vec::new(), Vec::new());
    for c in 0..ncols {
        let mut r = if c % 5 == 4 {
            nrows.saturating_sub(3)
        } else {
            next(nrows as u64) as usize
        };
        while c % 7 != 6 && r < nrows {
            rows.push(r);
            vals.push(if next(6) == 0 {
                0.0
            } else {
                next(2001) as f64 / 1000.0 - 1.0
            });
            r += 1 + if sparse {
                [0, 0, 1, 3, RUN_GAP, RUN_GAP + 1, 2 * RUN_GAP][next(7) as usize]
            } else {
                [0, 0, 0, 0, 0, 1, RUN_GAP + 1][next(7) as usize]
            };
        }
        ptr.push(rows.len());
    }
    ((ptr, rows), vals)
}

/// `y += B x` over the pattern, column by column, row by row (the order of a sparse product).
fn sparse_mul_add((ptr, rows): &Csc, vals: &[f64], x: &[f64], y: &mut [f64]) {
    for (c, range) in ptr.windows(2).enumerate() {
        for p in range[0]..range[1] {
            y[rows[p]] += vals[p] * x[c];
        }
    }
}

#[test]
fn products_by_runs_equal_the_sparse_products_bit_for_bit() {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let mut laid_out = (0, 0);
    let sizes = [(1, 1), (3, 2), (5, 9), (40, 40), (97, 61)];
    let mut helper = crate::worker::Helper::new("products test");
    for ((nrows, ncols), sparse) in sizes.into_iter().flat_map(|s| [(s, false), (s, true)]) {
        let (pattern, vals) = run_pattern(nrows, ncols, sparse);
        // stored zeros, which a block that keeps its pattern skips
        let vals: Vec<f64> = (vals.iter().enumerate())
            .map(|(k, &v)| if k % 3 == 1 { 0.0 } else { v })
            .collect();
        let layout = Runs::new(&pattern, nrows);
        if layout.runs.is_empty() {
            laid_out.1 += 1;
        } else {
            laid_out.0 += 1;
        }
        // every run lies in the block, and every entry has its own slot
        for &(col, row, start, len) in &layout.runs {
            assert!(col < ncols && row + len <= nrows && start + len <= layout.len);
        }
        let mut slots = layout.slots.clone();
        slots.sort_unstable();
        slots.dedup();
        assert_eq!(slots.len(), pattern.1.len());
        let x: Vec<f64> = (0..ncols).map(|i| 0.3 + (i as f64 * 0.71).sin()).collect();
        let xi: Vec<f64> = (0..ncols).map(|i| (i as f64 * 1.3).cos()).collect();
        let y0: Vec<f64> = (0..nrows).map(|i| (i as f64 * 0.37).cos()).collect();
        let mut expected = y0.clone();
        sparse_mul_add(&pattern, &vals, &x, &mut expected);
        let mut values = RunValues::default();
        values.set_real(&layout, &vals);
        if layout.runs.is_empty() {
            let nonzero = vals.iter().filter(|v| **v != 0.0).count();
            assert_eq!(
                values.nonzero.1.len(),
                nonzero,
                "{nrows} × {ncols}: zeros kept"
            );
        }
        let mut y = y0.clone();
        layout.mul_add_portable(&values, &x, &mut y);
        assert_eq!(bits(&y), bits(&expected), "{nrows} × {ncols}, portable");
        let mut y = y0.clone();
        layout.mul_add(&values, &x, &mut y);
        assert_eq!(bits(&y), bits(&expected), "{nrows} × {ncols}, dispatched");
        // complex: (B (1 + 0.5 i)) (x + i xi) with the arithmetic of c64
        let cvals: Vec<c64> = vals.iter().map(|&v| c64::new(v, 0.5 * v)).collect();
        let mut expected = vec![c64::new(0.0, 0.0); nrows];
        for (e, &y) in expected.iter_mut().zip(&y0) {
            *e = c64::new(y, -y);
        }
        for (c, range) in pattern.0.windows(2).enumerate() {
            for p in range[0]..range[1] {
                let (b, v) = (cvals[p], c64::new(x[c], xi[c]));
                let r = &mut expected[pattern.1[p]];
                *r = c64::new(
                    r.re + (b.re * v.re - b.im * v.im),
                    r.im + (b.re * v.im + b.im * v.re),
                );
            }
        }
        let mut cv = RunValues::default();
        cv.set_complex(&layout, &cvals);
        let run = |f: &dyn Fn(&mut [f64], &mut [f64])| {
            let mut yr = y0.clone();
            let mut yi: Vec<f64> = y0.iter().map(|y| -y).collect();
            f(&mut yr, &mut yi);
            (bits(&yr), bits(&yi))
        };
        let want = (
            bits(&expected.iter().map(|c| c.re).collect::<Vec<_>>()),
            bits(&expected.iter().map(|c| c.im).collect::<Vec<_>>()),
        );
        let portable = run(&|yr, yi| layout.mul_add_complex_portable(&cv, (&x, &xi), (yr, yi)));
        let dispatched = run(&|yr, yi| layout.mul_add_complex(&cv, (&x, &xi), (yr, yi), None));
        assert_eq!(portable, want, "{nrows} × {ncols}, complex portable");
        assert_eq!(dispatched, want, "{nrows} × {ncols}, complex dispatched");
        // by halves of the rows, here and on a helper thread
        let halves = run(&|yr, yi| {
            let r0 = layout.split_row;
            let (yr, yi) = (yr.split_at_mut(r0), yi.split_at_mut(r0));
            layout.mul_add_complex_half(0, &cv, (&x, &xi), (yr.0, yi.0));
            layout.mul_add_complex_half(1, &cv, (&x, &xi), (yr.1, yi.1));
        });
        assert_eq!(halves, want, "{nrows} × {ncols}, complex by halves");
        let mut yr = y0.clone();
        let mut yi: Vec<f64> = y0.iter().map(|y| -y).collect();
        layout.mul_add_complex(&cv, (&x, &xi), (&mut yr, &mut yi), helper.as_mut());
        assert_eq!(
            (bits(&yr), bits(&yi)),
            want,
            "{nrows} × {ncols}, complex, two threads"
        );
    }
    assert!(
        laid_out.0 >= 3 && laid_out.1 >= 3,
        "runs and kept patterns: {laid_out:?}"
    );
}

#[test]
fn runs_split_at_long_gaps_pad_to_the_vector_width_and_a_sparse_block_keeps_its_pattern() {
    // one column: rows 0, 1, 2, then more than RUN_GAP empty rows, then the last three rows
    let last = RUN_GAP + 6;
    let pattern = (vec![0, 6], vec![0, 1, 2, last - 2, last - 1, last]);
    let layout = Runs::new(&pattern, last + 1);
    assert_eq!(layout.runs.len(), 2, "{:?}", layout.runs);
    assert!(layout.pattern.1.is_empty());
    let (first, second) = (layout.runs[0], layout.runs[1]);
    assert_eq!((first.1, first.3), (0, RUN_WIDTH), "padded past its end");
    // the last rows have no rows after them: padded before the start
    assert_eq!((second.1, second.3), (last + 1 - RUN_WIDTH, RUN_WIDTH));
    let s2 = second.2;
    assert_eq!(layout.slots, vec![0, 1, 2, s2 + 1, s2 + 2, s2 + 3]);
    // RUN_GAP empty rows between two entries keep them in one group, more split it
    let groups = |rows: &[usize]| run_groups(rows, 40).count();
    assert_eq!(groups(&[0, 1, RUN_GAP + 2]), 1);
    assert_eq!(groups(&[0, 1, RUN_GAP + 3]), 2);
    // every sixth row (the translational columns of a mass-centred beam): too sparse for
    // runs, the block keeps its pattern
    let rows: Vec<usize> = (0..7).map(|k| 6 * k).collect();
    let layout = Runs::new(&(vec![0, rows.len()], rows.clone()), 48);
    assert!(layout.runs.is_empty());
    assert_eq!(layout.pattern.1, rows);
    assert_eq!(layout.slots, (0..7).collect::<Vec<_>>());
}
