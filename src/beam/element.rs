//! The geometrically exact beam element (Wang 2015 §2.1–2.4): Lagrange interpolation of the
//! positions, Jelenić–Crisfield objective interpolation of the rotations, the strain measures
//! of eq. 14, the sectional loads of eq. 28 with the full 6×6 C*, the internal forces of the
//! Galerkin weak form (eq. 32–33) and their exact tangent.
//!
//! Configuration of node i: position x_i and the rotation R_i from the undeformed to the
//! deformed section frame (Wiener–Milenković parameters c_i), so that the section frame is
//! Λ_i = R_i R0_i with R0_i the reference frame (element-local: a polyline corner has one
//! R_i and two R0_i).
//!
//! Interpolation (Jelenić & Crisfield 1999, objective and path independent): a reference
//! rotation Λ_r (the middle node, or for an even node count the half-way rotation between the
//! two middle nodes I, J: Λ_r = Λ_I exp(½ φ_IJ)), local parameters l_i = WM(Λ_rᵀ Λ_i),
//! interpolated l(ξ) = Σ N_i l_i, and Λ(ξ) = Λ_r R(l(ξ)). Strains, in the section frame:
//!   e* = Λᵀ x′ − ī1,   κ* = H(l)ᵀ l′            (eq. 14; κ̃* = ΛᵀΛ′)
//! minus their values in the reference configuration (PRECISIONS.md: κ1* − κ0*), so the
//! unloaded element is stress-free. Loads: [N*; M*] = C* [e* − e0*; κ* − κ0*], spatial
//! n = Λ N*, m = Λ M*.
//!
//! Internal forces, with test functions δx = Σ N_i δx_i, δψ = Σ N_i δψ_i (spatial virtual
//! rotations, eq. 33) in δU = ∫ (δx′ᵀ n − δψᵀ (x′ × n) + δψ′ᵀ m) ds (from eq. 27, 29):
//!   f_i^x = ∫ N_i′ n ds,   f_i^ψ = ∫ (N_i′ m − N_i x′ × n) ds.
//! The tangent ∂f/∂(δx_j, δθ_j), with spatial rotation increments R_j ← exp(δθ̃_j) R_j, is the
//! exact derivative of these forces, computed by forward-mode automatic differentiation
//! (dual numbers) of the same code, so it is consistent by construction.

use crate::rotation::{compose, h_matrix, relative, rotation_matrix};
use nalgebra::{DMatrix, Matrix3, Matrix6, RealField, Vector3, Vector6};
use num_dual::Dual64;

/// Gauss–Legendre points and weights on [−1, 1] for 1 to 9 points.
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    // Golub–Welsch would be overkill: Newton on P_n from the Chebyshev guesses (exact to 1e-15).
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(n, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(n, x);
        dp = if d != 0.0 { d } else { dp };
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// P_n(x) and P_n′(x) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    if n == 0 {
        return (1.0, 0.0);
    }
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

/// Lagrange shape functions of order p on equally spaced nodes ξ_i = −1 + 2i/p, and their
/// ξ-derivatives, at ξ.
pub fn lagrange(order: usize, xi: f64) -> (Vec<f64>, Vec<f64>) {
    let nodes: Vec<f64> = (0..=order)
        .map(|i| -1.0 + 2.0 * i as f64 / order as f64)
        .collect();
    let n = nodes.len();
    let mut val = vec![0.0; n];
    let mut der = vec![0.0; n];
    for i in 0..n {
        let mut v = 1.0;
        let mut d = 0.0;
        for j in 0..n {
            if j == i {
                continue;
            }
            let den = nodes[i] - nodes[j];
            // product rule: d(Π (ξ−ξj)/den) = Σ_k 1/den_k Π_{j≠k} …
            d = d * (xi - nodes[j]) / den + v / den;
            v *= (xi - nodes[j]) / den;
        }
        val[i] = v;
        der[i] = d;
    }
    (val, der)
}

/// Quadrature along the element.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quadrature {
    /// p Gauss points for order p (the default; PRECISIONS.md).
    Reduced,
    /// p + 1 Gauss points.
    Full,
}

impl Quadrature {
    /// Number of Gauss points for an element of this order.
    pub fn points(self, order: usize) -> usize {
        match self {
            Quadrature::Reduced => order.max(1),
            Quadrature::Full => order + 1,
        }
    }
}

/// One Gauss point: shape functions and their arc-length derivatives, and ds-weight.
#[derive(Clone, Debug)]
struct GaussPoint {
    n: Vec<f64>,
    dn: Vec<f64>,
    /// w · ds/dξ
    weight: f64,
}

/// The state of the element's nodes, element-local order.
#[derive(Clone, Copy, Debug)]
pub struct NodalState<'a> {
    /// Current positions x_i.
    pub x: &'a [Vector3<f64>],
    /// Rotations R_i from the undeformed frame (WM parameters).
    pub c: &'a [Vector3<f64>],
}

/// Kinematic and static quantities at a point of the element.
#[derive(Clone, Debug)]
pub struct SectionState<T: RealField + Copy> {
    /// Section frame Λ (columns: deformed B1, B2, B3).
    pub frame: Matrix3<T>,
    /// Position.
    pub x: Vector3<T>,
    /// x′.
    pub dx: Vector3<T>,
    /// Strains [e* − e0*; κ* − κ0*] in the section frame.
    pub strain: Vector6<T>,
    /// Sectional loads [N*; M*] = C* strain, in the section frame.
    pub loads: Vector6<T>,
}

/// A beam element: reference geometry, section stiffness, quadrature.
#[derive(Clone, Debug)]
pub struct BeamElement {
    order: usize,
    /// Reference node positions.
    x0: Vec<Vector3<f64>>,
    /// WM parameters of the reference frames R0_i.
    ref_params: Vec<Vector3<f64>>,
    /// ds/dξ (element length / 2; nodes equally spaced in arc length).
    jacobian: f64,
    gauss: Vec<GaussPoint>,
    /// Gauss points of the inertia: always full (p + 1 points, exact for the consistent mass
    /// ∫ N_i N_j of a straight element); reduced integration is for the stiffness only, the
    /// under-integrated mass matrix of a cubic element is nearly singular at its end nodes.
    mass_gauss: Vec<GaussPoint>,
    /// Reference strains at the Gauss points.
    eps0: Vec<Vector6<f64>>,
    stiffness: Matrix6<f64>,
    /// Sectional mass M* = [[m I, η̃*ᵀ], [η̃*, ι*]] (eq. 24), section frame.
    mass: Matrix6<f64>,
}

fn k<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

fn lift(v: &Vector3<f64>) -> Vector3<Dual64> {
    v.map(Dual64::from_re)
}

impl BeamElement {
    /// An element of Lagrange `order` with reference node positions `x0`, reference frames
    /// `frames` (columns b1, b2, b3), arc length `length`, section stiffness C* and sectional
    /// mass M*.
    pub fn new(
        x0: &[Vector3<f64>],
        frames: &[Matrix3<f64>],
        length: f64,
        section: (Matrix6<f64>, Matrix6<f64>),
        quadrature: Quadrature,
    ) -> Self {
        let (stiffness, mass) = section;
        let order = x0.len() - 1;
        let ref_params: Vec<Vector3<f64>> =
            frames.iter().map(crate::rotation::from_matrix).collect();
        let jacobian = 0.5 * length;
        let rule = |points: usize| -> Vec<GaussPoint> {
            gauss_legendre(points)
                .into_iter()
                .map(|(xi, w)| {
                    let (n, d) = lagrange(order, xi);
                    GaussPoint {
                        n,
                        dn: d.iter().map(|v| v / jacobian).collect(),
                        weight: w * jacobian,
                    }
                })
                .collect()
        };
        let mut el = BeamElement {
            order,
            x0: x0.to_vec(),
            ref_params,
            jacobian,
            gauss: rule(quadrature.points(order)),
            mass_gauss: rule(Quadrature::Full.points(order)),
            eps0: Vec::new(),
            stiffness,
            mass,
        };
        let zero = vec![Vector3::zeros(); x0.len()];
        let eps0 = (0..el.gauss.len())
            .map(|g| {
                let gp = &el.gauss[g];
                el.raw_state(x0, &el.local_params(&zero), &gp.n, &gp.dn)
                    .strain
            })
            .collect();
        el.eps0 = eps0;
        el
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.order + 1
    }

    /// The section stiffness.
    pub fn stiffness(&self) -> &Matrix6<f64> {
        &self.stiffness
    }

    /// WM parameters of the reference rotation Λ_r and of the local rotations l_i = Λ_rᵀΛ_i,
    /// for nodal rotations `c` (R_i) — the Jelenić–Crisfield construction.
    fn local_params<T: RealField + Copy>(&self, c: &[Vector3<T>]) -> (Vector3<T>, Vec<Vector3<T>>) {
        let lam: Vec<Vector3<T>> = c
            .iter()
            .zip(&self.ref_params)
            .map(|(ci, p0)| compose(ci, &p0.map(k::<T>)))
            .collect();
        let n = lam.len();
        let reference = if n % 2 == 1 {
            lam[n / 2]
        } else {
            let (i, j) = (n / 2 - 1, n / 2);
            let phi = relative(&lam[i], &lam[j]);
            // WM parameters of half the rotation: 4 tan(φ/8) = c / (1 + √(1 + |c|²/16))
            let half = phi / (T::one() + (T::one() + phi.norm_squared() / k(16.0)).sqrt());
            compose(&lam[i], &half)
        };
        let local = lam.iter().map(|l| relative(&reference, l)).collect();
        (reference, local)
    }

    /// Interpolated state (without subtracting the reference strains and without loads).
    fn raw_state<T: RealField + Copy>(
        &self,
        x: &[Vector3<T>],
        params: &(Vector3<T>, Vec<Vector3<T>>),
        n: &[f64],
        dn: &[f64],
    ) -> SectionState<T> {
        let (reference, local) = params;
        let mut pos = Vector3::zeros();
        let mut dpos = Vector3::zeros();
        let mut l = Vector3::zeros();
        let mut dl = Vector3::zeros();
        for i in 0..x.len() {
            let (ni, di) = (k::<T>(n[i]), k::<T>(dn[i]));
            pos += x[i] * ni;
            dpos += x[i] * di;
            l += local[i] * ni;
            dl += local[i] * di;
        }
        let frame = rotation_matrix(reference) * rotation_matrix(&l);
        let e = frame.transpose() * dpos - Vector3::x();
        let kappa = h_matrix(&l).transpose() * dl;
        SectionState {
            frame,
            x: pos,
            dx: dpos,
            strain: Vector6::new(e[0], e[1], e[2], kappa[0], kappa[1], kappa[2]),
            loads: Vector6::zeros(),
        }
    }

    fn state_at<T: RealField + Copy>(
        &self,
        x: &[Vector3<T>],
        params: &(Vector3<T>, Vec<Vector3<T>>),
        n: &[f64],
        dn: &[f64],
        eps0: &Vector6<f64>,
    ) -> SectionState<T> {
        let mut s = self.raw_state(x, params, n, dn);
        s.strain -= eps0.map(k::<T>);
        s.loads = self.stiffness.map(k::<T>) * s.strain;
        s
    }

    /// Internal forces f = [f_0^x, f_0^ψ, f_1^x, …] (6 per node) for positions and rotations
    /// in any scalar type.
    fn forces_generic<T: RealField + Copy>(&self, x: &[Vector3<T>], c: &[Vector3<T>]) -> Vec<T> {
        let params = self.local_params(c);
        let mut f = vec![T::zero(); 6 * x.len()];
        for (gp, eps0) in self.gauss.iter().zip(&self.eps0) {
            let s = self.state_at(x, &params, &gp.n, &gp.dn, eps0);
            let nf = s.frame * s.loads.fixed_rows::<3>(0);
            let mf = s.frame * s.loads.fixed_rows::<3>(3);
            let moment_arm = s.dx.cross(&nf);
            let w = k::<T>(gp.weight);
            for i in 0..x.len() {
                let (ni, di) = (k::<T>(gp.n[i]) * w, k::<T>(gp.dn[i]) * w);
                for a in 0..3 {
                    f[6 * i + a] += nf[a] * di;
                    f[6 * i + 3 + a] += mf[a] * di - moment_arm[a] * ni;
                }
            }
        }
        f
    }

    /// Internal forces at a nodal state.
    pub fn internal_forces(&self, s: NodalState<'_>) -> Vec<f64> {
        self.forces_generic(s.x, s.c)
    }

    /// Internal forces and their tangent ∂f/∂(δx_j, δθ_j) (6n × 6n), δθ_j spatial rotation
    /// increments (R_j ← exp(δθ̃_j) R_j).
    pub fn internal_forces_and_tangent(&self, s: NodalState<'_>) -> (Vec<f64>, DMatrix<f64>) {
        let n = s.x.len();
        let f = self.internal_forces(s);
        let mut kt = DMatrix::zeros(6 * n, 6 * n);
        let xs: Vec<Vector3<Dual64>> = s.x.iter().map(lift).collect();
        let cs: Vec<Vector3<Dual64>> = s.c.iter().map(lift).collect();
        for j in 0..n {
            for a in 0..6 {
                let (mut xd, mut cd) = (xs.clone(), cs.clone());
                if a < 3 {
                    xd[j][a].eps = 1.0;
                } else {
                    let mut d = Vector3::<Dual64>::zeros();
                    d[a - 3].eps = 1.0;
                    // R(ε e_a) R(c_j): d/dε at 0 is the spatial increment e_a (H(0) = I)
                    cd[j] = compose(&d, &cd[j]);
                }
                let col = self.forces_generic(&xd, &cd);
                for (r, v) in col.iter().enumerate() {
                    kt[(r, 6 * j + a)] = v.eps;
                }
            }
        }
        (f, kt)
    }

    /// Inertial forces ∫ N_i [f_I; m_I] ds (6 per node) for nodal accelerations `acc` (ẍ_i),
    /// angular velocities `omega` and angular accelerations `alpha` (spatial), with
    /// (from ḣ and ġ + ẋ × h of eq. 31, h = m ẋ + ω × η, g = η × ẋ + ι ω):
    ///   f_I = m ẍ − η̃ ω̇ + ω̃ ω̃ η,   m_I = η̃ ẍ + ι ω̇ + ω̃ ι ω,
    /// η = Λ η*, ι = Λ ι* Λᵀ (eq. 38). Accelerations and angular velocities are interpolated
    /// with the shape functions (eq. 33, 37).
    fn inertia_generic<T: RealField + Copy>(
        &self,
        x: &[Vector3<T>],
        c: &[Vector3<T>],
        omega: &[Vector3<T>],
        acc: &[Vector3<T>],
        alpha: &[Vector3<T>],
    ) -> Vec<T> {
        let params = self.local_params(c);
        let m = k::<T>(self.mass[(0, 0)]);
        let eta_star =
            crate::rotation::axial(&self.mass.fixed_view::<3, 3>(3, 0).into_owned()).map(k::<T>);
        let iota_star = self.mass.fixed_view::<3, 3>(3, 3).into_owned().map(k::<T>);
        let mut f = vec![T::zero(); 6 * x.len()];
        for gp in &self.mass_gauss {
            let s = self.raw_state(x, &params, &gp.n, &gp.dn);
            let (mut w, mut a, mut al) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
            for i in 0..x.len() {
                let ni = k::<T>(gp.n[i]);
                w += omega[i] * ni;
                a += acc[i] * ni;
                al += alpha[i] * ni;
            }
            let eta = s.frame * eta_star;
            let iota = s.frame * iota_star * s.frame.transpose();
            // −η̃ ω̇ = −η × ω̇ = ω̇ × η
            let fi = a * m + al.cross(&eta) + w.cross(&w.cross(&eta));
            let mi = eta.cross(&a) + iota * al + w.cross(&(iota * w));
            let wt = k::<T>(gp.weight);
            for i in 0..x.len() {
                let ni = k::<T>(gp.n[i]) * wt;
                for d in 0..3 {
                    f[6 * i + d] += fi[d] * ni;
                    f[6 * i + 3 + d] += mi[d] * ni;
                }
            }
        }
        f
    }

    /// Inertial forces at a state with nodal angular velocities `omega`, accelerations `acc`
    /// and angular accelerations `alpha` (see `inertia_generic`).
    pub fn inertial_forces(
        &self,
        s: NodalState<'_>,
        omega: &[Vector3<f64>],
        acc: &[Vector3<f64>],
        alpha: &[Vector3<f64>],
    ) -> Vec<f64> {
        self.inertia_generic(s.x, s.c, omega, acc, alpha)
    }

    /// Derivatives of the inertial forces with respect to the nodal spatial rotation
    /// increments δθ_j (R_j ← exp(δθ̃_j) R_j: η and ι turn with the section) and to the nodal
    /// angular velocities ω_j, both 6n × 3n, by forward-mode differentiation of
    /// `inertia_generic`.
    pub fn inertia_tangent(
        &self,
        s: NodalState<'_>,
        omega: &[Vector3<f64>],
        acc: &[Vector3<f64>],
        alpha: &[Vector3<f64>],
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = s.x.len();
        let lift_all = |v: &[Vector3<f64>]| v.iter().map(lift).collect::<Vec<_>>();
        let (xs, cs, ws, accs, als) = (
            lift_all(s.x),
            lift_all(s.c),
            lift_all(omega),
            lift_all(acc),
            lift_all(alpha),
        );
        let mut d_theta = DMatrix::zeros(6 * n, 3 * n);
        let mut d_omega = DMatrix::zeros(6 * n, 3 * n);
        for j in 0..n {
            for a in 0..3 {
                let mut d = Vector3::<Dual64>::zeros();
                d[a].eps = 1.0;
                let mut cd = cs.clone();
                cd[j] = compose(&d, &cd[j]);
                let col = self.inertia_generic(&xs, &cd, &ws, &accs, &als);
                for (r, v) in col.iter().enumerate() {
                    d_theta[(r, 3 * j + a)] = v.eps;
                }
                let mut wd = ws.clone();
                wd[j][a].eps = 1.0;
                let col = self.inertia_generic(&xs, &cs, &wd, &accs, &als);
                for (r, v) in col.iter().enumerate() {
                    d_omega[(r, 3 * j + a)] = v.eps;
                }
            }
        }
        (d_theta, d_omega)
    }

    /// The consistent mass matrix ∂f_I/∂[ẍ_j; ω̇_j] = ∫ N_i N_j [[m I, η̃ᵀ], [η̃, ι]] ds
    /// (eq. 37), spatial.
    pub fn mass_matrix(&self, s: NodalState<'_>) -> DMatrix<f64> {
        let n = s.x.len();
        let params = self.local_params(s.c);
        let eta_star = crate::rotation::axial(&self.mass.fixed_view::<3, 3>(3, 0).into_owned());
        let iota_star = self.mass.fixed_view::<3, 3>(3, 3).into_owned();
        let mut out = DMatrix::zeros(6 * n, 6 * n);
        for gp in &self.mass_gauss {
            let st = self.raw_state(s.x, &params, &gp.n, &gp.dn);
            let et = crate::rotation::skew(&(st.frame * eta_star));
            let mut ms = Matrix6::zeros();
            ms.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Matrix3::identity() * self.mass[(0, 0)]));
            ms.fixed_view_mut::<3, 3>(0, 3).copy_from(&et.transpose());
            ms.fixed_view_mut::<3, 3>(3, 0).copy_from(&et);
            ms.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(st.frame * iota_star * st.frame.transpose()));
            for i in 0..n {
                for j in 0..n {
                    let w = gp.weight * gp.n[i] * gp.n[j];
                    let mut block = out.view_mut((6 * i, 6 * j), (6, 6));
                    block += ms * w;
                }
            }
        }
        out
    }

    /// The undeformed section frame Λ0(ξ) (the interpolated reference frames).
    pub fn reference_frame_at(&self, xi: f64) -> Matrix3<f64> {
        let zero = vec![Vector3::zeros(); self.x0.len()];
        self.section_at(
            NodalState {
                x: &self.x0,
                c: &zero,
            },
            xi,
        )
        .frame
    }

    /// The section state at ξ ∈ [−1, 1] (position, frame, strains and loads).
    pub fn section_at(&self, s: NodalState<'_>, xi: f64) -> SectionState<f64> {
        self.section_at_generic(s.x, s.c, xi)
    }

    /// [`BeamElement::section_at`] for nodal positions `x` and rotations `c` (R_i) in any
    /// scalar type: with dual numbers, the derivatives along a nodal increment.
    pub fn section_at_generic<T: RealField + Copy>(
        &self,
        x: &[Vector3<T>],
        c: &[Vector3<T>],
        xi: f64,
    ) -> SectionState<T> {
        let (n, d) = lagrange(self.order, xi);
        let dn: Vec<f64> = d.iter().map(|v| v / self.jacobian).collect();
        let zero = vec![Vector3::zeros(); self.x0.len()];
        let eps0 = self
            .raw_state(&self.x0, &self.local_params(&zero), &n, &dn)
            .strain;
        self.state_at(x, &self.local_params(c), &n, &dn, &eps0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::{from_rotation_vector, rotation_matrix};

    /// A tiny deterministic generator (xorshift64*) for reproducible random states.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64 * 2.0
                - 1.0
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
            let b2 =
                Vector3::new(-a.sin(), a.cos(), 0.0) * twist.cos() + Vector3::z() * twist.sin();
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
        // relative error < 1e-6 (issue 3)
        for q in [Quadrature::Reduced, Quadrature::Full] {
            let (el, x0) = curved_element(q);
            let mut rng = Rng(0x1234_5678_9abc_def1);
            let x: Vec<Vector3<f64>> = x0.iter().map(|p| p + rng.vec(0.2)).collect();
            let c: Vec<Vector3<f64>> = (0..4)
                .map(|_| from_rotation_vector(&rng.vec(0.8)))
                .collect();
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

    #[test]
    fn inertial_forces_are_linear_in_the_accelerations_through_the_mass_matrix() {
        let (el, x0) = curved_element(Quadrature::Full);
        let mut rng = Rng(7);
        let x: Vec<Vector3<f64>> = x0.iter().map(|p| p + rng.vec(0.1)).collect();
        let c: Vec<Vector3<f64>> = (0..4)
            .map(|_| from_rotation_vector(&rng.vec(0.6)))
            .collect();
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
        let x: Vec<Vector3<f64>> = x0.iter().map(|p| p + rng.vec(0.1)).collect();
        let c: Vec<Vector3<f64>> = (0..4)
            .map(|_| from_rotation_vector(&rng.vec(0.5)))
            .collect();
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
}
