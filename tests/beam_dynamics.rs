//! Beam dynamics against analytic frequencies and the paper's example 1 (docs/accuracy.md,
//! "Dynamics and multibody").

mod common;

use beamfmu::beam::build::build;
use beamfmu::beam::modes::natural_frequencies;
use beamfmu::model;
use beamfmu::simulation::Simulation;
use common::numeric::{max_abs, max_abs_difference};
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

/// max |a − b| / max |a|.
fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    max_abs_difference(a, b) / max_abs(a)
}

#[test]
fn paper_example_1_converges_in_dt_and_in_elements() {
    // The convergence criterion of docs/accuracy.md: u3 at dt and dt/2, max|Δ| / max|u3|
    // ≤ 1e-3 (dt = 1e-5, Radau IIA 2).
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
    // The integrator keeps its Jacobian across communication steps; the state carries it, so
    // a replay (in the same simulation or from bytes in another one) evaluates no extra
    // Jacobian and gives the same bits. Several save points, as whether the Jacobian is due
    // for re-evaluation varies from step to step.
    let m = model::load(Path::new("fmu/LayeredCantilever/model.toml")).expect("model");
    let mut sim = Simulation::from_model(&m).expect("simulation");
    let jacobians = |s: &Simulation| s.counters().expect("dynamic").jacobians;
    for _ in 0..4 {
        sim.advance(1e-4).expect("step");
        let saved = sim.snapshot();
        let bytes = sim.state_to_bytes();
        let before = jacobians(&sim);
        sim.advance(3e-4).expect("step");
        let used = jacobians(&sim) - before;
        let first = sim.outputs().to_vec();
        sim.restore(&saved);
        let before = jacobians(&sim);
        sim.advance(3e-4).expect("step");
        assert_eq!(sim.outputs(), &first[..]);
        assert_eq!(jacobians(&sim) - before, used);
        let mut other = Simulation::from_model(&m).expect("simulation");
        other.state_from_bytes(&bytes).expect("restore");
        let before = jacobians(&other);
        other.advance(3e-4).expect("step");
        assert_eq!(other.outputs(), &first[..]);
        assert_eq!(jacobians(&other) - before, used);
        assert!(other.state_from_bytes(&bytes[..bytes.len() - 16]).is_err());
        sim.restore(&saved);
    }
    // fewer Jacobians than steps: they are reused across steps and communication points
    let c = sim.counters().expect("dynamic");
    assert!(c.jacobians < c.steps / 2, "{c:?}");
}

/// A cantilever along i1 (EI = 100, m = `m` per length, L = 1, 8 cubic elements) with extra
/// model text.
fn light_cantilever(m: f64, extra: &str) -> String {
    format!(
        r#"
[model]
name = "Light"
[[section]]
name = "s"
stiffness = [[1e8, 0, 0, 0, 0, 0], [0, 1e8, 0, 0, 0, 0], [0, 0, 1e8, 0, 0, 0],
             [0, 0, 0, 100, 0, 0], [0, 0, 0, 0, 100, 0], [0, 0, 0, 0, 0, 100]]
mass = [[{m}, 0, 0, 0, 0, 0], [0, {m}, 0, 0, 0, 0], [0, 0, {m}, 0, 0, 0],
        [0, 0, 0, 1e-9, 0, 0], [0, 0, 0, 0, 1e-9, 0], [0, 0, 0, 0, 0, 1e-9]]
[beam]
points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
elements = 8
section = "s"
x2 = [0.0, 1.0, 0.0]
[[sensor]]
name = "tip"
at = "tip"
{extra}
[solver]
dt = 1.0e-3
"#
    )
}

#[test]
fn tip_mass_frequency_matches_rayleigh() {
    // a cantilever carrying a tip mass M: f = √(3EI / ((M + 33/140 m L) L³)) / 2π
    // (Rayleigh, static deflection shape); m L = M/100
    let extra = "[[support]]\nat = \"root\"\nfix = \"clamp\"\n[[rigid_body]]\nname = \"tip_mass\"\nat = \"tip\"\nmass = 5.0\n";
    let f = frequencies(&light_cantilever(0.05, extra));
    let expect = (3.0f64 * 100.0 / (5.0 + 33.0 / 140.0 * 0.05)).sqrt() / (2.0 * PI);
    assert!((f[0] / expect - 1.0).abs() < 1e-3, "{} vs {expect}", f[0]);
}

#[test]
fn a_free_beam_with_a_body_falls_at_g() {
    // no support: under gravity the beam and an offset rigid body translate rigidly,
    // u3 = −g t²/2 (Radau IIA integrates the quadratic exactly); no rotation
    let extra = "[[rigid_body]]\nname = \"b\"\nat = \"tip\"\nmass = 2.0\ninertia = [0.1, 0.2, 0.3]\noffset = [0.1, 0.05, 0.0]\n";
    let text = light_cantilever(1.0, extra)
        .replace("dt = 1.0e-3", "dt = 1.0e-3\ngravity = [0.0, 0.0, -9.81]");
    let m = model::parse(&text, "test.toml", Path::new(".")).expect("model");
    let mut sim = Simulation::from_model(&m).expect("simulation");
    sim.advance(0.1).expect("steps");
    let out = |name: &str| {
        sim.outputs()[sim
            .output_names()
            .iter()
            .position(|n| n == name)
            .expect(name)]
    };
    let t: f64 = 0.1;
    assert!(
        (out("tip.u[3]") + 9.81 * t * t / 2.0).abs() < 1e-9,
        "{}",
        out("tip.u[3]")
    );
    assert!((out("tip.v[3]") + 9.81 * t).abs() < 1e-9);
    assert!((out("tip.a[3]") + 9.81).abs() < 1e-8);
    assert!(
        out("tip.theta[1]").abs() + out("tip.theta[2]").abs() + out("tip.theta[3]").abs() < 1e-9
    );
}

#[test]
fn a_ground_spring_adds_to_the_tip_stiffness() {
    // tip mass M on a cantilever (3EI/L³) and a ground spring k at the tip in parallel:
    // f = √((3EI/L³ + k) / (M + 33/140 m L)) / 2π; the static deflection under P is
    // P / (3EI/L³ + k)
    let extra = "[[support]]\nat = \"root\"\nfix = \"clamp\"\n[[rigid_body]]\nname = \"tip_mass\"\nat = \"tip\"\nmass = 5.0\n[[spring]]\nname = \"k\"\nat = \"tip\"\nstiffness = [0.0, 0.0, 600.0, 0.0, 0.0, 0.0]\n";
    let f = frequencies(&light_cantilever(0.05, extra));
    // bending in the i1–i3 plane feels the spring; the i1–i2 mode does not
    let stiff = (3.0f64 * 100.0 + 600.0) / (5.0 + 33.0 / 140.0 * 0.05);
    let soft = (3.0f64 * 100.0) / (5.0 + 33.0 / 140.0 * 0.05);
    assert!(
        (f[0] / (soft.sqrt() / (2.0 * PI)) - 1.0).abs() < 1e-3,
        "{}",
        f[0]
    );
    assert!(
        (f[1] / (stiff.sqrt() / (2.0 * PI)) - 1.0).abs() < 1e-3,
        "{}",
        f[1]
    );
    let text = light_cantilever(
        0.05,
        &format!("{extra}[[load]]\nname = \"p\"\nat = \"tip\"\nforce = [0.0, 0.0, 0.9]\n"),
    )
    .replace("dt = 1.0e-3", "analysis = \"static\"");
    let m = model::parse(&text, "test.toml", Path::new(".")).expect("model");
    let mut sim = Simulation::from_model(&m).expect("simulation");
    sim.advance(0.0).expect("equilibrium");
    let i = sim
        .output_names()
        .iter()
        .position(|n| n == "tip.u[3]")
        .expect("output");
    let expect = 0.9 / (300.0 + 600.0);
    assert!(
        (sim.outputs()[i] / expect - 1.0).abs() < 1e-3,
        "{}",
        sim.outputs()[i]
    );
}

/// The steel cantilever of [`steel_cantilever`] (L = 1 m, h = 1 cm, 5 cubic elements) with a
/// tip load input and `solver` as its `[solver]` table.
fn steel_with_tip_load(solver: &str) -> Simulation {
    let text = steel_cantilever(1.0, 0.01, 5).replace(
        "[solver]\ndt = 1.0e-4",
        &format!(
            "[[load]]\nname = \"tip\"\nat = \"tip\"\nforce = [0.0, 0.0, 0.0]\n[solver]\n{solver}"
        ),
    );
    let m = model::parse(&text, "test.toml", Path::new(".")).expect("model");
    Simulation::from_model(&m).expect("simulation")
}

fn index_of(names: &[String], name: &str) -> usize {
    names.iter().position(|n| n == name).expect(name)
}

/// Peak-to-peak amplitudes of the oscillation in `u` (sampled every `dt`): each maximum
/// minus the following minimum, extrema refined by a parabola through three samples.
fn peak_to_peak(u: &[f64]) -> Vec<f64> {
    let refine = |i: usize| {
        let (a, b, c) = (u[i - 1], u[i], u[i + 1]);
        let den = a - 2.0 * b + c;
        if den == 0.0 {
            b
        } else {
            b - (a - c) * (a - c) / (8.0 * den)
        }
    };
    let mut out = Vec::new();
    let mut last_max = None;
    for i in 1..u.len() - 1 {
        if u[i] > u[i - 1] && u[i] >= u[i + 1] {
            last_max = Some(refine(i));
        } else if u[i] < u[i - 1] && u[i] <= u[i + 1] {
            if let Some(m) = last_max.take() {
                out.push(m - refine(i));
            }
        }
    }
    out
}

#[test]
fn rayleigh_damping_gives_its_modal_damping_ratio() {
    // ζ₁ = β ω₁/2 + α/(2ω₁) (Rayleigh damping of the first bending mode; ω₁ from the
    // eigen-solve of the same model). The tip is driven at ω₁ for 8 periods (a 0.05 N force
    // held over each 1 ms step: a small, linear response, almost pure first mode), then
    // released; the logarithmic decrement δ of the peak-to-peak amplitude over the next 11
    // periods (least-squares slope of ln A_k) gives ζ = δ/√(4π² + δ²). Within 0.1 % of ζ₁
    // (measured: 5e-5; what is left of the second mode, 6.3 ω₁, perturbs the peaks).
    let text = steel_cantilever(1.0, 0.01, 5);
    let m = model::parse(&text, "test.toml", Path::new(".")).expect("model");
    let omega = 2.0 * PI * natural_frequencies(&build(&m).expect("beam").model).expect("modes")[0];
    let dt = 1e-3;
    for (beta, alpha) in [(2e-4, 0.0), (0.0, 1.0), (1e-4, 0.5)] {
        let mut sim = steel_with_tip_load(&format!(
            "integrator = \"radau3\"\ndt = {dt:e}\ndamping = {{ stiffness = {beta:e}, mass = {alpha:e} }}"
        ));
        let (f3, u3) = (
            index_of(&sim.input_names(), "tip.F[3]"),
            index_of(&sim.output_names(), "tip.u[3]"),
        );
        let period = 2.0 * PI / omega;
        let (drive, free) = ((8.0 * period / dt) as usize, (12.5 * period / dt) as usize);
        let mut u = Vec::with_capacity(free);
        for k in 0..drive + free {
            let force = if k < drive {
                0.05 * (omega * k as f64 * dt).sin()
            } else {
                0.0
            };
            sim.set_input(f3, force);
            sim.advance(dt).expect("step");
            if k >= drive {
                u.push(sim.outputs()[u3]);
            }
        }
        let amp = peak_to_peak(&u);
        assert!(amp.len() >= 11, "{} cycles", amp.len());
        let amp = &amp[..11];
        let n = amp.len() as f64;
        let (sx, sy) = (n * (n - 1.0) / 2.0, amp.iter().map(|a| a.ln()).sum::<f64>());
        let sxx = (0..amp.len()).map(|k| (k * k) as f64).sum::<f64>();
        let sxy = amp
            .iter()
            .enumerate()
            .map(|(k, a)| k as f64 * a.ln())
            .sum::<f64>();
        let delta = -(n * sxy - sx * sy) / (n * sxx - sx * sx);
        let zeta = delta / (4.0 * PI * PI + delta * delta).sqrt();
        let expect = beta * omega / 2.0 + alpha / (2.0 * omega);
        assert!(
            (zeta / expect - 1.0).abs() < 1e-3,
            "β = {beta}, α = {alpha}: ζ = {zeta:.5} vs {expect:.5} (ω₁ = {omega:.3})"
        );
    }
}

#[test]
fn adaptive_steps_follow_fixed_steps_and_replay_bit_identically() {
    // A sudden 0.5 N tip load on the lightly damped steel cantilever (β = 1e-4: the high
    // modes it excites decay), tip u3 at 5 ms communication points over 0.3 s. Reference:
    // Radau IIA(3) at dt = 2e-5. Adaptive steps under tolerance 1e-6, atol 1e-9: 3 stages
    // (RADAU5 estimator) within 2e-6 of the reference peak (measured 2.0e-7) in under a
    // quarter of the steps of the fixed dt = 1e-4 run (measured 501 vs 3000); 2 stages (the
    // embedded estimator of radau/tableau.rs) within 2e-5 (measured 1.8e-6) in fewer steps
    // (measured 2062).
    let damping = "damping = { stiffness = 1.0e-4 }";
    let run = |solver: &str| {
        let mut sim = steel_with_tip_load(&format!("{damping}\n{solver}"));
        let (f3, u3) = (
            index_of(&sim.input_names(), "tip.F[3]"),
            index_of(&sim.output_names(), "tip.u[3]"),
        );
        sim.set_input(f3, 0.5);
        let u: Vec<f64> = (0..60)
            .map(|_| {
                sim.advance(5e-3).expect("step");
                sim.outputs()[u3]
            })
            .collect();
        (u, sim)
    };
    let (reference, _) = run("integrator = \"radau3\"\ndt = 2.0e-5");
    let (_, fixed) = run("integrator = \"radau3\"\ndt = 1.0e-4");
    let fixed_steps = fixed.counters().expect("dynamic").steps;
    for (integrator, bound, fewer) in [("radau3", 2e-6, 4), ("radau2", 2e-5, 1)] {
        let solver = format!(
            "integrator = \"{integrator}\"\nadaptive = true\ntolerance = 1.0e-6\natol = 1.0e-9"
        );
        let (u, sim) = run(&solver);
        let c = sim.counters().expect("dynamic");
        let dev = max_rel_diff(&reference, &u);
        assert!(dev < bound, "{integrator}: deviation {dev:e}, {c:?}");
        assert!(c.steps * fewer < fixed_steps, "{integrator}: {c:?}");
        // rollback and serialization replay the error-controlled steps bit for bit
        let mut sim = steel_with_tip_load(&format!("{damping}\n{solver}"));
        sim.set_input(index_of(&sim.input_names(), "tip.F[3]"), 0.5);
        sim.advance(0.02).expect("step");
        let (saved, bytes) = (sim.snapshot(), sim.state_to_bytes());
        let replay = |s: &mut Simulation| -> Vec<u64> {
            (0..3)
                .flat_map(|_| {
                    s.advance(7e-3).expect("step");
                    s.outputs().iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                })
                .collect()
        };
        let first = replay(&mut sim);
        sim.restore(&saved);
        assert_eq!(replay(&mut sim), first, "{integrator}: rollback");
        let mut other = steel_with_tip_load(&format!("{damping}\n{solver}"));
        other.state_from_bytes(&bytes).expect("restore");
        assert_eq!(replay(&mut other), first, "{integrator}: serialization");
    }
}

/// A communication step within round-off of a multiple of dt takes exactly that multiple
/// (a master counting time in integer nanoseconds sends h a few ulps off a multiple of dt), a
/// step shorter than dt takes one step of its size, and a fixed-step call that would
/// need more than a million internal steps is refused before it starts, the state unchanged.
#[test]
fn sub_steps_are_counted_with_a_round_off_tolerance_and_bounded() {
    let text = steel_cantilever(1.0, 0.01, 2);
    let m = model::parse(&text, "test.toml", Path::new(".")).expect("model");
    let mut sim = Simulation::from_model(&m).expect("simulation");
    let steps = |s: &Simulation| s.counters().expect("dynamic").steps;
    let ulps = |x: f64, k: i64| f64::from_bits((x.to_bits() as i64 + k) as u64);
    for h in [ulps(1e-4, 1), ulps(1e-4, -1), ulps(2e-4, 3), ulps(3e-4, -3)] {
        let before = steps(&sim);
        sim.advance(h).expect("step");
        let expected = (h / 1e-4).round() as usize;
        assert_eq!(steps(&sim) - before, expected, "h = {h:e}");
    }
    let before = steps(&sim);
    sim.advance(3e-5).expect("short step");
    assert_eq!(steps(&sim) - before, 1);
    let (t, bytes) = (sim.time(), sim.state_to_bytes());
    let err = sim.advance(1e3).expect_err("1e7 internal steps");
    assert!(
        err.to_string().contains("exceed the limit of 1000000"),
        "{err}"
    );
    assert_eq!(sim.time(), t);
    assert_eq!(sim.state_to_bytes(), bytes);
}

#[test]
fn the_jacobians_of_every_state_share_one_pattern() {
    // A sudden 200 N tip load on the 1 m, 10 mm steel cantilever (static deflection P L³/(3 EI)
    // = 0.38 m, EI = 175 N·m²): a large-deflection response that re-linearises often. The
    // Jacobians' pattern is the model's, not their values' (an entry zero at rest, as the
    // off-diagonal of H(Δc) = I at Δc = 0, keeps its place), so one symbolic analysis serves
    // the whole run instead of one per Jacobian.
    let mut sim = steel_with_tip_load("dt = 1.0e-4");
    sim.set_input(index_of(&sim.input_names(), "tip.F[3]"), 200.0);
    for _ in 0..20 {
        sim.advance(1e-3).expect("step");
    }
    let u3 = sim.outputs()[index_of(&sim.output_names(), "tip.u[3]")];
    assert!(u3 > 0.1, "a large deflection: {u3}");
    let c = sim.counters().expect("dynamic");
    assert!(c.jacobians >= 10, "{c:?}");
    assert_eq!(c.symbolic, 1, "{c:?}");
}

#[test]
fn a_bar_held_axially_at_one_node_rings_to_twice_its_static_stretch() {
    // A root node with only u1 held keeps its other five dofs (numbered in a row after the
    // held one): the residual's decode must read them by component. A suddenly applied
    // axial tip force F on a bar held axially at the other end stretches it by up to twice
    // δ = F L/EA (undamped, the quarter-period wave 4L/c; c = √(E/ρ)), the transverse dofs
    // staying at rest by symmetry. Cubic elements, radau2 at dt = T/77: the first peak of the
    // mode sum within 4 % of 2δ (measured 2.1 % below).
    let (l, h, e, rho) = (1.0, 0.01, 2.1e11, 7850.0);
    let ea = e * h * h;
    let f = 1e-5 * ea;
    let text = steel_cantilever(l, h, 4)
        .replace("fix = \"clamp\"", "fix = [\"u1\"]")
        .replace(
            "[solver]\ndt = 1.0e-4",
            &format!(
                "[[load]]\nname = \"pull\"\nat = \"tip\"\nforce = [{f}, 0.0, 0.0]\n\
                 [solver]\nintegrator = \"radau2\"\ndt = 1.0e-5"
            ),
        );
    let m = model::parse(&text, "bar.toml", Path::new(".")).expect("model");
    let mut sim = Simulation::from_model(&m).expect("simulation");
    let names = sim.output_names();
    let col = |n: &str| names.iter().position(|x| x == n).expect("output");
    let (u1, u2, u3) = (col("tip.u[1]"), col("tip.u[2]"), col("tip.u[3]"));
    let period = 4.0 * l / (e / rho).sqrt();
    let (mut peak, mut transverse) = (0.0f64, 0.0f64);
    while sim.time() < 0.75 * period {
        sim.advance(1e-5).expect("step");
        let out = sim.outputs();
        peak = peak.max(out[u1]);
        transverse = transverse.max(out[u2].abs()).max(out[u3].abs());
    }
    let delta = f * l / ea;
    assert!(
        (peak / (2.0 * delta) - 1.0).abs() < 0.04,
        "peak {peak} vs 2δ = {}",
        2.0 * delta
    );
    assert!(transverse < 1e-12 * delta, "transverse {transverse}");
}

#[test]
fn a_long_rotor_on_two_threads_gives_the_bits_of_one_and_its_rollback_too() {
    // The shipped rotor (revolute joints, springs, rigid bodies, a drive) with 300 elements:
    // its Newton matrices are long enough to be factored and solved in two halves, on the
    // helper thread with two threads, on the calling thread with one; the same bits either
    // way, and a rollback replays them.
    let text = std::fs::read_to_string("fmu/Rotor/model.toml").expect("rotor model");
    assert!(
        text.contains("\nelements = 6\n")
            && text.contains("\n[solver]\n")
            && !text.contains("threads"),
        "the rotor's element count and solver table"
    );
    let run = |threads: usize| {
        let text = text
            .replace("\nelements = 6\n", "\nelements = 300\n")
            .replace(
                "\n[solver]\n",
                &format!("\n[solver]\nthreads = {threads}\n"),
            );
        let m = model::parse(&text, "rotor300.toml", Path::new("fmu/Rotor")).expect("model");
        let mut sim = Simulation::from_model(&m).expect("simulation");
        sim.advance(1e-3).expect("steps");
        let saved = sim.snapshot();
        sim.advance(1e-3).expect("steps");
        let out = sim.outputs().to_vec();
        sim.restore(&saved);
        sim.advance(1e-3).expect("steps");
        assert_eq!(sim.outputs(), &out[..], "{threads} thread(s): the rollback");
        out
    };
    let one = run(1);
    assert!(one.iter().any(|v| *v != 0.0), "outputs");
    assert_eq!(run(2), one, "two threads changed the bits");
}
