//! The `[energy]` outputs `<name>.kinetic_energy` and `<name>.strain_energy`: against the
//! elastica of a cantilever under a tip moment (a circular arc, U = M² L/(2 EI) exactly, and
//! Castigliano's ∂U/∂M = the tip rotation), against the kinetic energy of a rigid rotation,
//! and the energy balance of a slewing beam driven by a motion-driven hub.

use beamfmu::model;
use beamfmu::simulation::Simulation;

mod common;
use common::simulation::{index, output, set, simulation};
use std::path::Path;

/// A cantilever L = 2 along i1 (8 cubic elements, given section EA = GA = 1e9, EI = GJ = 1e3,
/// m = 1 kg/m, rotary inertia 1e-2 kg·m), clamped at the root, with `extra` tables.
fn cantilever(extra: &str) -> String {
    format!(
        r#"
[model]
name = "EnergyCantilever"
[[section]]
name = "s"
stiffness = [[1e9, 0, 0, 0, 0, 0], [0, 1e9, 0, 0, 0, 0], [0, 0, 1e9, 0, 0, 0],
             [0, 0, 0, 1e3, 0, 0], [0, 0, 0, 0, 1e3, 0], [0, 0, 0, 0, 0, 1e3]]
mass = [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0],
        [0, 0, 0, 2e-2, 0, 0], [0, 0, 0, 0, 1e-2, 0], [0, 0, 0, 0, 0, 1e-2]]
[beam]
points = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]
elements = 8
order = 3
section = "s"
x2 = [0.0, 1.0, 0.0]
[[sensor]]
name = "end"
at = "tip"
[energy]
name = "beam"
{extra}
"#
    )
}

/// A dead tip moment M about i3 bends the cantilever into a circular arc of curvature
/// M/EI (no shear force, no axial force): U = M² L/(2 EI) = 10 J for M = 100, L = 2,
/// EI = 1e3, whatever the rotation (0.2 rad here), and ∂U/∂M = M L/EI, the tip rotation
/// (Castigliano). U to 1e-10 (measured 5e-16: the FE arc is exact), the derivative (from
/// the static Jacobian: the internal forces along the tangent compliance) to 1e-6.
#[test]
fn a_tip_moment_stores_the_energy_of_the_circular_arc() {
    let text = cantilever(
        r#"[[support]]
at = "root"
fix = "clamp"
[[load]]
name = "tip"
at = "tip"
moment = [0.0, 0.0, 100.0]
[solver]
analysis = "static"
tolerance = 1e-12
"#,
    );
    let mut sim = simulation(&text);
    sim.advance(0.0).unwrap();
    let (m, l, ei) = (100.0, 2.0, 1e3);
    let u = output(&sim, "beam.strain_energy");
    println!("U = {u}, θ = {}", output(&sim, "end.theta[3]"));
    assert!(
        (u / (m * m * l / (2.0 * ei)) - 1.0).abs() < 1e-10,
        "U = {u}"
    );
    assert_eq!(output(&sim, "beam.kinetic_energy"), 0.0);
    let j = sim.output_input_jacobian().unwrap();
    let du_dm = j[(
        index(&sim.output_names(), "beam.strain_energy"),
        index(&sim.input_names(), "tip.M[3]"),
    )];
    assert!((du_dm / (m * l / ei) - 1.0).abs() < 1e-6, "∂U/∂M = {du_dm}");
}

/// A free beam (no support; mass on every dof) spinning rigidly about its own axis i1 at
/// ω = 3 rad/s (`[initial] spin`): T = ½ ω² ∫ i11 ds = ½ · 9 · 2e-2 · 2 = 0.18 J, and no
/// elastic energy — to 1e-9 after 0.1 s of free spinning.
#[test]
fn a_rigid_spin_has_the_kinetic_energy_of_its_inertia() {
    let text = cantilever(
        r#"[initial]
spin = { axis = [1.0, 0.0, 0.0], rate = 3.0 }
[solver]
analysis = "dynamic"
integrator = "radau3"
dt = 1e-3
tolerance = 1e-10
"#,
    );
    let mut sim = simulation(&text);
    for _ in 0..10 {
        sim.advance(0.01).unwrap();
    }
    let t = output(&sim, "beam.kinetic_energy");
    println!("T = {t}, U = {}", output(&sim, "beam.strain_energy"));
    assert!((t / 0.18 - 1.0).abs() < 1e-9, "T = {t}");
    assert!(output(&sim, "beam.strain_energy").abs() < 1e-9 * 0.18);
}

/// The slewing beam of tests/models/slewing_beam.toml (aluminium strip, EI ≈ 29 N·m² in the
/// slewing plane, first frequency ≈ 4.1 Hz) turned by its hub through 1 rad in 1 s
/// (bang-bang: α = ±4 rad/s², rest to rest) and left 0.5 s: the work of the hub moment,
/// W = ∫ M3 ω3 dt (trapezoids over each 1 ms step, M3 read after the inputs at the step's
/// start and at its end), equals T + U throughout to 1e-4 of the peak energy (measured
/// 9e-6: Radau IIA damps the highest modes a little), and after the stop the link keeps the
/// energy of its residual vibration (measured 9.4e-5 of the peak, ten times the balance's
/// error; W constant: ω3 = 0).
#[test]
fn the_work_of_the_hub_moment_is_the_energy_of_the_slewing_link() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/slewing_beam.toml");
    let model = model::load(&path).unwrap();
    let mut sim = Simulation::from_model(&model).unwrap();
    let h = 1e-3;
    let profile = |t: f64| {
        if t < 0.5 {
            [2.0 * t * t, 4.0 * t, 4.0]
        } else if t < 1.0 {
            let s = 1.0 - t;
            [1.0 - 2.0 * s * s, 4.0 * s, -4.0]
        } else {
            [1.0, 0.0, 0.0]
        }
    };
    let (mut work, mut peak, mut worst) = (0.0, 0.0f64, 0.0f64);
    for k in 0..1500 {
        let t = k as f64 * h;
        // the step's acceleration: that of its middle (the switches lie on the grid)
        let alpha = profile(t + 0.5 * h)[2];
        let [theta0, omega0, _] = profile(t);
        set(&mut sim, "hub.theta[3]", theta0);
        set(&mut sim, "hub.omega[3]", omega0);
        set(&mut sim, "hub.alpha[3]", alpha);
        sim.update_feedthrough().unwrap();
        let p0 = output(&sim, "hub.M[3]") * omega0;
        sim.advance(h).unwrap();
        let p1 = output(&sim, "hub.M[3]") * (omega0 + alpha * h);
        work += 0.5 * h * (p0 + p1);
        let energy = output(&sim, "link.kinetic_energy") + output(&sim, "link.strain_energy");
        peak = peak.max(energy);
        worst = worst.max((work - energy).abs());
    }
    let residual = output(&sim, "link.kinetic_energy") + output(&sim, "link.strain_energy");
    println!("peak energy {peak:e} J, worst |W − T − U| {worst:e} J, residual {residual:e} J, W {work:e}");
    assert!((peak / (0.5 * 0.18 * 4.0) - 1.0).abs() < 0.2, "peak {peak}");
    assert!(worst < 1e-4 * peak, "{worst:e} of {peak:e}");
    assert!(residual > 3e-5 * peak, "{residual:e}");
}
