//! Generic static equilibrium path following: Newton–Raphson load stepping with automatic
//! step cutting, and Crisfield's arc-length method with limit-point detection and refinement.
//!
//! Nothing here knows about beams. A model implements [`StaticProblem`]:
//!
//! ```text
//! r(x, λ) = f_int(x) − λ f_ref(x) = 0,     K(x, λ) = ∂r/∂x,     ∂r/∂λ = −f_ref(x),
//! ```
//!
//! with `n` dofs, a state `x` that may live on a manifold (rotations), and a load factor `λ`.
//! The solvers never see `x`: they only hand tangent-space increments `dx ∈ ℝⁿ` to
//! [`StaticProblem::apply`] (`x ← x ⊕ dx`, e.g. a composition of rotations), and use
//! [`StaticProblem::save`]/[`StaticProblem::restore`] to return to the last converged point.
//! `K` may be unsymmetric (follower loads, `f_ref` depending on `x`); it is the derivative of
//! `r` with respect to the increment passed to `apply`.
//!
//! # Newton iterations ([`Newton`])
//!
//! At fixed `λ`: `K dx = −r`, `x ← x ⊕ dx`. An iterate is converged when
//!
//! ```text
//! ‖r‖ ≤ ε_r,rel ‖λ f_ref‖ + ε_r,abs     and     ‖dx_last‖ ≤ ε_x,rel ‖Δx‖ + ε_x,abs,
//! ```
//!
//! where `dx_last` is the correction that produced the iterate (the test is skipped when no
//! correction was needed) and `Δx = Σ dx` the accumulated increment of the step (a
//! tangent-space sum; exact for vector states, first-order for manifold states). The
//! iteration fails on a non-finite residual, tangent or correction, a failed factorization, a
//! residual that grew in `max_growing_iterations` consecutive iterations, a residual larger
//! than `max_residual_growth` times the first one of the step, or `max_iterations`.
//!
//! # Load stepping ([`LoadStepping`])
//!
//! `λ` goes from `lambda_start` (0) to `lambda_end` (1) in `steps` equal increments
//! `Δλ₀ = (λ_end − λ_start)/N`, each solved by Newton from the previous converged state
//! (no predictor). A failed step is restored and retried with half the step; when the step
//! would fall below `min_step` the driver stops with a [`StaticsError`]. After a step that
//! converged in at most `easy_iterations` iterations the step grows by `growth`, up to `Δλ₀`.
//! The last step lands exactly on `λ_end`. Under load control a limit point cannot be
//! passed; Newton may nevertheless converge beyond it, on a disconnected branch. With
//! `reject_tangent_reversal` (default) a converged step whose tangent `t = K⁻¹ f_ref` points
//! against the previous one (`t_prevᵀ t < 0`, i.e. `det K` changed sign for a single critical
//! mode) is rejected and cut like a divergent one, so the driver stops at the limit load
//! with an error instead of jumping.
//!
//! # Arc-length ([`ArcLength`], Crisfield's spherical/cylindrical method)
//!
//! The step from the converged point `(xₙ, λₙ)` is constrained by
//!
//! ```text
//! g(Δx, Δλ) = ΔxᵀWΔx + ψ² Δλ² − Δl² = 0,
//! ```
//!
//! `Δx` the accumulated increment of the step, `W` an optional diagonal weighting (`weights`,
//! to balance e.g. rotations and displacements; identity by default) and `ψ` (`psi`, units of
//! `x` per unit of `λ`) the load-factor scaling: `ψ = 0` is the cylindrical method, and
//! Crisfield's spherical form `ψ_C² Δλ² f_refᵀf_ref` is `psi = ψ_C ‖f_ref‖`.
//!
//! * **Predictor**: `K t = f_ref` at the converged point, `Δλ = ±Δl/√(tᵀWt + ψ²)`,
//!   `Δx = Δλ t`. The sign is the orientation of the path: `+` initially
//!   (`initial_direction`), then the one with `(Δx_prevᵀ W t + ψ² Δλ_prev) > 0`, i.e. the
//!   tangent continuing the previous converged increment. It flips exactly when `det K`
//!   changes sign at a limit point, so the predictor goes over limit points and follows
//!   snap-back (where `x` turns back while the path goes on).
//! * **Corrector**: `K δx_r = −r`, `K δx_t = f_ref` (one factorization, two right-hand sides),
//!   `δx = δx_r + δλ δx_t`, with `δλ` a root of `g(Δx + δx, Δλ + δλ) = 0`:
//!
//!   ```text
//!   a δλ² + b δλ + c = 0,   u = Δx + δx_r,
//!   a = δx_tᵀWδx_t + ψ²,   b = 2(uᵀWδx_t + ψ²Δλ),   c = uᵀWu + ψ²Δλ² − Δl².
//!   ```
//!
//!   Of the two real roots the one whose new increment makes the smallest angle with the
//!   current one is taken (largest `Δxᵀ W (Δx + δx) + ψ² Δλ (Δλ + δλ)`, Crisfield's
//!   criterion). Complex roots fail the step. The roots are computed in an equivalent
//!   projected form that avoids the cancellation in `b² − 4ac` when `K` is nearly singular
//!   (see `corrected_increment`). The constraint holds exactly at every iterate.
//!   Convergence is tested as for Newton (the increment test on `δx`).
//!
//!   Cost per step: the corrector evaluations, plus one evaluation and factorization at the
//!   converged point after [`StaticProblem::converged`] (its tangent `t` gives the next
//!   predictor and the orientation used for limit detection).
//! * **Adaptive length**: after a converged step of `I` iterations,
//!   `Δl ← Δl · clamp(√(I_d/I), 1/max_growth, max_growth)` (`I_d = desired_iterations`),
//!   kept in `[min_length_ratio, max_length_ratio] · Δl₀`. A failed step is restored and
//!   retried with `Δl/2`, down to the minimum.
//! * **Stop**: after `max_steps` steps, or when `λ` crosses `lambda_max`. With
//!   `land_on_target` the crossing step is replaced by a Newton solve at fixed
//!   `λ = lambda_max` started from the linear interpolation of the increment (a failed
//!   landing counts as a failed step: the arc length is cut and the step retried), so the
//!   last point is exactly at `λ_max`.
//!
//! # Limit points
//!
//! Along the path, `dλ/ds = σ/√(tᵀWt + ψ²)` (`σ` the orientation above) changes sign at a
//! limit point of `λ`. Between the two converged points `(λₙ, gₙ)`, `(λₙ₊₁, gₙ₊₁)` (`g` =
//! `dλ/ds`, `Δl` apart) the limit is first estimated by the extremum of the cubic Hermite
//! interpolant of `λ(s)`. With `refine_limit_points`, it is then refined by a root search on
//! `h ∈ (0, Δl)` for `g(h) = 0`, where `g(h)` is `dλ/ds` at the point reached by an
//! arc-length step of radius `h` from `(xₙ, λₙ)` (Illinois variant of regula falsi, stopped
//! when the bracket is below `limit_tolerance · Δl`). Since `λ` is stationary there, its error
//! is quadratic in the error of `h`: the refined limit load is accurate to the Newton
//! tolerance. Refinement points are not path points: `converged` is not called for them and
//! the problem is restored to `(xₙ₊₁, λₙ₊₁)` afterwards. A refinement point at which `K` is
//! exactly singular is the limit point itself (`g = 0`). Each refinement costs a few (4–8 in
//! the tests) arc-length solves. Bifurcation points (where `det K`
//! changes sign but `f_ref` is orthogonal to the critical mode) are not distinguished from
//! limit points, and no branch switching is attempted.
//!
//! # Linear solves ([`LinearSolver`])
//!
//! `K` is factored by faer's sparse LU with partial pivoting. The symbolic factorization
//! (fill-reducing column ordering and elimination structure) is kept and reused as long as
//! the sparsity pattern (column pointers and row indices) of `K` is unchanged, so a model
//! that assembles the same pattern every time pays the symbolic analysis once per solver.
//! A factorization whose solution is not finite is reported as a singular tangent.
//!
//! After a failure, both drivers restore the problem to its last converged point before
//! returning the error.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::SparseColMat;
use faer::Mat;
use std::fmt;

/// A static equilibrium problem `r(x, λ) = f_int(x) − λ f_ref(x) = 0`.
///
/// The state lives on a manifold (rotations): the solvers apply increments with
/// [`apply`](StaticProblem::apply), never by adding to a vector, and go back to a converged
/// point with [`save`](StaticProblem::save)/[`restore`](StaticProblem::restore).
pub trait StaticProblem {
    /// Everything needed to return to a state (the state itself and any internal bookkeeping
    /// such as incremental rotation bases).
    type Snapshot: Clone;

    /// Number of equations = dimension of the increments.
    fn dofs(&self) -> usize;

    /// Residual `r`, tangent `K = ∂r/∂x` (sparse `n × n`, may be unsymmetric: follower loads)
    /// and `f_ref` (so that `∂r/∂λ = −f_ref`), at the current state and load factor `λ`.
    fn evaluate(&mut self, lambda: f64) -> Result<Evaluation, ProblemError>;

    /// `state ← state ⊕ dx`.
    fn apply(&mut self, dx: &[f64]);

    /// Captures the current state.
    fn save(&self) -> Self::Snapshot;

    /// Returns to a captured state.
    fn restore(&mut self, snapshot: &Self::Snapshot);

    /// Called after each converged point on the path (e.g. to rebase incremental rotations or
    /// record outputs); not called for the intermediate points of a limit-point refinement.
    fn converged(&mut self, _lambda: f64) {}
}

/// What [`StaticProblem::evaluate`] returns.
#[derive(Clone, Debug)]
pub struct Evaluation {
    /// `r = f_int − λ f_ref` (length `n`).
    pub residual: Vec<f64>,
    /// `K = ∂r/∂x` (`n × n`).
    pub tangent: SparseColMat<usize, f64>,
    /// `f_ref` (length `n`), `∂r/∂λ = −f_ref`.
    pub load: Vec<f64>,
}

/// A problem could not be evaluated (NaN, non-physical state such as an inverted element, …).
#[derive(Clone, Debug, PartialEq)]
pub struct ProblemError {
    /// Human-readable reason.
    pub message: String,
}

impl ProblemError {
    /// An error with this message.
    pub fn new(message: impl Into<String>) -> Self {
        ProblemError {
            message: message.into(),
        }
    }
}

impl fmt::Display for ProblemError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ProblemError {}

/// Why an iteration (or a limit-point refinement) failed.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// The problem refused to evaluate.
    Problem(ProblemError),
    /// The evaluation has the wrong sizes (never retried).
    Dimension(String),
    /// The solver settings are inconsistent (never retried).
    InvalidSettings(String),
    /// A residual, load, tangent or correction entry is NaN or infinite.
    NotFinite(&'static str),
    /// The LU factorization failed or its solution is not finite.
    SingularTangent(String),
    /// `‖r‖` increased in this many consecutive iterations.
    ResidualGrowing(usize),
    /// `‖r‖` reached this multiple of the first residual of the step.
    ResidualBlowUp(f64),
    /// Not converged after this many iterations.
    MaxIterations(usize),
    /// The arc-length quadratic has complex roots (its scaled discriminant `Δl² − ‖U⊥‖² < 0`).
    ComplexRoots(f64),
    /// The arc-length constraint does not depend on `δλ` (`δx_tᵀWδx_t + ψ² = 0`).
    DegenerateConstraint(String),
    /// The limit-point root search used all its evaluations (bracket left, relative to `Δl`).
    RefinementNotConverged(f64),
    /// A load-controlled step converged to a point where `t = K⁻¹ f_ref` points against the
    /// previous one (`t_prevᵀ t < 0`): it went over a limit point onto another branch.
    TangentReversed,
}

impl Failure {
    /// Whether a smaller step may succeed.
    pub fn is_retryable(&self) -> bool {
        !matches!(self, Failure::Dimension(_) | Failure::InvalidSettings(_))
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::Problem(e) => write!(f, "problem evaluation failed: {e}"),
            Failure::Dimension(m) => write!(f, "dimension mismatch: {m}"),
            Failure::InvalidSettings(m) => write!(f, "invalid settings: {m}"),
            Failure::NotFinite(what) => write!(f, "non-finite {what}"),
            Failure::SingularTangent(m) => write!(f, "singular tangent: {m}"),
            Failure::ResidualGrowing(k) => {
                write!(f, "diverged: residual grew in {k} consecutive iterations")
            }
            Failure::ResidualBlowUp(ratio) => {
                write!(
                    f,
                    "diverged: residual grew to {ratio:.3e} × its initial value"
                )
            }
            Failure::MaxIterations(k) => write!(f, "not converged in {k} iterations"),
            Failure::ComplexRoots(d) => {
                write!(
                    f,
                    "arc-length constraint has complex roots (discriminant {d:.3e})"
                )
            }
            Failure::DegenerateConstraint(m) => write!(f, "degenerate arc-length constraint: {m}"),
            Failure::RefinementNotConverged(w) => {
                write!(
                    f,
                    "limit-point refinement not converged (bracket {w:.3e} Δl)"
                )
            }
            Failure::TangentReversed => write!(
                f,
                "the tangent K⁻¹f_ref reversed: the step went over a limit point \
                 (no nearby equilibrium under load control; use the arc-length method)"
            ),
        }
    }
}

/// A failed Newton or arc-length iteration: reason and where it stopped.
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonFailure {
    /// Why it failed.
    pub reason: Failure,
    /// Corrections applied before the failure.
    pub iterations: usize,
    /// Last residual norm (NaN if none could be computed).
    pub residual_norm: f64,
    /// Load factor of the last iterate.
    pub lambda: f64,
}

/// A converged Newton solve at fixed `λ`.
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonSolution {
    /// Corrections applied (0 if the start point was already converged).
    pub iterations: usize,
    /// Final residual norm.
    pub residual_norm: f64,
    /// Accumulated increment `Δx = Σ dx` of the solve.
    pub increment: Vec<f64>,
}

/// Which driver failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// [`LoadStepping`].
    LoadStepping,
    /// [`ArcLength`].
    ArcLength,
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Method::LoadStepping => "load stepping",
            Method::ArcLength => "arc-length",
        })
    }
}

/// A driver could not go on. The problem has been restored to its last converged point.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticsError {
    /// The driver.
    pub method: Method,
    /// 1-based index of the step being attempted (0: the initial tangent).
    pub step: usize,
    /// Load factor of the last converged point.
    pub lambda_reached: f64,
    /// Load factor of the last iterate of the last attempt.
    pub lambda_attempted: f64,
    /// Size of the last attempt: `Δλ` (load stepping) or `Δl` (arc-length).
    pub step_size: f64,
    /// The minimum step size of the driver.
    pub min_step: f64,
    /// Corrections of the last attempt.
    pub iterations: usize,
    /// Last residual norm of the last attempt (NaN if none).
    pub residual_norm: f64,
    /// Why the last attempt failed.
    pub reason: Failure,
    /// The converged points before the failure.
    pub path: Vec<PathPoint>,
}

impl StaticsError {
    fn new(
        method: Method,
        step: usize,
        lambda_reached: f64,
        (step_size, min_step): (f64, f64),
        failure: NewtonFailure,
        path: Vec<PathPoint>,
    ) -> Self {
        StaticsError {
            method,
            step,
            lambda_reached,
            lambda_attempted: failure.lambda,
            step_size,
            min_step,
            iterations: failure.iterations,
            residual_norm: failure.residual_norm,
            reason: failure.reason,
            path,
        }
    }
}

impl fmt::Display for StaticsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let size = match self.method {
            Method::LoadStepping => "Δλ",
            Method::ArcLength => "Δl",
        };
        write!(
            f,
            "{} failed at step {} (λ reached {:.9e}): last attempt {size} = {:.3e} to λ = {:.9e}, \
             ‖r‖ = {:.3e} after {} iterations: {}",
            self.method,
            self.step,
            self.lambda_reached,
            self.step_size,
            self.lambda_attempted,
            self.residual_norm,
            self.iterations,
            self.reason
        )?;
        if self.reason.is_retryable() {
            write!(
                f,
                "; halving it would go below the minimum {size} = {:.3e}",
                self.min_step
            )?;
        }
        Ok(())
    }
}

impl std::error::Error for StaticsError {}

/// A converged point of a path.
#[derive(Clone, Debug, PartialEq)]
pub struct PathPoint {
    /// 1-based step index.
    pub step: usize,
    /// Load factor.
    pub lambda: f64,
    /// Corrections needed (arc-length: corrector iterations, plus the landing Newton ones).
    pub iterations: usize,
    /// Final residual norm.
    pub residual_norm: f64,
    /// Size of the successful attempt: `Δλ` (load stepping) or `Δl` (arc-length).
    pub step_size: f64,
    /// Failed attempts (step cuts) before it.
    pub cuts: usize,
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// `y ← y + α x`.
fn axpy(y: &mut [f64], alpha: f64, x: &[f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

fn positive_finite(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|a| a.is_finite())
}

// ---------------------------------------------------------------------------------------------
// Linear solves
// ---------------------------------------------------------------------------------------------

/// The sparsity pattern of the last factored matrix and its symbolic LU.
struct CachedPattern {
    nrows: usize,
    col_ptr: Vec<usize>,
    col_nnz: Option<Vec<usize>>,
    row_idx: Vec<usize>,
    symbolic: SymbolicLu<usize>,
}

impl CachedPattern {
    fn matches(&self, k: &SparseColMat<usize, f64>) -> bool {
        let s = k.symbolic();
        self.nrows == k.nrows()
            && self.col_ptr == s.col_ptr()
            && self.col_nnz.as_deref() == s.col_nnz()
            && self.row_idx == s.row_idx()
    }
}

/// Sparse LU solver of the tangent, reusing the symbolic factorization while the sparsity
/// pattern is unchanged.
#[derive(Default)]
pub struct LinearSolver {
    cached: Option<CachedPattern>,
    symbolic_factorizations: usize,
}

impl LinearSolver {
    /// A solver with no cached pattern.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of symbolic analyses performed (one per distinct consecutive pattern).
    pub fn symbolic_factorizations(&self) -> usize {
        self.symbolic_factorizations
    }

    /// Factors a square `K`.
    pub fn factor(&mut self, k: &SparseColMat<usize, f64>) -> Result<Factorization, Failure> {
        if k.nrows() != k.ncols() {
            return Err(Failure::Dimension(format!(
                "tangent is {} × {}",
                k.nrows(),
                k.ncols()
            )));
        }
        let symbolic = self.symbolic_for(k)?;
        let lu = Lu::try_new_with_symbolic(symbolic, k.as_ref())
            .map_err(|e| Failure::SingularTangent(format!("LU factorization: {e}")))?;
        Ok(Factorization { lu, n: k.nrows() })
    }

    fn symbolic_for(&mut self, k: &SparseColMat<usize, f64>) -> Result<SymbolicLu<usize>, Failure> {
        if let Some(cached) = self.cached.as_ref().filter(|c| c.matches(k)) {
            return Ok(cached.symbolic.clone());
        }
        let s = k.symbolic();
        let symbolic = SymbolicLu::try_new(s)
            .map_err(|e| Failure::SingularTangent(format!("symbolic LU: {e:?}")))?;
        self.cached = Some(CachedPattern {
            nrows: k.nrows(),
            col_ptr: s.col_ptr().to_vec(),
            col_nnz: s.col_nnz().map(<[usize]>::to_vec),
            row_idx: s.row_idx().to_vec(),
            symbolic: symbolic.clone(),
        });
        self.symbolic_factorizations += 1;
        Ok(symbolic)
    }
}

/// A factored tangent.
pub struct Factorization {
    lu: Lu<usize, f64>,
    n: usize,
}

impl Factorization {
    /// Solves `K y = b` for each column `b` of `rhs` (`n × m`, column-major slices).
    fn solve_columns(&self, rhs: &[&[f64]]) -> Result<Vec<Vec<f64>>, Failure> {
        if rhs.iter().any(|b| b.len() != self.n) {
            return Err(Failure::Dimension(format!(
                "right-hand side length differs from {}",
                self.n
            )));
        }
        let mut m = Mat::<f64>::from_fn(self.n, rhs.len(), |i, j| rhs[j][i]);
        self.lu.solve_in_place(m.as_mut());
        let out: Vec<Vec<f64>> = (0..rhs.len())
            .map(|j| (0..self.n).map(|i| m[(i, j)]).collect())
            .collect();
        if out.iter().all(|y| all_finite(y)) {
            Ok(out)
        } else {
            Err(Failure::SingularTangent("non-finite solution".into()))
        }
    }

    /// Solves `K y = b`.
    pub fn solve(&self, b: &[f64]) -> Result<Vec<f64>, Failure> {
        let mut out = self.solve_columns(&[b])?;
        Ok(out.swap_remove(0))
    }

    /// Solves `K y₁ = b₁`, `K y₂ = b₂` together.
    pub fn solve_pair(&self, b1: &[f64], b2: &[f64]) -> Result<(Vec<f64>, Vec<f64>), Failure> {
        let mut out = self.solve_columns(&[b1, b2])?;
        let y2 = out.swap_remove(1);
        let y1 = out.swap_remove(0);
        Ok((y1, y2))
    }
}

// ---------------------------------------------------------------------------------------------
// Newton
// ---------------------------------------------------------------------------------------------

/// Newton–Raphson settings (see the module documentation for the tests).
#[derive(Clone, Debug, PartialEq)]
pub struct Newton {
    /// `ε_r,rel`: residual tolerance relative to `‖λ f_ref‖`.
    pub residual_rel_tol: f64,
    /// `ε_r,abs`: absolute residual floor.
    pub residual_abs_tol: f64,
    /// `ε_x,rel`: last correction relative to the accumulated increment `‖Δx‖`.
    pub increment_rel_tol: f64,
    /// `ε_x,abs`: absolute correction floor.
    pub increment_abs_tol: f64,
    /// Maximum number of corrections.
    pub max_iterations: usize,
    /// Minimum number of corrections before convergence is accepted (0: a start point that
    /// already satisfies the residual test is accepted; 1 makes every solve take a Newton
    /// correction, for problems whose residual floor may exceed a small load).
    pub min_iterations: usize,
    /// Diverged when `‖r‖` grew in this many consecutive iterations.
    pub max_growing_iterations: usize,
    /// Diverged when `‖r‖ > max_residual_growth · ‖r₀‖` (`r₀` the first residual of the step).
    pub max_residual_growth: f64,
}

impl Default for Newton {
    fn default() -> Self {
        Newton {
            residual_rel_tol: 1e-10,
            residual_abs_tol: 1e-12,
            increment_rel_tol: 1e-6,
            increment_abs_tol: 1e-14,
            max_iterations: 25,
            min_iterations: 0,
            max_growing_iterations: 3,
            max_residual_growth: 1e8,
        }
    }
}

/// Detects NaN-free divergence: consecutive growth and blow-up of `‖r‖`.
struct DivergenceMonitor {
    reference: Option<f64>,
    previous: f64,
    growing: usize,
}

impl DivergenceMonitor {
    fn new() -> Self {
        DivergenceMonitor {
            reference: None,
            previous: f64::INFINITY,
            growing: 0,
        }
    }

    fn check(&mut self, residual_norm: f64, newton: &Newton) -> Result<(), Failure> {
        let reference = *self.reference.get_or_insert(
            residual_norm
                .max(newton.residual_abs_tol)
                .max(f64::MIN_POSITIVE),
        );
        self.growing = if residual_norm > self.previous {
            self.growing + 1
        } else {
            0
        };
        self.previous = residual_norm;
        let ratio = residual_norm / reference;
        if ratio > newton.max_residual_growth {
            return Err(Failure::ResidualBlowUp(ratio));
        }
        if self.growing >= newton.max_growing_iterations.max(1) {
            return Err(Failure::ResidualGrowing(self.growing));
        }
        Ok(())
    }
}

/// Evaluates the problem and checks sizes and finiteness.
fn evaluate_checked<P: StaticProblem>(
    problem: &mut P,
    lambda: f64,
    n: usize,
) -> Result<Evaluation, Failure> {
    let ev = problem.evaluate(lambda).map_err(Failure::Problem)?;
    let (rows, cols) = (ev.tangent.nrows(), ev.tangent.ncols());
    if ev.residual.len() != n || ev.load.len() != n || rows != n || cols != n {
        return Err(Failure::Dimension(format!(
            "{n} dofs, but residual {}, load {}, tangent {rows} × {cols}",
            ev.residual.len(),
            ev.load.len()
        )));
    }
    if !all_finite(&ev.residual) {
        return Err(Failure::NotFinite("residual"));
    }
    if !all_finite(&ev.load) {
        return Err(Failure::NotFinite("reference load"));
    }
    if !all_finite(ev.tangent.val()) {
        return Err(Failure::NotFinite("tangent"));
    }
    Ok(ev)
}

impl Newton {
    /// `‖r‖ ≤ ε_r,rel |λ| ‖f_ref‖ + ε_r,abs`.
    pub fn residual_converged(&self, residual_norm: f64, lambda: f64, load_norm: f64) -> bool {
        residual_norm <= self.residual_rel_tol * lambda.abs() * load_norm + self.residual_abs_tol
    }

    /// `‖dx‖ ≤ ε_x,rel ‖Δx‖ + ε_x,abs`.
    pub fn increment_converged(&self, dx_norm: f64, total_norm: f64) -> bool {
        dx_norm <= self.increment_rel_tol * total_norm + self.increment_abs_tol
    }

    /// Newton iterations at fixed `λ` from the current state. On failure the problem is left
    /// at the last iterate (the caller restores).
    pub fn solve<P: StaticProblem>(
        &self,
        problem: &mut P,
        lambda: f64,
        solver: &mut LinearSolver,
    ) -> Result<NewtonSolution, NewtonFailure> {
        self.iterate(problem, lambda, solver)
            .map(|(solution, _)| solution)
    }

    /// [`Newton::solve`], also returning the evaluation at the converged state.
    fn iterate<P: StaticProblem>(
        &self,
        problem: &mut P,
        lambda: f64,
        solver: &mut LinearSolver,
    ) -> Result<(NewtonSolution, Evaluation), NewtonFailure> {
        let n = problem.dofs();
        let fail = |reason, iterations, residual_norm| NewtonFailure {
            reason,
            iterations,
            residual_norm,
            lambda,
        };
        let mut monitor = DivergenceMonitor::new();
        let mut total = vec![0.0; n];
        let mut increment_ok = true;
        let mut residual_norm = f64::NAN;
        let mut iterations = 0;
        loop {
            let ev = evaluate_checked(problem, lambda, n)
                .map_err(|r| fail(r, iterations, residual_norm))?;
            residual_norm = norm(&ev.residual);
            if increment_ok
                && iterations >= self.min_iterations
                && self.residual_converged(residual_norm, lambda, norm(&ev.load))
            {
                let solution = NewtonSolution {
                    iterations,
                    residual_norm,
                    increment: total,
                };
                return Ok((solution, ev));
            }
            monitor
                .check(residual_norm, self)
                .map_err(|r| fail(r, iterations, residual_norm))?;
            if iterations >= self.max_iterations {
                return Err(fail(
                    Failure::MaxIterations(iterations),
                    iterations,
                    residual_norm,
                ));
            }
            let mut dx = solver
                .factor(&ev.tangent)
                .and_then(|lu| lu.solve(&ev.residual))
                .map_err(|r| fail(r, iterations, residual_norm))?;
            dx.iter_mut().for_each(|d| *d = -*d);
            axpy(&mut total, 1.0, &dx);
            increment_ok = self.increment_converged(norm(&dx), norm(&total));
            problem.apply(&dx);
            iterations += 1;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Load stepping
// ---------------------------------------------------------------------------------------------

/// Load-controlled path: `λ` from `lambda_start` to `lambda_end` in `steps` equal steps, with
/// step cutting (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct LoadStepping {
    /// Newton settings of each step.
    pub newton: Newton,
    /// Number `N` of nominal steps.
    pub steps: usize,
    /// Initial load factor (the initial state is its starting guess, not solved for).
    pub lambda_start: f64,
    /// Final load factor.
    pub lambda_end: f64,
    /// Smallest `|Δλ|` tried after cuts.
    pub min_step: f64,
    /// Step growth factor after an easy step (capped at the nominal step).
    pub growth: f64,
    /// A step is easy when it converged in at most this many iterations.
    pub easy_iterations: usize,
    /// Reject (and cut) a step whose converged tangent `t = K⁻¹ f_ref` satisfies
    /// `t_prevᵀ t < 0`: Newton jumped over a limit point to a disconnected branch. Costs one
    /// factorization and solve per step; skipped where `t` cannot be computed.
    pub reject_tangent_reversal: bool,
}

impl Default for LoadStepping {
    fn default() -> Self {
        LoadStepping {
            newton: Newton::default(),
            steps: 10,
            lambda_start: 0.0,
            lambda_end: 1.0,
            min_step: 1e-6,
            growth: 2.0,
            easy_iterations: 4,
            reject_tangent_reversal: true,
        }
    }
}

/// The converged points of a load-stepping run.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadPath {
    /// One per converged step, in order; the last one is at `lambda_end`.
    pub points: Vec<PathPoint>,
}

impl LoadPath {
    /// The converged load factors.
    pub fn lambdas(&self) -> Vec<f64> {
        self.points.iter().map(|p| p.lambda).collect()
    }

    /// Total number of step cuts.
    pub fn cuts(&self) -> usize {
        self.points.iter().map(|p| p.cuts).sum()
    }
}

impl LoadStepping {
    /// Default settings with `steps` nominal steps from 0 to 1.
    pub fn new(steps: usize) -> Self {
        LoadStepping {
            steps,
            ..Self::default()
        }
    }

    fn invalid(&self, message: &str) -> StaticsError {
        let failure = NewtonFailure {
            reason: Failure::InvalidSettings(message.into()),
            iterations: 0,
            residual_norm: f64::NAN,
            lambda: self.lambda_start,
        };
        StaticsError::new(
            Method::LoadStepping,
            0,
            self.lambda_start,
            (0.0, self.min_step),
            failure,
            Vec::new(),
        )
    }

    /// `t = K⁻¹ f_ref` at the start, if the guard is on and it can be computed.
    fn initial_tangent<P: StaticProblem>(
        &self,
        problem: &mut P,
        solver: &mut LinearSolver,
    ) -> Option<Vec<f64>> {
        if !self.reject_tangent_reversal {
            return None;
        }
        let ev = evaluate_checked(problem, self.lambda_start, problem.dofs()).ok()?;
        solver
            .factor(&ev.tangent)
            .and_then(|lu| lu.solve(&ev.load))
            .ok()
    }

    /// The tangent `t = K⁻¹ f_ref` at a converged point, failing if it reversed against the
    /// previous one (see `reject_tangent_reversal`).
    fn guard_tangent(
        &self,
        ev: &Evaluation,
        previous: Option<&[f64]>,
        solver: &mut LinearSolver,
        (solution, lambda): (&NewtonSolution, f64),
    ) -> Result<Option<Vec<f64>>, NewtonFailure> {
        if !self.reject_tangent_reversal {
            return Ok(None);
        }
        let t = solver
            .factor(&ev.tangent)
            .and_then(|lu| lu.solve(&ev.load))
            .ok();
        let reversed = match (previous, t.as_deref()) {
            (Some(p), Some(t)) => p.iter().zip(t).map(|(a, b)| a * b).sum::<f64>() < 0.0,
            _ => false,
        };
        if reversed {
            return Err(NewtonFailure {
                reason: Failure::TangentReversed,
                iterations: solution.iterations,
                residual_norm: solution.residual_norm,
                lambda,
            });
        }
        Ok(t)
    }

    /// Follows the path; calls [`StaticProblem::converged`] after each converged step.
    pub fn run<P: StaticProblem>(&self, problem: &mut P) -> Result<LoadPath, StaticsError> {
        let span = self.lambda_end - self.lambda_start;
        if self.steps == 0 || !span.is_finite() {
            return Err(self.invalid("steps must be ≥ 1 and the λ range finite"));
        }
        let growth_ok = self.growth.is_finite() && self.growth >= 1.0;
        if !positive_finite(self.min_step) || !growth_ok {
            return Err(self.invalid("min_step must be > 0 and growth ≥ 1"));
        }
        let nominal = span.abs() / self.steps as f64;
        let direction = span.signum();
        let mut solver = LinearSolver::new();
        let mut snapshot = problem.save();
        let mut lambda = self.lambda_start;
        let mut size = nominal;
        let mut cuts = 0;
        let mut points: Vec<PathPoint> = Vec::new();
        let mut tangent = self.initial_tangent(problem, &mut solver);
        while lambda != self.lambda_end {
            let remaining = (self.lambda_end - lambda).abs();
            let (attempt, target) = if size * (1.0 + 1e-9) >= remaining {
                (remaining, self.lambda_end)
            } else {
                (size, lambda + direction * size)
            };
            let outcome =
                self.newton
                    .iterate(problem, target, &mut solver)
                    .and_then(|(solution, ev)| {
                        let t = self.guard_tangent(
                            &ev,
                            tangent.as_deref(),
                            &mut solver,
                            (&solution, target),
                        )?;
                        Ok((solution, t))
                    });
            match outcome {
                Ok((solution, t)) => {
                    tangent = t;
                    problem.converged(target);
                    snapshot = problem.save();
                    points.push(PathPoint {
                        step: points.len() + 1,
                        lambda: target,
                        iterations: solution.iterations,
                        residual_norm: solution.residual_norm,
                        step_size: attempt,
                        cuts,
                    });
                    lambda = target;
                    cuts = 0;
                    if solution.iterations <= self.easy_iterations {
                        size = (size * self.growth).min(nominal);
                    }
                }
                Err(failure) => {
                    problem.restore(&snapshot);
                    let halved = 0.5 * attempt;
                    if !failure.reason.is_retryable() || halved < self.min_step {
                        return Err(StaticsError::new(
                            Method::LoadStepping,
                            points.len() + 1,
                            lambda,
                            (attempt, self.min_step),
                            failure,
                            points,
                        ));
                    }
                    size = halved;
                    cuts += 1;
                }
            }
        }
        Ok(LoadPath { points })
    }
}

// ---------------------------------------------------------------------------------------------
// Arc-length
// ---------------------------------------------------------------------------------------------

/// Size of the first arc-length step.
#[derive(Clone, Debug, PartialEq)]
pub enum ArcSize {
    /// `Δl₀` such that the first predictor has this `|Δλ|`: `Δl₀ = |Δλ| √(tᵀWt + ψ²)`.
    LoadIncrement(f64),
    /// `Δl₀` itself.
    Length(f64),
}

/// Crisfield arc-length settings (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct ArcLength {
    /// Corrector tolerances and divergence detection (also used for the landing solve).
    pub newton: Newton,
    /// First step size.
    pub initial: ArcSize,
    /// `ψ` of the constraint (0: cylindrical).
    pub psi: f64,
    /// Diagonal `W` of the constraint (positive, length `n`); `None`: identity.
    pub weights: Option<Vec<f64>>,
    /// Target number of corrector iterations `I_d`.
    pub desired_iterations: usize,
    /// Largest change factor of `Δl` between steps (≥ 1).
    pub max_growth: f64,
    /// `Δl_min = min_length_ratio · Δl₀`.
    pub min_length_ratio: f64,
    /// `Δl_max = max_length_ratio · Δl₀`.
    pub max_length_ratio: f64,
    /// Number of steps after which the run stops.
    pub max_steps: usize,
    /// Load factor of the initial state.
    pub lambda_start: f64,
    /// Initial orientation: `≥ 0` increasing `λ`, `< 0` decreasing.
    pub initial_direction: f64,
    /// Stop when `λ` crosses this value.
    pub lambda_max: Option<f64>,
    /// Replace the crossing step by a Newton solve at `λ = lambda_max`.
    pub land_on_target: bool,
    /// Refine detected limit points.
    pub refine_limit_points: bool,
    /// Refinement stops when its bracket on the arc length is below this fraction of `Δl`.
    pub limit_tolerance: f64,
    /// Maximum number of arc-length solves of one refinement.
    pub max_refinement_evaluations: usize,
}

impl Default for ArcLength {
    fn default() -> Self {
        ArcLength {
            newton: Newton::default(),
            initial: ArcSize::LoadIncrement(0.1),
            psi: 0.0,
            weights: None,
            desired_iterations: 4,
            max_growth: 2.0,
            min_length_ratio: 1e-6,
            max_length_ratio: 10.0,
            max_steps: 100,
            lambda_start: 0.0,
            initial_direction: 1.0,
            lambda_max: None,
            land_on_target: true,
            refine_limit_points: false,
            limit_tolerance: 1e-9,
            max_refinement_evaluations: 60,
        }
    }
}

/// Why an arc-length run stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// `max_steps` steps were taken.
    MaxSteps,
    /// `λ` crossed `lambda_max`; `landed`: the last point is exactly at `lambda_max`.
    TargetReached {
        /// Whether the last step was replaced by a solve at `λ = lambda_max`.
        landed: bool,
    },
}

/// Whether a limit point is a maximum or a minimum of `λ` along the path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitKind {
    /// `dλ/ds` goes from positive to negative.
    Maximum,
    /// `dλ/ds` goes from negative to positive.
    Minimum,
}

/// A refined limit point.
#[derive(Clone, Debug, PartialEq)]
pub struct RefinedLimit {
    /// Limit load factor.
    pub lambda: f64,
    /// Arc-length radius `h` from the preceding path point.
    pub arc_length: f64,
    /// `dλ/ds` left at the refined point.
    pub rate: f64,
    /// Arc-length solves used.
    pub evaluations: usize,
}

/// A limit point detected between path points `after_step − 1` (0: the start) and
/// `after_step`.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitPoint {
    /// Index of the path point after the limit.
    pub after_step: usize,
    /// Maximum or minimum of `λ`.
    pub kind: LimitKind,
    /// Extremum of the cubic Hermite interpolant of `λ(s)` between the two points.
    pub lambda_estimate: f64,
    /// The refinement, if requested.
    pub refined: Option<Result<RefinedLimit, Failure>>,
}

impl LimitPoint {
    /// The refined limit load if available, else the estimate.
    pub fn lambda(&self) -> f64 {
        match &self.refined {
            Some(Ok(r)) => r.lambda,
            _ => self.lambda_estimate,
        }
    }
}

/// The result of an arc-length run.
#[derive(Clone, Debug, PartialEq)]
pub struct ArcLengthPath {
    /// The converged points, in order.
    pub points: Vec<PathPoint>,
    /// Limit points of `λ`, in order.
    pub limit_points: Vec<LimitPoint>,
    /// Why it stopped.
    pub stop: StopReason,
    /// `Δl₀`.
    pub initial_length: f64,
}

impl ArcLengthPath {
    /// The converged load factors.
    pub fn lambdas(&self) -> Vec<f64> {
        self.points.iter().map(|p| p.lambda).collect()
    }
}

/// The constraint metric `⟨a, b⟩ = aᵀWb` and `ψ²`.
struct Metric<'a> {
    weights: Option<&'a [f64]>,
    psi2: f64,
}

impl Metric<'_> {
    fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        match self.weights {
            Some(w) => a.iter().zip(b).zip(w).map(|((x, y), w)| w * x * y).sum(),
            None => a.iter().zip(b).map(|(x, y)| x * y).sum(),
        }
    }

    /// `√(tᵀWt + ψ²)`: length of the path tangent `(t, 1)` per unit of `λ`.
    fn tangent_length(&self, t: &[f64]) -> f64 {
        (self.dot(t, t) + self.psi2).sqrt()
    }
}

/// A converged point from which steps start.
struct Anchor<S> {
    snapshot: S,
    lambda: f64,
    /// `t = K⁻¹ f_ref`.
    tangent: Vec<f64>,
    /// Orientation `σ = ±1` of the path tangent `σ (t, 1)`.
    sign: f64,
}

impl<S> Anchor<S> {
    /// `dλ/ds = σ / √(tᵀWt + ψ²)`.
    fn rate(&self, metric: &Metric) -> f64 {
        self.sign / metric.tangent_length(&self.tangent)
    }
}

/// A converged increment from an anchor.
struct Increment {
    dx: Vec<f64>,
    dlambda: f64,
}

/// A converged arc-length step.
struct StepOutcome {
    increment: Increment,
    lambda: f64,
    iterations: usize,
    residual_norm: f64,
}

/// Orientation `σ` of the tangent `t` continuing the increment: sign of
/// `Δxᵀ W t + ψ² Δλ` (of `Δλ` if that vanishes).
fn orientation(metric: &Metric, t: &[f64], inc: &Increment) -> f64 {
    let d = metric.dot(&inc.dx, t) + metric.psi2 * inc.dlambda;
    if d > 0.0 || (d == 0.0 && inc.dlambda >= 0.0) {
        1.0
    } else {
        -1.0
    }
}

/// The corrected increment `(Δx', Δλ')` of a Crisfield iteration: the root of the constraint
/// closest in direction to the current increment (see the module documentation).
///
/// The quadratic is solved in the geometric form: with `U = (Δx + δx_r, Δλ)`,
/// `T = (δx_t, 1)`, `T̂ = T/‖T‖` and `U⊥ = U − ⟨U, T̂⟩ T̂` (all in the metric
/// `⟨(a, α), (b, β)⟩ = aᵀWb + ψ² αβ`), the new increment is `U⊥ + τ T̂` with
/// `τ = ±√(Δl² − ‖U⊥‖²)`, the sign of `⟨(Δx, Δλ), T̂⟩`. This equals `U + δλ T` with
/// `δλ = (τ − ⟨U, T̂⟩)/‖T‖`, but never forms `b² − 4ac` as a difference of two large
/// numbers: near a limit point `δx_t` is huge and that cancellation would cost √ε.
fn corrected_increment(
    metric: &Metric,
    (total, dlambda): (&[f64], f64),
    dx_r: &[f64],
    dx_t: &[f64],
    dl: f64,
) -> Result<Increment, Failure> {
    let psi2 = metric.psi2;
    let t_norm = metric.tangent_length(dx_t);
    if !positive_finite(t_norm) {
        return Err(Failure::DegenerateConstraint(format!(
            "‖(δx_t, 1)‖ = {t_norm:e} (zero reference load?)"
        )));
    }
    let mut u = total.to_vec();
    axpy(&mut u, 1.0, dx_r);
    // ⟨U, T̂⟩ and U⊥
    let ut = (metric.dot(&u, dx_t) + psi2 * dlambda) / t_norm;
    let mut perp_x = u;
    axpy(&mut perp_x, -ut / t_norm, dx_t);
    let perp_l = dlambda - ut / t_norm;
    let perp2 = metric.dot(&perp_x, &perp_x) + psi2 * perp_l * perp_l;
    let disc = dl * dl - perp2;
    if disc < -1e-12 * dl * dl {
        return Err(Failure::ComplexRoots(disc));
    }
    // Crisfield: the sign of τ maximizes ⟨(Δx, Δλ), U⊥ + τ T̂⟩ = ⟨Z, U⊥⟩ + τ ⟨Z, T̂⟩
    let zt = metric.dot(total, dx_t) + psi2 * dlambda;
    let sign = if zt > 0.0 || (zt == 0.0 && ut >= 0.0) {
        1.0
    } else {
        -1.0
    };
    let tau = sign * disc.max(0.0).sqrt();
    axpy(&mut perp_x, tau / t_norm, dx_t);
    Ok(Increment {
        dx: perp_x,
        dlambda: perp_l + tau / t_norm,
    })
}

/// Load factor at the extremum of the cubic Hermite interpolant through `(0, λ₀, g₀)` and
/// `(L, λ₁, g₁)` (`g = dλ/ds`, opposite signs).
fn hermite_extremum(l0: f64, g0: f64, l1: f64, g1: f64, length: f64) -> f64 {
    let (m0, m1) = (length * g0, length * g1);
    // p'(u) = A u² + B u + C on u ∈ [0, 1]
    let a = 6.0 * l0 + 3.0 * m0 - 6.0 * l1 + 3.0 * m1;
    let b = -6.0 * l0 - 4.0 * m0 + 6.0 * l1 - 2.0 * m1;
    let c = m0;
    let linear = g0 / (g0 - g1);
    let candidates: Vec<f64> = if a.abs() <= 1e-14 * (b.abs() + c.abs()) {
        vec![-c / b]
    } else {
        let disc = (b * b - 4.0 * a * c).max(0.0).sqrt();
        vec![(-b + disc) / (2.0 * a), (-b - disc) / (2.0 * a)]
    };
    let u = candidates
        .into_iter()
        .filter(|u| u.is_finite() && (0.0..=1.0).contains(u))
        .min_by(|x, y| (x - linear).abs().total_cmp(&(y - linear).abs()))
        .unwrap_or(linear);
    let (u2, u3) = (u * u, u * u * u);
    (2.0 * u3 - 3.0 * u2 + 1.0) * l0
        + (u3 - 2.0 * u2 + u) * m0
        + (-2.0 * u3 + 3.0 * u2) * l1
        + (u3 - u2) * m1
}

/// A failed arc-length attempt after all cuts: the failure and the last `Δl` tried.
struct AdvanceFailure {
    failure: NewtonFailure,
    dl: f64,
}

/// A successful step with its cuts: `(outcome, Δl used, cuts, target reached)`.
struct Advance {
    outcome: StepOutcome,
    dl: f64,
    cuts: usize,
    reached: bool,
}

impl ArcLength {
    fn metric(&self) -> Metric<'_> {
        Metric {
            weights: self.weights.as_deref(),
            psi2: self.psi * self.psi,
        }
    }

    fn validate(&self, n: usize) -> Result<(), Failure> {
        if let Some(w) = &self.weights {
            if w.len() != n {
                return Err(Failure::Dimension(format!(
                    "{} arc-length weights for {n} dofs",
                    w.len()
                )));
            }
            if !w.iter().all(|w| w.is_finite() && *w > 0.0) {
                return Err(Failure::InvalidSettings(
                    "arc-length weights must be positive".into(),
                ));
            }
        }
        let ok = self.psi.is_finite()
            && self.max_growth >= 1.0
            && self.min_length_ratio > 0.0
            && self.max_length_ratio >= 1.0
            && self.desired_iterations >= 1
            && self.limit_tolerance > 0.0;
        if ok {
            Ok(())
        } else {
            Err(Failure::InvalidSettings(
                "need finite ψ, max_growth ≥ 1, min_length_ratio > 0, max_length_ratio ≥ 1, \
                 desired_iterations ≥ 1, limit_tolerance > 0"
                    .into(),
            ))
        }
    }

    /// `t = K⁻¹ f_ref` at the current state.
    fn tangent<P: StaticProblem>(
        &self,
        problem: &mut P,
        lambda: f64,
        solver: &mut LinearSolver,
    ) -> Result<Vec<f64>, NewtonFailure> {
        let n = problem.dofs();
        let fail = |reason| NewtonFailure {
            reason,
            iterations: 0,
            residual_norm: f64::NAN,
            lambda,
        };
        let ev = evaluate_checked(problem, lambda, n).map_err(fail)?;
        solver
            .factor(&ev.tangent)
            .and_then(|lu| lu.solve(&ev.load))
            .map_err(fail)
    }

    /// Predictor and Crisfield corrector of radius `dl` from `anchor` (the problem must be at
    /// the anchor state). On failure the problem is left at the last iterate.
    fn step<P: StaticProblem>(
        &self,
        problem: &mut P,
        anchor: &Anchor<P::Snapshot>,
        dl: f64,
        metric: &Metric,
        solver: &mut LinearSolver,
    ) -> Result<StepOutcome, NewtonFailure> {
        let n = problem.dofs();
        let newton = &self.newton;
        let mut dlambda = anchor.sign * dl / metric.tangent_length(&anchor.tangent);
        let mut total: Vec<f64> = anchor.tangent.iter().map(|t| dlambda * t).collect();
        problem.apply(&total);
        let mut monitor = DivergenceMonitor::new();
        let mut increment_ok = true;
        let mut residual_norm = f64::NAN;
        let mut iterations = 0;
        loop {
            let lambda = anchor.lambda + dlambda;
            let fail = |reason, residual_norm| NewtonFailure {
                reason,
                iterations,
                residual_norm,
                lambda,
            };
            let ev = evaluate_checked(problem, lambda, n).map_err(|r| fail(r, residual_norm))?;
            residual_norm = norm(&ev.residual);
            if increment_ok && newton.residual_converged(residual_norm, lambda, norm(&ev.load)) {
                return Ok(StepOutcome {
                    increment: Increment { dx: total, dlambda },
                    lambda,
                    iterations,
                    residual_norm,
                });
            }
            monitor
                .check(residual_norm, newton)
                .map_err(|r| fail(r, residual_norm))?;
            if iterations >= newton.max_iterations {
                return Err(fail(Failure::MaxIterations(iterations), residual_norm));
            }
            let next = solver
                .factor(&ev.tangent)
                .and_then(|lu| lu.solve_pair(&ev.residual, &ev.load))
                .and_then(|(y_r, y_t)| {
                    let dx_r: Vec<f64> = y_r.iter().map(|y| -y).collect();
                    corrected_increment(metric, (&total, dlambda), &dx_r, &y_t, dl)
                })
                .map_err(|r| fail(r, residual_norm))?;
            // δx = Δx' − Δx
            let mut dx = next.dx.clone();
            axpy(&mut dx, -1.0, &total);
            total = next.dx;
            dlambda = next.dlambda;
            increment_ok = newton.increment_converged(norm(&dx), norm(&total));
            problem.apply(&dx);
            iterations += 1;
        }
    }

    /// If the step crossed `lambda_max`, lands on it when requested. Returns the (possibly
    /// replaced) outcome and whether the target was reached.
    fn land<P: StaticProblem>(
        &self,
        problem: &mut P,
        anchor: &Anchor<P::Snapshot>,
        outcome: StepOutcome,
        solver: &mut LinearSolver,
    ) -> Result<(StepOutcome, bool), NewtonFailure> {
        let Some(target) = self.lambda_max else {
            return Ok((outcome, false));
        };
        let crossed =
            anchor.lambda != target && (anchor.lambda - target) * (outcome.lambda - target) <= 0.0;
        if !crossed || !self.land_on_target || outcome.lambda == target {
            return Ok((outcome, crossed));
        }
        problem.restore(&anchor.snapshot);
        let phi = (target - anchor.lambda) / outcome.increment.dlambda;
        let mut dx: Vec<f64> = outcome.increment.dx.iter().map(|d| phi * d).collect();
        problem.apply(&dx);
        let solution = self.newton.solve(problem, target, solver)?;
        axpy(&mut dx, 1.0, &solution.increment);
        let landed = StepOutcome {
            increment: Increment {
                dx,
                dlambda: target - anchor.lambda,
            },
            lambda: target,
            iterations: outcome.iterations + solution.iterations,
            residual_norm: solution.residual_norm,
        };
        Ok((landed, true))
    }

    /// One accepted step from `anchor`, cutting `Δl` on failure.
    fn advance<P: StaticProblem>(
        &self,
        problem: &mut P,
        anchor: &Anchor<P::Snapshot>,
        (dl, dl_min): (f64, f64),
        metric: &Metric,
        solver: &mut LinearSolver,
    ) -> Result<Advance, AdvanceFailure> {
        let mut dl = dl;
        let mut cuts = 0;
        loop {
            let attempt = self
                .step(problem, anchor, dl, metric, solver)
                .and_then(|out| self.land(problem, anchor, out, solver));
            match attempt {
                Ok((outcome, reached)) => {
                    return Ok(Advance {
                        outcome,
                        dl,
                        cuts,
                        reached,
                    })
                }
                Err(failure) => {
                    problem.restore(&anchor.snapshot);
                    if !failure.reason.is_retryable() || 0.5 * dl < dl_min {
                        return Err(AdvanceFailure { failure, dl });
                    }
                    dl *= 0.5;
                    cuts += 1;
                }
            }
        }
    }

    /// Next `Δl`: `Δl_used · clamp(√(I_d/I), 1/max_growth, max_growth)`, within the bounds.
    fn adapt(&self, used: f64, iterations: usize, (dl_min, dl_max): (f64, f64)) -> f64 {
        let ratio = (self.desired_iterations as f64 / iterations.max(1) as f64).sqrt();
        let factor = ratio.clamp(1.0 / self.max_growth, self.max_growth);
        (used * factor).clamp(dl_min, dl_max)
    }

    /// `(dλ/ds, λ)` at the path point at arc-length radius `h` from `before`.
    fn rate_at<P: StaticProblem>(
        &self,
        problem: &mut P,
        before: &Anchor<P::Snapshot>,
        h: f64,
        metric: &Metric,
        solver: &mut LinearSolver,
    ) -> Result<(f64, f64), Failure> {
        problem.restore(&before.snapshot);
        let out = self
            .step(problem, before, h, metric, solver)
            .map_err(|f| f.reason)?;
        match self.tangent(problem, out.lambda, solver) {
            Ok(t) => {
                let sign = orientation(metric, &t, &out.increment);
                Ok((sign / metric.tangent_length(&t), out.lambda))
            }
            // K singular on the path: this is the limit point itself, dλ/ds = 0
            Err(NewtonFailure {
                reason: Failure::SingularTangent(_),
                ..
            }) => Ok((0.0, out.lambda)),
            Err(f) => Err(f.reason),
        }
    }

    /// Illinois root search of `dλ/ds(h) = 0` on `h ∈ (0, length)`, with `dλ/ds(0) = g0` and
    /// `dλ/ds(length) = g1` of opposite signs. Leaves the problem at an arbitrary point.
    fn refine<P: StaticProblem>(
        &self,
        problem: &mut P,
        before: &Anchor<P::Snapshot>,
        (g0, g1, length): (f64, f64, f64),
        metric: &Metric,
        solver: &mut LinearSolver,
    ) -> Result<RefinedLimit, Failure> {
        let (mut a, mut ga) = (0.0, g0);
        let (mut b, mut gb) = (length, g1);
        let tolerance = self.limit_tolerance * length;
        for evaluations in 1..=self.max_refinement_evaluations {
            let mut c = b - gb * (b - a) / (gb - ga);
            let (gc, lambda) = match self.rate_at(problem, before, c, metric, solver) {
                // the predictor hit a singular K exactly (1 dof): nudge inside the bracket
                Err(Failure::SingularTangent(_)) => {
                    c += 1e-3 * (a - c);
                    self.rate_at(problem, before, c, metric, solver)?
                }
                r => r?,
            };
            if gc * gb < 0.0 {
                a = b;
                ga = gb;
            } else {
                ga *= 0.5;
            }
            b = c;
            gb = gc;
            if gc == 0.0 || (b - a).abs() <= tolerance {
                return Ok(RefinedLimit {
                    lambda,
                    arc_length: c,
                    rate: gc,
                    evaluations,
                });
            }
        }
        Err(Failure::RefinementNotConverged((b - a).abs() / length))
    }

    /// Records (and refines, if requested) the limit point between `before` and `after`.
    fn limit_point<P: StaticProblem>(
        &self,
        problem: &mut P,
        (before, after): (&Anchor<P::Snapshot>, &Anchor<P::Snapshot>),
        (length, step): (f64, usize),
        metric: &Metric,
        solver: &mut LinearSolver,
    ) -> LimitPoint {
        let (g0, g1) = (before.rate(metric), after.rate(metric));
        let lambda_estimate = hermite_extremum(before.lambda, g0, after.lambda, g1, length);
        let refined = self.refine_limit_points.then(|| {
            let r = self.refine(problem, before, (g0, g1, length), metric, solver);
            problem.restore(&after.snapshot);
            r
        });
        LimitPoint {
            after_step: step,
            kind: if before.sign > 0.0 {
                LimitKind::Maximum
            } else {
                LimitKind::Minimum
            },
            lambda_estimate,
            refined,
        }
    }

    fn error_before_start(&self, failure: NewtonFailure) -> StaticsError {
        StaticsError::new(
            Method::ArcLength,
            0,
            self.lambda_start,
            (0.0, 0.0),
            failure,
            Vec::new(),
        )
    }

    /// Follows the path from the current state at `λ = lambda_start`; calls
    /// [`StaticProblem::converged`] after each converged point.
    pub fn run<P: StaticProblem>(&self, problem: &mut P) -> Result<ArcLengthPath, StaticsError> {
        let settings_failure = |reason| NewtonFailure {
            reason,
            iterations: 0,
            residual_norm: f64::NAN,
            lambda: self.lambda_start,
        };
        self.validate(problem.dofs())
            .map_err(|r| self.error_before_start(settings_failure(r)))?;
        let metric = self.metric();
        let mut solver = LinearSolver::new();
        let tangent = self
            .tangent(problem, self.lambda_start, &mut solver)
            .map_err(|f| self.error_before_start(f))?;
        let mut anchor = Anchor {
            snapshot: problem.save(),
            lambda: self.lambda_start,
            sign: if self.initial_direction < 0.0 {
                -1.0
            } else {
                1.0
            },
            tangent,
        };
        let dl0 = match self.initial {
            ArcSize::LoadIncrement(d) => d.abs() * metric.tangent_length(&anchor.tangent),
            ArcSize::Length(l) => l.abs(),
        };
        if !positive_finite(dl0) {
            let reason = Failure::InvalidSettings(format!("initial arc length {dl0:e}"));
            return Err(self.error_before_start(settings_failure(reason)));
        }
        let bounds = (dl0 * self.min_length_ratio, dl0 * self.max_length_ratio);
        let mut dl = dl0;
        let mut points: Vec<PathPoint> = Vec::new();
        let mut limit_points = Vec::new();
        for step in 1..=self.max_steps {
            let advance = match self.advance(problem, &anchor, (dl, bounds.0), &metric, &mut solver)
            {
                Ok(a) => a,
                Err(AdvanceFailure { failure, dl }) => {
                    return Err(StaticsError::new(
                        Method::ArcLength,
                        step,
                        anchor.lambda,
                        (dl, bounds.0),
                        failure,
                        points,
                    ))
                }
            };
            let out = advance.outcome;
            problem.converged(out.lambda);
            let snapshot = problem.save();
            points.push(PathPoint {
                step,
                lambda: out.lambda,
                iterations: out.iterations,
                residual_norm: out.residual_norm,
                step_size: advance.dl,
                cuts: advance.cuts,
            });
            let tangent = match self.tangent(problem, out.lambda, &mut solver) {
                Ok(t) => t,
                Err(failure) => {
                    return Err(StaticsError::new(
                        Method::ArcLength,
                        step + 1,
                        out.lambda,
                        (dl, bounds.0),
                        failure,
                        points,
                    ))
                }
            };
            let next = Anchor {
                snapshot,
                lambda: out.lambda,
                sign: orientation(&metric, &tangent, &out.increment),
                tangent,
            };
            if next.sign != anchor.sign {
                limit_points.push(self.limit_point(
                    problem,
                    (&anchor, &next),
                    (advance.dl, step),
                    &metric,
                    &mut solver,
                ));
            }
            dl = self.adapt(advance.dl, out.iterations, bounds);
            anchor = next;
            if advance.reached {
                return Ok(ArcLengthPath {
                    points,
                    limit_points,
                    stop: StopReason::TargetReached {
                        landed: self.land_on_target,
                    },
                    initial_length: dl0,
                });
            }
        }
        Ok(ArcLengthPath {
            points,
            limit_points,
            stop: StopReason::MaxSteps,
            initial_length: dl0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::Triplet;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// A small sparse matrix from `(row, col, value)` entries.
    fn matrix(
        n: usize,
        entries: &[(usize, usize, f64)],
    ) -> Result<SparseColMat<usize, f64>, ProblemError> {
        let triplets: Vec<Triplet<usize, usize, f64>> = entries
            .iter()
            .map(|&(i, j, v)| Triplet::new(i, j, v))
            .collect();
        SparseColMat::try_new_from_triplets(n, n, &triplets)
            .map_err(|e| ProblemError::new(format!("{e:?}")))
    }

    fn relative(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Softening spring `f_int(x) = x − x³`, `f_ref = F`: limit point `x = 1/√3`,
    /// `F λ = 2/(3√3)`.
    struct Cubic {
        x: f64,
        force: f64,
        history: Vec<(f64, f64)>,
    }

    impl Cubic {
        fn new(force: f64) -> Self {
            Cubic {
                x: 0.0,
                force,
                history: Vec::new(),
            }
        }
    }

    impl StaticProblem for Cubic {
        type Snapshot = f64;
        fn dofs(&self) -> usize {
            1
        }
        fn evaluate(&mut self, lambda: f64) -> Result<Evaluation, ProblemError> {
            let x = self.x;
            Ok(Evaluation {
                residual: vec![x - x.powi(3) - lambda * self.force],
                tangent: matrix(1, &[(0, 0, 1.0 - 3.0 * x * x)])?,
                load: vec![self.force],
            })
        }
        fn apply(&mut self, dx: &[f64]) {
            self.x += dx[0];
        }
        fn save(&self) -> f64 {
            self.x
        }
        fn restore(&mut self, s: &f64) {
            self.x = *s;
        }
        fn converged(&mut self, lambda: f64) {
            self.history.push((lambda, self.x));
        }
    }

    /// Limit load of the cubic spring, `max(x − x³) = 2/(3√3)`.
    fn cubic_limit() -> f64 {
        2.0 / (3.0 * 3f64.sqrt())
    }

    /// Stable root of `x − x³ = p` (`0 ≤ p < 2/(3√3)`), trigonometric form of Cardano:
    /// `x = (2/√3) cos(⅓ arccos(−(3√3/2) p) − 2π/3)`.
    fn cubic_root(p: f64) -> f64 {
        let phi = (-1.5 * 3f64.sqrt() * p).acos() / 3.0;
        2.0 / 3f64.sqrt() * (phi - 2.0 * PI / 3.0).cos()
    }

    #[test]
    fn cubic_load_stepping_below_limit_is_exact() {
        let force = 0.35;
        let mut p = Cubic::new(force);
        let path = LoadStepping::new(5)
            .run(&mut p)
            .expect("converges below the limit");
        assert_eq!(path.points.len(), 5);
        assert_eq!(path.cuts(), 0);
        assert_eq!(path.lambdas().last().copied(), Some(1.0));
        for ((lambda, x), point) in p.history.iter().zip(&path.points) {
            assert_eq!(*lambda, point.lambda);
            assert!(
                (x - cubic_root(lambda * force)).abs() < 1e-12,
                "λ = {lambda}"
            );
        }
        assert!((p.x - cubic_root(force)).abs() < 1e-12);
        assert!(p.x < 1.0 / 3f64.sqrt());
    }

    #[test]
    fn cubic_load_stepping_beyond_limit_fails_clearly() {
        let force = 0.5;
        let mut p = Cubic::new(force);
        let err = LoadStepping::new(10)
            .run(&mut p)
            .expect_err("no equilibrium beyond the limit load");
        let lambda_limit = cubic_limit() / force;
        assert_eq!(err.method, Method::LoadStepping);
        assert_eq!(err.step, err.path.len() + 1);
        assert!(err.lambda_reached <= lambda_limit);
        assert!(err.lambda_reached > lambda_limit - 1e-3, "{err}");
        assert!(err.step_size < 2.0 * err.min_step);
        assert!(err.reason.is_retryable());
        // restored to the last converged point
        let last = p.history.last().copied().unwrap_or((0.0, 0.0));
        assert_eq!(last.0, err.lambda_reached);
        assert_eq!(p.x, last.1);
        let message = err.to_string();
        assert!(
            message.starts_with("load stepping failed at step"),
            "{message}"
        );
        assert!(message.contains("λ reached"), "{message}");
        assert!(message.contains("minimum"), "{message}");
    }

    #[test]
    fn cubic_arc_length_passes_the_limit_point() {
        let mut p = Cubic::new(1.0);
        let settings = ArcLength {
            initial: ArcSize::LoadIncrement(0.05),
            max_steps: 30,
            refine_limit_points: true,
            ..ArcLength::default()
        };
        let path = settings.run(&mut p).expect("arc-length passes the limit");
        assert_eq!(path.stop, StopReason::MaxSteps);
        assert_eq!(path.points.len(), 30);
        assert_eq!(p.history.len(), 30);
        // exact equilibrium at every converged point
        for &(lambda, x) in &p.history {
            assert!(
                (x - x.powi(3) - lambda).abs() < 1e-10,
                "λ = {lambda}, x = {x}"
            );
        }
        // one maximum, refined to the analytic limit load
        assert_eq!(path.limit_points.len(), 1);
        let limit = &path.limit_points[0];
        assert_eq!(limit.kind, LimitKind::Maximum);
        assert!(relative(limit.lambda_estimate, cubic_limit()) < 1e-2);
        let refined = limit.refined.clone().expect("requested").expect("refined");
        assert!(
            relative(refined.lambda, cubic_limit()) < 1e-6,
            "{refined:?}"
        );
        assert!(relative(limit.lambda(), cubic_limit()) < 1e-6);
        // the path goes on along the descending branch, past x = 1 (λ = 0)
        let after = &p.history[limit.after_step..];
        assert!(after.windows(2).all(|w| w[1].0 < w[0].0 && w[1].1 > w[0].1));
        assert!(after.iter().any(|&(lambda, x)| lambda < 0.0 && x > 1.0));
    }

    /// Axial force × vertical projection of the shallow two-bar (von Mises) truss: half span
    /// `a`, rise `h`, apex deflection `w` (downwards), linear bars `N = EA (l − l₀)/l₀`:
    /// `P(w) = 2 EA y (1/l − 1/l₀)`, `y = h − w`, `l = √(a² + y²)`. Returns `(P, dP/dw)`.
    fn truss(ea: f64, a: f64, h: f64, w: f64) -> (f64, f64) {
        let y = h - w;
        let l = (a * a + y * y).sqrt();
        let l0 = (a * a + h * h).sqrt();
        (
            2.0 * ea * y * (1.0 / l - 1.0 / l0),
            -2.0 * ea * (a * a / l.powi(3) - 1.0 / l0),
        )
    }

    /// `max P`: `dP/dy = 0 ⇔ l_c³ = a² l₀`, `y_c = √(l_c² − a²)`, `P = 2 EA y_c (1/l_c − 1/l₀)`.
    fn truss_limit(ea: f64, a: f64, h: f64) -> f64 {
        let l0 = (a * a + h * h).sqrt();
        let lc = (a * a * l0).cbrt();
        let yc = (lc * lc - a * a).sqrt();
        2.0 * ea * yc * (1.0 / lc - 1.0 / l0)
    }

    struct VonMises {
        w: f64,
        force: f64,
        history: Vec<(f64, f64)>,
    }

    const EA: f64 = 1.0;
    const SPAN: f64 = 1.0;
    const RISE: f64 = 0.2;

    impl StaticProblem for VonMises {
        type Snapshot = f64;
        fn dofs(&self) -> usize {
            1
        }
        fn evaluate(&mut self, lambda: f64) -> Result<Evaluation, ProblemError> {
            let (p, k) = truss(EA, SPAN, RISE, self.w);
            Ok(Evaluation {
                residual: vec![p - lambda * self.force],
                tangent: matrix(1, &[(0, 0, k)])?,
                load: vec![self.force],
            })
        }
        fn apply(&mut self, dx: &[f64]) {
            self.w += dx[0];
        }
        fn save(&self) -> f64 {
            self.w
        }
        fn restore(&mut self, s: &f64) {
            self.w = *s;
        }
        fn converged(&mut self, lambda: f64) {
            self.history.push((lambda, self.w));
        }
    }

    #[test]
    fn von_mises_truss_snap_through() {
        let p_max = truss_limit(EA, SPAN, RISE);
        // F = 2 P_max: limit loads at λ = ±1/2, stop exactly at λ = 1 on the inverted branch
        let mut p = VonMises {
            w: 0.0,
            force: 2.0 * p_max,
            history: Vec::new(),
        };
        let settings = ArcLength {
            initial: ArcSize::LoadIncrement(0.05),
            max_steps: 300,
            lambda_max: Some(1.0),
            refine_limit_points: true,
            ..ArcLength::default()
        };
        let path = settings.run(&mut p).expect("snap-through is followed");
        assert_eq!(path.stop, StopReason::TargetReached { landed: true });
        assert_eq!(path.lambdas().last().copied(), Some(1.0));
        for &(lambda, w) in &p.history {
            let (force, _) = truss(EA, SPAN, RISE, w);
            assert!((force - lambda * 2.0 * p_max).abs() < 2e-12, "λ = {lambda}");
        }
        let kinds: Vec<LimitKind> = path.limit_points.iter().map(|l| l.kind).collect();
        assert_eq!(kinds, [LimitKind::Maximum, LimitKind::Minimum]);
        assert!(relative(path.limit_points[0].lambda(), 0.5) < 1e-6);
        assert!(relative(path.limit_points[1].lambda(), -0.5) < 1e-6);
        // inverted, beyond the lower limit y = −y_c
        let l0 = (SPAN * SPAN + RISE * RISE).sqrt();
        let yc = ((SPAN * SPAN * l0).cbrt().powi(2) - SPAN * SPAN).sqrt();
        assert!(p.w > RISE + yc);
    }

    /// Von Mises truss (apex deflection `w`) loaded through a soft spring `k` (top deflection
    /// `v`): `P(w) = k (v − w) = λ F`. The load–`v` curve `v = w + P(w)/k` snaps back where
    /// `dP/dw < −k`.
    struct SnapBack {
        w: f64,
        v: f64,
        k: f64,
        force: f64,
        history: Vec<(f64, f64, f64)>,
    }

    const SB_RISE: f64 = 0.5;

    impl StaticProblem for SnapBack {
        type Snapshot = (f64, f64);
        fn dofs(&self) -> usize {
            2
        }
        fn evaluate(&mut self, lambda: f64) -> Result<Evaluation, ProblemError> {
            let (p, dp) = truss(EA, SPAN, SB_RISE, self.w);
            let spring = self.k * (self.v - self.w);
            let k = self.k;
            Ok(Evaluation {
                residual: vec![p - spring, spring - lambda * self.force],
                tangent: matrix(2, &[(0, 0, dp + k), (0, 1, -k), (1, 0, -k), (1, 1, k)])?,
                load: vec![0.0, self.force],
            })
        }
        fn apply(&mut self, dx: &[f64]) {
            self.w += dx[0];
            self.v += dx[1];
        }
        fn save(&self) -> (f64, f64) {
            (self.w, self.v)
        }
        fn restore(&mut self, s: &(f64, f64)) {
            (self.w, self.v) = *s;
        }
        fn converged(&mut self, lambda: f64) {
            self.history.push((lambda, self.w, self.v));
        }
    }

    #[test]
    fn snap_back_is_followed() {
        // cylindrical, and spherical with a weighted displacement norm
        snap_back_case(0.0, None);
        snap_back_case(0.2, Some(vec![4.0, 0.5]));
    }

    fn snap_back_case(psi: f64, weights: Option<Vec<f64>>) {
        let p_max = truss_limit(EA, SPAN, SB_RISE);
        let k = 0.1;
        // the snap-back condition: min dP/dw = −2 EA (1/a − 1/l₀) < −k
        let (_, dp_min) = truss(EA, SPAN, SB_RISE, SB_RISE);
        assert!(dp_min < -k);
        let mut p = SnapBack {
            w: 0.0,
            v: 0.0,
            k,
            force: p_max,
            history: Vec::new(),
        };
        let settings = ArcLength {
            initial: ArcSize::LoadIncrement(0.05),
            psi,
            weights,
            max_steps: 400,
            lambda_max: Some(1.5),
            refine_limit_points: true,
            ..ArcLength::default()
        };
        let path = settings.run(&mut p).expect("snap-back is followed");
        assert_eq!(path.stop, StopReason::TargetReached { landed: true });
        assert_eq!(path.lambdas().last().copied(), Some(1.5));
        for &(lambda, w, v) in &p.history {
            let (force, _) = truss(EA, SPAN, SB_RISE, w);
            assert!((force - lambda * p_max).abs() < 1e-11);
            assert!((k * (v - w) - lambda * p_max).abs() < 1e-11);
        }
        // the apex goes through monotonically while the loaded dof turns back, twice
        assert!(p.history.windows(2).all(|h| h[1].1 > h[0].1));
        let turns = p
            .history
            .windows(3)
            .filter(|h| (h[1].2 - h[0].2) * (h[2].2 - h[1].2) < 0.0)
            .count();
        assert_eq!(turns, 2);
        assert!(p.history.windows(2).any(|h| h[1].2 < h[0].2));
        // λ limit points of the truss, λ = ±1
        let limits: Vec<(LimitKind, f64)> = path
            .limit_points
            .iter()
            .map(|l| (l.kind, l.lambda()))
            .collect();
        assert_eq!(limits.len(), 2, "{:?}", path.limit_points);
        assert_eq!(limits[0].0, LimitKind::Maximum);
        assert_eq!(limits[1].0, LimitKind::Minimum);
        assert!(relative(limits[0].1, 1.0) < 1e-6, "{:?}", path.limit_points);
        assert!(
            relative(limits[1].1, -1.0) < 1e-6,
            "{:?}",
            path.limit_points
        );
    }

    /// State of [`Pendulum`]: the unit complex number `c + i s = e^{iθ}`, plus the unwrapped
    /// angle recorded at the last converged point (test bookkeeping only).
    #[derive(Clone, Debug)]
    struct PendulumState {
        c: f64,
        s: f64,
        angle: f64,
        last: (f64, f64),
    }

    /// Rigid pendulum of weight `W` (arm 1) rotated by `θ` from hanging, under a dead moment
    /// `λ M` and a dead horizontal tip force `λ H`: `r = W sin θ − λ (M + H cos θ)`. The angle
    /// is stored as `e^{iθ}`; increments compose, `e^{iθ} ← e^{iθ} e^{i dθ}`.
    struct Pendulum {
        state: PendulumState,
        weight: f64,
        moment: f64,
        horizontal: f64,
        applies: usize,
        history: Vec<(f64, PendulumState)>,
    }

    impl Pendulum {
        fn new(weight: f64, moment: f64, horizontal: f64) -> Self {
            Pendulum {
                state: PendulumState {
                    c: 1.0,
                    s: 0.0,
                    angle: 0.0,
                    last: (1.0, 0.0),
                },
                weight,
                moment,
                horizontal,
                applies: 0,
                history: Vec::new(),
            }
        }
    }

    impl StaticProblem for Pendulum {
        type Snapshot = PendulumState;
        fn dofs(&self) -> usize {
            1
        }
        fn evaluate(&mut self, lambda: f64) -> Result<Evaluation, ProblemError> {
            let PendulumState { c, s, .. } = self.state;
            if (c * c + s * s - 1.0).abs() > 1e-12 {
                return Err(ProblemError::new("state left the unit circle"));
            }
            let (w, m, h) = (self.weight, self.moment, self.horizontal);
            Ok(Evaluation {
                residual: vec![w * s - lambda * (m + h * c)],
                tangent: matrix(1, &[(0, 0, w * c + lambda * h * s)])?,
                load: vec![m + h * c],
            })
        }
        fn apply(&mut self, dx: &[f64]) {
            let (dc, ds) = (dx[0].cos(), dx[0].sin());
            let PendulumState { c, s, .. } = self.state;
            self.state.c = c * dc - s * ds;
            self.state.s = s * dc + c * ds;
            self.applies += 1;
        }
        fn save(&self) -> PendulumState {
            self.state.clone()
        }
        fn restore(&mut self, s: &PendulumState) {
            self.state = s.clone();
        }
        fn converged(&mut self, lambda: f64) {
            let st = &mut self.state;
            let (c0, s0) = st.last;
            st.angle += (st.s * c0 - st.c * s0).atan2(st.c * c0 + st.s * s0);
            st.last = (st.c, st.s);
            self.history.push((lambda, st.clone()));
        }
    }

    #[test]
    fn manifold_state_load_stepping() {
        // horizontal force (state-dependent f_ref): tan θ = λ H / W
        let (w, h) = (1.0, 5.0);
        let mut p = Pendulum::new(w, 0.0, h);
        let path = LoadStepping::new(4).run(&mut p).expect("converges");
        assert_eq!(path.lambdas(), [0.25, 0.5, 0.75, 1.0]);
        assert!(p.applies > 0);
        for (lambda, st) in &p.history {
            let exact = (lambda * h / w).atan();
            assert!((st.angle - exact).abs() < 1e-10, "λ = {lambda}");
            assert!((st.s.atan2(st.c) - exact).abs() < 1e-10);
        }
    }

    #[test]
    fn manifold_state_arc_length_winds_past_two_pi() {
        // dead moment: λ = (W/M) sin θ, limit points λ = ±W/M at θ = π/2, 3π/2, …
        let (w, m) = (2.0, 1.0);
        let mut p = Pendulum::new(w, m, 0.0);
        let settings = ArcLength {
            initial: ArcSize::LoadIncrement(0.1),
            max_steps: 60,
            refine_limit_points: true,
            ..ArcLength::default()
        };
        let path = settings.run(&mut p).expect("follows the full turn");
        for (lambda, st) in &p.history {
            assert!((w * st.s - lambda * m).abs() < 1e-10, "λ = {lambda}");
            assert!((st.c * st.c + st.s * st.s - 1.0).abs() < 1e-12);
        }
        let last_angle = p.history.last().map_or(0.0, |(_, st)| st.angle);
        assert!(last_angle > 2.0 * PI + FRAC_PI_2, "θ = {last_angle}");
        // every pass of θ = π/2 + kπ is a limit point, alternately λ = +2 and −2
        let expected = ((last_angle - FRAC_PI_2) / PI).floor() as usize + 1;
        assert_eq!(path.limit_points.len(), expected);
        for (i, limit) in path.limit_points.iter().enumerate() {
            let (kind, value) = if i % 2 == 0 {
                (LimitKind::Maximum, w / m)
            } else {
                (LimitKind::Minimum, -w / m)
            };
            assert_eq!(limit.kind, kind);
            assert!(relative(limit.lambda(), value) < 1e-6, "{limit:?}");
        }
    }

    /// `r = sinh x − λ F`: Newton from 0 overshoots to `x₁ = λF` where `sinh` explodes.
    struct Sinh {
        x: f64,
        force: f64,
    }

    impl StaticProblem for Sinh {
        type Snapshot = f64;
        fn dofs(&self) -> usize {
            1
        }
        fn evaluate(&mut self, lambda: f64) -> Result<Evaluation, ProblemError> {
            Ok(Evaluation {
                residual: vec![self.x.sinh() - lambda * self.force],
                tangent: matrix(1, &[(0, 0, self.x.cosh())])?,
                load: vec![self.force],
            })
        }
        fn apply(&mut self, dx: &[f64]) {
            self.x += dx[0];
        }
        fn save(&self) -> f64 {
            self.x
        }
        fn restore(&mut self, s: &f64) {
            self.x = *s;
        }
    }

    #[test]
    fn step_cutting_halves_then_grows_back() {
        let force = 5f64.sinh();
        let mut p = Sinh { x: 0.0, force };
        let settings = LoadStepping {
            newton: Newton {
                max_iterations: 15,
                ..Newton::default()
            },
            ..LoadStepping::new(1)
        };
        let path = settings.run(&mut p).expect("converges with cut steps");
        let first = &path.points[0];
        assert!(first.cuts >= 1);
        assert_eq!(first.lambda, 0.5f64.powi(first.cuts as i32));
        assert_eq!(first.step_size, first.lambda);
        assert!(path.points.len() > 1);
        assert!(path.lambdas().windows(2).all(|l| l[1] > l[0]));
        // the step grows back after easy steps
        let sizes: Vec<f64> = path.points.iter().map(|p| p.step_size).collect();
        assert!(
            sizes.iter().skip(1).any(|&s| s > first.step_size),
            "{sizes:?}"
        );
        assert_eq!(path.lambdas().last().copied(), Some(1.0));
        assert!((p.x - 5.0).abs() < 1e-12);
    }

    #[test]
    fn divergence_without_cuts_is_reported() {
        let mut p = Sinh {
            x: 0.0,
            force: 5f64.sinh(),
        };
        let settings = LoadStepping {
            min_step: 1.0,
            ..LoadStepping::new(1)
        };
        let err = settings.run(&mut p).expect_err("the full step diverges");
        assert_eq!(err.step, 1);
        assert_eq!(err.lambda_reached, 0.0);
        assert_eq!(err.lambda_attempted, 1.0);
        assert!(matches!(err.reason, Failure::ResidualBlowUp(_)), "{err}");
        assert!(err.path.is_empty());
        assert_eq!(p.x, 0.0);
    }

    /// Returns a residual of the wrong length.
    struct Broken;

    impl StaticProblem for Broken {
        type Snapshot = ();
        fn dofs(&self) -> usize {
            2
        }
        fn evaluate(&mut self, _lambda: f64) -> Result<Evaluation, ProblemError> {
            Ok(Evaluation {
                residual: vec![1.0],
                tangent: matrix(2, &[(0, 0, 1.0), (1, 1, 1.0)])?,
                load: vec![1.0, 0.0],
            })
        }
        fn apply(&mut self, _dx: &[f64]) {}
        fn save(&self) {}
        fn restore(&mut self, _s: &()) {}
    }

    #[test]
    fn dimension_errors_are_not_retried() {
        let err = LoadStepping::new(4)
            .run(&mut Broken)
            .expect_err("bad sizes");
        assert!(matches!(err.reason, Failure::Dimension(_)));
        assert_eq!(err.step_size, 0.25);
        let err = ArcLength::default()
            .run(&mut Broken)
            .expect_err("bad sizes");
        assert_eq!(err.step, 0);
        assert!(matches!(err.reason, Failure::Dimension(_)));
    }

    #[test]
    fn symbolic_factorization_is_reused_for_an_unchanged_pattern() {
        let mut solver = LinearSolver::new();
        for scale in [1.0, 2.0, -3.0] {
            let k = matrix(
                2,
                &[
                    (0, 0, 2.0 * scale),
                    (0, 1, 1.0),
                    (1, 0, -1.0),
                    (1, 1, scale),
                ],
            )
            .expect("valid matrix");
            let y = solver
                .factor(&k)
                .and_then(|lu| lu.solve(&[1.0, 0.0]))
                .expect("regular");
            let r0 = 2.0 * scale * y[0] + y[1] - 1.0;
            let r1 = -y[0] + scale * y[1];
            assert!(r0.abs() < 1e-14 && r1.abs() < 1e-14);
        }
        assert_eq!(solver.symbolic_factorizations(), 1);
        let diagonal = matrix(2, &[(0, 0, 1.0), (1, 1, 1.0)]).expect("valid matrix");
        assert!(solver.factor(&diagonal).is_ok());
        assert_eq!(solver.symbolic_factorizations(), 2);
        let singular = matrix(2, &[(0, 0, 1.0), (1, 1, 0.0)]).expect("valid matrix");
        let result = solver
            .factor(&singular)
            .and_then(|lu| lu.solve(&[1.0, 1.0]));
        assert!(matches!(result, Err(Failure::SingularTangent(_))));
    }

    #[test]
    fn hermite_extremum_is_exact_for_a_parabola() {
        // λ(s) = 1 − (s − 0.3)², on [0, 0.5]
        let lambda = |s: f64| 1.0 - (s - 0.3) * (s - 0.3);
        let rate = |s: f64| -2.0 * (s - 0.3);
        let est = hermite_extremum(lambda(0.0), rate(0.0), lambda(0.5), rate(0.5), 0.5);
        assert!((est - 1.0).abs() < 1e-14);
    }

    #[test]
    fn crisfield_root_continues_the_increment() {
        // 1 dof, cylindrical: Δx' = ±Δl, δλ = (Δx' − Δx − δx_r)/δx_t; +Δl continues Δx = 0.1
        let cylindrical = Metric {
            weights: None,
            psi2: 0.0,
        };
        let next = corrected_increment(&cylindrical, (&[0.1], 0.2), &[0.05], &[2.0], 0.1)
            .expect("real roots");
        assert!((next.dx[0] - 0.1).abs() < 1e-15);
        assert!((next.dlambda - (0.2 - 0.025)).abs() < 1e-15);
        // against a negative tangent the other root is the continuation
        let next = corrected_increment(&cylindrical, (&[0.1], 0.2), &[0.05], &[-2.0], 0.1)
            .expect("real roots");
        assert!((next.dx[0] - 0.1).abs() < 1e-15);
        assert!((next.dlambda - (0.2 + 0.025)).abs() < 1e-15);
        // spherical, 2 dofs: the result is on the sphere and agrees with the quadratic formula
        let w = [1.0, 4.0];
        let spherical = Metric {
            weights: Some(&w),
            psi2: 0.25,
        };
        let (total, dlambda) = ([0.3, -0.1], 0.4);
        let (dx_r, dx_t) = ([0.02, 0.01], [0.5, 0.2]);
        let dl = 0.45;
        let next = corrected_increment(&spherical, (&total, dlambda), &dx_r, &dx_t, dl)
            .expect("real roots");
        let g = w[0] * next.dx[0].powi(2) + w[1] * next.dx[1].powi(2) + 0.25 * next.dlambda.powi(2);
        assert!((g - dl * dl).abs() < 1e-15);
        let d = next.dlambda - dlambda;
        for i in 0..2 {
            assert!((next.dx[i] - (total[i] + dx_r[i] + d * dx_t[i])).abs() < 1e-15);
        }
        let complex = corrected_increment(
            &cylindrical,
            (&[0.0, 0.0], 0.0),
            &[1.0, 0.0],
            &[0.0, 1.0],
            0.5,
        );
        assert!(matches!(complex, Err(Failure::ComplexRoots(_))));
    }
}
