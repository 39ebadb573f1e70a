//! Static analysis: a communication step as path following of the beam's equilibrium, and
//! the tangent compliance as ∂outputs/∂inputs.

use super::*;

impl Simulation {
    /// ∂outputs/∂inputs at the current equilibrium: the tangent compliance. With
    /// r(x; u) = f_int(x) − f_ext(x; u) = 0 at the converged state, K_T δx = ∂f_ext/∂u_j
    /// (K_T the tangent of the solves, follower and gravity terms included; f_ext is linear
    /// in the load values, dead or follower, so ∂f_ext/∂u_j is f_ext of the unit load at
    /// the current rotations): one sparse LU, one solve per input. The outputs follow δx by
    /// their exact linearization ([`OutputTracker::linearized`]); the reactions' nodal
    /// forces change by K_full δx − ∂f_ext/∂u_j, K_full the tangent of the unconstrained
    /// beam (node-wise rows, held dofs included).
    pub(super) fn static_jacobian(&mut self) -> Result<DMatrix<f64>, SimulationError> {
        if self.state.inputs != self.state.solved_inputs {
            return Err(SimulationError(
                "the equilibrium under the current inputs is not solved (advance(0) first)".into(),
            ));
        }
        let (ni, no) = (self.state.inputs.len(), self.state.outputs.len());
        let Engine::Static(model) = &mut self.engine else {
            return Err(SimulationError("not a static simulation".into()));
        };
        let fail = |e: crate::statics::Failure| SimulationError(format!("tangent compliance: {e}"));
        self.ports.apply(model, &self.state.inputs);
        let lu = LinearSolver::new()
            .factor(&model.linearize(1.0).tangent)
            .map_err(fail)?;
        let full = self
            .state
            .tracker
            .has_reactions()
            .then(|| model.unconstrained().linearize(1.0).tangent);
        let mut j = DMatrix::zeros(no, ni);
        let first_motion = self.ports.first_motion();
        for c in 0..ni {
            if let (Some((k, a)), Some(k_full)) = (self.ports.motion_input(c), &full) {
                let dn = motion_response(model, &lu, k_full, k, a).map_err(fail)?;
                let mut dforces = vec![[0.0; 6]; dn.len()];
                for_each_entry(k_full, |r, col, v| {
                    dforces[r / 6][r % 6] += v * dn[col / 6][col % 6]
                });
                let column = self.state.tracker.linearized(model, &dn, &dforces);
                for (r, v) in column.into_iter().enumerate() {
                    j[(r, c)] = v;
                }
                continue;
            }
            // a unit load, the prescribed motions kept
            let mut unit = vec![0.0; ni];
            unit[first_motion..].copy_from_slice(&self.state.inputs[first_motion..]);
            unit[c] = 1.0;
            self.ports.apply(model, &unit);
            let (dext, _) = model.external();
            let rhs = model.external_vector();
            self.ports.apply(model, &self.state.inputs);
            let dn = model.nodal_increments(&lu.solve(&rhs).map_err(fail)?);
            let mut dforces = vec![[0.0; 6]; dn.len()];
            if let Some(k) = &full {
                for_each_entry(k, |r, col, v| {
                    dforces[r / 6][r % 6] += v * dn[col / 6][col % 6]
                });
                for (f, e) in dforces.iter_mut().zip(&dext) {
                    for a in 0..6 {
                        f[a] -= e[a];
                    }
                }
            }
            let column = self.state.tracker.linearized(model, &dn, &dforces);
            for (r, v) in column.into_iter().enumerate() {
                j[(r, c)] = v;
            }
        }
        Ok(j)
    }

    /// Equilibrium under the current inputs, continued from the last solved inputs.
    pub(super) fn static_step(&mut self, h: f64) -> Result<(), SimulationError> {
        let Engine::Static(model) = &mut self.engine else {
            return Err(SimulationError("not a static simulation".into()));
        };
        let steady = (!model.depends_on_time() || h == 0.0) && !self.resolve;
        if self.state.inputs == self.state.solved_inputs && self.state.time > 0.0 && steady {
            // the equilibrium under these inputs is the current state
            return Ok(());
        }
        let before = self.state.beam.clone();
        let Engine::Static(model) = &mut self.engine else {
            return Err(SimulationError("not a static simulation".into()));
        };
        let mut problem = Continuation {
            model,
            ports: &self.ports,
            from: &self.state.solved_inputs,
            to: &self.state.inputs,
            times: (self.state.time, self.state.time + h),
        };
        problem.model.set_state(before.clone());
        let stepping = LoadStepping {
            steps: 1,
            newton: newton(problem.model, self.tolerance),
            ..Default::default()
        };
        let result = stepping.run(&mut problem);
        match result {
            Ok(_) => {
                self.state.beam = model.state().clone();
                self.state.outputs = self.state.tracker.record(model);
                self.state.solved_inputs = self.state.inputs.clone();
                self.resolve = false;
                Ok(())
            }
            Err(e) => {
                self.ports.apply(model, &self.state.solved_inputs);
                model.set_state(before);
                Err(SimulationError(format!(
                    "static equilibrium not found: {e}"
                )))
            }
        }
    }
}

/// The nodal increment ([δx; δθ] per node, global) of the equilibrium when component `a` of
/// motion `k`'s prescribed value grows by a unit: the driven node moves by e (δx = e_a, or
/// for a rotation-vector component δθ = T(θ) e_(a−3), the spatial increment of
/// R = exp(θ̃), T the tangent operator of [`crate::rotation::rotation_vector_increment`]),
/// and the free dofs follow from K_ff δx_f = −K_fp e (the rows of the unconstrained
/// tangent `k_full` at the free dofs; `lu` factors K_ff).
fn motion_response(
    model: &BeamModel,
    lu: &crate::statics::Factorization,
    k_full: &SparseColMat<usize, f64>,
    k: usize,
    a: usize,
) -> Result<Vec<[f64; 6]>, crate::statics::Failure> {
    let part = &model.motions()[k];
    let mut e = [0.0; 6];
    if a < 3 {
        e[a] = 1.0;
    } else {
        // T(θ) e_j: the inverse of T⁻¹, whose columns are the increments of θ per unit
        // spatial increment
        let t_inv = nalgebra::Matrix3::from_fn(|r, col| {
            crate::rotation::rotation_vector_increment(
                &part.value.rotation,
                &Vector3::ith(col, 1.0),
            )[r]
        });
        let t = t_inv.try_inverse().ok_or_else(|| {
            crate::statics::Failure::SingularTangent(
                "the rotation vector's tangent operator (an angle of 2πk)".into(),
            )
        })?;
        for r in 0..3 {
            e[3 + r] = t[(r, a - 3)];
        }
    }
    let mut coupling = vec![[0.0; 6]; model.state().x.len()];
    for_each_entry(k_full, |r, col, v| {
        if col / 6 == part.node {
            coupling[r / 6][r % 6] -= v * e[col % 6];
        }
    });
    let mut rhs = vec![0.0; model.dofs()];
    for (node, f) in coupling.iter().enumerate() {
        model.scatter(node, f, &mut rhs);
    }
    let mut dn = model.nodal_increments(&lu.solve(&rhs)?);
    for (d, v) in dn[part.node].iter_mut().zip(e) {
        *d += v;
    }
    Ok(dn)
}

/// The step in λ of the central difference giving the prescribed motions' reference load.
const MOTION_DIFFERENCE: f64 = 1e-4;

/// The loads continued linearly from the inputs `from` (λ = 0, time t0) to `to` (λ = 1, time
/// t1), the time laws and drives following t = t0 + λ (t1 − t0):
/// r(x, λ) = f_int(x, t) − f_ext(x; from + λ (to − from), t). The reference load (∂r/∂λ
/// scale) is the secant f_ext(to, t1) − f_ext(from, t0) at the current state.
pub(super) struct Continuation<'a> {
    model: &'a mut BeamModel,
    ports: &'a Ports,
    from: &'a [f64],
    to: &'a [f64],
    times: (f64, f64),
}

impl StaticProblem for Continuation<'_> {
    type Snapshot = BeamState;

    fn dofs(&self) -> usize {
        self.model.dofs()
    }

    fn evaluate(&mut self, lambda: f64) -> Result<Evaluation, ProblemError> {
        let (t0, t1) = self.times;
        let mut external = |inputs: &[f64], t: f64| {
            self.ports.apply(self.model, inputs);
            self.model.set_time(t);
            self.model.external_vector()
        };
        let start = external(self.from, t0);
        let load: Vec<f64> = external(self.to, t1)
            .iter()
            .zip(&start)
            .map(|(b, a)| b - a)
            .collect();
        let current: Vec<f64> = self
            .from
            .iter()
            .zip(self.to)
            .map(|(a, b)| a + lambda * (b - a))
            .collect();
        self.ports.apply(self.model, &current);
        self.model.set_time(t0 + lambda * (t1 - t0));
        let mut load = load;
        let first = self.ports.first_motion();
        if (first..current.len()).any(|i| self.to[i] != self.from[i]) {
            // the prescribed motions' part of −∂r/∂λ at the current free dofs, K_fp (p₁ − p₀)
            // with p the prescribed values: a central difference of the residual along
            // them (r is smooth in p; the step keeps truncation and round-off below 1e-7
            // of it, which is all a convergence scale and the tangent-reversal guard need)
            let mut side = |s: f64| {
                let mut u = current.clone();
                let range = self.to.iter().zip(self.from).skip(first);
                for (x, (b, a)) in u.iter_mut().skip(first).zip(range) {
                    *x += s * (b - a);
                }
                self.ports.apply(self.model, &u);
                self.model.residual(1.0)
            };
            let (plus, minus) = (side(MOTION_DIFFERENCE), side(-MOTION_DIFFERENCE));
            for (l, (p, m)) in load.iter_mut().zip(plus.iter().zip(&minus)) {
                *l -= (p - m) / (2.0 * MOTION_DIFFERENCE);
            }
            self.ports.apply(self.model, &current);
        }
        let lin = self.model.linearize(1.0);
        evaluation(lin.residual, lin.tangent, load)
    }

    fn apply(&mut self, dx: &[f64]) {
        self.model.apply(dx);
    }

    fn save(&self) -> BeamState {
        self.model.state().clone()
    }

    fn restore(&mut self, s: &BeamState) {
        self.model.set_state(s.clone());
    }
}
