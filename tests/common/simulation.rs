//! Driving a [`Simulation`] by variable names: built from a model file's text, inputs set
//! and outputs read by their FMU names.

use beamfmu::model::{self, Model};
use beamfmu::simulation::Simulation;
use std::path::Path;

/// The simulation of a model file's text (relative paths from the working directory).
pub fn simulation(text: &str) -> Simulation {
    let model: Model = model::parse(text, "test.toml", Path::new(".")).unwrap();
    Simulation::from_model(&model).unwrap()
}

/// The position of `name` in `names`.
pub fn index(names: &[String], name: &str) -> usize {
    names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no variable {name} in {names:?}"))
}

/// Output `name` at the current time.
pub fn output(sim: &Simulation, name: &str) -> f64 {
    sim.outputs()[index(&sim.output_names(), name)]
}

/// Sets input `name`.
pub fn set(sim: &mut Simulation, name: &str, value: f64) {
    let i = index(&sim.input_names(), name);
    sim.set_input(i, value);
}
