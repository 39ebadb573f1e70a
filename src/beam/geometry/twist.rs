//! The twist law `τ(s)`, checked against the beam length.
//!
//! The twist law `τ(s)` then turns `b̄₂, b̄₃` about `b̄₁` (right-hand rule):
//!
//! ```text
//! R₀(s) = R̂₀(s) X(τ(s)),     X(τ) = ⎡1    0      0  ⎤
//!                                   ⎢0  cos τ  −sin τ⎥     b̄₂ = cos τ b̂₂ + sin τ b̂₃
//!                                   ⎣0  sin τ   cos τ⎦     b̄₃ = −sin τ b̂₂ + cos τ b̂₃
//! ```
//!
//! with `τ(0) = 0`, so that `b̄₂` at the root is always the projected `x2`. The twist is the
//! same on both sides of a corner, so the twisted frames there are related by the same
//! rotation: `R₀⁺ = K R̂₀⁻ X(τ) = K R₀⁻`.

use super::*;

/// The twist law `τ(s)`, validated against the beam length.
pub(super) enum TwistLaw<'a> {
    None,
    /// `τ = rate · s`.
    Linear {
        rate: f64,
    },
    /// `τ = T(s) − T(0)`, `T` the piecewise linear interpolant of `rows`.
    Table {
        rows: &'a [(f64, f64)],
        offset: f64,
    },
}

impl<'a> TwistLaw<'a> {
    pub(super) fn new(twist: &'a Twist, length: f64) -> Result<Self, GeometryError> {
        match twist {
            Twist::None => Ok(Self::None),
            Twist::Linear { total } => {
                if !total.is_finite() {
                    return Err(not_finite("twist", "twist total"));
                }
                Ok(Self::Linear {
                    rate: total / length,
                })
            }
            Twist::Table(rows) => {
                check_table(rows, length)?;
                Ok(Self::Table {
                    rows,
                    offset: interpolate(rows, 0.0),
                })
            }
        }
    }

    pub(super) fn angle(&self, s: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Linear { rate } => rate * s,
            Self::Table { rows, offset } => interpolate(rows, s) - offset,
        }
    }
}

/// Checks that a twist table is finite, strictly increasing in `s` and covers `[0, L]` within
/// `COVER_TOL · L`.
pub(super) fn check_table(rows: &[(f64, f64)], length: f64) -> Result<(), GeometryError> {
    let table_err = |reason: String| Err(GeometryError::TwistTable(reason));
    if rows.len() < 2 {
        return table_err(format!(
            "has {} row(s): need at least 2 (s, angle) rows covering 0 ≤ s ≤ L = {length}",
            rows.len()
        ));
    }
    for (i, &(s, a)) in rows.iter().enumerate() {
        if !s.is_finite() || !a.is_finite() {
            return Err(not_finite("twist", &format!("twist table row {}", i + 1)));
        }
    }
    for (i, w) in rows.windows(2).enumerate() {
        if w[1].0 <= w[0].0 {
            return table_err(format!(
                "arc lengths must increase: row {} has s = {} after s = {}",
                i + 2,
                w[1].0,
                w[0].0
            ));
        }
    }
    let tol = COVER_TOL * length;
    let (first, last) = (rows[0].0, rows[rows.len() - 1].0);
    if first > tol || last < length - tol {
        return table_err(format!(
            "covers s from {first} to {last}, but it must cover the whole beam, 0 to L = {length}"
        ));
    }
    Ok(())
}

/// Piecewise linear interpolation of `rows` (s increasing) at `s`, constant beyond the ends.
pub(super) fn interpolate(rows: &[(f64, f64)], s: f64) -> f64 {
    let i = rows.partition_point(|r| r.0 <= s);
    if i == 0 {
        return rows[0].1;
    }
    if i == rows.len() {
        return rows[i - 1].1;
    }
    let ((s0, a0), (s1, a1)) = (rows[i - 1], rows[i]);
    a0 + (a1 - a0) * (s - s0) / (s1 - s0)
}
