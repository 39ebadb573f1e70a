//! Error estimate and step-size control of the adaptive mode (module documentation of
//! [`crate::radau`], "Error estimate and step-size control").

use super::newton::{combine, solve_in_basis, sp_mul2, wrms};
use super::*;

impl<S: ImplicitSystem> Integrator<S> {
    /// Error-controlled steps up to `t_end`.
    pub(super) fn adaptive_to(
        &mut self,
        t_end: f64,
        observe: &mut Observer<'_, S>,
    ) -> Result<ControlFlow<()>, Error> {
        if self.hist.h <= 0.0 {
            self.hist.h = self.initial_step(t_end - self.t);
        }
        let mut attempts = 0usize;
        while self.t < t_end {
            attempts += 1;
            self.within_step_limit(attempts as f64)?;
            let h_plan = self.hist.h.min(self.opts.h_max);
            let (h, t_to) = self.distribute(h_plan, t_end);
            let outcome = match self.newton(h) {
                Ok(conv) => self.error_test(h, t_to, &conv),
                Err(Failure::Hard(e)) => return Err(e),
                Err(Failure::Soft { factor, reason }) => {
                    self.counters.newton_failures += 1;
                    self.hist.last_rejected = true;
                    if !self.hist.jac_current {
                        self.hist.need_jac = true;
                    }
                    self.hist.h = h * factor;
                    Err(reason)
                }
            };
            match outcome {
                Ok(()) => {
                    if observe(&mut self.system, self.t, &self.y, &self.ydot).is_break() {
                        return Ok(ControlFlow::Break(()));
                    }
                    // A step shortened to fit the interval says nothing against the plan.
                    if h < h_plan && self.hist.h >= h {
                        self.hist.h = self.hist.h.max(h_plan);
                    }
                }
                Err(reason) => {
                    if self.hist.h < self.opts.h_min {
                        return Err(Error::StepFailed {
                            t: self.t,
                            h: self.hist.h,
                            reason,
                        });
                    }
                }
            }
        }
        Ok(ControlFlow::Continue(()))
    }

    /// Step size and end point of the next step towards `t_end`: the remaining interval is
    /// split into `m = ⌈remaining/h_plan − 10⁻⁴⌉` equal steps (a step may be stretched by at
    /// most 10⁻⁴ of itself in total, as RADAU5 stretches its last step; equal steps keep the
    /// factorisations valid across the interval, where a clipped last step would cost two
    /// refactorisations per interval). With `h_plan` equal to the previous step, `m` drops by
    /// one and `h` is unchanged.
    pub(super) fn distribute(&self, h_plan: f64, t_end: f64) -> (f64, f64) {
        let remaining = t_end - self.t;
        let m = (remaining / h_plan - 1e-4).ceil();
        if m <= 1.0 {
            (remaining, t_end)
        } else {
            let h = remaining / m;
            (h, self.t + h)
        }
    }

    /// Automatic initial step `0.01 ‖y₀‖/‖ẏ₀‖` (weighted RMS norms), `10⁻⁶` if either is tiny.
    pub(super) fn initial_step(&self, span: f64) -> f64 {
        if self.opts.h_init > 0.0 {
            return self.opts.h_init.min(span);
        }
        let w: Vec<f64> = self
            .y
            .iter()
            .map(|y| self.atol + self.rtol * y.abs())
            .collect();
        let d0 = wrms(&self.y, &w);
        let d1 = wrms(&self.ydot, &w);
        let h = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h.min(span).min(self.opts.h_max).max(self.opts.h_min)
    }

    /// Error test of a converged step; accepts it or prepares the retry. `Err` = rejected.
    pub(super) fn error_test(&mut self, h: f64, t_to: f64, conv: &Converged) -> Result<(), String> {
        let err = match self.estimate(h) {
            Ok(e) => e.max(1e-10),
            Err(reason) => {
                self.hist.last_rejected = true;
                self.hist.h = 0.5 * h;
                return Err(reason);
            }
        };
        let o = &self.opts;
        let p = self.tab.est_power;
        let kmax = o.max_newton_iter as f64;
        let fac = o
            .safety
            .min(o.safety * (2.0 * kmax + 1.0) / (2.0 * kmax + conv.iterations as f64));
        let (qmin, qmax) = (1.0 / o.max_factor, 1.0 / o.min_factor);
        let mut quot = (err.powf(1.0 / p) / fac).clamp(qmin, qmax);
        if err < 1.0 {
            if o.predictive && self.hist.have_acc {
                let gus = (self.hist.h_acc / h) * (err * err / self.hist.err_acc).powf(1.0 / p)
                    / o.safety;
                quot = quot.max(gus.clamp(qmin, qmax));
            }
            let mut h_new = h / quot;
            self.hist.h_acc = h;
            self.hist.err_acc = err.max(1e-2);
            self.hist.have_acc = true;
            if self.hist.last_rejected {
                h_new = h_new.min(h);
            }
            self.accept_step(h, t_to, conv);
            let ratio = h_new / h;
            let (lo, hi) = self.opts.keep_step_band;
            if !self.hist.need_jac && ratio >= lo && ratio <= hi {
                h_new = h;
            }
            self.hist.h = h_new.min(self.opts.h_max);
            Ok(())
        } else {
            self.counters.rejected += 1;
            self.hist.h = if self.hist.first { 0.1 * h } else { h / quot };
            self.hist.last_rejected = true;
            if !self.hist.jac_current {
                self.hist.need_jac = true;
            }
            Err(format!("error estimate {err:.3e} ≥ 1"))
        }
    }

    /// Filtered error estimate (module documentation) of the converged step in `work`.
    pub(super) fn estimate(&mut self, h: f64) -> Result<f64, String> {
        let (n, s) = (self.n, self.tab.s);
        let slot = if self.tab.gamma.is_some() {
            RealSlot::Newton
        } else {
            RealSlot::Estimator
        };
        let last = (s - 1) * n;
        let w = &mut self.work;
        // e1 = Σⱼ dⱼ Zⱼ / h, e2 = M e1 (kept), e3 = M ẏ₀ + e2.
        let d = [self.tab.est_d, [0.0; 3], [0.0; 3]];
        combine(&mut w.e1, &d, &w.z, n, 1.0 / h);
        sp_mul2(&self.jyd, (&w.e1, &self.ydot), (&mut w.e2, &mut w.e3));
        for (a, b) in w.e3.iter_mut().zip(&w.e2) {
            *a += b;
        }
        let lin = self.lin.as_mut().ok_or("no matrices")?;
        // the filter solve in the last stage's basis, as the Newton solves
        let basis = w.rotated[s - 1].then_some(s - 1);
        self.counters.linear_solves += 1;
        solve_in_basis(lin, &self.system, basis, slot, &mut w.e3)?;
        // weights from the larger magnitude at y₀ (e1) and at y₁ = y₀ + Z_s (into scale)
        self.system.magnitudes(&self.y, &mut w.e1);
        for (k, y1) in w.ys.iter_mut().enumerate() {
            *y1 = self.y[k] + w.z[last + k];
        }
        self.system.magnitudes(&w.ys, &mut w.scale);
        for (sc, m0) in w.scale.iter_mut().zip(&w.e1) {
            *sc = self.atol + self.rtol * sc.max(*m0);
        }
        if let Some(k) = self.opts.rates_from {
            for sc in &mut w.scale[k.min(n)..] {
                *sc /= h;
            }
        }
        let mut err = wrms(&w.e3, &w.scale);
        if err >= 1.0 && (self.hist.first || self.hist.last_rejected) {
            // Second estimate with f(t₀, y₀ + err) = −g(t₀, y₀ + err, 0).
            for k in 0..n {
                w.ys[k] = self.y[k] + w.e3[k];
            }
            w.e1.fill(0.0);
            self.counters.residuals += 1;
            if self
                .system
                .residual(self.t, &w.ys, &w.e1, &mut w.e3)
                .is_ok()
            {
                for (a, b) in w.e3.iter_mut().zip(&w.e2) {
                    *a = b - *a;
                }
                self.counters.linear_solves += 1;
                solve_in_basis(lin, &self.system, basis, slot, &mut w.e3)?;
                let second = wrms(&w.e3, &w.scale);
                if second.is_finite() {
                    err = second;
                }
            }
        }
        if err.is_finite() {
            Ok(err)
        } else {
            Err("non-finite error estimate".into())
        }
    }
}
