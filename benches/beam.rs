//! Beam dynamics timings. Run: `cargo bench --bench beam [-- PART…]` with parts
//! `example1`, `rotor`, `scaling` (default: all).
//!
//! - `example1`: the paper's example 1 (fmu/LayeredCantilever) over 20 ms (dt = 1e-5, 2000
//!   Radau IIA(2) steps, communication step 0.1 ms).
//! - `rotor`: a rotor-like shaft (steel Ø 20 mm, L = 1 m, 6 cubic elements, a 5 kg disk at
//!   mid-span, 6-dof springs to the ground at both ends, not spinning), Radau IIA(3), 1 s at
//!   dt = 1e-4 with a disk force 100 sin(20πt) N for t ≤ 0.05 s set as an input at every 1 ms
//!   communication point; then with light stiffness-proportional damping, fixed and adaptive
//!   steps against a dt/4 reference (accuracy: max |Δu3| / max |u3| of the disk at the 1 ms
//!   points).
//! - `scaling`: µs per step of a cantilever as the number of cubic elements grows.
//! - `element`: ns per call of one element's residual forces (`BeamElement::dynamic_forces`,
//!   2 to 6 nodes: the vector kernels up to quintic, the generic loops for 6 nodes; a deformed
//!   and moving state), the least of 300 batches of 2 000 calls:
//!   the kernel's own cost, with the shared host's noise filtered out by the minimum.
//! - `fmu`: the FMU's overhead: `fmi2DoStep` of one internal step (h = dt) with every output
//!   read after it (the `Instance` the C functions call), against the bare internal step
//!   (communication steps of 100 dt, so outputs and snapshots cost 1/100 per step), for
//!   example 1 and the shipped Rotor, with the solver counts of both runs.

#[path = "../tests/common/models.rs"]
mod models;

use beamfmu::beam::element::{BeamElement, Damping, NodalRates, NodalState, Quadrature};
use beamfmu::fmi2::{Instance, Logger, ModelSource};
use beamfmu::model;
use beamfmu::simulation::Simulation;
use beamfmu::variables::Role;
use models::Cantilever;
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

fn cantilever(elements: usize) -> String {
    Cantilever {
        name: "Bench",
        length: 1.0,
        stiffness: [1e8, 4e7, 4e7, 3e3, 4e4, 7e3],
        mass: [10.0, 10.0, 10.0, 3e-3, 2e-3, 1e-3],
        elements,
        order: None,
        force: [0.0, 0.0, 1.0e3],
        moment: None,
        solver: Some("dt = 1.0e-5"),
    }
    .toml()
}

/// The rotor-like shaft; `solver` is the body of its `[solver]` table.
pub fn rotor(solver: &str) -> String {
    format!(
        r#"
[model]
name = "RotorBench"
[[material]]
name = "steel"
E = 2.1e11
nu = 0.3
rho = 7850.0
[[section]]
name = "shaft"
element = "Q8"
circle = {{ radius = 0.01, circumferential = 16, radial = 3, material = "steel" }}
[beam]
points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
elements = 6
order = 3
section = "shaft"
x2 = [0.0, 1.0, 0.0]
[[rigid_body]]
name = "disk"
at = {{ s = 0.5 }}
mass = 5.0
inertia = [0.081, 0.0405, 0.0405]
[[spring]]
name = "left"
at = "root"
stiffness = [1e6, 1e6, 1e6, 1e4, 1e4, 1e4]
[[spring]]
name = "right"
at = "tip"
stiffness = [1e6, 1e6, 1e6, 1e4, 1e4, 1e4]
[[load]]
name = "disk"
at = {{ s = 0.5 }}
force = [0.0, 0.0, 0.0]
[[sensor]]
name = "disk"
at = {{ s = 0.5 }}
[solver]
{solver}
"#
    )
}

fn parse(text: &str) -> Simulation {
    let m = model::parse(text, "bench.toml", Path::new(".")).expect("model");
    Simulation::from_model(&m).expect("simulation")
}

fn example1() {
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
    println!("  {:?}", sim.counters().expect("dynamic"));
}

/// Runs the rotor-like shaft for 1 s; returns the disk's u3 history at the 1 ms points.
fn rotor_run(label: &str, solver: &str) -> Vec<f64> {
    let mut sim = parse(&rotor(solver));
    let input = sim
        .input_names()
        .iter()
        .position(|n| n == "disk.F[3]")
        .expect("input");
    let output = sim
        .output_names()
        .iter()
        .position(|n| n == "disk.u[3]")
        .expect("output");
    let comm = 1e-3;
    let mut u3 = Vec::with_capacity(1000);
    let t = Instant::now();
    for k in 0..1000 {
        let time = k as f64 * comm;
        let f = if time < 0.05 {
            100.0 * (20.0 * PI * time).sin()
        } else {
            0.0
        };
        sim.set_input(input, f);
        sim.advance(comm).expect("step");
        u3.push(sim.outputs()[output]);
    }
    let wall = t.elapsed().as_secs_f64();
    let c = sim.counters().expect("dynamic");
    println!(
        "{label}: {wall:.3} s wall, {:.1} µs/step",
        1e6 * wall / c.steps as f64
    );
    println!("  {c:?}");
    u3
}

fn rotor_runs() {
    rotor_run(
        "rotor-like, radau3, dt 1e-4, 1 s",
        "integrator = \"radau3\"\ndt = 1.0e-4",
    );
    // Adaptive steps against fixed ones need damping: the force, held over each 1 ms
    // communication step, jumps 50 times and excites every mode; undamped, the high modes ring
    // for the whole second and an error-controlled integrator must resolve them (dt = 1e-4
    // damps those above ~1e4 rad/s numerically). β = 1e-5 s gives ζ = 6e-4 at the 20 Hz whirl
    // and 5 % at 1e4 rad/s.
    let damped = "damping = { stiffness = 1.0e-5 }\nintegrator = \"radau3\"";
    let fine = rotor_run(
        "rotor-like, β = 1e-5, reference: radau3, dt 2.5e-5",
        &format!("{damped}\ndt = 2.5e-5"),
    );
    let scale = fine.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let dev = |a: &[f64]| {
        a.iter()
            .zip(&fine)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / scale
    };
    let fixed = rotor_run(
        "rotor-like, β = 1e-5, radau3, dt 1e-4",
        &format!("{damped}\ndt = 1.0e-4"),
    );
    println!("  max|u3 − u3_ref| / max|u3_ref| = {:.2e}", dev(&fixed));
    for (tol, atol) in [(1e-4, 1e-6), (1e-6, 1e-8)] {
        let adaptive = rotor_run(
            &format!("rotor-like, β = 1e-5, radau3, adaptive, tolerance {tol:e}, atol {atol:e}"),
            &format!("{damped}\nadaptive = true\ntolerance = {tol:e}\natol = {atol:e}"),
        );
        println!("  max|u3 − u3_ref| / max|u3_ref| = {:.2e}", dev(&adaptive));
    }
}

fn scaling() {
    println!("{:>9} {:>8} {:>12}", "elements", "dofs", "µs/step");
    for elements in [10, 100, 1000] {
        let mut sim = parse(&cantilever(elements));
        let steps = if elements >= 1000 { 50 } else { 200 };
        // the first communication step carries the set-up (symbolic analysis, first
        // Jacobian and factorisations): not timed
        sim.advance(1e-4).expect("step");
        let t = Instant::now();
        // communication step of 10 internal steps, as an FMU master would call it
        for _ in 0..steps / 10 {
            sim.advance(1e-4).expect("step");
        }
        let us = 1e6 * t.elapsed().as_secs_f64() / steps as f64;
        println!("{:>9} {:>8} {:>12.1}", elements, 6 * 3 * elements, us);
    }
}

fn element() {
    use nalgebra::{Matrix3, Matrix6, Vector3};
    println!("{:>6} {:>14}", "nodes", "ns/call");
    for nodes in 2..=6 {
        let length = 0.2;
        let x0: Vec<Vector3<f64>> = (0..nodes)
            .map(|i| Vector3::new(length * i as f64 / (nodes - 1) as f64, 0.0, 0.0))
            .collect();
        let frames = vec![Matrix3::identity(); nodes];
        let stiffness = Matrix6::from_diagonal(&[1e8, 4e7, 4e7, 3e3, 4e4, 7e3].into());
        let mut mass = Matrix6::from_diagonal(&[10.0, 10.0, 10.0, 3e-3, 2e-3, 1e-3].into());
        // a mass centre off the reference line (η* = (0, 0.001, 0), the block η̃* of M*):
        // the η terms are computed too
        let eta = beamfmu::rotation::skew(&Vector3::new(0.0, 1e-3, 0.0));
        mass.fixed_view_mut::<3, 3>(3, 0).copy_from(&eta);
        mass.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&eta.transpose());
        let el = BeamElement::new(&x0, &frames, length, (stiffness, mass), Quadrature::Reduced);
        let node = |i: usize, s: f64| Vector3::new(s * (i as f64 + 1.0), 0.3 * s, -0.2 * s);
        let x: Vec<_> = (0..nodes).map(|i| x0[i] + node(i, 1e-3)).collect();
        let c: Vec<_> = (0..nodes).map(|i| node(i, 0.05)).collect();
        let v: Vec<_> = (0..nodes).map(|i| node(i, 0.5)).collect();
        let w: Vec<_> = (0..nodes).map(|i| node(i, 2.0)).collect();
        let a: Vec<_> = (0..nodes).map(|i| node(i, 30.0)).collect();
        let al: Vec<_> = (0..nodes).map(|i| node(i, 100.0)).collect();
        let rates = NodalRates {
            v: &v,
            omega: &w,
            acc: &a,
            alpha: &al,
        };
        let mut out = vec![0.0; 6 * nodes];
        let (batches, calls) = (300, 2000);
        let best = (0..batches)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..calls {
                    el.dynamic_forces(
                        NodalState {
                            x: std::hint::black_box(&x),
                            c: &c,
                        },
                        &rates,
                        Damping::default(),
                        &mut out,
                    );
                    std::hint::black_box(&out);
                }
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        println!("{:>6} {:>14.1}", nodes, 1e9 * best / calls as f64);
    }
}

fn fmu_overhead() {
    println!(
        "FMU overhead (DoStep of h = dt, all outputs read) against the bare internal step, \
         best of 3 alternating runs of 2000 steps"
    );
    for name in ["LayeredCantilever", "Rotor"] {
        let path = format!("fmu/{name}/model.toml");
        let m = model::load(Path::new(&path)).expect("model");
        let steps = 2000;
        let (mut bare, mut fmu) = (f64::INFINITY, f64::INFINITY);
        let (mut bare_counts, mut outputs_read) = (None, 0);
        let stats = std::rc::Rc::new(std::cell::RefCell::new(String::new()));
        for _ in 0..3 {
            let mut sim = Simulation::from_model(&m).expect("simulation");
            let dt = sim.dt();
            let t = Instant::now();
            for _ in 0..steps / 100 {
                sim.advance(100.0 * dt).expect("step");
            }
            bare = bare.min(t.elapsed().as_secs_f64() / steps as f64);
            bare_counts = sim.counters();
            let source = ModelSource::from_file(Path::new(&path)).expect("source");
            let sink = stats.clone();
            sink.borrow_mut().clear();
            let logger = Logger::new(
                Some(Box::new(move |_, category: &str, text: &str| {
                    if category == "logStatistics" {
                        sink.borrow_mut().push_str(text);
                    }
                })),
                false,
            );
            let mut i = Instance::new(
                name,
                None,
                source,
                beamfmu::models::builder(),
                logger,
                false,
            )
            .expect("instance");
            i.set_debug_logging(true, &["logStatistics"]);
            i.setup_experiment(None, 0.0, None);
            i.enter_initialization_mode();
            i.exit_initialization_mode();
            let outputs: Vec<u32> = i
                .table()
                .variables
                .iter()
                .filter(|v| matches!(v.role, Role::Output(_)))
                .map(|v| v.value_reference)
                .collect();
            outputs_read = outputs.len();
            let mut values = vec![0.0; outputs.len()];
            let t = Instant::now();
            for k in 0..steps {
                i.do_step(k as f64 * dt, dt);
                i.get_real(&outputs, &mut values);
            }
            fmu = fmu.min(t.elapsed().as_secs_f64() / steps as f64);
            i.terminate();
        }
        println!(
            "  {name}: bare {:.1} µs/step, FMU {:.1} µs/step ({outputs_read} outputs read): {:.2}×",
            1e6 * bare,
            1e6 * fmu,
            fmu / bare
        );
        println!("    bare: {bare_counts:?}");
        println!("    FMU: {}", stats.borrow().replace('\n', "; "));
    }
}

fn main() {
    let parts: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let want = |p: &str| parts.is_empty() || parts.iter().any(|a| a == p);
    if want("example1") {
        example1();
    }
    if want("rotor") {
        rotor_runs();
    }
    if want("scaling") {
        scaling();
    }
    if want("fmu") {
        fmu_overhead();
    }
    if want("element") {
        element();
    }
}
