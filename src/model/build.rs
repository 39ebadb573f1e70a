//! Puts the checked parts together: materials, and sections (meshes generated or read, or
//! matrices given); the beam and what is on it come from [`attach`](super::attach). This is
//! where material names are resolved.

use super::attach::on_beam;
use super::error::{Checked, Fault};
use super::mesh_file;
use super::names::find;
use super::parts::{Section, SectionSource};
use super::schema::{Constants, MaterialEntry, ModelFile};
use super::shape::{section_shape, Layup, Shape};
use super::validate::{check_names, solver};
use super::{Locator, Model};
use crate::section::generate::{self, BoxWalls, Layer};
use crate::section::Material;
use std::path::Path;

/// The model of `file`, whose relative paths start at `base_dir`. The model keeps `locator`
/// to locate the errors of later stages.
pub(crate) fn build(file: &ModelFile, base_dir: &Path, locator: Locator) -> Checked<Model> {
    check_names(file)?;
    let materials = file
        .material
        .iter()
        .enumerate()
        .map(|(i, m)| material(&format!("material[{}]", i + 1), m))
        .collect::<Checked<Vec<_>>>()?;
    let sections = file
        .section
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let key = format!("section[{}]", i + 1);
            let source = section_source(&key, section_shape(&key, s)?, &materials, base_dir)?;
            Ok(Section {
                name: s.name.clone(),
                source,
            })
        })
        .collect::<Checked<Vec<_>>>()?;
    let solver = solver(&file.solver)?;
    let parts = on_beam(file, &sections)?;
    Ok(Model {
        name: file.model.name.clone(),
        description: file.model.description.clone(),
        materials,
        sections,
        beam: parts.beam,
        nodes: parts.nodes,
        supports: parts.supports,
        loads: parts.loads,
        distributed_loads: parts.distributed_loads,
        rigid_bodies: parts.rigid_bodies,
        springs: parts.springs,
        revolutes: parts.revolutes,
        sensors: parts.sensors,
        strain_points: parts.strain_points,
        energy: file.energy.as_ref().map(|e| e.name.clone()),
        solver,
        initial: super::joints::initial(file.initial.as_ref())?,
        locator,
    })
}

/// An isotropic material (numbers `E`, `nu`) or an orthotropic one (arrays `E`, `G`, `nu`);
/// the constructors' range checks are reported at the constant they name.
fn material(key: &str, m: &MaterialEntry) -> Checked<Material> {
    let made = match (m.e, m.nu, m.g) {
        (Constants::One(e), Constants::One(nu), None) => Material::isotropic(&m.name, e, nu, m.rho),
        (Constants::Three(e), Constants::Three(nu), Some(g)) => {
            Material::orthotropic(&m.name, e, g, nu, m.rho)
        }
        (Constants::One(_), Constants::One(_), Some(_)) => {
            return Err(Fault::new(
                format!("{key}.G"),
                "`G` is for orthotropic materials (E, G and nu arrays of 3); an isotropic \
                 material's shear modulus is E / (2 (1 + nu))",
            ))
        }
        (Constants::Three(_), Constants::Three(_), None) => {
            return Err(Fault::new(
                format!("{key}.G"),
                "an orthotropic material needs `G = [G23, G13, G12]`",
            ))
        }
        (Constants::One(_), Constants::Three(_), _)
        | (Constants::Three(_), Constants::One(_), _) => {
            return Err(Fault::new(
                format!("{key}.nu"),
                "give `E` and `nu` both as numbers (isotropic) or both as arrays of 3 \
                 (orthotropic)",
            ))
        }
    };
    made.map_err(|e| Fault::new(format!("{key}.{}", e.field), e.reason))
}

/// The mesh (generated or read, then validated) or the matrices of a section.
fn section_source(
    key: &str,
    shape: Shape<'_>,
    materials: &[Material],
    base_dir: &Path,
) -> Checked<SectionSource> {
    let material = |key: String, name: &str| find(&key, "material", name, materials, |m| &m.name);
    let layers = |layup: &Layup<'_>| {
        layup
            .layers
            .iter()
            .enumerate()
            .map(|(j, l)| {
                Ok(Layer {
                    material: material(format!("{}[{}].material", layup.key, j + 1), &l.material)?,
                    thickness: l.thickness,
                    elements: l.n,
                    angle: l.angle.to_radians(),
                })
            })
            .collect::<Checked<Vec<_>>>()
    };
    let (mesh, what) = match shape {
        Shape::Direct { stiffness, mass } => return Ok(SectionSource::Direct { stiffness, mass }),
        Shape::Layered {
            width,
            nx,
            layup,
            kind,
        } => (
            generate::layered_rectangle(width, nx, &layers(&layup)?, kind),
            "rectangle",
        ),
        Shape::Homogeneous {
            width,
            height,
            nx,
            ny,
            material: name,
            kind,
        } => {
            let m = material(format!("{key}.rectangle.material"), name)?;
            (
                generate::rectangle(width, height, nx, ny, kind, m),
                "rectangle",
            )
        }
        Shape::Tube {
            inner_radius,
            circumferential,
            layup,
            kind,
        } => (
            generate::tube(inner_radius, &layers(&layup)?, circumferential, kind),
            "tube",
        ),
        Shape::Circle {
            radius,
            circumferential,
            radial,
            material: name,
            kind,
        } => {
            let m = material(format!("{key}.circle.material"), name)?;
            (
                generate::solid_circle(radius, circumferential, radial, kind, m),
                "circle",
            )
        }
        Shape::Box {
            width,
            height,
            along_width,
            along_height,
            walls: [top, bottom, left, right],
            kind,
        } => {
            let walls = BoxWalls {
                top: layers(&top)?,
                bottom: layers(&bottom)?,
                left: layers(&left)?,
                right: layers(&right)?,
                along_width,
                along_height,
            };
            (generate::box_section(width, height, &walls, kind), "box")
        }
        Shape::Gmsh(file) => {
            let names: Vec<&str> = materials.iter().map(|m| &*m.name).collect();
            let mesh = mesh_file::read(&base_dir.join(file), &names)
                .map_err(|message| Fault::new(format!("{key}.mesh"), message))?;
            (mesh, "mesh")
        }
    };
    mesh.validate(materials.len())
        .map_err(|e| Fault::new(format!("{key}.{what}"), format!("bad section mesh: {e}")))?;
    Ok(SectionSource::Mesh {
        mesh,
        materials: materials.to_vec(),
    })
}
