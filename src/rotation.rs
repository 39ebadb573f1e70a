//! Finite rotations parametrised by Wiener–Milenković parameters, the conformal rotation
//! vector `c = 4 tan(φ/4) n̄` (Wang 2015 §3, Bauchau, *Flexible Multibody Dynamics*, ch. 13).
//!
//! Notation: `ṽ` is the skew matrix of `v` (`ṽ u = v × u`), `φ` the rotation angle, `n̄` the
//! unit axis, `q = (q₀, q⃗)` the unit quaternion (Euler parameters) `q₀ = cos(φ/2)`,
//! `q⃗ = sin(φ/2) n̄`. Every formula below is derived from the quaternion by the scalings
//!
//! ```text
//! c₀ = 2 − cᵀc/8,   Δ(c) = 4 − c₀ = 2 + cᵀc/8 ≥ 2,
//! q₀ = c₀/Δ,        q⃗ = c/Δ,              (so q₀² + q⃗ᵀq⃗ = 1 ⇔ c₀² + cᵀc = Δ²)
//! c  = 4 q⃗/(1 + q₀)                       (tan(φ/4) = sin(φ/2)/(1 + cos(φ/2))).
//! ```
//!
//! Every finite `c` is a valid rotation; `|c| ≤ 4` ⇔ `|φ| ≤ π` ⇔ `q₀ ≥ 0`. The functions that
//! *produce* parameters (`from_matrix`, `from_quaternion`, `from_rotation_vector`, `compose`,
//! `relative`, `compose_inverse`, `rescale`) always return `|c| ≤ 4`, so that the singularity
//! at `φ = 2π` (`|c| → ∞`) is never approached. The "shadow" of `c`, `c' = −16 c/|c|²`, is the
//! same rotation as `c` (angle `φ − 2π` about `n̄`, since `4 tan(φ/4 − π/2) = −16/(4 tan(φ/4))`).
//!
//! Angular velocities: the spatial (inertial-frame) one is `ω̃ = Ṙ Rᵀ`, `ω = H(c) ċ` (Wang 2015,
//! eq. 34, written there for the incremental parameters `Δc`); the material one is
//! `ω̃* = Rᵀ Ṙ`, `ω* = Rᵀ ω = H(c)ᵀ ċ`.

use nalgebra::{Matrix3, RealField, Vector3};
use std::f64::consts::{PI, TAU};

mod exponential;

pub use exponential::{angular_rates, tangent};

/// Up to this `x² = (|c|/4)²` or `(φ/4)²` (x ≤ 1/8: a node's rotation over a step, a rotation
/// increment), `atan(x)/x` and `tan(x)/x` are their Taylor series to `x¹⁶` (Horner in `x²`;
/// the first term left out is below 3e-18 there, under half an ulp), without the square
/// root, the library call and the division.
const SERIES_LIMIT_SQ: f64 = 1.0 / 64.0;

/// `atan(x)/x = Σ (−1)ᵏ x²ᵏ/(2k + 1)` for `x² ≤` [`SERIES_LIMIT_SQ`].
fn atan_over_x(x2: f64) -> f64 {
    const C: [f64; 9] = [
        1.0,
        -1.0 / 3.0,
        1.0 / 5.0,
        -1.0 / 7.0,
        1.0 / 9.0,
        -1.0 / 11.0,
        1.0 / 13.0,
        -1.0 / 15.0,
        1.0 / 17.0,
    ];
    C.iter().rev().fold(0.0, |acc, &c| acc * x2 + c)
}

/// `tan(x)/x = 1 + x²/3 + 2x⁴/15 + 17x⁶/315 + …` (the Bernoulli-number series) for
/// `x² ≤` [`SERIES_LIMIT_SQ`].
fn tan_over_x(x2: f64) -> f64 {
    const C: [f64; 8] = [
        1.0,
        1.0 / 3.0,
        2.0 / 15.0,
        17.0 / 315.0,
        62.0 / 2835.0,
        1382.0 / 155_925.0,
        21_844.0 / 6_081_075.0,
        929_569.0 / 638_512_875.0,
    ];
    C.iter().rev().fold(0.0, |acc, &c| acc * x2 + c)
}

/// Below this rotation angle a rotation is treated as the identity by the unwrapper, so that the
/// (noise-dominated) axis of a near-identity rotation is replaced by the previous axis; √ε.
const UNWRAP_IDENTITY_ANGLE: f64 = 1.5e-8;

/// The constant `x` in the scalar type `T` (f64, or a dual number for exact derivatives).
#[inline]
fn k<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Skew-symmetric matrix `ṽ` of `v`, such that `ṽ u = v × u`:
///
/// ```text
///       ⎡  0  −v₃   v₂ ⎤
/// ṽ  =  ⎢  v₃   0  −v₁ ⎥
///       ⎣ −v₂   v₁   0 ⎦
/// ```
pub fn skew<T: RealField + Copy>(v: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -v.z, v.y, v.z, z, -v.x, -v.y, v.x, z)
}

/// Axial vector of the skew-symmetric part of `m`, the inverse of [`skew`]:
/// `axial(M) = ½ (M₃₂ − M₂₃, M₁₃ − M₃₁, M₂₁ − M₁₂)`, so `axial(ṽ) = v` and
/// `axial(M) = axial(½(M − Mᵀ))`.
pub fn axial(m: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    )
}

/// Scalar parameter `c₀ = 2 − cᵀc/8` (equal to `2(1 − tan²(φ/4))`).
pub fn c0<T: RealField + Copy>(c: &Vector3<T>) -> T {
    k::<T>(2.0) - c.norm_squared() / k(8.0)
}

/// `Δ(c) = 4 − c₀ = 2 + cᵀc/8 = 2(1 + tan²(φ/4))`, never below 2.
fn delta<T: RealField + Copy>(c: &Vector3<T>) -> T {
    k::<T>(4.0) - c0(c)
}

/// Rotation angle `φ = 4 atan(|c|/4)` in `[0, 2π)`; it is `≤ π` exactly when `|c| ≤ 4`.
pub fn rotation_angle(c: &Vector3<f64>) -> f64 {
    4.0 * (c.norm() / 4.0).atan()
}

/// Rotation tensor of the Wiener–Milenković parameters `c`:
///
/// ```text
/// R(c) = I + 2 (c₀ c̃ + c̃ c̃) / (4 − c₀)²
/// ```
///
/// Derivation: `R = I + 2 q₀ q̃ + 2 q̃ q̃` (Euler–Rodrigues, using `q₀² + q⃗ᵀq⃗ = 1`) with
/// `q₀ = c₀/Δ`, `q⃗ = c/Δ`, `Δ = 4 − c₀`. Orthogonal with det = 1 for every finite `c`.
///
/// Evaluated entry by entry with `c̃ c̃ = c cᵀ − cᵀc I` (no matrix products):
/// `R = (1 − f cᵀc) I + f (c cᵀ + c₀ c̃)`, `f = 2/Δ²`.
///
/// # Example
///
/// A quarter turn about i3 is `c = 4 tan(π/8) i3`; it takes i1 to i2:
///
/// ```
/// use beamfmu::rotation::rotation_matrix;
/// use nalgebra::Vector3;
///
/// let c = Vector3::new(0.0, 0.0, 4.0 * (std::f64::consts::PI / 8.0).tan());
/// let i2 = rotation_matrix(&c) * Vector3::x();
/// assert!((i2 - Vector3::y()).norm() < 1e-15);
/// ```
pub fn rotation_matrix<T: RealField + Copy>(c: &Vector3<T>) -> Matrix3<T> {
    let cc = c.norm_squared();
    let c0 = k::<T>(2.0) - cc / k(8.0);
    let d = k::<T>(2.0) + cc / k(8.0);
    let f = k::<T>(2.0) / (d * d);
    let diag = T::one() - f * cc;
    let (x, y, z) = (c.x, c.y, c.z);
    let (fx, fy, fz) = (f * x, f * y, f * z);
    let (sx, sy, sz) = (fx * c0, fy * c0, fz * c0);
    Matrix3::new(
        diag + fx * x,
        fx * y - sz,
        fx * z + sy,
        fx * y + sz,
        diag + fy * y,
        fy * z - sx,
        fx * z - sy,
        fy * z + sx,
        diag + fz * z,
    )
}

/// Unit quaternion `[q₀, q₁, q₂, q₃]` of the rotation matrix `r` by Shepperd's method, with the
/// convention `q₀ ≥ 0`.
///
/// From `R = (2q₀² − 1) I + 2 q⃗q⃗ᵀ + 2 q₀ q̃`: `tr R = 4q₀² − 1`, `Rᵢᵢ = 2qᵢ² + 2q₀² − 1`,
/// `R₃₂ − R₂₃ = 4q₀q₁` (and cyclic), `R₁₂ + R₂₁ = 4q₁q₂` (and cyclic). The largest of
/// `{tr R, R₁₁, R₂₂, R₃₃}` picks the largest `|qᵢ|`, computed from a square root bounded away
/// from zero; the others follow by division. The result is normalised, so a slightly
/// non-orthogonal `r` yields a unit quaternion nearby.
pub fn quaternion_from_matrix(r: &Matrix3<f64>) -> [f64; 4] {
    let tr = r.trace();
    let diag = [r[(0, 0)], r[(1, 1)], r[(2, 2)]];
    // Antisymmetric parts 4 q₀ qᵢ and symmetric off-diagonal parts 4 qᵢ qⱼ.
    let a = [
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ];
    let s01 = r[(0, 1)] + r[(1, 0)];
    let s02 = r[(0, 2)] + r[(2, 0)];
    let s12 = r[(1, 2)] + r[(2, 1)];
    let imax = (0..3).fold(0, |best, i| if diag[i] > diag[best] { i } else { best });
    let q = if tr >= diag[imax] {
        let f = 2.0 * (1.0 + tr).sqrt(); // 4 q₀
        [f / 4.0, a[0] / f, a[1] / f, a[2] / f]
    } else {
        let f = 2.0 * (1.0 + 2.0 * diag[imax] - tr).sqrt(); // 4 q_imax
        match imax {
            0 => [a[0] / f, f / 4.0, s01 / f, s02 / f],
            1 => [a[1] / f, s01 / f, f / 4.0, s12 / f],
            _ => [a[2] / f, s02 / f, s12 / f, f / 4.0],
        }
    };
    let sign = if q[0] < 0.0 { -1.0 } else { 1.0 };
    let n = sign / q.iter().map(|x| x * x).sum::<f64>().sqrt();
    [q[0] * n, q[1] * n, q[2] * n, q[3] * n]
}

/// Wiener–Milenković parameters of the rotation matrix `r`, with `|c| ≤ 4` (`|φ| ≤ π`).
///
/// Quaternion extraction by Shepperd's method ([`quaternion_from_matrix`], `q₀ ≥ 0`), then
/// `c = 4 q⃗/(1 + q₀)`; the denominator is ≥ 1, so this is robust up to and including `φ = π`.
pub fn from_matrix(r: &Matrix3<f64>) -> Vector3<f64> {
    from_quaternion(&quaternion_from_matrix(r))
}

/// Unit quaternion `[q₀, q₁, q₂, q₃]` of `c`, with the convention `q₀ ≥ 0` (`|φ| ≤ π`).
///
/// `q₀ = c₀/Δ`, `q⃗ = c/Δ`, `Δ = 4 − c₀`; for a shadow parameter `|c| > 4` this gives `q₀ < 0`
/// and the sign of the whole quaternion is flipped (`q` and `−q` are the same rotation).
pub fn to_quaternion(c: &Vector3<f64>) -> [f64; 4] {
    let cz = c0(c);
    let sign = if cz < 0.0 { -1.0 } else { 1.0 };
    let s = sign / delta(c);
    [cz * s, c.x * s, c.y * s, c.z * s]
}

/// Wiener–Milenković parameters of the quaternion `q = [q₀, q₁, q₂, q₃]`, with `|c| ≤ 4`.
///
/// `c = 4 q⃗/(|q| + q₀)` after choosing the sign of `q` so that `q₀ ≥ 0`; the division by `|q|`
/// makes the result independent of the quaternion's scaling (a non-unit `q` is normalised).
/// The zero quaternion, which is no rotation at all, is mapped to `c = 0`.
pub fn from_quaternion(q: &[f64; 4]) -> Vector3<f64> {
    let v = Vector3::new(q[1], q[2], q[3]);
    let norm = (q[0] * q[0] + v.norm_squared()).sqrt();
    let den = norm + q[0].abs();
    if den > 0.0 {
        let sign = if q[0] < 0.0 { -1.0 } else { 1.0 };
        v * (4.0 * sign / den)
    } else {
        Vector3::zeros()
    }
}

/// Rotation vector `θ = φ n̄` of `c`: `θ = c · 4 atan(|c|/4)/|c|`.
///
/// `|θ| ≤ π` when `|c| ≤ 4`; a shadow parameter (`|c| > 4`) gives the equivalent rotation
/// vector with `π < |θ| < 2π` (use [`rescale`] first, or [`wrap_rotation_vector`] after, to get
/// `|θ| ≤ π`). Up to `|c| = 1/2`, `atan(x)/x` (`x = |c|/4`) is its series.
pub fn to_rotation_vector(c: &Vector3<f64>) -> Vector3<f64> {
    let x2 = c.norm_squared() / 16.0;
    let factor = if x2 <= SERIES_LIMIT_SQ {
        atan_over_x(x2)
    } else {
        let x = x2.sqrt();
        x.atan() / x
    };
    c * factor
}

/// Wiener–Milenković parameters of the rotation vector `θ = φ n̄`, with `|c| ≤ 4`.
///
/// The angle is first wrapped to `φ' = φ − 2πk ∈ (−π, π]` (same rotation), then
/// `c = 4 tan(φ'/4) n̄ = θ · 4 tan(φ'/4)/φ`; up to `φ = 1/2`, `tan(x)/x` (`x = φ/4`) is its
/// series.
/// Any finite `θ` is accepted, e.g. `θ = 2π n̄` gives `c = 0`.
pub fn from_rotation_vector(theta: &Vector3<f64>) -> Vector3<f64> {
    let x2 = theta.norm_squared() / 16.0;
    if x2 <= SERIES_LIMIT_SQ {
        return theta * tan_over_x(x2);
    }
    let phi = theta.norm();
    theta * (4.0 * (wrap_angle(phi) / 4.0).tan() / phi)
}

/// Angles up to this are not wrapped: π plus a few ulps, so that `|θ| = π` computed from a
/// unit axis with round-off keeps its sign (the result then has `|c| ≤ 4 + 1e-14`).
const PI_WITH_SLACK: f64 = PI * (1.0 + 4.0 * f64::EPSILON);

/// `φ − 2πk ∈ (−π, π]` for an angle `φ ≥ 0`, with `k = ⌈(φ − π)/2π⌉` (`k = 0` up to
/// [`PI_WITH_SLACK`]).
fn wrap_angle(phi: f64) -> f64 {
    if phi <= PI_WITH_SLACK {
        phi
    } else {
        phi - TAU * ((phi - PI) / TAU).ceil()
    }
}

/// The equivalent rotation vector with `|θ| ≤ π`: `θ' = (φ − 2πk) n̄`, `φ − 2πk ∈ (−π, π]`.
pub fn wrap_rotation_vector(theta: &Vector3<f64>) -> Vector3<f64> {
    let phi = theta.norm();
    if phi <= PI_WITH_SLACK {
        *theta
    } else {
        theta * (wrap_angle(phi) / phi)
    }
}

/// The same rotation with `|c| ≤ 4` (`|φ| ≤ π`): a parameter beyond 4 is replaced by its shadow
/// `c' = −16 c/|c|²` (angle `φ − 2π` about the same axis; in quaternions, `q → −q`).
pub fn rescale(c: &Vector3<f64>) -> Vector3<f64> {
    let s = c.norm_squared();
    if s > 16.0 {
        c * (-16.0 / s)
    } else {
        *c
    }
}

/// Inverse rotation: `R(−c) = R(c)ᵀ` (the `c̃` term of [`rotation_matrix`] changes sign, the
/// `c̃ c̃` term does not).
pub fn inverse<T: RealField + Copy>(c: &Vector3<T>) -> Vector3<T> {
    -c
}

/// Parameters of the composed rotation `R(c) = R(c₂) R(c₁)` (first `c₁`, then `c₂` in the
/// spatial frame), with `|c| ≤ 4`.
///
/// Quaternion product `q = q₂ q₁`: `q₀ = q₂₀q₁₀ − q⃗₂ᵀq⃗₁`, `q⃗ = q₂₀q⃗₁ + q₁₀q⃗₂ + q⃗₂ × q⃗₁`.
/// Substituting `qᵢ = (cᵢ₀, cᵢ)/Δᵢ` and `c = ±4 q⃗/(1 ± q₀)`:
///
/// ```text
/// s = c₁₀ c₂₀ − c₂ᵀc₁        (∝ q₀, the cosine of half the composed angle)
/// c = 4 sgn(s) (c₂₀ c₁ + c₁₀ c₂ + c̃₂ c₁) / (Δ₁ Δ₂ + |s|),   Δᵢ = 4 − cᵢ₀
/// ```
///
/// With `s ≥ 0` this is Bauchau's composition formula; when the composed angle exceeds π
/// (`s < 0`) the formula with `|s|` and the sign flip gives the shadow parameters directly, so
/// the result always has `|c| ≤ 4`. The denominator is ≥ 4: the formula is singular nowhere and
/// accepts shadow inputs as well.
pub fn compose<T: RealField + Copy>(c2: &Vector3<T>, c1: &Vector3<T>) -> Vector3<T> {
    let (a0, b0) = (c0(c2), c0(c1));
    let s = a0 * b0 - c2.dot(c1);
    let four = k::<T>(4.0);
    let (s_abs, sign) = if s < T::zero() {
        (-s, -four)
    } else {
        (s, four)
    };
    let den = (four - a0) * (four - b0) + s_abs;
    let num = c1 * a0 + c2 * b0 + c2.cross(c1);
    num * (sign / den)
}

/// Parameters of the relative rotation `R(c_a)ᵀ R(c_b)` (the rotation from frame `a` to frame
/// `b`, expressed in frame `a`): `compose(−c_a, c_b)`. Undoes `compose` from the left:
/// `relative(c₂, compose(c₂, c₁)) = c₁`.
pub fn relative<T: RealField + Copy>(c_a: &Vector3<T>, c_b: &Vector3<T>) -> Vector3<T> {
    compose(&inverse(c_a), c_b)
}

/// Parameters of `R(c_a) R(c_b)ᵀ`: `compose(c_a, −c_b)`. Undoes `compose` from the right:
/// `compose_inverse(compose(c₂, c₁), c₁) = c₂`.
pub fn compose_inverse<T: RealField + Copy>(c_a: &Vector3<T>, c_b: &Vector3<T>) -> Vector3<T> {
    compose(c_a, &inverse(c_b))
}

/// Tangent operator `H(c)` mapping parameter rates to the spatial angular velocity,
/// `ω = H(c) ċ` with `ω̃ = Ṙ Rᵀ` (Wang 2015, eq. 34):
///
/// ```text
/// H(c) = 2/Δ² (c₀ I + c̃ + c cᵀ/4),   Δ = 4 − c₀
/// ```
///
/// Derivation: `ω = 2 (q₀ q̇⃗ − q̇₀ q⃗ + q⃗ × q̇⃗)` (from `q̇ = ½ ω q`), with `q₀ = c₀/Δ`, `q⃗ = c/Δ`,
/// `ċ₀ = −cᵀċ/4 = −Δ̇`. Then `q₀ q̇⃗ − q̇₀ q⃗ = (c₀ ċ − ċ₀ c)/Δ²` and `q⃗ × q̇⃗ = c̃ ċ/Δ²`.
/// `H(0) = I`. The material angular velocity (`ω̃* = Rᵀ Ṙ`) is `ω* = Rᵀ H ċ = H(c)ᵀ ċ`,
/// i.e. `R(c) H(c)ᵀ = H(c)` (from `ω* = 2 (q₀ q̇⃗ − q̇₀ q⃗ − q⃗ × q̇⃗)`).
pub fn h_matrix<T: RealField + Copy>(c: &Vector3<T>) -> Matrix3<T> {
    let d = delta(c);
    (Matrix3::identity() * c0(c) + skew(c) + (c * c.transpose()) / k::<T>(4.0))
        * (k::<T>(2.0) / (d * d))
}

/// Inverse of the tangent operator, `ċ = H(c)⁻¹ ω`:
///
/// ```text
/// H(c)⁻¹ = ½ (c₀ I − c̃ + c cᵀ/4) = (Δ²/4) H(c)ᵀ
/// ```
///
/// Check: `c̃` commutes with `A = c₀ I + c cᵀ/4`, so `(A + c̃)(A − c̃) = A² − c̃c̃
/// = (c₀² + cᵀc) I + c cᵀ (c₀/2 + cᵀc/16 − 1) = Δ² I`. Defined for every finite `c`.
pub fn h_inverse(c: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * c0(c) - skew(c) + c * c.transpose() / 4.0) * 0.5
}

/// Directional derivative of the tangent operator: the Jacobian `∂(H(c) a)/∂c` of the map
/// `c ↦ H(c) a` for a fixed vector `a`:
///
/// ```text
/// ∂(H a)/∂c = −(H a) cᵀ/(2Δ) + 2/Δ² (−ã + (c aᵀ − a cᵀ)/4 + (cᵀa/4) I)
/// ```
///
/// From `H a = (2/Δ²) g`, `g = c₀ a + c × a + c (cᵀa)/4`, with `∂Δ/∂c = cᵀ/4`,
/// `∂c₀/∂c = −cᵀ/4`, `∂(c × a)/∂c = −ã`, `∂(c cᵀa)/∂c = c aᵀ + (cᵀa) I`.
pub fn h_derivative(c: &Vector3<f64>, a: &Vector3<f64>) -> Matrix3<f64> {
    let d = delta(c);
    let ha = h_matrix(c) * a;
    let dg = -skew(a)
        + (c * a.transpose() - a * c.transpose()) / 4.0
        + Matrix3::identity() * (c.dot(a) / 4.0);
    -(ha * c.transpose()) / (2.0 * d) + dg * (2.0 / (d * d))
}

/// The rotation vector equivalent to the parameters `c_new` that is closest to `prev_theta`,
/// giving a continuous rotation vector `θ = φ n̄` (with `|θ|` unbounded) along a path of small
/// steps; e.g. a rotation about a fixed axis going from 0 to 2π reads 2π at the end.
///
/// With `θ₀ = φ₀ n̄₀`, `|φ₀| ≤ π`, the rotation vectors of the same rotation are
/// `(φ₀ + 2πk) n̄₀`, `k ∈ ℤ`; `|(φ₀ + 2πk) n̄₀ − θ_prev|` is smallest for
/// `k = round((n̄₀ᵀθ_prev − φ₀)/2π)`.
///
/// Near the identity (`φ₀` below √ε ≈ 1.5e-8) the axis `n̄₀` of `c_new` is dominated by
/// round-off while every `2πk m̄` is the identity; there `θ = θ₀ + 2πk m̄` with `m̄` the axis of
/// `θ_prev` and `k = round(|θ_prev|/2π)` (the rotation it represents is off by at most φ₀).
/// This is the intrinsic singularity of the rotation vector at `|θ| = 2πk`, k ≠ 0.
///
/// `|θ|` keeps growing turn after turn only for paths that pass through (or very near) the
/// identity along their axis, such as rotations about a fixed axis. A path passing *beside* the
/// identity makes the continuous vector sweep quickly around the sphere `|θ| ≈ 2πk`, after which
/// `|θ|` decreases again (the number of turns is not a topological invariant of a path of
/// rotations); steps near that sphere may then jump.
pub fn unwrap_parameters(prev_theta: &Vector3<f64>, c_new: &Vector3<f64>) -> Vector3<f64> {
    let theta0 = to_rotation_vector(&rescale(c_new));
    let phi0 = theta0.norm();
    if phi0 < UNWRAP_IDENTITY_ANGLE {
        let p = prev_theta.norm();
        let k = (p / TAU).round();
        return if k > 0.0 {
            theta0 + prev_theta * (TAU * k / p)
        } else {
            theta0
        };
    }
    let axis = theta0 / phi0;
    let k = ((axis.dot(prev_theta) - phi0) / TAU).round();
    axis * (phi0 + TAU * k)
}

/// [`unwrap_parameters`] for a rotation matrix: the rotation vector of `r_new` closest to
/// `prev_theta`.
pub fn unwrap_rotation_vector(prev_theta: &Vector3<f64>, r_new: &Matrix3<f64>) -> Vector3<f64> {
    unwrap_parameters(prev_theta, &from_matrix(r_new))
}

/// The change δθ of a rotation vector θ (R = exp(θ̃), any magnitude, e.g. an unwrapped
/// one) for a spatial rotation increment δψ (δR Rᵀ = δψ̃): δψ = T(θ) δθ with the tangent
/// operator T(θ) = I + (1 − cos φ)/φ² θ̃ + (φ − sin φ)/φ³ θ̃², φ = |θ|, whose inverse is
///
/// ```text
/// T(θ)⁻¹ = I − ½ θ̃ + (1 − (φ/2) cot(φ/2))/φ² θ̃²
/// ```
///
/// (check: T T⁻¹ = I using θ̃³ = −φ² θ̃). Near φ = 0 the coefficient is 1/12 + φ²/720; it is
/// singular at φ = 2πk, k ≠ 0, the rotation vector's own singularity.
pub fn rotation_vector_increment(theta: &Vector3<f64>, dpsi: &Vector3<f64>) -> Vector3<f64> {
    let phi = theta.norm();
    let coefficient = if phi < 1e-4 {
        1.0 / 12.0 + phi * phi / 720.0
    } else {
        let half = 0.5 * phi;
        (1.0 - half * half.cos() / half.sin()) / (phi * phi)
    };
    let t = skew(theta);
    dpsi - t * dpsi * 0.5 + t * (t * dpsi) * coefficient
}

/// Keeps a continuous rotation vector along a path of rotations (see [`unwrap_parameters`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RotationVectorUnwrapper {
    theta: Vector3<f64>,
}

impl RotationVectorUnwrapper {
    /// Starts the path at the rotation vector `theta` (any magnitude).
    pub fn new(theta: Vector3<f64>) -> Self {
        Self { theta }
    }

    /// The current continuous rotation vector.
    pub fn theta(&self) -> Vector3<f64> {
        self.theta
    }

    /// Advances to the rotation with parameters `c` and returns its continuous rotation vector.
    pub fn update(&mut self, c: &Vector3<f64>) -> Vector3<f64> {
        self.theta = unwrap_parameters(&self.theta, c);
        self.theta
    }

    /// Advances to the rotation matrix `r` and returns its continuous rotation vector.
    pub fn update_matrix(&mut self, r: &Matrix3<f64>) -> Vector3<f64> {
        self.update(&from_matrix(r))
    }
}

#[cfg(test)]
mod tests;
