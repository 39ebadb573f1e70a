//! From a checked model file to the assembled beam: reference geometry, section properties
//! (VAM analysis or given matrices), joint nodes, supports and revolute joints, loads,
//! rigid bodies, springs, sensor stations and strain points. Errors name the model file's
//! line and key.

use super::assembly::BeamModel;
use super::element::{gauss_legendre, lagrange, BeamElement, Quadrature};
use super::geometry::{self, BeamGeometry, ReferenceLine, Twist};
use super::parts::{DrivePart, MotionPart, NodeConstraint, PointLoad, RigidBodyPart};
use super::spring::SpringPart;
use crate::model::{self, Dof, Fixity, Model, ModelError, RevoluteDrive, SectionSource, Station};
use crate::section::{analyze, RecoveryPoint, SectionAnalysis, SectionProperties};
use nalgebra::{Matrix3, Vector3};

/// A place on the beam: an element and the element coordinate ξ ∈ [−1, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Place {
    /// Element index.
    pub element: usize,
    /// Element coordinate.
    pub xi: f64,
    /// Arc length.
    pub s: f64,
}

/// Where a sensor is: a place on the beam, or a joint node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SensorPlace {
    /// On the beam, interpolated.
    Beam(Place),
    /// At a joint node: its global index and reference frame.
    Node {
        /// Global node index.
        node: usize,
        /// The node's reference frame (columns).
        frame: Matrix3<f64>,
    },
}

/// A strain point ready for recovery.
#[derive(Clone, Debug)]
pub struct StrainProbe {
    /// Its name.
    pub name: String,
    /// Where along the beam.
    pub place: Place,
    /// The section-level recovery at (x2, x3).
    pub recovery: RecoveryPoint,
}

/// The beam of a model file, assembled.
pub struct Beam {
    /// The assembled model (state at the reference configuration).
    pub model: BeamModel,
    /// Properties of the beam's section (none without a beam: joint nodes only).
    pub section: Option<SectionProperties>,
    /// Sensors: name and place.
    pub sensors: Vec<(String, SensorPlace)>,
    /// Strain points.
    pub strain_points: Vec<StrainProbe>,
    /// For each model load and then each distributed load (file order), its index in the
    /// model's point loads.
    pub loads: Vec<(String, usize)>,
    /// The named supports (file order) with what they hold: their reaction outputs.
    pub reactions: Vec<(String, NodeConstraint)>,
    /// The motion-driven supports (file order): name and the model's motion part (its
    /// index there is its position here), prescribed at the reference (zero) until the
    /// inputs are applied.
    pub motions: Vec<(String, MotionPart)>,
    /// For each torque-driven revolute (file order): its name, the index of its point load
    /// (a moment about the axis) and the unit axis.
    pub torques: Vec<(String, usize, Vector3<f64>)>,
    /// For each `[[node]]` (file order), its global node index.
    pub joint_nodes: Vec<usize>,
    /// Wall time of the cross-section analysis (s): the VAM solve of a meshed section, the
    /// check of given matrices; 0 without a beam.
    pub section_seconds: f64,
}

/// Relative tolerance for a station to coincide with a node.
const AT_NODE: f64 = 1e-9;

/// Builds the beam of `model` (its `[beam]`, if any, with its `quadrature` setting) and the
/// joint nodes, which follow the beam's nodes.
pub fn build(model: &Model) -> Result<Beam, ModelError> {
    let (mut geometry, elements, section, analysis, section_seconds) = match &model.beam {
        Some(spec) => beam_elements(model, spec)?,
        None if model.nodes.is_empty() => {
            return Err(model.error(
                "beam",
                "the model has no [beam] table and no [[node]]: nothing to analyse",
            ))
        }
        None => (
            BeamGeometry {
                nodes: Vec::new(),
                elements: Vec::new(),
                length: 0.0,
            },
            Vec::new(),
            None,
            None,
            0.0,
        ),
    };
    let length = geometry.length;
    let first_joint = geometry.nodes.len();
    geometry
        .nodes
        .extend(model.nodes.iter().map(|n| Vector3::from(n.position)));
    let joint_nodes: Vec<usize> = (first_joint..geometry.nodes.len()).collect();
    let node_of = |station: Station, key: &str| -> Result<usize, ModelError> {
        match station.arc_length(length) {
            Some(s) => node_at(model, &geometry, s, key),
            None => match station {
                Station::Node(i) => Ok(first_joint + i),
                _ => unreachable!("stations without arc length are joint nodes"),
            },
        }
    };
    let frame_of = |node: usize| match node.checked_sub(first_joint) {
        Some(i) => model.nodes[i].frame,
        None => node_frame(&geometry, node),
    };
    let on_beam = |station: Station, key: &str| -> Result<f64, ModelError> {
        station
            .arc_length(length)
            .ok_or_else(|| model.error(key, "must be a station on the beam"))
    };

    let mut constraints: Vec<(NodeConstraint, String)> = Vec::new();
    let mut add_constraint = |c: NodeConstraint, key: String| -> Result<(), ModelError> {
        match constraints.iter_mut().find(|(d, _)| d.node == c.node) {
            Some((d, first)) => {
                *d = d.merged(&c).ok_or_else(|| {
                    model.error(
                        &key,
                        format!(
                            "holds rotations of the node of {first} in another basis: the \
                             two cannot be combined on one node"
                        ),
                    )
                })?;
            }
            None => constraints.push((c, key)),
        }
        Ok(())
    };
    let mut named_supports: Vec<(String, NodeConstraint)> = Vec::new();
    let mut support_nodes: Vec<usize> = Vec::new();
    let mut motions: Vec<(String, MotionPart)> = Vec::new();
    for (i, sup) in model.supports.iter().enumerate() {
        let key = format!("support[{}].at", i + 1);
        let node = node_of(sup.at, &key)?;
        let c = match &sup.fix {
            Fixity::Clamp => NodeConstraint::clamp(node),
            Fixity::Pin => NodeConstraint::pin(node),
            Fixity::Hinge { axis } => NodeConstraint::hinge(node, &Vector3::from(*axis)),
            Fixity::Dofs(list) => {
                let mut held = [false; 6];
                for d in list {
                    held[dof_index(*d)] = true;
                }
                NodeConstraint::components(node, held)
            }
        };
        // a named support's reaction is what its own constraint holds: it must be the only
        // support at its node (the reaction would be shared in no defined way)
        let previous = support_nodes.iter().position(|&n| n == node);
        if let Some(j) = previous {
            if sup.name.is_some() || model.supports[j].name.is_some() {
                return Err(model.error(
                    &key,
                    format!(
                        "support[{}] holds the same node as support[{}]: a named support \
                         (reaction outputs) must be the only one at its node; merge them",
                        i + 1,
                        j + 1
                    ),
                ));
            }
        }
        support_nodes.push(node);
        if let Some(name) = &sup.name {
            named_supports.push((name.clone(), c.clone()));
            if sup.motion.is_some() {
                motions.push((
                    name.clone(),
                    MotionPart {
                        node,
                        held: c.held,
                        value: Default::default(),
                    },
                ));
            }
        }
        add_constraint(c, key)?;
    }

    let mut loads = Vec::new();
    let mut named = Vec::new();
    for (i, l) in model.loads.iter().enumerate() {
        let key = format!("load[{}].at", i + 1);
        let nodes = match l.at {
            Station::Node(j) => vec![(first_joint + j, 1.0)],
            s => shared_by_nodes(
                &geometry,
                place_at(model, &geometry, on_beam(s, &key)?, &key)?,
            ),
        };
        named.push((l.name.clone(), loads.len()));
        loads.push(PointLoad {
            nodes,
            force: Vector3::from(l.force),
            moment: Vector3::from(l.moment),
            follower: l.follower,
            time: l.time.clone(),
        });
    }

    for (i, l) in model.distributed_loads.iter().enumerate() {
        let key = format!("distributed_load[{}]", i + 1);
        named.push((l.name.clone(), loads.len()));
        loads.push(PointLoad {
            nodes: span_weights(
                &geometry,
                on_beam(l.from, &format!("{key}.from"))?,
                on_beam(l.to, &format!("{key}.to"))?,
            ),
            force: Vector3::from(l.force),
            moment: Vector3::from(l.moment),
            follower: l.follower,
            time: l.time.clone(),
        });
    }

    let mut drives: Vec<DrivePart> = Vec::new();
    let mut torques = Vec::new();
    for (i, r) in model.revolutes.iter().enumerate() {
        let key = format!("revolute[{}].at", i + 1);
        let node = node_of(r.at, &key)?;
        let axis = Vector3::from(r.axis);
        let driven = matches!(r.drive, RevoluteDrive::Speed(_));
        if driven && drives.iter().any(|d| d.node == node) {
            return Err(model.error(&key, "the node is driven by another revolute already"));
        }
        if let Some((name, _)) = named_supports.iter().find(|(_, c)| c.node == node) {
            return Err(model.error(
                &key,
                format!(
                    "is the node of the named support `{name}`: a support with reaction \
                     outputs must be the only support or joint at its node"
                ),
            ));
        }
        add_constraint(NodeConstraint::revolute(node, &axis, driven), key.clone())?;
        match r.drive {
            RevoluteDrive::Free => {}
            RevoluteDrive::Speed(speed) => drives.push(DrivePart {
                node,
                axis,
                speed,
                law: r.time.clone(),
            }),
            RevoluteDrive::Torque(torque) => {
                torques.push((r.name.clone(), loads.len(), axis));
                loads.push(PointLoad {
                    nodes: vec![(node, 1.0)],
                    force: Vector3::zeros(),
                    moment: axis * torque,
                    follower: false,
                    time: r.time.clone(),
                });
            }
        }
    }

    let mut sensors = Vec::new();
    for (i, s) in model.sensors.iter().enumerate() {
        let key = format!("sensor[{}].at", i + 1);
        let place = match s.at {
            Station::Node(j) => SensorPlace::Node {
                node: first_joint + j,
                frame: model.nodes[j].frame,
            },
            at => SensorPlace::Beam(place_at(model, &geometry, on_beam(at, &key)?, &key)?),
        };
        sensors.push((s.name.clone(), place));
    }

    let mut strain_points = Vec::new();
    if let Some(spec) = &model.beam {
        for (i, p) in model.strain_points.iter().enumerate() {
            let key = format!("strain_point[{}]", i + 1);
            if p.section != spec.section {
                return Err(model.error(
                    &format!("{key}.section"),
                    "the strain point's section must be the beam's section (one section per beam)",
                ));
            }
            let an = analysis.as_ref().ok_or_else(|| {
                model.error(
                    &key,
                    "strain recovery needs a meshed section, not given matrices",
                )
            })?;
            let recovery = an
                .recovery_point([p.x2, p.x3])
                .map_err(|e| model.error(&format!("{key}.x2"), e.to_string()))?;
            strain_points.push(StrainProbe {
                name: p.name.clone(),
                place: place_at(model, &geometry, p.s, &format!("{key}.s"))?,
                recovery,
            });
        }
    }

    let mut bodies = Vec::new();
    for (i, b) in model.rigid_bodies.iter().enumerate() {
        let node = node_of(b.at, &format!("rigid_body[{}].at", i + 1))?;
        bodies.push(RigidBodyPart::new(
            node,
            b.mass,
            Matrix3::from_fn(|r, c| b.inertia[r][c]),
            Vector3::from(b.offset),
            frame_of(node),
        ));
    }
    let mut springs = Vec::new();
    for (i, sp) in model.springs.iter().enumerate() {
        let key = format!("spring[{}]", i + 1);
        let first = node_of(sp.at, &format!("{key}.at"))?;
        let (a, b) = match sp.to {
            Some(to) => {
                let second = node_of(to, &format!("{key}.to"))?;
                if second == first {
                    return Err(model.error(
                        &format!("{key}.to"),
                        "is the node of `at`: a spring joins two different nodes",
                    ));
                }
                (Some(first), second)
            }
            None => (None, first),
        };
        springs.push(SpringPart {
            a,
            b,
            frame: sp.frame,
            offset: a.map_or(Vector3::zeros(), |a| geometry.nodes[b] - geometry.nodes[a]),
            stiffness: sp.stiffness,
            damping: sp.damping,
        });
    }
    let constraints: Vec<NodeConstraint> = constraints.into_iter().map(|(c, _)| c).collect();
    let mut beam_model = BeamModel::new(geometry, elements, &constraints, loads);
    beam_model.set_inertia_parts(bodies, Vector3::from(model.solver.gravity));
    beam_model.set_springs(springs);
    beam_model.set_drives(drives);
    beam_model.set_motions(motions.iter().map(|(_, m)| m.clone()).collect());

    Ok(Beam {
        model: beam_model,
        section,
        sensors,
        strain_points,
        loads: named,
        reactions: named_supports,
        motions,
        torques,
        joint_nodes,
        section_seconds,
    })
}

/// The beam's elements, geometry and section of a `[beam]`, and the wall time of the section
/// analysis (s).
type BeamParts = (
    BeamGeometry,
    Vec<BeamElement>,
    Option<SectionProperties>,
    Option<SectionAnalysis>,
    f64,
);

/// Discretizes the `[beam]` and makes its elements on its section.
fn beam_elements(model: &Model, spec: &model::Beam) -> Result<BeamParts, ModelError> {
    let quadrature = if spec.full_quadrature {
        Quadrature::Full
    } else {
        Quadrature::Reduced
    };
    let geometry = geometry::discretize(
        &reference_line(&spec.line),
        spec.elements,
        spec.order,
        &Vector3::from(spec.x2),
        &twist(spec.twist.as_ref()),
    )
    .map_err(|e| model.error(&format!("beam.{}", e.key()), e.to_string()))?;
    let clock = std::time::Instant::now();
    let (properties, analysis) = section_properties(model, spec.section)?;
    let section_seconds = clock.elapsed().as_secs_f64();
    let elements = geometry
        .elements
        .iter()
        .map(|eg| {
            let x0: Vec<Vector3<f64>> = eg.nodes.iter().map(|&n| geometry.nodes[n]).collect();
            BeamElement::new(
                &x0,
                &eg.frames,
                eg.length,
                (properties.stiffness, properties.mass),
                quadrature,
            )
        })
        .collect();
    Ok((
        geometry,
        elements,
        Some(properties),
        analysis,
        section_seconds,
    ))
}

fn reference_line(line: &model::ReferenceLine) -> ReferenceLine {
    match line {
        model::ReferenceLine::Polyline(p) => {
            ReferenceLine::Polyline(p.iter().map(|q| Vector3::from(*q)).collect())
        }
        model::ReferenceLine::Arc {
            start,
            center,
            sweep,
            normal,
        } => ReferenceLine::Arc {
            start: Vector3::from(*start),
            center: Vector3::from(*center),
            sweep: *sweep,
            normal: Vector3::from(*normal),
        },
    }
}

fn twist(t: Option<&model::Twist>) -> Twist {
    match t {
        None => Twist::None,
        Some(t) => Twist::Table(t.s.iter().copied().zip(t.angle.iter().copied()).collect()),
    }
}

fn dof_index(d: Dof) -> usize {
    match d {
        Dof::U1 => 0,
        Dof::U2 => 1,
        Dof::U3 => 2,
        Dof::Theta1 => 3,
        Dof::Theta2 => 4,
        Dof::Theta3 => 5,
    }
}

/// The properties of section `index` of the model, analysed from its mesh (keeping the
/// analysis for recovery) or derived from the given matrices.
pub fn section_properties(
    model: &Model,
    index: usize,
) -> Result<(SectionProperties, Option<SectionAnalysis>), ModelError> {
    let key = format!("section[{}]", index + 1);
    match &model.sections[index].source {
        SectionSource::Mesh { mesh, materials } => {
            let an = analyze(mesh, materials).map_err(|e| model.error(&key, e.to_string()))?;
            Ok((an.properties().clone(), Some(an)))
        }
        SectionSource::Direct { stiffness, mass } => Ok((
            model::from_matrices(stiffness, mass).map_err(|e| model.error(&key, e.to_string()))?,
            None,
        )),
    }
}

fn place_at(model: &Model, g: &BeamGeometry, s: f64, key: &str) -> Result<Place, ModelError> {
    g.locate(s)
        .map(|(element, xi)| Place { element, xi, s })
        .ok_or_else(|| {
            model.error(
                key,
                format!("s = {s} lies outside the beam [0, {}]", g.length),
            )
        })
}

fn node_at(model: &Model, g: &BeamGeometry, s: f64, key: &str) -> Result<usize, ModelError> {
    g.node_at(s, AT_NODE * g.length).ok_or_else(|| {
        model.error(
            key,
            format!(
                "supports must sit on a node; s = {s} is not a node (nodes are at {:?})",
                g.node_s()
            ),
        )
    })
}

/// The nodes of the element at `place` with the weights N_i(ξ) (consistent nodal loads);
/// a station on a node gives that node alone.
fn shared_by_nodes(g: &BeamGeometry, place: Place) -> Vec<(usize, f64)> {
    let nodes = &g.elements[place.element].nodes;
    let (n, _) = lagrange(nodes.len() - 1, place.xi);
    let out: Vec<(usize, f64)> = nodes
        .iter()
        .zip(n)
        .filter(|(_, w)| w.abs() > 1e-14)
        .map(|(&i, w)| (i, w))
        .collect();
    out
}

/// Consistent nodal weights ∫ N_i ds of a uniform load per length over [a, b]: each element's
/// overlap with the span integrated by Gauss–Legendre (exact for the polynomial N_i).
fn span_weights(g: &BeamGeometry, a: f64, b: f64) -> Vec<(usize, f64)> {
    let mut weights: Vec<(usize, f64)> = Vec::new();
    for el in &g.elements {
        let (lo, hi) = (a.max(el.s_start), b.min(el.s_start + el.length));
        if hi <= lo {
            continue;
        }
        let order = el.nodes.len() - 1;
        for (t, w) in gauss_legendre(order + 1) {
            let s = 0.5 * (lo + hi) + 0.5 * (hi - lo) * t;
            let xi = 2.0 * (s - el.s_start) / el.length - 1.0;
            let (n, _) = lagrange(order, xi);
            for (&node, ni) in el.nodes.iter().zip(n) {
                let v = ni * w * 0.5 * (hi - lo);
                match weights.iter_mut().find(|(k, _)| *k == node) {
                    Some(entry) => entry.1 += v,
                    None => weights.push((node, v)),
                }
            }
        }
    }
    weights
}

/// The undeformed section frame of a node (of the first element holding it; at a polyline
/// corner, the frame before the corner).
fn node_frame(g: &BeamGeometry, node: usize) -> nalgebra::Matrix3<f64> {
    g.elements
        .iter()
        .find_map(|e| e.nodes.iter().position(|&n| n == node).map(|k| e.frames[k]))
        .unwrap_or_else(nalgebra::Matrix3::identity)
}
