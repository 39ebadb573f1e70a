//! One FMI 3.0 Co-Simulation instance: the simulation, the variable table and its FMI 3.0
//! [`Layout`], the state machine and the logger. Every public method is one FMI function,
//! called by the C wrappers in `functions/` (or directly by tests), and goes through
//! [`Instance3::guarded`]:
//! - a call the state machine does not allow (FMI 3.0 §4.3.1, Co-Simulation without event
//!   mode: [`Func3::allowed`]) logs "illegal call sequence" and returns `fmi3Error`,
//!   leaving the instance as it was;
//! - a call refused for its arguments returns `fmi3Error` and changes nothing;
//! - a computation that fails where the standard gives no way back (a model rebuild with
//!   bad parameters) returns `fmi3Error` and puts the instance into *error* (left by
//!   fmi3SetFMUState or fmi3Reset);
//! - a step that cannot be computed returns `fmi3Discard` with the state of the step's
//!   start and `lastSuccessfulTime` there; the instance stays in Step Mode;
//! - a panic is caught: `fmi3Fatal`, and every later call but fmi3FreeInstance returns
//!   `fmi3Fatal`; the host process survives.
//!
//! Parameters behave as in the FMI 2.0 FMU: fixed ones rebuild the model at
//! fmi3ExitInitializationMode, tunable ones take effect at the next step.

use super::ffi::Fmi3Status;
use super::layout::Layout;
use super::log::Logger3;
use crate::cosim::{CoSimModel, ModelKind, ModelSource};
use crate::variables::{Causality, VariableTable};
use nalgebra::DMatrix;
use std::ops::ControlFlow;

/// States of the Co-Simulation state machine used here (FMI 3.0 §4.3.1; Event Mode and
/// Configuration Mode are not entered: `hasEventMode` is false and there are no structural
/// parameters). Intermediate Update Mode is the importer's view from inside the
/// `intermediateUpdate` callback during fmi3DoStep (`fmi3::intermediate`); the instance
/// itself stays in Step Mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase3 {
    /// After fmi3InstantiateCoSimulation or fmi3Reset.
    Instantiated,
    /// Between fmi3EnterInitializationMode and fmi3ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi3DoStep.
    StepMode,
    /// Inside the importer's `intermediateUpdate` callback during fmi3DoStep.
    IntermediateUpdateMode,
    /// After fmi3Terminate.
    Terminated,
    /// A call failed with fmi3Error and left the instance unusable.
    Error,
    /// A call failed with fmi3Fatal (poisoned).
    Fatal,
}

impl Phase3 {
    /// The standard's state name.
    pub fn name(self) -> &'static str {
        match self {
            Phase3::Instantiated => "Instantiated",
            Phase3::InitializationMode => "Initialization Mode",
            Phase3::StepMode => "Step Mode",
            Phase3::IntermediateUpdateMode => "Intermediate Update Mode",
            Phase3::Terminated => "Terminated",
            Phase3::Error => "error",
            Phase3::Fatal => "fatal",
        }
    }

    /// Code in serialized states.
    pub fn code(self) -> u8 {
        match self {
            Phase3::Instantiated => 1,
            Phase3::InitializationMode => 2,
            Phase3::StepMode => 3,
            Phase3::IntermediateUpdateMode => 4,
            Phase3::Terminated => 5,
            Phase3::Error => 6,
            Phase3::Fatal => 7,
        }
    }

    /// The phase of a serialized code (not error, fatal or Intermediate Update Mode: states
    /// are not saved in them).
    pub fn from_code(c: u8) -> Option<Phase3> {
        [
            Phase3::Instantiated,
            Phase3::InitializationMode,
            Phase3::StepMode,
            Phase3::Terminated,
        ]
        .into_iter()
        .find(|p| p.code() == c)
    }
}

/// The instance-bound FMI 3.0 functions, for the table of allowed calls.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func3 {
    /// fmi3FreeInstance.
    FreeInstance,
    /// fmi3SetDebugLogging.
    SetDebugLogging,
    /// fmi3EnterInitializationMode.
    EnterInitializationMode,
    /// fmi3ExitInitializationMode.
    ExitInitializationMode,
    /// fmi3Terminate.
    Terminate,
    /// fmi3Reset.
    Reset,
    /// fmi3GetFloat64 and the other typed getters (the name says which).
    Get(&'static str),
    /// fmi3SetFloat64 and the other typed setters.
    Set(&'static str),
    /// fmi3GetFMUState, fmi3SetFMUState, fmi3FreeFMUState and the serialization functions.
    FmuState(&'static str),
    /// fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative.
    Derivative(&'static str),
    /// fmi3DoStep.
    DoStep,
    /// A function of fmi3Functions.h this FMU does not support.
    Unsupported(&'static str),
}

impl Func3 {
    /// The C function's name.
    pub fn name(self) -> &'static str {
        match self {
            Func3::FreeInstance => "fmi3FreeInstance",
            Func3::SetDebugLogging => "fmi3SetDebugLogging",
            Func3::EnterInitializationMode => "fmi3EnterInitializationMode",
            Func3::ExitInitializationMode => "fmi3ExitInitializationMode",
            Func3::Terminate => "fmi3Terminate",
            Func3::Reset => "fmi3Reset",
            Func3::DoStep => "fmi3DoStep",
            Func3::Get(n)
            | Func3::Set(n)
            | Func3::FmuState(n)
            | Func3::Derivative(n)
            | Func3::Unsupported(n) => n,
        }
    }

    /// Whether the standard allows the call in `phase` (FMI 3.0 §4.3.1, the state machine
    /// of Co-Simulation; with event mode off, fmi3ExitInitializationMode leads to Step Mode;
    /// in Intermediate Update Mode only the getters, `intermediateVariableGetAllowed` being
    /// true and `intermediateVariableSetRequested` false, and of them only outputs: see
    /// `fmi3::intermediate`).
    pub fn allowed(self, phase: Phase3) -> bool {
        use Phase3::*;
        let ok: &[Phase3] = match self {
            Func3::FreeInstance => &[
                Instantiated,
                InitializationMode,
                StepMode,
                Terminated,
                Error,
                Fatal,
            ],
            Func3::SetDebugLogging | Func3::Reset | Func3::FmuState(_) | Func3::Unsupported(_) => {
                &[
                    Instantiated,
                    InitializationMode,
                    StepMode,
                    Terminated,
                    Error,
                ]
            }
            Func3::EnterInitializationMode => &[Instantiated],
            Func3::ExitInitializationMode => &[InitializationMode],
            Func3::Terminate => &[StepMode],
            Func3::Get(_) => &[
                InitializationMode,
                StepMode,
                IntermediateUpdateMode,
                Terminated,
                Error,
            ],
            Func3::Derivative(_) => &[InitializationMode, StepMode, Terminated, Error],
            Func3::Set(_) => &[Instantiated, InitializationMode, StepMode],
            Func3::DoStep => &[StepMode],
        };
        ok.contains(&phase)
    }
}

/// Why a call did not return fmi3OK.
#[derive(Clone, Debug, PartialEq)]
pub enum Fault3 {
    /// Refused before anything changed: fmi3Error, instance unchanged.
    Rejected(String),
    /// Failed in a way that leaves the instance unusable: fmi3Error, *error* state.
    Failed(String),
    /// The step could not be computed: fmi3Discard.
    Discard(String),
}

/// The result of an instance method's body.
pub type Outcome3<T = ()> = Result<T, Fault3>;

/// What [`Instance3::do_step_observed`] calls after each internal step: `(t, outputs)`;
/// [`ControlFlow::Break`] asks for an early return there.
pub type IntermediateObserver<'a> = dyn FnMut(f64, &[f64]) -> ControlFlow<()> + 'a;

/// The most sub-steps of `solver.dt` one fmi3DoStep may ask for: 2^53, beyond which
/// ⌈h/dt⌉ is no longer an exact integer in f64.
const MAX_SUB_STEPS: f64 = 9_007_199_254_740_992.0;

/// An FMI 3.0 Co-Simulation instance.
pub struct Instance3 {
    pub(super) name: String,
    pub(super) source: ModelSource,
    pub(super) kind: Box<dyn ModelKind>,
    pub(super) table: VariableTable,
    pub(super) layout: Layout,
    /// The instantiation token (the table's GUID).
    pub(super) token: String,
    pub(super) sim: Box<dyn CoSimModel>,
    /// Simulation state right after building with the start parameters (for fmi3Reset).
    pub(super) pristine: Vec<u8>,
    /// Parameter values as set (tunable ones pending until the next step).
    pub(super) params: Vec<f64>,
    /// Parameter values in effect in the simulation.
    pub(super) built_params: Vec<f64>,
    pub(super) inputs: Vec<f64>,
    pub(super) phase: Phase3,
    pub(super) start_time: f64,
    pub(super) stop_time: Option<f64>,
    pub(super) time: f64,
    pub(super) last_successful_time: f64,
    pub(super) jacobian: Option<DMatrix<f64>>,
    /// Inputs changed since the outputs were computed (outputs with feedthrough only).
    pub(super) outputs_stale: bool,
    pub(super) logger: Logger3,
    pub(super) logging_on_at_start: bool,
    /// This instance's FMU states by handle.
    pub(super) states: crate::cosim::StateStore,
}

impl Instance3 {
    /// Opens the model of `kind` and builds the instance; `token`, when given, must be the
    /// table's GUID (the modelDescription.xml's `instantiationToken`). On failure the reason
    /// is also logged.
    pub fn new(
        name: &str,
        token: Option<&str>,
        source: ModelSource,
        kind: Box<dyn ModelKind>,
        logger: Logger3,
        logging_on: bool,
    ) -> Result<Instance3, String> {
        let fail = |m: String| {
            logger.log(
                Fmi3Status::Error,
                "logStatusError",
                &format!("fmi3InstantiateCoSimulation: {m}"),
            );
            m
        };
        if name.is_empty() {
            return Err(fail("the instance name is empty".into()));
        }
        let (sim, table) = kind.open(&source).map_err(fail)?;
        let table_token = table.guid();
        if let Some(t) = token {
            if t != table_token {
                return Err(fail(format!(
                    "instantiationToken {t} does not match this FMU's {table_token} \
                     (modelDescription.xml and resources/ are from different exports?)"
                )));
            }
        }
        let params: Vec<f64> = table.parameters.iter().map(|p| p.start).collect();
        let instance = Instance3 {
            name: name.to_string(),
            source,
            kind,
            layout: Layout::new(&table),
            token: table_token,
            inputs: sim.inputs().to_vec(),
            pristine: sim.state_to_bytes(),
            outputs_stale: table.has_feedthrough(),
            table,
            sim,
            built_params: params.clone(),
            params,
            phase: Phase3::Instantiated,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            last_successful_time: 0.0,
            jacobian: None,
            logger,
            logging_on_at_start: logging_on,
            states: Default::default(),
        };
        instance.log(
            Fmi3Status::Ok,
            "logEvents",
            &format!(
                "instantiated {} as {} ({} inputs, {} outputs, {} parameters)",
                instance.table.model_name,
                instance.name,
                instance.table.inputs,
                instance.table.outputs,
                instance.table.parameters.len()
            ),
        );
        Ok(instance)
    }

    /// The variable table.
    pub fn table(&self) -> &VariableTable {
        &self.table
    }

    /// The FMI 3.0 variables.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The state-machine state.
    pub fn phase(&self) -> Phase3 {
        self.phase
    }

    /// The current communication time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Logs through the instance's logger.
    pub fn log(&self, status: Fmi3Status, category: &str, message: &str) {
        self.logger.log(status, category, message);
    }

    /// Runs one FMI function: state check, panic guard, status and logging.
    pub fn guarded(
        &mut self,
        func: Func3,
        body: impl FnOnce(&mut Instance3) -> Outcome3<Fmi3Status>,
    ) -> Fmi3Status {
        let name = func.name();
        if self.phase == Phase3::Fatal {
            self.log(
                Fmi3Status::Fatal,
                "logStatusFatal",
                &format!("{name}: the instance is unusable after a fatal error; free it"),
            );
            return Fmi3Status::Fatal;
        }
        if !func.allowed(self.phase) {
            self.log(
                Fmi3Status::Error,
                "logStatusError",
                &format!(
                    "{name}: illegal call sequence: not allowed in state {}",
                    self.phase.name()
                ),
            );
            return Fmi3Status::Error;
        }
        match crate::fmi2::panic::catch(|| body(self)) {
            Ok(Ok(status)) => status,
            Ok(Err(Fault3::Rejected(m))) => {
                self.log(Fmi3Status::Error, "logStatusError", &format!("{name}: {m}"));
                Fmi3Status::Error
            }
            Ok(Err(Fault3::Failed(m))) => {
                self.phase = Phase3::Error;
                self.log(Fmi3Status::Error, "logStatusError", &format!("{name}: {m}"));
                Fmi3Status::Error
            }
            Ok(Err(Fault3::Discard(m))) => {
                self.log(
                    Fmi3Status::Discard,
                    "logStatusDiscard",
                    &format!("{name}: {m}"),
                );
                Fmi3Status::Discard
            }
            Err(panic) => self.poison(name, &panic),
        }
    }

    /// After a panic under `func`: the instance is in the *fatal* state for good, and the
    /// importer's logger gets the message.
    pub fn poison(&mut self, func: &str, panic: &str) -> Fmi3Status {
        self.phase = Phase3::Fatal;
        self.log(
            Fmi3Status::Fatal,
            "logStatusFatal",
            &format!("{func}: internal error (panic: {panic}); the instance is unusable"),
        );
        Fmi3Status::Fatal
    }

    /// fmi3SetDebugLogging: `categories` empty means all.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Fmi3Status {
        self.guarded(Func3::SetDebugLogging, |s| {
            s.logger.set(on, categories).map_err(Fault3::Rejected)?;
            Ok(Fmi3Status::Ok)
        })
    }

    /// fmi3EnterInitializationMode: the experiment's start (and stop) time; the tolerance is
    /// not used (the solver's is the parameter `solver.tolerance`).
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Fmi3Status {
        self.guarded(Func3::EnterInitializationMode, |s| {
            if !start_time.is_finite() {
                return Err(Fault3::Rejected(format!(
                    "startTime must be finite, got {start_time}"
                )));
            }
            if let Some(stop) = stop_time {
                if stop.is_nan() || stop < start_time {
                    return Err(Fault3::Rejected(format!(
                        "stopTime {stop} lies before startTime {start_time}"
                    )));
                }
            }
            if let Some(t) = tolerance {
                s.log(
                    Fmi3Status::Ok,
                    "logEvents",
                    &format!(
                        "tolerance {t} not used: the solver's tolerance is the parameter \
                         solver.tolerance"
                    ),
                );
            }
            s.start_time = start_time;
            s.stop_time = stop_time;
            s.time = start_time;
            s.last_successful_time = start_time;
            s.phase = Phase3::InitializationMode;
            s.log(Fmi3Status::Ok, "logEvents", "entered Initialization Mode");
            Ok(Fmi3Status::Ok)
        })
    }

    /// fmi3ExitInitializationMode: rebuilds the model if a fixed parameter changed; Step
    /// Mode (event mode is not used).
    pub fn exit_initialization_mode(&mut self) -> Fmi3Status {
        self.guarded(Func3::ExitInitializationMode, |s| {
            s.ensure_built()?;
            s.phase = Phase3::StepMode;
            s.log(
                Fmi3Status::Ok,
                "logEvents",
                &format!("initialized at t = {}; Step Mode", s.time),
            );
            Ok(Fmi3Status::Ok)
        })
    }

    /// fmi3Terminate.
    pub fn terminate(&mut self) -> Fmi3Status {
        self.guarded(Func3::Terminate, |s| {
            s.phase = Phase3::Terminated;
            s.log(
                Fmi3Status::Ok,
                "logEvents",
                &format!("terminated at t = {}", s.time),
            );
            if let Some(stats) = s.sim.statistics() {
                s.log(
                    Fmi3Status::Ok,
                    "logStatistics",
                    &format!("solver statistics:\n{stats}"),
                );
            }
            Ok(Fmi3Status::Ok)
        })
    }

    /// fmi3Reset: the instance as fmi3InstantiateCoSimulation left it.
    pub fn reset(&mut self) -> Fmi3Status {
        self.guarded(Func3::Reset, |s| {
            let start: Vec<f64> = s.table.parameters.iter().map(|p| p.start).collect();
            s.params = start.clone();
            s.inputs = s
                .table
                .variables
                .iter()
                .filter(|v| v.causality == Causality::Input)
                .map(|v| v.start.unwrap_or(0.0))
                .collect();
            if s.table.fixed_parameters_equal(&s.built_params, &start) {
                let pristine = s.pristine.clone();
                s.sim.state_from_bytes(&pristine).map_err(Fault3::Failed)?;
                s.apply_inputs();
                s.apply_tunables(&start).map_err(Fault3::Failed)?;
            } else {
                s.rebuild(&start).map_err(Fault3::Failed)?;
            }
            s.phase = Phase3::Instantiated;
            s.start_time = 0.0;
            s.stop_time = None;
            s.time = 0.0;
            s.last_successful_time = 0.0;
            s.jacobian = None;
            s.outputs_stale = s.table.has_feedthrough();
            let on = s.logging_on_at_start;
            s.logger.set(on, &[]).map_err(Fault3::Failed)?;
            s.log(Fmi3Status::Ok, "logEvents", "reset");
            Ok(Fmi3Status::Ok)
        })
    }

    pub(super) fn apply_inputs(&mut self) {
        for (i, &v) in self.inputs.iter().enumerate() {
            self.sim.set_input(i, v);
        }
    }

    /// Rebuilds the simulation from the model file with parameters `values`.
    pub(super) fn rebuild(&mut self, values: &[f64]) -> Result<(), String> {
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
            Fmi3Status::Ok,
            "logEvents",
            "model rebuilt with the changed parameters",
        );
        Ok(())
    }

    /// Recomputes outputs with feedthrough after inputs changed.
    pub(super) fn update_outputs(&mut self) -> Outcome3 {
        if !self.outputs_stale {
            return Ok(());
        }
        self.sim.update_outputs().map_err(|e| {
            Fault3::Rejected(format!(
                "the outputs under the current inputs cannot be computed: {e}"
            ))
        })?;
        self.outputs_stale = false;
        Ok(())
    }

    /// Rebuilds if a fixed parameter was set since the last build; before the end of
    /// initialization also applies the tunable ones (after it, they wait for the next step).
    pub(super) fn ensure_built(&mut self) -> Outcome3 {
        if !self
            .table
            .fixed_parameters_equal(&self.params, &self.built_params)
        {
            let p = self.params.clone();
            self.rebuild(&p).map_err(Fault3::Failed)?;
        }
        if matches!(
            self.phase,
            Phase3::Instantiated | Phase3::InitializationMode
        ) {
            let p = self.params.clone();
            self.apply_tunables(&p).map_err(Fault3::Failed)?;
        }
        Ok(())
    }

    /// Puts the tunable parameters of `values` that differ from those in effect into the
    /// simulation.
    pub(super) fn apply_tunables(&mut self, values: &[f64]) -> Result<(), String> {
        for (i, p) in self.table.parameters.iter().enumerate() {
            let v = values[i];
            if p.tunable && v.to_bits() != self.built_params[i].to_bits() {
                self.sim.set_parameter(&p.name, v)?;
                self.built_params[i] = v;
                self.jacobian = None;
                self.logger.log(
                    Fmi3Status::Ok,
                    "logEvents",
                    &format!("tunable parameter {} = {v} in effect", p.name),
                );
            }
        }
        Ok(())
    }

    /// fmi3DoStep: from `tc` (the current time) to `tc + h`, inputs held; returns the status
    /// and `lastSuccessfulTime` (`tc + h`, or `tc` after fmi3Discard: the state is the
    /// step's start).
    ///
    /// FMI 3.0 §4.3.2: `communicationStepSize` must be > 0; a step that cannot advance the
    /// time (`tc + h == tc` in floating point), a `tc` that is not the FMU's time or a step
    /// past stopTime is refused with fmi3Error and changes nothing.
    pub fn do_step(&mut self, tc: f64, h: f64, last_successful_time: &mut f64) -> Fmi3Status {
        let mut early = false;
        self.step(tc, h, last_successful_time, &mut early, None)
    }

    /// fmi3DoStep with the importer's `intermediateUpdate` callback: `observe(t, outputs)`
    /// after every accepted internal step (`t` its time, from `tc`), and
    /// [`ControlFlow::Break`] ends the step there: `early` is then true and the FMU's time
    /// and `lastSuccessfulTime` are `t` (the next fmi3DoStep starts there). A break at the
    /// step's last internal step is no early return. Otherwise as [`Instance3::do_step`].
    pub fn do_step_observed(
        &mut self,
        tc: f64,
        h: f64,
        last_successful_time: &mut f64,
        early: &mut bool,
        observe: &mut IntermediateObserver<'_>,
    ) -> Fmi3Status {
        self.step(tc, h, last_successful_time, early, Some(observe))
    }

    fn step(
        &mut self,
        tc: f64,
        h: f64,
        last_successful_time: &mut f64,
        early: &mut bool,
        observe: Option<&mut IntermediateObserver<'_>>,
    ) -> Fmi3Status {
        *early = false;
        let status = self.guarded(Func3::DoStep, |s| {
            if !(h > 0.0 && h.is_finite()) {
                return Err(Fault3::Rejected(format!(
                    "communicationStepSize must be > 0 and finite, got {h}"
                )));
            }
            if h / s.sim.dt() > MAX_SUB_STEPS {
                return Err(Fault3::Rejected(format!(
                    "communicationStepSize {h} is more than 2^53 internal steps of dt = {}",
                    s.sim.dt()
                )));
            }
            if tc + h == tc {
                return Err(Fault3::Rejected(format!(
                    "communicationStepSize {h} is below the resolution of the time {tc}: \
                     time would not advance"
                )));
            }
            let eps = 1e-9 * s.time.abs().max(1.0);
            if (tc - s.time).abs().is_nan() || (tc - s.time).abs() > eps {
                return Err(Fault3::Rejected(format!(
                    "currentCommunicationPoint {tc} is not the FMU's time {}",
                    s.time
                )));
            }
            if let Some(stop) = s.stop_time {
                if tc + h > stop + 1e-9 * stop.abs().max(1.0) {
                    return Err(Fault3::Rejected(format!(
                        "the step to {} goes past stopTime {stop}",
                        tc + h
                    )));
                }
            }
            s.jacobian = None;
            // the parameters as set, lent to apply_tunables (which does not read them)
            let pending = std::mem::take(&mut s.params);
            let applied = s.apply_tunables(&pending);
            s.params = pending;
            applied.map_err(|e| {
                Fault3::Rejected(format!("a tunable parameter cannot be applied: {e}"))
            })?;
            let steps_before = s.sim.steps_taken();
            let advanced = match observe {
                None => s.sim.advance(h).map(|()| None),
                Some(observe) => {
                    let mut at = h;
                    let mut watch = |tau: f64, outputs: &[f64]| {
                        at = tau;
                        observe(tc + tau, outputs)
                    };
                    let flow = s.sim.advance_observed(h, &mut watch);
                    // a stop before the end, beyond the rounding of the grid's snapping
                    let before_end = h - at > 1e-9 * h.min(s.sim.dt());
                    flow.map(|f| (f.is_break() && before_end).then_some(at))
                }
            };
            match advanced {
                Ok(stopped) => {
                    s.outputs_stale = false;
                    s.time = tc + stopped.unwrap_or(h);
                    s.last_successful_time = s.time;
                    if stopped.is_some() {
                        *early = true;
                        s.log(
                            Fmi3Status::Ok,
                            "logEvents",
                            &format!(
                                "early return at t = {} (requested in the intermediateUpdate \
                                 callback), before the step's end {}",
                                s.time,
                                tc + h
                            ),
                        );
                    }
                    if s.logger.is_enabled("logSolver") {
                        let n = s.sim.steps_taken() - steps_before;
                        s.log(
                            Fmi3Status::Ok,
                            "logSolver",
                            &format!("step to t = {} in {n} sub-steps", s.time),
                        );
                    }
                    Ok(Fmi3Status::Ok)
                }
                Err(e) => {
                    s.last_successful_time = s.time;
                    Err(Fault3::Discard(format!(
                        "step from t = {tc} by {h} failed: {e}; state kept at t = {}",
                        s.time
                    )))
                }
            }
        });
        *last_successful_time = self.last_successful_time;
        status
    }

    /// A function of fmi3Functions.h that this FMU does not support (Model Exchange,
    /// Scheduled Execution, event mode, clocks, configuration mode, output derivatives,
    /// variable dependencies): fmi3Error with the reason logged.
    pub fn unsupported(&mut self, func: &'static str, why: &str) -> Fmi3Status {
        self.guarded(Func3::Unsupported(func), |_| {
            Err(Fault3::Rejected(format!(
                "not supported by this FMU: {why}"
            )))
        })
    }
}
