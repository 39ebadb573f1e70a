//! Checks of each part on its own — names, counts, lengths, the reference line, supports,
//! solver settings (sections: [`shape`](super::shape)) — turning schema entries into
//! checked values. Checks that relate parts to each other (references by name, stations
//! within the beam, strain points within their section) are made where the parts are put
//! together, in [`build`](super::build).

use super::error::{Checked, Fault};
use super::names::{check_fmu_variables, check_identifier, check_unique};
use super::parts::{ErrorNorm, Fixity, Motion, RayleighDamping, ReferenceLine, Solver};
use super::schema::{BeamEntry, FixEntry, FixKind, ModelFile, SolverEntry, SupportEntry};
use nalgebra::Vector3;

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
            "rigid_body",
            indexed(file.rigid_body.iter().map(|b| Some(&*b.name))),
        ),
        (
            "spring",
            indexed(file.spring.iter().map(|b| Some(&*b.name))),
        ),
        ("node", indexed(file.node.iter().map(|n| Some(&*n.name)))),
        (
            "revolute",
            indexed(file.revolute.iter().map(|r| Some(&*r.name))),
        ),
        (
            "distributed_load",
            indexed(file.distributed_load.iter().map(|l| Some(&*l.name))),
        ),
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
    if let Some(e) = &file.energy {
        check_identifier("energy.name", &e.name)?;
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

/// `0 < value < ∞`.
pub(crate) fn positive(key: String, value: f64) -> Checked {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(Fault::new(
            key,
            format!("must be > 0 and finite, got {value}"),
        ))
    }
}

/// Smallest ratio of two dimensions of one cross-section (a layer's thickness to the
/// laminate's, a side to the other): a section mesh finer than this relative to its size
/// has nodes that coincide in floating point, and its warping problem is singular.
pub(crate) const MIN_DIMENSION_RATIO: f64 = 1e-6;

/// `value` (at `key`) and the dimension `other` (`what`) of the same section within
/// [`MIN_DIMENSION_RATIO`] of each other.
pub(crate) fn comparable(key: String, value: f64, other: f64, what: &str) -> Checked {
    let ratio = value / other;
    if (MIN_DIMENSION_RATIO..=1.0 / MIN_DIMENSION_RATIO).contains(&ratio) {
        Ok(())
    } else {
        Err(Fault::new(
            key,
            format!(
                "{value:e} m is {ratio:.3e} times {what} ({other:e} m); the section mesh \
                 cannot resolve dimensions more than {:e} apart",
                1.0 / MIN_DIMENSION_RATIO
            ),
        ))
    }
}

/// `count >= 1`.
pub(crate) fn at_least_one(key: String, count: usize) -> Checked {
    if count >= 1 {
        Ok(())
    } else {
        Err(Fault::new(key, "must be >= 1, got 0"))
    }
}

/// A table of (x, y) rows given as two lists: `x` (key, word for one entry, values) at least
/// one entry and strictly increasing, `y` (key, word, length) as long as `x`.
pub(crate) fn table(x: (&str, &str, &[f64]), y: (&str, &str, usize)) -> Checked {
    let ((x_key, x_word, xs), (y_key, y_word, ys)) = (x, y);
    if xs.is_empty() || xs.len() != ys {
        return Err(Fault::new(
            y_key,
            format!(
                "needs one {y_word} per {x_word}, and at least one {x_word}: got {} {x_word}s \
                 and {ys} {y_word}s",
                xs.len()
            ),
        ));
    }
    if let Some(i) = (1..xs.len()).find(|&i| xs[i] <= xs[i - 1]) {
        return Err(Fault::new(
            format!("{x_key}[{}]", i + 1),
            format!("{x_word}s must increase, got {} after {}", xs[i], xs[i - 1]),
        ));
    }
    Ok(())
}

/// Most elements a beam may have.
const MAX_BEAM_ELEMENTS: usize = 100_000;

/// The reference line of `[beam]`, and its discretization and twist, each on its own.
pub(crate) fn beam_line(b: &BeamEntry) -> Checked<ReferenceLine> {
    if !(1..=MAX_BEAM_ELEMENTS).contains(&b.elements) {
        return Err(Fault::new(
            "beam.elements",
            format!("must be in 1..={MAX_BEAM_ELEMENTS}, got {}", b.elements),
        ));
    }
    if !(1..=8).contains(&b.order) {
        return Err(Fault::new(
            "beam.order",
            format!("must be in 1..=8, got {}", b.order),
        ));
    }
    if let Some(twist) = &b.twist {
        table(
            ("beam.twist.s", "station", &twist.s),
            ("beam.twist.angle_deg", "angle", twist.angle_deg.len()),
        )?;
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

/// The motion of a support (`motion = "input"`, key `key` = `support[i]`) holding `fix`:
/// it needs a name (its inputs and reaction outputs), at least one held dof, a rotation held
/// in all three components or in none (a rotation vector is prescribed as a whole; a hinge's
/// partial rotation cannot be), and start values that are finite and zero on the free dofs;
/// `displacement` and `rotation` belong to motion supports only.
pub(crate) fn motion(key: &str, s: &SupportEntry, fix: &Fixity) -> Checked<Option<Motion>> {
    if s.motion.is_none() {
        for (k, v) in [("displacement", s.displacement), ("rotation", s.rotation)] {
            if v.is_some() {
                return Err(Fault::new(
                    format!("{key}.{k}"),
                    "is the start value of a prescribed motion: only with `motion = \"input\"`",
                ));
            }
        }
        return Ok(None);
    }
    if s.name.is_none() {
        return Err(Fault::new(
            format!("{key}.motion"),
            "a motion-driven support needs a `name` (its inputs `<name>.u[i]`, \
             `<name>.theta[i]` and reaction outputs `<name>.F[i]`, `<name>.M[i]`)",
        ));
    }
    let held = held_dofs(fix).ok_or_else(|| {
        Fault::new(
            format!("{key}.fix"),
            "a hinge's rotation cannot be prescribed by a rotation vector: drive a clamp, a \
             pin or a list of dofs (rotations all three or none)",
        )
    })?;
    let rotations = held[3..].iter().filter(|&&h| h).count();
    if rotations != 0 && rotations != 3 {
        return Err(Fault::new(
            format!("{key}.fix"),
            "a motion-driven support holds the rotation in all three components \
             (theta1, theta2, theta3) or in none: the rotation vector is prescribed as a whole",
        ));
    }
    let names = ["u1", "u2", "u3", "theta1", "theta2", "theta3"];
    let mut starts = [[0.0; 3]; 2];
    for (k, (name, v)) in [("displacement", s.displacement), ("rotation", s.rotation)]
        .into_iter()
        .enumerate()
    {
        let v = v.unwrap_or_default();
        for (a, x) in v.iter().enumerate() {
            if !x.is_finite() {
                return Err(Fault::new(
                    format!("{key}.{name}[{}]", a + 1),
                    format!("must be finite, got {x}"),
                ));
            }
            if *x != 0.0 && !held[3 * k + a] {
                return Err(Fault::new(
                    format!("{key}.{name}[{}]", a + 1),
                    format!(
                        "prescribes the free dof {}: only the dofs the support holds \
                         (`fix`) are driven",
                        names[3 * k + a]
                    ),
                ));
            }
        }
        starts[k] = v;
    }
    Ok(Some(Motion {
        displacement: starts[0],
        rotation: starts[1],
    }))
}

/// The inertial components a support holds (u1, u2, u3, θ1, θ2, θ3); `None` for a hinge
/// (its rotations are held in the hinge's own basis).
pub(crate) fn held_dofs(fix: &Fixity) -> Option<[bool; 6]> {
    match fix {
        Fixity::Clamp => Some([true; 6]),
        Fixity::Pin => Some([true, true, true, false, false, false]),
        Fixity::Hinge { .. } => None,
        Fixity::Dofs(list) => {
            let mut held = [false; 6];
            for d in list {
                held[*d as usize] = true;
            }
            Some(held)
        }
    }
}

/// Default of `[solver] max_steps`: internal steps per communication step.
pub const DEFAULT_MAX_STEPS: usize = 1_000_000;
/// Largest `[solver] max_steps` (a bound on the work of one call whatever the file says).
pub const MAX_STEPS_LIMIT: usize = 1_000_000_000_000;

/// `dt > 0`, `0 < tolerance < 1`; `atol`, `dt_min < dt_max` positive and only with
/// `adaptive`; damping coefficients ≥ 0; `max_steps` a whole number in `[1, 1e12]`;
/// `threads` 1 or 2.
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
    let adaptive_only = [("atol", s.atol), ("dt_min", s.dt_min), ("dt_max", s.dt_max)];
    for (key, value) in adaptive_only {
        if let Some(v) = value {
            if !s.adaptive {
                return Err(Fault::new(
                    format!("solver.{key}"),
                    "applies to adaptive steps only: set `adaptive = true`",
                ));
            }
            positive(format!("solver.{key}"), v)?;
        }
    }
    if let (Some(lo), Some(hi)) = (s.dt_min, s.dt_max) {
        if lo >= hi {
            return Err(Fault::new(
                "solver.dt_max",
                format!("must be > dt_min = {lo}, got {hi}"),
            ));
        }
    }
    if s.error_norm != ErrorNorm::State && !s.adaptive {
        return Err(Fault::new(
            "solver.error_norm",
            "applies to adaptive steps only: set `adaptive = true`",
        ));
    }
    let max_steps = match s.max_steps {
        None => DEFAULT_MAX_STEPS,
        Some(v) if v.fract() == 0.0 && (1.0..=MAX_STEPS_LIMIT as f64).contains(&v) => v as usize,
        Some(v) => {
            return Err(Fault::new(
                "solver.max_steps",
                format!("must be a whole number in [1, {MAX_STEPS_LIMIT:e}], got {v}"),
            ))
        }
    };
    let threads = match s.threads {
        None => 2,
        Some(v) if v == 1.0 || v == 2.0 => v as usize,
        Some(v) => {
            return Err(Fault::new(
                "solver.threads",
                format!("must be 1 or 2, got {v}"),
            ))
        }
    };
    for (key, v) in [("stiffness", s.damping.stiffness), ("mass", s.damping.mass)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Fault::new(
                format!("solver.damping.{key}"),
                format!("must be ≥ 0, got {v}"),
            ));
        }
    }
    Ok(Solver {
        analysis: s.analysis,
        integrator: s.integrator,
        dt: s.dt,
        tolerance: s.tolerance,
        gravity: s.gravity,
        adaptive: s.adaptive,
        atol: s.atol,
        dt_min: s.dt_min,
        dt_max: s.dt_max,
        max_steps,
        error_norm: s.error_norm,
        threads,
        damping: RayleighDamping {
            stiffness: s.damping.stiffness,
            mass: s.damping.mass,
        },
    })
}
