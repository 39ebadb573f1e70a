//! [`CoSimModel`] for the beam solver, [`crate::simulation::Simulation`].
//!
//! - Static analysis: every output depends on the inputs (feedthrough). After a change of an
//!   input, reading an output solves the equilibrium under the new inputs at the same time
//!   ([`CoSimModel::update_outputs`], `advance(0)`); ∂outputs/∂inputs is the tangent
//!   compliance, from central differences of re-solved equilibria (snapshot/restore around
//!   each, so the state is untouched).
//! - Dynamic analysis: the state outputs (u, theta, q, x, v, omega, strains) come from the
//!   state y reached by the last step and have no feedthrough (ModelStructure lists no
//!   dependencies, zero derivatives). The accelerations `<sensor>.a[1..3]` have feedthrough:
//!   after an input change, reading them solves M(y) ẏ = f(t, y; u) at the current state
//!   ([`Simulation::update_feedthrough`]), and ∂a/∂u = M⁻¹ ∂f/∂u
//!   ([`Simulation::acceleration_jacobian`]: one LU of M, ∂f/∂u by central differences of
//!   the residual, which is affine in the loads).

use super::model::CoSimModel;
use crate::model::{Analysis, Model};
use crate::simulation::Simulation;
use nalgebra::DMatrix;

/// Builds the beam simulation of `model`.
pub fn build(model: &Model) -> Result<Box<dyn CoSimModel>, String> {
    Ok(Box::new(
        Simulation::from_model(model).map_err(|e| e.to_string())?,
    ))
}

/// Relative size of the finite-difference perturbation of an input.
const FD_STEP: f64 = 1e-6;

impl CoSimModel for Simulation {
    fn input_names(&self) -> Vec<String> {
        Simulation::input_names(self)
    }
    fn output_names(&self) -> Vec<String> {
        Simulation::output_names(self)
    }
    fn feedthrough(&self) -> Vec<bool> {
        Simulation::feedthrough(self)
    }
    fn is_static(&self) -> bool {
        self.analysis() == Analysis::Static
    }
    fn inputs(&self) -> &[f64] {
        Simulation::inputs(self)
    }
    fn set_input(&mut self, i: usize, v: f64) {
        Simulation::set_input(self, i, v)
    }
    fn outputs(&self) -> &[f64] {
        Simulation::outputs(self)
    }
    fn dt(&self) -> f64 {
        Simulation::dt(self)
    }
    fn advance(&mut self, h: f64) -> Result<(), String> {
        Simulation::advance(self, h).map_err(|e| e.to_string())
    }
    fn steps_taken(&self) -> usize {
        self.counters().map_or(0, |c| c.steps)
    }
    fn update_outputs(&mut self) -> Result<(), String> {
        Simulation::update_feedthrough(self).map_err(|e| e.to_string())
    }
    fn state_to_bytes(&self) -> Vec<u8> {
        Simulation::state_to_bytes(self)
    }
    fn state_from_bytes(&mut self, bytes: &[u8]) -> Result<(), String> {
        Simulation::state_from_bytes(self, bytes).map_err(|e| e.to_string())
    }
    fn output_input_jacobian(&mut self) -> Result<DMatrix<f64>, String> {
        let (ni, no) = (self.inputs().len(), self.outputs().len());
        let mut j = DMatrix::zeros(no, ni);
        if self.analysis() != Analysis::Static {
            return Simulation::acceleration_jacobian(self).map_err(|e| e.to_string());
        }
        let base = self.snapshot();
        let u0 = self.inputs().to_vec();
        let scale = u0.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
        let solve = |sim: &mut Simulation, c: usize, v: f64| -> Result<Vec<f64>, String> {
            Simulation::set_input(sim, c, v);
            let r = Simulation::advance(sim, 0.0).map(|_| sim.outputs().to_vec());
            sim.restore(&base);
            r.map_err(|e| e.to_string())
        };
        for c in 0..ni {
            let d = FD_STEP * scale;
            let up = solve(self, c, u0[c] + d)?;
            let down = solve(self, c, u0[c] - d)?;
            for r in 0..no {
                j[(r, c)] = (up[r] - down[r]) / (2.0 * d);
            }
        }
        Ok(j)
    }
}
