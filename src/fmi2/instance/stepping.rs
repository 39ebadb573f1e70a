//! Communication steps: fmi2DoStep, fmi2CancelStep and the fmi2Get*Status functions.

use super::{Fault, Func, Instance, Phase, MAX_SUB_STEPS};
use crate::fmi2::ffi::Fmi2Status;

impl Instance {
    /// fmi2DoStep: from `tc` (the current time) to `tc + h`, inputs held.
    ///
    /// FMI 2.0.2 §4.2.2: `communicationStepSize` must be > 0; a step that cannot advance
    /// the time (h not finite, or `tc + h == tc` in floating point, e.g. t = 1e16 and
    /// h = 1e-4) is an illegal argument: fmi2Error, instance unchanged.
    pub fn do_step(&mut self, tc: f64, h: f64) -> Fmi2Status {
        self.guarded(Func::DoStep, |s| {
            s.log_call(|| {
                format!("fmi2DoStep(currentCommunicationPoint={tc}, communicationStepSize={h})")
            });
            if !(h > 0.0 && h.is_finite()) {
                return Err(Fault::Rejected(format!(
                    "communicationStepSize must be > 0 and finite, got {h}"
                )));
            }
            if h / s.sim.dt() > MAX_SUB_STEPS {
                return Err(Fault::Rejected(format!(
                    "communicationStepSize {h} is more than 2^53 internal steps of dt = {}: \
                     the sub-steps cannot even be counted",
                    s.sim.dt()
                )));
            }
            if tc + h == tc {
                return Err(Fault::Rejected(format!(
                    "communicationStepSize {h} is below the resolution of the time \
                     {tc}: currentCommunicationPoint + communicationStepSize equals \
                     currentCommunicationPoint in floating point, so time would not advance"
                )));
            }
            let eps = 1e-9 * s.time.abs().max(1.0);
            if (tc - s.time).abs().is_nan() || (tc - s.time).abs() > eps {
                return Err(Fault::Rejected(format!(
                    "currentCommunicationPoint {tc} is not the FMU's time {}",
                    s.time
                )));
            }
            if let Some(stop) = s.stop_time {
                if tc + h > stop + 1e-9 * stop.abs().max(1.0) {
                    return Err(Fault::Rejected(format!(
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
                Fault::Rejected(format!("a tunable parameter cannot be applied: {e}"))
            })?;
            let clock = std::time::Instant::now();
            let steps_before = s.sim.steps_taken();
            match s.sim.advance(h) {
                Ok(()) => {
                    s.outputs_stale = false;
                    s.time = tc + h;
                    s.last_successful_time = s.time;
                    s.last_step = Fmi2Status::Ok;
                    if s.logger.is_enabled("logSolver") {
                        let n = s.sim.steps_taken() - steps_before;
                        s.log(
                            Fmi2Status::Ok,
                            "logSolver",
                            &format!(
                                "step to t = {} in {n} sub-steps, {:.3} ms",
                                s.time,
                                clock.elapsed().as_secs_f64() * 1e3
                            ),
                        );
                    }
                    Ok(Fmi2Status::Ok)
                }
                Err(e) => {
                    s.phase = Phase::StepFailed;
                    s.last_step = Fmi2Status::Discard;
                    s.last_successful_time = s.time;
                    Err(Fault::Discard(format!(
                        "step from t = {tc} by {h} failed: {e}; state kept at t = {}",
                        s.time
                    )))
                }
            }
        })
    }

    /// fmi2CancelStep: steps are synchronous, so there is never one to cancel.
    pub fn cancel_step(&mut self) -> Fmi2Status {
        self.guarded(Func::CancelStep, |_| {
            Err(Fault::Rejected("no asynchronous step to cancel".into()))
        })
    }

    /// fmi2SetRealInputDerivatives / fmi2GetRealOutputDerivatives: not supported
    /// (canInterpolateInputs = false, maxOutputDerivativeOrder = 0).
    pub fn unsupported(&mut self, func: Func) -> Fmi2Status {
        self.guarded(func, |_| {
            Err(Fault::Rejected(
                "not supported by this FMU (canInterpolateInputs = false, \
                 maxOutputDerivativeOrder = 0)"
                    .into(),
            ))
        })
    }

    /// fmi2GetStatus(fmi2DoStepStatus): the status of the last fmi2DoStep.
    pub fn do_step_status(&mut self, value: &mut Fmi2Status) -> Fmi2Status {
        self.guarded(Func::GetStatus("fmi2GetStatus"), |s| {
            *value = s.last_step;
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&mut self, value: &mut f64) -> Fmi2Status {
        self.guarded(Func::GetStatus("fmi2GetRealStatus"), |s| {
            *value = s.last_successful_time;
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): the FMU never asks to end the simulation.
    pub fn terminated_status(&mut self, value: &mut bool) -> Fmi2Status {
        self.guarded(Func::GetStatus("fmi2GetBooleanStatus"), |_| {
            *value = false;
            Ok(Fmi2Status::Ok)
        })
    }

    /// A status query for a kind that carries no information here: fmi2Discard.
    pub fn status_not_available(&mut self, func: &'static str, what: &str) -> Fmi2Status {
        self.guarded(Func::GetStatus(func), |_| {
            Err(Fault::Discard(format!("{what} is not available")))
        })
    }
}
