//! What the FMI layer needs from a simulation: [`CoSimModel`]. The real one is the beam
//! solver of a model file; tests drive the FMI machinery with small stand-ins.

use crate::model::Model;
use nalgebra::DMatrix;

/// A model advancing in time with held inputs, as a co-simulation slave sees it.
///
/// Inputs and outputs are plain `f64` arrays in the order of [`CoSimModel::input_names`] and
/// [`CoSimModel::output_names`]; the names follow CONTRACT.md (`tip.F[3]`, `tip.u[1]`, …).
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
    /// Internal step (s): `advance(h)` takes `ceil(h / dt)` equal sub-steps (fixed steps; ∞
    /// for static or adaptive models without `dt`).
    fn dt(&self) -> f64;
    /// Advances by `h` > 0 with the inputs held; on error the state is unchanged.
    fn advance(&mut self, h: f64) -> Result<(), String>;
    /// Internal steps taken so far (for the solver log; fixed or adaptive); 0 by default.
    fn steps_taken(&self) -> usize {
        0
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
    /// ∂outputs/∂inputs at the current point (rows: outputs, columns: inputs).
    fn output_input_jacobian(&mut self) -> Result<DMatrix<f64>, String>;
}

/// Builds the simulation of a checked model file.
pub type Builder = fn(&Model) -> Result<Box<dyn CoSimModel>, String>;
