//! The saved FMU states of an instance, version-free: serialized states (bytes) under
//! handles unique in the process. Handles are never reused, so a freed or another
//! instance's handle is found in no store but its own and is refused, never misread (FMI
//! 2.0.2 §2.1.8, FMI 3.0 §2.2.7: an FMU state is an opaque pointer only the FMU that made it
//! can interpret). Each FMI layer wraps these calls with its own state machine and status.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};

/// The next FMU state handle of the process.
static NEXT_STATE_HANDLE: AtomicU64 = AtomicU64::new(1);

/// An instance's FMU states by handle.
#[derive(Debug, Default)]
pub struct StateStore {
    states: HashMap<u64, Vec<u8>>,
}

impl StateStore {
    /// The state of handle `id`, if it is one of this store's.
    pub fn get(&self, id: u64) -> Result<&[u8], String> {
        self.states
            .get(&id)
            .map(Vec::as_slice)
            .ok_or_else(|| format!("FMU state {id:#x} is not one of this instance's"))
    }

    /// Saves `bytes` under `*id`: a new handle if `*id` is 0, else that handle's state is
    /// overwritten (it must be this store's).
    pub fn save(&mut self, id: &mut u64, bytes: Vec<u8>) -> Result<(), String> {
        if *id != 0 {
            self.get(*id)?;
        }
        if *id == 0 {
            *id = NEXT_STATE_HANDLE.fetch_add(1, Ordering::Relaxed);
        }
        self.states.insert(*id, bytes);
        Ok(())
    }

    /// Frees the state of handle `id`.
    pub fn free(&mut self, id: u64) -> Result<(), String> {
        self.get(id)?;
        self.states.remove(&id);
        Ok(())
    }

    /// Copies the state of handle `id` into `out`, which must have its size (`size_call`:
    /// the function that gives it, named in the error).
    pub fn serialize(&self, id: u64, out: &mut [u8], size_call: &str) -> Result<(), String> {
        let bytes = self.get(id)?;
        if out.len() != bytes.len() {
            return Err(format!(
                "buffer of {} bytes given; the state needs {} ({size_call})",
                out.len(),
                bytes.len()
            ));
        }
        out.copy_from_slice(bytes);
        Ok(())
    }
}
