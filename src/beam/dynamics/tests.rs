//! Tests of the beam's dynamic system: the chart change of the Newton starting values.
use super::*;
use crate::rotation::compose;
use std::path::Path;

/// The shipped rotor: shaft nodes with three free rotations, the driven revolute's node with
/// none, the free revolute's node with one, about its axis in its own dof basis.
fn rotor() -> BeamDynamics {
    let text = std::fs::read_to_string("fmu/Rotor/model.toml").expect("model file");
    let m = crate::model::parse(&text, "rotor.toml", Path::new("fmu/Rotor")).expect("model");
    BeamDynamics::new(crate::beam::build::build(&m).expect("beam").model)
}

/// A deterministic, irregular vector: rotation increments up to about `scale` rad.
fn wave(n: usize, phase: f64, scale: f64) -> Vec<f64> {
    (0..n)
        .map(|k| scale * ((k as f64 * 0.7713 + phase).sin() + 0.3 * (k as f64 * 2.31).cos()))
        .collect()
}

#[test]
fn rechart_composes_the_rotation_increments_and_subtracts_the_rest() {
    // stages v and end: increments from the start of a step (of later times than end); in the
    // chart of the step's end, each v must be the rotation R(v) R(end)ᵀ, and the positions
    // and velocities v − end. flatten, then rechart, must give exactly that composition.
    let sys = rotor();
    let n = sys.n();
    let stages = [wave(2 * n, 0.0, 0.2), wave(2 * n, 2.1, 0.15)];
    let end = wave(2 * n, 1.3, 0.1);
    let mut ef = end.clone();
    sys.flatten(&mut ef);
    let mut out = Vec::new();
    for v in &stages {
        let mut vf = v.clone();
        sys.flatten(&mut vf);
        out.extend(vf);
    }
    sys.rechart(&ef, &mut out);
    for (v, out) in stages.iter().zip(out.chunks_exact(2 * n)) {
        let (mut composed, mut one_axis) = (0, 0);
        let mut rotation_dofs = Vec::new();
        for (f, b) in sys.model.free.iter().zip(&sys.model.basis) {
            let rot = &f[3..];
            let free = rot.iter().filter(|&&r| r != HELD).count();
            if free == 0 {
                continue;
            }
            rotation_dofs.extend(rot.iter().filter(|&&r| r != HELD));
            let (c, c_end, c_out) = (
                node_rotation(rot, b, v),
                node_rotation(rot, b, &end),
                node_rotation(rot, b, out),
            );
            // R(c_out) R(c_end) = R(c)
            let err = (compose(&c_out, &c_end) - c).norm();
            assert!(err < 1e-15, "node {f:?}: composition off by {err:e}");
            if free == 3 {
                composed += 1;
            } else {
                one_axis += 1;
            }
        }
        assert!(composed > 10 && one_axis == 1, "{composed} {one_axis}");
        for k in (0..2 * n).filter(|k| !rotation_dofs.contains(k)) {
            assert_eq!(out[k], v[k] - end[k], "dof {k}");
        }
    }
}

#[test]
fn flatten_gives_the_rotation_vectors_of_the_rotation_increments() {
    let sys = rotor();
    let v = wave(2 * sys.n(), 0.4, 0.2);
    let mut vf = v.clone();
    sys.flatten(&mut vf);
    let mut rotations = 0;
    for (f, b) in sys.model.free.iter().zip(&sys.model.basis) {
        let rot = &f[3..];
        if rot.iter().all(|&r| r == HELD) {
            continue;
        }
        let (c, theta) = (node_rotation(rot, b, &v), node_rotation(rot, b, &vf));
        assert!((from_rotation_vector(&theta) - c).norm() < 1e-15);
        assert!((to_rotation_vector(&c) - theta).norm() < 1e-15);
        rotations += 1;
    }
    assert!(rotations > 10, "{rotations}");
}

/// tests/models/long_cantilever.toml (P2's section) in `elements` cubic elements, damped,
/// with an off-centre rigid tip body.
fn long_cantilever(elements: usize) -> BeamDynamics {
    let file = std::fs::read_to_string("tests/models/long_cantilever.toml").expect("model file");
    assert!(file.contains("elements = 300\n") && file.trim_end().ends_with("dt = 1.0e-5"));
    let text = file
        .replace("elements = 300\n", &format!("elements = {elements}\n"))
        .replace(
            "\n[solver]\n",
            "\n[[rigid_body]]\nname = \"tip_mass\"\nat = \"tip\"\nmass = 0.5\noffset = [0.0, 0.01, 0.0]\n\n[solver]\n",
        )
        + "\ndamping = { stiffness = 1.0e-5, mass = 0.3 }\n";
    let m = crate::model::parse(&text, "long.toml", Path::new(".")).expect("model");
    let mut sys = BeamDynamics::new(crate::beam::build::build(&m).expect("beam").model);
    sys.set_damping(Damping {
        stiffness: 1.0e-5,
        mass: 0.3,
    });
    sys
}

#[test]
fn two_threads_give_the_residual_and_jacobians_of_one_bit_for_bit() {
    let mut sys = long_cantilever(PARALLEL_ELEMENTS + 7);
    let dim = sys.dim();
    let (y, ydot) = (wave(dim, 0.4, 0.05), wave(dim, 1.9, 3.0));
    let evaluate = |sys: &mut BeamDynamics| {
        let mut g = vec![0.0; dim];
        sys.residual(0.01, &y, &ydot, &mut g).expect("residual");
        let empty = || SparseColMat::<usize, f64>::try_new_from_triplets(dim, dim, &[]);
        let (mut jy, mut jyd) = (empty().expect("matrix"), empty().expect("matrix"));
        sys.jacobians(0.01, &y, &ydot, &mut jy, &mut jyd)
            .expect("jacobians");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        (bits(&g), bits(jy.val()), bits(jyd.val()))
    };
    let one = evaluate(&mut sys);
    assert!(
        one.0.iter().any(|&b| f64::from_bits(b).abs() > 1.0),
        "a residual"
    );
    sys.set_threads(2);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert_eq!(
        sys.parallel.is_some(),
        cores >= 2,
        "a helper on {cores} cores"
    );
    for _ in 0..3 {
        assert!(evaluate(&mut sys) == one, "two threads changed the bits");
    }
    // a beam shorter than the threshold keeps one thread
    let mut short = long_cantilever(PARALLEL_ELEMENTS - 1);
    short.set_threads(2);
    assert!(short.parallel.is_none());
}
