//! Checks of each part on its own — names, counts, lengths, the shape of each section, the
//! reference line, supports, solver settings — turning schema entries into checked values.
//! Checks that relate parts to each other (references by name, stations within the beam,
//! strain points within their section) are made where the parts are put together, in
//! [`build`](super::build).

use super::error::{Checked, Fault};
use super::matrix;
use super::names::{check_fmu_variables, check_identifier, check_unique};
use super::parts::{Fixity, ReferenceLine, Solver};
use super::schema::{
    BeamEntry, ElementName, FixEntry, FixKind, LayerEntry, ModelFile, RectangleEntry, SectionEntry,
    SolverEntry, SupportEntry,
};
use crate::section::ElementKind;
use nalgebra::{Matrix6, Vector3};

/// The checks that concern the file as a whole: the model name, the names of all parts
/// (identifiers, no repeats) and the FMU variables they make.
pub(crate) fn check_names(file: &ModelFile) -> Checked {
    check_identifier("model.name", &file.model.name)?;
    names(file)?;
    check_fmu_variables(file)
}

/// Identifier rule and uniqueness of the names of every kind of part; section names (not
/// FMU names) need only be non-empty and unique.
fn names(file: &ModelFile) -> Checked {
    let tables = [
        (
            "material",
            indexed(file.material.iter().map(|m| Some(&*m.name))),
        ),
        ("load", indexed(file.load.iter().map(|l| Some(&*l.name)))),
        (
            "sensor",
            indexed(file.sensor.iter().map(|s| Some(&*s.name))),
        ),
        (
            "strain_point",
            indexed(file.strain_point.iter().map(|p| Some(&*p.name))),
        ),
        (
            "support",
            indexed(file.support.iter().map(|s| s.name.as_deref())),
        ),
    ];
    for (table, names) in &tables {
        for &(i, name) in names {
            check_identifier(&format!("{table}[{}].name", i + 1), name)?;
        }
        check_unique(table, names)?;
    }
    let sections = indexed(file.section.iter().map(|s| Some(&*s.name)));
    if let Some(&(i, _)) = sections.iter().find(|(_, name)| name.trim().is_empty()) {
        return Err(Fault::new(
            format!("section[{}].name", i + 1),
            "a section needs a non-empty name",
        ));
    }
    check_unique("section", &sections)
}

/// The given names with their 0-based positions in the table.
fn indexed<'a>(names: impl Iterator<Item = Option<&'a str>>) -> Vec<(usize, &'a str)> {
    names
        .enumerate()
        .filter_map(|(i, name)| name.map(|name| (i, name)))
        .collect()
}

/// `value > 0`.
fn positive(key: String, value: f64) -> Checked {
    if value > 0.0 {
        Ok(())
    } else {
        Err(Fault::new(key, format!("must be > 0, got {value}")))
    }
}

/// `count >= 1`.
fn at_least_one(key: String, count: usize) -> Checked {
    if count >= 1 {
        Ok(())
    } else {
        Err(Fault::new(key, "must be >= 1, got 0"))
    }
}

/// A section as checked, before its materials are looked up.
// Short-lived, one at a time: the inline matrices of `Direct` need no box.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Shape<'a> {
    /// `rectangle = { width, nx }` with `layers`.
    Layered {
        /// Width along x2 (m), > 0.
        width: f64,
        /// Elements along x2, ≥ 1.
        nx: usize,
        /// Layers, at least one, thickness > 0, n ≥ 1.
        layers: &'a [LayerEntry],
        /// Element family.
        kind: ElementKind,
    },
    /// `rectangle = { width, height, nx, ny, material }`.
    Homogeneous {
        /// Width along x2 (m), > 0.
        width: f64,
        /// Height along x3 (m), > 0.
        height: f64,
        /// Elements along x2, ≥ 1.
        nx: usize,
        /// Elements along x3, ≥ 1.
        ny: usize,
        /// Material name.
        material: &'a str,
        /// Element family.
        kind: ElementKind,
    },
    /// `mesh = "file.msh"`.
    Gmsh(&'a str),
    /// `stiffness` and `mass`, checked and symmetrized.
    Direct {
        /// Symmetric positive definite.
        stiffness: Matrix6<f64>,
        /// Symmetric positive semi-definite.
        mass: Matrix6<f64>,
    },
}

/// Exactly one way of giving the section, and sensible numbers for it.
pub(crate) fn section_shape<'a>(key: &str, s: &'a SectionEntry) -> Checked<Shape<'a>> {
    let given: Vec<&str> = [
        ("rectangle", s.rectangle.is_some()),
        ("mesh", s.mesh.is_some()),
        ("stiffness", s.stiffness.is_some() || s.mass.is_some()),
    ]
    .into_iter()
    .filter_map(|(name, present)| present.then_some(name))
    .collect();
    if given.len() > 1 {
        return Err(Fault::new(
            format!("{key}.{}", given[1]),
            format!(
                "a section is given one way only, but this one has {}",
                given.join(" and ")
            ),
        ));
    }
    if s.layers.is_some() && s.rectangle.is_none() {
        return Err(Fault::new(
            format!("{key}.layers"),
            "`layers` go with `rectangle = { width, nx }`",
        ));
    }
    if s.element.is_some() && s.rectangle.is_none() {
        let why = if s.mesh.is_some() {
            "the element types of a Gmsh section come from its .msh file"
        } else {
            "a section given by its matrices has no elements"
        };
        return Err(Fault::new(format!("{key}.element"), why));
    }
    let kind = match s.element.unwrap_or(ElementName::Q8) {
        ElementName::Q4 => ElementKind::Q4,
        ElementName::Q8 => ElementKind::Q8,
        ElementName::T3 => ElementKind::T3,
        ElementName::T6 => ElementKind::T6,
    };
    match (&s.rectangle, &s.mesh, &s.stiffness, &s.mass) {
        (Some(r), _, _, _) => rectangle_shape(key, r, s.layers.as_deref(), kind),
        (_, Some(mesh), _, _) if mesh.trim().is_empty() => {
            Err(Fault::new(format!("{key}.mesh"), "needs a file name"))
        }
        (_, Some(mesh), _, _) => Ok(Shape::Gmsh(mesh)),
        (_, _, Some(stiffness), Some(mass)) => Ok(Shape::Direct {
            stiffness: matrix::positive_definite(&format!("{key}.stiffness"), stiffness)?,
            mass: matrix::positive_semidefinite(&format!("{key}.mass"), mass)?,
        }),
        (_, _, None, Some(_)) | (_, _, Some(_), None) => {
            let missing = if s.stiffness.is_none() {
                "stiffness"
            } else {
                "mass"
            };
            Err(Fault::new(
                format!("{key}.{missing}"),
                "a section given directly needs both `stiffness` and `mass` (6×6 each)",
            ))
        }
        (None, None, None, None) => Err(Fault::new(
            key,
            "give the section as one of: `rectangle` (with `layers`, or with `height`, `ny` \
             and `material`), `mesh = \"file.msh\"`, or `stiffness` and `mass`",
        )),
    }
}

/// A layered rectangle (`width`, `nx`, `layers`) or a homogeneous one (`width`, `height`,
/// `nx`, `ny`, `material`).
fn rectangle_shape<'a>(
    key: &str,
    r: &'a RectangleEntry,
    layers: Option<&'a [LayerEntry]>,
    kind: ElementKind,
) -> Checked<Shape<'a>> {
    let rk = format!("{key}.rectangle");
    positive(format!("{rk}.width"), r.width)?;
    at_least_one(format!("{rk}.nx"), r.nx)?;
    if let Some(layers) = layers {
        for (field, present) in [
            ("height", r.height.is_some()),
            ("ny", r.ny.is_some()),
            ("material", r.material.is_some()),
        ] {
            if present {
                return Err(Fault::new(
                    format!("{rk}.{field}"),
                    "a layered rectangle takes its height and materials from `layers`; give \
                     `rectangle = { width, nx }` only",
                ));
            }
        }
        if layers.is_empty() {
            return Err(Fault::new(
                format!("{key}.layers"),
                "needs at least one layer",
            ));
        }
        for (j, layer) in layers.iter().enumerate() {
            let lk = format!("{key}.layers[{}]", j + 1);
            positive(format!("{lk}.thickness"), layer.thickness)?;
            at_least_one(format!("{lk}.n"), layer.n)?;
        }
        return Ok(Shape::Layered {
            width: r.width,
            nx: r.nx,
            layers,
            kind,
        });
    }
    let needs = "a homogeneous rectangle needs `width`, `height`, `nx`, `ny` and `material` \
                 (or give `layers` for a layered one)";
    let (Some(height), Some(ny), Some(material)) = (r.height, r.ny, &r.material) else {
        let missing = if r.height.is_none() {
            "height"
        } else if r.ny.is_none() {
            "ny"
        } else {
            "material"
        };
        return Err(Fault::new(format!("{rk}.{missing}"), needs));
    };
    positive(format!("{rk}.height"), height)?;
    at_least_one(format!("{rk}.ny"), ny)?;
    Ok(Shape::Homogeneous {
        width: r.width,
        height,
        nx: r.nx,
        ny,
        material,
        kind,
    })
}

/// The reference line of `[beam]`, and its discretization and twist, each on its own.
pub(crate) fn beam_line(b: &BeamEntry) -> Checked<ReferenceLine> {
    at_least_one("beam.elements".to_string(), b.elements)?;
    if !(1..=8).contains(&b.order) {
        return Err(Fault::new(
            "beam.order",
            format!("must be in 1..=8, got {}", b.order),
        ));
    }
    if let Some(twist) = &b.twist {
        if twist.s.is_empty() || twist.s.len() != twist.angle_deg.len() {
            return Err(Fault::new(
                "beam.twist.angle_deg",
                format!(
                    "needs one angle per station, and at least one station: got {} stations \
                     and {} angles",
                    twist.s.len(),
                    twist.angle_deg.len()
                ),
            ));
        }
        if let Some(i) = (1..twist.s.len()).find(|&i| twist.s[i] <= twist.s[i - 1]) {
            return Err(Fault::new(
                format!("beam.twist.s[{}]", i + 1),
                format!(
                    "stations must increase, got {} after {}",
                    twist.s[i],
                    twist.s[i - 1]
                ),
            ));
        }
    }
    match (&b.points, &b.arc) {
        (None, None) => Err(Fault::new(
            "beam",
            "give the reference line as `points = [[x, y, z], ...]` or `arc = { start, center, \
             sweep_deg, normal }`",
        )),
        (Some(_), Some(_)) => Err(Fault::new(
            "beam.arc",
            "give the reference line as `points` or as `arc`, not both",
        )),
        (Some(points), None) => {
            if points.len() < 2 {
                return Err(Fault::new(
                    "beam.points",
                    format!("needs at least 2 points, got {}", points.len()),
                ));
            }
            if let Some(i) = (1..points.len()).find(|&i| points[i] == points[i - 1]) {
                return Err(Fault::new(
                    format!("beam.points[{}]", i + 1),
                    format!("repeats point {i}: segments must have a length > 0"),
                ));
            }
            Ok(ReferenceLine::Polyline(points.clone()))
        }
        (None, Some(arc)) => {
            let normal = Vector3::from(arc.normal);
            if normal.norm() == 0.0 {
                return Err(Fault::new("beam.arc.normal", "must not be the zero vector"));
            }
            let normal = normal.normalize().into();
            if super::parts::arc_radius(arc.start, arc.center, normal) == 0.0 {
                return Err(Fault::new(
                    "beam.arc.start",
                    "lies on the axis through `center` along `normal`: the radius is 0",
                ));
            }
            if !(arc.sweep_deg != 0.0 && arc.sweep_deg.abs() <= 360.0) {
                return Err(Fault::new(
                    "beam.arc.sweep_deg",
                    format!("must be in [-360, 360] and not 0, got {}", arc.sweep_deg),
                ));
            }
            Ok(ReferenceLine::Arc {
                start: arc.start,
                center: arc.center,
                sweep: arc.sweep_deg.to_radians(),
                normal,
            })
        }
    }
}

/// What a support holds: `axis` with hinges only, a dof list that is not empty and has no
/// repeats.
pub(crate) fn fixity(key: &str, s: &SupportEntry) -> Checked<Fixity> {
    let hinge = matches!(s.fix, FixEntry::Kind(FixKind::Hinge));
    if hinge != s.axis.is_some() {
        let why = if hinge {
            "a hinge needs `axis = [x, y, z]`, the direction it turns about"
        } else {
            "`axis` is only for `fix = \"hinge\"`"
        };
        return Err(Fault::new(format!("{key}.axis"), why));
    }
    match &s.fix {
        FixEntry::Kind(FixKind::Clamp) => Ok(Fixity::Clamp),
        FixEntry::Kind(FixKind::Pin) => Ok(Fixity::Pin),
        FixEntry::Kind(FixKind::Hinge) => {
            let axis = Vector3::from(s.axis.unwrap_or_default());
            if axis.norm() == 0.0 {
                return Err(Fault::new(
                    format!("{key}.axis"),
                    "must not be the zero vector",
                ));
            }
            Ok(Fixity::Hinge {
                axis: axis.normalize().into(),
            })
        }
        FixEntry::Dofs(dofs) => {
            if dofs.is_empty() {
                return Err(Fault::new(
                    format!("{key}.fix"),
                    "lists no dof: give at least one of u1, u2, u3, theta1, theta2, theta3",
                ));
            }
            if let Some(i) = (1..dofs.len()).find(|&i| dofs[..i].contains(&dofs[i])) {
                return Err(Fault::new(format!("{key}.fix[{}]", i + 1), "repeats a dof"));
            }
            Ok(Fixity::Dofs(dofs.clone()))
        }
    }
}

/// `dt > 0`, `0 < tolerance < 1`.
pub(crate) fn solver(s: &SolverEntry) -> Checked<Solver> {
    if let Some(dt) = s.dt {
        positive("solver.dt".to_string(), dt)?;
    }
    if !(s.tolerance > 0.0 && s.tolerance < 1.0) {
        return Err(Fault::new(
            "solver.tolerance",
            format!("must be in (0, 1), got {}", s.tolerance),
        ));
    }
    Ok(Solver {
        analysis: s.analysis,
        integrator: s.integrator,
        dt: s.dt,
        tolerance: s.tolerance,
    })
}
