//! Running the `beamfmu` command line from the tests.

use std::process::{Command, Output};

/// Runs the `beamfmu` binary of this build with `args` and returns what it did.
pub fn beamfmu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_beamfmu"))
        .args(args)
        .output()
        .expect("the beamfmu binary runs")
}
