//! The variational asymptotic section analysis (Wang 2015 §2.3; Yu, Hodges, Volovoi &
//! Cesnik 2002, Int. J. Solids Struct. 39, 5101–5121): warping solves, the classical 4×4
//! stiffness, the generalized Timoshenko 6×6 stiffness C*, the sectional mass matrix M*
//! (eq. 24–25) and the mass, tension and shear centres.
//!
//! With w = S V and the operators of [`super::operators`], the section energy gives
//!   E = ∫(ΓhS)ᵀD(ΓhS), Dhε = ∫(ΓhS)ᵀDΓε, Dεε = ∫ΓεᵀDΓε,
//!   Dhl = ∫(ΓhS)ᵀD(ΓlS), Dlε = ∫(ΓlS)ᵀDΓε, Dll = ∫(ΓlS)ᵀD(ΓlS).
//! 1. Classical: E V0 = −Dhε, A = Dεε + V0ᵀDhε.
//! 2. First order (strain derivatives), from the Euler–Lagrange equation of the energy after
//!    integration by parts along x1: E V1 = Dhlᵀ V0 + Dlε − Dhl V0.
//! 3. The 3D energy density of w = S(V0 ε̄ + V1 ε̄′) is ε̄ᵀAε̄ + 2ε̄ᵀBε̄′ + ε̄′ᵀCε̄′ with
//!    B = V0ᵀDhlV0 + DlεᵀV0 and C = sym(V0ᵀDllV0 + V1ᵀ(DhlV0 + DhlᵀV0 + Dlε)); its stress
//!    resultants are F = Aε̄ + (B − Bᵀ)ε̄′.
//! 4. Equilibrium without distributed loads, M2′ = N3 and M3′ = −N2, ties the strain
//!    derivatives to the shear forces f = [N2, N3]: ε̄′ = Q f with Q = A⁻¹ Qe,
//!    `Qe = [[0,0],[0,0],[0,1],[−1,0]]`.
//! 5. Writing the energy density in terms of (F, f) gives the Timoshenko compliance; its block
//!    inverse is C* = [[X, Y], [Yᵀ, G]] with G⁻¹ = Qᵀ(C − BᵀA⁻¹B)Q, Y = −BᵀQG and
//!    X = A + YG⁻¹Yᵀ, reordered into [γ11, 2γ12, 2γ13, κ1, κ2, κ3].

use super::material::Material;
use super::mesh::{Mesh, MeshError};
use super::operators::{d_times_h, gamma_eps, gamma_h, h_times, l_times, MAX_DOFS};
use super::shape::MAX_NODES;
use super::warping::{tr_mul, EnergyAssembly, WarpingSolver};
use nalgebra::{DMatrix, Matrix2, Matrix4, Matrix6, SMatrix};
use std::fmt;

/// Why a section could not be analysed.
#[derive(Clone, Debug, PartialEq)]
pub enum SectionError {
    /// The mesh is invalid.
    Mesh(MeshError),
    /// The linear algebra failed (with the reason).
    Solve(String),
    /// A recovery point lies outside the section.
    PointOutside {
        /// The point (x2, x3).
        point: [f64; 2],
    },
}

impl fmt::Display for SectionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SectionError::Mesh(e) => write!(f, "{e}"),
            SectionError::Solve(s) => write!(f, "section analysis failed: {s}"),
            SectionError::PointOutside { point } => write!(
                f,
                "point (x2, x3) = ({}, {}) lies outside the section",
                point[0], point[1]
            ),
        }
    }
}

impl std::error::Error for SectionError {}

impl From<MeshError> for SectionError {
    fn from(e: MeshError) -> Self {
        SectionError::Mesh(e)
    }
}

/// Index of each classical strain [γ11, κ1, κ2, κ3] in the 6-vector [γ11, 2γ12, 2γ13, κ1, κ2, κ3].
pub const CLASSICAL_IN_6: [usize; 4] = [0, 3, 4, 5];
/// Index of each transverse shear strain [2γ12, 2γ13] in the 6-vector.
pub const SHEAR_IN_6: [usize; 2] = [1, 2];

/// The sectional properties, in the orders of docs/accuracy.md.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionProperties {
    /// Timoshenko stiffness C* over [γ11, 2γ12, 2γ13, κ1, κ2, κ3].
    pub stiffness: Matrix6<f64>,
    /// Classical (Euler–Bernoulli) stiffness over [γ11, κ1, κ2, κ3].
    pub classical: Matrix4<f64>,
    /// Mass matrix M* of eq. 24 over [v1, v2, v3, ω1, ω2, ω3].
    pub mass: Matrix6<f64>,
    /// Mass per unit length m.
    pub mass_per_length: f64,
    /// Area.
    pub area: f64,
    /// Mass centre (x2, x3).
    pub mass_center: [f64; 2],
    /// Tension centre (x2, x3): an axial force there causes no bending.
    pub tension_center: [f64; 2],
    /// Shear centre (x2, x3): a transverse force there causes no twist.
    pub shear_center: [f64; 2],
}

/// A solved section: its properties and what recovery needs (warping modes, matrices).
pub struct SectionAnalysis {
    pub(super) mesh: Mesh,
    /// Element stiffnesses in the section frame.
    pub(super) d: Vec<Matrix6<f64>>,
    /// Zeroth- and first-order warping modes (dofs × 4 each).
    pub(super) v0: DMatrix<f64>,
    pub(super) v1: DMatrix<f64>,
    pub(super) a_inv: Matrix4<f64>,
    /// B − Bᵀ (the antisymmetric part that enters the stress resultants, times 2).
    pub(super) b_skew: Matrix4<f64>,
    /// Q = A⁻¹Qe: ε̄′ = Q f.
    pub(super) q: SMatrix<f64, 4, 2>,
    pub(super) properties: SectionProperties,
}

impl SectionAnalysis {
    /// The sectional properties.
    pub fn properties(&self) -> &SectionProperties {
        &self.properties
    }

    /// The analysed mesh.
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }
}

/// Equilibrium of the shear forces, M2′ = N3 and M3′ = −N2, as the 4×2 matrix Qe mapping
/// f = [N2, N3] to the derivatives of [N1, M1, M2, M3].
fn equilibrium_qe() -> SMatrix<f64, 4, 2> {
    SMatrix::<f64, 4, 2>::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0, 0.0)
}

/// Cross-section analysis of a mesh made of `materials` (Element.material indexes them).
pub fn analyze(mesh: &Mesh, materials: &[Material]) -> Result<SectionAnalysis, SectionError> {
    mesh.validate(materials.len())?;
    let d: Vec<Matrix6<f64>> = mesh
        .elements
        .iter()
        .map(|el| materials[el.material].rotated(&el.axes))
        .collect();
    let n = 3 * mesh.nodes.len();

    // --- pass 1: E, Dhε, Dεε, mass integrals, HΨ
    let mut assembly = EnergyAssembly::new(
        &mesh.nodes,
        mesh.elements.iter().map(|e| e.nodes.as_slice()),
        warping_decoupled(&d),
    );
    let mut d_he = DMatrix::<f64>::zeros(n, 4);
    let mut d_ee = Matrix4::<f64>::zeros();
    let mut h_psi = DMatrix::<f64>::zeros(n, 4);
    let mut mass = MassIntegrals::default();
    let mut ke = [[0.0; MAX_DOFS]; MAX_DOFS];
    let mut dofs = Vec::new();
    for (el, de) in mesh.elements.iter().zip(&d) {
        let nn = el.kind.node_count();
        let nd = 3 * nn;
        let xy = mesh.element_coords(el);
        element_dofs(&el.nodes, &mut dofs);
        for row in ke.iter_mut().take(nd) {
            row[..nd].fill(0.0);
        }
        let mut d_he_e = [[0.0; 4]; MAX_DOFS];
        // ∫N, ∫N x2, ∫N x3 of each node
        let mut n_moments = [[0.0; 3]; MAX_NODES];
        let rho = materials[el.material].density;
        for &(xi, eta, w) in el.kind.quadrature() {
            let p = el.kind.map(&xy, xi, eta);
            let wd = w * p.det;
            let cols = gamma_h(&p, nn);
            let dcols = d_times_h(de, &cols[..nd]);
            // Γε is zero below row 3: D Γε needs D's first three columns, Γεᵀ D Γε its 3×3 corner
            let ge = gamma_eps(p.x).fixed_rows::<3>(0).into_owned();
            let dge = de.fixed_columns::<3>(0) * ge;
            for i in 0..nd {
                for j in i..nd {
                    ke[i][j] += wd * cols[i].dot(|r| dcols[j][r]);
                }
                for (c, v) in d_he_e[i].iter_mut().enumerate() {
                    *v += wd * cols[i].dot(|r| dge[(r, c)]);
                }
            }
            d_ee += ge.transpose() * dge.fixed_rows::<3>(0) * wd;
            mass.add(p.x, rho * wd, wd);
            for (k, m) in n_moments.iter_mut().take(nn).enumerate() {
                let nw = p.n[k] * wd;
                m[0] += nw;
                m[1] += nw * p.x[0];
                m[2] += nw * p.x[1];
            }
        }
        scatter4(&dofs, &d_he_e, &mut d_he);
        for (&node, m) in el.nodes.iter().zip(&n_moments) {
            h_psi[(3 * node, 0)] += m[0];
            h_psi[(3 * node + 1, 1)] += m[0];
            h_psi[(3 * node + 2, 2)] += m[0];
            h_psi[(3 * node + 1, 3)] -= m[2];
            h_psi[(3 * node + 2, 3)] += m[1];
        }
        assembly.add_upper(&el.nodes, &ke);
    }
    let mut psi = DMatrix::<f64>::zeros(n, 4);
    for (k, x) in mesh.nodes.iter().enumerate() {
        psi[(3 * k, 0)] = 1.0;
        psi[(3 * k + 1, 1)] = 1.0;
        psi[(3 * k + 2, 2)] = 1.0;
        psi[(3 * k + 1, 3)] = -x[1];
        psi[(3 * k + 2, 3)] = x[0];
    }
    let solver = assembly
        .factor(psi, h_psi)
        .map_err(|e| SectionError::Solve(e.0))?;

    // --- classical: E V0 = −Dhε, A = Dεε + V0ᵀDhε
    let v0 = solver.solve(&(-&d_he));
    let a = sym4(&(d_ee + to4(&tr_mul(&v0, &d_he))));
    let a_inv = a
        .try_inverse()
        .ok_or_else(|| SectionError::Solve("the classical stiffness is singular".into()))?;

    // --- pass 2: products with Dhl, Dlε, Dll
    let first = first_order_terms(mesh, &d, &v0);
    let v1 = solve_first_order(&solver, &first);
    let b = to4(&tr_mul(&v0, &first.dhl_v0)) + to4(&tr_mul(&first.dle, &v0));
    let c = sym4(
        &(first.v0_dll_v0 + to4(&tr_mul(&v1, &(&first.dhl_v0 + &first.dhlt_v0 + &first.dle)))),
    );

    // --- Timoshenko transformation
    let q = a_inv * equilibrium_qe();
    let g_inv = q.transpose() * (c - b.transpose() * a_inv * b) * q;
    let g_inv = 0.5 * (g_inv + g_inv.transpose());
    let g: Matrix2<f64> = g_inv
        .try_inverse()
        .ok_or_else(|| SectionError::Solve("the transverse shear compliance is singular".into()))?;
    let y = -b.transpose() * q * g;
    let x = a + y * g_inv * y.transpose();
    let stiffness = assemble_timoshenko(&sym4(&x), &y, &g);

    let area = mass.area;
    let properties = SectionProperties {
        stiffness,
        classical: a,
        mass: mass.matrix(),
        mass_per_length: mass.m,
        area,
        mass_center: mass.center(),
        tension_center: tension_center(&a_inv),
        shear_center: shear_center(&stiffness),
    };
    Ok(SectionAnalysis {
        mesh: mesh.clone(),
        d,
        v0,
        v1,
        a_inv,
        b_skew: b - b.transpose(),
        q,
        properties,
    })
}

/// The global dofs (3 a node) of an element's nodes.
pub(super) fn element_dofs(nodes: &[usize], dofs: &mut Vec<usize>) {
    dofs.clear();
    dofs.extend(nodes.iter().flat_map(|&n| [3 * n, 3 * n + 1, 3 * n + 2]));
}

/// Adds element rows `local` (element dofs × 4) into the rows `dofs` of `global`.
fn scatter4(dofs: &[usize], local: &[[f64; 4]], global: &mut DMatrix<f64>) {
    for (&g, row) in dofs.iter().zip(local) {
        for (c, &v) in row.iter().enumerate() {
            global[(g, c)] += v;
        }
    }
}

/// Whether no element's D couples the strains of the antiplane warping w1 (2ε12, 2ε13) with
/// those of the in-plane warping (ε22, 2ε23, ε33), as for isotropic materials and
/// orthotropic ones with a material axis along x1: then every w1–(w2, w3) entry of E is an
/// exact zero.
fn warping_decoupled(d: &[Matrix6<f64>]) -> bool {
    d.iter()
        .all(|de| (1..3).all(|r| (3..6).all(|c| de[(r, c)] == 0.0 && de[(c, r)] == 0.0)))
}

fn to4(m: &DMatrix<f64>) -> Matrix4<f64> {
    Matrix4::from_fn(|i, j| m[(i, j)])
}

fn sym4(m: &Matrix4<f64>) -> Matrix4<f64> {
    0.5 * (m + m.transpose())
}

/// The terms of the first-order problem: Dhl V0, Dhlᵀ V0, Dlε (dofs × 4) and V0ᵀ Dll V0.
struct FirstOrder {
    dhl_v0: DMatrix<f64>,
    dhlt_v0: DMatrix<f64>,
    dle: DMatrix<f64>,
    v0_dll_v0: Matrix4<f64>,
}

fn first_order_terms(mesh: &Mesh, d: &[Matrix6<f64>], v0: &DMatrix<f64>) -> FirstOrder {
    let n = v0.nrows();
    let mut out = FirstOrder {
        dhl_v0: DMatrix::zeros(n, 4),
        dhlt_v0: DMatrix::zeros(n, 4),
        dle: DMatrix::zeros(n, 4),
        v0_dll_v0: Matrix4::zeros(),
    };
    let mut dofs = Vec::new();
    let mut v0e = [[0.0; 4]; MAX_DOFS];
    for (el, de) in mesh.elements.iter().zip(d) {
        let nn = el.kind.node_count();
        let nd = 3 * nn;
        let xy = mesh.element_coords(el);
        element_dofs(&el.nodes, &mut dofs);
        for (row, &g) in v0e.iter_mut().zip(&dofs) {
            for (c, v) in row.iter_mut().enumerate() {
                *v = v0[(g, c)];
            }
        }
        let mut dhl_v0 = [[0.0; 4]; MAX_DOFS];
        let mut dhlt_v0 = [[0.0; 4]; MAX_DOFS];
        let mut dle = [[0.0; 4]; MAX_DOFS];
        for &(xi, eta, w) in el.kind.quadrature() {
            let p = el.kind.map(&xy, xi, eta);
            let wd = w * p.det;
            let cols = gamma_h(&p, nn);
            // Γl S V0 and Γε are zero below row 3, and Γl S picks rows 0..3 of what it
            // multiplies: the products skip those zero rows and unused rows
            let l_v0 = l_times(&p, &v0e[..nd]).fixed_rows::<3>(0).into_owned(); // Γl S V0
            let bh_v0 = h_times(&cols[..nd], &v0e[..nd]); // Γh S V0
            let d_l_v0 = de.fixed_columns::<3>(0) * l_v0;
            let d_bh_v0 = de.fixed_rows::<3>(0) * bh_v0;
            let dge = de.fixed_view::<3, 3>(0, 0) * gamma_eps(p.x).fixed_rows::<3>(0);
            for i in 0..nd {
                let (k, comp) = (i / 3, i % 3);
                let nk = p.n[k] * wd;
                for c in 0..4 {
                    // (Γh S)ᵀ D Γl S V0, (Γl S)ᵀ D Γh S V0 and (Γl S)ᵀ D Γε
                    dhl_v0[i][c] += wd * cols[i].dot(|r| d_l_v0[(r, c)]);
                    dhlt_v0[i][c] += nk * d_bh_v0[(comp, c)];
                    dle[i][c] += nk * dge[(comp, c)];
                }
            }
            out.v0_dll_v0 += l_v0.transpose() * d_l_v0.fixed_rows::<3>(0) * wd;
        }
        scatter4(&dofs, &dhl_v0[..nd], &mut out.dhl_v0);
        scatter4(&dofs, &dhlt_v0[..nd], &mut out.dhlt_v0);
        scatter4(&dofs, &dle[..nd], &mut out.dle);
    }
    out
}

/// E V1 = Dhlᵀ V0 + Dlε − Dhl V0.
fn solve_first_order(solver: &WarpingSolver, t: &FirstOrder) -> DMatrix<f64> {
    solver.solve(&(&t.dhlt_v0 + &t.dle - &t.dhl_v0))
}

/// Places X (classical block), Y (coupling) and G (shear block) into the 6×6 order.
fn assemble_timoshenko(x: &Matrix4<f64>, y: &SMatrix<f64, 4, 2>, g: &Matrix2<f64>) -> Matrix6<f64> {
    let mut s = Matrix6::zeros();
    for i in 0..4 {
        for j in 0..4 {
            s[(CLASSICAL_IN_6[i], CLASSICAL_IN_6[j])] = x[(i, j)];
        }
        for j in 0..2 {
            s[(CLASSICAL_IN_6[i], SHEAR_IN_6[j])] = y[(i, j)];
            s[(SHEAR_IN_6[j], CLASSICAL_IN_6[i])] = y[(i, j)];
        }
    }
    for i in 0..2 {
        for j in 0..2 {
            s[(SHEAR_IN_6[i], SHEAR_IN_6[j])] = 0.5 * (g[(i, j)] + g[(j, i)]);
        }
    }
    s
}

/// Tension centre from the classical compliance a = A⁻¹: an axial force N1 acting at (x2, x3)
/// is N1 with M2 = x3 N1, M3 = −x2 N1 at the reference point; it bends nothing when
/// κ2 = κ3 = 0, i.e. a[2..4] · [1, 0, x3, −x2] = 0, two equations for (x2, x3).
pub fn tension_center(a: &Matrix4<f64>) -> [f64; 2] {
    // unknowns (x2, x3): −a[i][3] x2 + a[i][2] x3 = −a[i][0], i = 2, 3
    let m = Matrix2::new(-a[(2, 3)], a[(2, 2)], -a[(3, 3)], a[(3, 2)]);
    let rhs = nalgebra::Vector2::new(-a[(2, 0)], -a[(3, 0)]);
    m.try_inverse()
        .map(|mi| {
            let s = mi * rhs;
            [s[0], s[1]]
        })
        .unwrap_or([0.0, 0.0])
}

/// Shear centre from the Timoshenko compliance S = C*⁻¹: transverse forces (N2, N3) acting at
/// (x2, x3) add M1 = x2 N3 − x3 N2; no twist (κ1 = 0, row 3 of S) for either force gives
/// `x3 = S[3][1] / S[3][3]` and `x2 = −S[3][2] / S[3][3]`.
pub fn shear_center(stiffness: &Matrix6<f64>) -> [f64; 2] {
    match stiffness.try_inverse() {
        Some(s) if s[(3, 3)] != 0.0 => [-s[(3, 2)] / s[(3, 3)], s[(3, 1)] / s[(3, 3)]],
        _ => [0.0, 0.0],
    }
}

/// Running sums of the section's mass and area integrals (eq. 25).
#[derive(Default)]
struct MassIntegrals {
    area: f64,
    m: f64,
    /// ∫ρ x2, ∫ρ x3
    first: [f64; 2],
    /// ∫ρ x2², ∫ρ x3², ∫ρ x2 x3
    second: [f64; 3],
}

impl MassIntegrals {
    fn add(&mut self, x: [f64; 2], rho_w: f64, w: f64) {
        self.area += w;
        self.m += rho_w;
        self.first[0] += rho_w * x[0];
        self.first[1] += rho_w * x[1];
        self.second[0] += rho_w * x[0] * x[0];
        self.second[1] += rho_w * x[1] * x[1];
        self.second[2] += rho_w * x[0] * x[1];
    }

    fn center(&self) -> [f64; 2] {
        if self.m > 0.0 {
            [self.first[0] / self.m, self.first[1] / self.m]
        } else {
            [0.0, 0.0]
        }
    }

    /// M* = [[m I, η̃ᵀ], [η̃, ι]] with η = ∫ρ s, s = (0, x2, x3), ι = ∫ρ s̃ s̃ᵀ.
    fn matrix(&self) -> Matrix6<f64> {
        let eta = nalgebra::Vector3::new(0.0, self.first[0], self.first[1]);
        let eta_t = skew(&eta);
        let [i22, i33, i23] = self.second; // ∫ρx2², ∫ρx3², ∫ρx2x3
        let iota = nalgebra::Matrix3::new(i22 + i33, 0.0, 0.0, 0.0, i33, -i23, 0.0, -i23, i22);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(nalgebra::Matrix3::identity() * self.m));
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&eta_t.transpose());
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&eta_t);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&iota);
        m
    }
}

/// ṽ with ṽ u = v × u.
fn skew(v: &nalgebra::Vector3<f64>) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::new(0.0, -v[2], v[1], v[2], 0.0, -v[0], -v[1], v[0], 0.0)
}
