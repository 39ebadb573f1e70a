//! The multibody parts of the model file against closed forms: springs between nodes in a
//! frame, torque-driven revolutes, time laws of loads, the start from static equilibrium;
//! and their bad inputs, each reported at its file, line and key.

use beamfmu::model::{self, ModelError};
use beamfmu::simulation::Simulation;
use std::path::Path;

fn parse(text: &str) -> Result<model::Model, ModelError> {
    model::parse(text, "model.toml", Path::new("."))
}

fn simulation(text: &str) -> Simulation {
    Simulation::from_model(&parse(text).expect("model")).expect("simulation")
}

fn output(sim: &Simulation, name: &str) -> f64 {
    let i = sim
        .output_names()
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no output {name}"));
    sim.outputs()[i]
}

fn set_input(sim: &mut Simulation, name: &str, v: f64) {
    let i = sim
        .input_names()
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no input {name}"));
    sim.set_input(i, v);
}

/// Two joint nodes 0.5 m apart, `a` clamped, `b` carrying a body, joined by a spring with
/// extra text.
fn two_nodes(extra: &str) -> String {
    format!(
        r#"
[model]
name = "Pair"
[[node]]
name = "a"
position = [0.0, 0.0, 0.0]
[[node]]
name = "b"
position = [0.5, 0.0, 0.0]
[[support]]
at = {{ node = "a" }}
fix = "clamp"
[[rigid_body]]
name = "mb"
at = {{ node = "b" }}
mass = 2.0
inertia = [0.1, 0.1, 0.1]
[[sensor]]
name = "b"
at = {{ node = "b" }}
{extra}
"#
    )
}

#[test]
fn a_spring_between_nodes_acts_in_its_frame() {
    // frame x1 = i2, x2 = i3 (x3 = i1): stiffness [100, 200, 300] along i2, i3, i1, and
    // [10, 20, 30] about them; a small load on b gives u = F/k per axis and θ = M/k, the
    // latter to first order: the moment is T(ψ)⁻ᵀ K ψ = K ψ + ½ ψ × K ψ + O(ψ²), a relative
    // |ψ|/2 = 5e-6 here
    let spring = r#"
[[spring]]
name = "k"
at = { node = "a" }
to = { node = "b" }
stiffness = [100.0, 200.0, 300.0, 10.0, 20.0, 30.0]
frame = { x1 = [0.0, 2.0, 0.0], x2 = [0.0, 0.0, 1.0] }
[[load]]
name = "p"
at = { node = "b" }
force = [3.0, 1.0, 2.0]
moment = [3.0e-4, 1.0e-4, 2.0e-4]
[solver]
analysis = "static"
"#;
    let mut sim = simulation(&two_nodes(spring));
    sim.advance(0.0).expect("equilibrium");
    for (q, expect, tol) in [("u", 1e-2, 1e-9), ("theta", 1e-5, 1e-5)] {
        for i in 1..=3 {
            let v = output(&sim, &format!("b.{q}[{i}]"));
            assert!((v / expect - 1.0).abs() < tol, "b.{q}[{i}] = {v}");
        }
    }
}

#[test]
fn a_spring_between_nodes_oscillates_at_its_frequency() {
    // b (2 kg, 0.1 kg·m²) on the spring to the clamped a: √(k/m) per axis, eigen-solve
    use beamfmu::beam::{build::build, modes::natural_frequencies};
    let spring = "[[spring]]\nname = \"k\"\nat = { node = \"a\" }\nto = { node = \"b\" }\nstiffness = [800.0, 800.0, 800.0, 10.0, 10.0, 10.0]\n";
    let m = parse(&two_nodes(spring)).expect("model");
    let f = natural_frequencies(&build(&m).expect("beam").model).expect("modes");
    let two_pi = 2.0 * std::f64::consts::PI;
    let (rot, tr) = (
        (10.0f64 / 0.1).sqrt() / two_pi,
        (800.0f64 / 2.0).sqrt() / two_pi,
    );
    for (k, expect) in [rot, rot, rot, tr, tr, tr].iter().enumerate() {
        assert!(
            (f[k] / expect - 1.0).abs() < 1e-9,
            "{k}: {} vs {expect}",
            f[k]
        );
    }
}

/// A free body (inertia 0.5 about i1) on a joint node, with extra text.
fn wheel(extra: &str) -> String {
    format!(
        r#"
[model]
name = "Wheel"
[[node]]
name = "hub"
position = [0.0, 0.0, 0.0]
[[rigid_body]]
name = "wheel"
at = {{ node = "hub" }}
mass = 1.0
inertia = [0.5, 0.2, 0.2]
[[sensor]]
name = "hub"
at = {{ node = "hub" }}
{extra}
[solver]
integrator = "radau3"
dt = 1.0e-2
"#
    )
}

#[test]
fn a_torque_input_spins_up_a_free_revolute() {
    // J = 0.5, τ = 2 (the input, times the table law 1 → 0.5 at t = 0.5 s):
    // ω(t) = τ/J ∫ s = 4 (t − t²/2) for t ≤ 0.5 s; a [[load]] moment about the axis is the
    // same drive. Radau IIA integrates the polynomial exactly.
    let revolute = r#"
[[revolute]]
name = "drive"
at = { node = "hub" }
axis = [1.0, 0.0, 0.0]
torque = 0.0
time = { table = { t = [0.0, 1.0], value = [1.0, 0.0] } }
"#;
    let mut sim = simulation(&wheel(revolute));
    assert_eq!(sim.input_names(), vec!["drive.torque"]);
    set_input(&mut sim, "drive.torque", 2.0);
    sim.advance(0.5).expect("steps");
    let w = 4.0 * (0.5 - 0.125);
    assert!((output(&sim, "hub.omega[1]") - w).abs() < 1e-10);
    assert!(output(&sim, "hub.omega[2]").abs() + output(&sim, "hub.omega[3]").abs() < 1e-12);
    let moment = "[[revolute]]\nname = \"free\"\nat = { node = \"hub\" }\naxis = [1.0, 0.0, 0.0]\n[[load]]\nname = \"m\"\nat = { node = \"hub\" }\nmoment = [2.0, 5.0, 5.0]\n";
    let mut sim = simulation(&wheel(moment));
    sim.advance(0.5).expect("steps");
    // the tilting components are reactions of the revolute
    assert!((output(&sim, "hub.omega[1]") - 2.0).abs() < 1e-10);
    assert!(output(&sim, "hub.omega[2]").abs() + output(&sim, "hub.omega[3]").abs() < 1e-12);
}

#[test]
fn a_driven_revolute_turns_its_node_at_the_speed_law() {
    // speed 3 rad/s times the ramp s = 2t (t ≤ 0.5 s), then 1: φ = 3 t² up to 0.5 s
    let revolute = r#"
[[revolute]]
name = "drive"
at = { node = "hub" }
axis = [0.0, 0.6, 0.8]
speed = 3.0
time = { table = { t = [0.0, 0.5], value = [0.0, 1.0] } }
"#;
    let mut sim = simulation(&wheel(revolute));
    sim.advance(0.4).expect("steps");
    for (i, a) in [0.0, 0.6, 0.8].iter().enumerate() {
        let theta = output(&sim, &format!("hub.theta[{}]", i + 1));
        let omega = output(&sim, &format!("hub.omega[{}]", i + 1));
        assert!((theta - 3.0 * 0.16 * a).abs() < 1e-12, "θ{i} {theta}");
        assert!((omega - 3.0 * 0.8 * a).abs() < 1e-12, "ω{i} {omega}");
    }
}

/// A free point mass of 2 kg on a joint node with a load `p` of `time` law.
fn mass_with_load(time: &str) -> String {
    format!(
        r#"
[model]
name = "Mass"
[[node]]
name = "m"
position = [0.0, 0.0, 0.0]
[[rigid_body]]
name = "m"
at = {{ node = "m" }}
mass = 2.0
inertia = [1.0, 1.0, 1.0]
[[load]]
name = "p"
at = {{ node = "m" }}
force = [1.0, 0.0, 0.0]
time = {time}
[[sensor]]
name = "m"
at = {{ node = "m" }}
[solver]
integrator = "radau3"
dt = 1.0e-3
tolerance = 1e-10
"#
    )
}

#[test]
fn a_load_follows_its_time_law_scaled_by_the_input() {
    // F(t) = F_in sin(20π t) for t ≤ 0.05 s: the momentum gained is
    // F_in ∫ sin = F_in (1 − cos π)/(20π), here with the input F_in = 100 (start value 1)
    let mut sim = simulation(&mass_with_load(
        "{ sine = { frequency = 10.0 }, until = 0.05 }",
    ));
    set_input(&mut sim, "p.F[1]", 100.0);
    sim.advance(0.08).expect("steps");
    let v = 100.0 / 2.0 * 2.0 / (20.0 * std::f64::consts::PI);
    let got = output(&sim, "m.v[1]");
    assert!((got / v - 1.0).abs() < 1e-9, "{got} vs {v}");
    // a table ramp 0 → 1 over 0.1 s, then held: v = F/m (t − 0.05) beyond it, exactly
    let mut sim = simulation(&mass_with_load(
        "{ table = { t = [0.0, 0.1], value = [0.0, 1.0] } }",
    ));
    sim.advance(0.3).expect("steps");
    assert!((output(&sim, "m.v[1]") - 0.5 * 0.25).abs() < 1e-12);
    // and between `from` and `until` a constant 1
    let mut sim = simulation(&mass_with_load("{ from = 0.1, until = 0.2 }"));
    sim.advance(0.3).expect("steps");
    assert!((output(&sim, "m.v[1]") - 0.5 * 0.1).abs() < 1e-12);
}

#[test]
fn a_dynamic_run_starts_from_the_static_equilibrium() {
    // a cantilever under its own weight, EI = 1000, GA = 1e8, m = 1 kg/m, L = 1:
    // w = m g L⁴/(8 EI) + m g L²/(2 GA) (Timoshenko; w/L = 1.2e-3, so the geometric
    // nonlinearity is ~1e-6); starting there it stays at rest
    let text = |initial: &str| {
        format!(
            r#"
[model]
name = "Hanging"
[[section]]
name = "s"
stiffness = [[1e8, 0, 0, 0, 0, 0], [0, 1e8, 0, 0, 0, 0], [0, 0, 1e8, 0, 0, 0],
             [0, 0, 0, 1000, 0, 0], [0, 0, 0, 0, 1000, 0], [0, 0, 0, 0, 0, 1000]]
mass = [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0],
        [0, 0, 0, 1e-6, 0, 0], [0, 0, 0, 0, 1e-6, 0], [0, 0, 0, 0, 0, 1e-6]]
[beam]
points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
elements = 4
section = "s"
x2 = [0.0, 1.0, 0.0]
[[support]]
at = "root"
fix = "clamp"
[[sensor]]
name = "tip"
at = "tip"
{initial}
[solver]
integrator = "radau3"
dt = 1.0e-3
gravity = [0.0, 0.0, -9.81]
tolerance = 1e-10
"#
        )
    };
    let w = 9.81 / (8.0 * 1000.0) + 9.81 / 2e8;
    let mut sim = simulation(&text("[initial]\nstatic_equilibrium = true\n"));
    let u0 = output(&sim, "tip.u[3]");
    sim.advance(0.05).expect("steps");
    let (u, v) = (output(&sim, "tip.u[3]"), output(&sim, "tip.v[3]"));
    eprintln!("static start: u3 {u0:.9e} (w {w:.9e}), after 0.05 s {u:.9e}, v3 {v:.2e}");
    assert!((u0 / -w - 1.0).abs() < 1e-5 && (u / u0 - 1.0).abs() < 1e-9);
    assert!(v.abs() < 1e-9);
    // without it the beam falls from the reference configuration
    let mut sim = simulation(&text(""));
    sim.advance(0.005).expect("steps");
    assert!(output(&sim, "tip.v[3]") < -0.01);
}

/// Parses `text`, expecting an error at the line of `needle` and at `key`, whose message
/// contains `words`.
fn assert_error(text: &str, needle: &str, key: &str, words: &str) {
    let e = parse(text)
        .and_then(|m| Simulation::from_model(&m).map(|_| ()))
        .expect_err("the model should be rejected");
    let line = text[..text.find(needle).unwrap_or_else(|| panic!("{needle}"))]
        .matches('\n')
        .count()
        + 1;
    assert_eq!((e.line, e.key.as_str()), (Some(line), key), "{e}");
    assert!(e.message.contains(words), "{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("model.toml:{line}: {key}: ")),
        "{e}"
    );
}

#[test]
fn bad_multibody_inputs_name_their_key() {
    let good = "[[spring]]\nname = \"k\"\nat = { node = \"a\" }\nto = { node = \"b\" }\nstiffness = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n";
    let pair = |extra: &str| two_nodes(&format!("{good}{extra}[solver]\ndt = 1e-3\n"));
    // unknown node
    let t = two_nodes("[[spring]]\nname = \"k\"\nat = { node = \"a\" }\nto = { node = \"c\" }\nstiffness = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n");
    assert_error(
        &t,
        "to = { node = \"c\" }",
        "spring[1].to.node",
        "unknown node `c`; known: a, b",
    );
    // a spring to itself
    let t = two_nodes("[[spring]]\nname = \"k\"\nat = { node = \"b\" }\nto = { node = \"b\" }\nstiffness = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n");
    assert_error(
        &t,
        "to = { node = \"b\" }",
        "spring[1].to",
        "two different nodes",
    );
    // negative stiffness, diagonal and full
    let t = two_nodes("[[spring]]\nname = \"k\"\nat = { node = \"b\" }\nstiffness = [1.0, -2.0, 1.0, 1.0, 1.0, 1.0]\n");
    assert_error(
        &t,
        "stiffness = [1.0, -2.0",
        "spring[1].stiffness",
        "entry 2 must be ≥ 0",
    );
    let full = "[[spring]]\nname = \"k\"\nat = { node = \"b\" }\nstiffness = [[1, 2, 0, 0, 0, 0], [2, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0], [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]\n";
    assert_error(
        &two_nodes(full),
        "stiffness = [[",
        "spring[1].stiffness",
        "not positive semi-definite",
    );
    // a frame whose x2 lies along x1
    let t = pair("frame = { x1 = [1.0, 0.0, 0.0], x2 = [2.0, 0.0, 0.0] }\n");
    assert_error(&t, "frame =", "spring[1].frame.x2", "parallel to x1");
    // zero axes
    let t = pair("[[revolute]]\nname = \"r\"\nat = { node = \"b\" }\naxis = [0.0, 0.0, 0.0]\n");
    assert_error(
        &t,
        "axis = [0.0, 0.0, 0.0]",
        "revolute[1].axis",
        "zero vector",
    );
    let t = pair("[initial]\nspin = { axis = [0.0, 0.0, 0.0], rate = 1.0 }\n");
    assert_error(&t, "spin =", "initial.spin.axis", "zero vector");
    // speed and torque both, a time law on a free revolute
    let t = pair("[[revolute]]\nname = \"r\"\nat = { node = \"b\" }\naxis = [1.0, 0.0, 0.0]\nspeed = 1.0\ntorque = 2.0\n");
    assert_error(&t, "torque = 2.0", "revolute[1].torque", "not both");
    let t = pair("[[revolute]]\nname = \"r\"\nat = { node = \"b\" }\naxis = [1.0, 0.0, 0.0]\ntime = { until = 1.0 }\n");
    assert_error(&t, "time = { until", "revolute[1].time", "free revolute");
    // a revolute next to a hinge about another axis
    let t = pair("[[support]]\nat = { node = \"b\" }\nfix = \"hinge\"\naxis = [0.0, 1.0, 0.0]\n[[revolute]]\nname = \"r\"\nat = { node = \"b\" }\naxis = [1.0, 0.0, 0.0]\n");
    assert_error(
        &t,
        "at = { node = \"b\" }\naxis = [1.0",
        "revolute[1].at",
        "another basis",
    );
    // time laws: non-monotone table, values missing, empty window, negative frequency
    let load = |time: &str| {
        pair(&format!(
            "[[load]]\nname = \"p\"\nat = {{ node = \"b\" }}\ntime = {time}\n"
        ))
    };
    let t = load("{ table = { t = [0.0, 0.2, 0.1], value = [0.0, 1.0, 2.0] } }");
    assert_error(
        &t,
        "time = {",
        "load[1].time.table.t[3]",
        "times must increase",
    );
    let t = load("{ table = { t = [0.0, 0.2], value = [0.0] } }");
    assert_error(
        &t,
        "time = {",
        "load[1].time.table.value",
        "one value per time",
    );
    let t = load("{ from = 0.3, until = 0.2 }");
    assert_error(&t, "time = {", "load[1].time.until", "after `from`");
    let t = load("{ sine = { frequency = -1.0 } }");
    assert_error(&t, "time = {", "load[1].time.sine.frequency", "≥ 0");
    let t = load("{ sine = { frequency = 1.0 }, table = { t = [0.0], value = [1.0] } }");
    assert_error(&t, "time = {", "load[1].time.table", "not both");
    // a distributed load or a beam station without a beam
    let t = pair("[[distributed_load]]\nname = \"q\"\nfrom = \"root\"\n");
    assert_error(
        &t,
        "[[distributed_load]]",
        "distributed_load[1]",
        "no [beam]",
    );
    let t = pair("[[distributed_load]]\nname = \"q\"\nfrom = { node = \"a\" }\n");
    assert_error(
        &t,
        "from = {",
        "distributed_load[1].from",
        "not a joint node",
    );
    // a dynamic analysis needs mass on the free dofs of joint nodes
    let t = two_nodes(&format!("{good}[[node]]\nname = \"c\"\nposition = [1.0, 0.0, 0.0]\n[[spring]]\nname = \"kc\"\nat = {{ node = \"b\" }}\nto = {{ node = \"c\" }}\nstiffness = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n[solver]\ndt = 1e-3\n"));
    assert_error(
        &t,
        "[[node]]\nname = \"c\"",
        "node[3]",
        "no mass on its free dof u1",
    );
    // names
    let t = two_nodes("[[node]]\nname = \"a\"\nposition = [1.0, 0.0, 0.0]\n");
    assert_error(
        &t,
        "name = \"a\"\nposition = [1.0",
        "node[3].name",
        "duplicate name `a`",
    );
    let t = pair("[[revolute]]\nname = \"p\"\nat = { node = \"b\" }\naxis = [1.0, 0.0, 0.0]\ntorque = 1.0\n[[revolute]]\nname = \"p\"\nat = { node = \"a\" }\naxis = [1.0, 0.0, 0.0]\n");
    assert_error(
        &t,
        "name = \"p\"\nat = { node = \"a\" }",
        "revolute[2].name",
        "duplicate name `p`",
    );
}

#[test]
fn the_dynamic_jacobians_match_finite_differences_with_springs_and_drives() {
    // the shipped rotor (elements, rigid bodies, springs between nodes and to the ground with
    // damping added, a driven and a free revolute) at a perturbed moving state: ∂g/∂y and
    // ∂g/∂ẏ against central differences of the residual, and ∂g/∂ẏ alone (mass_matrix)
    use beamfmu::beam::{build::build, dynamics::BeamDynamics};
    use beamfmu::radau::ImplicitSystem;
    use faer::sparse::SparseColMat;
    let text = std::fs::read_to_string("fmu/Rotor/model.toml").expect("model file");
    let text = text.replace(
        "stiffness = [1.0e6, 1.0e6, 1.0e6, 1.0e4, 1.0e4, 1.0e4]\n",
        "stiffness = [1.0e6, 1.0e6, 1.0e6, 1.0e4, 1.0e4, 1.0e4]\ndamping = [30.0, 20.0, 10.0, 0.3, 0.2, 0.1]\n",
    );
    let m = model::parse(&text, "rotor.toml", Path::new("fmu/Rotor")).expect("model");
    let mut system = BeamDynamics::new(build(&m).expect("beam").model);
    let n = system.dim();
    // a deterministic, irregular state: displacements ~1 mm, rotation increments ~0.01,
    // velocities ~0.1 m/s and ~24 rad/s, rates alike
    let wave = |k: usize, s: f64| s * ((k as f64 * 0.7713).sin() + 0.3 * (k as f64 * 2.31).cos());
    let y: Vec<f64> = (0..n)
        .map(|k| {
            if k < n / 2 {
                wave(k, 1e-3)
            } else {
                wave(k, 5.0)
            }
        })
        .collect();
    let ydot: Vec<f64> = (0..n).map(|k| wave(k + 7, 3.0)).collect();
    let t = 0.013;
    let dense = |a: &SparseColMat<usize, f64>| {
        let mut d = nalgebra::DMatrix::<f64>::zeros(n, n);
        let sym = a.symbolic();
        for j in 0..n {
            for p in sym.col_range(j) {
                d[(sym.row_idx()[p], j)] += a.val()[p];
            }
        }
        d
    };
    let empty = || SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &[]).expect("empty");
    let (mut jy, mut jyd) = (empty(), empty());
    system
        .jacobians(t, &y, &ydot, &mut jy, &mut jyd)
        .expect("jacobians");
    let (jy, jyd) = (dense(&jy), dense(&jyd));
    // M alone (for the consistent ẏ₀, without the dual-number tangents): the same bits
    let mut mass = empty();
    system
        .mass_matrix(t, &y, &ydot, &mut mass)
        .expect("mass matrix");
    assert_eq!(
        dense(&mass),
        jyd,
        "mass_matrix differs from the jacobians' ∂g/∂ẏ"
    );
    let mut residual = |y: &[f64], ydot: &[f64]| {
        let mut g = vec![0.0; n];
        system.residual(t, y, ydot, &mut g).expect("residual");
        g
    };
    for (exact, rates) in [(&jy, false), (&jyd, true)] {
        let mut fd = nalgebra::DMatrix::<f64>::zeros(n, n);
        for j in 0..n {
            // g is affine in ẏ: a large step there keeps the round-off small
            let h =
                if rates { 1e-2 } else { 1e-7 } * (1.0 + if rates { ydot[j] } else { y[j] }.abs());
            let (mut up, mut down) = if rates {
                (ydot.clone(), ydot.clone())
            } else {
                (y.clone(), y.clone())
            };
            up[j] += h;
            down[j] -= h;
            let (gp, gm) = if rates {
                (residual(&y, &up), residual(&y, &down))
            } else {
                (residual(&up, &ydot), residual(&down, &ydot))
            };
            for i in 0..n {
                fd[(i, j)] = (gp[i] - gm[i]) / (2.0 * h);
            }
        }
        let err = (exact - &fd).norm() / exact.norm();
        eprintln!(
            "rotor Jacobian {}: relative error {err:.2e}",
            if rates { "∂g/∂ẏ" } else { "∂g/∂y" }
        );
        assert!(
            err < 1e-6,
            "{}: relative error {err:.2e}",
            if rates { "∂g/∂ẏ" } else { "∂g/∂y" }
        );
    }
}

#[test]
fn a_static_fmu_follows_the_time_law_of_its_load() {
    // analysis = "static": each step solves the equilibrium at the step's end time, the
    // load s(t) F with s a ramp 0 → 1 over 1 s: u = s(t) F / k
    let spring = r#"
[[spring]]
name = "k"
at = { node = "a" }
to = { node = "b" }
stiffness = [100.0, 100.0, 100.0, 10.0, 10.0, 10.0]
[[load]]
name = "p"
at = { node = "b" }
force = [0.0, 2.0, 0.0]
time = { table = { t = [0.0, 1.0], value = [0.0, 1.0] } }
[solver]
analysis = "static"
"#;
    let mut sim = simulation(&two_nodes(spring));
    for (h, t) in [(0.25, 0.25), (0.5, 0.75)] {
        sim.advance(h).expect("equilibrium");
        let u = output(&sim, "b.u[2]");
        assert!((u / (t * 2.0 / 100.0) - 1.0).abs() < 1e-9, "t = {t}: {u}");
    }
    // a repeated step at the same inputs still follows the time
    sim.advance(0.25).expect("equilibrium");
    assert!((output(&sim, "b.u[2]") / 0.02 - 1.0).abs() < 1e-9);
}
