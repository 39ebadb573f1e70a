//! Load-controlled path following ([`LoadStepping`]).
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

use super::linear::LinearSolver;
use super::newton::{evaluate_checked, Newton};
use super::{
    positive_finite, Evaluation, Failure, Method, NewtonFailure, NewtonSolution, PathPoint,
    StaticProblem, StaticsError,
};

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
#[cfg(test)]
mod tests {
    use super::*;
    use crate::statics::test_problems::*;
    use crate::statics::ArcLength;
    use crate::statics::*;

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
}
