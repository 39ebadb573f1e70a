//! Radau IIA coefficients with 2 and 3 stages, the real block diagonalisation of `A⁻¹` used to
//! decouple the Newton systems, and the coefficients of the embedded error estimators.
//!
//! # Radau IIA
//!
//! The `s`-stage Radau IIA method is collocation at the zeros `c₁ < … < c_s = 1` of the right
//! Radau polynomial `dˢ⁻¹/dxˢ⁻¹ [xˢ⁻¹ (x − 1)ˢ]` (Hairer & Wanner, *Solving ODEs II*, §IV.5,
//! Tables 5.5 and 5.6; Ehle 1969):
//!
//! ```text
//! s = 2:  d/dx [x (x−1)²]    = (x − 1)(3x − 1)                   ⇒ c = (1/3, 1)
//! s = 3:  d²/dx² [x² (x−1)³] = 2 (x − 1)(10x² − 8x + 1)          ⇒ c = ((4 − √6)/10, (4 + √6)/10, 1)
//! ```
//!
//! Collocation means the simplifying condition `C(s)`, `Σⱼ aᵢⱼ cⱼᵏ⁻¹ = cᵢᵏ/k` for `k = 1..s`,
//! i.e. `A V = W` with `V_jk = cⱼᵏ⁻¹`, `W_ik = cᵢᵏ/k`; `Tableau::new` computes `A = W V⁻¹`
//! from the nodes. The closed forms (checked by the tests) are
//!
//! ```text
//! s = 2:  A = ⎡ 5/12  −1/12 ⎤      s = 3:  a₁₁ = (88 − 7√6)/360,     a₁₂ = (296 − 169√6)/1800, a₁₃ = (−2 + 3√6)/225
//!             ⎣ 3/4    1/4  ⎦              a₂₁ = (296 + 169√6)/1800, a₂₂ = (88 + 7√6)/360,     a₂₃ = (−2 − 3√6)/225
//!                                          a₃₁ = (16 − √6)/36,       a₃₂ = (16 + √6)/36,       a₃₃ = 1/9
//! ```
//!
//! and `bᵀ` is the last row of `A` (stiffly accurate). Orders: 3 (s = 2) and 5 (s = 3); stage
//! order `s`. The stability function is the `(s−1, s)` Padé approximant of `eᶻ`,
//!
//! ```text
//! R(z) = 1 + z bᵀ (I − zA)⁻¹ 𝟙 = P(z)/Q(z),   Q(z) = det(I − zA),
//! s = 2:  R(z) = (1 + z/3) / (1 − 2z/3 + z²/6),
//! s = 3:  R(z) = (1 + 2z/5 + z²/20) / (1 − 3z/5 + 3z²/20 − z³/60).
//! ```
//!
//! # Eigenvalues of `A⁻¹`
//!
//! `det(A⁻¹ − μI) = 0 ⇔ det(I − μA) = 0 ⇔ Q(μ) = 0`: the eigenvalues of `A⁻¹` are the roots
//! of the denominator `Q`.
//!
//! * `s = 2`: `μ² − 4μ + 6 = 0` ⇒ `μ = α ± iβ`, `α = 2`, `β = √2`.
//! * `s = 3`: `μ³ − 9μ² + 36μ − 60 = 0`. With `μ = w + 3`: `w³ + 9w − 6 = 0`, and Cardano gives
//!   `w = ∛9 − ∛3`, so `γ = 3 + 3^{2/3} − 3^{1/3} ≈ 3.6378`; the complex pair is
//!   `α = (9 − γ)/2 ≈ 2.6811` (trace) and `β = √(60/γ − α²) ≈ 3.0504` (determinant `γ(α²+β²) = 60`).
//!
//! A real matrix `T` brings `A⁻¹` to the real block form `Λ = T⁻¹ A⁻¹ T`:
//!
//! ```text
//! s = 2:  Λ = ⎡ α  −β ⎤          s = 3:  Λ = ⎡ γ  0   0 ⎤
//!             ⎣ β   α ⎦                      ⎢ 0  α  −β ⎥
//!                                            ⎣ 0  β   α ⎦
//! ```
//!
//! Its columns are a real eigenvector for `γ` and `(Re v, −Im v)` for a complex eigenvector `v`
//! of `α + iβ` (then `A⁻¹ Re v = α Re v − β Im v`, `A⁻¹(−Im v) = β Re v − α Im v`). They are
//! computed here as null vectors (cross products of two rows of `A⁻¹ − μI`); any scaling works.
//!
//! # Embedded error estimator (Hairer & Wanner §IV.8)
//!
//! `ŷ₁ = y₀ + h (γ₀ ẏ₀ + Σᵢ b̂ᵢ Kᵢ)` with the weights `(γ₀, b̂)` of a quadrature on the nodes
//! `(0, c₁, …, c_s)` exact for polynomials of degree `≤ s − 1` (order `s`, one order lower than
//! needed for exactness up to `s`):
//!
//! ```text
//! Σᵢ b̂ᵢ cᵢᵏ⁻¹ = 1/k − γ₀ [k = 1],   k = 1..s.
//! ```
//!
//! With `K = (A⁻¹ ⊗ I) Z / h` (stage increments `Zᵢ = Yᵢ − y₀`),
//! `ŷ₁ − y₁ = γ₀ h ẏ₀ + Σⱼ eⱼ Zⱼ`, `eᵀ = (b̂ − b)ᵀ A⁻¹`. RADAU5 takes `γ₀ = 1/γ` so that the
//! filter matrix (see [`super`]) is the real Newton matrix; this gives
//! `e/γ₀ = ((−13 − 7√6)/3, (−13 + 7√6)/3, −1/3)` (HW IV.8, (8.20)). For `s = 2` there is no real
//! eigenvalue; we take `γ₀ = 1/√6` (`√6 = |α ± iβ|`), which gives `b̂ = (3/4 − 3γ₀/2, 1/4 + γ₀/2)`,
//! `e/γ₀ = (−9/2, 1/2)`, and the filter needs one extra real factorisation of `(√6/h) M + J`.

// Index loops mirror the subscripts of the s × s coefficient formulas.
#![allow(clippy::needless_range_loop)]

use faer::c64;

/// Number of implicit stages of the Radau IIA method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stages {
    /// 2 stages, order 3 (stage order 2).
    Two,
    /// 3 stages, order 5 (stage order 3): RADAU5.
    Three,
}

impl Stages {
    /// Number of stages `s`.
    pub fn count(self) -> usize {
        match self {
            Stages::Two => 2,
            Stages::Three => 3,
        }
    }

    /// Classical order `2s − 1` of the method.
    pub fn order(self) -> usize {
        2 * self.count() - 1
    }
}

/// Small dense `s × s` matrix (`s ≤ 3`), row-major; unused entries are zero.
pub(crate) type Small = [[f64; 3]; 3];

/// Coefficients of the method, derived at construction from the nodes.
#[derive(Clone, Debug)]
pub(crate) struct Tableau {
    /// Number of stages.
    pub s: usize,
    /// Nodes `cᵢ`.
    pub c: [f64; 3],
    /// Runge–Kutta matrix `A`.
    pub a: Small,
    /// `A⁻¹`.
    pub a_inv: Small,
    /// Transformation `T` with `T⁻¹ A⁻¹ T = Λ` (block form, see the module documentation).
    pub t: Small,
    /// `T⁻¹`.
    pub t_inv: Small,
    /// Real eigenvalue `γ` of `A⁻¹` (`s = 3` only; its transformed component is index 0).
    pub gamma: Option<f64>,
    /// Complex pair `α ± iβ` of `A⁻¹` (transformed components `first_complex`, `first_complex+1`).
    pub alpha: f64,
    /// Imaginary part `β` of the complex pair.
    pub beta: f64,
    /// Index of the first transformed component of the complex pair.
    pub first_complex: usize,
    /// Filter coefficient `1/γ₀` of the error estimator: matrix `(1/(γ₀h)) M + J`.
    pub est_lambda: f64,
    /// Estimator weights `dⱼ = eⱼ/γ₀`: `ŷ₁ − y₁ = γ₀ h (ẏ₀ + Σⱼ dⱼ Zⱼ / h)`.
    pub est_d: [f64; 3],
    /// Order `p̂ + 1` of the error estimate in `h` (`err = O(h^{p̂+1})`): `s + 1`.
    pub est_power: f64,
}

impl Tableau {
    /// Derive all coefficients for `stages`.
    pub fn new(stages: Stages) -> Self {
        let s = stages.count();
        let c = nodes(stages);
        let a = collocation_matrix(&c, s);
        let a_inv = invert(&a, s);
        let (gamma, alpha, beta) = eigenvalues(stages);
        let t = transformation(&a_inv, s, gamma, alpha, beta);
        let t_inv = invert(&t, s);
        let first_complex = if gamma.is_some() { 1 } else { 0 };
        let est_lambda = match gamma {
            Some(g) => g,
            None => 6f64.sqrt(),
        };
        let est_d = estimator_weights(&c, &a, &a_inv, s, 1.0 / est_lambda);
        Self {
            s,
            c,
            a,
            a_inv,
            t,
            t_inv,
            gamma,
            alpha,
            beta,
            first_complex,
            est_lambda,
            est_d,
            est_power: (s + 1) as f64,
        }
    }

    /// Weight `b = last row of A`.
    pub fn b(&self) -> [f64; 3] {
        self.a[self.s - 1]
    }

    /// Stability function `R(z) = 1 + z bᵀ (I − zA)⁻¹ 𝟙`, evaluated from the tableau.
    pub fn stability(&self, z: c64) -> c64 {
        let s = self.s;
        // M = I − zA (complex), solved by Gaussian elimination without pivoting (diagonally
        // dominant enough for the z used in the tests; this is a test/diagnostic helper).
        let mut m = [[c64::new(0.0, 0.0); 3]; 3];
        let mut rhs = [c64::new(1.0, 0.0); 3];
        for i in 0..s {
            for j in 0..s {
                let delta = if i == j { 1.0 } else { 0.0 };
                m[i][j] = c64::new(delta, 0.0) - z * self.a[i][j];
            }
        }
        for k in 0..s {
            for i in k + 1..s {
                let f = m[i][k] / m[k][k];
                for j in k..s {
                    let mkj = m[k][j];
                    m[i][j] -= f * mkj;
                }
                let rk = rhs[k];
                rhs[i] -= f * rk;
            }
        }
        for k in (0..s).rev() {
            let mut v = rhs[k];
            for j in k + 1..s {
                v -= m[k][j] * rhs[j];
            }
            rhs[k] = v / m[k][k];
        }
        let b = self.b();
        let mut acc = c64::new(0.0, 0.0);
        for i in 0..s {
            acc += rhs[i] * b[i];
        }
        c64::new(1.0, 0.0) + z * acc
    }

    /// Extrapolation weights for the Newton starting values: with the collocation polynomial
    /// `u` of the last accepted step (`u(0) = 0`, `u(cⱼ) = Zⱼ` in units of the old step), its
    /// values at the new stages are `u(1 + r cᵢ) = Σⱼ wᵢⱼ Zⱼ`, `r = h_new/h_old`,
    /// `wᵢⱼ = ℓⱼ(1 + r cᵢ)` (`ℓⱼ` Lagrange basis on `{0, c₁, …, c_s}`). They are increments from
    /// the start of the last step; [`ImplicitSystem::rechart`](super::ImplicitSystem::rechart)
    /// makes them increments from its end, `u(1) = Z_s`.
    pub fn extrapolation_weights(&self, r: f64) -> Small {
        let s = self.s;
        let mut w = [[0.0; 3]; 3];
        for i in 0..s {
            let tau = 1.0 + r * self.c[i];
            for j in 0..s {
                // ℓⱼ(τ) over the nodes x₀ = 0, x_m = c_m.
                let mut l = tau / self.c[j];
                for m in 0..s {
                    if m != j {
                        l *= (tau - self.c[m]) / (self.c[j] - self.c[m]);
                    }
                }
                w[i][j] = l;
            }
        }
        w
    }
}

/// Radau IIA nodes (zeros of the right Radau polynomial, module documentation).
fn nodes(stages: Stages) -> [f64; 3] {
    match stages {
        Stages::Two => [1.0 / 3.0, 1.0, 0.0],
        Stages::Three => {
            let r6 = 6f64.sqrt();
            [(4.0 - r6) / 10.0, (4.0 + r6) / 10.0, 1.0]
        }
    }
}

/// `A = W V⁻¹` from the collocation conditions `C(s)`.
fn collocation_matrix(c: &[f64; 3], s: usize) -> Small {
    let mut v = [[0.0; 3]; 3];
    let mut w = [[0.0; 3]; 3];
    for i in 0..s {
        for k in 0..s {
            v[i][k] = c[i].powi(k as i32);
            w[i][k] = c[i].powi(k as i32 + 1) / (k + 1) as f64;
        }
    }
    mul(&w, &invert(&v, s), s)
}

/// Eigenvalues of `A⁻¹`: `(γ, α, β)` from the closed forms in the module documentation.
fn eigenvalues(stages: Stages) -> (Option<f64>, f64, f64) {
    match stages {
        Stages::Two => (None, 2.0, 2f64.sqrt()),
        Stages::Three => {
            let gamma = 3.0 + 3f64.powf(2.0 / 3.0) - 3f64.cbrt();
            let alpha = 0.5 * (9.0 - gamma);
            let beta = (60.0 / gamma - alpha * alpha).sqrt();
            (Some(gamma), alpha, beta)
        }
    }
}

/// Columns of `T`: real eigenvector for `γ`, then `(Re v, −Im v)` for the eigenvector `v` of
/// `α + iβ`.
fn transformation(a_inv: &Small, s: usize, gamma: Option<f64>, alpha: f64, beta: f64) -> Small {
    let mu = c64::new(alpha, beta);
    let mut b = [[c64::new(0.0, 0.0); 3]; 3];
    for i in 0..s {
        for j in 0..s {
            b[i][j] = c64::new(a_inv[i][j], 0.0) - if i == j { mu } else { c64::new(0.0, 0.0) };
        }
    }
    let v = null_vector(&b, s);
    let mut t = [[0.0; 3]; 3];
    let mut col = 0;
    if let Some(g) = gamma {
        let mut br = [[c64::new(0.0, 0.0); 3]; 3];
        for i in 0..s {
            for j in 0..s {
                let d = if i == j { g } else { 0.0 };
                br[i][j] = c64::new(a_inv[i][j] - d, 0.0);
            }
        }
        let u = null_vector(&br, s);
        for i in 0..s {
            t[i][0] = u[i].re;
        }
        col = 1;
    }
    for i in 0..s {
        t[i][col] = v[i].re;
        t[i][col + 1] = -v[i].im;
    }
    t
}

/// Null vector of a singular `s × s` complex matrix of rank `s − 1` (`s = 2`: orthogonal to the
/// larger row; `s = 3`: cross product of the pair of rows giving the largest result).
fn null_vector(b: &[[c64; 3]; 3], s: usize) -> [c64; 3] {
    let zero = c64::new(0.0, 0.0);
    if s == 2 {
        let r = if b[0][0].norm() + b[0][1].norm() >= b[1][0].norm() + b[1][1].norm() {
            0
        } else {
            1
        };
        return [-b[r][1], b[r][0], zero];
    }
    let cross = |p: &[c64; 3], q: &[c64; 3]| {
        [
            p[1] * q[2] - p[2] * q[1],
            p[2] * q[0] - p[0] * q[2],
            p[0] * q[1] - p[1] * q[0],
        ]
    };
    let size = |v: &[c64; 3]| v.iter().map(|x| x.norm_sqr()).sum::<f64>();
    let mut best = cross(&b[0], &b[1]);
    for (p, q) in [(0, 2), (1, 2)] {
        let cand = cross(&b[p], &b[q]);
        if size(&cand) > size(&best) {
            best = cand;
        }
    }
    best
}

/// `dⱼ = eⱼ/γ₀` with `eᵀ = (b̂ − b)ᵀ A⁻¹` (module documentation).
fn estimator_weights(c: &[f64; 3], a: &Small, a_inv: &Small, s: usize, gamma0: f64) -> [f64; 3] {
    // Vᵀ b̂ = rhs with (Vᵀ)_ki = cᵢᵏ⁻¹.
    let mut vt = [[0.0; 3]; 3];
    let mut rhs = [0.0; 3];
    for k in 0..s {
        for i in 0..s {
            vt[k][i] = c[i].powi(k as i32);
        }
        rhs[k] = 1.0 / (k + 1) as f64 - if k == 0 { gamma0 } else { 0.0 };
    }
    let vt_inv = invert(&vt, s);
    let b = a[s - 1];
    let mut diff = [0.0; 3];
    for i in 0..s {
        let bhat: f64 = (0..s).map(|k| vt_inv[i][k] * rhs[k]).sum();
        diff[i] = bhat - b[i];
    }
    let mut d = [0.0; 3];
    for j in 0..s {
        d[j] = (0..s).map(|i| diff[i] * a_inv[i][j]).sum::<f64>() / gamma0;
    }
    d
}

/// Product of two `s × s` matrices.
pub(crate) fn mul(x: &Small, y: &Small, s: usize) -> Small {
    let mut r = [[0.0; 3]; 3];
    for i in 0..s {
        for j in 0..s {
            r[i][j] = (0..s).map(|k| x[i][k] * y[k][j]).sum();
        }
    }
    r
}

/// Inverse of an `s × s` matrix (`s ∈ {2, 3}`) by the adjugate. Only used for the constant,
/// well-conditioned matrices of this module (their determinants are checked by the tests).
pub(crate) fn invert(m: &Small, s: usize) -> Small {
    let mut r = [[0.0; 3]; 3];
    if s == 2 {
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        r[0][0] = m[1][1] / det;
        r[0][1] = -m[0][1] / det;
        r[1][0] = -m[1][0] / det;
        r[1][1] = m[0][0] / det;
        return r;
    }
    let cof = |i: usize, j: usize| {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
        m[i1][j1] * m[i2][j2] - m[i1][j2] * m[i2][j1]
    };
    let det = m[0][0] * cof(0, 0) + m[0][1] * cof(0, 1) + m[0][2] * cof(0, 2);
    for i in 0..3 {
        for j in 0..3 {
            r[j][i] = cof(i, j) / det;
        }
    }
    r
}
