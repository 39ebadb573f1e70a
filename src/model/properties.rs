//! The sectional properties of a model's section: from the VAM analysis of its mesh, or
//! derived from the matrices the model file gives.

use super::parts::{Section, SectionSource};
use crate::section::vam::{shear_center, tension_center, CLASSICAL_IN_6};
use crate::section::{analyze, SectionError, SectionProperties};
use nalgebra::{Matrix4, Matrix6};

impl Section {
    /// The section's properties. A meshed section is analysed (`section::analyze`); for a
    /// section given by its matrices see [`from_matrices`].
    pub fn properties(&self) -> Result<SectionProperties, SectionError> {
        match &self.source {
            SectionSource::Mesh { mesh, materials } => {
                Ok(analyze(mesh, materials)?.properties().clone())
            }
            SectionSource::Direct { stiffness, mass } => from_matrices(stiffness, mass),
        }
    }
}

/// The properties of a section given by its Timoshenko `stiffness` C* (positive definite)
/// and its `mass` M*:
/// - classical stiffness: the inverse of the [γ11, κ1, κ2, κ3] block of the compliance
///   S = C*⁻¹ (for a VAM section that block is exactly the classical compliance A⁻¹, since
///   C* = [[X, Y], [Yᵀ, G]] with X − Y G⁻¹ Yᵀ = A);
/// - tension centre from that block, shear centre from S ([`tension_center`],
///   [`shear_center`]);
/// - mass per length `m = M*[0][0]`; mass centre from the translation–rotation coupling
///   `M*[0..3][3..6] = η̃ᵀ`, `η = m (0, x2, x3)`: `x2 = −M*[0][5] / m`, `x3 = M*[0][4] / m`
///   (the origin when m = 0);
/// - area: not known, NaN.
pub fn from_matrices(
    stiffness: &Matrix6<f64>,
    mass: &Matrix6<f64>,
) -> Result<SectionProperties, SectionError> {
    let singular = || SectionError::Solve("the given stiffness is singular".to_string());
    let compliance = stiffness.try_inverse().ok_or_else(singular)?;
    let classical_compliance =
        Matrix4::from_fn(|i, j| compliance[(CLASSICAL_IN_6[i], CLASSICAL_IN_6[j])]);
    let classical = classical_compliance.try_inverse().ok_or_else(singular)?;
    let m = mass[(0, 0)];
    let mass_center = if m > 0.0 {
        [-mass[(0, 5)] / m, mass[(0, 4)] / m]
    } else {
        [0.0, 0.0]
    };
    Ok(SectionProperties {
        stiffness: *stiffness,
        classical: 0.5 * (classical + classical.transpose()),
        mass: *mass,
        mass_per_length: m,
        area: f64::NAN,
        mass_center,
        tension_center: tension_center(&classical_compliance),
        shear_center: shear_center(stiffness),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::section::generate::{layered_rectangle, Layer};
    use crate::section::{ElementKind, Material};

    /// Given the matrices of an analysed section, the derived properties are the analysed ones.
    #[test]
    fn matrices_of_an_analysed_section_give_back_its_properties() {
        let materials = [
            Material::isotropic("a", 2e11, 0.3, 7800.0).unwrap(),
            Material::orthotropic(
                "ply",
                [1.4e11, 1e10, 1e10],
                [4e9, 6e9, 6e9],
                [0.5, 0.3, 0.3],
                1600.0,
            )
            .unwrap(),
        ];
        let layer = |material, thickness, angle: f64| Layer {
            material,
            thickness,
            elements: 2,
            angle: angle.to_radians(),
        };
        let layers = [layer(0, 0.01, 0.0), layer(1, 0.02, 30.0)];
        let mesh = layered_rectangle(0.05, 4, &layers, ElementKind::Q8);
        let section = Section {
            name: "s".into(),
            source: SectionSource::Mesh {
                mesh,
                materials: materials.to_vec(),
            },
        };
        let p = section.properties().unwrap();
        let d = from_matrices(&p.stiffness, &p.mass).unwrap();
        let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-8 * scale;
        let scale = p.classical.abs().max();
        for i in 0..4 {
            for j in 0..4 {
                let s = (p.classical[(i, i)] * p.classical[(j, j)]).sqrt();
                assert!(close(
                    d.classical[(i, j)],
                    p.classical[(i, j)],
                    s.max(1e-12 * scale)
                ));
            }
        }
        let size = 0.05;
        for (a, b) in [
            (d.mass_center, p.mass_center),
            (d.tension_center, p.tension_center),
            (d.shear_center, p.shear_center),
        ] {
            assert!(
                close(a[0], b[0], size) && close(a[1], b[1], size),
                "{a:?} {b:?}"
            );
        }
        // the layup is not symmetric: the centres are off the reference line
        assert!(p.mass_center[1].abs() > 1e-3 && p.tension_center[1].abs() > 1e-3);
        assert_eq!(d.mass_per_length, p.mass_per_length);
        assert!(d.area.is_nan());
    }
}
