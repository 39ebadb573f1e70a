//! The eigenproblem of the first-order system A ż + B z = 0: z = φ e^{λt} gives
//! (λ A + B) φ = 0, the eigenvalues of −A⁻¹ B (A is invertible when every free dof has mass),
//! solved densely (faer's real eigen-decomposition: Hessenberg reduction and QR iteration),
//! 2n × 2n, for models of up to a few thousand dofs. The position half of φ is the mode
//! shape; its velocity half is λ times it.
//!
//! Balancing: −A⁻¹B = [0, I; −M⁻¹K, −M⁻¹D] has a norm of about ω_max² and entries of very
//! different sizes (translations against rotations, stiff against light dofs), which would
//! drown the low modes — their damping, and the modes near a rigid-body one — in round-off.
//! It is first balanced, D⁻¹ C D with D diagonal (powers of 2: no rounding) making each row's
//! and column's off-diagonal norms about equal (Parlett & Reinsch 1969, LAPACK's dgebal), and
//! the eigenvectors of C are D times those of the balanced matrix.

use super::linearization::FirstOrder;
use super::ModesError;
use faer::c64;
use std::f64::consts::PI;

/// A mode: eigenvalue λ (1/s) and shape.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// λ = −ζ ω₀ + i ω_d.
    pub eigenvalue: c64,
    /// The position part of φ (u, θ of the free dofs), scaled to a largest component of 1.
    pub shape: Vec<c64>,
}

impl Mode {
    /// The damped frequency |Im λ| / 2π (Hz).
    pub fn frequency(&self) -> f64 {
        self.eigenvalue.im.abs() / (2.0 * PI)
    }

    /// The damping ratio ζ = −Re λ / |λ| (0 for λ = 0).
    pub fn damping_ratio(&self) -> f64 {
        let r = self.eigenvalue.norm();
        if r > 0.0 {
            -self.eigenvalue.re / r
        } else {
            0.0
        }
    }
}

/// Balances `c` in place (c ← D⁻¹ c D) and returns D: sweeps over the rows until no scaling
/// by a power of 2 reduces a row's plus its column's off-diagonal 1-norm by 5 %.
fn balance(c: &mut faer::Mat<f64>) -> Vec<f64> {
    let dim = c.nrows();
    let mut d = vec![1.0; dim];
    for _ in 0..200 {
        let mut changed = false;
        for i in 0..dim {
            let (mut col, mut row) = (0.0, 0.0);
            for j in (0..dim).filter(|&j| j != i) {
                col += c[(j, i)].abs();
                row += c[(i, j)].abs();
            }
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let f = (0.5 * (row / col).log2()).round().exp2();
            if col * f + row / f < 0.95 * (col + row) {
                for j in 0..dim {
                    c[(j, i)] *= f;
                    c[(i, j)] /= f;
                }
                d[i] *= f;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    d
}

/// Eigenvalues below this fraction of the largest |λ| are rigid-body modes (λ = 0 up to
/// round-off: a double zero of the balanced matrix is perturbed by about √ε |λ|max ≈
/// 1.5e-8 |λ|max).
pub const RIGID: f64 = 1e-7;

/// The modes of `system`: one per complex-conjugate pair (the one with Im λ > 0) and one per
/// real eigenvalue, sorted by damped frequency (then by |λ|), the rigid-body modes (λ ≈ 0)
/// first and the overdamped ones (real λ) last.
pub fn modes(system: &FirstOrder) -> Result<Vec<Mode>, ModesError> {
    let dim = system.a.nrows();
    let n = system.dofs;
    let c = system
        .a
        .clone()
        .lu()
        .solve(&system.b)
        .ok_or_else(|| ModesError::Analysis("the mass matrix is singular".into()))?;
    if c.iter().any(|v| !v.is_finite()) {
        return Err(ModesError::Analysis(
            "the linearized equations are not finite".into(),
        ));
    }
    let mut op = faer::Mat::<f64>::from_fn(dim, dim, |i, j| -c[(i, j)]);
    let d = balance(&mut op);
    let evd = op
        .eigen()
        .map_err(|e| ModesError::Analysis(format!("the eigen-decomposition failed: {e:?}")))?;
    let (s, u) = (evd.S(), evd.U());
    let mut out: Vec<Mode> = (0..dim)
        .filter(|&k| s[k].im >= 0.0)
        .map(|k| {
            let mut shape: Vec<c64> = (0..n).map(|i| u[(i, k)] * d[i]).collect();
            let peak = shape
                .iter()
                .copied()
                .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                .unwrap_or(c64::new(1.0, 0.0));
            if peak.norm() > 0.0 {
                let scale = c64::new(1.0, 0.0) / peak;
                for v in &mut shape {
                    *v *= scale;
                }
            }
            Mode {
                eigenvalue: s[k],
                shape,
            }
        })
        .collect();
    let largest = out.iter().map(|m| m.eigenvalue.norm()).fold(0.0, f64::max);
    let overdamped = |m: &Mode| m.eigenvalue.im == 0.0 && m.eigenvalue.norm() > RIGID * largest;
    out.sort_by(|a, b| {
        overdamped(a)
            .cmp(&overdamped(b))
            .then(a.eigenvalue.im.total_cmp(&b.eigenvalue.im))
            .then(a.eigenvalue.norm().total_cmp(&b.eigenvalue.norm()))
    });
    Ok(out)
}
