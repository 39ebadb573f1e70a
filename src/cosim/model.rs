//! What an FMI layer needs from a simulation: [`CoSimModel`], and from a kind of model file:
//! [`ModelKind`]. The real ones live in `crate::models` (the beam solver of a model file and
//! the controller); tests drive the FMI machinery with small stand-ins.

use super::source::ModelSource;
use crate::variables::{Parameter, VariableTable};
use nalgebra::DMatrix;
use std::ops::ControlFlow;

/// What [`CoSimModel::advance_observed`] calls after each accepted internal step:
/// `observe(τ, outputs)` with `τ` the time since the start of the call (s) and the outputs
/// at that step; [`ControlFlow::Break`] stops the call there.
pub type StepObserver<'a> = dyn FnMut(f64, &[f64]) -> ControlFlow<()> + 'a;

/// A model advancing in time with held inputs, as a co-simulation slave sees it.
///
/// Inputs and outputs are plain `f64` arrays in the order of [`CoSimModel::input_names`] and
/// [`CoSimModel::output_names`]; the names follow docs/model-file.md, "FMU variables"
/// (`tip.F[3]`, `tip.u[1]`, …).
pub trait CoSimModel {
    /// Input names, e.g. `<load>.F[1]` … `<load>.M[3]` (six per load).
    fn input_names(&self) -> Vec<String>;
    /// Output names, e.g. `<sensor>.u[1]` … and `<point>.eps11` ….
    fn output_names(&self) -> Vec<String>;
    /// Per output: whether it depends directly on the inputs (feedthrough: every output of a
    /// static analysis, accelerations and reactions of a dynamic one).
    fn feedthrough(&self) -> Vec<bool>;
    /// Whether each step solves equilibrium (static analysis) rather than integrating in time.
    fn is_static(&self) -> bool;
    /// Current input values (start values: the model file's).
    fn inputs(&self) -> &[f64];
    /// Sets input `i` (held over the next steps).
    fn set_input(&mut self, i: usize, v: f64);
    /// Outputs at the current time.
    fn outputs(&self) -> &[f64];
    /// Internal step (s): `advance(h)` takes steps of exactly `dt` on the grid `j·dt` when
    /// `t + h` lies on it to rounding, else `ceil(h / dt)` equal sub-steps (fixed steps; ∞
    /// for static or adaptive models without `dt`).
    fn dt(&self) -> f64;
    /// Advances by `h` > 0 with the inputs held; on error the state is unchanged.
    fn advance(&mut self, h: f64) -> Result<(), String>;
    /// [`CoSimModel::advance`], calling `observe` after each accepted internal step with
    /// the outputs of that step; when it answers [`ControlFlow::Break`] the call ends there
    /// and returns `Break`, leaving the model at that step (a consistent state: later calls
    /// continue from it as from a communication point there). `Continue` when `h` was
    /// covered. On error the state is the one before the call. By default one internal step
    /// (the whole of `advance`, observed at `τ = h`).
    fn advance_observed(
        &mut self,
        h: f64,
        observe: &mut StepObserver<'_>,
    ) -> Result<ControlFlow<()>, String> {
        self.advance(h)?;
        Ok(observe(h, self.outputs()))
    }
    /// What building the model took apart from the whole (logged at instantiation), e.g. the
    /// section analysis; none by default.
    fn build_note(&self) -> Option<String> {
        None
    }
    /// Internal steps taken so far (for the solver log; fixed or adaptive); 0 by default.
    fn steps_taken(&self) -> usize {
        0
    }
    /// The solver statistics so far (`name: value` lines), logged at fmi2Terminate under
    /// `logStatistics`; none by default.
    fn statistics(&self) -> Option<String> {
        None
    }
    /// Recomputes the outputs at the current time after inputs changed (outputs with
    /// feedthrough); on error the state is unchanged. Nothing to do by default.
    fn update_outputs(&mut self) -> Result<(), String> {
        Ok(())
    }
    /// The complete state (everything later steps depend on) as bytes.
    fn state_to_bytes(&self) -> Vec<u8>;
    /// Restores a state from [`CoSimModel::state_to_bytes`] of a model built from the same
    /// model file and parameters; on error the state is unchanged.
    fn state_from_bytes(&mut self, bytes: &[u8]) -> Result<(), String>;
    /// Whether `bytes` would restore ([`CoSimModel::state_from_bytes`]), without keeping
    /// them: the current state is written first and put back (bit for bit, as a rollback).
    /// fmi2DeSerializeFMUstate refuses what a later fmi2SetFMUstate could not restore.
    fn check_state_bytes(&mut self, bytes: &[u8]) -> Result<(), String> {
        let current = self.state_to_bytes();
        self.state_from_bytes(bytes)?;
        self.state_from_bytes(&current)
            .map_err(|e| format!("the current state could not be put back: {e}"))
    }
    /// ∂outputs/∂inputs at the current point (rows: outputs, columns: inputs).
    fn output_input_jacobian(&mut self) -> Result<DMatrix<f64>, String>;
    /// Sets the tunable parameter `name` (its FMU variable name) for the next steps and
    /// solves; the state is untouched. None by default.
    fn set_parameter(&mut self, name: &str, _value: f64) -> Result<(), String> {
        Err(format!("`{name}` is not a tunable parameter of this model"))
    }
}

/// A kind of model file: how an instance gets its simulation and variable table from the
/// file, and rebuilds the simulation when parameters change (e.g. every beam builder of
/// `crate::models`: the model file of docs/model-file.md, its parameters written back into
/// the TOML text).
pub trait ModelKind {
    /// Checks the model file and builds its simulation and variable table.
    fn open(&self, source: &ModelSource) -> Result<(Box<dyn CoSimModel>, VariableTable), String>;
    /// A new simulation of the model file with `parameters` set to `values`.
    fn rebuild(
        &self,
        source: &ModelSource,
        parameters: &[Parameter],
        values: &[f64],
    ) -> Result<Box<dyn CoSimModel>, String>;
}
