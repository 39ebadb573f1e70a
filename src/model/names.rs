//! Names: the identifier rule, uniqueness within a kind, lookup by name, and the FMU's
//! shared variable namespace, where every part adds variables `<name>.<quantity>[i]`
//! (docs/model-file.md, "FMU variables").

use super::error::{Checked, Fault};
use super::schema::{Constants, ModelFile};
use std::collections::HashMap;

/// Checks that `name` can be a C identifier and an FMU structured-name prefix: an ASCII
/// letter, then ASCII letters, digits or `_`.
pub(crate) fn check_identifier(key: &str, name: &str) -> Checked {
    let mut chars = name.chars();
    let good = chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if good {
        Ok(())
    } else {
        Err(Fault::new(
            key,
            format!(
                "`{name}` is not a valid name: use an ASCII letter followed by letters, \
                 digits or `_`"
            ),
        ))
    }
}

/// Checks that no two of `names` (the `name` of `[[table]]` entries, with their 0-based
/// positions) are equal; a repeat is reported at its second occurrence.
pub(crate) fn check_unique(table: &str, names: &[(usize, &str)]) -> Checked {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for &(i, name) in names {
        if let Some(first) = seen.insert(name, i) {
            return Err(Fault::new(
                format!("{table}[{}].name", i + 1),
                format!(
                    "duplicate name `{name}`: {table}[{}] already has it",
                    first + 1
                ),
            ));
        }
    }
    Ok(())
}

/// The position of `name` among `items`, or a fault listing the names there are.
pub(crate) fn find<T>(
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

/// Quantities of each kind of part, as in `<name>.<quantity>[i]`.
const LOAD: &[&str] = &["F", "M"];
const SENSOR: &[&str] = &["u", "theta", "v", "omega", "q", "x", "a"];
const STRAIN_POINT: &[&str] = &["eps11", "eps22", "eps33", "gamma23", "gamma13", "gamma12"];
const SUPPORT: &[&str] = &["F", "M"];
const MOTION_SUPPORT: &[&str] = &["F", "M", "u", "theta", "v", "omega", "a", "alpha"];
const DISTRIBUTED_LOAD: &[&str] = &["f", "m"];
const REVOLUTE: &[&str] = &["torque"];
const ENERGY: &[&str] = &["kinetic_energy", "strain_energy"];
const ISOTROPIC: &[&str] = &["E", "nu", "rho"];
const ORTHOTROPIC: &[&str] = &["E", "G", "nu", "rho"];

/// Checks that no FMU variable would be claimed by two parts (a load and a support of the
/// same name both give `<name>.F`, for instance). Parts of different kinds may share a name
/// when their quantities differ, as the contract's load `tip` and sensor `tip` do.
pub(crate) fn check_fmu_variables(file: &ModelFile) -> Checked {
    let mut parts: Vec<(String, &str, &[&str])> = Vec::new();
    for (i, m) in file.material.iter().enumerate() {
        let quantities = match m.e {
            Constants::One(_) => ISOTROPIC,
            Constants::Three(_) => ORTHOTROPIC,
        };
        parts.push((format!("material[{}]", i + 1), &m.name, quantities));
    }
    for (i, l) in file.load.iter().enumerate() {
        parts.push((format!("load[{}]", i + 1), &l.name, LOAD));
    }
    for (i, l) in file.distributed_load.iter().enumerate() {
        parts.push((
            format!("distributed_load[{}]", i + 1),
            &l.name,
            DISTRIBUTED_LOAD,
        ));
    }
    for (i, s) in file.support.iter().enumerate() {
        if let Some(name) = &s.name {
            let quantities = if s.motion.is_some() {
                MOTION_SUPPORT
            } else {
                SUPPORT
            };
            parts.push((format!("support[{}]", i + 1), name, quantities));
        }
    }
    for (i, s) in file.sensor.iter().enumerate() {
        parts.push((format!("sensor[{}]", i + 1), &s.name, SENSOR));
    }
    for (i, r) in file.revolute.iter().enumerate() {
        if r.torque.is_some() {
            parts.push((format!("revolute[{}]", i + 1), &r.name, REVOLUTE));
        }
    }
    for (i, p) in file.strain_point.iter().enumerate() {
        parts.push((format!("strain_point[{}]", i + 1), &p.name, STRAIN_POINT));
    }
    if let Some(e) = &file.energy {
        parts.push(("energy".to_string(), &e.name, ENERGY));
    }
    let mut owners: HashMap<(&str, &str), &str> = HashMap::new();
    for (part, name, quantities) in &parts {
        for &quantity in *quantities {
            if let Some(owner) = owners.insert((name, quantity), part) {
                return Err(Fault::new(
                    format!("{part}.name"),
                    format!(
                        "the FMU variable `{name}.{quantity}` would belong both to {owner} and \
                         to {part}; rename one of them"
                    ),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers() {
        assert!(check_identifier("k", "LayeredCantilever_2").is_ok());
        for bad in ["", "2x", "_x", "a-b", "a b", "é"] {
            assert!(check_identifier("k", bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn repeats_are_reported_at_the_second_one() {
        let e = check_unique("load", &[(0, "a"), (1, "b"), (2, "a")]).unwrap_err();
        assert_eq!(e.key, "load[3].name");
        assert!(e.message.contains("load[1]"));
    }
}
