//! The model file of a controller FMU: `[model]` (name, description) and `[controller]`,
//! a PID law ([`crate::pid`]) from a measurement and a setpoint to an actuation:
//!
//! ```toml
//! [model]
//! name = "PidController"
//! description = "..."
//!
//! [controller]
//! kp = 200.0                 # proportional gain (default 0)
//! ki = 0.0                   # integral gain, 1/s (default 0)
//! kd = 0.0                   # derivative gain, s (default 0)
//! derivative_filter = 0.0    # Tf (s) of kd·s/(1 + Tf·s); 0: backward difference (default)
//! actuation_min = -2.0e4     # output limits, min < max
//! actuation_max = 2.0e4
//! measurement_unit = "m/s"   # optional: units of the measurement/setpoint and actuation,
//! actuation_unit = "N"       #   from the FMU's unit list (m, rad, m/s, rad/s, N, N.m, ...)
//! ```
//!
//! A file is a controller's when it has a top-level `[controller]` table.

use super::error::Fault;
use super::names::check_identifier;
use super::schema::ModelInfo;
use super::ModelError;
use crate::pid::PidSettings;
use crate::units::UNITS;
use serde::Deserialize;

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerFile {
    model: ModelInfo,
    controller: ControllerEntry,
}

/// `[controller]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerEntry {
    #[serde(default)]
    kp: f64,
    #[serde(default)]
    ki: f64,
    #[serde(default)]
    kd: f64,
    #[serde(default)]
    derivative_filter: f64,
    actuation_min: f64,
    actuation_max: f64,
    measurement_unit: Option<String>,
    actuation_unit: Option<String>,
}

/// A checked controller model file.
#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    /// `[model].name`, the FMU's modelIdentifier.
    pub name: String,
    /// `[model].description`.
    pub description: String,
    /// The PID settings.
    pub settings: PidSettings,
    /// Unit of the measurement and the setpoint, if given.
    pub measurement_unit: Option<&'static str>,
    /// Unit of the actuation, if given.
    pub actuation_unit: Option<&'static str>,
}

/// Whether the model file text describes a controller (has a top-level `[controller]`
/// table). Text that is not TOML is not (the beam parser then reports the syntax error).
pub fn is_controller(text: &str) -> bool {
    text.parse::<toml::Table>()
        .is_ok_and(|t| t.get("controller").is_some_and(|c| c.is_table()))
}

fn unit(key: &str, name: &Option<String>) -> Result<Option<&'static str>, Fault> {
    let Some(name) = name else {
        return Ok(None);
    };
    UNITS
        .iter()
        .find(|u| u.name == name)
        .map(|u| Some(u.name))
        .ok_or_else(|| {
            Fault::new(
                key,
                format!(
                    "unknown unit `{name}`; known: {}",
                    UNITS.iter().map(|u| u.name).collect::<Vec<_>>().join(", ")
                ),
            )
        })
}

fn check(file: &ControllerFile) -> Result<Controller, Fault> {
    check_identifier("model.name", &file.model.name)?;
    let c = &file.controller;
    if c.derivative_filter < 0.0 {
        return Err(Fault::new(
            "controller.derivative_filter",
            format!("must be >= 0 (s), got {}", c.derivative_filter),
        ));
    }
    if c.actuation_min >= c.actuation_max {
        return Err(Fault::new(
            "controller.actuation_max",
            format!(
                "must be > actuation_min = {}, got {}",
                c.actuation_min, c.actuation_max
            ),
        ));
    }
    Ok(Controller {
        name: file.model.name.clone(),
        description: file.model.description.clone(),
        settings: PidSettings {
            kp: c.kp,
            ki: c.ki,
            kd: c.kd,
            filter: c.derivative_filter,
            min: c.actuation_min,
            max: c.actuation_max,
        },
        measurement_unit: unit("controller.measurement_unit", &c.measurement_unit)?,
        actuation_unit: unit("controller.actuation_unit", &c.actuation_unit)?,
    })
}

/// Checks the controller model file text `text`; errors name `file_name`, the line and key.
pub fn parse_controller(text: &str, file_name: &str) -> Result<Controller, ModelError> {
    let (file, locator) = super::read::<ControllerFile>(text, file_name)?;
    check(&file).map_err(|fault| locator.error(fault))
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "[model]\nname = \"Pid\"\n\n[controller]\nkp = 2.0\nki = 0.5\n\
                        actuation_min = -1.0\nactuation_max = 1.0\nactuation_unit = \"N\"\n";

    #[test]
    fn a_controller_file_reads_with_defaults() {
        assert!(is_controller(FILE));
        assert!(!is_controller("[model]\nname = \"Beam\"\n"));
        let c = parse_controller(FILE, "c.toml").unwrap();
        assert_eq!(c.name, "Pid");
        assert_eq!(
            c.settings,
            PidSettings {
                kp: 2.0,
                ki: 0.5,
                kd: 0.0,
                filter: 0.0,
                min: -1.0,
                max: 1.0
            }
        );
        assert_eq!((c.measurement_unit, c.actuation_unit), (None, Some("N")));
    }

    #[test]
    fn errors_name_the_line_and_key() {
        let bad = FILE.replace("actuation_max = 1.0", "actuation_max = -2.0");
        let e = parse_controller(&bad, "c.toml").unwrap_err().to_string();
        assert_eq!(
            e,
            "c.toml:8: controller.actuation_max: must be > actuation_min = -1, got -2"
        );
        let bad = FILE.replace("ki = 0.5", "ki = 0.5\nderivative_filter = -1.0");
        let e = parse_controller(&bad, "c.toml").unwrap_err().to_string();
        assert!(
            e.starts_with("c.toml:7: controller.derivative_filter: must be >= 0"),
            "{e}"
        );
        let bad = FILE.replace("\"N\"", "\"furlong\"");
        let e = parse_controller(&bad, "c.toml").unwrap_err().to_string();
        assert!(e.starts_with("c.toml:9: controller.actuation_unit: unknown unit `furlong`"));
        let bad = FILE.replace("kp = 2.0", "kp = 2.0\ngain = 1.0");
        let e = parse_controller(&bad, "c.toml").unwrap_err().to_string();
        assert!(e.contains(":6:") && e.contains("gain"), "{e}");
        let bad = FILE.replace("kp = 2.0", "kp = nan");
        let e = parse_controller(&bad, "c.toml").unwrap_err().to_string();
        assert!(
            e.starts_with("c.toml:5: controller.kp: must be a finite number"),
            "{e}"
        );
        let bad = FILE.replace("actuation_min = -1.0\n", "");
        let e = parse_controller(&bad, "c.toml").unwrap_err().to_string();
        assert!(
            e.contains("controller.actuation_min") && e.contains("missing"),
            "{e}"
        );
    }
}
