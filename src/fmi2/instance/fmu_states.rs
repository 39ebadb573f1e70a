//! FMU states: fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate and their serialization,
//! kept in the instance's [`StateStore`](crate::cosim::StateStore) by process-unique handles.

use super::{Fault, Func, Instance, Outcome, Phase};
use crate::fmi2::ffi::Fmi2Status;
use crate::fmi2::state::{self, Snapshot};

impl Instance {
    fn snapshot(&self) -> Vec<u8> {
        state::encode(
            &self.guid,
            &Snapshot {
                phase: match self.phase {
                    // a state taken in the error state restores to the last good phase
                    Phase::Error | Phase::Fatal => Phase::StepFailed.code(),
                    p => p.code(),
                },
                time: self.time,
                start_time: self.start_time,
                stop_time: self.stop_time,
                last_successful_time: self.last_successful_time,
                last_step_status: self.last_step as u8,
                inputs: self.inputs.clone(),
                parameters: self.params.clone(),
                built_parameters: self.built_params.clone(),
                outputs_stale: self.outputs_stale,
                simulation: self.sim.state_to_bytes(),
            },
        )
    }

    /// Checks everything of a decoded FMU state that this layer reads: the phase and step
    /// status codes, the numbers of inputs and parameters, finite times in order, finite
    /// inputs and parameters within their ranges. The simulation's own bytes are checked
    /// when they are restored. Returns the phase and the last step's status.
    fn check_snapshot(&self, s: &Snapshot) -> Outcome<(Phase, Fmi2Status)> {
        let bad = |m: String| Fault::Rejected(format!("invalid FMU state: {m}"));
        let phase =
            Phase::from_code(s.phase).ok_or_else(|| bad(format!("phase code {}", s.phase)))?;
        let last_step = match s.last_step_status {
            0 => Fmi2Status::Ok,
            1 => Fmi2Status::Warning,
            2 => Fmi2Status::Discard,
            c => return Err(bad(format!("step status code {c}"))),
        };
        let n_params = self.table.parameters.len();
        if s.inputs.len() != self.table.inputs
            || s.parameters.len() != n_params
            || s.built_parameters.len() != n_params
        {
            return Err(bad(format!(
                "{} inputs and {}/{} parameters, this FMU has {} and {n_params}",
                s.inputs.len(),
                s.parameters.len(),
                s.built_parameters.len(),
                self.table.inputs
            )));
        }
        let times = [s.start_time, s.time, s.last_successful_time];
        if !times.iter().all(|t| t.is_finite()) || s.stop_time.is_some_and(|t| !t.is_finite()) {
            return Err(bad(format!(
                "non-finite time (start {}, time {}, last successful {}, stop {:?})",
                s.start_time, s.time, s.last_successful_time, s.stop_time
            )));
        }
        if s.time < s.start_time || s.last_successful_time > s.time {
            return Err(bad(format!(
                "times out of order (start {}, time {}, last successful {})",
                s.start_time, s.time, s.last_successful_time
            )));
        }
        for (i, &v) in s.inputs.iter().enumerate() {
            self.table.variables[i].check_value(v).map_err(bad)?;
        }
        let first = self.table.inputs + self.table.outputs;
        for values in [&s.parameters, &s.built_parameters] {
            for (i, &v) in values.iter().enumerate() {
                let var = self
                    .table
                    .variables
                    .get(first + i)
                    .ok_or_else(|| bad(format!("parameter {i} has no variable")))?;
                var.check_value(v).map_err(bad)?;
            }
        }
        Ok((phase, last_step))
    }

    fn restore(&mut self, bytes: &[u8]) -> Outcome {
        let s = state::decode(&self.guid, bytes).map_err(Fault::Rejected)?;
        let (phase, last_step) = self.check_snapshot(&s)?;
        if !self
            .table
            .fixed_parameters_equal(&s.built_parameters, &self.built_params)
        {
            self.rebuild(&s.built_parameters).map_err(Fault::Failed)?;
        }
        let before = self.sim.state_to_bytes();
        let in_effect = self.built_params.clone();
        // the tunable parameters in effect when the state was taken, then its simulation
        // state (a static equilibrium of those parameters)
        let restored = self
            .apply_tunables(&s.built_parameters)
            .and_then(|()| self.sim.state_from_bytes(&s.simulation));
        if let Err(e) = restored {
            // keep the instance consistent whatever the simulation did
            let _ = self.apply_tunables(&in_effect);
            let _ = self.sim.state_from_bytes(&before);
            return Err(Fault::Rejected(format!(
                "the FMU state's simulation part is invalid: {e}"
            )));
        }
        self.inputs = s.inputs;
        self.apply_inputs();
        self.params = s.parameters;
        self.phase = phase;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.last_successful_time = s.last_successful_time;
        self.last_step = last_step;
        self.jacobian = None;
        self.outputs_stale = s.outputs_stale;
        Ok(())
    }

    /// fmi2GetFMUstate: saves the state into `*id` (a new handle if `*id` is 0, else
    /// overwrites that handle's state).
    pub fn get_fmu_state(&mut self, id: &mut u64) -> Fmi2Status {
        self.guarded(Func::FmuState("fmi2GetFMUstate"), |s| {
            let bytes = s.snapshot();
            s.states.save(id, bytes).map_err(Fault::Rejected)?;
            s.log(
                Fmi2Status::Ok,
                "logEvents",
                &format!("saved FMU state at t = {}", s.time),
            );
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2SetFMUstate.
    pub fn set_fmu_state(&mut self, id: u64) -> Fmi2Status {
        self.guarded(Func::FmuState("fmi2SetFMUstate"), |s| {
            let bytes = s.states.get(id).map_err(Fault::Rejected)?.to_vec();
            s.restore(&bytes)?;
            s.log(
                Fmi2Status::Ok,
                "logEvents",
                &format!("restored FMU state of t = {}", s.time),
            );
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2FreeFMUstate.
    pub fn free_fmu_state(&mut self, id: u64) -> Fmi2Status {
        self.guarded(Func::FmuState("fmi2FreeFMUstate"), |s| {
            s.states.free(id).map_err(Fault::Rejected)?;
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2SerializedFMUstateSize.
    pub fn serialized_size(&mut self, id: u64, size: &mut usize) -> Fmi2Status {
        self.guarded(Func::FmuState("fmi2SerializedFMUstateSize"), |s| {
            *size = s.states.get(id).map_err(Fault::Rejected)?.len();
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2SerializeFMUstate into `out`, which must have the serialized size.
    pub fn serialize(&mut self, id: u64, out: &mut [u8]) -> Fmi2Status {
        self.guarded(Func::FmuState("fmi2SerializeFMUstate"), |s| {
            s.states
                .serialize(id, out, "fmi2SerializedFMUstateSize")
                .map_err(Fault::Rejected)?;
            Ok(Fmi2Status::Ok)
        })
    }

    /// fmi2DeSerializeFMUstate: checks the bytes and stores them under a new handle `*id`.
    pub fn deserialize(&mut self, bytes: &[u8], id: &mut u64) -> Fmi2Status {
        self.guarded(Func::FmuState("fmi2DeSerializeFMUstate"), |s| {
            let snap = state::decode(&s.guid, bytes).map_err(Fault::Rejected)?;
            s.check_snapshot(&snap)?;
            s.sim.check_state_bytes(&snap.simulation).map_err(|e| {
                Fault::Rejected(format!("invalid FMU state: the simulation's part: {e}"))
            })?;
            *id = 0;
            s.states.save(id, bytes.to_vec()).map_err(Fault::Rejected)?;
            Ok(Fmi2Status::Ok)
        })
    }
}
