//! Small static problems with known solutions, shared by the solver tests.

use super::{Evaluation, ProblemError, StaticProblem};
use faer::sparse::{SparseColMat, Triplet};
use std::f64::consts::PI;

/// A small sparse matrix from `(row, col, value)` entries.
pub(super) fn matrix(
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

pub(super) fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Softening spring `f_int(x) = x − x³`, `f_ref = F`: limit point `x = 1/√3`,
/// `F λ = 2/(3√3)`.
pub(super) struct Cubic {
    pub(super) x: f64,
    pub(super) force: f64,
    pub(super) history: Vec<(f64, f64)>,
}

impl Cubic {
    pub(super) fn new(force: f64) -> Self {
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
pub(super) fn cubic_limit() -> f64 {
    2.0 / (3.0 * 3f64.sqrt())
}

/// Stable root of `x − x³ = p` (`0 ≤ p < 2/(3√3)`), trigonometric form of Cardano:
/// `x = (2/√3) cos(⅓ arccos(−(3√3/2) p) − 2π/3)`.
pub(super) fn cubic_root(p: f64) -> f64 {
    let phi = (-1.5 * 3f64.sqrt() * p).acos() / 3.0;
    2.0 / 3f64.sqrt() * (phi - 2.0 * PI / 3.0).cos()
}

/// State of [`Pendulum`]: the unit complex number `c + i s = e^{iθ}`, plus the unwrapped
/// angle recorded at the last converged point (test bookkeeping only).
#[derive(Clone, Debug)]
pub(super) struct PendulumState {
    pub(super) c: f64,
    pub(super) s: f64,
    pub(super) angle: f64,
    pub(super) last: (f64, f64),
}

/// Rigid pendulum of weight `W` (arm 1) rotated by `θ` from hanging, under a dead moment
/// `λ M` and a dead horizontal tip force `λ H`: `r = W sin θ − λ (M + H cos θ)`. The angle
/// is stored as `e^{iθ}`; increments compose, `e^{iθ} ← e^{iθ} e^{i dθ}`.
pub(super) struct Pendulum {
    pub(super) state: PendulumState,
    pub(super) weight: f64,
    pub(super) moment: f64,
    pub(super) horizontal: f64,
    pub(super) applies: usize,
    pub(super) history: Vec<(f64, PendulumState)>,
}

impl Pendulum {
    pub(super) fn new(weight: f64, moment: f64, horizontal: f64) -> Self {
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

/// Returns a residual of the wrong length.
pub(super) struct Broken;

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
