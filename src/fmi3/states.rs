//! FMU states of an FMI 3.0 instance (FMI 3.0 §2.2.7): fmi3GetFMUState, fmi3SetFMUState,
//! fmi3FreeFMUState and the serialization functions, in the versioned, checksummed format
//! of the 2.0 layer ([`crate::fmi2::state`]) with this layer's phase codes
//! ([`Phase3::code`]). The GUID written into a state is the token with `/fmi3` appended, so
//! a 2.0 FMU's state (other phase codes) is refused, not misread.

use super::ffi::Fmi3Status;
use super::instance::{Fault3, Func3, Instance3, Outcome3, Phase3};
use crate::fmi2::state::{self, Snapshot};

impl Instance3 {
    fn state_guid(&self) -> String {
        format!("{}/fmi3", self.token)
    }

    fn snapshot(&self) -> Vec<u8> {
        state::encode(
            &self.state_guid(),
            &Snapshot {
                phase: match self.phase {
                    Phase3::Error | Phase3::Fatal => Phase3::StepMode.code(),
                    p => p.code(),
                },
                time: self.time,
                start_time: self.start_time,
                stop_time: self.stop_time,
                last_successful_time: self.last_successful_time,
                last_step_status: 0,
                inputs: self.inputs.clone(),
                parameters: self.params.clone(),
                built_parameters: self.built_params.clone(),
                outputs_stale: self.outputs_stale,
                simulation: self.sim.state_to_bytes(),
            },
        )
    }

    /// What a decoded state means, checked against this FMU: phase, counts, times, values.
    fn check_snapshot(&self, s: &Snapshot) -> Outcome3<Phase3> {
        let bad = |m: String| Fault3::Rejected(format!("invalid FMU state: {m}"));
        let phase =
            Phase3::from_code(s.phase).ok_or_else(|| bad(format!("phase code {}", s.phase)))?;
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
            return Err(bad("a time is not finite".into()));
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
        Ok(phase)
    }

    fn restore(&mut self, bytes: &[u8]) -> Outcome3 {
        let s = state::decode(&self.state_guid(), bytes).map_err(Fault3::Rejected)?;
        let phase = self.check_snapshot(&s)?;
        if !self
            .table
            .fixed_parameters_equal(&s.built_parameters, &self.built_params)
        {
            self.rebuild(&s.built_parameters).map_err(Fault3::Failed)?;
        }
        let before = self.sim.state_to_bytes();
        let in_effect = self.built_params.clone();
        let restored = self
            .apply_tunables(&s.built_parameters)
            .and_then(|()| self.sim.state_from_bytes(&s.simulation));
        if let Err(e) = restored {
            // put back what was in effect: the call changes nothing
            let _ = self.apply_tunables(&in_effect);
            let _ = self.sim.state_from_bytes(&before);
            return Err(Fault3::Rejected(format!(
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
        self.jacobian = None;
        self.outputs_stale = s.outputs_stale;
        Ok(())
    }

    /// fmi3GetFMUState: `*id` 0 makes a new state, else that state is overwritten.
    pub fn get_fmu_state(&mut self, id: &mut u64) -> Fmi3Status {
        self.guarded(Func3::FmuState("fmi3GetFMUState"), |s| {
            let bytes = s.snapshot();
            s.states.save(id, bytes).map_err(Fault3::Rejected)?;
            s.log(
                Fmi3Status::Ok,
                "logEvents",
                &format!("saved FMU state at t = {}", s.time),
            );
            Ok(Fmi3Status::Ok)
        })
    }

    /// fmi3SetFMUState.
    pub fn set_fmu_state(&mut self, id: u64) -> Fmi3Status {
        self.guarded(Func3::FmuState("fmi3SetFMUState"), |s| {
            let bytes = s.states.get(id).map_err(Fault3::Rejected)?.to_vec();
            s.restore(&bytes)?;
            s.log(
                Fmi3Status::Ok,
                "logEvents",
                &format!("restored FMU state of t = {}", s.time),
            );
            Ok(Fmi3Status::Ok)
        })
    }

    /// fmi3FreeFMUState.
    pub fn free_fmu_state(&mut self, id: u64) -> Fmi3Status {
        self.guarded(Func3::FmuState("fmi3FreeFMUState"), |s| {
            s.states.free(id).map_err(Fault3::Rejected)?;
            Ok(Fmi3Status::Ok)
        })
    }

    /// fmi3SerializedFMUStateSize.
    pub fn serialized_size(&mut self, id: u64, size: &mut usize) -> Fmi3Status {
        self.guarded(Func3::FmuState("fmi3SerializedFMUStateSize"), |s| {
            *size = s.states.get(id).map_err(Fault3::Rejected)?.len();
            Ok(Fmi3Status::Ok)
        })
    }

    /// fmi3SerializeFMUState: `out` must have the size fmi3SerializedFMUStateSize gave.
    pub fn serialize(&mut self, id: u64, out: &mut [u8]) -> Fmi3Status {
        self.guarded(Func3::FmuState("fmi3SerializeFMUState"), |s| {
            s.states
                .serialize(id, out, "fmi3SerializedFMUStateSize")
                .map_err(Fault3::Rejected)?;
            Ok(Fmi3Status::Ok)
        })
    }

    /// fmi3DeserializeFMUState: checks the bytes (format, version, checksum, token, values,
    /// the simulation's part) and makes a new state of them.
    pub fn deserialize(&mut self, bytes: &[u8], id: &mut u64) -> Fmi3Status {
        self.guarded(Func3::FmuState("fmi3DeserializeFMUState"), |s| {
            let snap = state::decode(&s.state_guid(), bytes).map_err(Fault3::Rejected)?;
            s.check_snapshot(&snap)?;
            s.sim.check_state_bytes(&snap.simulation).map_err(|e| {
                Fault3::Rejected(format!("invalid FMU state: the simulation's part: {e}"))
            })?;
            *id = 0;
            s.states
                .save(id, bytes.to_vec())
                .map_err(Fault3::Rejected)?;
            Ok(Fmi3Status::Ok)
        })
    }
}
