//! FMU states: what [`Instance`](super::Instance) saves for `fmi2GetFMUstate`, and its
//! versioned binary form for `fmi2SerializeFMUstate`, written through the one codec of
//! [`crate::codec`] (integers `u64`, reals their bits, lists their `u64` length first).
//!
//! Layout (little endian):
//! ```text
//! magic     8 bytes  "BEAMFMU\0"
//! version   u64      FORMAT_VERSION (the only version mark of the whole blob)
//! guid      u64 length + UTF-8 bytes (the FMU's GUID; a state fits only its own FMU)
//! phase u8, time f64, start_time f64, stop flag u8 + stop_time f64,
//! last_successful_time f64, last_step_status u8,
//! inputs (u64 n + n f64), parameters (u64 n + n f64),
//! built parameters (u64 n + n f64), outputs-stale flag u8,
//! simulation state (u64 n + n bytes: the model's fields, e.g. the beam's with its
//!                   integrator snapshot, through the same codec, no marks of their own)
//! checksum  u64      FNV-1a of everything before it
//! ```
//! Decoding checks every length against the bytes left before reading (checked
//! arithmetic), and every flag byte is 0 or 1, so garbage or a truncated blob gives an
//! error, never a crash or a huge allocation. What the values mean (phase and status codes,
//! the numbers of inputs and parameters, finite times in order, values in range) is checked
//! by the instance at fmi2DeSerializeFMUstate, before the blob gets a handle; the
//! simulation's own bytes when they are restored.

use crate::codec::{Reader, Writer};
use crate::variables::fnv1a64;

/// Magic bytes at the start of a serialized state.
pub const MAGIC: &[u8; 8] = b"BEAMFMU\0";
/// Version of the format of the whole blob (the FMU state, the simulation's and the
/// integrator's parts); bump it when any layout changes.
///
/// 2: the simulation state carries the integrator's cached Jacobian (its reuse across
/// communication steps stays bit-identical after a restore).
/// 3: the fixed-step time grid; the point where that Jacobian was evaluated instead of the
/// matrices (`O(dofs)` bytes; a restore evaluates it again, bit for bit).
/// 4: one codec for every part (integers as `u64`, no version marks inside).
/// 5: the integrator's last stage increments in the system's flattened coordinates (a
/// beam's rotation increments as rotation vectors), the Newton starting values' source.
pub const FORMAT_VERSION: u64 = 5;
const CHECKSUM_SEED: u64 = 0xcbf2_9ce4_8422_2325;

/// Everything an instance needs to continue from a point.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Phase code ([`super::instance::Phase::code`]).
    pub phase: u8,
    /// Current communication time.
    pub time: f64,
    /// startTime of fmi2SetupExperiment.
    pub start_time: f64,
    /// stopTime, if defined.
    pub stop_time: Option<f64>,
    /// fmi2LastSuccessfulTime.
    pub last_successful_time: f64,
    /// Status code of the last fmi2DoStep.
    pub last_step_status: u8,
    /// Input values.
    pub inputs: Vec<f64>,
    /// Parameter values (possibly set but not yet applied).
    pub parameters: Vec<f64>,
    /// Parameter values the simulation was built with.
    pub built_parameters: Vec<f64>,
    /// Inputs changed since the outputs were computed.
    pub outputs_stale: bool,
    /// The simulation's own state bytes.
    pub simulation: Vec<u8>,
}

/// The serialized form of `s` for the FMU with GUID `guid`.
pub fn encode(guid: &str, s: &Snapshot) -> Vec<u8> {
    let mut w = Writer::new();
    w.raw(MAGIC);
    w.u64(FORMAT_VERSION);
    w.byte_list(guid.as_bytes());
    w.u8(s.phase);
    w.f64(s.time);
    w.f64(s.start_time);
    w.flag(s.stop_time.is_some());
    w.f64(s.stop_time.unwrap_or(0.0));
    w.f64(s.last_successful_time);
    w.u8(s.last_step_status);
    for list in [&s.inputs, &s.parameters, &s.built_parameters] {
        w.f64_list(list);
    }
    w.flag(s.outputs_stale);
    w.byte_list(&s.simulation);
    let checksum = fnv1a64(w.bytes(), CHECKSUM_SEED);
    w.u64(checksum);
    w.finish()
}

/// Reads a serialized state, checking magic, version, checksum, the GUID and every length.
pub fn decode(guid: &str, bytes: &[u8]) -> Result<Snapshot, String> {
    if bytes.len() < MAGIC.len() + 8 + 8 + 8 {
        return Err(format!(
            "serialized FMU state too short ({} bytes)",
            bytes.len()
        ));
    }
    let (content, tail) = bytes.split_at(bytes.len() - 8);
    let mut r = Reader::new(content);
    let truncated = |e: crate::codec::CodecError| format!("serialized FMU state is {e}");
    if r.raw(MAGIC.len()).map_err(truncated)? != MAGIC {
        return Err("not a serialized beamfmu FMU state (bad magic bytes)".into());
    }
    let version = r.u64().map_err(truncated)?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "serialized FMU state has format version {version}; this FMU reads version \
             {FORMAT_VERSION}"
        ));
    }
    let stored = u64::from_le_bytes(tail.try_into().map_err(|_| "truncated checksum")?);
    if fnv1a64(content, CHECKSUM_SEED) != stored {
        return Err("serialized FMU state is corrupted (checksum mismatch)".into());
    }
    let g = r.byte_list().map_err(truncated)?;
    if g != guid.as_bytes() {
        return Err(format!(
            "serialized FMU state belongs to another FMU (GUID {}, this one is {guid})",
            String::from_utf8_lossy(g)
        ));
    }
    let body = (|| {
        let phase = r.u8()?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let has_stop = r.flag()?;
        let stop = r.f64()?;
        let last_successful_time = r.f64()?;
        let last_step_status = r.u8()?;
        let inputs = r.f64_list()?;
        let parameters = r.f64_list()?;
        let built_parameters = r.f64_list()?;
        let outputs_stale = r.flag()?;
        let simulation = r.byte_list()?.to_vec();
        r.finish()?;
        Ok(Snapshot {
            phase,
            time,
            start_time,
            stop_time: has_stop.then_some(stop),
            last_successful_time,
            last_step_status,
            inputs,
            parameters,
            built_parameters,
            outputs_stale,
            simulation,
        })
    })();
    body.map_err(|e: crate::codec::CodecError| format!("serialized FMU state: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Snapshot {
        Snapshot {
            phase: 3,
            time: 0.25,
            start_time: 0.0,
            stop_time: Some(1.0),
            last_successful_time: 0.25,
            last_step_status: 0,
            inputs: vec![1.0, -2.0],
            parameters: vec![3.0],
            built_parameters: vec![3.0],
            outputs_stale: true,
            simulation: vec![9, 8, 7],
        }
    }

    #[test]
    fn round_trip() {
        let b = encode("{g}", &sample());
        assert_eq!(decode("{g}", &b).unwrap(), sample());
    }

    #[test]
    fn every_truncation_and_bit_flip_is_rejected() {
        let b = encode("{g}", &sample());
        for n in 0..b.len() {
            assert!(decode("{g}", &b[..n]).is_err(), "truncated to {n}");
        }
        for i in 0..b.len() {
            let mut c = b.clone();
            c[i] ^= 0x10;
            assert!(decode("{g}", &c).is_err(), "flipped byte {i}");
        }
        assert!(decode("{other}", &b).is_err());
    }
}
