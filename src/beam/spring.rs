//! Concentrated springs and dampers between two nodes, or between a node and the ground,
//! with 6×6 stiffness and damping matrices in a spring frame carried by the first end;
//! objective (a rigid motion of both ends stores no energy and gives no force).
//!
//! Ends a, b: positions x_a, x_b, rotations R_a, R_b (from the reference frames), velocities
//! v, spatial angular velocities ω. The ground as end a is fixed at b's reference position
//! with R_a = I. The spring frame is E0 (columns) in the reference configuration and
//! Λ_a = R_a E0 in the current one; d = x_b − x_a, d0 its reference value. Generalized
//! strains and rates, components in Λ_a:
//!   e_t = Λ_aᵀ d − E0ᵀ d0,           ė_t = Λ_aᵀ (v_b − v_a − ω_a × d),
//!   ψ   = rotvec(Λ_aᵀ Λ_b),          ψ̇   = T(ψ)⁻¹ Λ_aᵀ (ω_b − ω_a),
//! where rotvec(Λ_aᵀ Λ_b) = E0ᵀ rotvec(R_aᵀ R_b), R_aᵀ R_b from the Wiener–Milenković
//! relative rotation (`rotation::relative`), and T(ψ)⁻¹ = I − ½ψ̃ + g(φ) ψ̃²,
//! g = (1 − (φ/2) cot(φ/2))/φ², φ = |ψ|, maps the spatial increment δφ of Λ_aᵀΛ_b
//! (exp(δφ̃) Λ_aᵀΛ_b) to δψ. Sectional-like loads [N; M] = K [e_t; ψ] + C [ė_t; ψ̇] give, by
//! virtual work with spatial increments δθ (R ← exp(δθ̃) R), the forces on the ends
//!   b: f = n,  m = μ;    a: f = −n,  m = −μ + n × d,    n = Λ_a N,  μ = Λ_a T(ψ)⁻ᵀ M.
//! The elastic part derives from the energy ½ [e_t; ψ]ᵀ K [e_t; ψ] (K symmetric); meant for
//! relative rotations below π (ψ jumps there). The tangents are the exact derivatives of
//! these forces by forward-mode automatic differentiation.
//!
//! A spring to the ground with the identity frame is the diagonal ground spring of the
//! contract's style: force K_u u + C_u u̇, moment T(θ)⁻ᵀ (K_θ θ + C_θ θ̇), θ the node's rotation
//! vector (the moment is K_θ θ for a rotation about one axis or an isotropic K_θ).

use crate::rotation::{compose, relative, rotation_matrix, skew};
use nalgebra::{Matrix3, Matrix6, RealField, SMatrix, Vector3, Vector6};
use num_dual::Dual64;

/// The kinematic state of one end of a spring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndState<T: RealField + Copy> {
    /// Position.
    pub x: Vector3<T>,
    /// Rotation from the reference (WM parameters).
    pub c: Vector3<T>,
    /// Velocity.
    pub v: Vector3<T>,
    /// Spatial angular velocity.
    pub w: Vector3<T>,
}

impl EndState<f64> {
    fn lift(&self) -> EndState<Dual64> {
        let l = |v: &Vector3<f64>| v.map(Dual64::from_re);
        EndState {
            x: l(&self.x),
            c: l(&self.c),
            v: l(&self.v),
            w: l(&self.w),
        }
    }
}

/// A spring and damper between node `a` (or the ground) and node `b`.
#[derive(Clone, Debug, PartialEq)]
pub struct SpringPart {
    /// First end; `None` is the ground.
    pub a: Option<usize>,
    /// Second end.
    pub b: usize,
    /// Spring frame E0 (orthonormal columns), reference configuration.
    pub frame: Matrix3<f64>,
    /// Reference offset d0 = x_b0 − x_a0 (zero to the ground).
    pub offset: Vector3<f64>,
    /// Stiffness K (symmetric), order [e_t, ψ] in the spring frame.
    pub stiffness: Matrix6<f64>,
    /// Damping C.
    pub damping: Matrix6<f64>,
}

/// 12 × 12 derivatives of the end forces [f_a, m_a, f_b, m_b].
pub type SpringTangent = SMatrix<f64, 12, 12>;

fn k<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

/// Rotation vector of WM parameters, θ = c · 4 atan(|c|/4)/|c| (series near 0, so that dual
/// numbers stay finite at c = 0).
fn rotation_vector<T: RealField + Copy>(c: &Vector3<T>) -> Vector3<T> {
    let x2 = c.norm_squared() / k(16.0);
    let factor = if x2 < k(1e-6) {
        T::one() - x2 / k(3.0) + x2 * x2 / k(5.0) - x2 * x2 * x2 / k(7.0)
    } else {
        let x = x2.sqrt();
        x.atan() / x
    };
    c * factor
}

/// T(ψ)⁻¹ = I − ½ψ̃ + g ψ̃², g = (1 − (φ/2) cot(φ/2))/φ² (series below φ = 1e-2).
fn tangent_inverse<T: RealField + Copy>(psi: &Vector3<T>) -> Matrix3<T> {
    let p2 = psi.norm_squared();
    let g = if p2 < k(1e-4) {
        k::<T>(1.0 / 12.0) + p2 / k(720.0) + p2 * p2 / k(30240.0) + p2 * p2 * p2 / k(1_209_600.0)
    } else {
        let half = p2.sqrt() / k(2.0);
        (T::one() - half / half.tan()) / p2
    };
    let s = skew(psi);
    Matrix3::<T>::identity() - s / k::<T>(2.0) + s * s * g
}

impl SpringPart {
    /// Whether the rotational strains enter (K or C has a nonzero entry in a rotation row or
    /// column); a purely translational spring skips them.
    fn rotational(&self) -> bool {
        (0..6).any(|i| {
            (3..6).any(|j| {
                self.stiffness[(i, j)] != 0.0
                    || self.stiffness[(j, i)] != 0.0
                    || self.damping[(i, j)] != 0.0
                    || self.damping[(j, i)] != 0.0
            })
        })
    }

    /// End forces [f_a, m_a, f_b, m_b] (resisting, as internal forces) in any scalar type.
    fn forces_generic<T: RealField + Copy>(&self, a: &EndState<T>, b: &EndState<T>) -> [T; 12] {
        let e0 = self.frame.map(k::<T>);
        let lam_a = rotation_matrix(&a.c) * e0;
        let d = b.x - a.x;
        let e_t = lam_a.transpose() * d - e0.transpose() * self.offset.map(k::<T>);
        let e_t_dot = lam_a.transpose() * (b.v - a.v - a.w.cross(&d));
        let (psi, psi_dot, tinv) = if self.rotational() {
            let psi = e0.transpose() * rotation_vector(&relative(&a.c, &b.c));
            let tinv = tangent_inverse(&psi);
            (psi, tinv * (lam_a.transpose() * (b.w - a.w)), tinv)
        } else {
            (Vector3::zeros(), Vector3::zeros(), Matrix3::identity())
        };
        let strain = Vector6::new(e_t[0], e_t[1], e_t[2], psi[0], psi[1], psi[2]);
        let rate = Vector6::new(
            e_t_dot[0], e_t_dot[1], e_t_dot[2], psi_dot[0], psi_dot[1], psi_dot[2],
        );
        let loads = self.stiffness.map(k::<T>) * strain + self.damping.map(k::<T>) * rate;
        let n = lam_a * loads.fixed_rows::<3>(0);
        let mu = lam_a * (tinv.transpose() * loads.fixed_rows::<3>(3));
        let ma = n.cross(&d) - mu;
        [
            -n[0], -n[1], -n[2], ma[0], ma[1], ma[2], n[0], n[1], n[2], mu[0], mu[1], mu[2],
        ]
    }

    /// The elastic energy ½ eᵀ K e, e = [Λ_aᵀ (x_b − x_a) − frameᵀ offset; frameᵀ ψ],
    /// ψ the rotation vector of R_aᵀ R_b: the potential of the elastic part of
    /// [`SpringPart::forces`] (the damping part does no conservative work).
    pub fn energy(&self, a: &EndState<f64>, b: &EndState<f64>) -> f64 {
        let lam_a = rotation_matrix(&a.c) * self.frame;
        let e_t = lam_a.transpose() * (b.x - a.x) - self.frame.transpose() * self.offset;
        let psi = self.frame.transpose() * rotation_vector(&relative(&a.c, &b.c));
        let e = Vector6::new(e_t[0], e_t[1], e_t[2], psi[0], psi[1], psi[2]);
        0.5 * e.dot(&(self.stiffness * e))
    }

    /// End forces [f_a, m_a, f_b, m_b].
    pub fn forces(&self, a: &EndState<f64>, b: &EndState<f64>) -> [f64; 12] {
        self.forces_generic(a, b)
    }

    /// ∂[f_a, m_a, f_b, m_b]/∂(x_a, θ_a, x_b, θ_b) (spatial rotation increments) and
    /// ∂/∂(v_a, ω_a, v_b, ω_b), by dual numbers; columns of a ground end are zero.
    pub fn tangents(&self, a: &EndState<f64>, b: &EndState<f64>) -> (SpringTangent, SpringTangent) {
        let ends = [a.lift(), b.lift()];
        let mut d_pos = SpringTangent::zeros();
        let mut d_vel = SpringTangent::zeros();
        let first = if self.a.is_some() { 0 } else { 1 };
        for end in first..2 {
            for dof in 0..6 {
                let col = 6 * end + dof;
                let mut moved = ends;
                let mut rates = ends;
                let i = dof % 3;
                if dof < 3 {
                    moved[end].x[i].eps = 1.0;
                    rates[end].v[i].eps = 1.0;
                } else {
                    let mut d = Vector3::<Dual64>::zeros();
                    d[i].eps = 1.0;
                    moved[end].c = compose(&d, &moved[end].c);
                    rates[end].w[i].eps = 1.0;
                }
                let fp = self.forces_generic(&moved[0], &moved[1]);
                let fv = self.forces_generic(&rates[0], &rates[1]);
                for r in 0..12 {
                    d_pos[(r, col)] = fp[r].eps;
                    d_vel[(r, col)] = fv[r].eps;
                }
            }
        }
        (d_pos, d_vel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::from_rotation_vector;

    fn spring() -> SpringPart {
        let a = nalgebra::Matrix6::from_fn(|i, j| ((i * 5 + j * 3) % 7) as f64 * 0.2 - 0.5);
        let frame = rotation_matrix(&from_rotation_vector(&Vector3::new(0.3, -0.7, 0.2)));
        SpringPart {
            a: Some(0),
            b: 1,
            frame,
            offset: Vector3::new(0.2, 0.1, -0.3),
            stiffness: a * a.transpose() + Matrix6::identity() * 3.0,
            damping: Matrix6::from_diagonal(&Vector6::new(0.4, 0.5, 0.6, 0.1, 0.2, 0.3)),
        }
    }

    fn state(x: [f64; 3], theta: [f64; 3], v: [f64; 3], w: [f64; 3]) -> EndState<f64> {
        EndState {
            x: Vector3::from(x),
            c: from_rotation_vector(&Vector3::from(theta)),
            v: Vector3::from(v),
            w: Vector3::from(w),
        }
    }

    fn ends() -> (EndState<f64>, EndState<f64>) {
        (
            state(
                [0.1, 0.0, 0.2],
                [0.4, -0.2, 0.9],
                [0.3, 0.1, 0.0],
                [1.0, -0.5, 0.2],
            ),
            state(
                [0.35, 0.05, -0.15],
                [0.1, 0.6, 0.7],
                [-0.2, 0.4, 0.1],
                [0.3, 0.2, -0.8],
            ),
        )
    }

    /// The ends moved by h in dof `col` (0..12: x_a, θ_a, x_b, θ_b).
    fn moved(a: &EndState<f64>, b: &EndState<f64>, col: usize, h: f64) -> [EndState<f64>; 2] {
        let mut e = [*a, *b];
        let (end, dof) = (col / 6, col % 6);
        if dof < 3 {
            e[end].x[dof] += h;
        } else {
            let mut d = Vector3::zeros();
            d[dof - 3] = h;
            e[end].c = compose(&from_rotation_vector(&d), &e[end].c);
        }
        e
    }

    #[test]
    fn elastic_forces_are_the_energy_gradient_and_the_tangent_their_derivative() {
        let s = spring();
        let (mut a, mut b) = ends();
        let zero = Vector3::zeros();
        (a.v, a.w, b.v, b.w) = (zero, zero, zero, zero);
        let f = s.forces(&a, &b);
        let (kt, _) = s.tangents(&a, &b);
        let h = 1e-6;
        for col in 0..12 {
            let [ap, bp] = moved(&a, &b, col, h);
            let [am, bm] = moved(&a, &b, col, -h);
            let de = (s.energy(&ap, &bp) - s.energy(&am, &bm)) / (2.0 * h);
            assert!(
                (de - f[col]).abs() < 1e-7 * (1.0 + f[col].abs()),
                "col {col}"
            );
            let (fp, fm) = (s.forces(&ap, &bp), s.forces(&am, &bm));
            for r in 0..12 {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                assert!(
                    (fd - kt[(r, col)]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{r},{col}"
                );
            }
        }
    }

    #[test]
    fn damping_acts_on_the_rates_of_the_strains() {
        // ė from finite differences of the strains along the velocity field: the damping
        // force is Bᵀ C ė with B the strain operator, so its power is ėᵀ C ė ≥ 0
        let mut s = spring();
        s.stiffness = Matrix6::zeros();
        let (a, b) = ends();
        let f = s.forces(&a, &b);
        let q = [a.v, a.w, b.v, b.w];
        let power: f64 = (0..12).map(|i| f[i] * q[i / 3][i % 3]).sum();
        assert!(power > 0.0);
        let (_, cv) = s.tangents(&a, &b);
        let mut qv = nalgebra::SVector::<f64, 12>::zeros();
        for i in 0..12 {
            qv[i] = q[i / 3][i % 3];
        }
        let lin = cv * qv;
        for i in 0..12 {
            assert!((lin[i] - f[i]).abs() < 1e-12 * (1.0 + f[i].abs()));
        }
        assert!((cv - cv.transpose()).norm() < 1e-12 * cv.norm());
    }

    #[test]
    fn a_rigid_motion_of_both_ends_gives_no_force() {
        // both ends of the reference configuration (d = d0, R_a = R_b = I) moved rigidly:
        // x ← Q x + t, R ← Q, v = ω × (x − p), ω common
        let s = spring();
        let q = from_rotation_vector(&Vector3::new(1.2, -0.4, 2.1));
        let rq = rotation_matrix(&q);
        let w = Vector3::new(0.7, -1.1, 0.4);
        let xa = Vector3::new(0.5, -0.2, 0.3);
        let xb = xa + s.offset;
        let end = |x0: Vector3<f64>| {
            let x = rq * x0 + Vector3::new(0.1, 0.2, 0.3);
            EndState {
                x,
                c: q,
                v: w.cross(&(x - Vector3::new(1.0, 0.0, 0.0))),
                w,
            }
        };
        let f = s.forces(&end(xa), &end(xb));
        assert!(f.iter().all(|v| v.abs() < 1e-12), "{f:?}");
    }

    #[test]
    fn a_ground_spring_about_one_axis_is_linear_in_the_angle() {
        let s = SpringPart {
            a: None,
            b: 0,
            frame: Matrix3::identity(),
            offset: Vector3::zeros(),
            stiffness: Matrix6::from_diagonal(&Vector6::new(10.0, 20.0, 30.0, 4.0, 5.0, 6.0)),
            damping: Matrix6::zeros(),
        };
        let ground = EndState {
            x: Vector3::new(1.0, 2.0, 3.0),
            c: Vector3::zeros(),
            v: Vector3::zeros(),
            w: Vector3::zeros(),
        };
        let node = state([1.1, 2.0, 2.8], [0.0, 2.5, 0.0], [0.0; 3], [0.0; 3]);
        let f = s.forces(&ground, &node);
        let expect = [1.0, 0.0, -6.0, 0.0, 12.5, 0.0];
        for i in 0..6 {
            assert!((f[6 + i] - expect[i]).abs() < 1e-12, "{i}: {}", f[6 + i]);
        }
    }
}
