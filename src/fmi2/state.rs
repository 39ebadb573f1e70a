//! FMU states: what [`Instance`](super::Instance) saves for `fmi2GetFMUstate`, and its
//! versioned binary form for `fmi2SerializeFMUstate`.
//!
//! Layout (little endian):
//! ```text
//! magic     8 bytes  "BEAMFMU\0"
//! version   u32      FORMAT_VERSION
//! guid      u32 length + UTF-8 bytes (the FMU's GUID; a state fits only its own FMU)
//! body      u64 length + body bytes
//! checksum  u64      FNV-1a of everything before it
//! body:     phase u8, time f64, start_time f64, stop flag u8 + stop_time f64,
//!           last_successful_time f64, last_step_status u8,
//!           inputs (u32 n + n f64), parameters (u32 n + n f64),
//!           built parameters (u32 n + n f64), outputs-stale flag u8,
//!           simulation state (u64 n + n bytes)
//! ```
//! Decoding checks every length against the bytes left before reading (checked
//! arithmetic), and every flag byte is 0 or 1, so garbage or a truncated blob gives an
//! error, never a crash or a huge allocation. What the values mean (phase and status codes,
//! the numbers of inputs and parameters, finite times in order, values in range) is checked
//! by the instance at fmi2DeSerializeFMUstate, before the blob gets a handle; the
//! simulation's own bytes when they are restored.

use crate::variables::fnv1a64;

/// Magic bytes at the start of a serialized state.
pub const MAGIC: &[u8; 8] = b"BEAMFMU\0";
/// Version of the format; bump it when the layout changes.
///
/// 2: the simulation state carries the integrator's cached Jacobian (its reuse across
/// communication steps stays bit-identical after a restore).
/// 3: the fixed-step time grid; the point where that Jacobian was evaluated instead of the
/// matrices (`O(dofs)` bytes; a restore evaluates it again, bit for bit).
pub const FORMAT_VERSION: u32 = 3;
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
    let mut body = Vec::new();
    body.push(s.phase);
    body.extend(s.time.to_le_bytes());
    body.extend(s.start_time.to_le_bytes());
    body.push(u8::from(s.stop_time.is_some()));
    body.extend(s.stop_time.unwrap_or(0.0).to_le_bytes());
    body.extend(s.last_successful_time.to_le_bytes());
    body.push(s.last_step_status);
    for list in [&s.inputs, &s.parameters, &s.built_parameters] {
        body.extend((list.len() as u32).to_le_bytes());
        for v in list.iter() {
            body.extend(v.to_le_bytes());
        }
    }
    body.push(u8::from(s.outputs_stale));
    body.extend((s.simulation.len() as u64).to_le_bytes());
    body.extend(&s.simulation);

    let mut out = Vec::with_capacity(body.len() + guid.len() + 40);
    out.extend(MAGIC);
    out.extend(FORMAT_VERSION.to_le_bytes());
    out.extend((guid.len() as u32).to_le_bytes());
    out.extend(guid.as_bytes());
    out.extend((body.len() as u64).to_le_bytes());
    out.extend(body);
    let checksum = fnv1a64(&out, CHECKSUM_SEED);
    out.extend(checksum.to_le_bytes());
    out
}

/// Reads a serialized state, checking magic, version, checksum, the GUID and every length.
pub fn decode(guid: &str, bytes: &[u8]) -> Result<Snapshot, String> {
    if bytes.len() < MAGIC.len() + 4 + 4 + 8 + 8 {
        return Err(format!(
            "serialized FMU state too short ({} bytes)",
            bytes.len()
        ));
    }
    let (content, tail) = bytes.split_at(bytes.len() - 8);
    if &content[..8] != MAGIC {
        return Err("not a serialized beamfmu FMU state (bad magic bytes)".into());
    }
    let mut r = Reader {
        bytes: content,
        at: 8,
    };
    let version = r.u32()?;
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
    let n = r.u32()? as usize;
    let g = r.take(n)?;
    if g != guid.as_bytes() {
        return Err(format!(
            "serialized FMU state belongs to another FMU (GUID {}, this one is {guid})",
            String::from_utf8_lossy(g)
        ));
    }
    let body_len = r.u64()?;
    if body_len != (content.len() - r.at) as u64 {
        return Err("serialized FMU state has a wrong body length".into());
    }
    let phase = r.u8()?;
    let time = r.f64()?;
    let start_time = r.f64()?;
    let has_stop = r.flag()?;
    let stop = r.f64()?;
    let last_successful_time = r.f64()?;
    let last_step_status = r.u8()?;
    let inputs = r.f64s()?;
    let parameters = r.f64s()?;
    let built_parameters = r.f64s()?;
    let outputs_stale = r.flag()?;
    let n = r.u64()?;
    let simulation = r.take(usize::try_from(n).map_err(|_| "length overflow")?)?;
    if r.at != content.len() {
        return Err("serialized FMU state has trailing bytes".into());
    }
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
        simulation: simulation.to_vec(),
    })
}

/// Bounds-checked little-endian reads.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| "serialized FMU state is truncated".to_string())?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    /// A boolean byte: 0 or 1, anything else is corruption.
    fn flag(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("serialized FMU state has an invalid flag byte {b}")),
        }
    }
    fn u32(&mut self) -> Result<u32, String> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self) -> Result<u64, String> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(a))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn f64s(&mut self) -> Result<Vec<f64>, String> {
        let n = self.u32()? as usize;
        if n > (self.bytes.len() - self.at) / 8 {
            return Err("serialized FMU state is truncated".into());
        }
        (0..n).map(|_| self.f64()).collect()
    }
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
