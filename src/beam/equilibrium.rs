//! Static equilibrium of the assembled beam: the beam as a [`StaticProblem`] of the generic
//! path followers (load stepping, arc length), recording the outputs at every converged point.

use super::assembly::{BeamModel, BeamState};
use super::output::OutputTracker;
use crate::statics::{
    ArcLength, ArcLengthPath, Evaluation, LoadPath, LoadStepping, ProblemError, StaticProblem,
    StaticsError,
};

/// The beam under its loads scaled by λ, recording outputs along the path.
pub struct StaticBeam<'a> {
    model: &'a mut BeamModel,
    tracker: OutputTracker,
    /// (λ, outputs) at every converged point, starting with the reference state at λ = 0.
    pub rows: Vec<(f64, Vec<f64>)>,
    /// The beam state at every converged point (parallel to `rows`).
    pub states: Vec<BeamState>,
    /// Evaluations of the residual with its tangent so far, and their wall time (s).
    pub evaluations: (usize, f64),
}

impl<'a> StaticBeam<'a> {
    /// Starts at the model's current state, recorded as λ = `lambda0`.
    pub fn new(model: &'a mut BeamModel, mut tracker: OutputTracker, lambda0: f64) -> Self {
        let first = tracker.record(model);
        let state = model.state().clone();
        StaticBeam {
            model,
            tracker,
            rows: vec![(lambda0, first)],
            states: vec![state],
            evaluations: (0, 0.0),
        }
    }

    /// The output names (columns of `rows`).
    pub fn names(&self) -> Vec<String> {
        self.tracker.names()
    }

    /// The output tracker (continuous rotation vectors so far).
    pub fn tracker(&self) -> &OutputTracker {
        &self.tracker
    }
}

impl StaticProblem for StaticBeam<'_> {
    type Snapshot = BeamState;

    fn dofs(&self) -> usize {
        self.model.dofs()
    }

    fn evaluate(&mut self, lambda: f64) -> Result<Evaluation, ProblemError> {
        let clock = std::time::Instant::now();
        let lin = self.model.linearize(lambda);
        self.evaluations.0 += 1;
        self.evaluations.1 += clock.elapsed().as_secs_f64();
        evaluation(lin.residual, lin.tangent, lin.load)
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

    fn converged(&mut self, lambda: f64) {
        let row = self.tracker.record(self.model);
        self.rows.push((lambda, row));
        self.states.push(self.model.state().clone());
    }
}

/// The evaluation of a beam linearization, refused when the residual is not finite.
pub(crate) fn evaluation(
    residual: Vec<f64>,
    tangent: faer::sparse::SparseColMat<usize, f64>,
    load: Vec<f64>,
) -> Result<Evaluation, ProblemError> {
    if residual.iter().any(|v| !v.is_finite()) {
        return Err(ProblemError::new("non-finite residual"));
    }
    Ok(Evaluation {
        residual,
        tangent,
        load,
    })
}

/// Newton tolerances for the beam: residual relative to the load, `tolerance`, with an
/// absolute floor at the round-off level of the internal forces
/// ([`BeamModel::residual_floor`]); the increment criterion keeps the solution accurate.
pub(crate) fn newton(model: &BeamModel, tolerance: f64) -> crate::statics::Newton {
    crate::statics::Newton {
        residual_rel_tol: tolerance,
        residual_abs_tol: model.residual_floor(),
        increment_abs_tol: model.increment_floor(),
        min_iterations: 1,
        ..Default::default()
    }
}

/// Load stepping from λ = 0 to 1 in `steps` steps (with automatic cutting).
///
/// # Example
///
/// A cantilever of length L = 2 (EI = 1e3, EA = GA = 1e9) clamped at the root, under a
/// small tip force P = 1 across it: the tip deflects by P L³/(3 EI) (Euler–Bernoulli; the
/// shear and geometric terms are below 1e-5 of it here).
///
/// ```
/// use beamfmu::beam::build::build;
/// use beamfmu::beam::equilibrium::{load_path, StaticBeam};
/// use beamfmu::beam::output::{pose, OutputTracker};
/// use std::path::Path;
///
/// let text = r#"
/// [model]
/// name = "Cantilever"
/// [[section]]
/// name = "s"
/// stiffness = [[1e9, 0, 0, 0, 0, 0], [0, 1e9, 0, 0, 0, 0], [0, 0, 1e9, 0, 0, 0],
///              [0, 0, 0, 1e3, 0, 0], [0, 0, 0, 0, 1e3, 0], [0, 0, 0, 0, 0, 1e3]]
/// mass = [[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0],
///         [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]
/// [beam]
/// points = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]
/// elements = 4
/// order = 2
/// section = "s"
/// x2 = [0.0, 1.0, 0.0]
/// [[support]]
/// at = "root"
/// fix = "clamp"
/// [[load]]
/// name = "tip"
/// at = "tip"
/// force = [0.0, 1.0, 0.0]
/// [[sensor]]
/// name = "tip"
/// at = "tip"
/// "#;
/// let model = beamfmu::model::parse(text, "cantilever.toml", Path::new(".")).expect("model");
/// let mut beam = build(&model).expect("beam");
/// let tracker = OutputTracker::new(beam.sensors.clone(), beam.strain_points.clone());
/// let tip = beam.sensors[0].1.clone();
/// let mut problem = StaticBeam::new(&mut beam.model, tracker, 0.0);
/// load_path(&mut problem, 1, 1e-10).expect("converges");
/// drop(problem);
/// let deflection = pose(&beam.model, &tip).u[1];
/// let euler_bernoulli = 1.0 * 2f64.powi(3) / (3.0 * 1e3);
/// assert!((deflection / euler_bernoulli - 1.0).abs() < 1e-4, "{deflection}");
/// ```
pub fn load_path(
    beam: &mut StaticBeam<'_>,
    steps: usize,
    tolerance: f64,
) -> Result<LoadPath, StaticsError> {
    LoadStepping {
        steps,
        newton: newton(beam.model, tolerance),
        ..Default::default()
    }
    .run(beam)
}

/// Arc-length continuation for `steps` steps or until λ reaches 1, refining limit points.
pub fn arc_length_path(
    beam: &mut StaticBeam<'_>,
    steps: usize,
    tolerance: f64,
) -> Result<ArcLengthPath, StaticsError> {
    arc_length_path_to(beam, steps, tolerance, 1.0)
}

/// Arc-length continuation for `steps` steps or until λ reaches `lambda_max` (landing on it),
/// refining limit points: a path past the limit load of a model whose loads lie below it.
pub fn arc_length_path_to(
    beam: &mut StaticBeam<'_>,
    steps: usize,
    tolerance: f64,
    lambda_max: f64,
) -> Result<ArcLengthPath, StaticsError> {
    ArcLength {
        max_steps: steps,
        newton: newton(beam.model, tolerance),
        lambda_max: Some(lambda_max),
        refine_limit_points: true,
        ..Default::default()
    }
    .run(beam)
}
