//! The variational asymptotic section analysis (Wang 2015 §2.3; Yu, Hodges, Volovoi &
//! Cesnik 2002, Int. J. Solids Struct. 39, 5101–5121): warping solves, the classical 4×4
//! stiffness, the generalized Timoshenko 6×6 stiffness C*, the sectional mass matrix M*
//! (eq. 24–25) and the mass, tension and shear centres.
//!
//! With w = S V and the operators of [`super::operators`], the section energy gives
//!   E = ∫(ΓhS)ᵀD(ΓhS), Dhε = ∫(ΓhS)ᵀDΓε, Dεε = ∫ΓεᵀDΓε,
//!   Dhl = ∫(ΓhS)ᵀD(ΓlS), Dlε = ∫(ΓlS)ᵀDΓε, Dll = ∫(ΓlS)ᵀD(ΓlS);
//!   E, Dhε and Dlε element by element as shape-function integrals times constant blocks
//!   of D ([`super::element`]), the products with Dhl and Dll by quadrature of S V0.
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

use super::element::{MaterialBlocks, ShapeIntegrals};
use super::material::Material;
use super::mesh::{Mesh, MeshError};
use super::operators::gamma_eps;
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
    let d = element_stiffnesses(mesh, materials);
    let n = 3 * mesh.nodes.len();

    // --- pass 1: E, Dhε, Dlε, Dεε, mass integrals, HΨ
    let elements: Vec<&[usize]> = mesh.elements.iter().map(|e| e.nodes.as_slice()).collect();
    let mut assembly = EnergyAssembly::new(&mesh.nodes, &elements, warping_decoupled(&d));
    let ElementTerms {
        d_he,
        d_le,
        d_ee,
        h_psi,
        mass,
    } = element_terms(mesh, materials, &d, &mut assembly);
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
    // solved for Dhε and negated: the solve is linear and exact under a change of sign
    let mut v0 = solver.solve(d_he.clone());
    v0.neg_mut();
    let a = sym4(&(d_ee + to4(&tr_mul(&v0, &d_he))));
    let a_inv = a
        .try_inverse()
        .ok_or_else(|| SectionError::Solve("the classical stiffness is singular".into()))?;

    // --- pass 2: products with Dhl, Dlε, Dll
    let first = first_order_terms(mesh, &d, &v0);
    let v1 = solve_first_order(&solver, &first, &d_le);
    let b = to4(&tr_mul(&v0, &first.dhl_v0)) + to4(&tr_mul(&d_le, &v0));
    let c = sym4(&(first.v0_dll_v0 + to4(&tr_mul(&v1, &(&first.dhl_v0 + &first.dhlt_v0 + &d_le)))));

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

/// Each element's stiffness D in the section frame (its material turned to its axes).
fn element_stiffnesses(mesh: &Mesh, materials: &[Material]) -> Vec<Matrix6<f64>> {
    mesh.elements
        .iter()
        .map(|el| materials[el.material].rotated(&el.axes))
        .collect()
}

/// Pass 1's sums other than E (which goes into the assembly).
struct ElementTerms {
    d_he: DMatrix<f64>,
    d_le: DMatrix<f64>,
    d_ee: Matrix4<f64>,
    h_psi: DMatrix<f64>,
    mass: MassIntegrals,
}

/// Pass 1 element by element: E into `assembly`, Dhε, Dlε, Dεε, the mass integrals and HΨ.
/// AVX2 where the processor has it (no fused multiply-adds: the same sums bit for bit).
fn element_terms(
    mesh: &Mesh,
    materials: &[Material],
    d: &[Matrix6<f64>],
    assembly: &mut EnergyAssembly,
) -> ElementTerms {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2 (checked on the line above).
        #[allow(unsafe_code)]
        return unsafe { element_terms_avx2(mesh, materials, d, assembly) };
    }
    element_terms_with(mesh, materials, d, assembly)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn element_terms_avx2(
    mesh: &Mesh,
    materials: &[Material],
    d: &[Matrix6<f64>],
    assembly: &mut EnergyAssembly,
) -> ElementTerms {
    element_terms_with(mesh, materials, d, assembly)
}

#[inline(always)]
fn element_terms_with(
    mesh: &Mesh,
    materials: &[Material],
    d: &[Matrix6<f64>],
    assembly: &mut EnergyAssembly,
) -> ElementTerms {
    let n = 3 * mesh.nodes.len();
    let mut d_he = DMatrix::<f64>::zeros(n, 4);
    let mut d_le = DMatrix::<f64>::zeros(n, 4);
    let mut d_ee = Matrix4::<f64>::zeros();
    let mut h_psi = DMatrix::<f64>::zeros(n, 4);
    let mut mass = MassIntegrals::default();
    for (el, de) in mesh.elements.iter().zip(d) {
        let xy = element_coords(mesh, el);
        let blocks = MaterialBlocks::new(de);
        let mut integrals = ShapeIntegrals::new(el.nodes.len());
        let rho = materials[el.material].density;
        let d00 = de.fixed_view::<3, 3>(0, 0);
        for &(xi, eta, w) in el.kind.quadrature() {
            let p = el.kind.map(&xy[..el.nodes.len()], xi, eta);
            let wd = w * p.det;
            integrals.add(&p, wd);
            // Γε is zero below row 3: Γεᵀ D Γε needs D's 3×3 corner
            let ge = gamma_eps(p.x).fixed_rows::<3>(0).into_owned();
            d_ee += ge.transpose() * (d00 * ge) * wd;
            mass.add(p.x, rho * wd, wd);
        }
        for (k, &a) in el.nodes.iter().enumerate() {
            for (l, &b) in el.nodes.iter().enumerate().skip(k) {
                assembly.add_block(a, b, &integrals.energy_block(&blocks, k, l));
            }
            add_node_rows(&mut d_he, a, &integrals.d_h_eps(&blocks, k));
            add_node_rows(&mut d_le, a, &integrals.d_l_eps(&blocks, k));
            // HΨ: H = ∫SᵀS times the rigid modes Ψ (columns below)
            let [m0, m2, m3] = integrals.n_moments(k);
            h_psi[(3 * a, 0)] += m0;
            h_psi[(3 * a + 1, 1)] += m0;
            h_psi[(3 * a + 2, 2)] += m0;
            h_psi[(3 * a + 1, 3)] -= m3;
            h_psi[(3 * a + 2, 3)] += m2;
        }
    }
    ElementTerms {
        d_he,
        d_le,
        d_ee,
        h_psi,
        mass,
    }
}

/// The global dofs (3 a node) of an element's nodes.
pub(super) fn element_dofs(nodes: &[usize], dofs: &mut Vec<usize>) {
    dofs.clear();
    dofs.extend(nodes.iter().flat_map(|&n| [3 * n, 3 * n + 1, 3 * n + 2]));
}

/// Adds the 3×4 rows of a node (`rows[i]` to row 3 `node` + i) into `global` (dofs × 4).
fn add_node_rows(global: &mut DMatrix<f64>, node: usize, rows: &[[f64; 4]; 3]) {
    for (i, row) in rows.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            global[(3 * node + i, c)] += v;
        }
    }
}

/// The coordinates of an element's nodes (the first `el.nodes.len()` entries).
fn element_coords(mesh: &Mesh, el: &super::mesh::Element) -> [[f64; 2]; MAX_NODES] {
    let mut xy = [[0.0; 2]; MAX_NODES];
    for (p, &a) in xy.iter_mut().zip(&el.nodes) {
        *p = mesh.nodes[a];
    }
    xy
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

/// The terms of the first-order problem: Dhl V0, Dhlᵀ V0 (dofs × 4) and V0ᵀ Dll V0.
struct FirstOrder {
    dhl_v0: DMatrix<f64>,
    dhlt_v0: DMatrix<f64>,
    v0_dll_v0: Matrix4<f64>,
}

/// Dhl V0 = ∫(ΓhS)ᵀ D (ΓlS V0), Dhlᵀ V0 = ∫(ΓlS)ᵀ D (ΓhS V0) and V0ᵀDllV0 =
/// ∫(ΓlS V0)ᵀ D (ΓlS V0), by quadrature of the warping u = S V0 (3×4: Γl S V0 is u in
/// rows 0..3) and its in-plane strain Γh S V0 (6×4) at each point. Node k's rows are then
/// (ΓhS_k)ᵀ(D ΓlS V0) = ∂2N_k (D ΓlSV0)[r2] + ∂3N_k (D ΓlSV0)[r3] and
/// (ΓlS_k)ᵀ(D ΓhS V0) = N_k (D ΓhSV0)[0..3], with r2 = (1, 3, 4), r3 = (2, 4, 5) the rows
/// of [`super::operators::gamma_h`].
///
/// AVX2 where the processor has it: the same operations in the same order (no fused
/// multiply-adds), so the same sums bit for bit, four columns of V0 a vector.
fn first_order_terms(mesh: &Mesh, d: &[Matrix6<f64>], v0: &DMatrix<f64>) -> FirstOrder {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2 (checked on the line above).
        #[allow(unsafe_code)]
        return unsafe { first_order_terms_avx2(mesh, d, v0) };
    }
    first_order_terms_with(mesh, d, v0)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn first_order_terms_avx2(mesh: &Mesh, d: &[Matrix6<f64>], v0: &DMatrix<f64>) -> FirstOrder {
    first_order_terms_with(mesh, d, v0)
}

#[inline(always)]
fn first_order_terms_with(mesh: &Mesh, d: &[Matrix6<f64>], v0: &DMatrix<f64>) -> FirstOrder {
    let n = v0.nrows();
    let mut out = FirstOrder {
        dhl_v0: DMatrix::zeros(n, 4),
        dhlt_v0: DMatrix::zeros(n, 4),
        v0_dll_v0: Matrix4::zeros(),
    };
    for (el, de) in mesh.elements.iter().zip(d) {
        let nn = el.nodes.len();
        let xy = element_coords(mesh, el);
        // V0 at the element's nodes: v0e[k][i] = row 3 node(k) + i
        let mut v0e = [[[0.0; 4]; 3]; MAX_NODES];
        for (vk, &a) in v0e.iter_mut().zip(&el.nodes) {
            for (i, vi) in vk.iter_mut().enumerate() {
                *vi = std::array::from_fn(|c| v0[(3 * a + i, c)]);
            }
        }
        let mut dhl_v0 = [[[0.0; 4]; 3]; MAX_NODES];
        let mut dhlt_v0 = [[[0.0; 4]; 3]; MAX_NODES];
        for &(xi, eta, w) in el.kind.quadrature() {
            let p = el.kind.map(&xy[..nn], xi, eta);
            let wd = w * p.det;
            // u = Γl S V0 (rows 0..3) and h = Γh S V0 (rows 1..6; row 0 is zero)
            let mut u = [[0.0; 4]; 3];
            let mut h = [[0.0; 4]; 6];
            for (k, vk) in v0e.iter().enumerate().take(nn) {
                let (nk, [a, c]) = (p.n[k], p.dn[k]);
                for j in 0..4 {
                    for i in 0..3 {
                        u[i][j] += nk * vk[i][j];
                    }
                    h[1][j] += a * vk[0][j];
                    h[2][j] += c * vk[0][j];
                    h[3][j] += a * vk[1][j];
                    h[4][j] += c * vk[1][j] + a * vk[2][j];
                    h[5][j] += c * vk[2][j];
                }
            }
            // wd D u (6×4, D's first three columns) and wd D[0..3] h (3×4)
            let mut du = [[0.0; 4]; 6];
            for (r, row) in du.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = wd * (de[(r, 0)] * u[0][j] + de[(r, 1)] * u[1][j] + de[(r, 2)] * u[2][j]);
                }
            }
            let mut dh = [[0.0; 4]; 3];
            for (r, row) in dh.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = wd * (1..6).map(|q| de[(r, q)] * h[q][j]).sum::<f64>();
                }
            }
            for (a, row) in out.v0_dll_v0.row_iter_mut().enumerate() {
                for (b, v) in row.into_iter().enumerate() {
                    *v += u[0][a] * du[0][b] + u[1][a] * du[1][b] + u[2][a] * du[2][b];
                }
            }
            for k in 0..nn {
                let (nk, [a, c]) = (p.n[k], p.dn[k]);
                for j in 0..4 {
                    dhl_v0[k][0][j] += a * du[1][j] + c * du[2][j];
                    dhl_v0[k][1][j] += a * du[3][j] + c * du[4][j];
                    dhl_v0[k][2][j] += a * du[4][j] + c * du[5][j];
                    for i in 0..3 {
                        dhlt_v0[k][i][j] += nk * dh[i][j];
                    }
                }
            }
        }
        for (k, &a) in el.nodes.iter().enumerate() {
            add_node_rows(&mut out.dhl_v0, a, &dhl_v0[k]);
            add_node_rows(&mut out.dhlt_v0, a, &dhlt_v0[k]);
        }
    }
    out
}

/// E V1 = Dhlᵀ V0 + Dlε − Dhl V0.
fn solve_first_order(solver: &WarpingSolver, t: &FirstOrder, d_le: &DMatrix<f64>) -> DMatrix<f64> {
    solver.solve(&t.dhlt_v0 + d_le - &t.dhl_v0)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::section::generate::{self, Layer};
    use crate::section::ElementKind;

    /// A two-ply section whose 30° ply couples every strain (E not block diagonal).
    fn plies(kind: ElementKind) -> (Mesh, Vec<Material>) {
        let ply = Material::orthotropic(
            "ply",
            [1.4e11, 1.0e10, 1.0e10],
            [3.0e9, 5.0e9, 5.0e9],
            [0.5, 0.3, 0.3],
            1600.0,
        )
        .expect("material");
        let steel = Material::isotropic("steel", 2.1e11, 0.3, 7850.0).expect("material");
        let layer = |material, angle| Layer {
            material,
            thickness: 0.004,
            elements: 3,
            angle,
        };
        let layers = [layer(0, std::f64::consts::FRAC_PI_6), layer(1, 0.0)];
        (
            generate::layered_rectangle(0.03, 7, &layers, kind),
            vec![ply, steel],
        )
    }

    fn bits(m: &DMatrix<f64>) -> Vec<u64> {
        m.iter().map(|v| v.to_bits()).collect()
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    #[allow(unsafe_code)]
    fn the_avx2_passes_give_the_portable_sums_bit_for_bit() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        for kind in [ElementKind::Q4, ElementKind::Q8, ElementKind::T6] {
            let (mesh, materials) = plies(kind);
            let d = element_stiffnesses(&mesh, &materials);
            assert!(
                !warping_decoupled(&d),
                "the ply must couple w1 with (w2, w3)"
            );
            let elements: Vec<&[usize]> =
                mesh.elements.iter().map(|e| e.nodes.as_slice()).collect();
            let assembly = || EnergyAssembly::new(&mesh.nodes, &elements, false);
            let (mut a_portable, mut a_avx2) = (assembly(), assembly());
            let portable = element_terms_with(&mesh, &materials, &d, &mut a_portable);
            // SAFETY: the processor supports AVX2 (checked above).
            let avx2 = unsafe { element_terms_avx2(&mesh, &materials, &d, &mut a_avx2) };
            assert_eq!(bits(&portable.d_he), bits(&avx2.d_he), "{kind:?}");
            assert_eq!(bits(&portable.d_le), bits(&avx2.d_le), "{kind:?}");
            assert_eq!(bits(&portable.h_psi), bits(&avx2.h_psi), "{kind:?}");
            let d_ee = |t: &ElementTerms| t.d_ee.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(d_ee(&portable), d_ee(&avx2), "{kind:?}");
            assert_eq!(portable.mass.m.to_bits(), avx2.mass.m.to_bits(), "{kind:?}");
            // E through its factor: the same solve of the same load
            let n = 3 * mesh.nodes.len();
            let psi = DMatrix::from_fn(n, 4, |r, c| ((r * 7 + c * 3) % 5) as f64);
            let solve = |a: EnergyAssembly, t: &ElementTerms| {
                a.factor(psi.clone(), t.h_psi.clone())
                    .expect("factor")
                    .solve(t.d_he.clone())
            };
            let v0 = solve(a_portable, &portable);
            assert_eq!(bits(&v0), bits(&solve(a_avx2, &avx2)), "{kind:?}");
            let f = first_order_terms_with(&mesh, &d, &v0);
            // SAFETY: as above.
            let g = unsafe { first_order_terms_avx2(&mesh, &d, &v0) };
            assert_eq!(bits(&f.dhl_v0), bits(&g.dhl_v0), "{kind:?}");
            assert_eq!(bits(&f.dhlt_v0), bits(&g.dhlt_v0), "{kind:?}");
            let m4 = |m: &Matrix4<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(m4(&f.v0_dll_v0), m4(&g.v0_dll_v0), "{kind:?}");
        }
    }

    #[test]
    fn the_envelope_and_the_supernodal_factors_give_the_same_warping() {
        // a coupled ply section and a decoupled (isotropic) rectangle, each factored both
        // ways: V0 = E⁻¹(−Dhε) to round-off (the supernodal factor in nested-dissection order,
        // the envelope one along the longer side)
        let (plies, ply_materials) = plies(ElementKind::Q8);
        let steel = Material::isotropic("steel", 2.0e11, 0.3, 7800.0).expect("material");
        let rectangle = generate::rectangle(0.04, 0.02, 12, 6, ElementKind::Q8, 0);
        for (mesh, materials) in [(plies, ply_materials), (rectangle, vec![steel])] {
            let d = element_stiffnesses(&mesh, &materials);
            let elements: Vec<&[usize]> =
                mesh.elements.iter().map(|e| e.nodes.as_slice()).collect();
            let v0 = |max_flops: f64| {
                let mut a = EnergyAssembly::with_envelope_limit(
                    &mesh.nodes,
                    &elements,
                    warping_decoupled(&d),
                    max_flops,
                );
                let t = element_terms(&mesh, &materials, &d, &mut a);
                let n = 3 * mesh.nodes.len();
                let psi = DMatrix::from_fn(n, 4, |r, c| ((r * 7 + c * 3) % 5) as f64);
                a.factor(psi, t.h_psi.clone())
                    .expect("factor")
                    .solve(t.d_he.clone())
            };
            let (envelope, supernodal) = (v0(f64::INFINITY), v0(0.0));
            let scale = envelope.amax();
            assert!(scale > 0.0);
            let diff = (&envelope - &supernodal).amax();
            assert!(diff < 1e-11 * scale, "{diff:e} against {scale:e}");
        }
    }
}
