//! The angular velocity and acceleration of a rotation given by its rotation vector φ(t),
//! R = exp(φ̃): ω = T(φ) φ̇ (spatial, ω̃ = Ṙ Rᵀ) with the tangent operator
//!
//! ```text
//! T(φ) = I + a(s) φ̃ + b(s) φ̃²,   a = (1 − cos s)/s²,   b = (s − sin s)/s³,   s = |φ|,
//! ```
//!
//! (to first order Ṙ Rᵀ = φ̇̃ + ½ (φ × φ̇)~, so the sign of a is +), and
//! α = ω̇ = T φ̈ + Ṫ φ̇ with
//!
//! ```text
//! Ṫ φ̇ = (a'/s)(φ·φ̇) φ × φ̇ + (b'/s)(φ·φ̇) φ × (φ × φ̇) + b φ̇ × (φ × φ̇)
//! ```
//!
//! (from ṡ = φ·φ̇/s, φ̇̃ φ̇ = 0 and φ̃ φ̇̃ φ̇ = 0), where
//! a'/s = sin s/s³ − 2(1 − cos s)/s⁴ and b'/s = (1 − cos s)/s⁴ − 3(s − sin s)/s⁵.
//! Below s = 0.1 the four coefficients use their Taylor series (truncation < 1e-14; the
//! closed forms lose about 1e-12 to cancellation there).

use super::skew;
use nalgebra::{Matrix3, Vector3};

/// Below this angle the coefficients use their series.
const SERIES_ANGLE: f64 = 0.1;

/// [a, b, a'/s, b'/s] at s = |φ|.
fn coefficients(s: f64) -> [f64; 4] {
    let s2 = s * s;
    if s < SERIES_ANGLE {
        [
            0.5 - s2 / 24.0 + s2 * s2 / 720.0 - s2 * s2 * s2 / 40320.0,
            1.0 / 6.0 - s2 / 120.0 + s2 * s2 / 5040.0 - s2 * s2 * s2 / 362880.0,
            -1.0 / 12.0 + s2 / 180.0 - s2 * s2 / 6720.0 + s2 * s2 * s2 / 453600.0,
            -1.0 / 60.0 + s2 / 1260.0 - s2 * s2 / 60480.0 + s2 * s2 * s2 / 4989600.0,
        ]
    } else {
        let (sin, cos) = s.sin_cos();
        let s4 = s2 * s2;
        [
            (1.0 - cos) / s2,
            (s - sin) / (s2 * s),
            sin / (s2 * s) - 2.0 * (1.0 - cos) / s4,
            (1.0 - cos) / s4 - 3.0 * (s - sin) / (s4 * s),
        ]
    }
}

/// The tangent operator T(φ): the spatial angular velocity of exp(φ̃) is T(φ) φ̇.
pub fn tangent(phi: &Vector3<f64>) -> Matrix3<f64> {
    let [a, b, ..] = coefficients(phi.norm());
    let p = skew(phi);
    Matrix3::identity() + p * a + p * p * b
}

/// The spatial angular velocity ω = T(φ) φ̇ and acceleration α = T(φ) φ̈ + Ṫ φ̇ of
/// R(t) = exp(φ̃(t)), from φ, φ̇ and φ̈.
pub fn angular_rates(
    phi: &Vector3<f64>,
    phi_dot: &Vector3<f64>,
    phi_ddot: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let [a, b, a1, b1] = coefficients(phi.norm());
    let p = skew(phi);
    let t = Matrix3::identity() + p * a + p * p * b;
    let cross = phi.cross(phi_dot);
    let rate = phi.dot(phi_dot);
    let t_dot_phi_dot =
        cross * (a1 * rate) + phi.cross(&cross) * (b1 * rate) + phi_dot.cross(&cross) * b;
    (t * phi_dot, t * phi_ddot + t_dot_phi_dot)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::{axial, from_rotation_vector, rotation_matrix};

    /// exp(φ̃) as a matrix (through the WM parameters).
    fn exp(phi: &Vector3<f64>) -> Matrix3<f64> {
        rotation_matrix(&from_rotation_vector(phi))
    }

    /// ω of exp(φ̃(t)) by central differences of R: ω̃ ≈ (R(t+h) − R(t−h))/(2h) Rᵀ.
    fn omega_fd(path: &dyn Fn(f64) -> Vector3<f64>, t: f64, h: f64) -> Vector3<f64> {
        let r_dot = (exp(&path(t + h)) - exp(&path(t - h))) / (2.0 * h);
        axial(&(r_dot * exp(&path(t)).transpose()))
    }

    #[test]
    fn rates_of_a_general_path_match_finite_differences_of_the_rotation() {
        // a path with the axis turning and angles from small to beyond π
        for (phi0, rate, acc) in [
            ([0.01, -0.02, 0.005], [0.3, 0.1, -0.2], [0.5, -1.0, 0.7]),
            ([0.4, -1.1, 0.6], [-0.7, 0.4, 1.3], [0.2, 0.9, -0.4]),
            ([2.0, 1.5, -1.0], [1.0, -0.5, 0.25], [-0.3, 0.6, 0.8]),
        ] {
            let (p0, p1, p2) = (Vector3::from(phi0), Vector3::from(rate), Vector3::from(acc));
            let path = move |t: f64| p0 + p1 * t + p2 * (0.5 * t * t);
            let t = 0.3;
            let (w, alpha) = angular_rates(&path(t), &(p1 + p2 * t), &p2);
            let h = 1e-5;
            let w_fd = omega_fd(&path, t, h);
            assert!((w - w_fd).norm() < 1e-8 * w.norm(), "ω {w} vs {w_fd}");
            // α by central differences of the closed-form ω (ω checked above)
            let omega_at = |t: f64| angular_rates(&path(t), &(p1 + p2 * t), &p2).0;
            let alpha_fd = (omega_at(t + h) - omega_at(t - h)) / (2.0 * h);
            assert!(
                (alpha - alpha_fd).norm() < 1e-7 * alpha.norm().max(1.0),
                "α {alpha} vs {alpha_fd}"
            );
            assert!((tangent(&path(t)) * (p1 + p2 * t) - w).norm() < 1e-15 * w.norm().max(1.0));
        }
    }

    #[test]
    fn series_and_closed_forms_agree_at_the_switch() {
        let below = coefficients(SERIES_ANGLE * (1.0 - 1e-12));
        let above = coefficients(SERIES_ANGLE * (1.0 + 1e-12));
        for (x, y) in below.iter().zip(&above) {
            assert!((x - y).abs() < 1e-11, "{below:?} vs {above:?}");
        }
    }

    #[test]
    fn about_a_fixed_axis_the_rates_are_the_angle_rates() {
        let n = Vector3::new(1.0, 2.0, -2.0) / 3.0;
        let (w, alpha) = angular_rates(&(n * 2.5), &(n * 0.7), &(n * -1.3));
        assert!((w - n * 0.7).norm() < 1e-15);
        assert!((alpha - n * -1.3).norm() < 1e-15);
    }
}
