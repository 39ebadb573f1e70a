//! Motion-driven supports (`[[support]] motion = "input"`): the held dofs of a support follow
//! the FMU inputs `<name>.u[i]`, `<name>.theta[i]` and its reaction `<name>.F[i]`,
//! `<name>.M[i]` is what the master reads back (displacement control in statics). Checked
//! against Euler–Bernoulli and the elastica, against the load-controlled run of the same
//! beam, against rigid-body motion, through the limit point of the shipped arch, and the
//! model-file errors.

use beamfmu::model::{self, Model, ModelError};
use beamfmu::simulation::Simulation;
use nalgebra::Vector3;
use std::path::Path;

/// EI of the given section (all bending and torsion stiffnesses), EA = GA = 1e9.
const EI: f64 = 1e3;
const GA: f64 = 1e9;
/// Length of the cantilever.
const L: f64 = 2.0;

/// A straight cantilever along i1 (L = 2, 8 cubic elements, given section EA = GA = 1e9,
/// EI = GJ = 1e3), root clamped (`root`), with `tip` (a support or a load) and a sensor `end`
/// at the tip.
fn cantilever(tip: &str) -> String {
    format!(
        r#"
[model]
name = "MotionCantilever"
[[section]]
name = "s"
stiffness = [[1e9, 0, 0, 0, 0, 0], [0, 1e9, 0, 0, 0, 0], [0, 0, 1e9, 0, 0, 0],
             [0, 0, 0, 1e3, 0, 0], [0, 0, 0, 0, 1e3, 0], [0, 0, 0, 0, 0, 1e3]]
mass = [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0],
        [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]
[beam]
points = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]
elements = 8
order = 3
section = "s"
x2 = [0.0, 1.0, 0.0]
[[support]]
name = "root"
at = "root"
fix = "clamp"
{tip}
[[sensor]]
name = "end"
at = "tip"
[solver]
analysis = "static"
tolerance = 1e-11
"#
    )
}

/// The tip held in u3 only, its displacement the input `tip.u[3]`.
const TIP_MOTION: &str = r#"
[[support]]
name = "tip"
at = "tip"
fix = ["u3"]
motion = "input"
"#;

fn parse(text: &str) -> Result<Model, ModelError> {
    model::parse(text, "motion.toml", Path::new("."))
}

fn simulation(text: &str) -> Simulation {
    Simulation::from_model(&parse(text).unwrap()).unwrap()
}

fn output(sim: &Simulation, name: &str) -> f64 {
    let k = sim
        .output_names()
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no output {name}"));
    sim.outputs()[k]
}

fn input_index(sim: &Simulation, name: &str) -> usize {
    sim.input_names()
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no input {name}"))
}

fn output_index(sim: &Simulation, name: &str) -> usize {
    sim.output_names().iter().position(|n| n == name).unwrap()
}

/// Sets input `name` and solves the equilibrium of the next communication step.
fn step(sim: &mut Simulation, name: &str, value: f64) {
    let i = input_index(sim, name);
    sim.set_input(i, value);
    sim.advance(0.1)
        .unwrap_or_else(|e| panic!("{name} = {value}: {e}"));
}

/// Small prescribed tip deflection δ = 1e-3 L: the reaction is the cantilever's stiffness
/// 3 EI / L³ times δ (Euler–Bernoulli; the Timoshenko shear term changes it by the factor
/// 1/(1 + 3 EI/(GA L²)), 7.5e-7 here, and the geometric nonlinearity by O((δ/L)²) ~ 1e-6),
/// to 1e-4. The directional derivative ∂F3/∂u3 (the tangent stiffness condensed to the
/// driven dof) is the same stiffness to 1e-4, and ∂(end.u[3])/∂u3 = 1 exactly (the tip is
/// the driven node).
#[test]
fn small_tip_deflection_gives_the_cantilever_stiffness() {
    let mut sim = simulation(&cantilever(TIP_MOTION));
    assert_eq!(sim.input_names(), vec!["tip.u[3]".to_string()]);
    let delta = 1e-3 * L;
    step(&mut sim, "tip.u[3]", delta);
    let stiffness = 3.0 * EI / L.powi(3) / (1.0 + 3.0 * EI / (GA * L * L));
    let f = output(&sim, "tip.F[3]");
    println!("F3 = {f}, k δ = {}", stiffness * delta);
    assert!(
        (f / (stiffness * delta) - 1.0).abs() < 1e-4,
        "F3 = {f}, expected {}",
        stiffness * delta
    );
    assert!((output(&sim, "end.u[3]") - delta).abs() < 1e-15);
    // the root carries the opposite force and the moment L F3 about i2 (sign: −L × F)
    // the balance of the discrete equations holds to the residual Newton leaves (measured
    // 5.5e-9 N against F3 = 0.75 N)
    let balance = output(&sim, "root.F[3]") + f;
    assert!(
        balance.abs() < 1e-7 * f.abs(),
        "root F3 + tip F3 = {balance:e}"
    );
    assert!((output(&sim, "root.M[2]") - L * f).abs() < 1e-6 * L * f.abs());
    let j = sim.output_input_jacobian().unwrap();
    let c = input_index(&sim, "tip.u[3]");
    let k = j[(output_index(&sim, "tip.F[3]"), c)];
    println!("dF3/du3 = {k}, 3 EI/L³ = {stiffness}");
    assert!((k / stiffness - 1.0).abs() < 1e-4, "dF3/du3 = {k}");
    assert!((j[(output_index(&sim, "end.u[3]"), c)] - 1.0).abs() < 1e-12);
}

/// Large prescribed tip deflection δ = 0.5 L, reached in 10 communication steps: the
/// reaction P follows the elastica of a cantilever under a vertical tip force (Bisshopp &
/// Drucker 1945: P L²/EI = 2 gives δ/L = 0.49346, 3 gives 0.60325, so δ/L = 0.5 lies in
/// 2.0 < P L²/EI < 2.1), and the load-controlled run of the same beam under the tip force P
/// (solved on its own) deflects back to δ to 1e-6 relative, with the same axial tip
/// displacement. The derivative ∂F3/∂u3 there matches central differences of two solves
/// (±1e-5 L) to 1e-5.
#[test]
fn large_tip_deflection_follows_the_load_controlled_path() {
    let mut sim = simulation(&cantilever(TIP_MOTION));
    let delta = 0.5 * L;
    for k in 1..=10 {
        step(&mut sim, "tip.u[3]", delta * k as f64 / 10.0);
    }
    let p = output(&sim, "tip.F[3]");
    let u1 = output(&sim, "end.u[1]");
    let load_parameter = p * L * L / EI;
    println!("P L²/EI = {load_parameter}, tip u1 = {u1}");
    assert!(
        (2.0..2.1).contains(&load_parameter),
        "P L²/EI = {load_parameter}"
    );
    // tangent stiffness against central differences
    let c = input_index(&sim, "tip.u[3]");
    let j = sim.output_input_jacobian().unwrap();
    let k = j[(output_index(&sim, "tip.F[3]"), c)];
    let h = 1e-3 * L;
    let solved = sim.snapshot();
    let mut side = |s: f64| {
        step(&mut sim, "tip.u[3]", delta + s);
        let f = output(&sim, "tip.F[3]");
        sim.restore(&solved);
        f
    };
    let fd = (side(h) - side(-h)) / (2.0 * h);
    println!("dF3/du3 = {k}, central difference {fd}");
    assert!((k / fd - 1.0).abs() < 1e-5, "dF3/du3 = {k}, FD {fd}");

    let load = format!("\n[[load]]\nname = \"tip\"\nat = \"tip\"\nforce = [0.0, 0.0, {p:e}]\n");
    let mut controlled = simulation(&cantilever(&load));
    controlled.advance(1.0).unwrap();
    let u3 = output(&controlled, "end.u[3]");
    println!("load-controlled tip u3 = {u3} (δ = {delta})");
    assert!((u3 / delta - 1.0).abs() < 1e-6, "u3 = {u3}");
    assert!(
        (output(&controlled, "end.u[1]") - u1).abs() < 1e-6 * L,
        "u1 {} vs {u1}",
        output(&controlled, "end.u[1]")
    );
}

/// A free beam whose root is a motion-driven clamp moves as a rigid body: with u = (0.1,
/// 0.2, −0.3) and θ = (0.3, −0.5, 0.7) the tip is at u + R X_tip (R = exp(θ̃)) and turned by
/// θ, and the reaction vanishes: the moments to 1e-9 of EI/L (the Newton tolerance), the
/// forces to 1e-14 of EA = GA (a few ulps of the strains of the turned beam, e = Λᵀx′ − ī1 with
/// |x′| = 1, times EA: the round-off floor; a non-objective strain would give EA θ² ≈ 1e8 N).
/// The derivatives of the tip position by the rotation inputs, through the tangent operator
/// of the rotation vector, match central differences (±1e-6 rad) to 1e-6.
#[test]
fn driven_clamp_moves_a_free_beam_rigidly() {
    let text = cantilever("").replace(
        "fix = \"clamp\"",
        "fix = \"clamp\"\nmotion = \"input\"\n\
         displacement = [0.1, 0.2, -0.3]\nrotation = [0.3, -0.5, 0.7]",
    );
    let mut sim = simulation(&text);
    let names: Vec<String> = ["u", "theta"]
        .iter()
        .flat_map(|q| (1..=3).map(move |i| format!("root.{q}[{i}]")))
        .collect();
    assert_eq!(sim.input_names(), names);
    sim.advance(0.1).unwrap();
    let u = Vector3::new(0.1, 0.2, -0.3);
    let theta = Vector3::new(0.3, -0.5, 0.7);
    let r = nalgebra::Rotation3::from_scaled_axis(theta);
    let tip = u + r * Vector3::new(L, 0.0, 0.0);
    for a in 0..3 {
        let x = output(&sim, &format!("end.x[{}]", a + 1));
        assert!((x - tip[a]).abs() < 1e-9 * L, "x[{a}] = {x}, {}", tip[a]);
        let th = output(&sim, &format!("end.theta[{}]", a + 1));
        assert!((th - theta[a]).abs() < 1e-9, "theta[{a}] = {th}");
        for (q, bound) in [("F", 1e-14 * GA), ("M", 1e-9 * EI / L)] {
            let v = output(&sim, &format!("root.{q}[{}]", a + 1));
            assert!(v.abs() < bound, "root.{q}[{}] = {v}", a + 1);
        }
    }
    let j = sim.output_input_jacobian().unwrap();
    let h = 1e-6;
    for a in 0..3 {
        let c = input_index(&sim, &format!("root.theta[{}]", a + 1));
        let side = |s: f64| -> Vector3<f64> {
            let mut t = theta;
            t[a] += s;
            let r = nalgebra::Rotation3::from_scaled_axis(t);
            u + r * Vector3::new(L, 0.0, 0.0)
        };
        let fd = (side(h) - side(-h)) / (2.0 * h);
        for b in 0..3 {
            let d = j[(output_index(&sim, &format!("end.x[{}]", b + 1)), c)];
            assert!(
                (d - fd[b]).abs() < 1e-6 * L,
                "d x[{b}] / d theta[{a}] = {d}, FD {}",
                fd[b]
            );
        }
    }
}

/// The shipped CircularArch (Wang 2015 example 2) with its crown under displacement control
/// (tests/models/arch_crown_motion.toml, `press` holding u2 of the crown), stepped as an FMU
/// master would: the crown load P = −press.F[2] rises, peaks at the limit load and falls —
/// the limit point that load control cannot pass. Steps of 2 find the peak; from the step
/// before it the master steps back (a restored snapshot) and crosses it in steps of 0.05,
/// the peak being the vertex of the parabola through the three largest of those samples.
/// It lies in the references' 897.0–897.3 (DaDeppo & Schmidt 1975: 897.0, Ibrahimbegović
/// 1995: 897.3) widened by 1e-3 as in beam_statics.rs, and within 0.01 of the arc-length
/// limit load of the same discrete model, load factor 1.121346 × 800 = 897.077
/// (fmu/CircularArch/README.md; measured 897.0769).
#[test]
fn arch_under_crown_displacement_control_passes_the_limit_point() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/arch_crown_motion.toml");
    let mut sim = Simulation::from_model(&model::load(&path).unwrap()).unwrap();
    let load = |sim: &Simulation| -output(sim, "press.F[2]");
    let coarse = 2.0;
    let mut rising: Vec<(f64, f64)> = vec![(0.0, 0.0)];
    let mut before_peak = sim.snapshot();
    let mut u2 = 0.0;
    loop {
        let previous = sim.snapshot();
        u2 -= coarse;
        step(&mut sim, "press.u[2]", u2);
        let p = load(&sim);
        if p < rising.last().unwrap().1 {
            break;
        }
        rising.push((u2, p));
        before_peak = previous;
        assert!(u2 > -200.0, "no peak up to u2 = {u2}");
    }
    for w in rising.windows(2) {
        assert!(w[1].1 > w[0].1, "not rising: {w:?}");
    }
    // back to the sample before the largest one, across the peak in fine steps
    sim.restore(&before_peak);
    let start = rising[rising.len() - 2].0;
    let fine = 0.05;
    let samples: Vec<(f64, f64)> = (1..=(3.0 * coarse / fine) as usize)
        .map(|k| {
            let u = start - fine * k as f64;
            step(&mut sim, "press.u[2]", u);
            (u, load(&sim))
        })
        .collect();
    let top = samples
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .map(|(i, _)| i)
        .unwrap();
    assert!(top > 0 && top + 1 < samples.len(), "no interior peak");
    let (pm, p0, pp) = (samples[top - 1].1, samples[top].1, samples[top + 1].1);
    // vertex of the parabola through three equally spaced samples
    let limit = p0 + (pp - pm).powi(2) / (8.0 * (2.0 * p0 - pm - pp));
    println!(
        "limit load {limit} at crown u2 ≈ {} (samples {:?})",
        samples[top].0,
        &samples[top - 1..=top + 1]
    );
    assert!(
        (897.0 * 0.999..=897.3 * 1.001).contains(&limit) && (limit - 897.077).abs() < 0.01,
        "limit load {limit}"
    );
    for w in samples[..=top].windows(2) {
        assert!(w[1].1 > w[0].1, "not rising: {w:?}");
    }
    // past the peak the load keeps falling, by more than 10 % at u2 = −120 (the solves fail
    // near −120.4, where P(u2) steepens without bound: most likely the path turns back in
    // u2 there, a snap-back that no displacement control of the crown can pass)
    let mut last = samples.last().unwrap().1;
    let mut u = samples.last().unwrap().0;
    while u > -120.0 {
        u -= 0.5;
        step(&mut sim, "press.u[2]", u);
        let p = load(&sim);
        assert!(p < last, "not falling at u2 = {u}: {p} after {last}");
        last = p;
    }
    println!("P = {last} at u2 = {u}");
    assert!(last < 0.9 * limit, "P = {last}");
}

/// The model-file errors of motion-driven supports, each at its key.
#[test]
fn motion_support_errors_are_located() {
    let base = cantilever(TIP_MOTION);
    let cases = [
        (
            base.replace("name = \"tip\"\nat = \"tip\"\nfix", "at = \"tip\"\nfix"),
            "support[2].motion",
            "needs a `name`",
        ),
        (
            base.replace(
                "motion = \"input\"",
                "motion = \"input\"\ndisplacement = [0.1, 0, 0]",
            ),
            "support[2].displacement[1]",
            "free dof u1",
        ),
        (
            base.replace("fix = [\"u3\"]", "fix = [\"u3\", \"theta1\"]"),
            "support[2].fix",
            "all three",
        ),
        (
            base.replace("fix = [\"u3\"]", "fix = \"hinge\"\naxis = [0.0, 0.0, 1.0]"),
            "support[2].fix",
            "hinge",
        ),
        (
            base.replace("motion = \"input\"", "rotation = [0.0, 0.0, 0.1]"),
            "support[2].rotation",
            "only with `motion",
        ),
        (
            base.replace(
                "motion = \"input\"",
                "motion = \"input\"\ndisplacement = [0, 0, nan]",
            ),
            "support[2].displacement[3]",
            "finite",
        ),
        (
            base.replace("[[sensor]]\nname = \"end\"", "[[sensor]]\nname = \"tip\""),
            "sensor[1].name",
            "would belong both",
        ),
        (
            base.clone() + "[[support]]\nat = \"tip\"\nfix = [\"u2\"]\n",
            "support[3].at",
            "must be the only one",
        ),
    ];
    for (text, key, message) in cases {
        let e = parse(&text)
            .and_then(|m| Simulation::from_model(&m).map(|_| ()))
            .expect_err(key);
        assert_eq!(e.key, key, "{e}");
        assert!(e.message.contains(message), "{e}");
        assert!(e.line.is_some(), "{e}");
    }
    // in a dynamic analysis the support also takes its rates and accelerations
    let dynamic = base.replace("analysis = \"static\"", "analysis = \"dynamic\"\ndt = 1e-3");
    let model = parse(&dynamic).unwrap();
    let sim = Simulation::from_model(&model).unwrap();
    let motion: Vec<String> = sim
        .input_names()
        .into_iter()
        .filter(|n| n.starts_with("tip."))
        .collect();
    assert_eq!(motion, ["tip.u[3]", "tip.v[3]", "tip.a[3]"]);
}

/// The modelDescription.xml of a motion-driven model: the prescribed displacement is an input
/// in metres with the file's start value (here 0: the arch model gives none), the only input,
/// and every output (the reaction included) depends on it (static feedthrough); directional
/// derivatives are provided.
#[test]
fn model_description_declares_the_motion_input_and_its_feedthrough() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/arch_crown_motion.toml");
    let xml = beamfmu::export::package::model_description_of(&path).unwrap();
    let input = xml
        .split("<ScalarVariable ")
        .find(|v| v.starts_with("name=\"press.u[2]\""))
        .expect("the input press.u[2]");
    assert!(input.contains("causality=\"input\""), "{input}");
    assert!(input.contains("<Real unit=\"m\" start=\"0\"/>"), "{input}");
    assert_eq!(xml.matches("causality=\"input\"").count(), 1);
    assert!(xml.contains("providesDirectionalDerivative=\"true\""));
    let outputs = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
    let unknowns = outputs.matches("<Unknown ").count();
    assert!(unknowns > 6, "sensor and reactions: {unknowns}");
    assert_eq!(outputs.matches("dependencies=\"1\"").count(), unknowns);
}

/// `beamfmu static` follows the model's loads, not FMU inputs: a model with a motion-driven
/// support is refused (status 1) with a message naming the support, instead of a load path
/// that silently ignores the prescribed motion.
#[test]
fn the_static_command_refuses_motion_driven_supports() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/arch_crown_motion.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_beamfmu"))
        .arg("static")
        .arg(&path)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("motion-driven support `press`"), "{stderr}");
}
