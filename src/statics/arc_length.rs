//! Arc-length path following ([`ArcLength`], Crisfield's spherical/cylindrical method).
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

use super::limit::LimitPoint;
use super::linear::LinearSolver;
use super::newton::{evaluate_checked, DivergenceMonitor, Newton};
use super::{
    axpy, norm, positive_finite, Failure, Method, NewtonFailure, PathPoint, StaticProblem,
    StaticsError,
};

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
pub(super) struct Metric<'a> {
    pub(super) weights: Option<&'a [f64]>,
    pub(super) psi2: f64,
}

impl Metric<'_> {
    pub(super) fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        match self.weights {
            Some(w) => a.iter().zip(b).zip(w).map(|((x, y), w)| w * x * y).sum(),
            None => a.iter().zip(b).map(|(x, y)| x * y).sum(),
        }
    }

    /// `√(tᵀWt + ψ²)`: length of the path tangent `(t, 1)` per unit of `λ`.
    pub(super) fn tangent_length(&self, t: &[f64]) -> f64 {
        (self.dot(t, t) + self.psi2).sqrt()
    }
}

/// A converged point from which steps start.
pub(super) struct Anchor<S> {
    pub(super) snapshot: S,
    pub(super) lambda: f64,
    /// `t = K⁻¹ f_ref`.
    pub(super) tangent: Vec<f64>,
    /// Orientation `σ = ±1` of the path tangent `σ (t, 1)`.
    pub(super) sign: f64,
}

impl<S> Anchor<S> {
    /// `dλ/ds = σ / √(tᵀWt + ψ²)`.
    pub(super) fn rate(&self, metric: &Metric) -> f64 {
        self.sign / metric.tangent_length(&self.tangent)
    }
}

/// A converged increment from an anchor.
pub(super) struct Increment {
    pub(super) dx: Vec<f64>,
    pub(super) dlambda: f64,
}

/// A converged arc-length step.
pub(super) struct StepOutcome {
    pub(super) increment: Increment,
    pub(super) lambda: f64,
    pub(super) iterations: usize,
    pub(super) residual_norm: f64,
}

/// Orientation `σ` of the tangent `t` continuing the increment: sign of
/// `Δxᵀ W t + ψ² Δλ` (of `Δλ` if that vanishes).
pub(super) fn orientation(metric: &Metric, t: &[f64], inc: &Increment) -> f64 {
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
    pub(super) fn tangent<P: StaticProblem>(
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
    pub(super) fn step<P: StaticProblem>(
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
    use crate::statics::test_problems::*;
    use crate::statics::*;
    use std::f64::consts::{FRAC_PI_2, PI};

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
