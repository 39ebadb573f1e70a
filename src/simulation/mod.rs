//! A model file's beam and solver advancing in communication steps: the object the FMU
//! instance drives and `beamfmu simulate` runs. Inputs are the loads (`<load>.F[i]`,
//! `<load>.M[i]`, `<dload>.f[i]`, `<dload>.m[i]`), the torques of torque-driven revolutes
//! (`<revolute>.torque`), held over a step (and multiplied by their time laws), and the
//! prescribed displacements and rotations of motion-driven supports (`<support>.u[i]`,
//! `<support>.theta[i]`, statics only: continued like the loads, the reference load of
//! the continuation then including K_fp Δp); outputs refer to the end of the step (see
//! [`crate::beam::output`]).
//!
//! `analysis = "static"`: each step solves the equilibrium under the current inputs, starting
//! from the previous equilibrium (load continued from the previous inputs to the new ones,
//! with automatic step cutting). `analysis = "dynamic"`: Radau IIA (2 or 3 stages) with the
//! fixed internal step dt on the time grid t = t₀ + j·dt: a step whose end lies on the grid
//! to rounding takes steps of exactly dt to that grid point (so that two co-simulation
//! masters passing the same communication points with different round-off get the same
//! results bit for bit), any other step of h takes ⌈h/dt⌉ equal sub-steps and re-bases the
//! grid at its end (see [`crate::radau`], "Fixed steps on a time grid"); starting from the
//! model's `[initial]` conditions (default: at rest in the reference configuration) with the
//! loads at their input values (applied suddenly at t = 0); with `adaptive = true` the steps
//! are error-controlled instead and still land exactly on t + h. The integrator keeps its
//! Jacobian across steps and communication points; the state carries it (its serialized
//! form the point where it was evaluated, from which a restore evaluates it again), with the
//! step-size history. On failure the state is left at the previous
//! point.

use crate::beam::assembly::{BeamModel, BeamState};
use crate::beam::build::build;
use crate::beam::dynamics::BeamDynamics;
use crate::beam::element::Damping;
use crate::beam::equilibrium::{evaluation, newton};
use crate::beam::initial::{initial_velocities, massless_dof, static_equilibrium};
use crate::beam::output::OutputTracker;
use crate::beam::parts::PrescribedMotion;
use crate::model::{Analysis, ErrorNorm, Integrator as Scheme, Model, ModelError, RevoluteDrive};
use crate::radau::ImplicitSystem;
use crate::radau::{Counters, Integrator, Options, Snapshot, Stages, StepMode};
use crate::statics::{
    Evaluation, Factorization, Failure, LinearSolver, LoadStepping, ProblemError, StaticProblem,
};
use faer::sparse::SparseColMat;
use nalgebra::{DMatrix, Vector3};
use std::fmt;
use std::ops::ControlFlow;

mod codec;
mod statics;
mod statistics;

pub use statistics::Statistics;

/// What [`Simulation::advance_observed`] calls after each accepted internal step:
/// `(t, outputs)`.
pub type StepWatch<'a> = dyn FnMut(f64, &[f64]) -> ControlFlow<()> + 'a;

/// Why a step failed; the simulation state is unchanged.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationError(pub String);

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for SimulationError {}

/// Everything that evolves: the beam state, the inputs, the time and the outputs.
#[derive(Clone, Debug)]
pub struct SimulationState {
    beam: BeamState,
    /// The integrator's state (dynamic analysis).
    integrator: Option<Snapshot>,
    tracker: OutputTracker,
    inputs: Vec<f64>,
    outputs: Vec<f64>,
    time: f64,
    /// Inputs at the last equilibrium (the start of the next load continuation).
    solved_inputs: Vec<f64>,
}

/// What advances the beam.
enum Engine {
    /// Equilibrium per step.
    Static(Box<BeamModel>),
    /// Time integration.
    Dynamic(Box<Integrator<BeamDynamics>>),
}

/// A beam with its solver, stepping in time.
pub struct Simulation {
    engine: Engine,
    /// Where the inputs go.
    ports: Ports,
    analysis: Analysis,
    tolerance: f64,
    dt: f64,
    input_names: Vec<String>,
    state: SimulationState,
    /// A tunable parameter that changes the equilibrium was set since the last solve
    /// (statics: the next step solves even if the inputs are unchanged).
    resolve: bool,
    /// Wall time (s) spent in [`Simulation::record`] (statistics only).
    output_time: f64,
    /// Wall time (s) of the cross-section analysis when the model was built.
    section_seconds: f64,
    /// Work buffers of a communication step (kept: a step allocates nothing): the nodal
    /// rates of the outputs, the rotation vectors to restore after a failed step, the
    /// outputs of each internal step for a watcher (FMI 3.0 intermediate updates).
    rates: Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>)>,
    thetas: Vec<Vector3<f64>>,
    watched: Vec<f64>,
    /// The sparse LU of M for the feedthrough outputs (`consistent_rates`), its symbolic
    /// analysis kept while M's pattern is unchanged.
    mass_solver: LinearSolver,
}

impl Simulation {
    /// Builds the simulation of a checked model (the beam, its section analysis, the loads
    /// at their start values). The initial outputs are those of the unloaded reference
    /// state; call [`Simulation::advance`] with h = 0 to apply the start loads in statics.
    pub fn from_model(model: &Model) -> Result<Simulation, ModelError> {
        let mut beam = build(model)?;
        let section_seconds = beam.section_seconds;
        let mut input_names = Vec::new();
        let mut inputs = Vec::new();
        for l in &model.loads {
            for (q, v) in [("F", l.force), ("M", l.moment)] {
                for (i, x) in v.iter().enumerate() {
                    input_names.push(format!("{}.{q}[{}]", l.name, i + 1));
                    inputs.push(*x);
                }
            }
        }
        for l in &model.distributed_loads {
            for (q, v) in [("f", l.force), ("m", l.moment)] {
                for (i, x) in v.iter().enumerate() {
                    input_names.push(format!("{}.{q}[{}]", l.name, i + 1));
                    inputs.push(*x);
                }
            }
        }
        for (r, (name, _, _)) in model
            .revolutes
            .iter()
            .filter(|r| matches!(r.drive, RevoluteDrive::Torque(_)))
            .zip(&beam.torques)
        {
            if let RevoluteDrive::Torque(start) = r.drive {
                input_names.push(format!("{name}.torque"));
                inputs.push(start);
            }
        }
        let driven = model.supports.iter().filter_map(|s| s.motion.as_ref());
        let dynamic = model.solver.analysis == Analysis::Dynamic;
        for (start, (name, part)) in driven.zip(&beam.motions) {
            let starts = [
                start
                    .displacement
                    .iter()
                    .chain(&start.rotation)
                    .copied()
                    .collect(),
                vec![0.0; 6],
                vec![0.0; 6],
            ];
            for (group, values) in
                MOTION_INPUTS
                    .iter()
                    .zip(starts)
                    .take(if dynamic { 3 } else { 1 })
            {
                for (a, (v, held)) in values.iter().zip(part.held).enumerate() {
                    if held {
                        let quantity = if a < 3 { group.0 } else { group.1 };
                        input_names.push(format!("{name}.{quantity}[{}]", a % 3 + 1));
                        inputs.push(*v);
                    }
                }
            }
        }
        let ports = Ports {
            loads: beam.loads.iter().map(|(_, i)| *i).collect(),
            torques: beam.torques.iter().map(|(_, i, a)| (*i, *a)).collect(),
            motions: beam.motions.iter().map(|(_, m)| m.held).collect(),
            rates: dynamic,
        };
        let analysis = model.solver.analysis;
        let dt = model.solver.dt.unwrap_or(f64::INFINITY);
        if analysis == Analysis::Dynamic {
            ports.apply_at(&mut beam.model, &inputs, 0.0);
            start_dynamics(model, &mut beam)?;
        }
        let mut tracker = OutputTracker::new(beam.sensors.clone(), beam.strain_points.clone())
            .with_reactions(beam.reactions.clone(), beam.model.geometry())
            .with_energy(model.energy.clone());
        let beam_state = beam.model.state().clone();
        let outputs = tracker.record(&beam.model);
        let (engine, integrator) = match analysis {
            Analysis::Static => (Engine::Static(Box::new(beam.model)), None),
            Analysis::Dynamic => {
                if !dt.is_finite() && !model.solver.adaptive {
                    return Err(model.error(
                        "solver.dt",
                        "a dynamic analysis needs the internal step dt > 0 (or adaptive = true)",
                    ));
                }
                tracker = tracker.dynamic();
                let velocities = initial_velocities(&beam.model, &model.initial);
                let mut system = BeamDynamics::new(beam.model);
                system.set_damping(damping(&model.solver.damping));
                system.set_threads(model.solver.threads);
                let y0 = system.initial_state(&velocities);
                // y = [q, q̇]: the rates are the second half
                let options = integrator_options(&model.solver, y0.len() / 2);
                let integ = Integrator::new(system, 0.0, &y0, options).map_err(|e| {
                    model.error("solver", format!("cannot start the integration: {e}"))
                })?;
                let snap = integ.save();
                (Engine::Dynamic(Box::new(integ)), Some(snap))
            }
        };
        let zero = vec![0.0; inputs.len()];
        let mut sim = Simulation {
            engine,
            ports,
            analysis,
            tolerance: model.solver.tolerance,
            dt,
            input_names,
            state: SimulationState {
                beam: beam_state,
                integrator,
                tracker,
                inputs,
                outputs,
                time: 0.0,
                solved_inputs: zero,
            },
            resolve: false,
            output_time: 0.0,
            section_seconds,
            rates: Vec::new(),
            thetas: Vec::new(),
            watched: Vec::new(),
            mass_solver: LinearSolver::new(),
        };
        sim.record();
        Ok(sim)
    }

    /// Names of the inputs, in the order of [`Simulation::inputs`].
    pub fn input_names(&self) -> Vec<String> {
        self.input_names.clone()
    }

    /// Names of the outputs, in the order of [`Simulation::outputs`].
    pub fn output_names(&self) -> Vec<String> {
        self.state.tracker.names()
    }

    /// Current input values.
    pub fn inputs(&self) -> &[f64] {
        &self.state.inputs
    }

    /// Sets input `i` (held over the next step).
    pub fn set_input(&mut self, i: usize, v: f64) {
        if let Some(x) = self.state.inputs.get_mut(i) {
            *x = v;
        }
    }

    /// Outputs at the current time.
    pub fn outputs(&self) -> &[f64] {
        &self.state.outputs
    }

    /// Current time.
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Internal step (∞ for a static model without `dt`).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The internal step of a dynamic analysis with fixed steps (`dt` without `adaptive`),
    /// whose internal steps a caller can take one [`Simulation::advance`] at a time; `None`
    /// in statics and with error control.
    pub fn fixed_step(&self) -> Option<f64> {
        match &self.engine {
            Engine::Dynamic(integ) => match integ.options().mode {
                StepMode::Fixed { h } => Some(h),
                StepMode::Adaptive => None,
            },
            Engine::Static(_) => None,
        }
    }

    /// The beam's nodal state at the current time (positions and rotations).
    pub fn beam_state(&self) -> &BeamState {
        &self.state.beam
    }

    /// Wall time (s) of the cross-section analysis when the model was built.
    pub fn section_seconds(&self) -> f64 {
        self.section_seconds
    }

    /// The kind of analysis each step performs.
    pub fn analysis(&self) -> Analysis {
        self.analysis
    }

    /// The time integrator's work counters (dynamic analysis).
    pub fn counters(&self) -> Option<Counters> {
        match &self.engine {
            Engine::Dynamic(integ) => Some(integ.counters()),
            Engine::Static(_) => None,
        }
    }

    /// The solver statistics so far (dynamic analysis), for `--stats` and `logStatistics`.
    pub fn statistics(&self) -> Option<Statistics> {
        self.counters().map(|counters| Statistics {
            counters,
            output_time: self.output_time,
        })
    }

    /// Advances by `h` ≥ 0. On error the state is unchanged.
    pub fn advance(&mut self, h: f64) -> Result<(), SimulationError> {
        self.check_step(h)?;
        match self.analysis {
            Analysis::Static => {
                self.static_step(h)?;
                self.state.time += h;
            }
            Analysis::Dynamic => {
                // without a watcher the call always reaches t + h
                let _ = self.dynamic_step(h, None)?;
            }
        }
        Ok(())
    }

    /// The step size is finite and ≥ 0, the inputs finite.
    fn check_step(&self, h: f64) -> Result<(), SimulationError> {
        if !(h.is_finite() && h >= 0.0) {
            return Err(SimulationError(format!(
                "step size must be finite and ≥ 0, got {h}"
            )));
        }
        if let Some(i) = self.state.inputs.iter().position(|v| !v.is_finite()) {
            return Err(SimulationError(format!(
                "input {} is not finite ({})",
                self.input_names[i], self.state.inputs[i]
            )));
        }
        Ok(())
    }

    /// [`Simulation::advance`], calling `watch(t, outputs)` after every accepted internal
    /// step of a dynamic analysis with that step's outputs (a static one: once, at the end);
    /// when it answers [`ControlFlow::Break`] the call ends at that step, which becomes the
    /// current time, and returns `Break`. On error the state is unchanged.
    pub fn advance_observed(
        &mut self,
        h: f64,
        watch: &mut StepWatch<'_>,
    ) -> Result<ControlFlow<()>, SimulationError> {
        match self.analysis {
            Analysis::Static => {
                self.advance(h)?;
                Ok(watch(self.state.time, &self.state.outputs))
            }
            Analysis::Dynamic => {
                self.check_step(h)?;
                self.dynamic_step(h, Some(watch))
            }
        }
    }

    /// Integrates over [t, t + h] with the inputs held, calling `watch` (if any) after each
    /// accepted internal step.
    fn dynamic_step(
        &mut self,
        h: f64,
        mut watch: Option<&mut StepWatch<'_>>,
    ) -> Result<ControlFlow<()>, SimulationError> {
        let Engine::Dynamic(integ) = &mut self.engine else {
            return Err(SimulationError("not a dynamic simulation".into()));
        };
        let start = integ.t();
        self.ports
            .apply_at(integ.system_mut().model_mut(), &self.state.inputs, start);
        let t_end = self.state.time + h;
        let mut flow = ControlFlow::Continue(());
        if h > 0.0 {
            let tracker = &mut self.state.tracker;
            let thetas = &mut self.thetas;
            tracker.thetas_into(thetas);
            let (rates, watched) = (&mut self.rates, &mut self.watched);
            // the rotation vectors are unwrapped at every internal step (sampling-independent)
            let mut follow = |system: &mut BeamDynamics, t: f64, y: &[f64], ydot: &[f64]| {
                system.sync(t, y);
                tracker.follow(system.model());
                match watch.as_mut() {
                    Some(w) => {
                        dynamic_outputs_into(system, tracker, (t, y, ydot), rates, watched);
                        w(t, watched)
                    }
                    None => ControlFlow::Continue(()),
                }
            };
            match integ.advance_observed(t_end, &mut follow) {
                Ok(f) => flow = f,
                Err(e) => {
                    tracker.set_thetas(thetas);
                    if let Some(snap) = &self.state.integrator {
                        let _ = integ.restore(snap);
                    }
                    return Err(SimulationError(format!(
                        "time integration failed in [{}, {t_end}]: {e}",
                        self.state.time
                    )));
                }
            }
            // the integrator's time: t_end, the grid point it lies on to rounding, or the
            // step where the watcher stopped
            self.state.time = integ.t();
        }
        match &mut self.state.integrator {
            Some(snap) => integ.save_into(snap),
            None => self.state.integrator = Some(integ.save()),
        }
        self.record();
        Ok(flow)
    }

    /// Outputs of the dynamic state (positions from y, rates and reactions from y and ẏ).
    fn record(&mut self) {
        let clock = std::time::Instant::now();
        if let Engine::Dynamic(integ) = &mut self.engine {
            let (t, y, ydot, system) = integ.state_and_system();
            let state = &mut self.state;
            let (tracker, out) = (&mut state.tracker, &mut state.outputs);
            dynamic_outputs_into(system, tracker, (t, y, ydot), &mut self.rates, out);
            state.beam.clone_from(system.model().state());
        }
        self.output_time += clock.elapsed().as_secs_f64();
    }

    /// Per output: whether it depends directly on the inputs. Static analysis: all of them.
    /// Dynamic analysis: the accelerations `<sensor>.a[1..3]` (ẏ solves M(y) ẏ = f(t, y; u)
    /// at the current state, so a load change at a communication point changes them at once)
    /// and the reactions `<support>.F[i]`, `.M[i]` (inertial forces of those accelerations,
    /// and a load at the support itself); the state outputs (u, theta, q, x, v, omega,
    /// strains) are functions of y only — unless the model has motion-driven supports,
    /// whose inputs move their nodes and so every output near them: then all of them.
    pub fn feedthrough(&self) -> Vec<bool> {
        self.output_names().iter().map(|n| self.feeds(n)).collect()
    }

    /// Whether output `name` depends directly on the inputs ([`Simulation::feedthrough`]).
    fn feeds(&self, name: &str) -> bool {
        self.analysis == Analysis::Static || !self.ports.motions.is_empty() || has_feedthrough(name)
    }

    /// The consistent ẏ at the integrator's current (t, y) under the current inputs:
    /// g(t, y, ẏ) is affine in ẏ, g = M(y) ẏ + g(t, y, 0) with M = ∂g/∂ẏ, so
    /// ẏ = −M⁻¹ g(t, y, 0), M factored by the sparse LU of the statics (a dense LU of the
    /// 2n × 2n M took minutes for 300 cubic elements, in an FMU's first `fmi2GetReal`). Also
    /// returns the factors for the input derivatives. The integrator's own state (y, its ẏ,
    /// its Jacobians) is untouched; the system's loads are set to the current inputs (as
    /// every step sets them anyway).
    fn consistent_rates(&mut self) -> Result<ConsistentRates, SimulationError> {
        let Engine::Dynamic(integ) = &mut self.engine else {
            return Err(SimulationError("not a dynamic simulation".into()));
        };
        let t = integ.t();
        let y = integ.y().to_vec();
        let n = y.len();
        let system = integ.system_mut();
        self.ports
            .apply_at(system.model_mut(), &self.state.inputs, t);
        let zero = vec![0.0; n];
        let mut g0 = vec![0.0; n];
        system
            .residual(t, &y, &zero, &mut g0)
            .map_err(|e| SimulationError(format!("residual at the current state: {e}")))?;
        let mut jyd = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &[])
            .map_err(|e| SimulationError(format!("{e:?}")))?;
        system
            .mass_matrix(t, &y, &zero, &mut jyd)
            .map_err(|e| SimulationError(format!("mass matrix at the current state: {e}")))?;
        let lu = self.mass_solver.factor(&jyd).map_err(mass_failure)?;
        let minus_g0: Vec<f64> = g0.iter().map(|v| -v).collect();
        let ydot = lu.solve(&minus_g0).map_err(mass_failure)?;
        Ok(ConsistentRates { t, y, lu, ydot })
    }

    /// Recomputes the feedthrough outputs at the current time under the current inputs
    /// without advancing: in statics the equilibrium (`advance(0)`); in dynamics the
    /// accelerations `<sensor>.a` of the consistent ẏ = −M(y)⁻¹ g(t, y, 0; u) and the
    /// reactions under them ([`Simulation::feedthrough`]). The integrator's state and ẏ stay
    /// as they are, so rollback and replays are unaffected; the other outputs do not change.
    pub fn update_feedthrough(&mut self) -> Result<(), SimulationError> {
        if self.analysis == Analysis::Static {
            return self.advance(0.0);
        }
        if let Some(i) = self.state.inputs.iter().position(|v| !v.is_finite()) {
            return Err(SimulationError(format!(
                "input {} is not finite ({})",
                self.input_names[i], self.state.inputs[i]
            )));
        }
        let rates = self.consistent_rates()?;
        let inputs = self.state.inputs.clone();
        for (k, v) in self.feedthrough_outputs(&rates.y, &rates.ydot, &inputs) {
            self.state.outputs[k] = v;
        }
        Ok(())
    }

    /// The feedthrough outputs (output index, value) at (y, ẏ) under the load values
    /// `inputs`: the sensor accelerations of the nodal ẍ in ẏ, interpolated as in
    /// [`OutputTracker::record_with`], and the reactions of the nodal forces at (y, ẏ). The
    /// model state is synced to y; the loads are left at the current inputs.
    fn feedthrough_outputs(
        &mut self,
        y: &[f64],
        ydot: &[f64],
        inputs: &[f64],
    ) -> Vec<(usize, f64)> {
        let names = self.output_names();
        let Engine::Dynamic(integ) = &mut self.engine else {
            return Vec::new();
        };
        let t = integ.t();
        let system = integ.system_mut();
        self.ports.apply_at(system.model_mut(), inputs, t);
        // a copy of the tracker: the rotation unwrapping must not advance
        let mut tracker = self.state.tracker.clone();
        let all = dynamic_outputs(system, &mut tracker, t, y, ydot);
        self.ports
            .apply_at(system.model_mut(), &self.state.inputs, t);
        names
            .iter()
            .enumerate()
            .filter(|(_, n)| self.feeds(n))
            .filter_map(|(k, _)| all.get(k).map(|&v| (k, v)))
            .collect()
    }

    /// ∂outputs/∂inputs at the current point (rows: outputs, columns: inputs): the tangent
    /// compliance in statics (`Simulation::static_jacobian`), the feedthrough outputs'
    /// derivatives in dynamics (`Simulation::feedthrough_jacobian`; zero rows for the
    /// state outputs).
    pub fn output_input_jacobian(&mut self) -> Result<DMatrix<f64>, SimulationError> {
        match self.analysis {
            Analysis::Static => self.static_jacobian(),
            Analysis::Dynamic => self.feedthrough_jacobian(),
        }
    }

    /// ∂/∂u of the accelerations and reactions at the current state. With
    /// ẏ = −M⁻¹ g(t, y, 0; u): ∂ẏ/∂u_j = −M⁻¹ ∂g/∂u_j, where ∂g/∂u_j (g is affine in the
    /// loads, dead or follower) is the central difference (g(u + d e_j) − g(u − d e_j)) / 2d,
    /// exact to round-off. At fixed y the feedthrough outputs are affine in (ẏ, u) (the
    /// accelerations linear in ẍ, the reactions' inertial forces linear in the accelerations,
    /// their external part linear in the loads), so the central difference along
    /// (∂ẏ/∂u_j, e_j) is their exact derivative to round-off as well. The inputs of a
    /// motion-driven support move its node at fixed free dofs: the derivatives are the
    /// instantaneous stiffness (u, θ), damping and gyroscopic (v, ω) and mass (a, α) seen
    /// by the master; g is not affine in u, θ, ω, so their central differences take the
    /// step d = 1e-6 max(1, |u_j|) (truncation O(d²), round-off O(ε/d): about 1e-10
    /// relative).
    fn feedthrough_jacobian(&mut self) -> Result<DMatrix<f64>, SimulationError> {
        let (ni, no) = (self.state.inputs.len(), self.state.outputs.len());
        let mut j = DMatrix::zeros(no, ni);
        let rates = self.consistent_rates()?;
        let n = rates.y.len();
        let u0 = self.state.inputs.clone();
        let scale = u0.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
        let d = 1e-3 * scale;
        let zero = vec![0.0; n];
        let first_motion = self.ports.first_motion();
        for c in 0..ni {
            let d = if c >= first_motion {
                1e-6 * u0[c].abs().max(1.0)
            } else {
                d
            };
            let mut g = [vec![0.0; n], vec![0.0; n]];
            for (s, gs) in [d, -d].into_iter().zip(g.iter_mut()) {
                let mut u = u0.clone();
                u[c] += s;
                let Engine::Dynamic(integ) = &mut self.engine else {
                    return Ok(j);
                };
                let system = integ.system_mut();
                self.ports.apply_at(system.model_mut(), &u, rates.t);
                let r = system.residual(rates.t, &rates.y, &zero, gs);
                self.ports.apply_at(system.model_mut(), &u0, rates.t);
                r.map_err(|e| SimulationError(format!("residual at the current state: {e}")))?;
            }
            let minus_dg: Vec<f64> = (0..n).map(|i| -(g[0][i] - g[1][i]) / (2.0 * d)).collect();
            let dydot = rates.lu.solve(&minus_dg).map_err(mass_failure)?;
            let mut side = |s: f64| {
                let yd: Vec<f64> = rates
                    .ydot
                    .iter()
                    .zip(&dydot)
                    .map(|(a, b)| a + s * b)
                    .collect();
                let mut u = u0.clone();
                u[c] += s;
                self.feedthrough_outputs(&rates.y, &yd, &u)
            };
            let (up, down) = (side(d), side(-d));
            for ((k, p), (_, m)) in up.into_iter().zip(down) {
                j[(k, c)] = (p - m) / (2.0 * d);
            }
        }
        Ok(j)
    }

    /// A copy of the evolving state.
    pub fn snapshot(&self) -> SimulationState {
        self.state.clone()
    }

    /// Returns to a state from [`Simulation::snapshot`].
    pub fn restore(&mut self, s: &SimulationState) {
        self.state = s.clone();
        self.apply_state();
    }

    /// Sets a tunable parameter, by its FMU variable name, for the next solves and steps:
    /// `solver.tolerance` (the Newton tolerance of the equilibrium solves; in dynamics the
    /// integrator's rtol = atol) and `solver.gravity[i]` (m/s², inertial). The state is
    /// untouched; in statics the next step solves the equilibrium under the new gravity.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), SimulationError> {
        let refuse = |why: String| Err(SimulationError(format!("{name} = {value}: {why}")));
        if !value.is_finite() {
            return refuse("not a finite number".into());
        }
        let gravity = match crate::variables::split_name(name) {
            ("solver", "tolerance", None) => None,
            ("solver", "gravity", Some(i @ 1..=3)) => Some(i - 1),
            _ => return refuse("not a tunable parameter of this model".into()),
        };
        let model = match &mut self.engine {
            Engine::Static(model) => model.as_mut(),
            Engine::Dynamic(integ) => {
                match gravity {
                    None => {
                        if let Err(e) = integ.set_tolerances(value, value) {
                            return refuse(e.to_string());
                        }
                    }
                    // the Jacobian depends on gravity (ẏ − g in the inertial terms): a new
                    // one, so that the cached one is always a function of its
                    // linearisation point (which the serialised state keeps instead)
                    Some(i) => {
                        if integ.system().model().gravity[i].to_bits() != value.to_bits() {
                            integ.invalidate_jacobian();
                        }
                    }
                }
                integ.system_mut().model_mut()
            }
        };
        match gravity {
            None => {
                if value <= 0.0 {
                    return refuse("the tolerance must be > 0".into());
                }
                self.tolerance = value;
            }
            Some(i) => {
                if model.gravity[i].to_bits() != value.to_bits() {
                    model.gravity[i] = value;
                    self.resolve = true;
                }
            }
        }
        Ok(())
    }

    /// Makes the engine's state that of `self.state` (an equilibrium of the current
    /// parameters in statics: restoring a state does not ask for a new solve).
    fn apply_state(&mut self) {
        self.resolve = false;
        match &mut self.engine {
            Engine::Static(model) => {
                // the prescribed motions of the state's inputs, then the state
                self.ports.apply(model, &self.state.solved_inputs);
                model.set_state(self.state.beam.clone())
            }
            Engine::Dynamic(integ) => {
                if let Some(snap) = &self.state.integrator {
                    let _ = integ.restore(snap);
                }
            }
        }
    }
}

/// Whether an output of a dynamic analysis depends directly on the inputs: a sensor
/// acceleration `<sensor>.a[i]` or a support reaction `<support>.F[i]`, `<support>.M[i]`
/// (no other output has these quantities).
fn has_feedthrough(name: &str) -> bool {
    let (_, quantity, index) = crate::variables::split_name(name);
    index.is_some() && matches!(quantity, "a" | "F" | "M")
}

/// The outputs of a dynamic state (t, y, ẏ): kinematics from y, rates from y and ẏ, reactions
/// from the nodal forces at (y, ẏ). Advances `tracker`'s rotation unwrapping.
fn dynamic_outputs(
    system: &mut BeamDynamics,
    tracker: &mut OutputTracker,
    t: f64,
    y: &[f64],
    ydot: &[f64],
) -> Vec<f64> {
    let mut out = Vec::new();
    dynamic_outputs_into(system, tracker, (t, y, ydot), &mut Vec::new(), &mut out);
    out
}

/// The dynamic outputs at (t, y, ẏ) into `out`, with `rates` a work buffer (both keep their
/// allocations): the nodal forces for the reactions (of the elements at the supports
/// only), else a sync of the model state to (t, y); the nodal rates; the tracker's record.
fn dynamic_outputs_into(
    system: &mut BeamDynamics,
    tracker: &mut OutputTracker,
    (t, y, ydot): (f64, &[f64], &[f64]),
    rates: &mut Vec<(Vector3<f64>, Vector3<f64>, Vector3<f64>)>,
    out: &mut Vec<f64>,
) {
    let reactions = tracker.has_reactions();
    if reactions {
        system.compute_nodal_forces(t, y, ydot, Some(tracker.reaction_elements()));
    } else {
        system.sync(t, y);
    }
    system.rates_into(y, Some(ydot), rates);
    let forces = if reactions {
        system.nodal_forces()
    } else {
        &[]
    };
    tracker.record_into(system.model(), Some(rates), forces, out);
}

/// Calls `f(row, column, value)` for every stored entry of a sparse matrix.
fn for_each_entry(m: &SparseColMat<usize, f64>, mut f: impl FnMut(usize, usize, f64)) {
    let sym = m.symbolic();
    let (cp, ri, val) = (sym.col_ptr(), sym.row_idx(), m.val());
    for j in 0..m.ncols() {
        let end = sym.col_nnz().map_or(cp[j + 1], |nnz| cp[j] + nnz[j]);
        for k in cp[j]..end {
            f(ri[k], j, val[k]);
        }
    }
}

/// Re-evaluate the Jacobian after an accepted step when Newton's contraction rate exceeded
/// this. RADAU5's default (0.001) suits cheap Jacobians; it advises about 0.1 for costly
/// ones, and a beam Jacobian (with its refactorisation) costs about as much as 50–100
/// residuals. Since the Newton matrices are carried along the nodal rotations
/// ([`ImplicitSystem::stage_basis`]) and a slow contraction re-linearises at the iterate, a
/// kept Jacobian stays useful much longer (measured with `--stats`, Jacobians and wall time
/// for 0.03 → 0.3: P2 radau3 dt 1e-3 504 → 357, 0.36 → 0.27 s; the shipped Rotor 102 → 2,
/// 0.58 → 0.46 s; example 1 7 → 2, 0.111 → 0.104 s; no more Newton failures).
const JACOBIAN_REUSE_THETA: f64 = 0.3;

/// The Radau IIA options of a model's `[solver]`: fixed steps `dt`, or with `adaptive` error
/// control under `tolerance` (relative) and `atol` (absolute, default `tolerance`) between
/// `dt_min` and `dt_max`, starting with `dt` if given; with `error_norm = "displacements"`
/// the rates (from index `rates_from` of y) are judged per step.
fn integrator_options(s: &crate::model::Solver, rates_from: usize) -> Options {
    let defaults = Options::default();
    Options {
        stages: match s.integrator {
            Scheme::Radau2 => Stages::Two,
            Scheme::Radau3 => Stages::Three,
        },
        mode: match (s.adaptive, s.dt) {
            (false, Some(h)) => StepMode::Fixed { h },
            _ => StepMode::Adaptive,
        },
        rtol: s.tolerance,
        atol: s.atol.unwrap_or(s.tolerance),
        h_init: if s.adaptive { s.dt.unwrap_or(0.0) } else { 0.0 },
        // the DefaultExperiment's stepSize: its multiples are met exactly whatever the master
        communication_grid: if s.adaptive { s.dt } else { None },
        h_min: s.dt_min.unwrap_or(defaults.h_min),
        h_max: s.dt_max.unwrap_or(defaults.h_max),
        max_steps: s.max_steps,
        jacobian_reuse_theta: JACOBIAN_REUSE_THETA,
        rates_from: (s.error_norm == ErrorNorm::Displacements).then_some(rates_from),
        ..defaults
    }
}

/// The element damping of the model's `[solver] damping`.
fn damping(d: &crate::model::RayleighDamping) -> Damping {
    Damping {
        stiffness: d.stiffness,
        mass: d.mass,
    }
}

/// A failed factorization or solve of the mass matrix M = ∂g/∂ẏ.
fn mass_failure(e: Failure) -> SimulationError {
    SimulationError(match e {
        Failure::SingularTangent(m) => format!("singular mass matrix at the current state: {m}"),
        e => format!("mass matrix at the current state: {e}"),
    })
}

/// The consistent ẏ at (t, y) and what its input derivatives need.
struct ConsistentRates {
    t: f64,
    y: Vec<f64>,
    /// LU of M = ∂g/∂ẏ at (t, y).
    lu: Factorization,
    ydot: Vec<f64>,
}

/// Where the inputs go: 6 per load (force, moment; file order, distributed loads after
/// the point loads), then one per torque-driven revolute (its point load's moment is the
/// torque times the axis), then per motion-driven support one per driven component
/// (`u[i]` of the held displacements, then `theta[1..3]` if the rotation is held), in
/// dynamics followed by as many rates (`v[i]`, `omega[1..3]`) and as many accelerations
/// (`a[i]`, `alpha[1..3]`).
#[derive(Clone, Debug)]
struct Ports {
    /// Point-load index of each load.
    loads: Vec<usize>,
    /// Point-load index and unit axis of each torque.
    torques: Vec<(usize, Vector3<f64>)>,
    /// The driven components of each motion-driven support (the model's motion order).
    motions: Vec<[bool; 6]>,
    /// Whether the motions have rate and acceleration inputs (dynamics).
    rates: bool,
}

/// The quantities of a motion-driven support's inputs: (displacement, rotation) for the
/// value, its rate and its second rate.
pub(crate) const MOTION_INPUTS: [(&str, &str); 3] =
    [("u", "theta"), ("v", "omega"), ("a", "alpha")];

impl Ports {
    /// Sets the model's load values and prescribed motions from an input vector, the
    /// motions starting at the model's time (statics).
    fn apply(&self, model: &mut BeamModel, values: &[f64]) {
        let t = model.time();
        self.apply_at(model, values, t);
    }

    /// Sets the model's load values from an input vector, and its prescribed motions as
    /// starting at time `start` with the input values (see
    /// [`crate::beam::parts::PrescribedMotion`]).
    fn apply_at(&self, model: &mut BeamModel, values: &[f64], start: f64) {
        let point = model.loads_mut();
        for (k, index) in self.loads.iter().enumerate() {
            let v = &values[6 * k..6 * k + 6];
            point[*index].force = Vector3::new(v[0], v[1], v[2]);
            point[*index].moment = Vector3::new(v[3], v[4], v[5]);
        }
        let first = 6 * self.loads.len();
        for (k, (index, axis)) in self.torques.iter().enumerate() {
            point[*index].moment = axis * values[first + k];
        }
        let mut next = self.first_motion();
        let groups = if self.rates { 3 } else { 1 };
        for (k, held) in self.motions.iter().enumerate() {
            let mut v = [[0.0; 6]; 3];
            for group in v.iter_mut().take(groups) {
                for (x, _) in group.iter_mut().zip(held).filter(|(_, &h)| h) {
                    *x = values[next];
                    next += 1;
                }
            }
            let three =
                |g: usize, from: usize| Vector3::new(v[g][from], v[g][from + 1], v[g][from + 2]);
            model.set_motion(
                k,
                PrescribedMotion {
                    displacement: three(0, 0),
                    rotation: three(0, 3),
                    velocity: three(1, 0),
                    angular_velocity: three(1, 3),
                    acceleration: three(2, 0),
                    angular_acceleration: three(2, 3),
                    start,
                },
            );
        }
    }

    /// The index of the first motion input (the motion inputs run to the end).
    fn first_motion(&self) -> usize {
        6 * self.loads.len() + self.torques.len()
    }

    /// The motion (index in the model) and component (0..3 displacement, 3..6 rotation)
    /// whose value (not rate) input `i` drives, if any.
    fn motion_input(&self, i: usize) -> Option<(usize, usize)> {
        let mut next = self.first_motion();
        let groups = if self.rates { 3 } else { 1 };
        for (k, held) in self.motions.iter().enumerate() {
            for group in 0..groups {
                for (a, _) in held.iter().enumerate().filter(|(_, &h)| h) {
                    if next == i {
                        return (group == 0).then_some((k, a));
                    }
                    next += 1;
                }
            }
        }
        None
    }
}

/// Prepares the beam for time integration: the check that every free dof has mass, and the
/// static equilibrium of `[initial] static_equilibrium` (loads at their start values, t = 0).
fn start_dynamics(model: &Model, beam: &mut crate::beam::build::Beam) -> Result<(), ModelError> {
    if let Some((node, dof)) = massless_dof(&beam.model) {
        let component = ["u1", "u2", "u3", "theta1", "theta2", "theta3"][dof];
        let why = "a dynamic analysis needs mass on every free dof: attach a [[rigid_body]] \
                   with mass (and inertia for free rotations), or hold the dof";
        return Err(match beam.joint_nodes.iter().position(|&n| n == node) {
            Some(j) => model.error(
                &format!("node[{}]", j + 1),
                format!(
                    "node `{}` has no mass on its free dof {component}: {why}",
                    model.nodes[j].name
                ),
            ),
            None => model.error(
                "beam.section",
                format!("beam node {node} has no mass on its free dof {component}: {why}"),
            ),
        });
    }
    if model.initial.static_equilibrium {
        static_equilibrium(&mut beam.model, model.solver.tolerance).map_err(|e| {
            model.error(
                "initial.static_equilibrium",
                format!("the static equilibrium at t = 0 was not found: {e}"),
            )
        })?;
    }
    Ok(())
}
