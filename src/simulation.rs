//! A model file's beam and solver advancing in communication steps: the object the FMU
//! instance drives and `beamfmu simulate` runs. Inputs are the loads (`<load>.F[i]`,
//! `<load>.M[i]`, `<dload>.f[i]`, `<dload>.m[i]`), held over a step; outputs refer to the end
//! of the step (see [`crate::beam::output`]).
//!
//! `analysis = "static"`: each step solves the equilibrium under the current inputs, starting
//! from the previous equilibrium (load continued from the previous inputs to the new ones,
//! with automatic step cutting). `analysis = "dynamic"`: Radau IIA (2 or 3 stages) with the
//! fixed internal step dt: a step of h takes ⌈h/dt⌉ equal sub-steps, starting at rest with
//! the loads at their input values (applied suddenly at t = 0); with `adaptive = true` the
//! steps are error-controlled instead and still land exactly on t + h. The integrator keeps
//! its Jacobian across steps and communication points; the state (and its serialized form)
//! carries it, with the step-size history. On failure the state is left at the previous
//! point.

use crate::beam::assembly::{BeamModel, BeamState};
use crate::beam::build::build;
use crate::beam::dynamics::BeamDynamics;
use crate::beam::element::Damping;
use crate::beam::equilibrium::{evaluation, newton};
use crate::beam::output::OutputTracker;
use crate::model::{Analysis, Integrator as Scheme, Model, ModelError};
use crate::radau::ImplicitSystem;
use crate::radau::{Counters, Integrator, Options, Snapshot, Stages, StepMode};
use crate::statics::{Evaluation, LoadStepping, ProblemError, StaticProblem};
use faer::sparse::SparseColMat;
use nalgebra::{DMatrix, DVector, Vector3};
use std::fmt;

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
    /// For each model load (then distributed load), its index in the beam's point loads.
    loads: Vec<(String, usize)>,
    analysis: Analysis,
    tolerance: f64,
    dt: f64,
    input_names: Vec<String>,
    state: SimulationState,
}

/// Format of the serialized state: magic with the version in its last byte, then
/// little-endian f64 arrays. Version 2: the integrator snapshot carries the cached Jacobian.
const MAGIC: &[u8; 8] = b"BEAMFMU\x02";

impl Simulation {
    /// Builds the simulation of a checked model (the beam, its section analysis, the loads
    /// at their start values). The initial outputs are those of the unloaded reference
    /// state; call [`Simulation::advance`] with h = 0 to apply the start loads in statics.
    pub fn from_model(model: &Model) -> Result<Simulation, ModelError> {
        let beam = build(model)?;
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
        let analysis = model.solver.analysis;
        let dt = model.solver.dt.unwrap_or(f64::INFINITY);
        let mut tracker = OutputTracker::new(beam.sensors.clone(), beam.strain_points.clone());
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
                let mut system = BeamDynamics::new(beam.model);
                system.set_damping(damping(&model.solver.damping));
                set_loads(system.model_mut(), &beam.loads, &inputs);
                let y0 = system.rest_state();
                let options = integrator_options(&model.solver);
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
            loads: beam.loads,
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

    /// Advances by `h` ≥ 0. On error the state is unchanged.
    pub fn advance(&mut self, h: f64) -> Result<(), SimulationError> {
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
        match self.analysis {
            Analysis::Static => self.static_step()?,
            Analysis::Dynamic => self.dynamic_step(h)?,
        }
        self.state.time += h;
        Ok(())
    }

    /// Integrates over [t, t + h] with the inputs held.
    fn dynamic_step(&mut self, h: f64) -> Result<(), SimulationError> {
        let Engine::Dynamic(integ) = &mut self.engine else {
            return Err(SimulationError("not a dynamic simulation".into()));
        };
        set_loads(
            integ.system_mut().model_mut(),
            &self.loads,
            &self.state.inputs,
        );
        let t_end = self.state.time + h;
        if h > 0.0 {
            if let Err(e) = integ.advance_to(t_end) {
                if let Some(snap) = &self.state.integrator {
                    let _ = integ.restore(snap);
                }
                return Err(SimulationError(format!(
                    "time integration failed in [{}, {t_end}]: {e}",
                    self.state.time
                )));
            }
        }
        self.state.integrator = Some(integ.save());
        self.record();
        Ok(())
    }

    /// Outputs of the dynamic state (positions from y, rates from y and ẏ).
    fn record(&mut self) {
        if let Engine::Dynamic(integ) = &mut self.engine {
            let y = integ.y().to_vec();
            let ydot = integ.ydot().to_vec();
            let system = integ.system_mut();
            system.sync(&y);
            let vel = system.velocities(&y);
            let acc = system.accelerations(&ydot);
            let rates: Vec<_> = vel
                .iter()
                .zip(&acc)
                .map(|(&(v, w), &a)| (v, w, a))
                .collect();
            self.state.beam = system.model().state().clone();
            self.state.outputs = self.state.tracker.record_with(system.model(), Some(&rates));
        }
    }

    /// Per output: whether it depends directly on the inputs. Static analysis: all of them.
    /// Dynamic analysis: the accelerations `<sensor>.a[1..3]` (ẏ solves M(y) ẏ = f(t, y; u)
    /// at the current state, so a load change at a communication point changes them at once);
    /// the state outputs (u, theta, q, x, v, omega, strains) are functions of y only.
    pub fn feedthrough(&self) -> Vec<bool> {
        let names = self.output_names();
        match self.analysis {
            Analysis::Static => vec![true; names.len()],
            Analysis::Dynamic => names.iter().map(|n| is_acceleration(n)).collect(),
        }
    }

    /// The consistent ẏ at the integrator's current (t, y) under the current inputs:
    /// g(t, y, ẏ) is affine in ẏ, g = M(y) ẏ + g(t, y, 0) with M = ∂g/∂ẏ, so
    /// ẏ = −M⁻¹ g(t, y, 0). Also returns the LU of M for the input derivatives. The integrator's own state (y, its ẏ, its Jacobians) is untouched; the
    /// system's loads are set to the current inputs (as every step sets them anyway).
    fn consistent_rates(&mut self) -> Result<ConsistentRates, SimulationError> {
        let Engine::Dynamic(integ) = &mut self.engine else {
            return Err(SimulationError("not a dynamic simulation".into()));
        };
        let t = integ.t();
        let y = integ.y().to_vec();
        let n = y.len();
        let system = integ.system_mut();
        set_loads(system.model_mut(), &self.loads, &self.state.inputs);
        let zero = vec![0.0; n];
        let mut g0 = vec![0.0; n];
        system
            .residual(t, &y, &zero, &mut g0)
            .map_err(|e| SimulationError(format!("residual at the current state: {e}")))?;
        let mut jy = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &[])
            .map_err(|e| SimulationError(format!("{e:?}")))?;
        let mut jyd = jy.clone();
        system
            .jacobians(t, &y, &zero, &mut jy, &mut jyd)
            .map_err(|e| SimulationError(format!("mass matrix at the current state: {e}")))?;
        let mut m = DMatrix::<f64>::zeros(n, n);
        let sym = jyd.symbolic();
        let (cp, ri, val) = (sym.col_ptr(), sym.row_idx(), jyd.val());
        for j in 0..n {
            let end = sym.col_nnz().map_or(cp[j + 1], |nnz| cp[j] + nnz[j]);
            for k in cp[j]..end {
                m[(ri[k], j)] += val[k];
            }
        }
        let lu = m.lu();
        let ydot = lu
            .solve(&-DVector::from_column_slice(&g0))
            .ok_or_else(|| SimulationError("singular mass matrix".into()))?;
        Ok(ConsistentRates {
            t,
            y,
            lu,
            ydot: ydot.as_slice().to_vec(),
        })
    }

    /// Recomputes the feedthrough outputs at the current time under the current inputs
    /// without advancing: in statics the equilibrium (`advance(0)`); in dynamics the
    /// accelerations `<sensor>.a` of the consistent ẏ = −M(y)⁻¹ g(t, y, 0; u)
    /// ([`Simulation::feedthrough`]). The integrator's state and ẏ stay as they are, so
    /// rollback and replays are unaffected; the other outputs do not change.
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
        let acc = self.acceleration_outputs(&rates.y, &rates.ydot);
        for (k, a) in acc {
            self.state.outputs[k] = a;
        }
        Ok(())
    }

    /// The acceleration outputs (output index, value) of the nodal ẍ in `ydot`, interpolated
    /// at the sensors as in [`OutputTracker::record_with`] (the model state is synced to y).
    fn acceleration_outputs(&mut self, y: &[f64], ydot: &[f64]) -> Vec<(usize, f64)> {
        let Engine::Dynamic(integ) = &mut self.engine else {
            return Vec::new();
        };
        let system = integ.system_mut();
        system.sync(y);
        let vel = system.velocities(y);
        let acc = system.accelerations(ydot);
        let rates: Vec<_> = vel
            .iter()
            .zip(&acc)
            .map(|(&(v, w), &a)| (v, w, a))
            .collect();
        // a copy of the tracker: the rotation unwrapping must not advance
        let mut tracker = self.state.tracker.clone();
        let all = tracker.record_with(system.model(), Some(&rates));
        self.output_names()
            .iter()
            .enumerate()
            .filter(|(_, n)| is_acceleration(n))
            .filter_map(|(k, _)| all.get(k).map(|&v| (k, v)))
            .collect()
    }

    /// ∂a/∂u of the acceleration outputs at the current state (rows: outputs, zero for the
    /// state outputs; columns: inputs). With ẏ = −M⁻¹ g(t, y, 0; u):
    /// ∂ẏ/∂u_j = −M⁻¹ ∂g/∂u_j, where ∂g/∂u_j (g is affine in the loads, dead or follower)
    /// is the central difference (g(u + d e_j) − g(u − d e_j)) / 2d, exact to round-off; the
    /// sensor accelerations are linear in the nodal ẍ. Static analysis: see the FMI layer.
    pub fn acceleration_jacobian(&mut self) -> Result<DMatrix<f64>, SimulationError> {
        let (ni, no) = (self.state.inputs.len(), self.state.outputs.len());
        let mut j = DMatrix::zeros(no, ni);
        if self.analysis != Analysis::Dynamic {
            return Ok(j);
        }
        let rates = self.consistent_rates()?;
        let n = rates.y.len();
        let u0 = self.state.inputs.clone();
        let scale = u0.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
        let d = 1e-3 * scale;
        let zero = vec![0.0; n];
        for c in 0..ni {
            let mut g = [vec![0.0; n], vec![0.0; n]];
            for (s, gs) in [d, -d].into_iter().zip(g.iter_mut()) {
                let mut u = u0.clone();
                u[c] += s;
                let Engine::Dynamic(integ) = &mut self.engine else {
                    return Ok(j);
                };
                let system = integ.system_mut();
                set_loads(system.model_mut(), &self.loads, &u);
                let r = system.residual(rates.t, &rates.y, &zero, gs);
                set_loads(system.model_mut(), &self.loads, &u0);
                r.map_err(|e| SimulationError(format!("residual at the current state: {e}")))?;
            }
            let dg = DVector::from_iterator(n, (0..n).map(|i| (g[0][i] - g[1][i]) / (2.0 * d)));
            let dydot = rates
                .lu
                .solve(&-dg)
                .ok_or_else(|| SimulationError("singular mass matrix".into()))?;
            // the sensor accelerations are linear in ẍ: interpolate the derivative directly
            for (k, v) in self.acceleration_outputs(&rates.y, dydot.as_slice()) {
                j[(k, c)] = v;
            }
        }
        Ok(j)
    }

    /// Equilibrium under the current inputs, continued from the last solved inputs.
    fn static_step(&mut self) -> Result<(), SimulationError> {
        if self.state.inputs == self.state.solved_inputs && self.state.time > 0.0 {
            // the equilibrium under these inputs is the current state
            return Ok(());
        }
        let before = self.state.beam.clone();
        let Engine::Static(model) = &mut self.engine else {
            return Err(SimulationError("not a static simulation".into()));
        };
        let mut problem = Continuation {
            model,
            loads: &self.loads,
            from: &self.state.solved_inputs,
            to: &self.state.inputs,
        };
        problem.model.set_state(before.clone());
        let stepping = LoadStepping {
            steps: 1,
            newton: newton(problem.model, self.tolerance),
            ..Default::default()
        };
        let result = stepping.run(&mut problem);
        match result {
            Ok(_) => {
                self.state.beam = model.state().clone();
                self.state.outputs = self.state.tracker.record(model);
                self.state.solved_inputs = self.state.inputs.clone();
                Ok(())
            }
            Err(e) => {
                model.set_state(before);
                Err(SimulationError(format!(
                    "static equilibrium not found: {e}"
                )))
            }
        }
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

    /// Makes the engine's state that of `self.state`.
    fn apply_state(&mut self) {
        match &mut self.engine {
            Engine::Static(model) => model.set_state(self.state.beam.clone()),
            Engine::Dynamic(integ) => {
                if let Some(snap) = &self.state.integrator {
                    let _ = integ.restore(snap);
                }
            }
        }
    }

    /// The evolving state as bytes (versioned, checked on reading).
    pub fn state_to_bytes(&self) -> Vec<u8> {
        let mut v: Vec<f64> = vec![self.state.time];
        for x in self.state.beam.x.iter().chain(&self.state.beam.c) {
            v.extend(x.iter());
        }
        v.extend(
            self.state
                .tracker
                .thetas()
                .iter()
                .flat_map(|t| t.iter().copied()),
        );
        v.extend(&self.state.inputs);
        v.extend(&self.state.outputs);
        v.extend(&self.state.solved_inputs);
        if let Some(snap) = &self.state.integrator {
            v.extend(snap.to_vec());
        }
        let mut out = MAGIC.to_vec();
        out.extend((v.len() as u64).to_le_bytes());
        for x in &v {
            out.extend(x.to_le_bytes());
        }
        out
    }

    /// Restores a state written by [`Simulation::state_to_bytes`] of the same model.
    pub fn state_from_bytes(&mut self, b: &[u8]) -> Result<(), SimulationError> {
        let bad = |why: &str| SimulationError(format!("not a state of this model: {why}"));
        if b.len() < 16 || &b[..8] != MAGIC {
            return Err(bad("wrong header"));
        }
        let mut len = [0u8; 8];
        len.copy_from_slice(&b[8..16]);
        let n = u64::from_le_bytes(len) as usize;
        let nodes = self.state.beam.x.len();
        let sensors = self.state.tracker.thetas().len();
        let (ni, no) = (self.state.inputs.len(), self.state.outputs.len());
        let fixed = 1 + 6 * nodes + 3 * sensors + 2 * ni + no;
        let dynamic = self.state.integrator.is_some();
        if (if dynamic { n <= fixed } else { n != fixed }) || b.len() != 16 + 8 * n {
            return Err(bad("wrong size"));
        }
        let v: Vec<f64> = b[16..]
            .chunks_exact(8)
            .map(|c| {
                let mut a = [0u8; 8];
                a.copy_from_slice(c);
                f64::from_le_bytes(a)
            })
            .collect();
        if v.iter().any(|x| !x.is_finite()) {
            return Err(bad("non-finite value"));
        }
        let mut it = v.into_iter();
        let mut take = |k: usize| -> Vec<f64> { (&mut it).take(k).collect() };
        let time = take(1)[0];
        let vec3 = |d: Vec<f64>| -> Vec<Vector3<f64>> {
            d.chunks_exact(3)
                .map(|c| Vector3::new(c[0], c[1], c[2]))
                .collect()
        };
        let x = vec3(take(3 * nodes));
        let c = vec3(take(3 * nodes));
        let thetas = vec3(take(3 * sensors));
        let inputs = take(ni);
        let outputs = take(no);
        let solved = take(ni);
        let integrator = if dynamic {
            let rest: Vec<f64> = it.collect();
            Some(Snapshot::from_slice(&rest).map_err(|e| bad(&e.to_string()))?)
        } else {
            None
        };
        if let (Engine::Dynamic(integ), Some(snap)) = (&mut self.engine, &integrator) {
            // checks that the snapshot fits this model before anything is changed
            let current = integ.save();
            integ.restore(snap).map_err(|e| bad(&e.to_string()))?;
            let _ = integ.restore(&current);
        }
        self.state.integrator = integrator;
        self.state.time = time;
        self.state.beam = BeamState { x, c };
        self.state.tracker.set_thetas(&thetas);
        self.state.inputs = inputs;
        self.state.outputs = outputs;
        self.state.solved_inputs = solved;
        self.apply_state();
        Ok(())
    }
}

/// Re-evaluate the Jacobian after an accepted step when Newton's contraction rate exceeded
/// this. RADAU5's default (0.001) suits cheap Jacobians; it advises about 0.1 for costly
/// ones, and a beam Jacobian (with its refactorisation) costs about as much as 50–100
/// residuals. Example 1 (2000 steps, instructions counted with callgrind): 0.001 → 490
/// Jacobians, 5.6e9 instructions; 0.01 → 204, 3.5e9; 0.03 → 127, 3.15e9; 0.1 → 106, 3.14e9
/// but 100 Newton failures (retries after a fresh Jacobian) instead of 62.
const JACOBIAN_REUSE_THETA: f64 = 0.03;

/// The Radau IIA options of a model's `[solver]`: fixed steps `dt`, or with `adaptive` error
/// control under `tolerance` (relative) and `atol` (absolute, default `tolerance`) between
/// `dt_min` and `dt_max`, starting with `dt` if given.
fn integrator_options(s: &crate::model::Solver) -> Options {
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
        h_min: s.dt_min.unwrap_or(defaults.h_min),
        h_max: s.dt_max.unwrap_or(defaults.h_max),
        jacobian_reuse_theta: JACOBIAN_REUSE_THETA,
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

/// Whether an output name is a sensor acceleration `<sensor>.a[i]`.
fn is_acceleration(name: &str) -> bool {
    name.rsplit_once('.')
        .is_some_and(|(_, q)| q.starts_with("a[") && q.ends_with(']'))
}

/// The consistent ẏ at (t, y) and what its input derivatives need.
struct ConsistentRates {
    t: f64,
    y: Vec<f64>,
    /// LU of M = ∂g/∂ẏ at (t, y).
    lu: nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
    ydot: Vec<f64>,
}

/// Sets the model's load values from an input vector (6 per load, file order).
fn set_loads(model: &mut BeamModel, loads: &[(String, usize)], values: &[f64]) {
    let point = model.loads_mut();
    for (k, (_, index)) in loads.iter().enumerate() {
        let v = &values[6 * k..6 * k + 6];
        point[*index].force = Vector3::new(v[0], v[1], v[2]);
        point[*index].moment = Vector3::new(v[3], v[4], v[5]);
    }
}

/// The loads continued linearly from the inputs `from` (λ = 0) to `to` (λ = 1):
/// r(x, λ) = f_int(x) − f_ext(x; from + λ (to − from)).
struct Continuation<'a> {
    model: &'a mut BeamModel,
    loads: &'a [(String, usize)],
    from: &'a [f64],
    to: &'a [f64],
}

impl StaticProblem for Continuation<'_> {
    type Snapshot = BeamState;

    fn dofs(&self) -> usize {
        self.model.dofs()
    }

    fn evaluate(&mut self, lambda: f64) -> Result<Evaluation, ProblemError> {
        let delta: Vec<f64> = self.to.iter().zip(self.from).map(|(b, a)| b - a).collect();
        set_loads(self.model, self.loads, &delta);
        let load = self.model.external_vector();
        let current: Vec<f64> = self
            .from
            .iter()
            .zip(&delta)
            .map(|(a, d)| a + lambda * d)
            .collect();
        set_loads(self.model, self.loads, &current);
        let lin = self.model.linearize(1.0);
        evaluation(lin.residual, lin.tangent, load)
    }

    fn apply(&mut self, dx: &[f64]) {
        self.model.apply(dx);
    }

    fn save(&self) -> BeamState {
        self.model.state().clone()
    }

    fn restore(&mut self, s: &BeamState) {
        self.model.set_state(s.clone());
    }
}
