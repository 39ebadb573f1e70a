//! Names of variables: splitting them into object, quantity and component, and the
//! description and units an input or output gets from its name.
use super::DIMENSIONLESS;

/// A name split into object, quantity and (1-based) component: `tip.u[3]` →
/// (`tip`, `u`, `Some(3)`), `p1.eps11` → (`p1`, `eps11`, `None`).
pub fn split_name(name: &str) -> (&str, &str, Option<usize>) {
    let (base, index) = match name.strip_suffix(']').and_then(|n| n.rsplit_once('[')) {
        Some((b, i)) => (b, i.parse().ok()),
        None => (name, None),
    };
    match base.rsplit_once('.') {
        Some((object, quantity)) => (object, quantity, index),
        None => ("", base, index),
    }
}

/// Description, unit and display unit of an output, from its name.
pub fn describe_output(name: &str) -> (String, Option<&'static str>, Option<&'static str>) {
    let (object, quantity, index) = split_name(name);
    let axis = |what: &str| match index {
        Some(i) => format!("{object}: {what}, i{i} component (inertial frame)"),
        None => format!("{object}: {what}"),
    };
    match quantity {
        "u" => (
            axis("displacement of the reference line"),
            Some("m"),
            Some("mm"),
        ),
        "x" => (
            axis("position of the reference line"),
            Some("m"),
            Some("mm"),
        ),
        "theta" => (
            axis("rotation vector of the section, undeformed to deformed, unwrapped in time"),
            Some("rad"),
            Some("deg"),
        ),
        "q" => (
            format!(
                "{object}: unit quaternion of the deformed section frame, component {} ({})",
                index.unwrap_or(0),
                if index == Some(1) {
                    "scalar part"
                } else {
                    "vector part"
                }
            ),
            DIMENSIONLESS,
            None,
        ),
        "v" => (axis("velocity of the reference line"), Some("m/s"), None),
        "omega" => (
            axis("angular velocity of the section"),
            Some("rad/s"),
            Some("deg/s"),
        ),
        "a" => (
            axis("acceleration of the reference line"),
            Some("m/s2"),
            None,
        ),
        "F" => (axis("support reaction force"), Some("N"), None),
        "kinetic_energy" => (
            format!("{object}: kinetic energy of the beam and rigid bodies"),
            Some("J"),
            None,
        ),
        "strain_energy" => (
            format!("{object}: elastic energy of the beam and springs"),
            Some("J"),
            None,
        ),
        "M" => (axis("support reaction moment"), Some("N.m"), None),
        "eps11" | "eps22" | "eps33" => (
            format!("{object}: normal strain {quantity} (3D, deformed section frame)"),
            DIMENSIONLESS,
            None,
        ),
        "gamma23" | "gamma13" | "gamma12" => (
            format!("{object}: engineering shear strain {quantity} (3D, deformed section frame)"),
            DIMENSIONLESS,
            None,
        ),
        _ => (format!("output {name}"), None, None),
    }
}

/// Description and unit of an input, from its name and whether its load is a follower.
pub fn describe_input(name: &str, follower: bool) -> (String, Option<&'static str>) {
    let (object, quantity, index) = split_name(name);
    let frame = if follower {
        format!(
            "x{} axis of the section frame (follower)",
            index.unwrap_or(0)
        )
    } else {
        format!("i{} (inertial frame, dead load)", index.unwrap_or(0))
    };
    match quantity {
        "F" => (format!("{object}: point force along {frame}"), Some("N")),
        "M" => (format!("{object}: point moment about {frame}"), Some("N.m")),
        "torque" => (
            format!("{object}: drive torque about the revolute joint's axis"),
            Some("N.m"),
        ),
        "f" => (
            format!("{object}: distributed force per unit length along {frame}"),
            Some("N/m"),
        ),
        "m" => (
            format!("{object}: distributed moment per unit length about {frame}"),
            Some("N.m/m"),
        ),
        "u" => (
            format!(
                "{object}: prescribed displacement of the support's node along i{} (inertial)",
                index.unwrap_or(0)
            ),
            Some("m"),
        ),
        "theta" => (
            format!(
                "{object}: prescribed rotation of the support's section frame, rotation-vector \
                 component {} (inertial)",
                index.unwrap_or(0)
            ),
            Some("rad"),
        ),
        "v" | "a" => (
            format!(
                "{object}: prescribed {} of the support's node along i{} (inertial), at the \
                 start of each step",
                if quantity == "v" {
                    "velocity"
                } else {
                    "acceleration"
                },
                index.unwrap_or(0)
            ),
            Some(if quantity == "v" { "m/s" } else { "m/s2" }),
        ),
        "omega" | "alpha" => (
            format!(
                "{object}: prescribed angular {} of the support's section frame, i{} \
                 component (inertial), at the start of each step",
                if quantity == "omega" {
                    "velocity"
                } else {
                    "acceleration"
                },
                index.unwrap_or(0)
            ),
            Some(if quantity == "omega" {
                "rad/s"
            } else {
                "rad/s2"
            }),
        ),
        _ => (format!("input {name}"), None),
    }
}
