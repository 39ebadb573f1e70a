//! Checks of directly given 6×6 section matrices: symmetry, and positive (semi-)definiteness
//! judged on the matrix scaled to a unit diagonal, since the entries of a section matrix
//! span many orders of magnitude (EA against EI, m against the inertias).

use super::error::{Checked, Fault};
use nalgebra::Matrix6;

/// Relative asymmetry tolerated: |a_ij − a_ji| ≤ SYMMETRY · √(a_ii a_jj).
const SYMMETRY: f64 = 1e-6;
/// Smallest Cholesky pivot of the unit-diagonal matrix that counts as positive.
const PIVOT: f64 = 1e-12;
/// Most negative eigenvalue of the unit-diagonal matrix that counts as zero.
const EIGEN: f64 = 1e-10;

/// The stiffness `rows` as a symmetric positive definite matrix (symmetrized), or the row
/// (`key[i]`) where it fails.
pub(crate) fn positive_definite(key: &str, rows: &[[f64; 6]; 6]) -> Checked<Matrix6<f64>> {
    let a = symmetric(key, rows)?;
    for i in 0..6 {
        if a[(i, i)] <= 0.0 {
            return Err(Fault::new(
                format!("{key}[{}]", i + 1),
                format!(
                    "diagonal entry {key}[{0}][{0}] = {1:e} must be > 0 for a positive \
                     definite stiffness",
                    i + 1,
                    a[(i, i)]
                ),
            ));
        }
    }
    if let Some(row) = failing_pivot(&unit_diagonal(&a)) {
        return Err(Fault::new(
            format!("{key}[{}]", row + 1),
            format!(
                "the stiffness is not positive definite: its leading {0}×{0} block is \
                 singular or indefinite (a stiffness must store positive energy for every \
                 strain)",
                row + 1
            ),
        ));
    }
    Ok(a)
}

/// The mass `rows` as a symmetric positive semi-definite matrix (symmetrized), or the entry
/// where it fails.
pub(crate) fn positive_semidefinite(key: &str, rows: &[[f64; 6]; 6]) -> Checked<Matrix6<f64>> {
    semidefinite(key, rows, "the mass matrix", "kinetic energy")
}

/// `rows` (`what`, storing `energy`) as a symmetric positive semi-definite matrix.
pub(crate) fn semidefinite(
    key: &str,
    rows: &[[f64; 6]; 6],
    what: &str,
    energy: &str,
) -> Checked<Matrix6<f64>> {
    let a = symmetric(key, rows)?;
    for i in 0..6 {
        if a[(i, i)] < 0.0 {
            return Err(Fault::new(
                format!("{key}[{}]", i + 1),
                format!(
                    "diagonal entry {key}[{0}][{0}] = {1:e} must be >= 0",
                    i + 1,
                    a[(i, i)]
                ),
            ));
        }
        if a[(i, i)] == 0.0 {
            if let Some(j) = (0..6).find(|&j| a[(i, j)] != 0.0) {
                return Err(Fault::new(
                    format!("{key}[{}]", i + 1),
                    format!(
                        "{key}[{0}][{0}] = 0 but {key}[{0}][{1}] ≠ 0: the matrix is not \
                         positive semi-definite",
                        i + 1,
                        j + 1
                    ),
                ));
            }
        }
    }
    let smallest = unit_diagonal(&a).symmetric_eigenvalues().min();
    if smallest < -EIGEN {
        return Err(Fault::new(
            key,
            format!(
                "{what} is not positive semi-definite (smallest eigenvalue of the matrix \
                 scaled to a unit diagonal: {smallest:.3e}); {energy} must be >= 0 for every \
                 motion"
            ),
        ));
    }
    Ok(a)
}

/// `rows` as a matrix, checked symmetric and then symmetrized.
fn symmetric(key: &str, rows: &[[f64; 6]; 6]) -> Checked<Matrix6<f64>> {
    let a = Matrix6::from_fn(|i, j| rows[i][j]);
    for i in 0..6 {
        for j in 0..i {
            let scale = (a[(i, i)] * a[(j, j)]).abs().sqrt();
            if (a[(i, j)] - a[(j, i)]).abs() > SYMMETRY * scale {
                return Err(Fault::new(
                    format!("{key}[{}][{}]", i + 1, j + 1),
                    format!(
                        "{key}[{0}][{1}] = {2:e} differs from {key}[{1}][{0}] = {3:e}: the \
                         matrix must be symmetric",
                        i + 1,
                        j + 1,
                        a[(i, j)],
                        a[(j, i)]
                    ),
                ));
            }
        }
    }
    Ok(0.5 * (a + a.transpose()))
}

/// `D^-1/2 A D^-1/2` with D the positive diagonal entries of A (zero rows stay zero).
fn unit_diagonal(a: &Matrix6<f64>) -> Matrix6<f64> {
    let s: Vec<f64> = (0..6)
        .map(|i| {
            let d = a[(i, i)];
            if d > 0.0 {
                1.0 / d.sqrt()
            } else {
                0.0
            }
        })
        .collect();
    Matrix6::from_fn(|i, j| s[i] * a[(i, j)] * s[j])
}

/// The first row where a Cholesky factorization of `a` meets a pivot ≤ [`PIVOT`].
fn failing_pivot(a: &Matrix6<f64>) -> Option<usize> {
    let mut l = Matrix6::<f64>::zeros();
    for j in 0..6 {
        let pivot = a[(j, j)] - (0..j).map(|k| l[(j, k)] * l[(j, k)]).sum::<f64>();
        if pivot.is_nan() || pivot <= PIVOT {
            return Some(j);
        }
        l[(j, j)] = pivot.sqrt();
        for i in j + 1..6 {
            let s: f64 = (0..j).map(|k| l[(i, k)] * l[(j, k)]).sum();
            l[(i, j)] = (a[(i, j)] - s) / l[(j, j)];
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diagonal(d: [f64; 6]) -> [[f64; 6]; 6] {
        let mut rows = [[0.0; 6]; 6];
        for i in 0..6 {
            rows[i][i] = d[i];
        }
        rows
    }

    #[test]
    fn accepts_a_badly_scaled_but_definite_stiffness() {
        let mut rows = diagonal([1e9, 3e8, 3e8, 50.0, 80.0, 2e3]);
        rows[0][4] = 0.9 * (1e9_f64 * 80.0).sqrt();
        rows[4][0] = rows[0][4];
        assert!(positive_definite("k", &rows).is_ok());
    }

    #[test]
    fn finds_the_row_where_definiteness_fails() {
        let mut rows = diagonal([1e9, 3e8, 3e8, 50.0, 80.0, 2e3]);
        rows[0][4] = 1.1 * (1e9_f64 * 80.0).sqrt();
        rows[4][0] = rows[0][4];
        assert_eq!(positive_definite("k", &rows).unwrap_err().key, "k[5]");
        rows[4][0] = 0.0;
        assert_eq!(positive_definite("k", &rows).unwrap_err().key, "k[5][1]");
    }

    #[test]
    fn mass_may_be_semidefinite_but_not_indefinite() {
        // a mass centre offset: [[m, m x3], [m x3, m x3²]] is singular but fine
        let (m, x3) = (2.0, 0.1);
        let mut rows = diagonal([m, m, m, m * x3 * x3, 0.0, m * x3 * x3]);
        rows[0][4] = 0.0;
        rows[1][3] = -m * x3;
        rows[3][1] = -m * x3;
        assert!(positive_semidefinite("m", &rows).is_ok());
        rows[3][3] *= 0.5;
        assert_eq!(positive_semidefinite("m", &rows).unwrap_err().key, "m");
        rows[3][3] = 0.0;
        assert_eq!(positive_semidefinite("m", &rows).unwrap_err().key, "m[4]");
    }
}
