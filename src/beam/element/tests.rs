//! Tests of the beam element.
use super::*;
use crate::rotation::{from_rotation_vector, rotation_matrix};
use nalgebra::DVector;

/// A tiny deterministic generator (xorshift64*) for reproducible random states.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn vec(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next()) * s
    }
}

fn anisotropic_stiffness() -> Matrix6<f64> {
    // SPD with couplings everywhere: A Aᵀ + diag
    let a = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 * 0.3 - 0.4);
    a * a.transpose() * 50.0
        + Matrix6::from_diagonal(&Vector6::new(1e3, 4e2, 5e2, 80.0, 120.0, 90.0))
}

/// Sectional mass of a section with its mass centre off the reference line.
fn test_mass() -> Matrix6<f64> {
    let (m, d2, d3) = (3.0, 0.05, -0.02);
    let eta = Vector3::new(0.0, m * d2, m * d3);
    let mut mm = Matrix6::zeros();
    mm.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    mm.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&crate::rotation::skew(&eta));
    mm.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&crate::rotation::skew(&eta).transpose());
    mm.fixed_view_mut::<3, 3>(3, 3).copy_from(&Matrix3::new(
        0.02, 0.0, 0.0, 0.0, 0.012, 0.001, 0.0, 0.001, 0.008,
    ));
    mm
}

/// A cubic element on an arc of radius 2 in the x1–x2 plane, 0.8 rad long, twisted frames.
fn curved_element(q: Quadrature) -> (BeamElement, Vec<Vector3<f64>>) {
    let (r, sweep) = (2.0, 0.8);
    let mut x0 = Vec::new();
    let mut frames = Vec::new();
    for i in 0..4 {
        let a = sweep * i as f64 / 3.0;
        x0.push(Vector3::new(r * a.sin(), r * (1.0 - a.cos()), 0.0));
        let t = Vector3::new(a.cos(), a.sin(), 0.0);
        let twist = 0.3 * a;
        let b2 = Vector3::new(-a.sin(), a.cos(), 0.0) * twist.cos() + Vector3::z() * twist.sin();
        frames.push(Matrix3::from_columns(&[t, b2, t.cross(&b2)]));
    }
    (
        BeamElement::new(
            &x0,
            &frames,
            r * sweep,
            (anisotropic_stiffness(), test_mass()),
            q,
        ),
        x0,
    )
}

#[test]
fn lagrange_is_a_partition_of_unity_with_exact_derivatives() {
    for p in 1..=5 {
        let (n, d) = lagrange(p, 0.37);
        assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!(d.iter().sum::<f64>().abs() < 1e-12);
        let h = 1e-6;
        let (np, _) = lagrange(p, 0.37 + h);
        let (nm, _) = lagrange(p, 0.37 - h);
        for i in 0..=p {
            assert!((d[i] - (np[i] - nm[i]) / (2.0 * h)).abs() < 1e-7);
        }
    }
}

#[test]
fn gauss_legendre_integrates_degree_2n_minus_1() {
    for n in 1..=8 {
        let q = gauss_legendre(n);
        let deg = 2 * n - 1;
        let s: f64 = q.iter().map(|&(x, w)| w * x.powi(deg as i32 - 1)).sum();
        let exact = if (deg - 1) % 2 == 0 {
            2.0 / deg as f64
        } else {
            0.0
        };
        assert!((s - exact).abs() < 1e-13, "n={n}");
    }
}

#[test]
fn unloaded_curved_element_is_stress_free() {
    let (el, x0) = curved_element(Quadrature::Full);
    let c = vec![Vector3::zeros(); 4];
    let f = el.internal_forces(NodalState { x: &x0, c: &c });
    assert!(f.iter().all(|v| v.abs() < 1e-10), "{f:?}");
}

#[test]
fn tangent_matches_finite_differences_at_a_random_deformed_state() {
    // relative error < 1e-6
    for q in [Quadrature::Reduced, Quadrature::Full] {
        let (el, x0) = curved_element(q);
        let mut rng = Rng(0x1234_5678_9abc_def1);
        let (x, c) = deformed(&mut rng, &x0, 0.2, 0.8);
        let (_, kt) = el.internal_forces_and_tangent(NodalState { x: &x, c: &c });
        let h = 1e-6;
        let mut fd = DMatrix::zeros(24, 24);
        for j in 0..4 {
            for a in 0..6 {
                let eval = |sign: f64| {
                    let (mut xp, mut cp) = (x.clone(), c.clone());
                    if a < 3 {
                        xp[j][a] += sign * h;
                    } else {
                        let mut d = Vector3::zeros();
                        d[a - 3] = sign * h;
                        cp[j] = compose(&from_rotation_vector(&d), &cp[j]);
                    }
                    el.internal_forces(NodalState { x: &xp, c: &cp })
                };
                let (fp, fm) = (eval(1.0), eval(-1.0));
                for r in 0..24 {
                    fd[(r, 6 * j + a)] = (fp[r] - fm[r]) / (2.0 * h);
                }
            }
        }
        let err = (&kt - &fd).norm() / kt.norm();
        assert!(err < 1e-6, "{q:?}: relative error {err}");
    }
}

/// A random deformed state of the 4-node element with reference positions `x0`: positions
/// moved by up to `dx`, rotations of up to `angle` rad.
fn deformed(
    rng: &mut Rng,
    x0: &[Vector3<f64>],
    dx: f64,
    angle: f64,
) -> (Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
    let x = x0.iter().map(|p| p + rng.vec(dx)).collect();
    let c = (0..4)
        .map(|_| from_rotation_vector(&rng.vec(angle)))
        .collect();
    (x, c)
}

/// Random nodal rates of a 4-node element.
fn random_rates(rng: &mut Rng) -> [Vec<Vector3<f64>>; 4] {
    let mut v = || (0..4).map(|_| rng.vec(1.5)).collect::<Vec<_>>();
    [v(), v(), v(), v()]
}

#[test]
fn dynamic_tangent_matches_finite_differences() {
    // relative error < 1e-6 per block; with stiffness damping only the rate columns are
    // exact (the position columns leave out ∂ε̇/∂q, see DynamicTangent)
    let (el, x0) = curved_element(Quadrature::Reduced);
    let mut rng = Rng(99);
    let (x, c) = deformed(&mut rng, &x0, 0.1, 0.6);
    let [v, w, acc, al] = random_rates(&mut rng);
    for damping in [
        Damping {
            stiffness: 0.0,
            mass: 0.3,
        },
        Damping {
            stiffness: 0.02,
            mass: 0.0,
        },
    ] {
        let f = |x: &[Vector3<f64>], c: &[Vector3<f64>], r: [&[Vector3<f64>]; 4]| {
            let mut out = vec![0.0; 24];
            let rates = NodalRates {
                v: r[0],
                omega: r[1],
                acc: r[2],
                alpha: r[3],
            };
            el.dynamic_forces(NodalState { x, c }, &rates, damping, &mut out);
            out
        };
        let rates = NodalRates {
            v: &v,
            omega: &w,
            acc: &acc,
            alpha: &al,
        };
        let t = el.dynamic_tangent(NodalState { x: &x, c: &c }, &rates, damping);
        let h = 1e-6;
        let (mut fd_pos, mut fd_vel, mut fd_mass) = (
            DMatrix::zeros(24, 24),
            DMatrix::zeros(24, 24),
            DMatrix::zeros(24, 24),
        );
        for j in 0..4 {
            for a in 0..6 {
                let (col, comp) = (6 * j + a, a % 3);
                let diff = |fp: Vec<f64>, fm: Vec<f64>| {
                    DVector::from_fn(24, |r, _| (fp[r] - fm[r]) / (2.0 * h))
                };
                let pos = |sgn: f64| {
                    let (mut xp, mut cp) = (x.clone(), c.clone());
                    if a < 3 {
                        xp[j][comp] += sgn * h;
                    } else {
                        let mut d = Vector3::zeros();
                        d[comp] = sgn * h;
                        cp[j] = compose(&from_rotation_vector(&d), &cp[j]);
                    }
                    f(&xp, &cp, [&v, &w, &acc, &al])
                };
                fd_pos.set_column(col, &diff(pos(1.0), pos(-1.0)));
                let rate = |sgn: f64, second: bool| {
                    let (mut p, mut q) = if second {
                        (acc.clone(), al.clone())
                    } else {
                        (v.clone(), w.clone())
                    };
                    if a < 3 {
                        p[j][comp] += sgn * h;
                    } else {
                        q[j][comp] += sgn * h;
                    }
                    if second {
                        f(&x, &c, [&v, &w, &p, &q])
                    } else {
                        f(&x, &c, [&p, &q, &acc, &al])
                    }
                };
                fd_vel.set_column(col, &diff(rate(1.0, false), rate(-1.0, false)));
                fd_mass.set_column(col, &diff(rate(1.0, true), rate(-1.0, true)));
            }
        }
        let rel = |a: &DMatrix<f64>, b: &DMatrix<f64>| (a - b).norm() / b.norm();
        assert!(rel(&t.velocity, &fd_vel) < 1e-6, "{damping:?}: velocity");
        assert!(rel(&t.mass, &fd_mass) < 1e-6, "{damping:?}: mass");
        if damping.stiffness == 0.0 {
            assert!(rel(&t.position, &fd_pos) < 1e-6, "{damping:?}: position");
        }
    }
}

#[test]
fn strain_rates_vanish_in_rigid_motion() {
    // deformed element moving rigidly: v_i = V + Ω × x_i, ω_i = Ω gives ε̇ = 0 (to
    // round-off), so stiffness-proportional damping does not act; a deformation rate does
    let (el, x0) = curved_element(Quadrature::Reduced);
    let mut rng = Rng(5);
    let (x, c) = deformed(&mut rng, &x0, 0.1, 0.6);
    let (vel, spin) = (Vector3::new(0.3, -2.0, 1.1), Vector3::new(4.0, -1.5, 2.5));
    let v: Vec<_> = x.iter().map(|p| vel + spin.cross(p)).collect();
    let w = vec![spin; 4];
    let zero = vec![Vector3::zeros(); 4];
    let st = NodalState { x: &x, c: &c };
    let rigid = el.strain_rates(
        st,
        &NodalRates {
            v: &v,
            omega: &w,
            acc: &zero,
            alpha: &zero,
        },
    );
    let [vd, wd, _, _] = random_rates(&mut rng);
    let deforming = el.strain_rates(
        st,
        &NodalRates {
            v: &vd,
            omega: &wd,
            acc: &zero,
            alpha: &zero,
        },
    );
    let norm = |e: &[Vector6<f64>]| e[..el.gauss.len()].iter().map(|v| v.norm()).sum::<f64>();
    assert!(norm(&deforming) > 0.1);
    assert!(norm(&rigid) < 1e-11 * norm(&deforming), "{}", norm(&rigid));
}

#[test]
fn inertial_forces_are_linear_in_the_accelerations_through_the_mass_matrix() {
    let (el, x0) = curved_element(Quadrature::Full);
    let mut rng = Rng(7);
    let (x, c) = deformed(&mut rng, &x0, 0.1, 0.6);
    let st = NodalState { x: &x, c: &c };
    let zero = vec![Vector3::zeros(); 4];
    let acc: Vec<Vector3<f64>> = (0..4).map(|_| rng.vec(2.0)).collect();
    let alpha: Vec<Vector3<f64>> = (0..4).map(|_| rng.vec(3.0)).collect();
    let f = el.inertial_forces(st, &zero, &acc, &alpha);
    let m = el.mass_matrix(st);
    let mut q = nalgebra::DVector::zeros(24);
    for i in 0..4 {
        for d in 0..3 {
            q[6 * i + d] = acc[i][d];
            q[6 * i + 3 + d] = alpha[i][d];
        }
    }
    let mq = &m * q;
    for r in 0..24 {
        assert!((mq[r] - f[r]).abs() < 1e-12 * (1.0 + f[r].abs()), "row {r}");
    }
    assert!((&m - m.transpose()).norm() < 1e-12 * m.norm());
    assert!(m.clone().cholesky().is_some());
    // a uniform translational acceleration a of the whole element: Σ forces = m L a
    let a = Vector3::new(0.3, -1.2, 0.7);
    let f = el.inertial_forces(st, &zero, &[a; 4], &zero);
    let total: Vector3<f64> = (0..4)
        .map(|i| Vector3::new(f[6 * i], f[6 * i + 1], f[6 * i + 2]))
        .sum();
    assert!((total - a * (3.0 * 1.6)).norm() < 1e-12);
}

#[test]
fn gyroscopic_moment_of_a_spinning_element() {
    // straight element spinning about its axis at ω with the mass centre on the axis:
    // the gyroscopic terms ω̃ιω vanish for a principal axis and f_I = 0; off-axis mass
    // centre gives the centripetal force m ω² d towards the axis, Σ = m L ω̃ω̃η.
    let x0: Vec<Vector3<f64>> = (0..4)
        .map(|i| Vector3::new(i as f64 / 3.0, 0.0, 0.0))
        .collect();
    let frames = vec![Matrix3::identity(); 4];
    let el = BeamElement::new(
        &x0,
        &frames,
        1.0,
        (anisotropic_stiffness(), test_mass()),
        Quadrature::Full,
    );
    let zero = vec![Vector3::zeros(); 4];
    let w = Vector3::new(5.0, 0.0, 0.0);
    let f = el.inertial_forces(NodalState { x: &x0, c: &zero }, &[w; 4], &zero, &zero);
    let total: Vector3<f64> = (0..4)
        .map(|i| Vector3::new(f[6 * i], f[6 * i + 1], f[6 * i + 2]))
        .sum();
    let eta = Vector3::new(0.0, 3.0 * 0.05, 3.0 * -0.02);
    assert!((total - w.cross(&w.cross(&eta))).norm() < 1e-12);
}

#[test]
fn strains_are_objective_under_rigid_motion() {
    let (el, x0) = curved_element(Quadrature::Reduced);
    let mut rng = Rng(42);
    let (x, c) = deformed(&mut rng, &x0, 0.1, 0.5);
    // superpose a large rigid rotation Q (2.5 rad) and a translation
    let q_par = from_rotation_vector(&Vector3::new(1.0, -2.0, 0.7).normalize().scale(2.5));
    let q = rotation_matrix(&q_par);
    let shift = Vector3::new(3.0, -1.0, 2.0);
    let xq: Vec<Vector3<f64>> = x.iter().map(|p| q * p + shift).collect();
    let cq: Vec<Vector3<f64>> = c.iter().map(|ci| compose(&q_par, ci)).collect();
    for xi in [-0.8, -0.1, 0.45, 1.0] {
        let a = el.section_at(NodalState { x: &x, c: &c }, xi);
        let b = el.section_at(NodalState { x: &xq, c: &cq }, xi);
        assert!(
            (a.strain - b.strain).norm() < 1e-12 * (1.0 + a.strain.norm()),
            "ξ={xi}"
        );
        assert!((q * a.frame - b.frame).norm() < 1e-12);
    }
    // and the internal forces rotate with Q
    let fa = el.internal_forces(NodalState { x: &x, c: &c });
    let fb = el.internal_forces(NodalState { x: &xq, c: &cq });
    for i in 0..8 {
        let va = Vector3::new(fa[3 * i], fa[3 * i + 1], fa[3 * i + 2]);
        let vb = Vector3::new(fb[3 * i], fb[3 * i + 1], fb[3 * i + 2]);
        assert!((q * va - vb).norm() < 1e-9 * (1.0 + va.norm()));
    }
}

#[test]
fn uniform_stretch_and_constant_curvature_are_reproduced() {
    // straight cubic element along x1, length 1
    let x0: Vec<Vector3<f64>> = (0..4)
        .map(|i| Vector3::new(i as f64 / 3.0, 0.0, 0.0))
        .collect();
    let frames = vec![Matrix3::identity(); 4];
    let c_star = Matrix6::from_diagonal(&Vector6::new(100.0, 50.0, 50.0, 3.0, 2.0, 1.0));
    let el = BeamElement::new(
        &x0,
        &frames,
        1.0,
        (c_star, test_mass()),
        Quadrature::Reduced,
    );
    let zero = vec![Vector3::zeros(); 4];
    let stretched: Vec<Vector3<f64>> = x0.iter().map(|p| p * 1.01).collect();
    let s = el.section_at(
        NodalState {
            x: &stretched,
            c: &zero,
        },
        0.3,
    );
    assert!((s.strain - Vector6::new(0.01, 0.0, 0.0, 0.0, 0.0, 0.0)).norm() < 1e-13);
    assert!((s.loads[0] - 1.0).abs() < 1e-12);
    // bend into an arc of curvature κ about x3: x = (sin κs, 1 − cos κs)/κ, R = rot(κ s e3)
    let kap = 0.9;
    let xb: Vec<Vector3<f64>> = (0..4)
        .map(|i| {
            let s = i as f64 / 3.0;
            Vector3::new((kap * s).sin() / kap, (1.0 - (kap * s).cos()) / kap, 0.0)
        })
        .collect();
    let cb: Vec<Vector3<f64>> = (0..4)
        .map(|i| from_rotation_vector(&(Vector3::z() * (kap * i as f64 / 3.0))))
        .collect();
    for xi in [-1.0, 0.0, 0.6] {
        let s = el.section_at(NodalState { x: &xb, c: &cb }, xi);
        // the local WM parameters 4 tan(φ/4) are not linear in s, so a cubic reproduces a
        // constant curvature up to its interpolation error (here 4e-5 relative); the
        // axial strain within the cubic interpolation error of the arc
        assert!((s.strain[5] - kap).abs() < 1e-4 * kap, "κ3 {}", s.strain[5]);
        assert!(s.strain[3].abs() < 1e-12 && s.strain[4].abs() < 1e-12);
        if xi == 0.0 {
            assert!(s.strain.fixed_rows::<3>(0).norm() < 1e-3, "{:?}", s.strain);
        }
    }
}

#[test]
fn node_count_kernels_match_the_generic_loop() {
    // dynamic_forces dispatches linear to quintic elements to kernels unrolled for their node
    // count, the internal and inertial forces with the Gauss points in vector lanes (and to
    // AVX2 code where the processor has it); both the dispatch and the baseline build of the
    // kernels must give the forces of the generic loop over a run-time count to round-off
    // (1e-13 of the largest), for curved, twisted sections with and without an off-centre
    // mass, with and without damping; sextic and higher take the generic loop itself
    let mut rng = Rng(5);
    let centred = {
        let mut m = test_mass();
        m.fixed_view_mut::<3, 3>(3, 0).fill(0.0);
        m.fixed_view_mut::<3, 3>(0, 3).fill(0.0);
        m
    };
    let cases = (2..=7).flat_map(|n| {
        [Quadrature::Reduced, Quadrature::Full]
            .into_iter()
            .flat_map(move |q| {
                [(test_mass(), 0.01), (centred, 0.0)].map(move |(m, b)| (n, q, m, b))
            })
    });
    for (nodes, quadrature, mass, beta) in cases {
        let (length, sweep) = (1.3, 0.7);
        let mut x0 = Vec::new();
        let mut frames = Vec::new();
        for i in 0..nodes {
            let a = sweep * i as f64 / (nodes - 1) as f64;
            x0.push(Vector3::new(a.sin(), 1.0 - a.cos(), 0.1 * a));
            let t = Vector3::new(a.cos(), a.sin(), 0.1).normalize();
            let b2 = Vector3::z().cross(&t).normalize();
            frames.push(Matrix3::from_columns(&[t, b2, t.cross(&b2)]));
        }
        let el = BeamElement::new(
            &x0,
            &frames,
            length,
            (anisotropic_stiffness(), mass),
            quadrature,
        );
        assert_eq!(el.mass_centred(), beta == 0.0);
        let x: Vec<_> = x0.iter().map(|p| p + rng.vec(0.05)).collect();
        let c: Vec<_> = (0..nodes)
            .map(|_| from_rotation_vector(&rng.vec(0.8)))
            .collect();
        let mut v = || (0..nodes).map(|_| rng.vec(1.5)).collect::<Vec<_>>();
        let (v, w, acc, al) = (v(), v(), v(), v());
        let rates = NodalRates {
            v: &v,
            omega: &w,
            acc: &acc,
            alpha: &al,
        };
        let damping = Damping {
            stiffness: beta,
            mass: 0.2,
        };
        let (mut fast, mut generic) = (vec![0.0; 6 * nodes], vec![0.0; 6 * nodes]);
        let mut baseline = vec![0.0; 6 * nodes];
        el.dynamic_forces(NodalState { x: &x, c: &c }, &rates, damping, &mut fast);
        el.dynamic_forces_by_count(NodalState { x: &x, c: &c }, &rates, damping, &mut baseline);
        assert_eq!(fast, baseline, "{nodes} nodes: AVX2 and baseline code");
        el.dynamic_forces_with::<0, 0>(NodalState { x: &x, c: &c }, &rates, damping, &mut generic);
        assert!(generic.iter().all(|f| f.is_finite() && *f != 0.0));
        let scale = generic.iter().fold(0.0f64, |m, f| m.max(f.abs()));
        let dev = fast
            .iter()
            .zip(&generic)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            dev <= 1e-13 * scale,
            "{nodes} nodes, {quadrature:?}, β {beta}: {dev:e} of {scale:e}"
        );
        if nodes > 5 {
            assert_eq!(fast, generic, "{nodes} nodes: the generic loop");
        }
    }
}
