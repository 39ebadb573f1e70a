//! The solver statistics of a simulation (`logStatistics`, `beamfmu simulate --stats`).

use crate::radau::Counters;
use std::fmt;

/// Solver statistics of a dynamic run, as RADAU5 and scipy's `solve_ivp` report them, with
/// the wall time of each kind of work.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Statistics {
    /// The integrator's counters and timings.
    pub counters: Counters,
    /// Wall time (s) spent computing the outputs after each step.
    pub output_time: f64,
}

impl fmt::Display for Statistics {
    /// One `name: value` line per figure.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.counters;
        let t = &c.time;
        writeln!(f, "steps accepted: {}", c.steps)?;
        writeln!(f, "steps rejected: {}", c.rejected)?;
        writeln!(f, "step cuts (Newton failures): {}", c.newton_failures)?;
        writeln!(f, "newton iterations: {}", c.newton_iterations)?;
        writeln!(f, "residual evaluations: {}", c.residuals)?;
        writeln!(f, "jacobian evaluations: {}", c.jacobians)?;
        writeln!(f, "lu factorisations: {}", c.lu_real + c.lu_complex)?;
        writeln!(f, "  real: {}, complex: {}", c.lu_real, c.lu_complex)?;
        writeln!(f, "symbolic analyses (pattern changes): {}", c.symbolic)?;
        writeln!(f, "linear solves: {}", c.linear_solves)?;
        writeln!(f, "time residual (s): {:.6}", t.residual)?;
        writeln!(f, "time jacobian (s): {:.6}", t.jacobian)?;
        writeln!(f, "time factor (s): {:.6}", t.factor)?;
        writeln!(f, "time solve (s): {:.6}", t.solve)?;
        write!(f, "time output (s): {:.6}", self.output_time)
    }
}
