//! Limit points of `λ` along an arc-length path ([`LimitPoint`]).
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

use super::arc_length::{orientation, Anchor, ArcLength, Metric};
use super::linear::LinearSolver;
use super::{Failure, NewtonFailure, StaticProblem};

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

impl ArcLength {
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
    pub(super) fn limit_point<P: StaticProblem>(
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::statics::test_problems::*;
    use crate::statics::ArcSize;
    use crate::statics::*;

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

    #[test]
    fn hermite_extremum_is_exact_for_a_parabola() {
        // λ(s) = 1 − (s − 0.3)², on [0, 0.5]
        let lambda = |s: f64| 1.0 - (s - 0.3) * (s - 0.3);
        let rate = |s: f64| -2.0 * (s - 0.3);
        let est = hermite_extremum(lambda(0.0), rate(0.0), lambda(0.5), rate(0.5), 0.5);
        assert!((est - 1.0).abs() < 1e-14);
    }
}
