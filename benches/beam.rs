//! Beam dynamics timings (issue 4): the paper's example 1 over 20 ms (dt = 1e-5, 2000 Radau
//! IIA steps, communication step 0.1 ms) and µs per step of a cantilever as the number of
//! cubic elements grows. Run: `cargo bench --bench beam`.

use beamfmu::model;
use beamfmu::simulation::Simulation;
use std::path::Path;
use std::time::Instant;

fn cantilever(elements: usize) -> String {
    format!(
        r#"
[model]
name = "Bench"
[[section]]
name = "s"
stiffness = [[1e8, 0, 0, 0, 0, 0], [0, 4e7, 0, 0, 0, 0], [0, 0, 4e7, 0, 0, 0],
             [0, 0, 0, 3e3, 0, 0], [0, 0, 0, 0, 4e4, 0], [0, 0, 0, 0, 0, 7e3]]
mass = [[10, 0, 0, 0, 0, 0], [0, 10, 0, 0, 0, 0], [0, 0, 10, 0, 0, 0],
        [0, 0, 0, 3e-3, 0, 0], [0, 0, 0, 0, 2e-3, 0], [0, 0, 0, 0, 0, 1e-3]]
[beam]
points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
elements = {elements}
section = "s"
x2 = [0.0, 1.0, 0.0]
[[support]]
at = "root"
fix = "clamp"
[[load]]
name = "tip"
at = "tip"
force = [0.0, 0.0, 1.0e3]
[[sensor]]
name = "tip"
at = "tip"
[solver]
dt = 1.0e-5
"#
    )
}

fn main() {
    let m = model::load(Path::new("fmu/LayeredCantilever/model.toml")).expect("model");
    let mut sim = Simulation::from_model(&m).expect("simulation");
    let t = Instant::now();
    for _ in 0..200 {
        sim.advance(1e-4).expect("step");
    }
    println!(
        "example 1, 20 ms (2000 steps of 1e-5, 5 cubic elements): {:.3} s wall",
        t.elapsed().as_secs_f64()
    );
    println!("{:>9} {:>8} {:>12}", "elements", "dofs", "µs/step");
    for elements in [10, 100, 1000] {
        let m = model::parse(&cantilever(elements), "bench.toml", Path::new(".")).expect("model");
        let mut sim = Simulation::from_model(&m).expect("simulation");
        let steps = if elements >= 1000 { 20 } else { 200 };
        let t = Instant::now();
        // communication step of 10 internal steps, as an FMU master would call it
        for _ in 0..steps / 10 {
            sim.advance(1e-4).expect("step");
        }
        let us = 1e6 * t.elapsed().as_secs_f64() / steps as f64;
        println!("{:>9} {:>8} {:>12.1}", elements, 6 * 3 * elements, us);
    }
}
