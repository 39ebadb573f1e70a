//! The shape of each `[[section]]` on its own: exactly one way of giving it, and dimensions,
//! counts, layups and matrices in range. Material names are looked up later, in
//! [`build`](super::build).

use super::error::{Checked, Fault};
use super::matrix;
use super::schema::{
    BoxEntry, CircleEntry, ElementName, LayerEntry, RectangleEntry, SectionEntry, TubeEntry,
};
use super::validate::{at_least_one, comparable, positive};
use crate::section::ElementKind;
use nalgebra::Matrix6;

/// A list of layers, checked, with its key path (`section[1].layers`, ...).
pub(crate) struct Layup<'a> {
    /// Key path of the list.
    pub key: String,
    /// At least one layer; thickness > 0, n ≥ 1 each.
    pub layers: &'a [LayerEntry],
}

impl Layup<'_> {
    /// Total thickness (m).
    fn thickness(&self) -> f64 {
        self.layers.iter().map(|l| l.thickness).sum()
    }
}

/// A section as checked, before its materials are looked up. Generated shapes carry the
/// element family to mesh with.
// Short-lived, one at a time: the inline matrices of `Direct` need no box.
#[allow(clippy::large_enum_variant)]
pub(crate) enum Shape<'a> {
    /// `rectangle = { width, nx }` with `layers`.
    Layered {
        /// Width along x2 (m), > 0.
        width: f64,
        /// Elements along x2, ≥ 1.
        nx: usize,
        /// Bottom to top.
        layup: Layup<'a>,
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
    /// `tube = { inner_radius, circumferential, layers }`.
    Tube {
        /// > 0 (m).
        inner_radius: f64,
        /// ≥ 3.
        circumferential: usize,
        /// Inner surface outwards.
        layup: Layup<'a>,
        /// Element family.
        kind: ElementKind,
    },
    /// `circle = { radius, circumferential, radial, material }`.
    Circle {
        /// > 0 (m).
        radius: f64,
        /// ≥ 4.
        circumferential: usize,
        /// ≥ 1.
        radial: usize,
        /// Material name.
        material: &'a str,
        /// Element family.
        kind: ElementKind,
    },
    /// `box = { ... }`.
    Box {
        /// Outer width (m), more than the left and right walls together.
        width: f64,
        /// Outer height (m), more than the top and bottom walls together.
        height: f64,
        /// ≥ 1.
        along_width: usize,
        /// ≥ 1.
        along_height: usize,
        /// Top, bottom, left, right, each from the hollow outwards.
        walls: [Layup<'a>; 4],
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

/// Most quadrilateral cells a generated section may have (each is split in two for T3/T6).
const MAX_CELLS: usize = 1_000_000;

impl Shape<'_> {
    /// Quadrilateral cells of a generated mesh (0 for the others), saturating: element
    /// counts come from the file and may be absurd.
    fn cells(&self) -> usize {
        let through = |l: &Layup<'_>| {
            l.layers
                .iter()
                .fold(0usize, |sum, layer| sum.saturating_add(layer.n))
        };
        match self {
            Shape::Layered { nx, layup, .. } => nx.saturating_mul(through(layup)),
            Shape::Homogeneous { nx, ny, .. } => nx.saturating_mul(*ny),
            Shape::Tube {
                circumferential,
                layup,
                ..
            } => circumferential.saturating_mul(through(layup)),
            Shape::Circle {
                circumferential,
                radial,
                ..
            } => {
                let n = circumferential.div_ceil(4);
                n.saturating_mul(n)
                    .saturating_add(n.saturating_mul(4).saturating_mul(*radial))
            }
            Shape::Box {
                along_width,
                along_height,
                walls: [top, bottom, left, right],
                ..
            } => {
                let across = through(left)
                    .saturating_add(*along_width)
                    .saturating_add(through(right));
                let up = through(bottom)
                    .saturating_add(*along_height)
                    .saturating_add(through(top));
                across.saturating_mul(up)
            }
            Shape::Gmsh(_) | Shape::Direct { .. } => 0,
        }
    }
}

/// The section `s` (at key path `key`): exactly one way of giving it, and sensible numbers
/// for it.
pub(crate) fn section_shape<'a>(key: &str, s: &'a SectionEntry) -> Checked<Shape<'a>> {
    let given: Vec<&str> = [
        ("rectangle", s.rectangle.is_some()),
        ("tube", s.tube.is_some()),
        ("circle", s.circle.is_some()),
        ("box", s.boxed.is_some()),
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
            "`layers` at the section's level go with `rectangle = { width, nx }` (a tube or \
             box lists its layers inside its own table)",
        ));
    }
    let generated =
        s.rectangle.is_some() || s.tube.is_some() || s.circle.is_some() || s.boxed.is_some();
    if s.element.is_some() && !generated {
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
    let generated = if let Some(r) = &s.rectangle {
        Some(("rectangle", rectangle(key, r, s.layers.as_deref(), kind)?))
    } else if let Some(t) = &s.tube {
        Some(("tube", tube(&format!("{key}.tube"), t, kind)?))
    } else if let Some(c) = &s.circle {
        Some(("circle", circle(&format!("{key}.circle"), c, kind)?))
    } else if let Some(b) = &s.boxed {
        Some(("box", boxed(&format!("{key}.box"), b, kind)?))
    } else {
        None
    };
    if let Some((what, shape)) = generated {
        let cells = shape.cells();
        if cells > MAX_CELLS {
            return Err(Fault::new(
                format!("{key}.{what}"),
                format!(
                    "would be meshed with {cells} quadrilateral cells; at most {MAX_CELLS} are \
                     allowed (reduce the element counts)"
                ),
            ));
        }
        return Ok(shape);
    }
    if let Some(mesh) = &s.mesh {
        return if mesh.trim().is_empty() {
            Err(Fault::new(format!("{key}.mesh"), "needs a file name"))
        } else {
            Ok(Shape::Gmsh(mesh))
        };
    }
    match (&s.stiffness, &s.mass) {
        (Some(stiffness), Some(mass)) => Ok(Shape::Direct {
            stiffness: matrix::positive_definite(&format!("{key}.stiffness"), stiffness)?,
            mass: matrix::positive_semidefinite(&format!("{key}.mass"), mass)?,
        }),
        (None, None) => Err(Fault::new(
            key,
            "give the section as one of: `rectangle` (with `layers`, or with `height`, `ny` \
             and `material`), `tube`, `circle`, `box`, `mesh = \"file.msh\"`, or `stiffness` \
             and `mass`",
        )),
        (stiffness, _) => Err(Fault::new(
            format!(
                "{key}.{}",
                if stiffness.is_none() {
                    "stiffness"
                } else {
                    "mass"
                }
            ),
            "a section given directly needs both `stiffness` and `mass` (6×6 each)",
        )),
    }
}

/// A list of layers at `key`: not empty, thickness > 0 and n ≥ 1 each.
fn layup<'a>(key: String, layers: &'a [LayerEntry]) -> Checked<Layup<'a>> {
    if layers.is_empty() {
        return Err(Fault::new(key, "needs at least one layer"));
    }
    for (j, layer) in layers.iter().enumerate() {
        let lk = format!("{key}[{}]", j + 1);
        positive(format!("{lk}.thickness"), layer.thickness)?;
        at_least_one(format!("{lk}.n"), layer.n)?;
    }
    let total: f64 = layers.iter().map(|l| l.thickness).sum();
    for (j, layer) in layers.iter().enumerate() {
        let what = "the total thickness of the layers";
        comparable(
            format!("{key}[{}].thickness", j + 1),
            layer.thickness,
            total,
            what,
        )?;
    }
    Ok(Layup { key, layers })
}

/// A layered rectangle (`width`, `nx`, `layers`) or a homogeneous one (`width`, `height`,
/// `nx`, `ny`, `material`).
fn rectangle<'a>(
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
        let layup = layup(format!("{key}.layers"), layers)?;
        let height = layers.iter().map(|l| l.thickness).sum();
        comparable(format!("{rk}.width"), r.width, height, "the layers' height")?;
        return Ok(Shape::Layered {
            width: r.width,
            nx: r.nx,
            layup,
            kind,
        });
    }
    let (Some(height), Some(ny), Some(material)) = (r.height, r.ny, &r.material) else {
        let missing = if r.height.is_none() {
            "height"
        } else if r.ny.is_none() {
            "ny"
        } else {
            "material"
        };
        return Err(Fault::new(
            format!("{rk}.{missing}"),
            "a homogeneous rectangle needs `width`, `height`, `nx`, `ny` and `material` (or \
             give `layers` for a layered one)",
        ));
    };
    positive(format!("{rk}.height"), height)?;
    at_least_one(format!("{rk}.ny"), ny)?;
    comparable(format!("{rk}.height"), height, r.width, "the width")?;
    Ok(Shape::Homogeneous {
        width: r.width,
        height,
        nx: r.nx,
        ny,
        material,
        kind,
    })
}

/// `inner_radius > 0`, `circumferential >= 3`, a layup.
fn tube<'a>(key: &str, t: &'a TubeEntry, kind: ElementKind) -> Checked<Shape<'a>> {
    positive(format!("{key}.inner_radius"), t.inner_radius)?;
    if t.circumferential < 3 {
        return Err(Fault::new(
            format!("{key}.circumferential"),
            format!("must be >= 3, got {}", t.circumferential),
        ));
    }
    let layup = layup(format!("{key}.layers"), &t.layers)?;
    let wall = "the wall's thickness";
    comparable(
        format!("{key}.inner_radius"),
        t.inner_radius,
        layup.thickness(),
        wall,
    )?;
    Ok(Shape::Tube {
        inner_radius: t.inner_radius,
        circumferential: t.circumferential,
        layup,
        kind,
    })
}

/// `radius > 0`, `circumferential >= 4`, `radial >= 1`.
fn circle<'a>(key: &str, c: &'a CircleEntry, kind: ElementKind) -> Checked<Shape<'a>> {
    positive(format!("{key}.radius"), c.radius)?;
    if c.circumferential < 4 {
        return Err(Fault::new(
            format!("{key}.circumferential"),
            format!(
                "must be >= 4 (it is rounded up to a multiple of 4), got {}",
                c.circumferential
            ),
        ));
    }
    at_least_one(format!("{key}.radial"), c.radial)?;
    Ok(Shape::Circle {
        radius: c.radius,
        circumferential: c.circumferential,
        radial: c.radial,
        material: &c.material,
        kind,
    })
}

/// Outer dimensions larger than the walls they hold, counts ≥ 1, a layup for every wall.
fn boxed<'a>(key: &str, b: &'a BoxEntry, kind: ElementKind) -> Checked<Shape<'a>> {
    positive(format!("{key}.width"), b.width)?;
    positive(format!("{key}.height"), b.height)?;
    at_least_one(format!("{key}.along_width"), b.along_width)?;
    at_least_one(format!("{key}.along_height"), b.along_height)?;
    let wall = |name: &str, own: &'a Option<Vec<LayerEntry>>| match (own, &b.walls) {
        (Some(layers), _) => layup(format!("{key}.{name}"), layers),
        (None, Some(layers)) => layup(format!("{key}.walls"), layers),
        (None, None) => Err(Fault::new(
            format!("{key}.{name}"),
            format!("give the {name} wall's layers, as `{name} = [...]` or `walls = [...]`"),
        )),
    };
    let walls = [
        wall("top", &b.top)?,
        wall("bottom", &b.bottom)?,
        wall("left", &b.left)?,
        wall("right", &b.right)?,
    ];
    for (dimension, size, a, c) in [
        ("width", b.width, &walls[2], &walls[3]),
        ("height", b.height, &walls[0], &walls[1]),
    ] {
        let walls_thickness = a.thickness() + c.thickness();
        let what = "the thickness of the walls across it";
        comparable(format!("{key}.{dimension}"), size, walls_thickness, what)?;
        if walls_thickness >= size {
            return Err(Fault::new(
                format!("{key}.{dimension}"),
                format!(
                    "must exceed the thickness of the walls across it ({walls_thickness} m \
                     together), got {size}"
                ),
            ));
        }
    }
    Ok(Shape::Box {
        width: b.width,
        height: b.height,
        along_width: b.along_width,
        along_height: b.along_height,
        walls,
        kind,
    })
}
