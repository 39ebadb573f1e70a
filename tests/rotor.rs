//! Multibody parts: joint nodes, springs between nodes, revolute joints, time laws,
//! initial conditions; a torque-free rigid body; the rotor of the paper's example 3.

mod common;

use beamfmu::model;
use beamfmu::rotation::{from_quaternion, from_rotation_vector, rotation_matrix};
use beamfmu::simulation::Simulation;
use common::numeric::{max_abs, max_abs_difference};
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

fn parse(text: &str) -> model::Model {
    model::parse(text, "test.toml", Path::new(".")).expect("model")
}

/// The value of output `name`.
fn output(sim: &Simulation, name: &str) -> f64 {
    let i = sim
        .output_names()
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no output {name}"));
    sim.outputs()[i]
}

fn vector(sim: &Simulation, name: &str) -> Vector3<f64> {
    Vector3::from_fn(|i, _| output(sim, &format!("{name}[{}]", i + 1)))
}

/// The section frame Λ of a sensor, from its quaternion outputs.
fn frame(sim: &Simulation, sensor: &str) -> Matrix3<f64> {
    let q: [f64; 4] = std::array::from_fn(|i| output(sim, &format!("{sensor}.q[{}]", i + 1)));
    rotation_matrix(&from_quaternion(&q))
}

/// A free rigid body (inertia diag(1, 1, 0.5) about its mass centre, at a joint node, no beam)
/// spinning at ω0 = (0.5, 0.5, 1), integrated with Radau IIA 3 stages at `dt`.
fn top(dt: f64) -> Simulation {
    spinning_body(Vector3::new(0.5, 0.5, 1.0), dt, 1e-12)
}

/// The body of [`top`] spinning at `w0`, Radau IIA 3 stages at `dt` and `tolerance`.
fn spinning_body(w0: Vector3<f64>, dt: f64, tolerance: f64) -> Simulation {
    let axis = w0.normalize();
    let text = format!(
        r#"
[model]
name = "Top"
[[node]]
name = "body"
position = [0.0, 0.0, 0.0]
[[rigid_body]]
name = "b"
at = {{ node = "body" }}
mass = 1.0
inertia = [1.0, 1.0, 0.5]
[[sensor]]
name = "body"
at = {{ node = "body" }}
[initial]
spin = {{ axis = [{a1:.17e}, {a2:.17e}, {a3:.17e}], rate = {rate:.17e} }}
[solver]
integrator = "radau3"
dt = {dt:e}
tolerance = {tolerance:e}
"#,
        a1 = axis[0],
        a2 = axis[1],
        a3 = axis[2],
        rate = w0.norm()
    );
    Simulation::from_model(&parse(&text)).expect("simulation")
}

/// Largest errors over 10 s of the top at `dt`: (energy, |ΔL|/|L|, |ΔΛ|, |Δb3|, |Δω*|).
fn top_errors(dt: f64) -> [f64; 5] {
    let inertia = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.5));
    let w0 = Vector3::new(0.5, 0.5, 1.0);
    let l0 = inertia * w0;
    let e0 = 0.5 * w0.dot(&l0);
    let mut sim = top(dt);
    let mut err = [0.0f64; 5];
    for k in 1..=100 {
        sim.advance(0.1).expect("step");
        let t = 0.1 * k as f64;
        let lam = frame(&sim, "body");
        let w = vector(&sim, "body.omega");
        let l = lam * inertia * lam.transpose() * w;
        let exact = rotation_matrix(&from_rotation_vector(&(l0 * t)))
            * rotation_matrix(&from_rotation_vector(&(Vector3::z() * 0.5 * t)));
        // body-frame ω: ω⊥ turns at −0.5 about e3, ω3 = 1
        let wb = lam.transpose() * w;
        let (c, s) = ((-0.5 * t).cos(), (-0.5 * t).sin());
        let wb_exact = Vector3::new(0.5 * c - 0.5 * s, 0.5 * s + 0.5 * c, 1.0);
        let now = [
            (0.5 * w.dot(&l) - e0).abs() / e0,
            (l - l0).norm() / l0.norm(),
            (lam - exact).norm(),
            (lam.column(2) - exact.column(2)).norm(),
            (wb - wb_exact).norm(),
        ];
        for (e, n) in err.iter_mut().zip(now) {
            *e = e.max(n);
        }
    }
    err
}

#[test]
fn torque_free_rigid_body_keeps_energy_and_momentum_and_follows_the_exact_motion() {
    // Axisymmetric top I1 = I2 = 1, I3 = 0.5, Λ(0) = I, ω0 = (0.5, 0.5, 1) (body = inertial
    // axes at t = 0). With L = Λ ι* Λᵀ ω constant, ω = L/I1 + (I1 − I3)/I1 ω3 b3, ω3 = 1:
    // the motion is a rotation about the fixed L̂ at |L|/I1 composed with a body rotation
    // about e3 at λ = (I1 − I3)/I1 ω3 = 0.5,
    //   Λ(t) = Rot(L̂, |L| t/I1) Rot(e3, λ t),
    // so the body-frame ω precesses about e3 at (I3 − I1)/I1 ω3 = −0.5 and the symmetry
    // axis b3 about L̂ at |L|/I1 = 0.866 rad/s. 10 s at dt = 0.01 (1000 steps).
    // 1000 steps of dt = 0.01, tolerance 1e-12: the truncation error of Radau IIA (order 5)
    // is below 1e-12 here (dt = 0.025 and 0.05 agree to 6e-13 after 0.3 s); what remains is
    // the accumulated Newton and round-off error (measured: energy and |L| 1.1e-11, Λ 6.2e-11)
    let [e_err, l_err, r_err, b3_err, wb_err] = top_errors(0.01);
    eprintln!(
        "top, 10 s at dt = 0.01: energy {e_err:.2e}, |ΔL|/|L| {l_err:.2e}, |ΔΛ| {r_err:.2e}, \
         |Δb3| {b3_err:.2e}, |Δω*| {wb_err:.2e}"
    );
    assert!(e_err < 1e-10 && l_err < 1e-10, "{e_err} {l_err}");
    assert!(r_err < 1e-9 && b3_err < 1e-9 && wb_err < 1e-9);
}

#[test]
fn a_steady_spin_needs_about_one_newton_iteration_a_step() {
    // The body spinning about its symmetry axis at 10 rad/s, 0.1 rad a step: a rotation at a
    // constant rate, linear in time in its rotation vector. The Newton starting values are the
    // last step's stage increments extrapolated in rotation vectors and composed into the new
    // chart, so that most steps converge in one iteration (measured: 240 iterations for 200
    // steps; subtracting the rotation parameters instead, 2 iterations every step).
    let mut sim = spinning_body(Vector3::new(0.0, 0.0, 10.0), 0.01, 1e-8);
    sim.advance(2.0).expect("steps");
    let c = sim.counters().expect("dynamic");
    let per_step = c.newton_iterations as f64 / c.steps as f64;
    eprintln!(
        "steady spin: {} steps, {} Newton iterations",
        c.steps, c.newton_iterations
    );
    assert_eq!(c.steps, 200);
    assert!(per_step < 1.3, "{per_step} Newton iterations a step");
    // and it spins at 10 rad/s: 20 rad about e3 (the rotation vector wraps at π)
    let angle = 20.0 - 6.0 * std::f64::consts::PI;
    let exact = rotation_matrix(&from_rotation_vector(&(Vector3::z() * angle)));
    let err = (frame(&sim, "body") - exact).norm();
    assert!(err < 1e-7, "frame off by {err:e}");
}

/// Histories of the shipped rotor (fmu/Rotor) sampled every millisecond up to `t_end`, with
/// `dt` and `elements`: the named outputs per sample.
fn rotor(dt: f64, elements: usize, t_end: f64, names: &[&str]) -> Vec<Vec<f64>> {
    let mut m = model::load(Path::new("fmu/Rotor/model.toml")).expect("model");
    m.solver.dt = Some(dt);
    if let Some(b) = m.beam.as_mut() {
        b.elements = elements;
    }
    let mut sim = Simulation::from_model(&m).expect("simulation");
    let n = (t_end / 1e-3).round() as usize;
    (0..n)
        .map(|_| {
            sim.advance(1e-3).expect("step");
            names.iter().map(|name| output(&sim, name)).collect()
        })
        .collect()
}

/// max |a − b| / max |b| over a column.
fn max_rel_diff(a: &[Vec<f64>], b: &[Vec<f64>], col: usize) -> f64 {
    let column = |rows: &[Vec<f64>]| -> Vec<f64> { rows.iter().map(|r| r[col]).collect() };
    let (a, b) = (column(a), column(b));
    max_abs_difference(&a, &b) / max_abs(&b)
}

/// The mean period of a sampled signal (sample `h`) from its upward zero crossings after
/// `t_from` (linear interpolation between samples, exact to third order at a crossing of a
/// harmonic).
fn period(signal: &[f64], h: f64, t_from: f64) -> f64 {
    let first = (t_from / h).ceil() as usize;
    let crossings: Vec<f64> = (first..signal.len() - 1)
        .filter(|&k| signal[k] < 0.0 && signal[k + 1] >= 0.0)
        .map(|k| h * (k as f64 + 1.0 + signal[k] / (signal[k] - signal[k + 1])))
        .collect();
    assert!(crossings.len() >= 3, "{crossings:?}");
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

/// Lateral stiffness, mass and frequency estimates of the shipped rotor at the disk.
struct Estimates {
    /// k from a static solve of the model (disk force 100 N, the same springs), N/m.
    k_static: f64,
    /// k of the closed form (see the test), N/m.
    k_formula: f64,
    /// Jeffcott √(k/M)/2π with k_static (Hz).
    jeffcott: f64,
    /// Rayleigh √(k/(M + α m L + hubs))/2π (Hz) and α.
    rayleigh: (f64, f64),
    /// The lowest lateral (doubled) frequency of the linearized model, eigen-solve (Hz).
    modes: f64,
}

fn estimates() -> Estimates {
    use beamfmu::beam::{build::build, modes::natural_frequencies};
    let path = Path::new("fmu/Rotor/model.toml");
    let m = model::load(path).expect("model");
    let beam = build(&m).expect("beam");
    let section = beam.section.clone().expect("section");
    let (ei, kga, mass) = (
        section.stiffness[(4, 4)],
        section.stiffness[(1, 1)],
        section.mass_per_length,
    );
    // modes come in equal pairs for the two lateral planes; the torsion mode (disk on the
    // twisted half shaft and the left coupling, ≈ 25 Hz too) is single
    let f = natural_frequencies(&beam.model).expect("modes");
    let modes = f
        .windows(2)
        .find(|w| (w[1] / w[0] - 1.0).abs() < 1e-6)
        .map(|w| w[0])
        .expect("a lateral pair");
    // static: the disk force without its time law
    let mut s = m.clone();
    s.solver.analysis = model::Analysis::Static;
    s.loads[0].time = None;
    let mut sim = Simulation::from_model(&s).expect("static");
    sim.advance(0.0).expect("equilibrium");
    let k_static = 100.0 / output(&sim, "disk.u[3]");
    // closed form: simply supported shaft with a central force P, end rotations held by the
    // couplings' 1e4 N·m/rad against the joints (whose tilts the revolutes hold), ends
    // carried radially by coupling and bearing in series (1e6 ⊕ 1e6 = 5e5 N/m each):
    //   θ_ss = P L²/(16 EI),  M0 = θ_ss/(1/k_r + L/(2 EI))  (hogging end moments),
    //   w(x) = P/(2 k_e) + P x(3L² − 4x²)/(48 EI) − M0 x(L − x)/(2 EI) + P x/(2 κGA), x ≤ L/2.
    let (l, p, k_r, k_e) = (1.0f64, 1.0, 1e4, 5e5);
    let m0 = p * l * l / (16.0 * ei) / (1.0 / k_r + l / (2.0 * ei));
    let w = |x: f64| {
        p / (2.0 * k_e) + p * x * (3.0 * l * l - 4.0 * x * x) / (48.0 * ei)
            - m0 * x * (l - x) / (2.0 * ei)
            + p * x / (2.0 * kga)
    };
    let wc = w(l / 2.0);
    let k_formula = p / wc;
    // Rayleigh with that static shape: α = (1/L) ∫ (w/w_c)² dx (Simpson); the hubs move
    // with the joints, P/(2 k_bearing)
    let n = 200;
    let h = 0.5 * l / n as f64;
    let alpha = 2.0 / l
        * (0..n)
            .map(|i| {
                let (a, b) = (i as f64 * h, (i + 1) as f64 * h);
                let sq = |x: f64| (w(x) / wc).powi(2);
                h / 6.0 * (sq(a) + 4.0 * sq(0.5 * (a + b)) + sq(b))
            })
            .sum::<f64>();
    let hubs = 2.0 * 0.2 * (p / (2.0 * 1e6) / wc).powi(2);
    let two_pi = 2.0 * std::f64::consts::PI;
    Estimates {
        k_static,
        k_formula,
        jeffcott: (k_static / 5.0).sqrt() / two_pi,
        rayleigh: (
            (k_static / (5.0 + alpha * mass * l + hubs)).sqrt() / two_pi,
            alpha,
        ),
        modes,
    }
}

#[test]
fn rotor_converges_in_dt_and_elements_and_whirls_at_the_rayleigh_frequency() {
    // 0.3 s of the 1 s run (the forcing acts up to 0.05 s; then ~6 free whirl periods)
    let names = [
        "disk.u[2]",
        "disk.u[3]",
        "left_joint.theta[1]",
        "left_joint.omega[1]",
        "right_end.omega[1]",
        "right_end.q[1]",
        "right_end.q[2]",
        "right_end.q[3]",
        "right_end.q[4]",
    ];
    let t_end = 0.3;
    let base = rotor(1e-4, 6, t_end, &names);
    let half = rotor(5e-5, 6, t_end, &names);
    let fine = rotor(1e-4, 12, t_end, &names);
    let (d_dt, d_el) = (max_rel_diff(&base, &half, 1), max_rel_diff(&base, &fine, 1));
    let u3_peak = base.iter().fold(0.0f64, |m, r| m.max(r[1].abs()));
    let u2_peak = base.iter().fold(0.0f64, |m, r| m.max(r[0].abs()));
    eprintln!(
        "rotor, 0.3 s: max|u3| {u3_peak:.4e} m, max|u2| {u2_peak:.3e} m; u3 dt vs dt/2 \
         {d_dt:.2e}, 6 vs 12 elements {d_el:.2e}"
    );
    // the convergence criterion of example 1 (≤ 1e-3, docs/accuracy.md) for dt; elements
    // within 1e-3 too
    assert!(d_dt < 1e-3 && d_el < 1e-3, "{d_dt} {d_el}");

    // spins: the left joint turns at Ω exactly (prescribed); the shaft's far end follows
    // through the couplings and the shaft's torsion: its speed and its angle about the axis
    // (of the section's x2 axis, atan2(b2·i3, b2·i2)) stay at Ω and Ω t
    let omega = 24.0;
    let (mut left, mut right, mut twist) = (0.0f64, 0.0f64, 0.0f64);
    for (k, r) in base.iter().enumerate() {
        let t = 1e-3 * (k + 1) as f64;
        left = left.max((r[2] - omega * t).abs()).max((r[3] - omega).abs());
        right = right.max((r[4] - omega).abs() / omega);
        let q = [r[5], r[6], r[7], r[8]];
        let b2 = rotation_matrix(&from_quaternion(&q)).column(1).into_owned();
        let angle = b2[2].atan2(b2[1]) - omega * t;
        twist = twist
            .max((angle - std::f64::consts::TAU * (angle / std::f64::consts::TAU).round()).abs());
    }
    eprintln!(
        "rotor: left joint |θ1 − Ωt|, |ω1 − Ω| ≤ {left:.1e}; right end |ω1 − Ω|/Ω ≤ \
         {right:.1e}, twist ≤ {twist:.1e} rad"
    );
    assert!(left < 1e-10, "{left}");
    assert!(right < 1e-5 && twist < 1e-5, "{right} {twist}");

    // whirl: the free response after the forcing (zero crossings from 0.06 s)
    let u3: Vec<f64> = base.iter().map(|r| r[1]).collect();
    let f_whirl = 1.0 / period(&u3, 1e-3, 0.06);
    let e = estimates();
    eprintln!(
        "rotor: whirl {f_whirl:.4} Hz; k static {:.1} N/m, formula {:.1} N/m; Jeffcott \
         {:.4} Hz; Rayleigh {:.4} Hz (α = {:.4}); modes {:.4} Hz",
        e.k_static, e.k_formula, e.jeffcott, e.rayleigh.0, e.rayleigh.1, e.modes
    );
    // the model's static stiffness is the closed form's (FE and section solver vs Timoshenko
    // beam theory: measured 1e-6)
    assert!((e.k_static / e.k_formula - 1.0).abs() < 1e-4);
    // the eigen-solve of the linearized (non-spinning) model: the disk sits at mid-span, so it
    // does not tilt in this mode and the spin's gyroscopic and centrifugal terms drop out;
    // the crossing estimate is exact to ~1e-5 (measured agreement 4e-6)
    assert!(
        (f_whirl / e.modes - 1.0).abs() < 1e-3,
        "{f_whirl} vs {}",
        e.modes
    );
    // Rayleigh's quotient with the static shape is an upper bound within a fraction of a
    // per cent for a heavy disk (measured +0.08 %); Jeffcott's √(k/M) leaves out the
    // shaft's 2.47 kg (α m L = 1.19 kg) and overestimates by 11 %
    let r = e.rayleigh.0;
    assert!(r >= f_whirl && r / f_whirl - 1.0 < 5e-3, "{f_whirl} vs {r}");
    assert!(e.jeffcott / f_whirl > 1.08);
}

#[test]
fn rotor_rollback_and_serialization_are_bit_identical() {
    // the drive's rotation is a function of time and the chart is part of the state
    let m = model::load(Path::new("fmu/Rotor/model.toml")).expect("model");
    let mut sim = Simulation::from_model(&m).expect("simulation");
    sim.advance(2e-3).expect("step");
    let (saved, bytes) = (sim.snapshot(), sim.state_to_bytes());
    sim.advance(3e-3).expect("step");
    let first = sim.outputs().to_vec();
    sim.restore(&saved);
    sim.advance(3e-3).expect("step");
    assert_eq!(sim.outputs(), &first[..]);
    let mut other = Simulation::from_model(&m).expect("simulation");
    other.state_from_bytes(&bytes).expect("restore");
    other.advance(3e-3).expect("step");
    assert_eq!(other.outputs(), &first[..]);
}

#[test]
fn rotor_rotation_vectors_do_not_depend_on_the_sampling() {
    // The continuous rotation vector of the spinning right end sweeps around |θ| = 2πk
    // (its path passes beside the identity, whirling): unwrapped only where the outputs are
    // read, a master reading every 16 dt and one reading every dt got different branches.
    // Unwrapped at every internal step, both read the same doubles.
    let m = model::load(Path::new("fmu/Rotor/model.toml")).expect("model");
    let dt = m.solver.dt.expect("the Rotor has a fixed step");
    let names: Vec<String> = (1..=3).map(|i| format!("right_end.theta[{i}]")).collect();
    let (mut fine, mut coarse) = (
        Simulation::from_model(&m).expect("simulation"),
        Simulation::from_model(&m).expect("simulation"),
    );
    let mut largest: f64 = 0.0;
    for _ in 0..320 {
        for _ in 0..16 {
            fine.advance(dt).expect("step");
        }
        coarse.advance(16.0 * dt).expect("step");
        for name in &names {
            let (a, b) = (output(&fine, name), output(&coarse, name));
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{name} at t = {}: {a} vs {b}",
                fine.time()
            );
        }
        largest = largest.max(vector(&fine, "right_end.theta").norm());
    }
    // the run comes near the rotation vector's singular sphere |θ| = 2π
    assert!(
        largest > std::f64::consts::TAU - 0.05,
        "|θ| reached only {largest}"
    );
}

/// The shipped rotor over 0.1 s (the kick and two whirl periods) with error-controlled
/// steps (radau3, tolerance `tol`, atol tol/100, communication every 1 ms) and the given
/// `[solver] error_norm`: disk u3 every ms, and the accepted steps.
fn adaptive_rotor(tol: f64, error_norm: &str) -> (Vec<f64>, usize) {
    let text = std::fs::read_to_string("fmu/Rotor/model.toml").expect("model file");
    let text = text.replace("dt = 1.0e-4", "dt = 1.0e-3").replace(
        "tolerance = 1.0e-8",
        &format!(
            "tolerance = {tol:e}\natol = {:e}\nadaptive = true\nerror_norm = \"{error_norm}\"",
            tol / 100.0
        ),
    );
    let m = model::parse(&text, "rotor.toml", Path::new("fmu/Rotor")).expect("model");
    let mut sim = Simulation::from_model(&m).expect("simulation");
    let u3 = (0..100)
        .map(|_| {
            sim.advance(1e-3).expect("step");
            output(&sim, "disk.u[3]")
        })
        .collect();
    (u3, sim.statistics().expect("dynamic").counters.steps)
}

#[test]
fn both_error_norms_take_about_one_step_per_communication_interval_at_the_same_accuracy() {
    // Reference: fixed steps of 25 µs (the shipped run's dt / 4; its deviation from this
    // over 1 s is 8.8e-7 of the peak, docs/benchmarks.md).
    let reference: Vec<f64> = rotor(2.5e-5, 6, 0.1, &["disk.u[3]"])
        .into_iter()
        .map(|r| r[0])
        .collect();
    let peak = max_abs(&reference);
    let deviation = |u: &[f64]| max_abs_difference(u, &reference) / peak;
    // Measured: 153 steps, deviation 4.5e-6 (over 1 s: 1 213 steps, 1.5e-5). While the Newton
    // test admitted velocity errors of up to κ s_q/h (velocity_weights, src/radau/newton.rs)
    // the estimate measured them: 323 steps, 1.5e-5 (over 1 s: 6 590 steps, 7.4e-5).
    let (state, state_steps) = adaptive_rotor(1e-3, "state");
    // judging velocity errors per step: one step per millisecond, deviation 5.3e-6 (over 1 s:
    // 1 000 steps, 2.0e-5)
    let (disp, disp_steps) = adaptive_rotor(1e-6, "displacements");
    eprintln!(
        "state norm: {state_steps} steps, deviation {:.2e}; displacement norm: {disp_steps} steps, {:.2e}",
        deviation(&state),
        deviation(&disp)
    );
    assert!(deviation(&disp) < 1e-4 && deviation(&state) < 1e-4);
    assert!(
        state_steps <= 200 && disp_steps <= 110,
        "{state_steps} and {disp_steps} steps for 100 communication intervals"
    );
}
