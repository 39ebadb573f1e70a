//! One FMU instance: the simulation, the variable table, the FMI 2.0 co-simulation state
//! machine and the logger. Every public method is one FMI function, called by the C
//! wrappers in `functions/` (or directly by tests), and goes through
//! [`Instance::guarded`]:
//! - a call the state machine does not allow (FMI 2.0.x §4.2.4) logs "illegal call sequence"
//!   and returns `fmi2Error`, leaving the instance as it was;
//! - a call refused for its arguments (unknown value reference, h ≤ 0, a wrong communication
//!   point, a step past stopTime, …) returns `fmi2Error` and changes nothing;
//! - a computation that fails where the standard gives no way back (a model rebuild with bad
//!   parameters) returns `fmi2Error` and puts the instance into the *error* state (left by
//!   fmi2SetFMUstate or fmi2Reset);
//! - a step that cannot be computed (no convergence) returns
//!   `fmi2Discard`: the instance is in *stepFailed* with the state of the step's start;
//! - a panic is caught: `fmi2Fatal`, and the instance is poisoned (every later call but
//!   fmi2FreeInstance returns `fmi2Fatal`); the host process survives.

mod fmu_states;
mod stepping;
mod variables;

use super::ffi::Fmi2Status;
pub use super::logger::{LogSink, Logger, LOG_CATEGORIES};
use super::machine::Outcome;
pub use super::machine::{Fault, Func, Phase};
use crate::cosim::{CoSimModel, ModelKind, ModelSource};
use crate::variables::{Causality, VariableTable};
use nalgebra::DMatrix;

/// An FMU instance.
pub struct Instance {
    name: String,
    source: ModelSource,
    kind: Box<dyn ModelKind>,
    table: VariableTable,
    guid: String,
    sim: Box<dyn CoSimModel>,
    /// Simulation state right after building with the start parameters (for fmi2Reset).
    pristine: Vec<u8>,
    /// Parameter values as set (tunable ones pending until the next step).
    params: Vec<f64>,
    /// Parameter values in effect in the simulation: fixed ones as built, tunable ones as
    /// last applied ([`Instance::apply_tunables`]).
    built_params: Vec<f64>,
    inputs: Vec<f64>,
    phase: Phase,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    last_successful_time: f64,
    last_step: Fmi2Status,
    jacobian: Option<DMatrix<f64>>,
    /// Inputs changed since the outputs were computed (outputs with feedthrough only).
    outputs_stale: bool,
    logger: Logger,
    logging_on_at_start: bool,
    /// This instance's FMU states by handle ([`new_state_handle`]).
    states: crate::cosim::StateStore,
}

/// The most sub-steps of `solver.dt` one fmi2DoStep may ask for: 2^53, beyond which
/// ⌈h/dt⌉ is no longer an exact integer in f64 (and its conversion to a count saturates).
const MAX_SUB_STEPS: f64 = 9_007_199_254_740_992.0;

impl Instance {
    /// Opens the model (any [`ModelKind`], e.g. a beam builder of `crate::models`) and
    /// builds the instance; `guid`, when given, must be the table's. On failure the reason is
    /// also logged.
    pub fn new(
        name: &str,
        guid: Option<&str>,
        source: ModelSource,
        kind: impl ModelKind + 'static,
        logger: Logger,
        logging_on: bool,
    ) -> Result<Instance, String> {
        Self::of_kind(name, guid, source, Box::new(kind), logger, logging_on)
    }

    /// [`Instance::new`] with the kind of model file boxed.
    pub fn of_kind(
        name: &str,
        guid: Option<&str>,
        source: ModelSource,
        kind: Box<dyn ModelKind>,
        logger: Logger,
        logging_on: bool,
    ) -> Result<Instance, String> {
        let fail = |m: String| {
            logger.log(
                Fmi2Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {m}"),
            );
            m
        };
        if name.is_empty() {
            return Err(fail("the instance name is empty".into()));
        }
        let clock = std::time::Instant::now();
        let (simulation, table) = kind.open(&source).map_err(fail)?;
        let build_ms = clock.elapsed().as_secs_f64() * 1e3;
        let table_guid = table.guid();
        if let Some(g) = guid {
            if g != table_guid {
                return Err(fail(format!(
                    "GUID {g} does not match this FMU's {table_guid} (modelDescription.xml and \
                     resources/ are from different exports?)"
                )));
            }
        }
        let params: Vec<f64> = table.parameters.iter().map(|p| p.start).collect();
        let inputs = simulation.inputs().to_vec();
        let pristine = simulation.state_to_bytes();
        let outputs_stale = table.has_feedthrough();
        let build_note = simulation
            .build_note()
            .map_or(String::new(), |n| format!(", of which {n}"));
        let instance = Instance {
            name: name.to_string(),
            source,
            kind,
            guid: table_guid,
            table,
            sim: simulation,
            pristine,
            built_params: params.clone(),
            params,
            inputs,
            phase: Phase::Instantiated,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            last_successful_time: 0.0,
            last_step: Fmi2Status::Ok,
            jacobian: None,
            outputs_stale,
            logger,
            logging_on_at_start: logging_on,
            states: Default::default(),
        };
        instance.log(
            Fmi2Status::Ok,
            "logEvents",
            &format!(
                "instantiated {} ({} inputs, {} outputs, {} parameters); model file checked \
                 and built in {build_ms:.3} ms{build_note}",
                instance.table.model_name,
                instance.table.inputs,
                instance.table.outputs,
                instance.table.parameters.len()
            ),
        );
        Ok(instance)
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The variable table.
    pub fn table(&self) -> &VariableTable {
        &self.table
    }

    /// The state-machine state.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The current communication time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Logs through the instance's logger.
    pub fn log(&self, status: Fmi2Status, category: &str, message: &str) {
        self.logger.log(status, category, message);
    }

    fn log_call(&self, message: impl FnOnce() -> String) {
        if self.logger.is_enabled("logCalls") {
            self.log(Fmi2Status::Ok, "logCalls", &message());
        }
    }

    /// Runs one FMI function: state check, panic guard, status and logging.
    pub fn guarded(
        &mut self,
        func: Func,
        body: impl FnOnce(&mut Instance) -> Outcome<Fmi2Status>,
    ) -> Fmi2Status {
        let name = func.name();
        if self.phase == Phase::Fatal {
            self.log(
                Fmi2Status::Fatal,
                "logStatusFatal",
                &format!("{name}: the instance is unusable after a fatal error; free it"),
            );
            return Fmi2Status::Fatal;
        }
        if !func.allowed(self.phase) {
            self.log(
                Fmi2Status::Error,
                "logStatusError",
                &format!(
                    "{name}: illegal call sequence: not allowed in state {}",
                    self.phase.name()
                ),
            );
            return Fmi2Status::Error;
        }
        match super::panic::catch(|| body(self)) {
            Ok(Ok(status)) => status,
            Ok(Err(Fault::Rejected(m))) => {
                self.log(Fmi2Status::Error, "logStatusError", &format!("{name}: {m}"));
                Fmi2Status::Error
            }
            Ok(Err(Fault::Failed(m))) => {
                self.phase = Phase::Error;
                self.log(Fmi2Status::Error, "logStatusError", &format!("{name}: {m}"));
                Fmi2Status::Error
            }
            Ok(Err(Fault::Discard(m))) => {
                self.log(
                    Fmi2Status::Discard,
                    "logStatusDiscard",
                    &format!("{name}: {m}"),
                );
                Fmi2Status::Discard
            }
            Err(panic) => self.poison(name, &panic),
        }
    }

    /// After a panic under `func` (message `panic`): the instance is in the *fatal* state
    /// for good (FMI 2.0.2 §2.1.3: after fmi2Fatal only fmi2FreeInstance may be called),
    /// and the importer's logger gets the message.
    pub fn poison(&mut self, func: &str, panic: &str) -> Fmi2Status {
        self.phase = Phase::Fatal;
        self.log(
            Fmi2Status::Fatal,
            "logStatusFatal",
            &format!("{func}: internal error (panic: {panic}); the instance is unusable"),
        );
        Fmi2Status::Fatal
    }

    /// fmi2SetDebugLogging: `categories` empty means all.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Fmi2Status {
        self.guarded(Func::SetDebugLogging, |s| {
            for c in categories {
                if Logger::index(c).is_none() {
                    return Err(Fault::Rejected(format!(
                        "unknown log category `{c}`; known: {}",
                        LOG_CATEGORIES
                            .iter()
                            .map(|(n, _)| *n)
                            .collect::<Vec<_>>()
                            .join(", ")
                    )));
                }
            }
            if categories.is_empty() || categories.contains(&"logAll") {
                s.logger.enabled.iter_mut().for_each(|e| *e = on);
            } else {
                for c in categories {
                    if let Some(i) = Logger::index(c) {
                        s.logger.enabled[i] = on;
                    }
                }
            }
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Fmi2Status {
        self.guarded(Func::SetupExperiment, |s| {
            s.log_call(|| {
                format!("fmi2SetupExperiment(tolerance={tolerance:?}, startTime={start_time}, stopTime={stop_time:?})")
            });
            if !start_time.is_finite() {
                return Err(Fault::Rejected(format!(
                    "startTime must be finite, got {start_time}"
                )));
            }
            if let Some(stop) = stop_time {
                if stop.is_nan() || stop < start_time {
                    return Err(Fault::Rejected(format!(
                        "stopTime {stop} lies before startTime {start_time}"
                    )));
                }
            }
            if let Some(t) = tolerance {
                s.log(
                    Fmi2Status::Ok,
                    "logEvents",
                    &format!(
                        "tolerance {t} of fmi2SetupExperiment not used: the solver's \
                         tolerance is the parameter solver.tolerance"
                    ),
                );
            }
            s.start_time = start_time;
            s.stop_time = stop_time;
            s.time = start_time;
            s.last_successful_time = start_time;
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Fmi2Status {
        self.guarded(Func::EnterInitializationMode, |s| {
            s.phase = Phase::Initialization;
            s.log(Fmi2Status::Ok, "logEvents", "entered initialization mode");
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2ExitInitializationMode: rebuilds the model if a parameter changed.
    pub fn exit_initialization_mode(&mut self) -> Fmi2Status {
        self.guarded(Func::ExitInitializationMode, |s| {
            s.ensure_built()?;
            s.time = s.start_time;
            s.last_successful_time = s.start_time;
            s.phase = Phase::StepComplete;
            s.log(
                Fmi2Status::Ok,
                "logEvents",
                &format!("initialized at t = {}", s.time),
            );
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Fmi2Status {
        self.guarded(Func::Terminate, |s| {
            s.phase = Phase::Terminated;
            s.log(
                Fmi2Status::Ok,
                "logEvents",
                &format!("terminated at t = {}", s.time),
            );
            if let Some(stats) = s.sim.statistics() {
                s.log(
                    Fmi2Status::Ok,
                    "logStatistics",
                    &format!("solver statistics:\n{stats}"),
                );
            }
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2Reset: the instance as fmi2Instantiate left it.
    pub fn reset(&mut self) -> Fmi2Status {
        self.guarded(Func::Reset, |s| {
            let start: Vec<f64> = s.table.parameters.iter().map(|p| p.start).collect();
            let start_inputs: Vec<f64> = s
                .table
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Input)
                .map(|v| v.start.unwrap_or(0.0))
                .collect();
            s.params = start.clone();
            s.inputs = start_inputs;
            if s.table.fixed_parameters_equal(&s.built_params, &start) {
                let pristine = s.pristine.clone();
                s.sim.state_from_bytes(&pristine).map_err(Fault::Failed)?;
                s.apply_inputs();
                s.apply_tunables(&start).map_err(Fault::Failed)?;
            } else {
                s.rebuild(&start).map_err(Fault::Failed)?;
            }
            s.phase = Phase::Instantiated;
            s.start_time = 0.0;
            s.stop_time = None;
            s.time = 0.0;
            s.last_successful_time = 0.0;
            s.last_step = Fmi2Status::Ok;
            s.jacobian = None;
            s.outputs_stale = s.table.has_feedthrough();
            let on = s.logging_on_at_start;
            s.logger.enabled.iter_mut().for_each(|e| *e = on);
            s.log(Fmi2Status::Ok, "logEvents", "reset");
            Ok(Fmi2Status::Ok)
        })
    }

    fn apply_inputs(&mut self) {
        for (i, &v) in self.inputs.iter().enumerate() {
            self.sim.set_input(i, v);
        }
    }

    /// Rebuilds the simulation from the model file with parameters `values`.
    fn rebuild(&mut self, values: &[f64]) -> Result<(), String> {
        let sim = self
            .kind
            .rebuild(&self.source, &self.table.parameters, values)?;
        if sim.input_names().len() != self.table.inputs
            || sim.output_names().len() != self.table.outputs
        {
            return Err("the rebuilt model has other inputs or outputs".into());
        }
        self.sim = sim;
        self.built_params = values.to_vec();
        self.jacobian = None;
        self.apply_inputs();
        self.outputs_stale = self.table.has_feedthrough();
        self.log(
            Fmi2Status::Ok,
            "logEvents",
            "model rebuilt with the changed parameters",
        );
        Ok(())
    }

    /// Recomputes outputs with feedthrough after inputs changed (static analysis: the
    /// equilibrium under the new inputs, at the same time).
    fn update_outputs(&mut self) -> Outcome {
        if !self.outputs_stale {
            return Ok(());
        }
        self.sim.update_outputs().map_err(|e| {
            Fault::Rejected(format!(
                "the outputs under the current inputs cannot be computed: {e}"
            ))
        })?;
        self.outputs_stale = false;
        Ok(())
    }

    /// Rebuilds if a fixed parameter was set since the last build; before the end of
    /// initialization also applies the tunable ones (after it, they wait for the next step).
    fn ensure_built(&mut self) -> Outcome {
        if !self
            .table
            .fixed_parameters_equal(&self.params, &self.built_params)
        {
            let p = self.params.clone();
            self.rebuild(&p).map_err(Fault::Failed)?;
        }
        if matches!(self.phase, Phase::Instantiated | Phase::Initialization) {
            let p = self.params.clone();
            self.apply_tunables(&p).map_err(Fault::Failed)?;
        }
        Ok(())
    }

    /// Puts the tunable parameters of `values` into effect in the simulation (those that
    /// differ from the values in effect), for its next solves and steps.
    fn apply_tunables(&mut self, values: &[f64]) -> Result<(), String> {
        for (i, p) in self.table.parameters.iter().enumerate() {
            let v = values[i];
            if p.tunable && v.to_bits() != self.built_params[i].to_bits() {
                self.sim.set_parameter(&p.name, v)?;
                self.built_params[i] = v;
                self.jacobian = None;
                self.logger.log(
                    Fmi2Status::Ok,
                    "logEvents",
                    &format!("tunable parameter {} = {v} in effect", p.name),
                );
            }
        }
        Ok(())
    }
}

pub(super) fn no_variables(kind: &str, nvr: usize) -> Outcome<Fmi2Status> {
    if nvr == 0 {
        Ok(Fmi2Status::Ok)
    } else {
        Err(Fault::Rejected(format!(
            "this FMU has no {kind} variables (all are Real)"
        )))
    }
}
