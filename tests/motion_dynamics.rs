//! Motion-driven supports in dynamics: the held dofs follow the inputs `<name>.u[i]`,
//! `.theta[i]` with their rates `.v[i]`, `.omega[i]` and accelerations `.a[i]`, `.alpha[i]`
//! (over each communication step the quadratic of the start values), and the reactions
//! `<name>.F[i]`, `.M[i]` are what the master reads back. Checked against the equivalence of
//! a uniformly accelerated base and gravity, against the modal closed form of a cantilever
//! under base excitation, against a driven revolute joint, and through the directional
//! derivatives (the instantaneous stiffness, damping and mass seen by the master).

use beamfmu::simulation::Simulation;

mod common;
use common::simulation::{index, output, set, simulation};
use std::f64::consts::PI;

/// Bending stiffness EI (N·m²) and mass per length m (kg/m) of the test cantilever; the
/// shear and axial stiffnesses are 1e6 times stiffer, the rotary inertia 1e-6 m·L²: an
/// Euler–Bernoulli beam to about 1e-6.
const EI: f64 = 1e3;
const M: f64 = 1.0;
/// Length (m).
const L: f64 = 1.0;

/// A cantilever along i1 (8 cubic elements), its root support `root` (`root_fix`, lines
/// added after `fix`), a sensor `end` at the tip, radau3 with `dt`, and `extra` lines in
/// `[solver]`.
fn cantilever(root: &str, dt: f64, extra: &str) -> String {
    format!(
        r#"
[model]
name = "BaseExcitation"
[[section]]
name = "s"
stiffness = [[1e9, 0, 0, 0, 0, 0], [0, 1e9, 0, 0, 0, 0], [0, 0, 1e9, 0, 0, 0],
             [0, 0, 0, 1e3, 0, 0], [0, 0, 0, 0, 1e3, 0], [0, 0, 0, 0, 0, 1e3]]
mass = [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0],
        [0, 0, 0, 1e-6, 0, 0], [0, 0, 0, 0, 1e-6, 0], [0, 0, 0, 0, 0, 1e-6]]
[beam]
points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
elements = 8
order = 3
section = "s"
x2 = [0.0, 1.0, 0.0]
[[support]]
name = "root"
at = "root"
fix = "clamp"
{root}
[[sensor]]
name = "end"
at = "tip"
[solver]
analysis = "dynamic"
integrator = "radau3"
dt = {dt}
tolerance = 1e-10
{extra}
"#
    )
}

/// A prescribed base motion u3(t) with its rate and acceleration.
type Motion = dyn Fn(f64) -> [f64; 3];

/// Drives `root.u[3]`, `.v[3]`, `.a[3]` by `motion` at every communication point of `h` up
/// to `t_end` and returns (t, tip u3, root F3) after each step.
fn drive(sim: &mut Simulation, motion: &Motion, h: f64, t_end: f64) -> Vec<[f64; 3]> {
    let steps = (t_end / h).round() as usize;
    let mut out = Vec::new();
    for k in 0..steps {
        let [u, v, a] = motion(k as f64 * h);
        set(sim, "root.u[3]", u);
        set(sim, "root.v[3]", v);
        set(sim, "root.a[3]", a);
        sim.advance(h).unwrap();
        out.push([
            sim.time(),
            output(sim, "end.u[3]"),
            output(sim, "root.F[3]"),
        ]);
    }
    out
}

/// A base accelerating uniformly, u3 = a t²/2, is a fixed base under gravity g3 = −a
/// (translation invariance of the elastic forces, m (ẍ_rel + a) = m (ẍ_rel − g)): the tip's
/// displacement relative to the base agrees with the gravity run to 1e-6 of its peak over
/// 0.2 s (measured 2e-11: the Newton tolerance 1e-10 on the absolute state), the root
/// reaction (∫ m ẍ ds in both cases) to 1e-5 (measured 2e-6: from the integrator's ẏ).
#[test]
fn a_uniformly_accelerated_base_is_gravity() {
    let a = 5.0;
    let mut moving = simulation(&cantilever("motion = \"input\"", 1e-4, ""));
    let mut fixed = simulation(&cantilever("", 1e-4, "gravity = [0.0, 0.0, -5.0]"));
    let h = 1e-3;
    let motion = move |t: f64| [0.5 * a * t * t, a * t, a];
    let driven = drive(&mut moving, &motion, h, 0.2);
    let (mut peak, mut worst, mut peak_f, mut worst_f) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for [t, tip, f] in driven {
        fixed.advance(h).unwrap();
        assert!((fixed.time() - t).abs() < 1e-12);
        let relative = tip - 0.5 * a * t * t;
        let reference = output(&fixed, "end.u[3]");
        peak = peak.max(reference.abs());
        worst = worst.max((relative - reference).abs());
        let f_ref = output(&fixed, "root.F[3]");
        peak_f = peak_f.max(f_ref.abs());
        worst_f = worst_f.max((f - f_ref).abs());
    }
    println!("tip: peak {peak:e}, worst {worst:e}; root F3: peak {peak_f:e}, worst {worst_f:e}");
    // the static deflection under g is m g L⁴/(8 EI) = 6.25e-4: the dynamic peak twice that
    assert!(
        (peak / (2.0 * M * a * L.powi(4) / (8.0 * EI)) - 1.0).abs() < 0.05,
        "{peak}"
    );
    assert!(worst < 1e-6 * peak, "tip: {worst:e} of {peak:e}");
    // the reactions: the integrator's ẏ at the step ends (measured 2e-6)
    assert!(worst_f < 1e-5 * peak_f, "F3: {worst_f:e} of {peak_f:e}");
}

/// β_n L of the clamped-free Euler–Bernoulli beam: the roots of cos β cosh β = −1.
fn cantilever_roots(n: usize) -> Vec<f64> {
    (1..=n)
        .map(|k| {
            // cos β + 1/cosh β = 0, near (k − ½)π
            let mut b = (k as f64 - 0.5) * PI;
            for _ in 0..50 {
                let f = b.cos() + 1.0 / b.cosh();
                let df = -b.sin() - b.sinh() / b.cosh().powi(2);
                b -= f / df;
            }
            b
        })
        .collect()
}

/// Base excitation below the first frequency: the base acceleration ü_b = U Ω² sin Ωt from
/// rest (u_b = U (Ωt − sin Ωt): no jump in velocity or acceleration, which would excite the
/// high modes), Ω = 0.6 ω₁, U = 1 mm, 0.3 s. The tip's displacement relative to the base
/// against the modal closed form of the Euler–Bernoulli cantilever (Clough & Penzien,
/// *Dynamics of Structures*, support excitation): with the modes φ_n normalised to
/// ∫ φ_n² = L, φ_n(L) = 2(−1)ⁿ⁺¹, ∫ φ_n = 2σ_n L/β_n L, the participation Γ_n = 2σ_n/β_n L,
/// σ_n = (sinh β_n L − sin β_n L)/(cosh β_n L + cos β_n L), each modal coordinate solves
/// q̈ + ω_n² q = −Γ_n ü_b from rest:
/// q_n = −Γ_n U Ω²/(ω_n² − Ω²) (sin Ωt − (Ω/ω_n) sin ω_n t). The root reaction is
/// F3 = ∫ m ẍ = m L ü_b + m Σ Γ_n L q̈_n. Twelve modes. The master communicates at every
/// internal step (0.1 ms): the motion is the quadratic of (u, v, a) over each communication
/// step, so at 1 ms its O(U Ω³ H³) jumps at the communication points (5e-8 m) ring the root
/// element, which the tip does not see (3e-4 of its peak) but the reaction does (17 %).
/// The tip agrees to 1e-4 of its peak (measured 5.7e-5), the reaction to 1e-3 (measured
/// 3.5e-4: 8 cubic elements, Radau IIA at dt = 1e-4).
#[test]
fn base_excitation_of_a_cantilever_matches_the_modal_solution() {
    let u0 = 1e-3;
    let w1 = 1.875104068711961f64.powi(2) * (EI / (M * L.powi(4))).sqrt();
    let big_omega = 0.6 * w1;
    let motion = move |t: f64| {
        let (s, c) = (big_omega * t).sin_cos();
        [
            u0 * (big_omega * t - s),
            u0 * big_omega * (1.0 - c),
            u0 * big_omega * big_omega * s,
        ]
    };
    let modes: Vec<(f64, f64)> = cantilever_roots(12)
        .into_iter()
        .map(|b| {
            let sigma = (b.sinh() - b.sin()) / (b.cosh() + b.cos());
            (b * b / (L * L) * (EI / M).sqrt(), 2.0 * sigma / b)
        })
        .collect();
    let closed = |t: f64| {
        let (mut tip, mut force) = (0.0, M * L * motion(t)[2]);
        let wt = big_omega * t;
        for (n, &(w, gamma)) in modes.iter().enumerate() {
            let q = -gamma * u0 * big_omega.powi(2) / (w * w - big_omega * big_omega);
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            tip += 2.0 * sign * q * (wt.sin() - big_omega / w * (w * t).sin());
            let q_ddot = q * (-big_omega * big_omega * wt.sin() + big_omega * w * (w * t).sin());
            force += M * gamma * L * q_ddot;
        }
        (tip, force)
    };
    let mut sim = simulation(&cantilever("motion = \"input\"", 1e-4, ""));
    let (mut peak, mut worst, mut peak_f, mut worst_f) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for [t, tip, f] in drive(&mut sim, &motion, 1e-4, 0.3) {
        let (tip_ref, f_ref) = closed(t);
        let relative = tip - motion(t)[0];
        peak = peak.max(tip_ref.abs());
        worst = worst.max((relative - tip_ref).abs());
        peak_f = peak_f.max(f_ref.abs());
        worst_f = worst_f.max((f - f_ref).abs());
    }
    println!("tip: peak {peak:e}, worst {worst:e}; root F3: peak {peak_f:e}, worst {worst_f:e}");
    assert!(peak > 1e-3, "the response is resonant-amplified: {peak}");
    assert!(worst < 1e-4 * peak, "tip: {worst:e} of {peak:e}");
    assert!(worst_f < 1e-3 * peak_f, "F3: {worst_f:e} of {peak_f:e}");
}

/// A hub turning the beam about i3 through its root, spun up at α = 100 rad/s² for 0.1 s
/// and then held at 10 rad/s: prescribed by the master through `hub.theta[3]`,
/// `.omega[3]`, `.alpha[3]` (the angle, speed and, over each step, the acceleration of the
/// step's middle) it is the same motion as a `[[revolute]]` driven by a speed time law (and
/// a pin at the root): the tip positions agree to 1e-8 of the tip radius over 0.3 s
/// (measured: see the printout; the same equations, the rotation about a fixed axis
/// exactly quadratic in time over each step in both).
#[test]
fn a_prescribed_hub_rotation_is_a_driven_revolute() {
    let law = "time = { table = { t = [0.0, 0.1, 0.3], value = [0.0, 1.0, 1.0] } }";
    let revolute = cantilever("", 1e-4, "").replace(
        "[[support]]\nname = \"root\"\nat = \"root\"\nfix = \"clamp\"\n",
        &format!(
            "[[support]]\nat = \"root\"\nfix = [\"u1\", \"u2\", \"u3\"]\n[[revolute]]\n\
             name = \"drive\"\nat = \"root\"\naxis = [0.0, 0.0, 1.0]\nspeed = 10.0\n{law}\n"
        ),
    );
    let hub =
        cantilever("motion = \"input\"", 1e-4, "").replace("name = \"root\"", "name = \"hub\"");
    let (mut a, mut b) = (simulation(&revolute), simulation(&hub));
    // φ(t): 50 t² up to 0.1 s, then 0.5 + 10 (t − 0.1)
    let phi = |t: f64| {
        if t <= 0.1 {
            [50.0 * t * t, 100.0 * t, 100.0]
        } else {
            [0.5 + 10.0 * (t - 0.1), 10.0, 0.0]
        }
    };
    let h = 1e-3;
    let mut worst = 0.0f64;
    for k in 0..300 {
        let t = k as f64 * h;
        set(&mut b, "hub.theta[3]", phi(t)[0]);
        set(&mut b, "hub.omega[3]", phi(t)[1]);
        set(&mut b, "hub.alpha[3]", phi(t + 0.5 * h)[2]);
        a.advance(h).unwrap();
        b.advance(h).unwrap();
        for i in 1..=3 {
            let name = format!("end.x[{i}]");
            worst = worst.max((output(&a, &name) - output(&b, &name)).abs());
        }
    }
    let turned = output(&b, "end.x[2]").atan2(output(&b, "end.x[1]"));
    println!("worst tip difference {worst:e}, turned {turned} rad");
    // 0.5 + 10·0.2 = 2.5 rad, less the lag of the flexible tip
    assert!((turned - 2.5).abs() < 0.05, "{turned}");
    assert!(worst < 1e-8 * L, "{worst:e}");
}

/// The directional derivatives of a motion-driven support's outputs are the response the
/// master reads after changing an input at a fixed state (`update_feedthrough`): the
/// Jacobian columns of `root.u[3]`, `.v[3]`, `.a[3]`, `.theta[2]`, `.omega[2]`, `.alpha[2]`
/// match central differences (±1e-4 max(1, |u|)) of the outputs to 1e-5 of the column (and
/// the outputs' round-off), on a deflected, moving state.
/// The apparent mass ∂F3/∂a3 lies between 0 and the beam's mass m L = 1 kg (the free dofs
/// follow through the mass coupling only), and ∂(end.u[3])/∂u3 is 0: the tip's state does
/// not move with the root at once.
#[test]
fn motion_derivatives_are_the_response_at_a_fixed_state() {
    let mut sim = simulation(&cantilever("motion = \"input\"", 1e-4, ""));
    let motion = |t: f64| {
        [
            0.01 * (1.0 - (60.0 * t).cos()),
            0.6 * (60.0 * t).sin(),
            36.0 * (60.0 * t).cos(),
        ]
    };
    drive(&mut sim, &motion, 1e-3, 0.02);
    // the inputs at the current time (the base where the last step left it), turning
    let [u, v, a] = motion(sim.time());
    set(&mut sim, "root.u[3]", u);
    set(&mut sim, "root.v[3]", v);
    set(&mut sim, "root.a[3]", a);
    set(&mut sim, "root.omega[2]", 0.5);
    sim.update_feedthrough().unwrap();
    let j = sim.output_input_jacobian().unwrap();
    let inputs = sim.input_names();
    let outputs = sim.output_names();
    for name in [
        "root.u[3]",
        "root.v[3]",
        "root.a[3]",
        "root.theta[2]",
        "root.omega[2]",
        "root.alpha[2]",
    ] {
        let c = index(&inputs, name);
        let u0 = sim.inputs()[c];
        let d = 1e-4 * u0.abs().max(1.0);
        let mut read = |v: f64| {
            sim.set_input(c, v);
            sim.update_feedthrough().unwrap();
            sim.outputs().to_vec()
        };
        let (up, down) = (read(u0 + d), read(u0 - d));
        read(u0);
        let scale = j.column(c).amax().max(1e-12);
        for (k, out) in outputs.iter().enumerate() {
            let fd = (up[k] - down[k]) / (2.0 * d);
            // and the round-off of the outputs (1e-11 relative) over the step
            let noise = 1e-11 * up[k].abs().max(down[k].abs()) / d;
            assert!(
                (j[(k, c)] - fd).abs() < 1e-5 * scale + noise,
                "∂{out}/∂{name}: {} vs central difference {fd}",
                j[(k, c)]
            );
        }
    }
    let mass = j[(index(&outputs, "root.F[3]"), index(&inputs, "root.a[3]"))];
    println!("apparent mass ∂F3/∂a3 = {mass}");
    assert!(mass > 0.0 && mass < M * L, "{mass}");
    assert_eq!(
        j[(index(&outputs, "end.u[3]"), index(&inputs, "root.u[3]"))],
        0.0
    );
}
