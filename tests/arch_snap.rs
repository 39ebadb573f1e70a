//! Wang 2015 §3.2 (example 2) as the paper runs it: the clamped–hinged circular arch
//! (radius 100, sweep 215°, EI = 1e6 in its plane) under a crown load rising in time, with
//! the paper's tiny density ρ = 1e-9 — the shipped `fmu/ArchSnapThrough` model (crown load
//! P(t) = 850 + 150 t from the static equilibrium at 850, Radau IIA(3) with error control,
//! stiffness-proportional damping β = 1e-4 s).
//!
//! References: the static limit load of this arch is P = 897.08 (`tests/beam_statics.rs`,
//! arc length; DaDeppo & Schmidt 1975: 897.0, Ibrahimbegović 1995: 897.3); the paper reports
//! the snap-through at P = 907.4 with the crown section rotated by 202.7° (the orientation of
//! −157.3°); on the static path the rising far branch passes P = 907.4 at a crown rotation
//! near −160° (`fmu/CircularArch/README.md`: −160° at P = 1000).

use beamfmu::model;
use beamfmu::simulation::Simulation;
use std::path::Path;

/// The model's crown load at time `t`.
fn load(t: f64) -> f64 {
    1000.0 * (0.85 + 0.15 * t)
}

#[test]
fn the_arch_snaps_through_just_past_its_limit_load_onto_the_far_branch() {
    let m = model::load(Path::new("fmu/ArchSnapThrough/model.toml")).expect("model");
    let mut sim = Simulation::from_model(&m).expect("simulation");
    let names = sim.output_names();
    let col = |n: &str| names.iter().position(|x| x == n).expect(n);
    let (iu1, iu2, ith) = (col("crown.u[1]"), col("crown.u[2]"), col("crown.theta[3]"));
    let iv: Vec<usize> = (1..=3).map(|i| col(&format!("crown.v[{i}]"))).collect();
    let at = |sim: &Simulation| {
        let o = sim.outputs();
        (o[iu1], o[iu2], o[ith].to_degrees())
    };
    let (mut u1, mut u2, theta0) = at(&sim);
    // the static equilibrium at P = 850: crown moved by about (58.3, −102.9), turned by 5.6°
    assert!(
        (u2 + 102.9).abs() < 0.1 && (theta0 - 5.58).abs() < 0.05,
        "{u2} {theta0}"
    );
    let h = 1e-3;
    let mut jump = None;
    // P = 907.45 at t = 0.383 s, the first output past the paper's 907.4
    let check = 383;
    for k in 1..=check {
        sim.advance(h).expect("step");
        let (a, b, _) = at(&sim);
        // the snap: the crown moves by more than a tenth of the radius in one millisecond
        if jump.is_none() && (a - u1).hypot(b - u2) > 10.0 {
            jump = Some(k);
        }
        (u1, u2) = (a, b);
    }
    let k = jump.expect("the arch snaps through before P = 907.45");
    let p_jump = load((k - 1) as f64 * h);
    // Measured: the crown jumps between P = 898.60 and 898.75 (t = 0.324–0.325 s). It cannot
    // jump before the limit load (no equilibrium is lost before it); it lags the limit by the
    // time the growing motion of this nearly massless arch takes at the ramp's 150 per
    // second, and it comes before the paper's 907.4.
    assert!(
        p_jump > 897.08 && p_jump < 900.0,
        "jump at P = {p_jump} (t = {} s)",
        k as f64 * h
    );
    let (u1, u2, theta) = at(&sim);
    // after the snap, at P = 907.45: measured (−5.63, −205.03), −159.90°: the crown section
    // has turned by −159.9° (+200.1°, against the paper's 202.7° ≡ −157.3°), the crown lies
    // 105 below the centre and 75 below the supports' chord (y = −30.07): the eight-loop shape
    assert!((theta + 159.9).abs() < 0.5, "crown rotation {theta}°");
    assert!(
        (u2 + 205.0).abs() < 0.5 && (u1 + 5.6).abs() < 0.5,
        "crown moved by ({u1}, {u2})"
    );
    assert!(100.0 + u2 < -30.07 - 70.0, "crown at y = {}", 100.0 + u2);
    // and the damped snap has settled: the crown moves with the load ramp only (the static
    // path's slope, about 0.03 per unit load, times 150 per second: ≈ 5 per second)
    let speed = iv
        .iter()
        .map(|&i| sim.outputs()[i].powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(speed < 10.0, "crown speed {speed}");
}
