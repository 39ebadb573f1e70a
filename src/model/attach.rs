//! The beam and what is placed on it — supports, loads, sensors, strain points: section
//! names resolved, stations checked to lie on the beam, strain points within their section.

use super::error::{Checked, Fault};
use super::names::find;
use super::parts::{
    Beam, DistributedLoad, Load, Section, SectionSource, Sensor, Station, StrainPoint, Support,
    Twist,
};
use super::schema::{
    BeamEnd, BeamEntry, ModelFile, QuadratureEntry, StationEntry, StrainPointEntry,
};
use super::validate::{beam_line, fixity};
use nalgebra::Vector3;

/// The beam, if any, and the parts on it (none without a beam).
pub(crate) struct OnBeam {
    /// `[beam]`.
    pub beam: Option<Beam>,
    /// `[[support]]`s.
    pub supports: Vec<Support>,
    /// `[[load]]`s.
    pub loads: Vec<Load>,
    /// `[[distributed_load]]`s.
    pub distributed_loads: Vec<DistributedLoad>,
    /// `[[sensor]]`s.
    pub sensors: Vec<Sensor>,
    /// `[[strain_point]]`s.
    pub strain_points: Vec<StrainPoint>,
}

/// The beam of `file` on the model's `sections`, and the parts placed on it.
pub(crate) fn on_beam(file: &ModelFile, sections: &[Section]) -> Checked<OnBeam> {
    let Some(entry) = &file.beam else {
        let placed = [
            ("support", file.support.len()),
            ("load", file.load.len()),
            ("distributed_load", file.distributed_load.len()),
            ("sensor", file.sensor.len()),
            ("strain_point", file.strain_point.len()),
        ];
        if let Some((table, _)) = placed.iter().find(|(_, n)| *n > 0) {
            return Err(Fault::new(
                format!("{table}[1]"),
                "is placed on the beam, but the file has no [beam]",
            ));
        }
        return Ok(OnBeam {
            beam: None,
            supports: Vec::new(),
            loads: Vec::new(),
            distributed_loads: Vec::new(),
            sensors: Vec::new(),
            strain_points: Vec::new(),
        });
    };
    let beam = beam(entry, sections)?;
    let length = beam.line.length();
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
    let distributed_loads = file
        .distributed_load
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let key = format!("distributed_load[{}]", i + 1);
            let from = match l.from {
                Some(e) => station(&format!("{key}.from"), e, length)?,
                None => Station::Root,
            };
            let to = match l.to {
                Some(e) => station(&format!("{key}.to"), e, length)?,
                None => Station::Tip,
            };
            if to.arc_length(length) <= from.arc_length(length) {
                return Err(Fault::new(
                    format!("{key}.to"),
                    format!(
                        "the loaded span must have a positive length: to (s = {}) must lie \
                         after from (s = {})",
                        to.arc_length(length),
                        from.arc_length(length)
                    ),
                ));
            }
            Ok(DistributedLoad {
                name: l.name.clone(),
                from,
                to,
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
        .map(|(i, p)| strain_point(&format!("strain_point[{}]", i + 1), p, &beam, sections))
        .collect::<Checked<Vec<_>>>()?;
    Ok(OnBeam {
        beam: Some(beam),
        supports,
        loads,
        distributed_loads,
        sensors,
        strain_points,
    })
}

/// The beam: reference line, section, x2 at the root, twist within the beam.
fn beam(b: &BeamEntry, sections: &[Section]) -> Checked<Beam> {
    let line = beam_line(b)?;
    let length = line.length();
    let section = find("beam.section", "section", &b.section, sections, |s| &s.name)?;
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
    Ok(Beam {
        line,
        elements: b.elements,
        order: b.order,
        section,
        x2,
        twist,
        full_quadrature: b.quadrature == QuadratureEntry::Full,
    })
}

/// A strain point on the beam, in a meshed section (the beam's unless it names one).
fn strain_point(
    key: &str,
    p: &StrainPointEntry,
    beam: &Beam,
    sections: &[Section],
) -> Checked<StrainPoint> {
    within_beam(&format!("{key}.s"), p.s, beam.line.length())?;
    let section = match &p.section {
        Some(name) => find(&format!("{key}.section"), "section", name, sections, |s| {
            &s.name
        })?,
        None => beam.section,
    };
    inside_section(key, p.x2, p.x3, &sections[section])?;
    Ok(StrainPoint {
        name: p.name.clone(),
        s: p.s,
        x2: p.x2,
        x3: p.x3,
        section,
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
        StationEntry::End(BeamEnd::Root) => Station::Root,
        StationEntry::End(BeamEnd::Tip) => Station::Tip,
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
