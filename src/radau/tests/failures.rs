//! Failures: retried smaller steps, persistent failures, invalid input and a changing
//! Jacobian pattern.

use super::systems::Oscillator;
use super::*;

/// `ẏ = −y` whose residual fails (error or NaN) when a stage state leaves a trust region of
/// relative radius `radius` around the last accepted state, or when a stage time exceeds
/// `t_wall`.
struct Fragile {
    radius: f64,
    t_wall: f64,
    nan: bool,
    y_acc: f64,
    failures: usize,
}

impl Fragile {
    fn new(radius: f64, t_wall: f64, nan: bool) -> Self {
        Self {
            radius,
            t_wall,
            nan,
            y_acc: 1.0,
            failures: 0,
        }
    }
}

impl ImplicitSystem for Fragile {
    fn dim(&self) -> usize {
        1
    }
    fn residual(
        &mut self,
        t: f64,
        y: &[f64],
        yd: &[f64],
        out: &mut [f64],
    ) -> Result<(), SystemError> {
        if (y[0] - self.y_acc).abs() > self.radius * self.y_acc.abs() || t > self.t_wall {
            self.failures += 1;
            if self.nan {
                out[0] = f64::NAN;
                return Ok(());
            }
            return Err(SystemError::new("outside the domain"));
        }
        out[0] = yd[0] + y[0];
        Ok(())
    }
    fn jacobians(
        &mut self,
        _t: f64,
        _y: &[f64],
        _yd: &[f64],
        jy: &mut SparseColMat<usize, f64>,
        jyd: &mut SparseColMat<usize, f64>,
    ) -> Result<(), SystemError> {
        *jy = dense(1, &[1.0]);
        *jyd = dense(1, &[1.0]);
        Ok(())
    }
    fn accept(&mut self, _t: f64, y: &mut [f64], _yd: &mut [f64]) {
        self.y_acc = y[0];
    }
}

#[test]
fn radau_failed_steps_are_retried_smaller() -> Res {
    for stages in [Stages::Two, Stages::Three] {
        for nan in [false, true] {
            // Fixed step 0.5: the stages would move y by ≈ h·y, outside the radius 0.1·y unless
            // h ≤ 1/16, so every step is covered by 8 halved sub-steps of 1/16 (after failures at
            // 1/2, 1/4, 1/8): y(2) = R(−1/16)³².
            let o = opts(stages, StepMode::Fixed { h: 0.5 }, 1e-10, 1e-10);
            let mut int = Integrator::new(Fragile::new(0.1, f64::INFINITY, nan), 0.0, &[1.0], o)?;
            int.advance_to(2.0)?;
            let c = int.counters();
            assert_eq!(int.t(), 2.0);
            assert_eq!(c.steps, 32, "{c:?}");
            assert!(c.newton_failures >= 12, "{c:?}");
            assert!(int.system().failures > 0);
            let rk = Tableau::new(stages)
                .stability(c64::new(-1.0 / 16.0, 0.0))
                .re
                .powi(32);
            assert!(
                close(int.y()[0], rk, 1e-13),
                "{stages:?} nan {nan}: {} vs {rk}",
                int.y()[0]
            );
            // Adaptive mode with a too large initial step.
            let o = Options {
                h_init: 1.0,
                ..opts(stages, StepMode::Adaptive, 1e-8, 1e-8)
            };
            let mut int = Integrator::new(Fragile::new(0.1, f64::INFINITY, nan), 0.0, &[1.0], o)?;
            int.advance_to(2.0)?;
            assert!(int.counters().newton_failures > 0);
            let exact = (-2.0f64).exp();
            // (2 stages: the calibrated tolerance bounds the local error; the global error
            // after ~200 steps is a few times rtol.)
            assert!(
                close(int.y()[0], exact, 1e-7),
                "{stages:?} nan {nan}: {} vs {exact}",
                int.y()[0]
            );
        }
    }
    Ok(())
}

#[test]
fn radau_persistent_failure_is_reported() -> Res {
    for stages in [Stages::Two, Stages::Three] {
        for mode in [StepMode::Adaptive, StepMode::Fixed { h: 0.1 }] {
            let o = Options {
                h_min: 1e-8,
                ..opts(stages, mode, 1e-8, 1e-8)
            };
            let mut int = Integrator::new(Fragile::new(f64::INFINITY, 1.0, false), 0.0, &[1.0], o)?;
            let result = int.advance_to(2.0);
            let Err(Error::StepFailed { t, h, .. }) = result else {
                panic!("{stages:?} {mode:?}: expected a step failure, got {result:?}");
            };
            // adaptive: below h_min; fixed: after at most 12 halvings of the nominal step
            let bound = match mode {
                StepMode::Adaptive => 1e-8,
                StepMode::Fixed { h } => h / 4096.0,
            };
            assert!(h < bound, "{stages:?} {mode:?}: h = {h}");
            // The state is the last accepted point: consistent and on the solution.
            assert_eq!(t, int.t());
            assert!(
                int.t() <= 1.0 && int.t() > 0.99,
                "{stages:?} {mode:?}: t = {}",
                int.t()
            );
            assert!(close(int.y()[0], (-int.t()).exp(), 1e-5));
            assert!(close(int.ydot()[0], -int.y()[0], 1e-9));
            // A failing step() leaves the state untouched, bit for bit.
            let before: Vec<u64> = int
                .y()
                .iter()
                .chain(int.ydot())
                .map(|v| v.to_bits())
                .collect();
            assert!(matches!(int.step(0.5), Err(Error::StepFailed { .. })));
            let after: Vec<u64> = int
                .y()
                .iter()
                .chain(int.ydot())
                .map(|v| v.to_bits())
                .collect();
            assert_eq!((t, before), (int.t(), after));
        }
    }
    Ok(())
}

#[test]
fn radau_rejects_invalid_input() {
    let bad = Options {
        rtol: 0.0,
        ..Options::default()
    };
    assert!(matches!(
        Integrator::new(Oscillator { m: 1.0, k: 1.0 }, 0.0, &[1.0, 0.0], bad),
        Err(Error::Invalid(_))
    ));
    assert!(matches!(
        Integrator::new(
            Oscillator { m: 1.0, k: 1.0 },
            0.0,
            &[1.0],
            Options::default()
        ),
        Err(Error::Invalid(_))
    ));
    if let Ok(mut int) = Integrator::new(
        Oscillator { m: 1.0, k: 1.0 },
        1.0,
        &[1.0, 0.0],
        Options::default(),
    ) {
        assert!(int.advance_to(0.5).is_err());
        assert!(int.step(-1.0).is_err());
    }
}

/// The oscillator with a Jacobian pattern that changes at every evaluation (dense, then with
/// the structural zeros dropped): a new symbolic analysis each time, same results.
struct ChangingPattern {
    inner: Oscillator,
    calls: usize,
}

impl ImplicitSystem for ChangingPattern {
    fn dim(&self) -> usize {
        2
    }
    fn residual(
        &mut self,
        t: f64,
        y: &[f64],
        yd: &[f64],
        out: &mut [f64],
    ) -> Result<(), SystemError> {
        self.inner.residual(t, y, yd, out)
    }
    fn jacobians(
        &mut self,
        t: f64,
        y: &[f64],
        yd: &[f64],
        jy: &mut SparseColMat<usize, f64>,
        jyd: &mut SparseColMat<usize, f64>,
    ) -> Result<(), SystemError> {
        self.inner.jacobians(t, y, yd, jy, jyd)?;
        self.calls += 1;
        if self.calls.is_multiple_of(2) {
            let (k, m) = (self.inner.k, self.inner.m);
            let sym = |rows: Vec<usize>, ptr: Vec<usize>| {
                SymbolicSparseColMat::new_checked(2, 2, ptr, None, rows)
            };
            *jy = SparseColMat::new(sym(vec![1, 0], vec![0, 1, 2]), vec![k, -1.0]);
            *jyd = SparseColMat::new(sym(vec![0, 1], vec![0, 1, 2]), vec![1.0, m]);
        }
        Ok(())
    }
}

#[test]
fn radau_jacobian_pattern_change() -> Res {
    let o = Options {
        jacobian_reuse_theta: 0.0,
        ..opts(Stages::Three, StepMode::Fixed { h: 0.05 }, 1e-10, 1e-10)
    };
    let mut a = Integrator::new(Oscillator { m: 2.0, k: 8.0 }, 0.0, &[1.0, 0.0], o.clone())?;
    let sys = ChangingPattern {
        inner: Oscillator { m: 2.0, k: 8.0 },
        calls: 0,
    };
    let mut b = Integrator::new(sys, 0.0, &[1.0, 0.0], o)?;
    a.invalidate_jacobian();
    b.invalidate_jacobian();
    for k in 1..=4 {
        a.step(0.05)?;
        b.invalidate_jacobian();
        b.step(0.05)?;
        assert!(
            close(a.y()[0], b.y()[0], 1e-13) && close(a.y()[1], b.y()[1], 1e-13),
            "step {k}"
        );
    }
    assert!(b.counters().symbolic >= 4, "{:?}", b.counters());
    Ok(())
}
