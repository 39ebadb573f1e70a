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
//! minus their values in the reference configuration (κ* − κ0*, eq. 13; docs/accuracy.md),
//! so the unloaded element is stress-free. Loads: [N*; M*] = C* [e* − e0*; κ* − κ0*], spatial
//! n = Λ N*, m = Λ M*.
//!
//! Internal forces, with test functions δx = Σ N_i δx_i, δψ = Σ N_i δψ_i (spatial virtual
//! rotations, eq. 33) in δU = ∫ (δx′ᵀ n − δψᵀ (x′ × n) + δψ′ᵀ m) ds (from eq. 27, 29):
//!   f_i^x = ∫ N_i′ n ds,   f_i^ψ = ∫ (N_i′ m − N_i x′ × n) ds.
//! The tangent ∂f/∂(δx_j, δθ_j), with spatial rotation increments R_j ← exp(δθ̃_j) R_j, is the
//! exact derivative of these forces. The positions enter only through x′ (linear), so the
//! δx_j columns are in closed form: with A_n = Λ C*_{ne} Λᵀ, A_m = Λ C*_{me} Λᵀ (the blocks of
//! C* that multiply e*),
//!   ∂f_i^x/∂x_j = ∫ N_i′ N_j′ A_n ds,
//!   ∂f_i^ψ/∂x_j = ∫ (N_i′ N_j′ A_m + N_i N_j′ (ñ − x̃′ A_n)) ds;
//! the δθ_j columns (through the Jelenić–Crisfield interpolation) by forward-mode automatic
//! differentiation (dual numbers, the 3 directions of one node per pass) of the same code as
//! the forces, so they are consistent by construction.

use crate::rotation::{compose, h_matrix, relative, rotation_matrix};
use nalgebra::{DMatrix, Matrix3, Matrix6, RealField, Vector3, Vector6};
use num_dual::{Dual64, DualSVec64};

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

/// Lagrange shape functions of order p ≤ 8 on equally spaced nodes ξ_i = −1 + 2i/p, and
/// their ξ-derivatives, at ξ: entries 0..=p (zero beyond), on the stack.
pub fn lagrange(order: usize, xi: f64) -> ([f64; MAX_NODES], [f64; MAX_NODES]) {
    let node = |i: usize| -1.0 + 2.0 * i as f64 / order as f64;
    let n = order + 1;
    let mut val = [0.0; MAX_NODES];
    let mut der = [0.0; MAX_NODES];
    for i in 0..n {
        let mut v = 1.0;
        let mut d = 0.0;
        for j in 0..n {
            if j == i {
                continue;
            }
            let den = node(i) - node(j);
            // product rule: d(Π (ξ−ξj)/den) = Σ_k 1/den_k Π_{j≠k} …
            d = d * (xi - node(j)) / den + v / den;
            v *= (xi - node(j)) / den;
        }
        val[i] = v;
        der[i] = d;
    }
    (val, der)
}

/// Quadrature along the element.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quadrature {
    /// p Gauss points for order p (the default; docs/accuracy.md).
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
    /// N_i(ξ) of the element's nodes (zero beyond them).
    n: [f64; MAX_NODES],
    /// N_i′ = dN_i/ds.
    dn: [f64; MAX_NODES],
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

/// Nodal rates of an element's nodes, element-local order, inertial components.
#[derive(Clone, Copy, Debug)]
pub struct NodalRates<'a> {
    /// Velocities ẋ_i.
    pub v: &'a [Vector3<f64>],
    /// Spatial angular velocities ω_i.
    pub omega: &'a [Vector3<f64>],
    /// Accelerations ẍ_i minus the gravitational acceleration (gravity acts as ẍ − g).
    pub acc: &'a [Vector3<f64>],
    /// Angular accelerations ω̇_i.
    pub alpha: &'a [Vector3<f64>],
}

/// Rayleigh damping coefficients: damping forces β K_m(q) q̇ + α M(q) q̇.
///
/// The stiffness-proportional part is the strain-rate form: sectional damping loads
/// β C* ε̇ (ε̇ = d/dt [e*; κ*], the material strain rates) in the virtual work of the internal
/// forces, i.e. β times the material part of the tangent stiffness applied to the nodal
/// velocities. It is objective: ε̇ = 0 in any rigid motion (a spinning or translating beam
/// is not damped), unlike β K(q) q̇ with the full tangent, whose geometric part would damp a
/// rigidly rotating prestressed beam. The mass-proportional part α M [v; ω] (the consistent
/// mass of eq. 37, rigid bodies included) damps rigid-body motion too, as Rayleigh damping
/// does.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Damping {
    /// β (s).
    pub stiffness: f64,
    /// α (1/s).
    pub mass: f64,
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

/// Derivatives of an element's dynamic forces (6n rows, element-local node order).
#[derive(Clone, Debug)]
pub struct DynamicTangent {
    /// ∂F/∂(δx_j, δθ_j), 6n × 6n: stiffness, inertia and damping at fixed rates (δθ_j spatial
    /// rotation increments, R_j ← exp(δθ̃_j) R_j). Of the damping forces only the dependence
    /// through the frame and x′ at fixed strain rates is included (the second derivative of
    /// the strains along the velocity is left out of this Newton matrix).
    pub position: DMatrix<f64>,
    /// ∂F/∂(v_j, ω_j), 6n × 6n: gyroscopic terms and damping.
    pub velocity: DMatrix<f64>,
    /// ∂F/∂(ẍ_j, ω̇_j), 6n × 6n: the consistent mass matrix.
    pub mass: DMatrix<f64>,
}

/// Most nodes of an element (Lagrange order ≤ 8, checked by the model file).
pub const MAX_NODES: usize = 9;

/// Per-node (or per-Gauss-point) vectors of an element, on the stack.
type Nodal<T> = [Vector3<T>; MAX_NODES];

/// Dual numbers with the 3 rotation directions δθ_j of one node.
type D3 = DualSVec64<3>;

/// The Jelenić–Crisfield construction for a configuration: the reference rotation Λ_r (its
/// matrix) and the local parameters l_i = WM(Λ_rᵀ Λ_i).
struct Interpolation<T: RealField + Copy> {
    frame_r: Matrix3<T>,
    local: Nodal<T>,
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
    /// The Gauss points' shape functions by node, for the residual's vector kernels (the
    /// stiffness points with the reference strains).
    stiffness_lanes: lanes::PointLanes,
    mass_lanes: lanes::PointLanes,
    /// Reference strains at the Gauss points.
    eps0: Vec<Vector6<f64>>,
    stiffness: Matrix6<f64>,
    /// Sectional mass M* = [[m I, η̃*ᵀ], [η̃*, ι*]] (eq. 24), section frame.
    mass: Matrix6<f64>,
    /// η* (first moment of mass) and ι* (inertia) of M*.
    eta_star: Vector3<f64>,
    iota_star: Matrix3<f64>,
}

fn k<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert(x)
}

/// `m v` for a constant matrix `m`.
fn mul3<T: RealField + Copy>(m: &Matrix3<f64>, v: &Vector3<T>) -> Vector3<T> {
    Vector3::from_fn(|i, _| v[0] * k(m[(i, 0)]) + v[1] * k(m[(i, 1)]) + v[2] * k(m[(i, 2)]))
}

/// `m v` for a constant 6 × 6 matrix `m`.
fn mul6<T: RealField + Copy>(m: &Matrix6<f64>, v: &Vector6<T>) -> Vector6<T> {
    Vector6::from_fn(|i, _| (0..6).fold(T::zero(), |acc, j| acc + v[j] * k(m[(i, j)])))
}

/// The 3 derivatives of a dual number (zero when it carries none).
fn eps3(v: &D3) -> [f64; 3] {
    v.eps.0.map_or([0.0; 3], |e| e.into())
}

/// Node `j`'s rotation directions seeded: `exp(δθ̃) R_j`, the other rotations constant.
fn seeded_rotations(c: &[Vector3<f64>], j: usize) -> Nodal<D3> {
    let mut cs = lifted::<D3>(c);
    let mut d = Vector3::<D3>::zeros();
    for (a, da) in d.iter_mut().enumerate() {
        *da = da.derivative(a);
    }
    // R(δθ) R(c_j): d/dδθ at 0 is the spatial increment (H(0) = I)
    cs[j] = compose(&d, &cs[j]);
    cs
}

/// `v` in another scalar type, on the stack.
fn lifted<T: RealField + Copy>(v: &[Vector3<f64>]) -> Nodal<T> {
    let mut out = [Vector3::zeros(); MAX_NODES];
    for (o, x) in out.iter_mut().zip(v) {
        *o = x.map(k::<T>);
    }
    out
}

impl BeamElement {
    /// An element of Lagrange `order` with reference node positions `x0`, reference frames
    /// `frames` (columns b1, b2, b3), arc length `length`, section stiffness C* and sectional
    /// mass M*.
    ///
    /// # Panics
    /// With more than [`MAX_NODES`] nodes.
    pub fn new(
        x0: &[Vector3<f64>],
        frames: &[Matrix3<f64>],
        length: f64,
        section: (Matrix6<f64>, Matrix6<f64>),
        quadrature: Quadrature,
    ) -> Self {
        assert!(
            x0.len() <= MAX_NODES,
            "at most {MAX_NODES} nodes per element"
        );
        let (stiffness, mass) = section;
        let order = x0.len() - 1;
        let ref_params: Vec<Vector3<f64>> =
            frames.iter().map(crate::rotation::from_matrix).collect();
        let jacobian = 0.5 * length;
        let rule = |points: usize| -> Vec<GaussPoint> {
            gauss_legendre(points)
                .into_iter()
                .map(|(xi, w)| {
                    let (n, slopes) = lagrange(order, xi);
                    let dn = slopes.map(|v| v / jacobian);
                    GaussPoint {
                        n,
                        dn,
                        weight: w * jacobian,
                    }
                })
                .collect()
        };
        let mass_gauss = rule(Quadrature::Full.points(order));
        // the kernels of `lanes` serve linear to quintic elements (dynamic_forces_by_count)
        let lanes_for = |points: &[GaussPoint], eps0| {
            if x0.len() <= lanes::MAX_LANE_NODES {
                lanes::PointLanes::new(points, x0.len(), eps0)
            } else {
                Default::default()
            }
        };
        let mass_lanes = lanes_for(&mass_gauss, None);
        let mut el = BeamElement {
            order,
            x0: x0.to_vec(),
            ref_params,
            jacobian,
            gauss: rule(quadrature.points(order)),
            mass_gauss,
            stiffness_lanes: Default::default(),
            mass_lanes,
            eps0: Vec::new(),
            stiffness,
            mass,
            eta_star: crate::rotation::axial(&mass.fixed_view::<3, 3>(3, 0).into_owned()),
            iota_star: mass.fixed_view::<3, 3>(3, 3).into_owned(),
        };
        let zero = vec![Vector3::zeros(); x0.len()];
        let ip = el.interpolation(&zero);
        let eps0: Vec<Vector6<f64>> = el
            .gauss
            .iter()
            .map(|gp| el.raw_state(x0, &ip, &gp.n, &gp.dn).strain)
            .collect();
        el.stiffness_lanes = lanes_for(&el.gauss, Some(&eps0));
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

    /// Whether the section's mass centre lies on the reference line (η* = 0): its inertial
    /// forces then have no η terms, and the couplings of translations and rotations in the
    /// mass and gyroscopic matrices are zero in every state.
    pub fn mass_centred(&self) -> bool {
        self.eta_star == Vector3::zeros()
    }

    /// The reference rotation Λ_r and the local rotations l_i = Λ_rᵀΛ_i for nodal rotations
    /// `c` (R_i) — the Jelenić–Crisfield construction.
    #[inline(always)]
    fn interpolation<T: RealField + Copy>(&self, c: &[Vector3<T>]) -> Interpolation<T> {
        let n = c.len();
        let mut lam: Nodal<T> = [Vector3::zeros(); MAX_NODES];
        for ((l, ci), p0) in lam.iter_mut().zip(c).zip(&self.ref_params) {
            *l = compose(ci, &p0.map(k::<T>));
        }
        let reference = if n % 2 == 1 {
            lam[n / 2]
        } else {
            let (i, j) = (n / 2 - 1, n / 2);
            let phi = relative(&lam[i], &lam[j]);
            // WM parameters of half the rotation: 4 tan(φ/8) = c / (1 + √(1 + |c|²/16))
            let half = phi / (T::one() + (T::one() + phi.norm_squared() / k(16.0)).sqrt());
            compose(&lam[i], &half)
        };
        let mut local = [Vector3::zeros(); MAX_NODES];
        for (l, la) in local.iter_mut().zip(&lam[..n]) {
            *l = relative(&reference, la);
        }
        Interpolation {
            frame_r: rotation_matrix(&reference),
            local,
        }
    }

    /// Interpolated state (without subtracting the reference strains and without loads).
    fn raw_state<T: RealField + Copy>(
        &self,
        x: &[Vector3<T>],
        ip: &Interpolation<T>,
        n: &[f64],
        dn: &[f64],
    ) -> SectionState<T> {
        let mut pos = Vector3::zeros();
        let mut dpos = Vector3::zeros();
        let mut l = Vector3::zeros();
        let mut dl = Vector3::zeros();
        for i in 0..x.len() {
            let (ni, di) = (k::<T>(n[i]), k::<T>(dn[i]));
            pos += x[i] * ni;
            dpos += x[i] * di;
            l += ip.local[i] * ni;
            dl += ip.local[i] * di;
        }
        let frame = ip.frame_r * rotation_matrix(&l);
        let e = frame.tr_mul(&dpos) - Vector3::x();
        let kappa = h_matrix(&l).tr_mul(&dl);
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
        ip: &Interpolation<T>,
        n: &[f64],
        dn: &[f64],
        eps0: &Vector6<f64>,
    ) -> SectionState<T> {
        let mut s = self.raw_state(x, ip, n, dn);
        s.strain -= eps0.map(k::<T>);
        s.loads = mul6(&self.stiffness, &s.strain);
        s
    }

    /// Adds to `out` (6 per node) the internal forces of the Galerkin weak form,
    /// f_i^x = ∫ N_i′ n ds, f_i^ψ = ∫ (N_i′ m − N_i x′ × n) ds, with [N*; M*] = C* strain plus
    /// `extra[g]` (section frame) at Gauss point g; `strains`, if given, receives the strains.
    fn add_internal_forces<T: RealField + Copy>(
        &self,
        x: &[Vector3<T>],
        ip: &Interpolation<T>,
        extra: Option<&[Vector6<f64>]>,
        mut strains: Option<&mut [Vector6<T>]>,
        out: &mut [T],
    ) {
        for (g, (gp, eps0)) in self.gauss.iter().zip(&self.eps0).enumerate() {
            let mut s = self.state_at(x, ip, &gp.n, &gp.dn, eps0);
            if let Some(d) = extra {
                s.loads += d[g].map(k::<T>);
            }
            if let Some(st) = strains.as_deref_mut() {
                st[g] = s.strain;
            }
            let nf = s.frame * s.loads.fixed_rows::<3>(0);
            let mf = s.frame * s.loads.fixed_rows::<3>(3);
            add_nodal_forces(gp, &s.dx, &nf, &mf, x.len(), out);
        }
    }

    /// Internal forces at a nodal state.
    pub fn internal_forces(&self, s: NodalState<'_>) -> Vec<f64> {
        let mut f = vec![0.0; 6 * s.x.len()];
        let ip = self.interpolation(s.c);
        self.add_internal_forces(s.x, &ip, None, None, &mut f);
        f
    }

    /// Internal forces and their tangent ∂f/∂(δx_j, δθ_j) (6n × 6n), δθ_j spatial rotation
    /// increments (R_j ← exp(δθ̃_j) R_j), by forward-mode differentiation (one pass per node
    /// with the node's 6 directions).
    pub fn internal_forces_and_tangent(&self, s: NodalState<'_>) -> (Vec<f64>, DMatrix<f64>) {
        let f = self.internal_forces(s);
        let xs = lifted::<D3>(s.x);
        let mut kt = self.rotation_columns(s, |ip, out| {
            self.add_internal_forces(&xs[..s.x.len()], ip, None, None, out);
        });
        self.add_position_columns(s, None, &mut kt);
        (f, kt)
    }

    /// The 6n × 6n matrix whose columns `6j + 3 .. 6j + 6` are the derivatives of `eval`
    /// (which adds 6n forces for seeded nodal rotations) with respect to δθ_j, one dual pass
    /// per node; the position columns are zero.
    fn rotation_columns(
        &self,
        s: NodalState<'_>,
        mut eval: impl FnMut(&Interpolation<D3>, &mut [D3]),
    ) -> DMatrix<f64> {
        let n = s.x.len();
        let mut out = DMatrix::zeros(6 * n, 6 * n);
        let mut f = [D3::from_re(0.0); 6 * MAX_NODES];
        for j in 0..n {
            let cs = seeded_rotations(s.c, j);
            let ip = self.interpolation(&cs[..n]);
            f[..6 * n].fill(D3::from_re(0.0));
            eval(&ip, &mut f[..6 * n]);
            for (r, v) in f[..6 * n].iter().enumerate() {
                for (a, d) in eps3(v).into_iter().enumerate() {
                    out[(r, 6 * j + 3 + a)] = d;
                }
            }
        }
        out
    }

    /// Adds the derivatives ∂f/∂x_j of the internal forces (with the loads `extra`, which do
    /// not depend on the positions) in closed form (module documentation) into the columns
    /// `6j .. 6j + 3` of `out`; returns the frames Λ at the stiffness Gauss points, for
    /// ∂ε/∂x_j = [N_j′ Λᵀ; 0].
    fn add_position_columns(
        &self,
        s: NodalState<'_>,
        extra: Option<&[Vector6<f64>]>,
        out: &mut DMatrix<f64>,
    ) -> [Matrix3<f64>; MAX_NODES] {
        use crate::rotation::skew;
        let n = s.x.len();
        let ip = self.interpolation(s.c);
        let c_ne = self.stiffness.fixed_view::<3, 3>(0, 0).into_owned();
        let c_me = self.stiffness.fixed_view::<3, 3>(3, 0).into_owned();
        let mut frames = [Matrix3::zeros(); MAX_NODES];
        for (g, ((gp, eps0), frame)) in self
            .gauss
            .iter()
            .zip(&self.eps0)
            .zip(frames.iter_mut())
            .enumerate()
        {
            let mut st = self.state_at(s.x, &ip, &gp.n, &gp.dn, eps0);
            if let Some(d) = extra {
                st.loads += d[g];
            }
            let lam = st.frame;
            let nf = lam * st.loads.fixed_rows::<3>(0);
            let a_n = lam * c_ne * lam.transpose();
            let a_m = lam * c_me * lam.transpose();
            // ∂(x′ × n)/∂x′ = −ñ + x̃′ A_n
            let arm = skew(&st.dx) * a_n - skew(&nf);
            for j in 0..n {
                let dj = gp.weight * gp.dn[j];
                for i in 0..n {
                    let (ni, di) = (gp.n[i] * dj, gp.dn[i] * dj);
                    let mut fx = out.view_mut((6 * i, 6 * j), (3, 3));
                    fx += a_n * di;
                    let mut fm = out.view_mut((6 * i + 3, 6 * j), (3, 3));
                    fm += a_m * di - arm * ni;
                }
            }
            *frame = lam;
        }
        frames
    }

    /// Adds to `out` the inertial forces ∫ N_i [f_I; m_I] ds (6 per node) for nodal
    /// accelerations `acc` (ẍ_i), angular velocities `omega` and angular accelerations `alpha`
    /// (spatial), with (from ḣ and ġ + ẋ × h of eq. 31, h = m ẋ + ω × η, g = η × ẋ + ι ω):
    ///   f_I = m ẍ − η̃ ω̇ + ω̃ ω̃ η,   m_I = η̃ ẍ + ι ω̇ + ω̃ ι ω,
    /// η = Λ η*, ι = Λ ι* Λᵀ (eq. 38). Accelerations and angular velocities are interpolated
    /// with the shape functions (eq. 33, 37).
    fn add_inertial_forces<T: RealField + Copy>(
        &self,
        ip: &Interpolation<T>,
        omega: &[Vector3<T>],
        acc: &[Vector3<T>],
        alpha: &[Vector3<T>],
        out: &mut [T],
    ) {
        let nodes = omega.len();
        let m = k::<T>(self.mass[(0, 0)]);
        let eta_star = self.eta_star.map(k::<T>);
        // a section with its mass centre on the reference line (η* = 0) has no η terms
        let centred = self.mass_centred();
        for gp in &self.mass_gauss {
            let (mut l, mut w, mut a, mut al) = (
                Vector3::zeros(),
                Vector3::zeros(),
                Vector3::zeros(),
                Vector3::zeros(),
            );
            for i in 0..nodes {
                let ni = k::<T>(gp.n[i]);
                l += ip.local[i] * ni;
                w += omega[i] * ni;
                a += acc[i] * ni;
                al += alpha[i] * ni;
            }
            let frame = ip.frame_r * rotation_matrix(&l);
            // ι v = Λ ι* Λᵀ v
            let iota = |v: &Vector3<T>| frame * mul3(&self.iota_star, &frame.tr_mul(v));
            let (fi, mi) = if centred {
                (a * m, iota(&al) + w.cross(&iota(&w)))
            } else {
                let eta = frame * eta_star;
                // −η̃ ω̇ = −η × ω̇ = ω̇ × η
                (
                    a * m + al.cross(&eta) + w.cross(&w.cross(&eta)),
                    eta.cross(&a) + iota(&al) + w.cross(&iota(&w)),
                )
            };
            let wt = k::<T>(gp.weight);
            for i in 0..nodes {
                let ni = k::<T>(gp.n[i]) * wt;
                for d in 0..3 {
                    out[6 * i + d] += fi[d] * ni;
                    out[6 * i + 3 + d] += mi[d] * ni;
                }
            }
        }
    }

    /// Inertial forces at a state with nodal angular velocities `omega`, accelerations `acc`
    /// and angular accelerations `alpha` (see `add_inertial_forces`).
    pub fn inertial_forces(
        &self,
        s: NodalState<'_>,
        omega: &[Vector3<f64>],
        acc: &[Vector3<f64>],
        alpha: &[Vector3<f64>],
    ) -> Vec<f64> {
        let mut f = vec![0.0; 6 * s.x.len()];
        let ip = self.interpolation(s.c);
        self.add_inertial_forces(&ip, omega, acc, alpha, &mut f);
        f
    }

    /// Derivatives of the inertial forces with respect to the nodal spatial rotation
    /// increments δθ_j (R_j ← exp(δθ̃_j) R_j: η and ι turn with the section) and to the nodal
    /// angular velocities ω_j, both 6n × 3n, by forward-mode differentiation.
    pub fn inertia_tangent(
        &self,
        s: NodalState<'_>,
        omega: &[Vector3<f64>],
        acc: &[Vector3<f64>],
        alpha: &[Vector3<f64>],
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = s.x.len();
        let (w, a, al) = (lifted(omega), lifted(acc), lifted(alpha));
        let pos = self.rotation_columns(s, |ip, out| {
            self.add_inertial_forces(ip, &w[..n], &a[..n], &al[..n], out);
        });
        let vel = self.gyroscopic_columns(s, omega);
        let theta_cols = |m: &DMatrix<f64>| {
            DMatrix::from_fn(6 * n, 3 * n, |r, c| m[(r, 6 * (c / 3) + 3 + c % 3)])
        };
        (theta_cols(&pos), theta_cols(&vel))
    }

    /// ∂(inertial forces)/∂(v_j, ω_j), 6n × 6n (the v columns are zero), in closed form: with
    /// ω = Σ N_j ω_j, δ(ω̃ω̃η) = −((ω × η)~ + ω̃ η̃) δω and δ(ω̃ιω) = (ω̃ι − (ιω)~) δω, so
    /// ∂F_i/∂ω_j = ∫ N_i N_j [−(ω × η)~ − ω̃η̃; ω̃ι − (ιω)~] ds (the accelerations enter
    /// linearly and do not contribute).
    fn gyroscopic_columns(&self, s: NodalState<'_>, omega: &[Vector3<f64>]) -> DMatrix<f64> {
        use crate::rotation::skew;
        let n = s.x.len();
        let ip = self.interpolation(s.c);
        let mut out = DMatrix::zeros(6 * n, 6 * n);
        for gp in &self.mass_gauss {
            let (mut l, mut w) = (Vector3::zeros(), Vector3::zeros());
            for ((li, wi), ni) in ip.local.iter().zip(omega).zip(&gp.n) {
                l += li * *ni;
                w += wi * *ni;
            }
            let frame = ip.frame_r * rotation_matrix(&l);
            let eta = frame * self.eta_star;
            let iota = frame * self.iota_star * frame.transpose();
            let wt = skew(&w);
            let df = -skew(&w.cross(&eta)) - wt * skew(&eta);
            let dm = wt * iota - skew(&(iota * w));
            for i in 0..n {
                for j in 0..n {
                    let c = gp.weight * gp.n[i] * gp.n[j];
                    let mut f = out.view_mut((6 * i, 6 * j + 3), (3, 3));
                    f += df * c;
                    let mut m = out.view_mut((6 * i + 3, 6 * j + 3), (3, 3));
                    m += dm * c;
                }
            }
        }
        out
    }

    /// Material strain rates ε̇ = d/dt [e*; κ*] at the stiffness Gauss points for nodal
    /// velocities v_i and spatial angular velocities ω_i: the directional derivative of the
    /// strains along (v_i, ω_i) (R_i ← exp(t ω̃_i) R_i), by one dual-number evaluation. The
    /// strains are objective, so ε̇ = 0 in any rigid motion.
    fn strain_rates(&self, s: NodalState<'_>, r: &NodalRates<'_>) -> [Vector6<f64>; MAX_NODES] {
        let n = s.x.len();
        let mut xs = [Vector3::<Dual64>::zeros(); MAX_NODES];
        let mut cs = [Vector3::<Dual64>::zeros(); MAX_NODES];
        for i in 0..n {
            xs[i] = Vector3::from_fn(|a, _| Dual64::new(s.x[i][a], r.v[i][a]));
            let w = Vector3::from_fn(|a, _| Dual64::new(0.0, r.omega[i][a]));
            cs[i] = compose(&w, &s.c[i].map(Dual64::from_re));
        }
        let ip = self.interpolation(&cs[..n]);
        let mut out = [Vector6::zeros(); MAX_NODES];
        for (o, gp) in out.iter_mut().zip(&self.gauss) {
            *o = self
                .raw_state(&xs[..n], &ip, &gp.n, &gp.dn)
                .strain
                .map(|d| d.eps);
        }
        out
    }

    /// Damping loads β C* ε̇ at the stiffness Gauss points (section frame), `None` without
    /// stiffness-proportional damping.
    fn damping_loads(
        &self,
        s: NodalState<'_>,
        r: &NodalRates<'_>,
        d: Damping,
    ) -> Option<[Vector6<f64>; MAX_NODES]> {
        (d.stiffness != 0.0).then(|| {
            self.strain_rates(s, r)
                .map(|e| self.stiffness * e * d.stiffness)
        })
    }

    /// Accelerations with the mass-proportional damping folded in: α M [v; ω] is the inertial
    /// force of the accelerations (α v, α ω) without gyroscopic terms.
    #[inline(always)]
    fn damped_accelerations(r: &NodalRates<'_>, d: Damping) -> (Nodal<f64>, Nodal<f64>) {
        let mut acc = [Vector3::zeros(); MAX_NODES];
        let mut alpha = [Vector3::zeros(); MAX_NODES];
        for i in 0..r.acc.len() {
            acc[i] = r.acc[i] + r.v[i] * d.mass;
            alpha[i] = r.alpha[i] + r.omega[i] * d.mass;
        }
        (acc, alpha)
    }

    /// The element's part of the dynamic residual, 6 per node written to `out`: internal,
    /// damping and inertial forces (Wang 2015 eq. 32–33, 37–38).
    pub fn dynamic_forces(
        &self,
        s: NodalState<'_>,
        r: &NodalRates<'_>,
        d: Damping,
        out: &mut [f64],
    ) {
        let n = self.nodes();
        assert!(
            s.x.len() == n
                && s.c.len() == n
                && [r.v, r.omega, r.acc, r.alpha].iter().all(|v| v.len() == n)
                && out.len() >= 6 * n,
            "the nodal state and rates of a {n}-node element"
        );
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked on the line above).
            #[allow(unsafe_code)]
            unsafe {
                self.dynamic_forces_avx2(s, r, d, out)
            };
            return;
        }
        self.dynamic_forces_by_count(s, r, d, out);
    }

    /// [`dynamic_forces`](Self::dynamic_forces) compiled for AVX2: the same operations in
    /// the same order without fused multiply-adds, so the same bits as the baseline code.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn dynamic_forces_avx2(
        &self,
        s: NodalState<'_>,
        r: &NodalRates<'_>,
        d: Damping,
        out: &mut [f64],
    ) {
        self.dynamic_forces_by_count(s, r, d, out);
    }

    /// Linear to quintic elements (node count `N`, stiffness points `G`) take the kernels of
    /// [`lanes`], unrolled for their counts; others the generic loops. Shipped Rotor, 0.2 s
    /// (callgrind): 926 M → 812 M instructions with the AVX2 code; example 1 860 M → 720 M.
    #[inline(always)]
    fn dynamic_forces_by_count(
        &self,
        s: NodalState<'_>,
        r: &NodalRates<'_>,
        d: Damping,
        out: &mut [f64],
    ) {
        match (s.x.len(), self.gauss.len()) {
            (2, 1) => self.dynamic_forces_of::<2, 1>(s, r, d, out),
            (2, 2) => self.dynamic_forces_of::<2, 2>(s, r, d, out),
            (3, 2) => self.dynamic_forces_of::<3, 2>(s, r, d, out),
            (3, 3) => self.dynamic_forces_of::<3, 3>(s, r, d, out),
            (4, 3) => self.dynamic_forces_of::<4, 3>(s, r, d, out),
            (4, 4) => self.dynamic_forces_of::<4, 4>(s, r, d, out),
            (5, 4) => self.dynamic_forces_of::<5, 4>(s, r, d, out),
            (5, 5) => self.dynamic_forces_of::<5, 5>(s, r, d, out),
            _ => self.dynamic_forces_with::<0, 0>(s, r, d, out),
        }
    }

    /// [`dynamic_forces`](Self::dynamic_forces) of an element of `N` nodes and `G` stiffness
    /// Gauss points.
    #[inline(always)]
    fn dynamic_forces_of<const N: usize, const G: usize>(
        &self,
        s: NodalState<'_>,
        r: &NodalRates<'_>,
        d: Damping,
        out: &mut [f64],
    ) {
        let s = NodalState {
            x: &s.x[..N],
            c: &s.c[..N],
        };
        let r = NodalRates {
            v: &r.v[..N],
            omega: &r.omega[..N],
            acc: &r.acc[..N],
            alpha: &r.alpha[..N],
        };
        self.dynamic_forces_with::<N, G>(s, &r, d, &mut out[..6 * N]);
    }

    /// The body of [`dynamic_forces`](Self::dynamic_forces), inlined into each count of
    /// nodes `N` and stiffness Gauss points `G`, the forces by the kernels of [`lanes`] (`N = 0`:
    /// counts known at run time only, the forces by the generic loops).
    #[inline(always)]
    fn dynamic_forces_with<const N: usize, const G: usize>(
        &self,
        s: NodalState<'_>,
        r: &NodalRates<'_>,
        d: Damping,
        out: &mut [f64],
    ) {
        let n = s.x.len();
        out[..6 * n].fill(0.0);
        let ip = self.interpolation(s.c);
        let extra = self.damping_loads(s, r, d);
        let extra = extra.as_ref().map(|e| &e[..]);
        let (acc, alpha) = Self::damped_accelerations(r, d);
        if N > 0 {
            self.add_internal_forces_lanes::<N, G>(s.x, &ip, extra, out);
            self.add_inertial_forces_lanes::<N>(&ip, r.omega, &acc[..n], &alpha[..n], out);
        } else {
            self.add_internal_forces(s.x, &ip, extra, None, out);
            self.add_inertial_forces(&ip, r.omega, &acc[..n], &alpha[..n], out);
        }
    }

    /// Derivatives of [`dynamic_forces`](Self::dynamic_forces) (see [`DynamicTangent`]).
    pub fn dynamic_tangent(
        &self,
        s: NodalState<'_>,
        r: &NodalRates<'_>,
        d: Damping,
    ) -> DynamicTangent {
        let n = s.x.len();
        let ng = self.gauss.len();
        let extra = self.damping_loads(s, r, d);
        let (acc, alpha) = Self::damped_accelerations(r, d);
        let (xs, w, a, al) = (
            lifted::<D3>(s.x),
            lifted::<D3>(r.omega),
            lifted::<D3>(&acc[..n]),
            lifted::<D3>(&alpha[..n]),
        );
        // strain derivatives ∂ε_g/∂(δx_j, δθ_j) for the stiffness-proportional damping
        let mut de = vec![[[0.0; 6]; 6]; ng * n];
        let mut node = 0;
        let mut position = self.rotation_columns(s, |ip, out| {
            let mut strains = [Vector6::zeros(); MAX_NODES];
            self.add_internal_forces(
                &xs[..n],
                ip,
                extra.as_ref().map(|e| &e[..]),
                Some(&mut strains),
                out,
            );
            self.add_inertial_forces(ip, &w[..n], &a[..n], &al[..n], out);
            for g in 0..ng {
                for (row, v) in strains[g].iter().enumerate() {
                    de[g * n + node][row][3..].copy_from_slice(&eps3(v));
                }
            }
            node += 1;
        });
        let frames = self.add_position_columns(s, extra.as_ref().map(|e| &e[..]), &mut position);
        // ∂e*_g/∂x_j = N_j′ Λ_gᵀ, ∂κ*/∂x_j = 0
        for (g, (gp, frame)) in self.gauss.iter().zip(&frames).enumerate() {
            for j in 0..n {
                for (row, de_row) in de[g * n + j][..3].iter_mut().enumerate() {
                    for dir in 0..3 {
                        de_row[dir] = gp.dn[j] * frame[(dir, row)];
                    }
                }
            }
        }
        let mass = self.mass_matrix(s);
        let mut velocity = self.gyroscopic_columns(s, r.omega);
        if d.mass != 0.0 {
            velocity += &mass * d.mass;
        }
        if d.stiffness != 0.0 {
            // ∂(damping forces)/∂(v_j, ω_j): the nodal forces of β C* ∂ε_g/∂(x_j, θ_j)
            let ip = self.interpolation(s.c);
            for (g, gp) in self.gauss.iter().enumerate() {
                let st = self.raw_state(s.x, &ip, &gp.n, &gp.dn);
                for j in 0..n {
                    for dir in 0..6 {
                        let e = Vector6::from_fn(|row, _| de[g * n + j][row][dir]);
                        let loads = self.stiffness * e * d.stiffness;
                        let nf = st.frame * loads.fixed_rows::<3>(0);
                        let mf = st.frame * loads.fixed_rows::<3>(3);
                        let mut col = [0.0; 6 * MAX_NODES];
                        add_nodal_forces(gp, &st.dx, &nf, &mf, n, &mut col);
                        for (rr, v) in col[..6 * n].iter().enumerate() {
                            velocity[(rr, 6 * j + dir)] += v;
                        }
                    }
                }
            }
        }
        DynamicTangent {
            position,
            velocity,
            mass,
        }
    }

    /// The consistent mass matrix ∂f_I/∂[ẍ_j; ω̇_j] = ∫ N_i N_j [[m I, η̃ᵀ], [η̃, ι]] ds
    /// (eq. 37), spatial.
    pub fn mass_matrix(&self, s: NodalState<'_>) -> DMatrix<f64> {
        let n = s.x.len();
        let ip = self.interpolation(s.c);
        let mut out = DMatrix::zeros(6 * n, 6 * n);
        for gp in &self.mass_gauss {
            let st = self.raw_state(s.x, &ip, &gp.n, &gp.dn);
            let et = crate::rotation::skew(&(st.frame * self.eta_star));
            let mut ms = Matrix6::zeros();
            ms.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(Matrix3::identity() * self.mass[(0, 0)]));
            ms.fixed_view_mut::<3, 3>(0, 3).copy_from(&et.transpose());
            ms.fixed_view_mut::<3, 3>(3, 0).copy_from(&et);
            ms.fixed_view_mut::<3, 3>(3, 3)
                .copy_from(&(st.frame * self.iota_star * st.frame.transpose()));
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

    /// qᵀ M q for the consistent mass M of [`mass_matrix`](Self::mass_matrix) and the nodal
    /// velocities q = [ẋ_i; ω_i] (6 per node), without forming M: with the interpolated
    /// v = Σ N_i ẋ_i, ω = Σ N_i ω_i at each mass Gauss point,
    /// [v; ω]ᵀ [[m I, η̃ᵀ], [η̃, ι]] [v; ω] = m v·v + 2 ω·(η × v) + ω·ι ω (twice the kinetic
    /// energy density of eq. 31).
    pub fn mass_quadratic(&self, s: NodalState<'_>, q: &[f64]) -> f64 {
        let ip = self.interpolation(s.c);
        let m = self.mass[(0, 0)];
        let mut sum = 0.0;
        for gp in &self.mass_gauss {
            let st = self.raw_state(s.x, &ip, &gp.n, &gp.dn);
            let (mut v, mut w) = (Vector3::zeros(), Vector3::zeros());
            for (qi, ni) in q.chunks_exact(6).zip(&gp.n) {
                v += Vector3::new(qi[0], qi[1], qi[2]) * *ni;
                w += Vector3::new(qi[3], qi[4], qi[5]) * *ni;
            }
            let eta = st.frame * self.eta_star;
            let iota_w = st.frame * (self.iota_star * (st.frame.transpose() * w));
            sum += gp.weight * (m * v.dot(&v) + 2.0 * w.dot(&eta.cross(&v)) + w.dot(&iota_w));
        }
        sum
    }

    /// The strain energy ½ ∫ εᵀ C* ε ds at the stiffness Gauss points (eq. 30's energy, of
    /// which the internal forces are the derivative along the nodal increments).
    pub fn strain_energy(&self, s: NodalState<'_>) -> f64 {
        let ip = self.interpolation(s.c);
        self.gauss
            .iter()
            .zip(&self.eps0)
            .map(|(gp, eps0)| {
                let st = self.state_at(s.x, &ip, &gp.n, &gp.dn, eps0);
                0.5 * gp.weight * st.strain.dot(&st.loads)
            })
            .sum()
    }

    /// The undeformed section frame Λ0(ξ) (the interpolated reference frames).
    pub fn reference_frame_at(&self, xi: f64) -> Matrix3<f64> {
        self.frame_at(&[Vector3::zeros(); MAX_NODES][..self.nodes()], xi)
    }

    /// The section frame Λ(ξ) = Λ_r R(Σ N_i(ξ) l_i) for nodal rotations `c` (R_i) alone:
    /// the frame of [`section_at`](Self::section_at), bit for bit, without its positions,
    /// strains and loads.
    pub fn frame_at(&self, c: &[Vector3<f64>], xi: f64) -> Matrix3<f64> {
        let (n, _) = lagrange(self.order, xi);
        let ip = self.interpolation(c);
        let mut l = Vector3::zeros();
        for (li, &ni) in ip.local.iter().zip(&n).take(c.len()) {
            l += li * ni;
        }
        ip.frame_r * rotation_matrix(&l)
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
        let dn = d.map(|v| v / self.jacobian);
        let zero = [Vector3::zeros(); MAX_NODES];
        let eps0 = self
            .raw_state(
                &self.x0,
                &self.interpolation(&zero[..self.x0.len()]),
                &n,
                &dn,
            )
            .strain;
        self.state_at(x, &self.interpolation(c), &n, &dn, &eps0)
    }
}

/// Adds the nodal forces of the spatial section force `nf` and moment `mf` at Gauss point
/// `gp` (with x′ = `dx`): f_i^x += w N_i′ n, f_i^ψ += w (N_i′ m − N_i x′ × n).
fn add_nodal_forces<T: RealField + Copy>(
    gp: &GaussPoint,
    dx: &Vector3<T>,
    nf: &Vector3<T>,
    mf: &Vector3<T>,
    nodes: usize,
    out: &mut [T],
) {
    let moment_arm = dx.cross(nf);
    let w = k::<T>(gp.weight);
    for i in 0..nodes {
        let (ni, di) = (k::<T>(gp.n[i]) * w, k::<T>(gp.dn[i]) * w);
        for a in 0..3 {
            out[6 * i + a] += nf[a] * di;
            out[6 * i + 3 + a] += mf[a] * di - moment_arm[a] * ni;
        }
    }
}

mod lanes;
#[cfg(test)]
mod tests;
