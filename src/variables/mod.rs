//! The one table of an FMU's variables: inputs (loads), outputs (sensors, strain points, …)
//! and parameters (material constants, solver settings). The same table drives the FMI
//! get/set dispatch, the modelDescription.xml, the documentation page and the GUID.
//!
//! Value references are the row indices: inputs first, then outputs, then parameters.
//! Parameters are read from the model file's TOML text (so that their start values are the
//! file's numbers, bit for bit) and written back into it to rebuild the model when they are
//! changed ([`with_parameters`]).
//!
//! Fixed parameters (material constants, the internal step `solver.dt`) shape what is built
//! at the end of initialization: the section analysis, the mesh of time steps. Tunable
//! parameters can change between communication steps and act from the next solve on:
//! `solver.tolerance` and, when the model file gives it, `solver.gravity[1..3]`.
//! (The loads need no scale parameters: they are inputs, settable at every step.)

mod names;
mod parameters;
mod table;
#[cfg(test)]
mod tests;

pub use names::{describe_input, describe_output, split_name};
pub use parameters::{parameters, with_parameters, DT_MIN, TOLERANCE_MIN};
pub use table::fnv1a64;

/// FMI causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set by the importer, held over a step.
    Input,
    /// Computed by the FMU.
    Output,
    /// Set before initialization (fixed) or also between steps (tunable).
    Parameter,
}

impl Causality {
    /// The XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Parameter => "parameter",
        }
    }
}

/// FMI variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// May change between communication points (parameters only).
    Tunable,
    /// Varies with time.
    Continuous,
}

impl Variability {
    /// The XML attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Continuous => "continuous",
        }
    }
}

/// What a variable's value is bound to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Input `i` of the simulation.
    Input(usize),
    /// Output `i` of the simulation.
    Output(usize),
    /// Parameter `i` of [`VariableTable::parameters`].
    Parameter(usize),
}

/// One scalar variable (all are Real).
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Structured name (`tip.F[3]`, `stiff.E`, `solver.dt`).
    pub name: String,
    /// Its value reference (= its row in the table).
    pub value_reference: u32,
    /// One line for people.
    pub description: String,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Start value (inputs and parameters: `initial = "exact"`); outputs have none
    /// (`initial = "calculated"`).
    pub start: Option<f64>,
    /// Unit name, one of [`UNITS`] (`"1"` for dimensionless quantities); `None` where it is
    /// unknown (a controller's signals without a declared unit).
    pub unit: Option<&'static str>,
    /// Display unit (a [`DisplayUnit`] of `unit`).
    pub display_unit: Option<&'static str>,
    /// Smallest valid value.
    pub min: Option<f64>,
    /// Largest valid value.
    pub max: Option<f64>,
    /// Which of `min`, `max` are themselves invalid (FMI 2.0 has no attribute for that: the
    /// description says so, and fmi2SetReal checks it).
    pub open: OpenBounds,
    /// Binding.
    pub role: Role,
}

/// Exclusive bounds: `min: true` means values must be `> min`, not `>= min` (e.g. a
/// Young's modulus `E > 0`); likewise `max`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpenBounds {
    /// `min` itself is invalid.
    pub min: bool,
    /// `max` itself is invalid.
    pub max: bool,
}

impl OpenBounds {
    /// Both bounds exclusive.
    pub const BOTH: OpenBounds = OpenBounds {
        min: true,
        max: true,
    };
    /// Only the lower bound exclusive.
    pub const MIN: OpenBounds = OpenBounds {
        min: true,
        max: false,
    };
    /// Only the upper bound exclusive.
    pub const MAX: OpenBounds = OpenBounds {
        min: false,
        max: true,
    };
}

/// The interval `min`..`max` in the usual notation: `(0, inf)`, `[1e-14, 1)`, `(-1, 0.5)`.
pub fn range_text(min: Option<f64>, max: Option<f64>, open: OpenBounds) -> String {
    format!(
        "{}{}, {}{}",
        if open.min || min.is_none() { '(' } else { '[' },
        min.map_or("-inf".to_string(), |m| m.to_string()),
        max.map_or("inf".to_string(), |m| m.to_string()),
        if open.max || max.is_none() { ')' } else { ']' },
    )
}

impl Variable {
    /// Whether `v` may be set: finite (FMI 2.0.2 §2.1.7 gives no meaning to NaN or ±Inf
    /// for a Real variable) and within `min`/`max` (§2.2.7; exclusive where [`OpenBounds`]
    /// says so). `Err` says why, naming the variable.
    pub fn check_value(&self, v: f64) -> Result<(), String> {
        if !v.is_finite() {
            return Err(format!("`{}` = {v} is not a finite number", self.name));
        }
        let below = self.min.is_some_and(|m| v < m || (self.open.min && v == m));
        let above = self.max.is_some_and(|m| v > m || (self.open.max && v == m));
        if below || above {
            return Err(format!(
                "`{}` = {v} is outside its valid range {}",
                self.name,
                range_text(self.min, self.max, self.open)
            ));
        }
        Ok(())
    }
}

pub use crate::units::{DisplayUnit, Unit, UNITS};

/// The unit of dimensionless variables.
pub const DIMENSIONLESS: Option<&str> = Some("1");

/// Where a parameter lives in the model file: `[[material]]` entry `index`, key `key`,
/// component `component` (arrays); or `[solver]` key `key`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ParameterPath {
    /// A material constant.
    Material {
        /// Entry of the `material` array (0-based, file order).
        index: usize,
        /// `E`, `G`, `nu` or `rho`.
        key: &'static str,
        /// Array component (0-based) for orthotropic constants.
        component: Option<usize>,
    },
    /// A `[solver]` setting.
    Solver {
        /// `dt`, `tolerance`, `max_steps` or `gravity`.
        key: &'static str,
        /// Array component (0-based) for `gravity`.
        component: Option<usize>,
    },
    /// A key of another top-level table (the gains of a controller's `[controller]`).
    Key {
        /// The table.
        table: &'static str,
        /// The key.
        key: &'static str,
    },
}

/// A parameter: where it lives and how it is described.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Variable name.
    pub name: String,
    /// Location in the model file.
    pub path: ParameterPath,
    /// The model file's value.
    pub start: f64,
    /// Description.
    pub description: String,
    /// Unit.
    pub unit: Option<&'static str>,
    /// Display unit.
    pub display_unit: Option<&'static str>,
    /// Smallest valid value.
    pub min: Option<f64>,
    /// Largest valid value.
    pub max: Option<f64>,
    /// Which bounds are exclusive.
    pub open: OpenBounds,
    /// Fixed (`false`: set before the end of initialization) or tunable (also between
    /// steps, acting from the next step on).
    pub tunable: bool,
}

/// The variables of one FMU, with its model structure.
#[derive(Clone, Debug, PartialEq)]
pub struct VariableTable {
    /// `[model].name`: the modelIdentifier.
    pub model_name: String,
    /// `[model].description`.
    pub description: String,
    /// All variables, in value-reference order.
    pub variables: Vec<Variable>,
    /// The parameters ([`Role::Parameter`] indexes this).
    pub parameters: Vec<Parameter>,
    /// Number of inputs (value references `0..inputs`).
    pub inputs: usize,
    /// Number of outputs (value references `inputs..inputs + outputs`).
    pub outputs: usize,
    /// Per output: direct dependence on the inputs.
    pub feedthrough: Vec<bool>,
    /// Static analysis (every output depends on the inputs, also initially).
    pub is_static: bool,
    /// The solver's internal step, if the model file gives one.
    pub dt: Option<f64>,
}

impl VariableTable {
    /// Whether two vectors of parameter values (in [`VariableTable::parameters`] order)
    /// agree, bit for bit, in their fixed (non-tunable) parameters: whether a model built
    /// with one serves the other.
    pub fn fixed_parameters_equal(&self, a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .zip(&self.parameters)
                .all(|((x, y), p)| p.tunable || x.to_bits() == y.to_bits())
    }
}
