//! Reference lines and their arc-length parametrisation: the segments of a polyline and
//! the circular arc, as smooth pieces carrying their transported frame.
//!
//! # Reference lines
//! * A **polyline** `p₁ … p_m` (m ≥ 2): straight segments `k = 1 … m−1` from `p_k` to
//!   `p_{k+1}` (numbered from 1 in error messages), with unit tangents
//!   `t_k = (p_{k+1} − p_k)/ℓ_k`, `ℓ_k = |p_{k+1} − p_k|`.
//! * A circular **arc** from `start`, turning about the axis through `center` along the unit
//!   vector `n̄ = normal/|normal|` by the angle `θ = sweep` (right-hand rule about `n̄`; a
//!   negative sweep turns the other way):
//!
//!   ```text
//!   x(φ) = center + Q(n̄, φ) r₀,      r₀ = start − center,    φ ∈ [0, θ]
//!   ρ    = |n̄ × r₀|                  (radius: distance of start from the axis)
//!   s    = ρ |φ|,   L = ρ |θ|         (arc length)
//!   t(φ) = dx/ds = sgn(θ) n̄ × Q(n̄, φ) r₀ / ρ = Q(n̄, φ) t(0)
//!   ```
//!
//!   where `Q(n̄, φ) = I + sin φ ñ + (1 − cos φ) ñ²` is the rotation by `φ` about `n̄`.
//!   `center` may be any point of the axis (`r₀` need not be orthogonal to `n̄`: the circle
//!   lies in the plane through `start` orthogonal to `n̄`). `0 < |θ| ≤ 2π`: a full circle is
//!   allowed and gives an *open* ring whose tip node coincides with the root node but is a
//!   distinct node (closing the ring is a matter for joints, not for the geometry).

use super::frame::{carry_across_corner, root_frame, turn, unit};
use super::*;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::TAU;

/// One smooth piece of the reference line, with its parallel-transported frame `R̂₀` (before
/// twist) at its start. Positions and frames are evaluated at the fraction `f ∈ [0, 1]` of its
/// arc length.
#[derive(Clone, Debug)]
pub(super) enum Piece {
    /// Straight segment from `a` to `b`, constant frame.
    Segment {
        a: Vector3<f64>,
        b: Vector3<f64>,
        frame: Matrix3<f64>,
    },
    /// Circular arc `center + Q(axis, f·sweep) radial` (exactly `start` at `f = 0`), frame
    /// `Q(axis, f·sweep) frame`.
    Arc {
        start: Vector3<f64>,
        center: Vector3<f64>,
        axis: Vector3<f64>,
        radial: Vector3<f64>,
        radius: f64,
        sweep: f64,
        frame: Matrix3<f64>,
    },
}

impl Piece {
    pub(super) fn length(&self) -> f64 {
        match self {
            Self::Segment { a, b, .. } => (b - a).norm(),
            Self::Arc { radius, sweep, .. } => radius * sweep.abs(),
        }
    }

    /// Position at the fraction `f`: `(1 − f) a + f b` (exactly `a` and `b` at the ends), or
    /// `center + Q(n̄, f θ) r₀`.
    pub(super) fn point(&self, f: f64) -> Vector3<f64> {
        match self {
            Self::Segment { a, b, .. } => a * (1.0 - f) + b * f,
            Self::Arc { start, .. } if f == 0.0 => *start,
            Self::Arc {
                center,
                axis,
                radial,
                sweep,
                ..
            } => center + turn(axis, f * sweep) * radial,
        }
    }

    /// Parallel-transported frame `R̂₀` at the fraction `f`.
    pub(super) fn frame(&self, f: f64) -> Matrix3<f64> {
        match self {
            Self::Segment { frame, .. } => *frame,
            Self::Arc {
                axis, sweep, frame, ..
            } => turn(axis, f * sweep) * frame,
        }
    }
}

/// The segments of a polyline, each with its transported frame.
pub(super) fn polyline_pieces(
    points: &[Vector3<f64>],
    x2_root: &Vector3<f64>,
) -> Result<Vec<Piece>, GeometryError> {
    if points.len() < 2 {
        return Err(GeometryError::TooFewPoints(points.len()));
    }
    for (i, p) in points.iter().enumerate() {
        check_finite("points", &format!("polyline point {}", i + 1), p)?;
    }
    let lengths: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let total: f64 = lengths.iter().sum();
    if let Some(k) = lengths.iter().position(|&l| l <= ZERO_LENGTH * total) {
        return Err(GeometryError::ZeroLengthSegment(k + 1));
    }
    let mut pieces: Vec<Piece> = Vec::with_capacity(lengths.len());
    for (k, w) in points.windows(2).enumerate() {
        let tangent = (w[1] - w[0]) / lengths[k];
        let frame = match pieces.last() {
            None => root_frame(&tangent, x2_root)?,
            Some(prev) => carry_across_corner(&prev.frame(1.0), &tangent)
                .ok_or(GeometryError::TurnsBack { point: k + 1 })?,
        };
        pieces.push(Piece::Segment {
            a: w[0],
            b: w[1],
            frame,
        });
    }
    Ok(pieces)
}

/// The arc as a single piece: `n̄ = normal/|normal|`, `r₀ = start − center`, `ρ = |n̄ × r₀|`,
/// root tangent `t(0) = sgn(θ) n̄ × r₀/ρ`.
pub(super) fn arc_piece(
    start: &Vector3<f64>,
    center: &Vector3<f64>,
    sweep: f64,
    normal: &Vector3<f64>,
    x2_root: &Vector3<f64>,
) -> Result<Piece, GeometryError> {
    check_finite("arc", "arc start", start)?;
    check_finite("arc", "arc center", center)?;
    check_finite("arc", "arc normal", normal)?;
    if !sweep.is_finite() {
        return Err(not_finite("arc", "arc sweep"));
    }
    if sweep == 0.0 || sweep.abs() > TAU * (1.0 + SWEEP_SLACK) {
        return Err(GeometryError::Sweep(sweep));
    }
    let axis = unit(normal).ok_or(GeometryError::ZeroNormal)?;
    let radial = start - center;
    let normal_x_radial = axis.cross(&radial);
    let radius = normal_x_radial.norm();
    if radius <= ON_AXIS * radial.norm() || radius == 0.0 {
        return Err(GeometryError::StartOnAxis);
    }
    let tangent = normal_x_radial * (sweep.signum() / radius);
    Ok(Piece::Arc {
        start: *start,
        center: *center,
        axis,
        radial,
        radius,
        sweep,
        frame: root_frame(&tangent, x2_root)?,
    })
}
