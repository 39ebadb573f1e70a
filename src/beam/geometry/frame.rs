//! Section frames `R̂₀` before twist.
//!
//! `b̄₁` is the exact unit tangent of the line at the node. Before twist, the frame is carried
//! along the line by parallel transport (no rotation about the tangent):
//! * at the root, `b̄₂ = P x₂/|P x₂|` with `P = I − b̄₁b̄₁ᵀ` (the given `x2` projected orthogonal
//!   to the tangent), `b̄₃ = b̄₁ × b̄₂`;
//! * along a straight segment the frame is constant;
//! * along the arc, `R̂₀(φ) = Q(n̄, φ) R̂₀(0)`: the planar curve has no torsion, so the rotation
//!   about its axis is the parallel transport, and `b̄₁` follows the tangent;
//! * across a polyline corner from `t_k` to `t_{k+1}`, the minimal rotation taking one tangent
//!   to the other, about `t_k × t_{k+1}` by the corner angle `α`:
//!
//!   ```text
//!   K = I + ṽ + ṽ² / (1 + c),    v = t_k × t_{k+1},  c = t_kᵀ t_{k+1} = cos α,
//!   R̂₀⁺ = K R̂₀⁻,
//!   ```
//!
//!   (equivalently `K = I + sin α ñ + (1 − cos α) ñ²`, `n̄ = v/|v|`, which is what is evaluated
//!   for `c < 0`). The corner node is shared by the two elements but has two frames: the
//!   element before the corner stores `R₀⁻`, the element after it `R₀⁺`. A corner of 180° (the
//!   line turning back on itself) has no minimal rotation and is rejected.

use super::*;
use crate::rotation::{from_rotation_vector, rotation_matrix, skew};
use nalgebra::{Matrix3, Vector3};

/// Root frame `[b̄₁, b̄₂, b̄₁ × b̄₂]` with `b̄₂ = P x̂₂/|P x̂₂|`, `P = I − b̄₁b̄₁ᵀ`, `x̂₂ = x₂/|x₂|`;
/// fails if `|P x̂₂| < PARALLEL_LIMIT`.
pub(super) fn root_frame(
    b1: &Vector3<f64>,
    x2: &Vector3<f64>,
) -> Result<Matrix3<f64>, GeometryError> {
    let x2 = unit(x2).ok_or(GeometryError::ZeroX2)?;
    let perp = x2 - b1 * b1.dot(&x2);
    if perp.norm() < PARALLEL_LIMIT {
        return Err(GeometryError::X2ParallelToAxis);
    }
    Ok(orthonormal_frame(b1, &perp))
}

/// The frame `[b̄₁, b̄₂, b̄₁ × b̄₂]` with `b̄₂` the unit part of `b2` orthogonal to the unit `b1`
/// (Gram–Schmidt; `b2` must not be parallel to `b1`).
pub(super) fn orthonormal_frame(b1: &Vector3<f64>, b2: &Vector3<f64>) -> Matrix3<f64> {
    let b2 = (b2 - b1 * b1.dot(b2)).normalize();
    Matrix3::from_columns(&[*b1, b2, b1.cross(&b2)])
}

/// Frame after a corner: `K R̂₀⁻` with `K` the minimal rotation from the tangent `b̄₁⁻` (first
/// column of `frame`) to `next`; the result's first column is exactly `next`, its second column
/// is `K b̄₂⁻` re-orthogonalized against `next`. `None` for a 180° corner.
pub(super) fn carry_across_corner(
    frame: &Matrix3<f64>,
    next: &Vector3<f64>,
) -> Option<Matrix3<f64>> {
    let prev: Vector3<f64> = frame.column(0).into();
    let k = minimal_rotation(&prev, next)?;
    Some(orthonormal_frame(next, &(k * frame.column(1))))
}

/// The rotation about `a × b` taking the unit vector `a` to the unit vector `b`:
/// `K = I + ṽ + ṽ²/(1 + c)` for `c = aᵀb ≥ 0`, and `K = I + sin α ñ + (1 − c) ñ²` with
/// `ñ = ṽ/|v|`, `sin α = |v|` for `c < 0` (more accurate there, since `1 + c` is tiny);
/// `None` when `a` and `b` are antiparallel (`c < 0`, `|v| < ANTIPARALLEL_LIMIT`).
pub(super) fn minimal_rotation(a: &Vector3<f64>, b: &Vector3<f64>) -> Option<Matrix3<f64>> {
    let v = a.cross(b);
    let c = a.dot(b);
    let vt = skew(&v);
    if c >= 0.0 {
        return Some(Matrix3::identity() + vt + vt * vt / (1.0 + c));
    }
    let sin = v.norm();
    if sin < ANTIPARALLEL_LIMIT {
        return None;
    }
    let nt = vt / sin;
    Some(Matrix3::identity() + nt * sin + nt * nt * (1.0 - c))
}

/// Rotation `Q(n̄, φ)` by `φ` about the unit axis `n̄` (any `φ`; through the Wiener–Milenković
/// parameters of the rotation vector `φ n̄`).
pub(super) fn turn(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    rotation_matrix(&from_rotation_vector(&(axis * angle)))
}

/// `R̂₀ X(τ)`: `b̄₂ = cos τ b̂₂ + sin τ b̂₃`, `b̄₃ = −sin τ b̂₂ + cos τ b̂₃`, `b̄₁` unchanged.
pub(super) fn twisted(frame: &Matrix3<f64>, tau: f64) -> Matrix3<f64> {
    let (sin, cos) = tau.sin_cos();
    let (b2, b3) = (frame.column(1), frame.column(2));
    Matrix3::from_columns(&[
        frame.column(0).into(),
        b2 * cos + b3 * sin,
        b3 * cos - b2 * sin,
    ])
}

/// `v/|v|`, scaled first by its largest component so that tiny or huge vectors normalize
/// without under- or overflow; `None` for the zero vector.
pub(super) fn unit(v: &Vector3<f64>) -> Option<Vector3<f64>> {
    let m = v.amax();
    if m == 0.0 {
        return None;
    }
    let w = v / m;
    Some(w / w.norm())
}
