//! The stepping API on a static model: equilibrium per step, rollback, serialization.

use beamfmu::model;
use beamfmu::simulation::Simulation;
use std::f64::consts::PI;
use std::path::Path;

fn rollup() -> Simulation {
    let m = model::load(Path::new("tests/models/rollup.toml")).expect("model");
    Simulation::from_model(&m).expect("simulation")
}

fn col(sim: &Simulation, name: &str) -> f64 {
    let i = sim
        .output_names()
        .iter()
        .position(|n| n == name)
        .expect(name);
    sim.outputs()[i]
}

#[test]
fn static_steps_follow_the_inputs() {
    // tip moment M = λ 2π EI/L raised in steps of λ = 0.125 (one step would turn the tip by
    // 2π at once): the tip ends at the root with a continuous rotation vector of 2π
    let mut sim = rollup();
    let names = sim.input_names();
    assert_eq!(&names[..3], ["tip.F[1]", "tip.F[2]", "tip.F[3]"]);
    let m3 = names.iter().position(|n| n == "tip.M[3]").expect("input");
    let full = sim.inputs()[m3];
    for k in 1..=8 {
        sim.set_input(m3, full * k as f64 / 8.0);
        sim.advance(0.1).expect("step");
    }
    assert!((sim.time() - 0.8).abs() < 1e-12);
    assert!((col(&sim, "tip.u[1]") + 10.0).abs() < 1e-5);
    assert!((col(&sim, "tip.theta[3]") - 2.0 * PI).abs() < 1e-6);
    // back to λ = 0.75 (the inputs may go down as well): tip on the circle of radius
    // L/(2πλ) at the angle 2πλ, rotation vector 1.5π (continuous, not −π/2)
    sim.set_input(m3, full * 0.75);
    sim.advance(0.1).expect("back to λ = 0.75");
    let r = 10.0 / (1.5 * PI);
    assert!((col(&sim, "tip.x[1]") - r * (1.5 * PI).sin()).abs() < 1e-5);
    assert!((col(&sim, "tip.x[2]") - r * (1.0 - (1.5 * PI).cos())).abs() < 1e-5);
    assert!((col(&sim, "tip.theta[3]") - 1.5 * PI).abs() < 1e-6);
}

#[test]
fn rollback_and_serialization_reproduce_bit_for_bit() {
    let mut sim = rollup();
    let m3 = sim
        .input_names()
        .iter()
        .position(|n| n == "tip.M[3]")
        .expect("input");
    let full = sim.inputs()[m3];
    sim.set_input(m3, 0.3 * full);
    sim.advance(0.1).expect("step");
    let saved = sim.snapshot();
    let bytes = sim.state_to_bytes();
    sim.set_input(m3, 0.45 * full);
    sim.advance(0.1).expect("step");
    let first = sim.outputs().to_vec();
    sim.restore(&saved);
    sim.set_input(m3, 0.45 * full);
    sim.advance(0.1).expect("step");
    assert_eq!(sim.outputs(), &first[..]);
    let mut other = rollup();
    other.state_from_bytes(&bytes).expect("restore");
    other.set_input(m3, 0.45 * full);
    other.advance(0.1).expect("step");
    assert_eq!(other.outputs(), &first[..]);
    assert!((other.time() - sim.time()).abs() == 0.0);
    // garbage and truncated blobs are refused, the state untouched
    assert!(other.state_from_bytes(b"nonsense").is_err());
    assert!(other.state_from_bytes(&bytes[..bytes.len() - 8]).is_err());
    assert_eq!(other.outputs(), &first[..]);
}

#[test]
fn a_nan_input_is_refused_and_the_state_kept() {
    let mut sim = rollup();
    let before = sim.outputs().to_vec();
    sim.set_input(0, f64::NAN);
    let err = sim.advance(0.1).expect_err("NaN input");
    assert!(err.to_string().contains("tip.F[1]"), "{err}");
    assert_eq!(sim.outputs(), &before[..]);
    assert_eq!(sim.time(), 0.0);
}
