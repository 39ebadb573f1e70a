//! Beam dynamics against analytic frequencies and the paper's example 1 (issue 4).

use beamfmu::beam::build::build;
use beamfmu::beam::modes::natural_frequencies;
use beamfmu::model;
use beamfmu::simulation::Simulation;
use std::f64::consts::PI;
use std::path::Path;

/// A steel cantilever of square section h × h, length L, `n` cubic elements, its section from
/// the section solver (8 × 8 Q8).
fn steel_cantilever(l: f64, h: f64, n: usize) -> String {
    format!(
        r#"
[model]
name = "Steel"
[[material]]
name = "steel"
E = 2.1e11
nu = 0.3
rho = 7850.0
[[section]]
name = "sq"
element = "Q8"
rectangle = {{ width = {h}, height = {h}, nx = 8, ny = 8, material = "steel" }}
[beam]
points = [[0.0, 0.0, 0.0], [{l}, 0.0, 0.0]]
elements = {n}
order = 3
section = "sq"
x2 = [0.0, 1.0, 0.0]
[[support]]
at = "root"
fix = "clamp"
[[sensor]]
name = "tip"
at = "tip"
[solver]
dt = 1.0e-4
"#
    )
}

fn frequencies(text: &str) -> Vec<f64> {
    let m = model::parse(text, "test.toml", Path::new(".")).expect("model");
    let beam = build(&m).expect("beam");
    natural_frequencies(&beam.model).expect("modes")
}

#[test]
fn cantilever_bending_frequencies_match_euler_bernoulli() {
    // f_k = β_k² √(EI/(ρA L⁴)) / 2π with β_k L = 1.875104, 4.694091, 7.854757 (Euler–
    // Bernoulli); eigen-solve of the linearized model (K φ = ω² M φ). Slender: L/h = 100,
    // within 0.5 %. A square section has each bending frequency twice (both planes).
    let (l, h) = (1.0, 0.01);
    let f = frequencies(&steel_cantilever(l, h, 10));
    let (e, rho) = (2.1e11, 7850.0);
    let base = ((e * h.powi(4) / 12.0) / (rho * h * h * l.powi(4))).sqrt() / (2.0 * PI);
    let bending: Vec<f64> = [1.875104f64, 4.694091, 7.854757]
        .iter()
        .map(|b| b * b * base)
        .collect();
    for (k, fb) in bending.iter().enumerate() {
        for pair in [2 * k, 2 * k + 1] {
            assert!(
                (f[pair] / fb - 1.0).abs() < 5e-3,
                "mode {pair}: {} vs {fb}",
                f[pair]
            );
        }
    }
    // stubby, L/h = 5: shear deformation and rotary inertia (Timoshenko) lower the first
    // bending pair by a few per cent (measured 3.0 %); the next modes of a stubby beam are
    // torsional, so only the first pair is compared
    let stubby = frequencies(&steel_cantilever(0.05, 0.01, 10));
    let base = ((e * h.powi(4) / 12.0) / (rho * h * h * 0.05f64.powi(4))).sqrt() / (2.0 * PI);
    let ratio = stubby[0] / (1.875104f64.powi(2) * base);
    assert!(ratio > 0.95 && ratio < 0.99, "first-mode ratio {ratio}");
    assert!((stubby[1] / stubby[0] - 1.0).abs() < 1e-6);
}

/// u3 of the tip every 0.1 ms over 20 ms of the shipped example 1, with `dt` and `elements`.
fn example1(dt: f64, elements: usize) -> Vec<f64> {
    let mut m = model::load(Path::new("fmu/LayeredCantilever/model.toml")).expect("model");
    m.solver.dt = Some(dt);
    if let Some(b) = m.beam.as_mut() {
        b.elements = elements;
    }
    let mut sim = Simulation::from_model(&m).expect("simulation");
    let u3 = sim
        .output_names()
        .iter()
        .position(|n| n == "tip.u[3]")
        .expect("output");
    (0..200)
        .map(|_| {
            sim.advance(1e-4).expect("step");
            sim.outputs()[u3]
        })
        .collect()
}

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / peak
}

#[test]
fn paper_example_1_converges_in_dt_and_in_elements() {
    // PRECISIONS.md: u3 at dt and dt/2, max|Δ| / max|u3| ≤ 1e-3 (dt = 1e-5, Radau IIA 2).
    let coarse = example1(1e-5, 5);
    let fine = example1(5e-6, 5);
    let d_dt = max_rel_diff(&coarse, &fine);
    assert!(d_dt <= 1e-3, "dt: {d_dt}");
    // the static deflection P L³/(3 EI) sets the scale: the response oscillates about it
    // (first period ≈ 7 ms) with a peak below twice it
    let (p, l, ei): (f64, f64, f64) = (89.0e3, 0.508, 4.41473e4);
    let w_static = p * l.powi(3) / (3.0 * ei);
    let peak = coarse.iter().fold(0.0f64, |m, v| m.max(*v));
    assert!(
        peak > 1.5 * w_static && peak < 2.1 * w_static,
        "peak {peak} vs {w_static}"
    );
    // elements: 5 → 10 → 20, differences shrink
    let e10 = example1(1e-5, 10);
    let e20 = example1(1e-5, 20);
    let (d5, d10) = (max_rel_diff(&coarse, &e20), max_rel_diff(&e10, &e20));
    assert!(d10 < d5 && d5 < 2e-2, "elements: {d5} {d10}");
}

#[test]
fn dynamic_rollback_and_serialization_are_bit_identical() {
    let m = model::load(Path::new("fmu/LayeredCantilever/model.toml")).expect("model");
    let mut sim = Simulation::from_model(&m).expect("simulation");
    sim.advance(2e-4).expect("step");
    let saved = sim.snapshot();
    let bytes = sim.state_to_bytes();
    sim.advance(3e-4).expect("step");
    let first = sim.outputs().to_vec();
    sim.restore(&saved);
    sim.advance(3e-4).expect("step");
    assert_eq!(sim.outputs(), &first[..]);
    let mut other = Simulation::from_model(&m).expect("simulation");
    other.state_from_bytes(&bytes).expect("restore");
    other.advance(3e-4).expect("step");
    assert_eq!(other.outputs(), &first[..]);
    assert!(other.state_from_bytes(&bytes[..bytes.len() - 16]).is_err());
}
