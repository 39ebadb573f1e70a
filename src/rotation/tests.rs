//! Tests of the rotation kernel.
use super::*;

/// xorshift64* generator: deterministic, dependency-free.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    fn vector(&mut self, scale: f64) -> Vector3<f64> {
        Vector3::new(
            self.range(-scale, scale),
            self.range(-scale, scale),
            self.range(-scale, scale),
        )
    }

    fn unit(&mut self) -> Vector3<f64> {
        loop {
            let v = self.vector(1.0);
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v / n;
            }
        }
    }

    /// Angle in (−π, π], with the end point π itself now and then.
    fn angle(&mut self) -> f64 {
        if self.next_u64().is_multiple_of(8) {
            PI
        } else {
            PI - TAU * self.uniform()
        }
    }
}

fn rodrigues(n: &Vector3<f64>, phi: f64) -> Matrix3<f64> {
    let nt = skew(n);
    Matrix3::identity() + nt * phi.sin() + nt * nt * (1.0 - phi.cos())
}

fn same_rotation(c_a: &Vector3<f64>, c_b: &Vector3<f64>, tol: f64) -> bool {
    (rotation_matrix(c_a) - rotation_matrix(c_b)).norm() < tol
}

#[test]
fn skew_and_axial() {
    let mut rng = Rng(1);
    for _ in 0..50 {
        let (v, u) = (rng.vector(3.0), rng.vector(3.0));
        assert!((skew(&v) * u - v.cross(&u)).norm() < 1e-14);
        assert!((axial(&skew(&v)) - v).norm() < 1e-15);
        let m = Matrix3::from_fn(|_, _| rng.range(-1.0, 1.0));
        assert!((axial(&m) - axial(&((m - m.transpose()) * 0.5))).norm() < 1e-15);
    }
}

#[test]
fn rotation_matrix_matches_rodrigues() {
    let mut rng = Rng(2);
    for _ in 0..500 {
        let (n, phi) = (rng.unit(), rng.angle());
        let c = n * (4.0 * (phi / 4.0).tan());
        let r = rotation_matrix(&c);
        assert!((r - rodrigues(&n, phi)).norm() < 1e-12);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-13);
        assert!((r.determinant() - 1.0).abs() < 1e-13);
        assert!((rotation_angle(&c) - phi.abs()).abs() < 1e-12);
    }
    assert_eq!(
        rotation_matrix(&Vector3::<f64>::zeros()),
        Matrix3::identity()
    );
}

#[test]
fn shadow_parameters_are_the_same_rotation() {
    let mut rng = Rng(3);
    for _ in 0..200 {
        let c = rng.unit() * rng.range(0.1, 30.0);
        let cs = -c * (16.0 / c.norm_squared());
        assert!(same_rotation(&c, &cs, 1e-12));
        let r = rescale(&c);
        assert!(r.norm() <= 4.0 + 1e-12);
        assert!(same_rotation(&c, &r, 1e-12));
        let r = rotation_matrix(&c);
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-13);
    }
}

#[test]
fn matrix_round_trip() {
    let mut rng = Rng(4);
    for i in 0..500 {
        let phi = match i % 5 {
            0 => PI - 1e-9 * rng.uniform(),
            1 => PI,
            _ => rng.angle(),
        };
        let c = rng.unit() * (4.0 * (phi / 4.0).tan());
        let r = rotation_matrix(&c);
        let back = from_matrix(&r);
        assert!(back.norm() <= 4.0 + 1e-12);
        assert!((rotation_matrix(&back) - r).norm() < 1e-12);
        if phi.abs() < 3.0 {
            assert!((back - c).norm() < 1e-12);
        }
    }
    // small angles about each axis, and the identity
    for k in 0..3 {
        let c = Vector3::ith(k, 1e-10);
        assert!((from_matrix(&rotation_matrix(&c)) - c).norm() < 1e-20);
    }
    assert_eq!(from_matrix(&Matrix3::identity()), Vector3::zeros());
}

#[test]
fn quaternion_round_trip() {
    let mut rng = Rng(5);
    for _ in 0..300 {
        let (n, phi) = (rng.unit(), rng.angle());
        let c = n * (4.0 * (phi / 4.0).tan());
        let q = to_quaternion(&c);
        let (s, co) = (phi / 2.0).sin_cos();
        let sign = if co < 0.0 { -1.0 } else { 1.0 };
        let expected = [co * sign, n.x * s * sign, n.y * s * sign, n.z * s * sign];
        for k in 0..4 {
            assert!((q[k] - expected[k]).abs() < 1e-12);
        }
        assert!(q[0] >= 0.0);
        assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-14);
        assert!(same_rotation(&from_quaternion(&q), &c, 1e-12));
        let neg = [-q[0], -q[1], -q[2], -q[3]];
        assert!(same_rotation(&from_quaternion(&neg), &c, 1e-12));
        let scaled = [3.0 * q[0], 3.0 * q[1], 3.0 * q[2], 3.0 * q[3]];
        assert!((from_quaternion(&scaled) - from_quaternion(&q)).norm() < 1e-13);
        let qm = quaternion_from_matrix(&rotation_matrix(&c));
        assert!(same_rotation(&from_quaternion(&qm), &c, 1e-12));
        // shadow parameters give the same quaternion (q₀ ≥ 0 convention)
        if c.norm() > 1e-3 && phi.abs() < 3.0 {
            let qs = to_quaternion(&(-c * (16.0 / c.norm_squared())));
            let qc = to_quaternion(&rescale(&c));
            for k in 0..4 {
                assert!((qs[k] - qc[k]).abs() < 1e-12);
            }
        }
    }
    assert_eq!(from_quaternion(&[0.0; 4]), Vector3::zeros());
}

#[test]
fn rotation_vector_round_trip() {
    let mut rng = Rng(6);
    for _ in 0..300 {
        let (n, phi) = (rng.unit(), rng.angle());
        let theta = n * phi;
        let c = from_rotation_vector(&theta);
        assert!((c - n * (4.0 * (phi / 4.0).tan())).norm() < 1e-12);
        assert!((to_rotation_vector(&c) - theta).norm() < 1e-12);
        assert!((rotation_matrix(&c) - rodrigues(&n, phi)).norm() < 1e-12);
        // beyond π: wrapped to the same rotation with |c| ≤ 4
        let big = n * (phi + TAU * rng.range(-3.0, 3.0).round());
        let cb = from_rotation_vector(&big);
        assert!(cb.norm() <= 4.0 + 1e-12);
        assert!((rotation_matrix(&cb) - rodrigues(&n, phi)).norm() < 1e-11);
        let w = wrap_rotation_vector(&big);
        assert!(w.norm() <= PI + 1e-12);
        assert!((rotation_matrix(&from_rotation_vector(&w)) - rodrigues(&n, phi)).norm() < 1e-11);
    }
    // shadow parameters map to angles in (π, 2π)
    let c = Vector3::new(0.0, 0.0, 8.0);
    let t = to_rotation_vector(&c);
    assert!((t.z - 4.0 * 2.0f64.atan()).abs() < 1e-14 && t.z > PI);
    assert!(from_rotation_vector(&Vector3::new(0.0, TAU, 0.0)).norm() < 1e-15);
    let tiny = Vector3::new(1e-12, -2e-12, 3e-13);
    assert!((to_rotation_vector(&from_rotation_vector(&tiny)) - tiny).norm() < 1e-28);
}

#[test]
fn composition_equals_matrix_product() {
    let mut rng = Rng(7);
    let mut passed_pi = 0;
    for _ in 0..1000 {
        let c1 = rng.unit() * (4.0 * (rng.angle() / 4.0).tan());
        let c2 = rng.unit() * (4.0 * (rng.angle() / 4.0).tan());
        let c = compose(&c2, &c1);
        assert!(c.norm() <= 4.0 + 1e-12);
        let r = rotation_matrix(&c2) * rotation_matrix(&c1);
        assert!((rotation_matrix(&c) - r).norm() < 1e-12);
        // the naive (Bauchau, s ≥ 0) formula would exceed |c| = 4 here
        if c0(&c2) * c0(&c1) - c2.dot(&c1) < 0.0 {
            passed_pi += 1;
        }
    }
    assert!(passed_pi > 100, "only {passed_pi} products beyond π");
    // shadow inputs are accepted too
    for _ in 0..100 {
        let c1 = rng.vector(20.0);
        let c2 = rng.vector(20.0);
        let r = rotation_matrix(&c2) * rotation_matrix(&c1);
        let c = compose(&c2, &c1);
        assert!(c.norm() <= 4.0 + 1e-12);
        assert!((rotation_matrix(&c) - r).norm() < 1e-12);
    }
}

#[test]
fn composition_through_pi_about_one_axis() {
    // two rotations of 0.6π about z: the product is 1.2π ≡ −0.8π
    let n = Vector3::z();
    let c1 = from_rotation_vector(&(n * 0.6 * PI));
    let c = compose(&c1, &c1);
    assert!((c - n * (4.0 * (-0.2 * PI).tan())).norm() < 1e-12);
    assert!((rotation_matrix(&c) - rodrigues(&n, 1.2 * PI)).norm() < 1e-12);
}

#[test]
fn relative_and_inverse() {
    let mut rng = Rng(8);
    for _ in 0..300 {
        let ca = rng.unit() * (4.0 * (rng.angle() / 4.0).tan());
        let cb = rng.unit() * (4.0 * (rng.angle() / 4.0).tan());
        let (ra, rb) = (rotation_matrix(&ca), rotation_matrix(&cb));
        assert!((rotation_matrix(&inverse(&ca)) - ra.transpose()).norm() < 1e-13);
        assert!((rotation_matrix(&relative(&ca, &cb)) - ra.transpose() * rb).norm() < 1e-12);
        let ci = compose_inverse(&ca, &cb);
        assert!((rotation_matrix(&ci) - ra * rb.transpose()).norm() < 1e-12);
        let c = compose(&ca, &cb);
        assert!(same_rotation(&relative(&ca, &c), &cb, 1e-12));
        assert!(same_rotation(&compose_inverse(&c, &cb), &ca, 1e-12));
        assert!(relative(&ca, &ca).norm() < 1e-14);
    }
}

/// `axial(Ṙ Rᵀ)` and `axial(Rᵀ Ṙ)` along `c(t) = c + t ċ`, by central differences.
fn fd_angular_velocities(c: &Vector3<f64>, cdot: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let h = 1e-5;
    let rdot = (rotation_matrix(&(c + cdot * h)) - rotation_matrix(&(c - cdot * h))) / (2.0 * h);
    let r = rotation_matrix(c);
    (
        axial(&(rdot * r.transpose())),
        axial(&(r.transpose() * rdot)),
    )
}

#[test]
fn tangent_operator_against_finite_differences() {
    let mut rng = Rng(9);
    for i in 0..300 {
        // include shadow parameters: H holds for every finite c
        let c = rng.unit()
            * if i % 3 == 0 {
                rng.range(4.0, 8.0)
            } else {
                rng.range(0.0, 4.0)
            };
        let cdot = rng.vector(1.0);
        let (w, w_mat) = fd_angular_velocities(&c, &cdot);
        let h = h_matrix(&c);
        assert!((h * cdot - w).norm() < 1e-7 * w.norm());
        assert!((h.transpose() * cdot - w_mat).norm() < 1e-7 * w_mat.norm());
        // material/spatial identity Rᵀ H = Hᵀ
        assert!((rotation_matrix(&c).transpose() * h - h.transpose()).norm() < 1e-13);
    }
    assert_eq!(h_matrix(&Vector3::<f64>::zeros()), Matrix3::identity());
    assert_eq!(h_inverse(&Vector3::zeros()), Matrix3::identity());
}

#[test]
fn tangent_operator_inverse() {
    let mut rng = Rng(10);
    for _ in 0..300 {
        let c = rng.vector(5.0);
        let (h, hi) = (h_matrix(&c), h_inverse(&c));
        assert!((h * hi - Matrix3::identity()).norm() < 1e-13);
        let d = delta(&c);
        assert!((hi - h.transpose() * (d * d / 4.0)).norm() < 1e-13);
    }
}

#[test]
fn h_derivative_against_finite_differences() {
    let mut rng = Rng(11);
    let step = 1e-6;
    for _ in 0..300 {
        let c = rng.vector(4.0);
        let a = rng.vector(2.0);
        let j = h_derivative(&c, &a);
        let fd = (0..3).fold(Matrix3::zeros(), |mut m, k| {
            let e = Vector3::ith(k, step);
            let col = (h_matrix(&(c + e)) * a - h_matrix(&(c - e)) * a) / (2.0 * step);
            m.set_column(k, &col);
            m
        });
        assert!((j - fd).norm() < 1e-7 * fd.norm().max(1e-3));
    }
    // at c = 0: H a = a + ½ c × a + O(c²), so the Jacobian is −ã/2
    let a = Vector3::new(0.3, -1.0, 2.0);
    assert!((h_derivative(&Vector3::zeros(), &a) + skew(&a) * 0.5).norm() < 1e-15);
}

/// Composes `steps` increments of `total/steps` about `n` and checks the unwrapped rotation
/// vector after each one.
fn check_unwrap_about_axis(n: Vector3<f64>, total: f64, steps: usize, spatial: bool) {
    let dphi = total / steps as f64;
    let inc = from_rotation_vector(&(n * dphi));
    let mut c = Vector3::zeros();
    let mut unwrapper = RotationVectorUnwrapper::default();
    let mut prev = Vector3::zeros();
    for k in 1..=steps {
        c = if spatial {
            compose(&inc, &c)
        } else {
            compose(&c, &inc)
        };
        assert!(c.norm() <= 4.0 + 1e-12);
        let theta = unwrapper.update(&c);
        let expected = n * (dphi * k as f64);
        assert!(
            (theta - expected).norm() < 1e-9,
            "step {k}: {theta} vs {expected}"
        );
        // same answer from the matrix
        let tm = unwrap_rotation_vector(&prev, &rotation_matrix(&c));
        assert!((tm - expected).norm() < 1e-9, "step {k} (matrix): {tm}");
        prev = theta;
    }
    assert!((unwrapper.theta().norm() - total.abs()).abs() < 1e-9);
}

#[test]
fn unwrap_continuous_through_pi_and_two_pi() {
    // 300 steps of π/100: lands exactly (up to round-off) on π, 2π and 3π
    check_unwrap_about_axis(Vector3::z(), 3.0 * PI, 300, true);
    check_unwrap_about_axis(Vector3::x(), -3.0 * PI, 300, false);
    let tilted = Vector3::new(1.0, 2.0, -0.5).normalize();
    check_unwrap_about_axis(tilted, 3.0 * PI, 300, true);
    check_unwrap_about_axis(tilted, 3.0 * PI, 301, false);
    check_unwrap_about_axis(-tilted, 4.5 * PI, 997, true);
}

#[test]
fn unwrap_follows_a_random_path() {
    // a wandering path of small spatial increments: the unwrapped vector always represents
    // the current rotation and moves by little at each step (away from |θ| = 2πk)
    let mut rng = Rng(12);
    let drift = Vector3::new(0.02, -0.01, 0.03);
    let mut c = Vector3::zeros();
    let mut u = RotationVectorUnwrapper::new(Vector3::zeros());
    let mut prev = Vector3::zeros();
    let mut longest: f64 = 0.0;
    for _ in 0..2000 {
        let inc = from_rotation_vector(&(drift + rng.vector(0.01)));
        c = compose(&inc, &c);
        let theta = u.update(&c);
        assert!(same_rotation(&from_rotation_vector(&theta), &c, 1e-10));
        let near_singular = (theta.norm() / TAU - (theta.norm() / TAU).round()).abs() < 0.15;
        if !near_singular {
            assert!((theta - prev).norm() < 1.0, "jump {prev} -> {theta}");
        }
        longest = longest.max(theta.norm());
        prev = theta;
    }
    // the path leaves the wrapped range |θ| ≤ π (it passes beside the identity, not through
    // it, so |θ| does not keep growing: there the vector sweeps around the sphere |θ| ≈ 2π)
    assert!(longest > 5.5, "max |θ| = {longest}");
}

#[test]
fn unwrap_recovers_a_wobbling_path() {
    // θ(t) = α(t) n(t) with α: 0 → 3.1π and a slowly precessing axis; the parameters of each
    // sample (|c| ≤ 4, wrapped) are unwrapped back to θ(t). No sample lies within 1e-8 of
    // |θ| = 2π, where the axis of the data is undetermined.
    let steps = 500;
    let mut u = RotationVectorUnwrapper::default();
    for k in 1..=steps {
        let t = k as f64 / steps as f64;
        let n = Vector3::new(1.0, 0.3 * (TAU * t).sin(), 0.2 * (TAU * t).cos()).normalize();
        let theta = n * (3.1 * PI * t);
        let c = from_rotation_vector(&theta);
        assert!(c.norm() <= 4.0 + 1e-12);
        let got = u.update(&c);
        assert!((got - theta).norm() < 1e-9, "step {k}: {got} vs {theta}");
    }
}

/// δθ = T(θ)⁻¹ δψ against central differences of the rotation vector along
/// R(ε) = exp(ε δψ̃) R(θ), for small, medium, beyond-π (unwrapped) angles.
#[test]
fn rotation_vector_increment_matches_finite_differences() {
    let dpsi = Vector3::new(0.3, -0.7, 0.4);
    for theta in [
        Vector3::new(1e-6, 0.0, 2e-6),
        Vector3::new(0.4, 0.9, -0.2),
        Vector3::new(2.0, -1.5, 1.0),
        Vector3::new(0.0, 0.0, 4.5),
    ] {
        let c = from_rotation_vector(&theta);
        let at = |e: f64| {
            let r = compose(&from_rotation_vector(&(dpsi * e)), &c);
            unwrap_parameters(&theta, &r)
        };
        let h = 1e-6;
        let fd = (at(h) - at(-h)) / (2.0 * h);
        let got = rotation_vector_increment(&theta, &dpsi);
        assert!((got - fd).norm() < 1e-8, "θ = {theta}: {got} vs {fd}");
    }
}

#[test]
fn unwrap_of_identity() {
    assert_eq!(
        unwrap_rotation_vector(&Vector3::zeros(), &Matrix3::identity()),
        Vector3::zeros()
    );
    let prev = Vector3::new(0.0, 0.0, TAU + 0.01);
    let t = unwrap_parameters(&prev, &Vector3::zeros());
    assert!((t - Vector3::new(0.0, 0.0, TAU)).norm() < 1e-14);
    let u = RotationVectorUnwrapper::new(prev);
    assert_eq!(u.theta(), prev);
}

#[test]
fn the_series_of_the_conversions_agree_with_the_library_functions_to_an_ulp() {
    // atan(x)/x and tan(x)/x by their series up to x = 1/8, against the library's atan and
    // tan, relative to 1.5 ulp; and the conversions through them stay each other's inverse
    let mut worst: f64 = 0.0;
    for k in 1..=4000 {
        let x = 0.125 * k as f64 / 4000.0;
        let x2 = x * x;
        for (series, exact) in [
            (super::atan_over_x(x2), x.atan() / x),
            (super::tan_over_x(x2), x.tan() / x),
        ] {
            worst = worst.max(((series - exact) / exact).abs());
        }
    }
    assert!(worst < 1.5 * f64::EPSILON, "relative error {worst:e}");
    let theta = Vector3::new(0.3, -0.2, 0.25);
    for s in [1e-12, 1e-6, 1e-3, 0.5, 1.0, 1.2] {
        let t = theta * s;
        let back = to_rotation_vector(&from_rotation_vector(&t));
        assert!(
            (back - t).norm() <= 4.0 * f64::EPSILON * t.norm(),
            "{s}: {back:?}"
        );
    }
}
