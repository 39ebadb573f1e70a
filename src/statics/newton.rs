//! Newton iterations at fixed `λ` ([`Newton`]).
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

use super::linear::LinearSolver;
use super::{
    all_finite, axpy, norm, Evaluation, Failure, NewtonFailure, NewtonSolution, StaticProblem,
};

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
pub(super) struct DivergenceMonitor {
    reference: Option<f64>,
    previous: f64,
    growing: usize,
}

impl DivergenceMonitor {
    pub(super) fn new() -> Self {
        DivergenceMonitor {
            reference: None,
            previous: f64::INFINITY,
            growing: 0,
        }
    }

    pub(super) fn check(&mut self, residual_norm: f64, newton: &Newton) -> Result<(), Failure> {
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
pub(super) fn evaluate_checked<P: StaticProblem>(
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
    pub(super) fn iterate<P: StaticProblem>(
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
