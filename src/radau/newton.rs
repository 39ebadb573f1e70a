//! The stepping core: the simplified Newton iteration of the stage equations in the
//! decoupled form, the Jacobians and the factorisations of the Newton matrices (module
//! documentation of [`crate::radau`], "Stage equations", "Simplified Newton and its
//! decoupling").

use super::*;

impl<S: ImplicitSystem> Integrator<S> {
    // ----------------------------------------------------------------------------------------
    // Newton
    // ----------------------------------------------------------------------------------------

    /// Solve the stage equations for a step of size `h` from the current state into
    /// `work.z` (increments) and `work.k` (derivatives). Does not modify the accepted state.
    /// Its vector loops are compiled for AVX2 where the processor has it (element-wise
    /// operations and sums in the same order: the results of the baseline code bit for bit).
    pub(super) fn newton(&mut self, h: f64) -> Result<Converged, Failure> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor supports AVX2 (checked on the line above).
            #[allow(unsafe_code)]
            return unsafe { self.newton_avx2(h) };
        }
        self.newton_body(h)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn newton_avx2(&mut self, h: f64) -> Result<Converged, Failure> {
        self.newton_body(h)
    }

    #[inline(always)]
    fn newton_body(&mut self, h: f64) -> Result<Converged, Failure> {
        if self.hist.need_jac {
            self.evaluate_jacobian()?;
        }
        // Reuse the factorisations for step sizes equal up to roundoff (e.g. `span/count`).
        let hf = self.hist.h_factor;
        let h_mat = if hf > 0.0 && (h - hf).abs() <= FACTOR_REUSE_REL * h {
            hf
        } else {
            h
        };
        if !self.factors_valid || h_mat != hf {
            self.factor(h_mat)?;
        }
        self.starting_values(h);
        self.system.magnitudes(&self.y, &mut self.work.e1);
        for (w, m) in self.work.scale.iter_mut().zip(&self.work.e1) {
            *w = self.atol + self.rtol * m;
        }
        // With error control over the whole state the estimate weighs the velocities by
        // their own tolerance: Newton must resolve them to it (velocity_weights).
        let whole_state_error =
            self.opts.mode == StepMode::Adaptive && self.opts.rates_from.is_none();
        if !whole_state_error && self.lin.as_ref().is_some_and(|l| l.second_order()) {
            velocity_weights(&mut self.work.scale, h);
        }
        let kmax = self.opts.max_newton_iter;
        let mut eta = self.hist.eta.max(f64::EPSILON).powf(0.8);
        let mut theta = self.hist.theta;
        let mut prev_norm = 0.0;
        let mut refreshed = false;
        let (mut it, mut total) = (0, 0);
        while it < kmax {
            it += 1;
            total += 1;
            self.stage_derivatives(h);
            self.stage_residuals(h)?;
            self.newton_increment()?;
            self.counters.newton_iterations += 1;
            let norm = wrms(&self.work.dz, &self.work.scale);
            if !norm.is_finite() {
                return Err(soft(0.5, "non-finite Newton increment"));
            }
            let mut slow = None;
            if it > 1 {
                theta = if prev_norm > 0.0 {
                    norm / prev_norm
                } else {
                    0.0
                };
                if theta >= 0.99 {
                    slow = Some(soft(0.5, format!("Newton diverges (θ = {theta:.3})")));
                } else {
                    eta = theta / (1.0 - theta);
                    let predicted = eta * norm * theta.powi((kmax - 1 - it) as i32) / self.kappa;
                    if it < kmax && predicted >= 1.0 {
                        let q = predicted.clamp(1e-4, 20.0);
                        let factor =
                            (0.8 * q.powf(-1.0 / (4.0 + (kmax - 1 - it) as f64))).clamp(0.1, 0.9);
                        slow = Some(soft(
                            factor,
                            format!("Newton converges too slowly (θ = {theta:.3})"),
                        ));
                    }
                }
            }
            if let Some(failure) = slow {
                if refreshed || !self.opts.refresh_in_step {
                    return Err(failure);
                }
                // Keep a contracting increment; then linearise again where the iterate is.
                if theta < 1.0 {
                    for (z, d) in self.work.z.iter_mut().zip(&self.work.dz) {
                        *z += d;
                    }
                }
                self.refresh_at_iterate(h)?;
                refreshed = true;
                (it, prev_norm) = (0, 0.0);
                eta = eta.max(f64::EPSILON).powf(0.8);
                continue;
            }
            for (z, d) in self.work.z.iter_mut().zip(&self.work.dz) {
                *z += d;
            }
            if eta * norm <= self.kappa {
                self.stage_derivatives(h);
                return Ok(Converged {
                    iterations: total,
                    eta,
                    theta,
                });
            }
            prev_norm = norm;
        }
        Err(soft(
            0.5,
            format!("no Newton convergence in {total} iterations"),
        ))
    }

    /// Re-evaluate `J`, `M` at the current Newton iterate of the last stage,
    /// `(t₀ + h, y₀ + Z_s, K_s)` (`c_s = 1`), and refactor: the simplified Newton iteration
    /// may use any fixed matrix close to the stage equations' derivative, and the end of the
    /// step is where a step that moves the linearisation point far (large rotations of a
    /// beam turn the directions of its stiff axial and shear terms) converges from, and
    /// where the next step starts.
    pub(super) fn refresh_at_iterate(&mut self, h: f64) -> Result<(), Failure> {
        let n = self.n;
        let last = (self.tab.s - 1) * n;
        self.stage_derivatives(h);
        for k in 0..n {
            self.work.ys[k] = self.y[k] + self.work.z[last + k];
        }
        self.linearise(Some(h))
            .map_err(|e| soft(0.5, format!("Jacobian at the Newton iterate: {e}")))?;
        self.update_pattern()?;
        self.factor(h)
    }

    /// Newton starting values in `work.z`.
    #[inline]
    pub(super) fn starting_values(&mut self, h: f64) {
        let n = self.n;
        if self.opts.extrapolate && self.hist.h_prev > 0.0 {
            let w = self.tab.extrapolation_weights(h / self.hist.h_prev);
            combine(&mut self.work.z, &w, &self.z_prev, n, 1.0);
            let end = &self.z_prev[(self.tab.s - 1) * n..];
            self.system.rechart(end, &mut self.work.z);
        } else {
            for (zi, ci) in self.work.z.chunks_exact_mut(n).zip(self.tab.c) {
                for (z, yd) in zi.iter_mut().zip(&self.ydot) {
                    *z = ci * h * yd;
                }
            }
        }
    }

    /// `K = (A⁻¹ ⊗ I) Z / h` into `work.k`.
    #[inline]
    pub(super) fn stage_derivatives(&mut self, h: f64) {
        combine(
            &mut self.work.k,
            &self.tab.a_inv,
            &self.work.z,
            self.n,
            1.0 / h,
        );
    }

    /// `Gᵢ = g(t₀ + cᵢ h, y₀ + Zᵢ, Kᵢ)` into `work.g`.
    #[inline]
    pub(super) fn stage_residuals(&mut self, h: f64) -> Result<(), Failure> {
        let n = self.n;
        for i in 0..self.tab.s {
            for k in 0..n {
                self.work.ys[k] = self.y[k] + self.work.z[i * n + k];
            }
            let range = i * n..(i + 1) * n;
            self.counters.residuals += 1;
            let clock = Instant::now();
            let r = self.system.residual(
                self.t + self.tab.c[i] * h,
                &self.work.ys,
                &self.work.k[range.clone()],
                &mut self.work.g[range.clone()],
            );
            self.counters.time.residual += since(clock);
            r.map_err(|e| soft(0.5, format!("residual: {e}")))?;
            self.work.rotated[i] = self.system.stage_basis(i);
            if self.work.g[range].iter().any(|v| !v.is_finite()) {
                return Err(soft(0.5, "non-finite residual"));
            }
        }
        Ok(())
    }

    /// `ΔZ = −(T ⊗ I)(I ⊗ J + Λ/h ⊗ M)⁻¹ (T⁻¹ ⊗ I) G` into `work.dz`.
    #[inline]
    pub(super) fn newton_increment(&mut self) -> Result<(), Failure> {
        let n = self.n;
        let w = &mut self.work;
        // G_i ← P_iᵀ G_i (stage bases), then R = −(T⁻¹ ⊗ I) G into dz.
        for (i, gi) in w.g.chunks_exact_mut(n).enumerate() {
            if w.rotated[i] {
                self.system.apply_stage_basis(i, gi, true);
            }
        }
        combine(&mut w.dz, &self.tab.t_inv, &w.g, n, -1.0);
        let lin = self
            .lin
            .as_mut()
            .ok_or_else(|| Failure::Hard(Error::Linear("no matrices".into())))?;
        let fc = self.tab.first_complex;
        let clock = Instant::now();
        if self.tab.gamma.is_some() {
            self.counters.linear_solves += 1;
            lin.solve_real(RealSlot::Newton, &mut w.dz[..n], self.system.helper())
                .map_err(hard)?;
        }
        let (re, im) = w.dz[fc * n..(fc + 2) * n].split_at_mut(n);
        self.counters.linear_solves += 1;
        lin.solve_complex(re, im, self.system.helper())
            .map_err(hard)?;
        self.counters.time.solve += since(clock);
        // ΔZ = (T ⊗ I) ΔW, using g as scratch; ΔZ_i ← P_i ΔZ_i.
        w.g.copy_from_slice(&w.dz);
        combine(&mut w.dz, &self.tab.t, &w.g, n, 1.0);
        for (i, zi) in w.dz.chunks_exact_mut(n).enumerate() {
            if w.rotated[i] {
                self.system.apply_stage_basis(i, zi, false);
            }
        }
        Ok(())
    }

    // ----------------------------------------------------------------------------------------
    // Jacobian and factorisations
    // ----------------------------------------------------------------------------------------

    /// Evaluate `J`, `M` at the current point.
    pub(super) fn evaluate_jacobian(&mut self) -> Result<(), Failure> {
        self.linearise(None)
            .map_err(|e| Failure::Hard(Error::System(e)))?;
        self.update_pattern()
    }

    /// Evaluate `J`, `M` at the current point (`None`) or at the last stage's Newton iterate
    /// `(t₀ + h, y₀ + Z_s, K_s)` (`Some(h)`, with `work.ys` and `work.k` up to date), and tell
    /// the system it is the linearisation point of the Newton matrices.
    pub(super) fn linearise(&mut self, iterate: Option<f64>) -> Result<(), SystemError> {
        let n = self.n;
        let last = (self.tab.s - 1) * n;
        self.counters.jacobians += 1;
        self.shared_jacobian = OnceCell::new();
        self.factors_valid = false;
        let (t, y, ydot) = match iterate {
            None => (self.t, &self.y[..], &self.ydot[..]),
            Some(h) => (self.t + h, &self.work.ys[..], &self.work.k[last..last + n]),
        };
        let mut chart = Vec::new();
        self.system.save_chart(&mut chart);
        self.linearisation = Some(Arc::new(Linearisation {
            t,
            y: y.to_vec(),
            ydot: ydot.to_vec(),
            chart,
        }));
        let clock = Instant::now();
        let r = self
            .system
            .jacobians(t, y, ydot, &mut self.jy, &mut self.jyd);
        self.system.keep_linearisation();
        self.counters.time.jacobian += since(clock);
        r?;
        self.hist.need_jac = false;
        self.hist.jac_current = true;
        Ok(())
    }

    /// Check the Jacobian dimensions and (re)build the union pattern if it changed.
    pub(super) fn update_pattern(&mut self) -> Result<(), Failure> {
        let n = self.n;
        for m in [&self.jy, &self.jyd] {
            if m.nrows() != n || m.ncols() != n {
                return Err(Failure::Hard(Error::Invalid(format!(
                    "Jacobian is {}×{}, expected {n}×{n}",
                    m.nrows(),
                    m.ncols()
                ))));
            }
        }
        if !self
            .lin
            .as_ref()
            .is_some_and(|l| l.matches(&self.jy, &self.jyd))
        {
            self.lin = None;
            self.counters.symbolic += 1;
            self.lin = Some(
                NewtonMatrices::new(&self.jy, &self.jyd)
                    .map_err(|e| Failure::Hard(Error::Linear(e.0)))?,
            );
        }
        Ok(())
    }

    /// Factorise the Newton matrices (and the `s = 2` estimator filter) for step `h`.
    pub(super) fn factor(&mut self, h: f64) -> Result<(), Failure> {
        let clock = Instant::now();
        let r = self.factor_matrices(h);
        self.counters.time.factor += since(clock);
        r
    }

    /// [`factor`](Self::factor) without the clock.
    pub(super) fn factor_matrices(&mut self, h: f64) -> Result<(), Failure> {
        self.factors_valid = false;
        let lin = self
            .lin
            .as_mut()
            .ok_or_else(|| Failure::Hard(Error::Linear("no matrices".into())))?;
        let tab = &self.tab;
        if let Some(g) = tab.gamma {
            self.counters.lu_real += 1;
            lin.factor_real(
                RealSlot::Newton,
                g / h,
                1.0,
                &self.jy,
                &self.jyd,
                self.system.helper(),
            )
            .map_err(lu_failure)?;
        } else if self.opts.mode == StepMode::Adaptive {
            self.counters.lu_real += 1;
            lin.factor_real(
                RealSlot::Estimator,
                tab.est_lambda / h,
                1.0,
                &self.jy,
                &self.jyd,
                self.system.helper(),
            )
            .map_err(lu_failure)?;
        }
        self.counters.lu_complex += 1;
        lin.factor_complex(
            c64::new(tab.alpha / h, tab.beta / h),
            &self.jy,
            &self.jyd,
            self.system.helper(),
        )
        .map_err(lu_failure)?;
        self.hist.h_factor = h;
        self.factors_valid = true;
        Ok(())
    }

    /// Solve `g(t, y, ẏ) = 0` for `ẏ` by Newton with `M = ∂g/∂ẏ` (exact in one iteration for
    /// `g` affine in `ẏ`; a second one refines roundoff).
    pub(super) fn consistent_ydot(&mut self) -> Result<(), Error> {
        let n = self.n;
        self.ydot.fill(0.0);
        self.counters.jacobians += 1;
        self.shared_jacobian = OnceCell::new();
        self.linearisation = None;
        self.system
            .mass_matrix(self.t, &self.y, &self.ydot, &mut self.jyd)?;
        let mass_error = |e: LinearError| Error::Linear(format!("mass matrix: {}", e.0));
        if self.jyd.nrows() != n || self.jyd.ncols() != n {
            return Err(mass_error(LinearError(format!(
                "{}×{}, expected {n}×{n}",
                self.jyd.nrows(),
                self.jyd.ncols()
            ))));
        }
        self.counters.lu_real += 1;
        let mut mass = MassMatrix::factor(&self.jyd).map_err(mass_error)?;
        let mut g = vec![0.0; n];
        for _ in 0..2 {
            self.counters.residuals += 1;
            self.system.residual(self.t, &self.y, &self.ydot, &mut g)?;
            mass.solve(&mut g);
            for (v, d) in self.ydot.iter_mut().zip(&g) {
                *v -= d;
            }
        }
        if self.ydot.iter().any(|v| !v.is_finite()) {
            return Err(Error::Linear(
                "singular mass matrix: no consistent ẏ₀".into(),
            ));
        }
        self.factors_valid = false;
        self.hist.need_jac = true;
        self.hist.jac_current = false;
        Ok(())
    }
}

/// `v ← P (λM + J)⁻¹ Pᵀ v` with the stage basis `P` of `basis` (identity for `None`).
pub(super) fn solve_in_basis<S: ImplicitSystem>(
    lin: &mut NewtonMatrices,
    system: &S,
    basis: Option<usize>,
    slot: RealSlot,
    v: &mut [f64],
) -> Result<(), String> {
    if let Some(i) = basis {
        system.apply_stage_basis(i, v, true);
    }
    lin.solve_real(slot, v, None).map_err(|e| e.0)?;
    if let Some(i) = basis {
        system.apply_stage_basis(i, v, false);
    }
    Ok(())
}

pub(super) fn soft(factor: f64, reason: impl Into<String>) -> Failure {
    Failure::Soft {
        factor,
        reason: reason.into(),
    }
}

pub(super) fn hard(e: linsys::LinearError) -> Failure {
    Failure::Hard(Error::Linear(e.0))
}

/// A failed numeric factorisation depends on `h`: retry smaller.
pub(super) fn lu_failure(e: linsys::LinearError) -> Failure {
    soft(0.5, e.0)
}

/// `(out₁, out₂) = (A x₁, A x₂)` in one pass over `A`, each sum formed as `A x` alone
/// would form it.
pub(super) fn sp_mul2(
    a: &SparseColMat<usize, f64>,
    (x1, x2): (&[f64], &[f64]),
    (out1, out2): (&mut [f64], &mut [f64]),
) {
    out1.fill(0.0);
    out2.fill(0.0);
    let sym = a.symbolic();
    let (rows, vals) = (sym.row_idx(), a.val());
    for (j, (&a1, &a2)) in x1.iter().zip(x2).enumerate() {
        let range = sym.col_range(j);
        for (&r, &v) in rows[range.clone()].iter().zip(&vals[range]) {
            out1[r] += v * a1;
            out2[r] += v * a2;
        }
    }
}

/// Newton weights of the velocities `w` of a second-order system `y = [q; w]`: at least the
/// weight of their position over `h`, `s_w ← max(s_w, s_q/h)`. A velocity error `δw` moves the
/// next step's positions by `h δw`, so `s_q/h` is the velocity accuracy that the position
/// tolerance asks for; without it, the velocities of stiff modes (`ωh ≫ 1`, damped by the
/// L-stable method, `w ≈ λ q` with `λ ~ 1/h`) would demand position increments `1/(ωh)` below
/// the tolerance, and simplified Newton would stall on round-off-level nonlinearities of those
/// modes. RADAU5 scales its index-2 components by `1/h` for the same reason (Hairer & Wanner,
/// *Solving ODEs II*, §VII.3–4). Only the Newton stopping test uses these weights, and only
/// where no error estimate weighs the velocities by their own tolerance: in fixed steps, and
/// with error control of the displacements (whose estimate weighs velocities by `s_w/h`).
/// With error control of the whole state, the Newton errors these weights admit in the
/// velocities, up to `κ s_q/h`, would be what the estimate measures: on a stiff, nearly
/// massless arch snapping through (fmu/ArchSnapThrough) it then stays near 0.65 whatever
/// `h`, and the steps shrink to 1e-8 s and stall there.
pub(super) fn velocity_weights(scale: &mut [f64], h: f64) {
    let half = scale.len() / 2;
    let (q, w) = scale.split_at_mut(half);
    for (sw, sq) in w.iter_mut().zip(q.iter()) {
        *sw = sw.max(sq / h);
    }
}

/// Weighted RMS norm `√(Σ (vᵢ/wᵢ)² / len)` over a vector made of blocks of `w.len()`.
#[inline]
pub(super) fn wrms(v: &[f64], w: &[f64]) -> f64 {
    let n = w.len();
    let sum: f64 = v
        .chunks(n)
        .map(|blk| {
            blk.iter()
                .zip(w)
                .map(|(x, s)| (x / s) * (x / s))
                .sum::<f64>()
        })
        .sum();
    (sum / v.len().max(1) as f64).sqrt()
}

/// `outᵢ = f Σⱼ cᵢⱼ srcⱼ` for the stage-major blocks `outᵢ`, `srcⱼ` of length `n` (the number
/// of blocks is `out.len()/n`, at most 3). Each sum is formed as `(f cᵢ₁) src₁ + (f cᵢ₂) src₂
/// + …` from the left; two or three blocks in one pass over the components ([`combine2`],
/// [`combine3`]).
///
/// Uses AVX2 where the processor has it: element-wise products and sums without fused
/// multiply-adds, the results of the baseline code bit for bit.
pub(super) fn combine(out: &mut [f64], c: &Small, src: &[f64], n: usize, f: f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2 (checked on the line above).
        #[allow(unsafe_code)]
        unsafe {
            combine_avx2(out, c, src, n, f)
        };
        return;
    }
    combine_body(out, c, src, n, f);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn combine_avx2(out: &mut [f64], c: &Small, src: &[f64], n: usize, f: f64) {
    combine_body(out, c, src, n, f);
}

#[inline(always)]
fn combine_body(out: &mut [f64], c: &Small, src: &[f64], n: usize, f: f64) {
    if out.len() == 3 * n && src.len() == 3 * n {
        combine3(out, c, src, n, f);
        return;
    }
    if out.len() == 2 * n && src.len() == 2 * n {
        combine2(out, c, src, n, f);
        return;
    }
    for (ci, oi) in c.iter().zip(out.chunks_exact_mut(n)) {
        let mut blocks = ci.iter().zip(src.chunks_exact(n));
        if let Some((&c0, s0)) = blocks.next() {
            let w = f * c0;
            for (o, x) in oi.iter_mut().zip(s0) {
                *o = w * x;
            }
        }
        for (&cij, sj) in blocks {
            let w = f * cij;
            for (o, x) in oi.iter_mut().zip(sj) {
                *o += w * x;
            }
        }
    }
}

/// [`combine`] of two blocks in one pass (see [`combine3`]).
#[inline(always)]
fn combine2(out: &mut [f64], c: &Small, src: &[f64], n: usize, f: f64) {
    let w = c.map(|ci| ci.map(|cij| f * cij));
    let (o0, o1) = out.split_at_mut(n);
    let (s0, s1) = src.split_at(n);
    for (((p0, p1), &x0), &x1) in o0.iter_mut().zip(o1.iter_mut()).zip(s0).zip(s1) {
        let mut v = w[0][0] * x0;
        v += w[0][1] * x1;
        *p0 = v;
        let mut v = w[1][0] * x0;
        v += w[1][1] * x1;
        *p1 = v;
    }
}

/// [`combine`] of three blocks in one pass: component `k` of the three outputs from
/// component `k` of the three sources, the same products summed in the same order.
#[inline(always)]
fn combine3(out: &mut [f64], c: &Small, src: &[f64], n: usize, f: f64) {
    let w = c.map(|ci| ci.map(|cij| f * cij));
    let (o0, rest) = out.split_at_mut(n);
    let (o1, o2) = rest.split_at_mut(n);
    let (s0, rest) = src.split_at(n);
    let (s1, s2) = rest.split_at(n);
    for (((((p0, p1), p2), &x0), &x1), &x2) in o0
        .iter_mut()
        .zip(o1.iter_mut())
        .zip(o2.iter_mut())
        .zip(s0)
        .zip(s1)
        .zip(s2)
    {
        let x = [x0, x1, x2];
        for (o, wi) in [p0, p1, p2].into_iter().zip(&w) {
            let mut v = wi[0] * x[0];
            v += wi[1] * x[1];
            v += wi[2] * x[2];
            *o = v;
        }
    }
}

/// Step sizes within this relative distance share the Newton matrices (the matrices are an
/// approximation of the exact Newton Jacobian anyway).
pub(super) const FACTOR_REUSE_REL: f64 = 1e-8;
