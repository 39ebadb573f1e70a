//! [`CoSimModel`] for the beam solver, [`crate::simulation::Simulation`].
//!
//! - Static analysis: every output depends on the inputs (feedthrough). After a change of an
//!   input, reading an output solves the equilibrium under the new inputs at the same time
//!   ([`CoSimModel::update_outputs`], `advance(0)`); ∂outputs/∂inputs is the tangent
//!   compliance (one LU of the tangent at the equilibrium, exact output linearizations).
//! - Dynamic analysis: the state outputs (u, theta, q, x, v, omega, strains) come from the
//!   state y reached by the last step and have no feedthrough (ModelStructure lists no
//!   dependencies, zero derivatives). The accelerations `<sensor>.a[1..3]` and the support
//!   reactions `<support>.F[1..3]`, `.M[1..3]` have feedthrough: after an input change,
//!   reading them solves M(y) ẏ = f(t, y; u) at the current state
//!   ([`Simulation::update_feedthrough`]), and their derivatives follow ∂ẏ/∂u = M⁻¹ ∂f/∂u.
//!
//! Both in [`Simulation::output_input_jacobian`].
//!
//! Observed steps ([`CoSimModel::advance_observed`], FMI 3.0 intermediate update): with
//! fixed steps the internal steps are taken one [`Simulation::advance`] at a time, each
//! recording the outputs before the observer sees them. A call interrupted at a grid point
//! gives the uninterrupted run's results bit for bit (the time grid of `crate::radau`), so
//! an observed step equals a plain one, every observation equals a run with a
//! communication point there, and stopping early leaves exactly that run's state. Off the
//! grid (`t + h` not on it to rounding) the sub-steps are the `⌈remaining/dt − 10⁻⁹⌉` equal
//! steps of the plain call, counted again from each step: equal to rounding (one sub-step,
//! `h < dt`: bit for bit). With error control the integrator observes its own accepted
//! steps ([`Simulation::advance_observed`]): stopping at one leaves the state there, as a
//! communication point there would (the step sizes that follow are the controller's, so a
//! continued run agrees with an uninterrupted one to the tolerance, not bit for bit). In
//! statics: one observation at the end of the call.

use crate::cosim::{CoSimModel, StepObserver};
use crate::model::{Analysis, Model};
use crate::simulation::Simulation;
use nalgebra::DMatrix;
use std::ops::ControlFlow;

/// Whether `t` has reached `end` on a grid of step `dt`: within `10⁻⁹·dt + 4 ulp`, the
/// tolerance within which the integrator's fixed steps end on a grid point rather than at
/// the requested time (`crate::radau::TimeGrid::point_near`).
fn reached(t: f64, end: f64, dt: f64) -> bool {
    end - t <= 1e-9 * dt + 4.0 * f64::EPSILON * t.abs().max(end.abs())
}

/// The fixed internal steps of `advance(h)` one at a time, observed after each (module
/// documentation); on error the state before the call is restored.
fn advance_stepwise(
    sim: &mut Simulation,
    h: f64,
    dt: f64,
    observe: &mut StepObserver<'_>,
) -> Result<ControlFlow<()>, String> {
    let start = sim.time();
    let end = start + h;
    let before = sim.snapshot();
    let mut remaining = h;
    loop {
        let n = (remaining / dt - 1e-9).ceil().max(1.0);
        if let Err(e) = sim.advance(remaining / n) {
            sim.restore(&before);
            return Err(e.to_string());
        }
        if observe(sim.time() - start, sim.outputs()).is_break() {
            return Ok(ControlFlow::Break(()));
        }
        if reached(sim.time(), end, dt) {
            return Ok(ControlFlow::Continue(()));
        }
        remaining = end - sim.time();
    }
}

/// Builds the beam simulation of `model`.
pub fn build(model: &Model) -> Result<Box<dyn CoSimModel>, String> {
    Ok(Box::new(
        Simulation::from_model(model).map_err(|e| e.to_string())?,
    ))
}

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
    fn advance_observed(
        &mut self,
        h: f64,
        observe: &mut StepObserver<'_>,
    ) -> Result<ControlFlow<()>, String> {
        match self.fixed_step() {
            Some(dt) => advance_stepwise(self, h, dt, observe),
            // error control (and statics: once): the integrator's own accepted steps
            None => {
                let start = self.time();
                Simulation::advance_observed(self, h, &mut |t, outputs| observe(t - start, outputs))
                    .map_err(|e| e.to_string())
            }
        }
    }
    fn steps_taken(&self) -> usize {
        self.counters().map_or(0, |c| c.steps)
    }

    fn build_note(&self) -> Option<String> {
        Some(format!(
            "section analysis {:.3} ms",
            1e3 * Simulation::section_seconds(self)
        ))
    }

    fn statistics(&self) -> Option<String> {
        Simulation::statistics(self).map(|s| s.to_string())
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
        Simulation::output_input_jacobian(self).map_err(|e| e.to_string())
    }
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), String> {
        Simulation::set_parameter(self, name, value).map_err(|e| e.to_string())
    }
}
