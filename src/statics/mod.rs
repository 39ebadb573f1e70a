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
//! # Files
//!
//! * `newton.rs`: Newton iterations at fixed `λ` ([`Newton`]) and their convergence tests;
//! * `load_stepping.rs`: the load-controlled driver with step cutting ([`LoadStepping`]);
//! * `arc_length.rs`: Crisfield's arc-length driver ([`ArcLength`]);
//! * `limit.rs`: limit points of `λ` along an arc-length path, estimated and refined
//!   ([`LimitPoint`]);
//! * `linear.rs`: sparse LU solves of the tangent ([`LinearSolver`]).
//!
//! After a failure, both drivers restore the problem to its last converged point before
//! returning the error.

mod arc_length;
mod limit;
mod linear;
mod load_stepping;
mod newton;
#[cfg(test)]
mod test_problems;

pub use arc_length::{ArcLength, ArcLengthPath, ArcSize, StopReason};
pub use limit::{LimitKind, LimitPoint, RefinedLimit};
pub use linear::{Factorization, LinearSolver};
pub use load_stepping::{LoadPath, LoadStepping};
pub use newton::Newton;

use faer::sparse::SparseColMat;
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
