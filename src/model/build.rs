//! Puts the checked parts together: materials, sections (meshes generated or read, or
//! matrices given), the beam and what is attached to it. This is where names are resolved
//! and stations placed on the beam.

use super::error::{Checked, Fault};
use super::mesh_file;
use super::parts::{
    Beam, Load, Section, SectionSource, Sensor, Station, StrainPoint, Support, Twist,
};
use super::schema::{Constants, MaterialEntry, ModelFile, StationEntry};
use super::validate::{beam_line, check_names, fixity, section_shape, solver, Shape};
use super::{Locator, Model};
use crate::section::generate::{layered_rectangle, rectangle, Layer};
use crate::section::Material;
use nalgebra::Vector3;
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
    let Some(b) = &file.beam else {
        if let Some(table) = [
            ("support", file.support.len()),
            ("load", file.load.len()),
            ("sensor", file.sensor.len()),
            ("strain_point", file.strain_point.len()),
        ]
        .iter()
        .find_map(|&(table, n)| (n > 0).then_some(table))
        {
            return Err(Fault::new(
                format!("{table}[1]"),
                "is placed on the beam, but the file has no [beam]",
            ));
        }
        return Ok(Model {
            name: file.model.name.clone(),
            description: file.model.description.clone(),
            materials,
            sections,
            beam: None,
            supports: Vec::new(),
            loads: Vec::new(),
            sensors: Vec::new(),
            strain_points: Vec::new(),
            solver,
            locator,
        });
    };

    let line = beam_line(b)?;
    let length = line.length();
    let section = find("beam.section", "section", &b.section, &sections, |s| {
        &s.name
    })?;
    let x2 = root_x2(line.root_tangent(), b.x2)?;
    let twist = match &b.twist {
        Some(t) => {
            for (i, &s) in t.s.iter().enumerate() {
                within_beam(&format!("beam.twist.s[{}]", i + 1), s, length)?;
            }
            Some(Twist {
                s: t.s.clone(),
                angle: t.angle_deg.iter().map(|a| a.to_radians()).collect(),
            })
        }
        None => None,
    };
    let beam = Beam {
        line,
        elements: b.elements,
        order: b.order,
        section,
        x2,
        twist,
    };

    let supports = file
        .support
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let key = format!("support[{}]", i + 1);
            Ok(Support {
                name: s.name.clone(),
                at: station(&format!("{key}.at"), s.at, length)?,
                fix: fixity(&key, s)?,
            })
        })
        .collect::<Checked<Vec<_>>>()?;
    let loads = file
        .load
        .iter()
        .enumerate()
        .map(|(i, l)| {
            Ok(Load {
                name: l.name.clone(),
                at: station(&format!("load[{}].at", i + 1), l.at, length)?,
                force: l.force,
                moment: l.moment,
                follower: l.follower,
            })
        })
        .collect::<Checked<Vec<_>>>()?;
    let sensors = file
        .sensor
        .iter()
        .enumerate()
        .map(|(i, s)| {
            Ok(Sensor {
                name: s.name.clone(),
                at: station(&format!("sensor[{}].at", i + 1), s.at, length)?,
            })
        })
        .collect::<Checked<Vec<_>>>()?;
    let strain_points = file
        .strain_point
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let key = format!("strain_point[{}]", i + 1);
            within_beam(&format!("{key}.s"), p.s, length)?;
            let section = match &p.section {
                Some(name) => find(&format!("{key}.section"), "section", name, &sections, |s| {
                    &s.name
                })?,
                None => beam.section,
            };
            inside_section(&key, p.x2, p.x3, &sections[section])?;
            Ok(StrainPoint {
                name: p.name.clone(),
                s: p.s,
                x2: p.x2,
                x3: p.x3,
                section,
            })
        })
        .collect::<Checked<Vec<_>>>()?;

    Ok(Model {
        name: file.model.name.clone(),
        description: file.model.description.clone(),
        materials,
        sections,
        beam: Some(beam),
        supports,
        loads,
        sensors,
        strain_points,
        solver,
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
    let material_index =
        |key: String, name: &str| find(&key, "material", name, materials, |m| &m.name);
    let (mesh, mesh_key) = match shape {
        Shape::Direct { stiffness, mass } => return Ok(SectionSource::Direct { stiffness, mass }),
        Shape::Layered {
            width,
            nx,
            layers,
            kind,
        } => {
            let layers = layers
                .iter()
                .enumerate()
                .map(|(j, l)| {
                    Ok(Layer {
                        material: material_index(
                            format!("{key}.layers[{}].material", j + 1),
                            &l.material,
                        )?,
                        thickness: l.thickness,
                        elements: l.n,
                        angle: l.angle.to_radians(),
                    })
                })
                .collect::<Checked<Vec<_>>>()?;
            (layered_rectangle(width, nx, &layers, kind), "rectangle")
        }
        Shape::Homogeneous {
            width,
            height,
            nx,
            ny,
            material,
            kind,
        } => {
            let m = material_index(format!("{key}.rectangle.material"), material)?;
            (rectangle(width, height, nx, ny, kind, m), "rectangle")
        }
        Shape::Gmsh(file) => {
            let names: Vec<&str> = materials.iter().map(|m| &*m.name).collect();
            let mesh = mesh_file::read(&base_dir.join(file), &names)
                .map_err(|message| Fault::new(format!("{key}.mesh"), message))?;
            (mesh, "mesh")
        }
    };
    mesh.validate(materials.len()).map_err(|e| {
        Fault::new(
            format!("{key}.{mesh_key}"),
            format!("bad section mesh: {e}"),
        )
    })?;
    Ok(SectionSource::Mesh {
        mesh,
        materials: materials.to_vec(),
    })
}

/// The position of `name` among `items`, or a fault listing the names there are.
fn find<T>(
    key: &str,
    what: &str,
    name: &str,
    items: &[T],
    name_of: impl Fn(&T) -> &String,
) -> Checked<usize> {
    items
        .iter()
        .position(|t| name_of(t) == name)
        .ok_or_else(|| {
            let known: Vec<&str> = items.iter().map(|t| name_of(t).as_str()).collect();
            let message = if known.is_empty() {
                format!("unknown {what} `{name}`: the file defines no [[{what}]]")
            } else {
                format!("unknown {what} `{name}`; known: {}", known.join(", "))
            };
            Fault::new(key, message)
        })
}

/// `x2` with its component along the root tangent removed, normalized.
fn root_x2(tangent: [f64; 3], x2: [f64; 3]) -> Checked<[f64; 3]> {
    let (t, x2) = (Vector3::from(tangent), Vector3::from(x2));
    let normal = x2 - x2.dot(&t) * t;
    if normal.norm() <= 1e-6 * x2.norm() {
        return Err(Fault::new(
            "beam.x2",
            format!(
                "must not be zero or parallel to the reference line at the root (tangent \
                 [{:.6}, {:.6}, {:.6}])",
                t[0], t[1], t[2]
            ),
        ));
    }
    Ok(normal.normalize().into())
}

/// `0 <= s <= length`.
fn within_beam(key: &str, s: f64, length: f64) -> Checked {
    if (0.0..=length * (1.0 + 1e-12)).contains(&s) {
        Ok(())
    } else {
        Err(Fault::new(
            key,
            format!("must be in [0, {length}] (the beam's length), got {s}"),
        ))
    }
}

/// A station of the file, checked to lie on the beam.
fn station(key: &str, entry: StationEntry, length: f64) -> Checked<Station> {
    Ok(match entry {
        StationEntry::End(super::schema::BeamEnd::Root) => Station::Root,
        StationEntry::End(super::schema::BeamEnd::Tip) => Station::Tip,
        StationEntry::At(at) => {
            within_beam(&format!("{key}.s"), at.s, length)?;
            Station::At(at.s)
        }
    })
}

/// A strain point needs a meshed section, and should lie within its bounding box.
fn inside_section(key: &str, x2: f64, x3: f64, section: &Section) -> Checked {
    let SectionSource::Mesh { mesh, .. } = &section.source else {
        return Err(Fault::new(
            format!("{key}.section"),
            format!(
                "section `{}` is given by its matrices: 3D strain recovery needs a meshed \
                 section",
                section.name
            ),
        ));
    };
    let range = |axis: usize| {
        mesh.nodes
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[axis]), hi.max(p[axis]))
            })
    };
    for (axis, name, value) in [(0, "x2", x2), (1, "x3", x3)] {
        let (lo, hi) = range(axis);
        let slack = 1e-9 * (hi - lo);
        if !(value >= lo - slack && value <= hi + slack) {
            return Err(Fault::new(
                format!("{key}.{name}"),
                format!(
                    "lies outside section `{}`: {name} must be in [{lo}, {hi}], got {value}",
                    section.name
                ),
            ));
        }
    }
    Ok(())
}
