//! Linear elastic materials as 6×6 matrices, and their rotation into the section frame.
//!
//! Internal strain order (the paper's, eq. 16): `[ε11, 2ε12, 2ε13, ε22, 2ε23, ε33]`,
//! stresses `[σ11, σ12, σ13, σ22, σ23, σ33]` in the same order, so that `σ = D ε` and the
//! energy density is `½ εᵀ D ε`. Axis 1 is the beam axis x1 (material axis 1 in the material frame).

use nalgebra::{Matrix3, Matrix6, Vector3};
use std::fmt;

/// The tensor component (i, j) of each internal index.
const PAIRS: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];

/// What is wrong with a material's constants.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialError {
    /// Which constant (e.g. `E`, `nu`, `G[2]`, `rho`).
    pub field: String,
    /// Why it was rejected, with the valid range.
    pub reason: String,
}

impl fmt::Display for MaterialError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.reason)
    }
}

impl std::error::Error for MaterialError {}

fn err(field: &str, reason: String) -> MaterialError {
    MaterialError {
        field: field.to_string(),
        reason,
    }
}

/// A homogeneous linear elastic material: stiffness in its own frame and density.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name (Gmsh physical group names refer to it).
    pub name: String,
    /// 6×6 stiffness in the material frame, internal order.
    pub stiffness: Matrix6<f64>,
    /// Mass density (kg/m³).
    pub density: f64,
}

impl Material {
    /// Isotropic material from Young's modulus `e`, Poisson's ratio `nu` and density `rho`.
    /// Valid ranges: E > 0, −1 < ν < ½, ρ ≥ 0.
    pub fn isotropic(name: &str, e: f64, nu: f64, rho: f64) -> Result<Self, MaterialError> {
        check_finite_positive("E", e)?;
        if !(nu > -1.0 && nu < 0.5) {
            return Err(err("nu", format!("must lie in (-1, 0.5), got {nu}")));
        }
        let g = e / (2.0 * (1.0 + nu));
        Self::orthotropic(name, [e, e, e], [g, g, g], [nu, nu, nu], rho)
    }

    /// Orthotropic material from engineering constants in the material frame:
    /// `e = [E1, E2, E3]`, `g = [G23, G13, G12]`, `nu = [ν23, ν13, ν12]` (νij = −εj/εi under σi).
    /// The compliance must be positive definite.
    pub fn orthotropic(
        name: &str,
        e: [f64; 3],
        g: [f64; 3],
        nu: [f64; 3],
        rho: f64,
    ) -> Result<Self, MaterialError> {
        for (i, &v) in e.iter().enumerate() {
            check_finite_positive(&format!("E[{}]", i + 1), v)?;
        }
        for (i, &v) in g.iter().enumerate() {
            check_finite_positive(&format!("G[{}]", i + 1), v)?;
        }
        for (i, &v) in nu.iter().enumerate() {
            if !v.is_finite() {
                return Err(err(
                    &format!("nu[{}]", i + 1),
                    format!("must be finite, got {v}"),
                ));
            }
        }
        if !(rho.is_finite() && rho >= 0.0) {
            return Err(err("rho", format!("must be finite and >= 0, got {rho}")));
        }
        let [e1, e2, e3] = e;
        let [g23, g13, g12] = g;
        let [nu23, nu13, nu12] = nu;
        // Compliance S in internal order; S is symmetric: S(11,22) = −ν12/E1, etc.
        let mut s = Matrix6::zeros();
        s[(0, 0)] = 1.0 / e1;
        s[(3, 3)] = 1.0 / e2;
        s[(5, 5)] = 1.0 / e3;
        s[(0, 3)] = -nu12 / e1;
        s[(3, 0)] = s[(0, 3)];
        s[(0, 5)] = -nu13 / e1;
        s[(5, 0)] = s[(0, 5)];
        s[(3, 5)] = -nu23 / e2;
        s[(5, 3)] = s[(3, 5)];
        s[(1, 1)] = 1.0 / g12;
        s[(2, 2)] = 1.0 / g13;
        s[(4, 4)] = 1.0 / g23;
        let normal = Matrix3::new(
            s[(0, 0)],
            s[(0, 3)],
            s[(0, 5)],
            s[(3, 0)],
            s[(3, 3)],
            s[(3, 5)],
            s[(5, 0)],
            s[(5, 3)],
            s[(5, 5)],
        );
        // Positive definiteness of the normal block, scaled to unit diagonal for robustness.
        let scale = Matrix3::from_diagonal(&Vector3::new(e1.sqrt(), e2.sqrt(), e3.sqrt()));
        let unit = scale * normal * scale;
        if unit.cholesky().is_none() {
            return Err(err(
                "nu",
                format!(
                    "the Poisson's ratios {nu:?} with moduli {e:?} give a compliance that is not \
                     positive definite (need νij² < Ei/Ej and 1 − ν12ν21 − ν23ν32 − ν13ν31 − \
                     2ν21ν32ν13 > 0)"
                ),
            ));
        }
        let stiffness = s
            .try_inverse()
            .ok_or_else(|| err("nu", "singular compliance".to_string()))?;
        Ok(Material {
            name: name.to_string(),
            stiffness: 0.5 * (stiffness + stiffness.transpose()),
            density: rho,
        })
    }

    /// The stiffness in a frame where the material axes are the columns of `axes`
    /// (material axis k = `axes.column(k)`, in section coordinates x1, x2, x3).
    pub fn rotated(&self, axes: &Matrix3<f64>) -> Matrix6<f64> {
        let t = strain_transformation(axes);
        t.transpose() * self.stiffness * t
    }
}

fn check_finite_positive(field: &str, v: f64) -> Result<(), MaterialError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(err(field, format!("must be finite and > 0, got {v}")))
    }
}

/// The 6×6 matrix `T` with `ε_material = T ε_section` (internal order, engineering shears),
/// for material axes given as the columns of `axes`: ε_m = axesᵀ ε_s axes as tensors.
pub fn strain_transformation(axes: &Matrix3<f64>) -> Matrix6<f64> {
    let mut t = Matrix6::zeros();
    for col in 0..6 {
        let (i, j) = PAIRS[col];
        let mut eps = Matrix3::zeros();
        // unit engineering strain: tensor component ½ for shears
        let v = if i == j { 1.0 } else { 0.5 };
        eps[(i, j)] = v;
        eps[(j, i)] = v;
        let em = axes.transpose() * eps * axes;
        for (row, &(a, b)) in PAIRS.iter().enumerate() {
            t[(row, col)] = if a == b { em[(a, b)] } else { 2.0 * em[(a, b)] };
        }
    }
    t
}

/// Material axes of a layer whose plane contains x1 and the in-plane tangent `t`, with
/// normal `n = x1 × t`, for a ply angle `angle` (radians) turning fibre axis 1 from x1 towards
/// `t` about `n`. Returns the axes as columns: [fibre, transverse in-plane, normal].
pub fn ply_axes(tangent: [f64; 2], angle: f64) -> Matrix3<f64> {
    let x1 = Vector3::new(1.0, 0.0, 0.0);
    let t = Vector3::new(0.0, tangent[0], tangent[1]).normalize();
    let n = x1.cross(&t);
    let (s, c) = angle.sin_cos();
    let a1 = c * x1 + s * t;
    let a2 = -s * x1 + c * t;
    Matrix3::from_columns(&[a1, a2, n])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isotropic_lame_constants() {
        let m = Material::isotropic("s", 210e9, 0.3, 7850.0).unwrap();
        let (e, nu) = (210e9, 0.3);
        let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        let mu = e / (2.0 * (1.0 + nu));
        let d = m.stiffness;
        assert!((d[(0, 0)] / (lambda + 2.0 * mu) - 1.0).abs() < 1e-12);
        assert!((d[(0, 3)] / lambda - 1.0).abs() < 1e-12);
        assert!((d[(1, 1)] / mu - 1.0).abs() < 1e-12);
        assert!((d[(4, 4)] / mu - 1.0).abs() < 1e-12);
        // isotropy: any rotation leaves D unchanged
        let axes = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
        assert!((m.rotated(&axes) - d).norm() / d.norm() < 1e-12);
    }

    #[test]
    fn orthotropic_compliance_round_trip() {
        let m = Material::orthotropic(
            "ply",
            [1.42e11, 9.8e9, 9.8e9],
            [4.8e9, 6.0e9, 6.0e9],
            [0.5, 0.42, 0.42],
            1600.0,
        )
        .unwrap();
        let s = m.stiffness.try_inverse().unwrap();
        assert!((s[(0, 0)] * 1.42e11 - 1.0).abs() < 1e-10);
        assert!((s[(0, 3)] * 1.42e11 + 0.42).abs() < 1e-10);
        assert!((s[(3, 5)] * 9.8e9 + 0.5).abs() < 1e-10);
        assert!((s[(4, 4)] * 4.8e9 - 1.0).abs() < 1e-10);
        assert!((s[(1, 1)] * 6.0e9 - 1.0).abs() < 1e-10);
    }

    #[test]
    fn rejects_bad_constants() {
        assert_eq!(
            Material::isotropic("a", -1.0, 0.3, 1.0).unwrap_err().field,
            "E"
        );
        assert_eq!(
            Material::isotropic("a", 1.0, 0.5, 1.0).unwrap_err().field,
            "nu"
        );
        // ν12² < E1/E2 violated: E1 = E2, ν12 = 1.2
        let e = Material::orthotropic("a", [1.0, 1.0, 1.0], [1.0; 3], [0.1, 0.1, 1.2], 1.0);
        assert_eq!(e.unwrap_err().field, "nu");
        assert!(Material::isotropic("a", 1.0, 0.3, f64::NAN).is_err());
    }

    #[test]
    fn ply_rotation_by_90_degrees_swaps_axes() {
        let m = Material::orthotropic(
            "p",
            [10.0, 2.0, 3.0],
            [1.0, 1.5, 2.5],
            [0.2, 0.25, 0.3],
            1.0,
        )
        .unwrap();
        let axes = ply_axes([1.0, 0.0], std::f64::consts::FRAC_PI_2);
        let d = m.rotated(&axes);
        // fibre now along x2: D(x2x2) = D_mat(11), D(x1x1) = D_mat(22), G(12) unchanged
        assert!((d[(3, 3)] - m.stiffness[(0, 0)]).abs() < 1e-12);
        assert!((d[(0, 0)] - m.stiffness[(3, 3)]).abs() < 1e-12);
        assert!((d[(1, 1)] - m.stiffness[(1, 1)]).abs() < 1e-12);
        // G13 of the section is the material's G23 after the swap
        assert!((d[(2, 2)] - m.stiffness[(4, 4)]).abs() < 1e-12);
    }
}
