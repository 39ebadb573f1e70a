//! The scalar fields recovered at a section point (Wang 2015 eq. 16 through
//! [`RecoveryPoint`]): a 3D strain component (the output names of docs/model-file.md,
//! engineering shears, deformed section frame), a stress component σ = D ε, or the von Mises
//! stress.

use super::VizError;
use crate::section::recovery::{to_output_order, von_mises};
use crate::section::RecoveryPoint;
use nalgebra::Vector6;

/// Field names, in the contract's output order: strains, then stresses, then von Mises.
pub const FIELD_NAMES: [&str; 13] = [
    "eps11",
    "eps22",
    "eps33",
    "gamma23",
    "gamma13",
    "gamma12",
    "sigma11",
    "sigma22",
    "sigma33",
    "sigma23",
    "sigma13",
    "sigma12",
    "von_mises",
];

/// Readable labels of [`FIELD_NAMES`] (for plot titles).
const LABELS: [&str; 13] = [
    "ε11",
    "ε22",
    "ε33",
    "γ23",
    "γ13",
    "γ12",
    "σ11",
    "σ22",
    "σ33",
    "σ23",
    "σ13",
    "σ12",
    "von Mises",
];

/// One of the [`FIELD_NAMES`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field(usize);

impl Field {
    /// The field named `name` (one of [`FIELD_NAMES`]).
    pub fn parse(name: &str) -> Result<Field, VizError> {
        FIELD_NAMES
            .iter()
            .position(|n| *n == name)
            .map(Field)
            .ok_or_else(|| {
                VizError(format!(
                    "unknown field `{name}`; valid: {}",
                    FIELD_NAMES.join(", ")
                ))
            })
    }

    /// Its name, as in [`FIELD_NAMES`].
    pub fn name(self) -> &'static str {
        FIELD_NAMES[self.0]
    }

    /// A readable label (Greek letters).
    pub fn label(self) -> &'static str {
        LABELS[self.0]
    }

    /// Whether this is a stress (Pa) rather than a strain (–).
    pub fn is_stress(self) -> bool {
        self.0 >= 6
    }

    /// The field at `point` for the sectional strains ε* = [γ11, 2γ12, 2γ13, κ1, κ2, κ3].
    pub fn value(self, point: &RecoveryPoint, eps: &Vector6<f64>) -> f64 {
        match self.0 {
            0..6 => to_output_order(&point.strain_of(eps))[self.0],
            6..12 => to_output_order(&point.stress_of(eps))[self.0 - 6],
            _ => von_mises(&point.stress_of(eps)),
        }
    }
}

impl Default for Field {
    /// eps11.
    fn default() -> Self {
        Field(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_valid_ones() {
        for name in FIELD_NAMES {
            assert_eq!(Field::parse(name).unwrap().name(), name);
        }
        let err = Field::parse("eps13").unwrap_err().0;
        assert!(err.contains("eps13") && err.contains("gamma13"), "{err}");
    }
}
