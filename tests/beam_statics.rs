//! Static beam tests against exact and published solutions (docs/accuracy.md, "Statics").

mod common;

use beamfmu::beam::build::{build, Beam};
use beamfmu::beam::equilibrium::{arc_length_path, load_path, StaticBeam};
use beamfmu::beam::output::{pose, OutputTracker};
use beamfmu::model;
use beamfmu::rotation::{from_matrix, to_rotation_vector};
use common::models::Cantilever;
use std::f64::consts::PI;
use std::path::Path;

fn beam_from(text: &str) -> Beam {
    let m = model::parse(text, "test.toml", Path::new(".")).expect("valid model");
    build(&m).expect("beam")
}

/// A cantilever along i1 of length `l` with a diagonal section (EA = GA = `ea`, EI = `ei`
/// about both axes, GJ = `ei`), `n` elements of `order`, clamped at the root, a tip load.
fn cantilever(
    l: f64,
    ea: f64,
    ei: f64,
    n: usize,
    order: usize,
    force: [f64; 3],
    moment: [f64; 3],
) -> String {
    Cantilever {
        name: "Cantilever",
        length: l,
        stiffness: [ea, ea, ea, ei, ei, ei],
        mass: [1.0; 6],
        elements: n,
        order: Some(order),
        force,
        moment: Some(moment),
        solver: None,
    }
    .toml()
}

/// Solves with `steps` load steps; returns the tip pose's (u, rotation vector) continuous
/// along the path, and the tip rotation vector from the tracker.
fn solve(beam: &mut Beam, steps: usize) -> (nalgebra::Vector3<f64>, Vec<f64>) {
    let tracker = OutputTracker::new(beam.sensors.clone(), beam.strain_points.clone());
    let place = beam.sensors[0].1;
    let mut problem = StaticBeam::new(&mut beam.model, tracker, 0.0);
    load_path(&mut problem, steps, 1e-10).expect("converges");
    let last = problem.rows.last().expect("rows").1.clone();
    drop(problem);
    (pose(&beam.model, &place).u, last)
}

#[test]
fn roll_up_of_a_cantilever_by_a_tip_moment() {
    // L = 10, EI = 100, EA·L²/EI = 1e7; M = λ 2π EI / L bends the beam into a circle of
    // radius L/(2πλ): tip displacement (sin(2πλ)/(2πλ) L − L, (1 − cos 2πλ)/(2πλ) L), tip
    // rotation 2πλ (exact). λ = 0.2: (−2.431733, 5.498668); λ = 0.5: (−10, 6.366198);
    // λ = 1: back at the root with rotation 2π; λ = 2 must converge. Tolerance 1e-6·L with
    // 10 cubic elements.
    let (l, ei) = (10.0, 100.0);
    for lambda in [0.2, 0.5, 1.0, 2.0] {
        let m = lambda * 2.0 * PI * ei / l;
        let mut beam = beam_from(&cantilever(l, 1e7, ei, 10, 3, [0.0; 3], [0.0, 0.0, m]));
        let steps = (40.0 * lambda) as usize;
        let (u, out) = solve(&mut beam, steps);
        let a = 2.0 * PI * lambda;
        let (ex, ey) = (l * a.sin() / a - l, l * (1.0 - a.cos()) / a);
        assert!(
            (u[0] - ex).abs() < 1e-6 * l,
            "λ={lambda}: u1 {} vs {ex}",
            u[0]
        );
        assert!(
            (u[1] - ey).abs() < 1e-6 * l,
            "λ={lambda}: u2 {} vs {ey}",
            u[1]
        );
        // theta[3] is the 6th output: continuous, reads 2πλ (2π at λ = 1, 4π at λ = 2); at
        // λ = 2 each cubic element turns by 1.26 rad and the WM interpolation error is 2e-6
        let tol = if lambda > 1.0 { 1e-5 } else { 1e-6 };
        assert!((out[5] - a).abs() < tol, "λ={lambda}: θ3 {} vs {a}", out[5]);
    }
}

#[test]
fn mattiasson_tip_dead_load() {
    // Inextensible cantilever under a tip dead load P, λ = PL²/EI (Mattiasson 1981):
    // horizontal shortening/L, vertical deflection/L, tip rotation. EA·L²/EI = 1e7, 10 cubic
    // elements, reduced quadrature; within 1e-4.
    let table = [
        (1.0, 0.056433, 0.301721, 0.461352),
        (2.0, 0.160642, 0.493457, 0.781750),
        (5.0, 0.387628, 0.713792, 1.215368),
        (10.0, 0.55500, 0.81061, 1.43029),
    ];
    for (lambda, dx, dy, rot) in table {
        let mut beam = beam_from(&cantilever(
            1.0,
            1e7,
            1.0,
            10,
            3,
            [0.0, -lambda, 0.0],
            [0.0; 3],
        ));
        let (u, out) = solve(&mut beam, 10);
        assert!(
            (-u[0] - dx).abs() < 1e-4,
            "λ={lambda}: shortening {}",
            -u[0]
        );
        assert!(
            (-u[1] - dy).abs() < 1e-4,
            "λ={lambda}: deflection {}",
            -u[1]
        );
        assert!(
            (-out[5] - rot).abs() < 1e-4,
            "λ={lambda}: rotation {}",
            -out[5]
        );
    }
}

#[test]
fn one_step_or_twenty_give_the_same_equilibrium() {
    // path independence: the static solution depends on the load only
    let text = cantilever(1.0, 1e5, 1.0, 6, 3, [0.0, -2.0, 0.7], [0.3, 0.0, 0.0]);
    let mut one = beam_from(&text);
    let mut twenty = beam_from(&text);
    let (u1, _) = solve(&mut one, 1);
    let (u20, _) = solve(&mut twenty, 20);
    assert!((u1 - u20).norm() < 1e-10, "{u1} vs {u20}");
    for (a, b) in one.model.state().c.iter().zip(&twenty.model.state().c) {
        assert!((to_rotation_vector(a) - to_rotation_vector(b)).norm() < 1e-10);
    }
}

#[test]
fn rigid_rotation_of_a_deformed_beam_leaves_its_strains_unchanged() {
    // objectivity at the model level: rotate the whole deformed configuration by Q
    let mut beam = beam_from(&cantilever(
        1.0,
        1e5,
        1.0,
        4,
        3,
        [0.0, -3.0, 1.0],
        [0.5, 0.0, 0.0],
    ));
    solve(&mut beam, 5);
    let strains: Vec<_> = (0..4)
        .map(|e| beam.model.section_at(e, 0.3).strain)
        .collect();
    let q_par = beamfmu::rotation::from_rotation_vector(&nalgebra::Vector3::new(0.4, 2.2, -1.0));
    let q = beamfmu::rotation::rotation_matrix(&q_par);
    let mut s = beam.model.state().clone();
    for x in &mut s.x {
        *x = q * *x;
    }
    for c in &mut s.c {
        *c = beamfmu::rotation::compose(&q_par, c);
    }
    beam.model.set_state(s);
    for (e, before) in strains.iter().enumerate() {
        let after = beam.model.section_at(e, 0.3).strain;
        assert!((after - before).norm() < 1e-12 * (1.0 + before.norm()));
    }
}

#[test]
fn mesh_convergence_of_the_mattiasson_case() {
    // λ = 5: the tip deflection error against a fine run of the same model (40 quartic
    // elements) falls with the element count and with the order.
    let tip = |n: usize, order: usize| {
        let mut b = beam_from(&cantilever(
            1.0,
            1e7,
            1.0,
            n,
            order,
            [0.0, -5.0, 0.0],
            [0.0; 3],
        ));
        solve(&mut b, 10).0
    };
    let reference = tip(40, 4);
    let err = |n, p| (tip(n, p) - reference).norm();
    let (e2, e4, e8) = (err(2, 2), err(4, 2), err(8, 2));
    assert!(
        e4 < e2 / 4.0 && e8 < e4 / 4.0,
        "quadratic: {e2:e} {e4:e} {e8:e}"
    );
    let (c2, c4) = (err(2, 3), err(4, 3));
    assert!(c4 < c2 / 8.0, "cubic: {c2:e} {c4:e}");
    assert!(err(4, 3) < err(4, 2) && err(4, 2) < err(4, 1), "order");
}

#[test]
fn paper_arch_limit_load_and_post_buckling_path() {
    // Wang 2015 §3.2, the shipped fmu/CircularArch model: the first limit point of the crown
    // load is 897.0–897.3 (DaDeppo & Schmidt 1975: 897.0, Ibrahimbegović 1995: 897.3); the
    // path continues past it (load decreasing, crown rotating). The shipped crown load (800,
    // below the limit, for the load-controlled FMU) is replaced by the paper's 1000, so that
    // λ = 1 lies beyond the limit and λ = P/1000.
    let mut m = model::load(Path::new("fmu/CircularArch/model.toml")).expect("model");
    assert_eq!(m.loads.len(), 1);
    m.loads[0].force = [0.0, -1000.0, 0.0];
    let mut beam = build(&m).expect("beam");
    let tracker = OutputTracker::new(beam.sensors.clone(), vec![]);
    let mut problem = StaticBeam::new(&mut beam.model, tracker, 0.0);
    let path = arc_length_path(&mut problem, 80, 1e-9).expect("path");
    let first = path.limit_points.first().expect("a limit point");
    let p = 1000.0 * first.lambda();
    assert!(
        (897.0 * 0.999..=897.3 * 1.001).contains(&p),
        "limit load {p}"
    );
    // past the limit: the load has dropped by more than 5 % while the crown keeps moving
    let last = problem.rows.last().expect("rows");
    assert!(last.0 < 0.95 * first.lambda(), "λ at the end {}", last.0);
    let crown_u2 = last.1[1];
    assert!(crown_u2 < -100.0, "crown u2 {crown_u2}");
}

#[test]
fn anisotropic_section_from_the_solver_or_given_directly_gives_the_same_beam() {
    // a layered off-axis orthotropic section: full 6×6 with couplings
    let layered = r#"
[model]
name = "Aniso"
[[material]]
name = "ply"
E = [1.42e11, 9.8e9, 9.8e9]
G = [4.8e9, 6.0e9, 6.0e9]
nu = [0.5, 0.42, 0.42]
rho = 1600.0
[[section]]
name = "s"
element = "Q8"
rectangle = { width = 0.03, nx = 4 }
layers = [ { material = "ply", thickness = 0.01, n = 2, angle = 30.0 },
           { material = "ply", thickness = 0.01, n = 2, angle = -10.0 } ]
[beam]
points = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
elements = 4
order = 3
section = "s"
x2 = [0.0, 1.0, 0.0]
[[support]]
at = "root"
fix = "clamp"
[[load]]
name = "tip"
at = "tip"
force = [100.0, -300.0, 200.0]
moment = [20.0, 0.0, 0.0]
[[sensor]]
name = "tip"
at = "tip"
"#;
    let mut a = beam_from(layered);
    let section = a.section.clone().expect("a beam section");
    let (c, mm) = (section.stiffness, section.mass);
    assert!(
        c[(0, 1)].abs() > 1e-3 * (c[(0, 0)] * c[(1, 1)]).sqrt(),
        "coupled"
    );
    let fmt = |m: &nalgebra::Matrix6<f64>| {
        (0..6)
            .map(|i| {
                format!(
                    "[{}]",
                    (0..6)
                        .map(|j| format!("{:e}", m[(i, j)]))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let direct = layered
        .replace("element = \"Q8\"\nrectangle = { width = 0.03, nx = 4 }\n", "")
        .replace(
            "layers = [ { material = \"ply\", thickness = 0.01, n = 2, angle = 30.0 },\n           { material = \"ply\", thickness = 0.01, n = 2, angle = -10.0 } ]",
            &format!("stiffness = [{}]\nmass = [{}]", fmt(&c), fmt(&mm)),
        );
    let mut b = beam_from(&direct);
    let (ua, _) = solve(&mut a, 5);
    let (ub, _) = solve(&mut b, 5);
    assert!(ua.norm() > 1e-4);
    assert!((ua - ub).norm() < 1e-9 * ua.norm(), "{ua} vs {ub}");
    let ra = to_rotation_vector(&from_matrix(&pose(&a.model, &a.sensors[0].1).rotation));
    let rb = to_rotation_vector(&from_matrix(&pose(&b.model, &b.sensors[0].1).rotation));
    assert!((ra - rb).norm() < 1e-9 * (1.0 + ra.norm()));
}

#[test]
fn uniform_distributed_load_small_deflection() {
    // Euler–Bernoulli cantilever under q per length (small load, q L³/EI = 1e-4; shear
    // flexibility negligible, GA L²/EI = 4e8): tip deflection q L⁴/(8 EI), tip rotation
    // q L³/(6 EI); load on [a, L] only: the full-span deflection minus that of the load on
    // [0, a], q a⁴/(8 EI) + q a³ (L − a)/(6 EI) (superposition).
    let base = cantilever(2.0, 1e9, 10.0, 4, 3, [0.0; 3], [0.0; 3]);
    let with = |span: &str| {
        format!("{base}\n[[distributed_load]]\nname = \"q\"\n{span}force = [0.0, 0.0, -1.25e-4]\n")
    };
    let (l, ei, q): (f64, f64, f64) = (2.0, 10.0, 1.25e-4);
    let mut full = beam_from(&with(""));
    let (u, out) = solve(&mut full, 1);
    let w_tip = q * l.powi(4) / (8.0 * ei);
    assert!(
        (u[2] + w_tip).abs() < 1e-4 * w_tip,
        "tip {} vs {}",
        -u[2],
        w_tip
    );
    // rotation about i2: positive (tip bends down along −i3 for a beam along i1)
    assert!((out[4] - q * l.powi(3) / (6.0 * ei)).abs() < 1e-4 * q * l.powi(3) / (6.0 * ei));
    // load on the outer half only
    let mut half = beam_from(&with("from = { s = 1.0 }\n"));
    let (u, _) = solve(&mut half, 1);
    let a = l / 2.0;
    let w_half = w_tip - q * a.powi(4) / (8.0 * ei) - q * a.powi(3) * (l - a) / (6.0 * ei);
    assert!(
        (u[2] + w_half).abs() < 1e-4 * w_half,
        "tip {} vs {}",
        -u[2],
        w_half
    );
}

#[test]
fn self_weight_of_a_cantilever() {
    // gravity on the beam's own mass m per length: tip deflection m g L⁴ / (8 EI) (small)
    let text = cantilever(2.0, 1e9, 10.0, 4, 3, [0.0; 3], [0.0; 3]).replace(
        "[[sensor]]",
        "[solver]\ngravity = [0.0, 0.0, -1.0e-4]\n[[sensor]]",
    );
    // the section's mass is 1 kg/m (unit mass matrix of `cantilever`)
    let mut beam = beam_from(&text.replace(
        "[solver]\ngravity",
        "[solver]\nanalysis = \"static\"\ngravity",
    ));
    let (u, _) = solve(&mut beam, 1);
    let w = 1.0e-4 * 2.0f64.powi(4) / (8.0 * 10.0);
    assert!((u[2] + w).abs() < 1e-4 * w, "{} vs {w}", -u[2]);
}
