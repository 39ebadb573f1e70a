//! Implicit Radau IIA integrator (2 stages, order 3; 3 stages, order 5) for systems in the
//! general implicit form with a state-dependent mass matrix,
//!
//! ```text
//! g(t, y, ẏ) = M(t, y) ẏ − f(t, y) = 0,
//! ```
//!
//! such as the semi-discrete beam equations of Wang 2015, eq. 35,
//! `[ΔH 0; 0 M] [u̇; v̇] = [v; f]`, whose `ΔH = H(Δc)` and `M` depend on the state. The
//! integrator knows nothing of beams: it sees an [`ImplicitSystem`].
//!
//! # Stage equations
//!
//! The unknowns of a step `t₀ → t₀ + h` are the stage derivatives `Kᵢ = Ẏᵢ`, `i = 1..s`, with
//! the stage values `Yᵢ = y₀ + Zᵢ`, `Zᵢ = h Σⱼ aᵢⱼ Kⱼ` (Butcher tableau in [`tableau`]), and the
//! stage equations
//!
//! ```text
//! Gᵢ(K) = g(t₀ + cᵢ h, y₀ + h Σⱼ aᵢⱼ Kⱼ, Kᵢ) = 0,      i = 1..s.
//! ```
//!
//! This handles `M(t, y)` without ever forming `M⁻¹ f`. The method is stiffly accurate
//! (`c_s = 1`, `bᵀ = last row of A`): `y₁ = Y_s = y₀ + Z_s`, and `ẏ₁ = K_s` satisfies
//! `g(t₁, y₁, ẏ₁) = 0` — the next step starts from a consistent `(y, ẏ)`. The iteration is
//! carried in the stage increments `Z = h (A ⊗ I) K` (an invertible linear change of unknowns;
//! `K = (A⁻¹ ⊗ I) Z / h`).
//!
//! # Simplified Newton and its decoupling
//!
//! With `J = ∂g/∂y` and `M = ∂g/∂ẏ` frozen at a point `(t₀, y₀, ẏ₀)`, the Newton matrix of the
//! stage equations in `K` is `h A ⊗ J + I ⊗ M`. Substituting `ΔK = (A⁻¹ ⊗ I) ΔZ / h`:
//!
//! ```text
//! Σⱼ (h aᵢⱼ J + δᵢⱼ M) ΔKⱼ = J ΔZᵢ + (1/h) M Σₗ (A⁻¹)ᵢₗ ΔZₗ
//!   ⇒  (I ⊗ J + (A⁻¹/h) ⊗ M) ΔZ = −G.
//! ```
//!
//! With `A⁻¹ = T Λ T⁻¹` (real block form, [`tableau`]) and `ΔZ = (T ⊗ I) ΔW`:
//!
//! ```text
//! (I ⊗ J + (Λ/h) ⊗ M) ΔW = −(T⁻¹ ⊗ I) G =: −R,
//! ```
//!
//! which decouples into
//!
//! * for the real eigenvalue `γ` (3 stages): `((γ/h) M + J) ΔW₁ = −R₁` (one real `n × n` LU);
//! * for the pair `α ± iβ` (both methods): the two real block rows
//!   `(α/h M + J) ΔWₐ − (β/h) M ΔW_b = −Rₐ`, `(β/h) M ΔWₐ + (α/h M + J) ΔW_b = −R_b` are the real
//!   and imaginary parts of `((α + iβ)/h M + J)(ΔWₐ + iΔW_b) = −(Rₐ + iR_b)` (one complex
//!   `n × n` LU, faer `c64`).
//!
//! These are RADAU5's matrices (Hairer & Wanner, *Solving ODEs II*, §IV.8) with the sign of `J`
//! of the residual form (`J = ∂g/∂y = −∂f/∂y + (∂M/∂y) ẏ`). 2 stages: `A⁻¹` of Radau IIA(2) has
//! the pair `2 ± i√2` and no real eigenvalue, so the whole `2n` system becomes one complex
//! `n × n` solve.
//!
//! Convergence is monitored as in HW IV.8: `θₖ = ‖ΔZₖ‖/‖ΔZₖ₋₁‖`, `ηₖ = θₖ/(1 − θₖ)` (the first
//! iteration uses `η = max(η_prev, ε)^0.8`), stop when `η‖ΔZ‖ ≤ κ`; fail when `θ ≥ 0.99` or when
//! the predicted error after the remaining iterations, `θ^{k_max−1−k}/(1−θ) ‖ΔZ‖`, exceeds `κ`.
//! Norms are RMS norms weighted by `atol' + rtol' |y|`; for a second-order system
//! `y = [q; w]` the Newton test weighs each velocity at least by its position's weight over
//! `h` (`velocity_weights`). When the contraction is too slow or diverges, the iteration
//! re-linearises once at its current iterate (the end of the step, `refresh_in_step`) and
//! goes on before it gives up; a system may carry the Newton matrices to each stage by a
//! local change of basis ([`ImplicitSystem::stage_basis`]: a beam rotates each node's
//! blocks with the node). `J` and `M` are reused across
//! iterations and across steps: after an accepted step a new Jacobian is evaluated only if the
//! last contraction rate `θ` exceeded [`Options::jacobian_reuse_theta`]; the factorisations are
//! redone only when `h` (beyond a relative `10⁻⁸`, so that `span/count` roundoff does not
//! count) or the Jacobian changes. The step size is kept when the controller proposes a ratio
//! within [`Options::keep_step_band`], and the interval to `t_end` is covered by equal steps, so
//! that landing on a communication point costs at most one refactorisation. Newton starting
//! values extrapolate the collocation polynomial of the last accepted step (first step:
//! `Zᵢ = cᵢ h ẏ₀`); after a chart change by `accept` the increments are reused as they are
//! (exact for translations of the state, first-order for `Δc → 0` re-basing; only the number of
//! iterations depends on it).
//!
//! No heap allocation happens in the step loop (work vectors, LU factors and the faer
//! workspace are kept), except at a Jacobian evaluation (the system's own, and the copy of its
//! linearisation point for the snapshots).
//!
//! # Error estimate and step-size control (adaptive mode)
//!
//! The embedded solution `ŷ₁ = y₀ + h (γ₀ ẏ₀ + Σ b̂ᵢ Kᵢ)` (order `s`) gives
//! `δ = ŷ₁ − y₁ = γ₀ h ẏ₀ + Σⱼ eⱼ Zⱼ` ([`tableau`]). As in RADAU5 it is filtered by
//! `(I + hγ₀ M⁻¹ J)⁻¹` so that it stays bounded for stiff components; multiplying through by
//! `M/(γ₀ h)`:
//!
//! ```text
//! ((1/(γ₀ h)) M + J) err = M (ẏ₀ + Σⱼ (eⱼ/γ₀) Zⱼ / h).
//! ```
//!
//! For 3 stages `1/γ₀ = γ` and the matrix is the real Newton matrix (no extra factorisation;
//! `e/γ₀ = ((−13 − 7√6)/3, (−13 + 7√6)/3, −1/3)`, HW (8.20)). For 2 stages `1/γ₀ = √6` and the
//! filter costs one extra real factorisation whenever the Newton matrices are refactored (we
//! prefer this embedded estimate to step doubling, which would triple the Newton work).
//! On the first step and after a rejection, an estimate `≥ 1` is recomputed as in RADAU5 with
//! `M ẏ₀` replaced by `f(t₀, y₀ + err) = −g(t₀, y₀ + err, 0)` (this uses the affine dependence of
//! `g` on `ẏ`).
//!
//! `‖err‖` is the RMS norm weighted by `atol' + rtol' max(|y₀|, |y₁|)`, the magnitudes
//! `|y|` as the system defines them ([`ImplicitSystem::magnitudes`], componentwise by default). The estimate is
//! `O(h^{s+1})` while the local error is `O(h^{2s})`; following RADAU5 the user tolerances are
//! calibrated as `rtol' = 0.1 rtol^{(s+1)/(2s)}` (`rtol^{2/3}` for 3 stages, `rtol^{3/4}` for 2),
//! `atol' = rtol' atol/rtol`, which makes the local error per step of the order of the requested
//! tolerance (RADAU5's calibration; measured global errors in the tests: ≲ rtol for 3 stages,
//! 1–10 rtol for 2 stages).
//! The step-size controller is RADAU5's: `h_new = h · fac · ‖err‖^{−1/(s+1)}` with
//! `fac = min(safety, safety (2k_max + 1)/(2k_max + k))` (`k` Newton iterations), the factor
//! limited to `[1/5, 8]` ([`Options::min_factor`], [`Options::max_factor`]), and Gustafsson's
//! predictive variant `h_new = h fac (h/h_old)(‖err_old‖/‖err‖²)^{1/(s+1)}` (the smaller wins);
//! after a rejection the step may not grow. A rejected first step is retried with `h/10`.
//! A failed Newton iteration (divergence, slow contraction, residual error or non-finite value)
//! retries with `h/2` (or the predicted reduction), first re-evaluating a stale Jacobian; the
//! accepted state is never touched by a failed attempt. Below [`Options::h_min`] (fixed steps:
//! after 12 halvings of the nominal step, which then doubles back after each accepted
//! sub-step) the failure is reported ([`Error::StepFailed`]) and the integrator stays at the
//! last accepted point; a fixed-step call needing more than [`Options::max_steps`] steps is
//! refused before its first step ([`Error::TooManySteps`]).
//!
//! # Fixed steps on a time grid
//!
//! In fixed mode the integrator keeps a grid origin `t₀` and an integer step index `j`
//! ([`TimeGrid`]); at a grid point `t = t₀ + j·dt` exactly. [`Integrator::advance_to`]
//! with an end `t_end` within `10⁻⁹·dt + 4 ulp` of a grid point `tₖ = t₀ + k·dt`, `k > j`,
//! takes `k − j` steps of exactly `dt` to `t_{j+1}, …, tₖ` (the integrator's time is then
//! `tₖ`, not `t_end`): two masters that send the same communication points with different
//! round-off (`h = 10⁻⁵` or `1.0000000000000001·10⁻⁵`) get the same steps and the same
//! results bit for bit. An end off the grid (a step shorter than `dt`, or not a multiple of
//! it) is covered by `n = ⌈(t_end − t)/dt − 10⁻⁹⌉` equal steps of `(t_end − t)/n` that land
//! on `t_end`, which becomes the grid's origin (`j = 0`); so do [`Integrator::step`] and
//! [`Integrator::set_state`], and a failed call re-bases the grid where it stopped if that
//! is off the grid. The grid is part of the [`Snapshot`].
//!
//! # Charts, save/restore
//!
//! After every accepted step [`ImplicitSystem::accept`] may re-parametrise the state (beam:
//! fold the incremental rotations `Δc` into the reference rotations, `Δc → 0`); the integrator
//! continues from the returned `(y, ẏ)`. [`Integrator::save`] / [`Integrator::restore`] capture
//! the complete state: `(t, y, ẏ)`, the time grid, the stage increments of the last step (Newton starting
//! values), the system's chart ([`ImplicitSystem::save_chart`]), the controller and Newton
//! history (step-size proposal, Gustafsson memory, `η`, `θ`, the step size of the factors) and,
//! whenever the next step would reuse the cached Jacobian `(J, M)`, the point `(t, y, ẏ)` and
//! the chart where it was evaluated (in memory also the matrices, shared). [`Snapshot::to_vec`]
//! serialises all of it in `O(n)` numbers, without the matrices: restoring a serialised
//! snapshot evaluates the Jacobian again at that point in that chart, and the LU factors are
//! recomputed on the first step after a restore, deterministically (the system's evaluation
//! and sequential faer; symbolic analysis from the pattern alone), so that replays after a
//! restore — in the same integrator or, from the serialised numbers, in another one — are
//! bit-identical to the uninterrupted run. With [`Options::refactor_on_advance`] every [`Integrator::advance_to`] /
//! [`Integrator::step`] starts with a fresh Jacobian instead (the snapshot then carries none).

mod band;
mod grid;
mod linsys;
pub mod tableau;
#[cfg(test)]
mod tests;

use faer::c64;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
pub use grid::TimeGrid;
use linsys::{NewtonMatrices, RealSlot};
use std::cell::OnceCell;
use std::fmt;
use std::sync::Arc;
use std::time::Instant;
pub use tableau::Stages;
use tableau::{Small, Tableau};

/// Stability function `R(z) = 1 + z bᵀ (I − zA)⁻¹ 𝟙` of the method (from the tableau; equal to
/// the `(s−1, s)` Padé approximant of `eᶻ`, see [`tableau`]). One step on `ẏ = λy` multiplies
/// `y` by `R(hλ)`.
pub fn stability_function(stages: Stages, z: c64) -> c64 {
    Tableau::new(stages).stability(z)
}

/// Error reported by an [`ImplicitSystem`] (e.g. a state outside its domain).
#[derive(Clone, Debug, PartialEq)]
pub struct SystemError {
    /// Human-readable description.
    pub message: String,
}

impl SystemError {
    /// New error with `message`.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }
}

impl fmt::Display for SystemError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for SystemError {}

/// A system `g(t, y, ẏ) = M(t, y) ẏ − f(t, y) = 0` of dimension [`dim`](Self::dim).
///
/// `M = ∂g/∂ẏ` must be nonsingular (an ODE in implicit form) for the computation of a
/// consistent `ẏ₀` and for the error estimate; `g` must be affine in `ẏ`.
pub trait ImplicitSystem {
    /// Number of unknowns `n`.
    fn dim(&self) -> usize;

    /// Residual `out = g(t, y, ẏ)`. An error (or a non-finite value) makes the integrator retry
    /// with a smaller step.
    fn residual(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        out: &mut [f64],
    ) -> Result<(), SystemError>;

    /// Jacobians `dg_dy = ∂g/∂y` and `dg_dydot = ∂g/∂ẏ = M` at `(t, y, ẏ)`, both `n × n`.
    ///
    /// On entry the matrices hold the previous evaluation (empty `n × n` on the first call).
    /// The system may overwrite their values in place (`val_mut()`, no allocation) or replace
    /// them; a change of pattern is detected and triggers a new symbolic factorisation.
    fn jacobians(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        dg_dy: &mut SparseColMat<usize, f64>,
        dg_dydot: &mut SparseColMat<usize, f64>,
    ) -> Result<(), SystemError>;

    /// Magnitudes `|y|ᵢ` against which the relative tolerance is applied, in the error
    /// estimate and the Newton stopping test (weights `atol' + rtol' |y|ᵢ`). Default: `|yᵢ|`.
    /// A system whose components form physical groups may return a group's size for each of
    /// its members (e.g. the largest displacement for every displacement), so that errors are
    /// judged against the size of the whole response rather than of each component.
    fn magnitudes(&self, y: &[f64], out: &mut [f64]) {
        for (o, v) in out.iter_mut().zip(y) {
            *o = v.abs();
        }
    }

    /// Called after every accepted step at time `t`. The system may re-parametrise its state
    /// (e.g. fold incremental rotations into its reference, `Δc → 0`) and rewrite `y` and `ẏ`
    /// in the new chart; the integrator continues from them. Default: nothing.
    fn accept(&mut self, _t: f64, _y: &mut [f64], _ydot: &mut [f64]) {}

    /// Called right after the integrator evaluated its Newton Jacobians with
    /// [`jacobians`](Self::jacobians): the point just decoded is the linearisation point of
    /// the Newton matrices (for [`stage_basis`](Self::stage_basis); part of the chart state).
    /// Default: nothing.
    fn keep_linearisation(&mut self) {}

    /// Called right after the residual of Newton stage `stage` (at most 3): prepare a local
    /// change of basis `P` (orthogonal) under which the stage's Newton matrix is close to the
    /// one at the linearisation point, `∂G/∂Z ≈ P N Pᵀ`; the iteration then solves with
    /// `Pᵀ G` and maps its increment back by `P`. A beam rotates each node's blocks by the
    /// node's rotation since the linearisation point: the simplified Newton matrix stays valid
    /// under large rigid rotations, which turn the directions of the stiff axial and shear
    /// terms. Returns `false` for the identity (default).
    fn stage_basis(&mut self, _stage: usize) -> bool {
        false
    }

    /// `v ← P v` (or `Pᵀ v` with `transpose`) for the basis prepared for `stage`.
    fn apply_stage_basis(&self, _stage: usize, _v: &mut [f64], _transpose: bool) {}

    /// Append the chart state that [`accept`](Self::accept) modifies (e.g. reference rotations)
    /// to `out`, for [`Integrator::save`]. Default: nothing.
    fn save_chart(&self, _out: &mut Vec<f64>) {}

    /// Restore the chart state written by [`save_chart`](Self::save_chart). Default: nothing.
    fn restore_chart(&mut self, _data: &[f64]) -> Result<(), SystemError> {
        Ok(())
    }
}

/// Step-size strategy of [`Integrator::advance_to`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepMode {
    /// Steps of exactly `h` on the time grid `t = t₀ + j h`: `advance_to(t_end)` steps to the
    /// grid point `k` that `t_end` lies on to rounding ([`TimeGrid::point_near`]), else
    /// takes `n = ⌈(t_end − t)/h − 10⁻⁹⌉` equal steps that land on `t_end` and re-bases the
    /// grid there (module documentation, "Fixed steps on a time grid").
    Fixed {
        /// Nominal step size.
        h: f64,
    },
    /// Error-controlled steps under `rtol`/`atol`; the remaining interval is split into equal
    /// steps no larger than the controller's proposal, landing exactly on `t_end`.
    Adaptive,
}

/// Integrator options (defaults: 3 stages, adaptive, `rtol = atol = 1e-6`).
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Number of stages.
    pub stages: Stages,
    /// Fixed or adaptive steps.
    pub mode: StepMode,
    /// Relative tolerance (> 0). In fixed mode it only scales the Newton stopping test.
    pub rtol: f64,
    /// Absolute tolerance (> 0).
    pub atol: f64,
    /// Initial step of the adaptive mode; `0` = automatic (`0.01 ‖y₀‖/‖ẏ₀‖`, weighted norms).
    pub h_init: f64,
    /// Smallest step size before a failure is reported.
    pub h_min: f64,
    /// Largest step size of the adaptive mode.
    pub h_max: f64,
    /// Safety factor of the step-size controller.
    pub safety: f64,
    /// Smallest step-size ratio `h_new/h` of the controller.
    pub min_factor: f64,
    /// Largest step-size ratio `h_new/h` of the controller.
    pub max_factor: f64,
    /// Gustafsson's predictive controller (else the classical one).
    pub predictive: bool,
    /// Maximum Newton iterations per step.
    pub max_newton_iter: usize,
    /// Newton stopping tolerance `κ` in the weighted norm; `None` = RADAU5's
    /// `min(0.03, √rtol')`. Never below `10ε/rtol'` (roundoff level of the increments).
    pub newton_tol: Option<f64>,
    /// Re-evaluate the Jacobian after an accepted step only if the contraction rate exceeded
    /// this (RADAU5: 0.001; larger = fewer Jacobians, more iterations).
    pub jacobian_reuse_theta: f64,
    /// Keep `h` (and the factorisations) when the proposed ratio `h_new/h` is in this band and
    /// the Jacobian is kept.
    pub keep_step_band: (f64, f64),
    /// Start Newton from the extrapolated collocation polynomial of the last step.
    pub extrapolate: bool,
    /// Start every `advance_to`/`step` with a fresh Jacobian and factorisation, so that results
    /// depend only on the serialisable state (FMU rollback/serialisation).
    pub refactor_on_advance: bool,
    /// Maximum number of step attempts per `advance_to`.
    pub max_steps: usize,
    /// When Newton contracts too slowly or diverges, re-evaluate the Jacobian once at the
    /// current iterate and go on iterating (instead of giving the attempt up at once).
    pub refresh_in_step: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            stages: Stages::Three,
            mode: StepMode::Adaptive,
            rtol: 1e-6,
            atol: 1e-6,
            h_init: 0.0,
            h_min: 1e-14,
            h_max: f64::INFINITY,
            safety: 0.9,
            min_factor: 0.2,
            max_factor: 8.0,
            predictive: true,
            max_newton_iter: 7,
            newton_tol: None,
            jacobian_reuse_theta: 1e-3,
            keep_step_band: (1.0, 1.2),
            extrapolate: true,
            refactor_on_advance: false,
            max_steps: 1_000_000,
            refresh_in_step: true,
        }
    }
}

/// Work counters (cumulative; [`Integrator::reset_counters`]), the figures RADAU5 and
/// scipy's `solve_ivp` report, with the wall time of each kind of work in [`Counters::time`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counters {
    /// Accepted steps.
    pub steps: usize,
    /// Steps rejected by the error test.
    pub rejected: usize,
    /// Step attempts abandoned because Newton failed.
    pub newton_failures: usize,
    /// Newton iterations (each: `s` residuals and the block solves).
    pub newton_iterations: usize,
    /// Residual evaluations.
    pub residuals: usize,
    /// Jacobian evaluations.
    pub jacobians: usize,
    /// Real numeric LU factorisations.
    pub lu_real: usize,
    /// Complex numeric LU factorisations.
    pub lu_complex: usize,
    /// Symbolic LU analyses (pattern changes).
    pub symbolic: usize,
    /// Solves with the factored matrices (one per real or complex block solve).
    pub linear_solves: usize,
    /// Where the wall time went.
    pub time: Timings,
}

/// Wall time (s) spent in each kind of work of the integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// The system's residual `g(t, y, ẏ)`.
    pub residual: f64,
    /// The system's Jacobians `∂g/∂y`, `∂g/∂ẏ` (and the pattern update).
    pub jacobian: f64,
    /// Numeric LU factorisations.
    pub factor: f64,
    /// Triangular solves.
    pub solve: f64,
}

/// Seconds since `start`.
fn since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
}

/// Integrator errors.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// The system failed where no smaller step can help (Jacobian, consistent `ẏ₀`, chart).
    System(SystemError),
    /// Steps kept failing down to `h_min`; the state is the last accepted point `t`.
    StepFailed {
        /// Time of the last accepted point.
        t: f64,
        /// Step size of the last attempt.
        h: f64,
        /// Reason of the last failure.
        reason: String,
    },
    /// Reaching the end time would take more than [`Options::max_steps`] step attempts
    /// (fixed steps: refused before the first step).
    TooManySteps {
        /// Time reached.
        t: f64,
        /// Steps needed (fixed steps) or attempted.
        steps: f64,
        /// The limit.
        limit: usize,
    },
    /// Sparse linear algebra failure that no smaller step can cure.
    Linear(String),
    /// Invalid input (dimensions, options, end time before the current time, snapshot).
    Invalid(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::System(e) => write!(f, "system error: {e}"),
            Error::StepFailed { t, h, reason } => {
                write!(f, "step failed at t = {t} with h = {h:e} < h_min: {reason}")
            }
            Error::TooManySteps { t, steps, limit } => write!(
                f,
                "{steps} internal steps exceed the limit of {limit} per call (t = {t})"
            ),
            Error::Linear(m) => write!(f, "linear algebra: {m}"),
            Error::Invalid(m) => write!(f, "invalid input: {m}"),
        }
    }
}

impl std::error::Error for Error {}

impl From<SystemError> for Error {
    fn from(e: SystemError) -> Self {
        Error::System(e)
    }
}

/// Controller, Newton and Jacobian history: everything besides `(t, y, ẏ)` and the previous
/// stage increments that influences the next steps.
#[derive(Clone, Copy, Debug, PartialEq)]
struct History {
    /// Next step-size proposal (0 = not yet chosen).
    h: f64,
    /// Gustafsson memory: last accepted step and its error.
    h_acc: f64,
    err_acc: f64,
    have_acc: bool,
    /// Newton `η` and `θ` of the last accepted step.
    eta: f64,
    theta: f64,
    /// No step accepted since initialisation.
    first: bool,
    /// The last attempt was rejected or failed.
    last_rejected: bool,
    /// Evaluate the Jacobian at the start of the next attempt.
    need_jac: bool,
    /// The cached Jacobian is fresh: evaluated at the current `(t, y, ẏ)` or at a Newton
    /// iterate of the attempt from it (re-evaluating it would not help a retry).
    jac_current: bool,
    /// Step size of the stored stage increments (extrapolation), 0 = none.
    h_prev: f64,
    /// Step size in the Newton matrices `λ/h M + J` of the cached Jacobian, 0 = none.
    h_factor: f64,
}

impl History {
    fn initial() -> Self {
        Self {
            h: 0.0,
            h_acc: 0.0,
            err_acc: 0.0,
            have_acc: false,
            eta: 1.0,
            theta: 0.0,
            first: true,
            last_rejected: false,
            need_jac: true,
            jac_current: false,
            h_prev: 0.0,
            h_factor: 0.0,
        }
    }

    const LEN: usize = 12;

    fn to_slice(self) -> [f64; Self::LEN] {
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        [
            self.h,
            self.h_acc,
            self.err_acc,
            b(self.have_acc),
            self.eta,
            self.theta,
            b(self.first),
            b(self.last_rejected),
            b(self.need_jac),
            b(self.jac_current),
            self.h_prev,
            self.h_factor,
        ]
    }

    fn from_slice(v: &[f64]) -> Self {
        let b = |x: f64| x != 0.0;
        Self {
            h: v[0],
            h_acc: v[1],
            err_acc: v[2],
            have_acc: b(v[3]),
            eta: v[4],
            theta: v[5],
            first: b(v[6]),
            last_rejected: b(v[7]),
            need_jac: b(v[8]),
            jac_current: b(v[9]),
            h_prev: v[10],
            h_factor: v[11],
        }
    }
}

/// Complete integrator state captured by [`Integrator::save`].
#[derive(Clone, Debug)]
pub struct Snapshot {
    stages: usize,
    t: f64,
    grid: TimeGrid,
    y: Vec<f64>,
    ydot: Vec<f64>,
    z_prev: Vec<f64>,
    hist: History,
    chart: Vec<f64>,
    /// Where the cached Jacobian was evaluated, when the next step would reuse it.
    linearisation: Option<Arc<Linearisation>>,
    /// The cached `(∂g/∂y, ∂g/∂ẏ)` themselves, shared with the integrator until it
    /// re-evaluates them (in memory only: a serialised snapshot re-evaluates them at the
    /// linearisation point).
    jacobian: Option<Arc<Jacobians>>,
}

/// The Jacobians `∂g/∂y`, `∂g/∂ẏ` as a snapshot shares them.
type Jacobians = (SparseColMat<usize, f64>, SparseColMat<usize, f64>);

/// The point `(t, y, ẏ)` where the cached Jacobian was evaluated and the system's chart
/// then ([`ImplicitSystem::save_chart`]): the system's Jacobians are a function of these
/// (deterministic, sequential), so [`Integrator::restore`] evaluates the same matrices
/// bit for bit from them. `O(n)` numbers instead of the matrices' `O(nnz)`.
#[derive(Clone, Debug, PartialEq)]
struct Linearisation {
    t: f64,
    y: Vec<f64>,
    ydot: Vec<f64>,
    chart: Vec<f64>,
}

/// Step sizes within this relative distance share the Newton matrices (the matrices are an
/// approximation of the exact Newton Jacobian anyway).
const FACTOR_REUSE_REL: f64 = 1e-8;

/// Tag of the serialised snapshot format.
const SNAPSHOT_TAG: f64 = 5.0e7 + 3.0;

impl Snapshot {
    /// Time of the snapshot.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// State `y` of the snapshot.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Derivative `ẏ` of the snapshot.
    pub fn ydot(&self) -> &[f64] {
        &self.ydot
    }

    /// Whether the snapshot carries the cached Jacobian (it does when the next step would reuse
    /// it): in memory the matrices, serialised ([`to_vec`](Self::to_vec)) the point where
    /// they were evaluated.
    pub fn has_jacobian(&self) -> bool {
        self.linearisation.is_some()
    }

    /// Serialise the snapshot: `[tag, s, n, t, grid origin, grid index, history…, y, ẏ,
    /// Z_prev, chart length, chart…, linearisation flag (0/1), then if 1: t, y, ẏ and the
    /// chart (length, values) where the cached Jacobian was evaluated]` — `O(n)` numbers.
    /// Neither the Jacobian nor its LU factors are stored: a restored integrator evaluates
    /// the Jacobian again at the stored point in the stored chart, and refactorises it with
    /// the stored step size of its factors (`h_factor`) before its next step, which
    /// reproduces both bit for bit (the system's evaluation is deterministic, the symbolic
    /// analysis depends only on the pattern, the sequential numeric factorisation only on
    /// the values), so replays are bit-identical.
    pub fn to_vec(&self) -> Vec<f64> {
        let lin_len = self
            .linearisation
            .as_deref()
            .map_or(0, |l| 2 + 2 * l.y.len() + l.chart.len());
        let mut v = Vec::with_capacity(
            8 + History::LEN + 2 * self.y.len() + self.z_prev.len() + self.chart.len() + lin_len,
        );
        v.extend_from_slice(&[
            SNAPSHOT_TAG,
            self.stages as f64,
            self.y.len() as f64,
            self.t,
            self.grid.origin,
            self.grid.index as f64,
        ]);
        v.extend_from_slice(&self.hist.to_slice());
        v.extend_from_slice(&self.y);
        v.extend_from_slice(&self.ydot);
        v.extend_from_slice(&self.z_prev);
        v.push(self.chart.len() as f64);
        v.extend_from_slice(&self.chart);
        match self.linearisation.as_deref() {
            Some(lin) => {
                v.push(1.0);
                v.push(lin.t);
                v.extend_from_slice(&lin.y);
                v.extend_from_slice(&lin.ydot);
                v.push(lin.chart.len() as f64);
                v.extend_from_slice(&lin.chart);
            }
            None => v.push(0.0),
        }
        v
    }

    /// Inverse of [`to_vec`](Self::to_vec); every count and index is checked.
    pub fn from_slice(data: &[f64]) -> Result<Self, Error> {
        let bad = || Error::Invalid("malformed snapshot".into());
        let head = 6 + History::LEN;
        if data.len() < head || data[0] != SNAPSHOT_TAG {
            return Err(bad());
        }
        let s = count(data[1]).ok_or_else(bad)?;
        let n = count(data[2]).ok_or_else(bad)?;
        let t = data[3];
        let grid = TimeGrid {
            origin: data[4],
            index: count(data[5]).ok_or_else(bad)? as u64,
        };
        if !t.is_finite() || !grid.origin.is_finite() {
            return Err(bad());
        }
        let hist = History::from_slice(&data[6..head]);
        let body = (2 + s)
            .checked_mul(n)
            .and_then(|b| b.checked_add(head))
            .ok_or_else(bad)?;
        if data.len() < body + 1 {
            return Err(bad());
        }
        let chart_len = count(data[body]).ok_or_else(bad)?;
        let chart_end = body + 1 + chart_len;
        if data.len() < chart_end + 1 {
            return Err(bad());
        }
        let rest = &data[chart_end + 1..];
        let linearisation = match data[chart_end] {
            0.0 if rest.is_empty() => None,
            1.0 => Some(Arc::new(read_linearisation(n, rest).ok_or_else(bad)?)),
            _ => return Err(bad()),
        };
        Ok(Self {
            stages: s,
            t,
            grid,
            y: data[head..head + n].to_vec(),
            ydot: data[head + n..head + 2 * n].to_vec(),
            z_prev: data[head + 2 * n..body].to_vec(),
            hist,
            chart: data[body + 1..chart_end].to_vec(),
            linearisation,
            jacobian: None,
        })
    }
}

/// The linearisation point written by [`Snapshot::to_vec`] (`t, y, ẏ, chart length,
/// chart`), exactly the rest of the data; `None` if the lengths do not fit or a number is not
/// finite.
fn read_linearisation(n: usize, data: &[f64]) -> Option<Linearisation> {
    let head = n.checked_mul(2)?.checked_add(2)?;
    let chart_len = count(*data.get(head - 1)?)?;
    if data.len() != head.checked_add(chart_len)? || data.iter().any(|x| !x.is_finite()) {
        return None;
    }
    Some(Linearisation {
        t: data[0],
        y: data[1..1 + n].to_vec(),
        ydot: data[1 + n..1 + 2 * n].to_vec(),
        chart: data[head..].to_vec(),
    })
}

/// A non-negative integer stored as `f64` (exact below 2⁵³), `None` otherwise.
fn count(x: f64) -> Option<usize> {
    (x >= 0.0 && x.fract() == 0.0 && x < 9.0e15).then_some(x as usize)
}

/// Why a step attempt failed.
enum Failure {
    /// Retry with `h · factor`.
    Soft { factor: f64, reason: String },
    /// Give up.
    Hard(Error),
}

/// Result of a converged Newton iteration.
struct Converged {
    iterations: usize,
    eta: f64,
    theta: f64,
}

/// Work vectors (allocated once).
struct Work {
    /// Stage increments `Z` (stage-major, `s·n`).
    z: Vec<f64>,
    /// Stage derivatives `K`.
    k: Vec<f64>,
    /// Residuals `G`, then transformed right-hand sides / increments.
    g: Vec<f64>,
    /// Newton increments `ΔZ`.
    dz: Vec<f64>,
    /// Stage state `y₀ + Zᵢ`.
    ys: Vec<f64>,
    /// Weights `atol' + rtol'|y|`.
    scale: Vec<f64>,
    /// Error estimate work vectors.
    e1: Vec<f64>,
    e2: Vec<f64>,
    e3: Vec<f64>,
    /// Per stage: the system prepared a change of basis ([`ImplicitSystem::stage_basis`]).
    rotated: [bool; 3],
}

impl Work {
    fn new(n: usize, s: usize) -> Self {
        Self {
            z: vec![0.0; s * n],
            k: vec![0.0; s * n],
            g: vec![0.0; s * n],
            dz: vec![0.0; s * n],
            ys: vec![0.0; n],
            scale: vec![0.0; n],
            e1: vec![0.0; n],
            e2: vec![0.0; n],
            e3: vec![0.0; n],
            rotated: [false; 3],
        }
    }
}

/// Radau IIA integrator for an [`ImplicitSystem`].
pub struct Integrator<S: ImplicitSystem> {
    system: S,
    opts: Options,
    tab: Tableau,
    n: usize,
    /// Calibrated tolerances `rtol'`, `atol'` and Newton tolerance `κ`.
    rtol: f64,
    atol: f64,
    kappa: f64,
    t: f64,
    /// The fixed-step time grid (`t = origin + index·dt` at a grid point).
    grid: TimeGrid,
    y: Vec<f64>,
    ydot: Vec<f64>,
    /// Stage increments of the last accepted step (extrapolation).
    z_prev: Vec<f64>,
    hist: History,
    /// Cached `∂g/∂y` and `∂g/∂ẏ`.
    jy: SparseColMat<usize, f64>,
    jyd: SparseColMat<usize, f64>,
    /// A copy of `(jy, jyd)` shared by the snapshots taken since the last evaluation (every
    /// communication point saves one: they share it instead of copying the matrices).
    shared_jacobian: OnceCell<Arc<Jacobians>>,
    /// Where `(jy, jyd)` were evaluated (for the snapshots).
    linearisation: Option<Arc<Linearisation>>,
    lin: Option<NewtonMatrices>,
    /// The numeric factorisations match the cached Jacobian and `hist.h_factor`.
    factors_valid: bool,
    work: Work,
    counters: Counters,
}

/// An empty `n × n` sparse matrix.
fn empty_matrix(n: usize) -> SparseColMat<usize, f64> {
    SparseColMat::new(
        SymbolicSparseColMat::new_checked(n, n, vec![0; n + 1], None, Vec::new()),
        Vec::new(),
    )
}

/// `out = A x`.
fn sp_mul(a: &SparseColMat<usize, f64>, x: &[f64], out: &mut [f64]) {
    out.fill(0.0);
    let sym = a.symbolic();
    let (rows, vals) = (sym.row_idx(), a.val());
    for (j, &xj) in x.iter().enumerate() {
        for p in sym.col_range(j) {
            out[rows[p]] += vals[p] * xj;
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
/// *Solving ODEs II*, §VII.3–4). Only the Newton stopping test uses these weights.
fn velocity_weights(scale: &mut [f64], h: f64) {
    let half = scale.len() / 2;
    let (q, w) = scale.split_at_mut(half);
    for (sw, sq) in w.iter_mut().zip(q.iter()) {
        *sw = sw.max(sq / h);
    }
}

/// The most halvings of a fixed step on Newton failures (`h/2¹²`) before the step is reported
/// failed ([`Error::StepFailed`]): a step that needs more is not a question of its size.
const MAX_STEP_CUTS: i32 = 12;

/// Weighted RMS norm `√(Σ (vᵢ/wᵢ)² / len)` over a vector made of blocks of `w.len()`.
fn wrms(v: &[f64], w: &[f64]) -> f64 {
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
/// of blocks is `out.len()/n`, at most 3).
fn combine(out: &mut [f64], c: &Small, src: &[f64], n: usize, f: f64) {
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

impl<S: ImplicitSystem> Integrator<S> {
    /// New integrator at `(t0, y0)`; `ẏ₀` is computed from `g(t₀, y₀, ẏ₀) = 0`.
    pub fn new(system: S, t0: f64, y0: &[f64], opts: Options) -> Result<Self, Error> {
        let mut me = Self::allocate(system, t0, y0, opts)?;
        me.consistent_ydot()?;
        Ok(me)
    }

    /// New integrator at `(t0, y0, ẏ₀)` with a given (consistent) `ẏ₀`.
    pub fn with_ydot(
        system: S,
        t0: f64,
        y0: &[f64],
        ydot0: &[f64],
        opts: Options,
    ) -> Result<Self, Error> {
        let mut me = Self::allocate(system, t0, y0, opts)?;
        if ydot0.len() != me.n {
            return Err(Error::Invalid("ẏ₀ has the wrong length".into()));
        }
        me.ydot.copy_from_slice(ydot0);
        Ok(me)
    }

    fn allocate(system: S, t0: f64, y0: &[f64], opts: Options) -> Result<Self, Error> {
        validate(&opts)?;
        let n = system.dim();
        if n == 0 {
            return Err(Error::Invalid("empty system".into()));
        }
        if y0.len() != n {
            return Err(Error::Invalid(format!(
                "y₀ has length {}, system dimension {n}",
                y0.len()
            )));
        }
        let tab = Tableau::new(opts.stages);
        let s = tab.s;
        let (rtol, atol, kappa) = calibrated(&opts, s);
        Ok(Self {
            system,
            tab,
            n,
            rtol,
            atol,
            kappa,
            t: t0,
            grid: TimeGrid::at(t0),
            y: y0.to_vec(),
            ydot: vec![0.0; n],
            z_prev: vec![0.0; s * n],
            hist: History::initial(),
            jy: empty_matrix(n),
            jyd: empty_matrix(n),
            shared_jacobian: OnceCell::new(),
            linearisation: None,
            lin: None,
            factors_valid: false,
            work: Work::new(n, s),
            counters: Counters::default(),
            opts,
        })
    }

    /// Changes `rtol` and `atol` for the next steps (recalibrating the error weights and
    /// the Newton tolerance); the state is untouched. Refused, changing nothing, if the
    /// options would be invalid.
    pub fn set_tolerances(&mut self, rtol: f64, atol: f64) -> Result<(), Error> {
        let opts = Options {
            rtol,
            atol,
            ..self.opts.clone()
        };
        validate(&opts)?;
        (self.rtol, self.atol, self.kappa) = calibrated(&opts, self.tab.s);
        self.opts = opts;
        Ok(())
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Current derivative `ẏ` (consistent: `g(t, y, ẏ) ≈ 0`).
    pub fn ydot(&self) -> &[f64] {
        &self.ydot
    }

    /// Next step-size proposal of the adaptive mode (0 before the first step).
    pub fn h_next(&self) -> f64 {
        self.hist.h
    }

    /// Options in use.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// Work counters.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// Reset the work counters.
    pub fn reset_counters(&mut self) {
        self.counters = Counters::default();
    }

    /// The system.
    pub fn system(&self) -> &S {
        &self.system
    }

    /// The system, mutably (call [`invalidate_jacobian`](Self::invalidate_jacobian) after
    /// changes that affect the Jacobian, and [`set_state`](Self::set_state) after changes that
    /// make `ẏ` inconsistent).
    pub fn system_mut(&mut self) -> &mut S {
        &mut self.system
    }

    /// Consume the integrator, returning the system.
    pub fn into_system(self) -> S {
        self.system
    }

    /// Force a fresh Jacobian (and factorisation) at the next step.
    pub fn invalidate_jacobian(&mut self) {
        self.hist.need_jac = true;
        self.hist.jac_current = false;
    }

    /// Restart from `(t, y)` (and `ẏ`, computed if `None`), forgetting the step history.
    pub fn set_state(&mut self, t: f64, y: &[f64], ydot: Option<&[f64]>) -> Result<(), Error> {
        if y.len() != self.n || ydot.is_some_and(|v| v.len() != self.n) {
            return Err(Error::Invalid("state has the wrong length".into()));
        }
        self.t = t;
        self.grid = TimeGrid::at(t);
        self.y.copy_from_slice(y);
        self.hist = History::initial();
        self.factors_valid = false;
        match ydot {
            Some(v) => {
                self.ydot.copy_from_slice(v);
                Ok(())
            }
            None => self.consistent_ydot(),
        }
    }

    /// Capture the complete state (see the module documentation).
    pub fn save(&self) -> Snapshot {
        let mut chart = Vec::new();
        self.system.save_chart(&mut chart);
        let keep_jac = !self.opts.refactor_on_advance && !self.hist.need_jac && self.lin.is_some();
        Snapshot {
            stages: self.tab.s,
            t: self.t,
            grid: self.grid,
            y: self.y.clone(),
            ydot: self.ydot.clone(),
            z_prev: self.z_prev.clone(),
            hist: self.hist,
            chart,
            linearisation: self.linearisation.clone().filter(|_| keep_jac),
            jacobian: keep_jac.then(|| {
                Arc::clone(
                    self.shared_jacobian
                        .get_or_init(|| Arc::new((self.jy.clone(), self.jyd.clone()))),
                )
            }),
        }
    }

    /// Return to a state captured by [`save`](Self::save) (or [`Snapshot::from_slice`]).
    pub fn restore(&mut self, snap: &Snapshot) -> Result<(), Error> {
        let n = self.n;
        if snap.stages != self.tab.s
            || snap.y.len() != n
            || snap.ydot.len() != n
            || snap.z_prev.len() != self.tab.s * n
        {
            return Err(Error::Invalid(
                "snapshot does not match this integrator".into(),
            ));
        }
        self.system.restore_chart(&snap.chart)?;
        self.t = snap.t;
        self.grid = snap.grid;
        self.y.copy_from_slice(&snap.y);
        self.ydot.copy_from_slice(&snap.ydot);
        self.z_prev.copy_from_slice(&snap.z_prev);
        self.hist = snap.hist;
        self.factors_valid = false;
        self.shared_jacobian = OnceCell::new();
        self.linearisation = snap.linearisation.clone();
        match (&snap.jacobian, &snap.linearisation) {
            (Some(shared), _) => {
                self.jy = shared.0.clone();
                self.jyd = shared.1.clone();
                self.shared_jacobian = OnceCell::from(Arc::clone(shared));
            }
            (None, Some(lin)) => self.relinearise(lin, &snap.chart)?,
            (None, None) => {
                self.hist.need_jac = true;
                self.hist.jac_current = false;
                return Ok(());
            }
        }
        self.update_pattern().map_err(|f| match f {
            Failure::Hard(e) => e,
            Failure::Soft { reason, .. } => Error::Linear(reason),
        })
    }

    /// Evaluate the Jacobians again at a snapshot's linearisation point, in the chart they
    /// were evaluated in (the system's linearisation point is set as then), and go back to
    /// the snapshot's chart `chart`.
    fn relinearise(&mut self, lin: &Linearisation, chart: &[f64]) -> Result<(), Error> {
        self.system.restore_chart(&lin.chart)?;
        self.counters.jacobians += 1;
        let clock = Instant::now();
        let r = self
            .system
            .jacobians(lin.t, &lin.y, &lin.ydot, &mut self.jy, &mut self.jyd);
        self.system.keep_linearisation();
        self.counters.time.jacobian += since(clock);
        self.system.restore_chart(chart)?;
        r.map_err(Error::System)
    }

    /// Advance exactly to `t_end` (fixed or adaptive steps, [`Options::mode`]).
    pub fn advance_to(&mut self, t_end: f64) -> Result<(), Error> {
        if !t_end.is_finite() || t_end < self.t {
            return Err(Error::Invalid(format!(
                "end time {t_end} before the current time {}",
                self.t
            )));
        }
        if t_end == self.t {
            return Ok(());
        }
        if self.opts.refactor_on_advance {
            self.invalidate_jacobian();
        }
        match self.opts.mode {
            StepMode::Fixed { h } => {
                if self.t != self.grid.time(self.grid.index, h) {
                    self.grid = TimeGrid::at(self.t);
                }
                let result = match self.grid.point_near(t_end, h) {
                    Some(k) => self.grid_steps(h, k),
                    None => self.equal_steps(h, t_end),
                };
                if self.t != self.grid.time(self.grid.index, h) {
                    self.grid = TimeGrid::at(self.t);
                }
                result
            }
            StepMode::Adaptive => self.adaptive_to(t_end),
        }
    }

    /// Steps of exactly `dt` from the current grid point to grid point `k`, each to
    /// `t₀ + (j + 1)·dt`.
    fn grid_steps(&mut self, dt: f64, k: u64) -> Result<(), Error> {
        let count = k - self.grid.index;
        if count > self.opts.max_steps as u64 {
            return Err(Error::TooManySteps {
                t: self.t,
                steps: count as f64,
                limit: self.opts.max_steps,
            });
        }
        while self.grid.index < k {
            let target = self.grid.time(self.grid.index + 1, dt);
            self.fixed_step(dt, target)?;
            self.grid.index += 1;
        }
        Ok(())
    }

    /// `n = ⌈(t_end − t)/dt − 10⁻⁹⌉` equal steps landing on `t_end` (off the grid), which
    /// is then the grid's new origin.
    fn equal_steps(&mut self, dt: f64, t_end: f64) -> Result<(), Error> {
        let t_start = self.t;
        let span = t_end - t_start;
        let count = ((span / dt) - 1e-9).ceil().max(1.0);
        if count > self.opts.max_steps as f64 {
            return Err(Error::TooManySteps {
                t: self.t,
                steps: count,
                limit: self.opts.max_steps,
            });
        }
        let hh = span / count;
        let count = count as usize;
        for i in 0..count {
            let target = if i + 1 == count {
                t_end
            } else {
                t_start + (i + 1) as f64 * hh
            };
            self.fixed_step(hh, target)?;
        }
        self.grid = TimeGrid::at(t_end);
        Ok(())
    }

    /// One step of size `h` without error control, in either mode (on Newton failure the step
    /// is covered by halved sub-steps).
    pub fn step(&mut self, h: f64) -> Result<(), Error> {
        if !gt(h, 0.0) || !h.is_finite() {
            return Err(Error::Invalid(format!("step size {h}")));
        }
        if self.opts.refactor_on_advance {
            self.invalidate_jacobian();
        }
        let target = self.t + h;
        let result = self.fixed_step(h, target);
        self.grid = TimeGrid::at(self.t);
        result
    }

    // ----------------------------------------------------------------------------------------
    // Step drivers
    // ----------------------------------------------------------------------------------------

    /// Cover `[t, target]` starting with one step of `h`; halve on Newton failure (after a
    /// fresh Jacobian did not help), at most [`MAX_STEP_CUTS`] times below `h`, and double
    /// again after each accepted sub-step, back to `h`: a hard spot costs a few sub-steps,
    /// not the rest of the interval.
    fn fixed_step(&mut self, h: f64, target: f64) -> Result<(), Error> {
        let mut hh = h;
        let mut first_try = true;
        let mut attempts = 0usize;
        while self.t < target {
            let remaining = target - self.t;
            let (h_try, t_to) = if first_try {
                (h, target)
            } else if hh >= remaining * (1.0 - 1e-12) {
                (remaining, target)
            } else {
                (hh, self.t + hh)
            };
            attempts += 1;
            if attempts > self.opts.max_steps {
                return Err(Error::TooManySteps {
                    t: self.t,
                    steps: attempts as f64,
                    limit: self.opts.max_steps,
                });
            }
            match self.newton(h_try) {
                Ok(conv) => {
                    self.accept_step(h_try, t_to, &conv);
                    first_try = false;
                    hh = (2.0 * h_try).min(h);
                }
                Err(Failure::Hard(e)) => return Err(e),
                Err(Failure::Soft { reason, .. }) => {
                    self.counters.newton_failures += 1;
                    self.hist.last_rejected = true;
                    first_try = false;
                    hh = h_try;
                    if self.hist.jac_current {
                        hh *= 0.5;
                    } else {
                        self.hist.need_jac = true;
                    }
                    if hh < self.opts.h_min || hh < h * 0.5f64.powi(MAX_STEP_CUTS) {
                        return Err(Error::StepFailed {
                            t: self.t,
                            h: hh,
                            reason,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Error-controlled steps up to `t_end`.
    fn adaptive_to(&mut self, t_end: f64) -> Result<(), Error> {
        if self.hist.h <= 0.0 {
            self.hist.h = self.initial_step(t_end - self.t);
        }
        let mut attempts = 0usize;
        while self.t < t_end {
            attempts += 1;
            if attempts > self.opts.max_steps {
                return Err(Error::TooManySteps {
                    t: self.t,
                    steps: attempts as f64,
                    limit: self.opts.max_steps,
                });
            }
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
        Ok(())
    }

    /// Step size and end point of the next step towards `t_end`: the remaining interval is
    /// split into `m = ⌈remaining/h_plan − 10⁻⁴⌉` equal steps (a step may be stretched by at
    /// most 10⁻⁴ of itself in total, as RADAU5 stretches its last step; equal steps keep the
    /// factorisations valid across the interval, where a clipped last step would cost two
    /// refactorisations per interval). With `h_plan` equal to the previous step, `m` drops by
    /// one and `h` is unchanged.
    fn distribute(&self, h_plan: f64, t_end: f64) -> (f64, f64) {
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
    fn initial_step(&self, span: f64) -> f64 {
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
    fn error_test(&mut self, h: f64, t_to: f64, conv: &Converged) -> Result<(), String> {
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

    /// Commit a converged step of size `h` ending at `t_to` (state from `work.z`, `work.k`).
    fn accept_step(&mut self, h: f64, t_to: f64, conv: &Converged) {
        let n = self.n;
        let s = self.tab.s;
        let last = (s - 1) * n;
        for i in 0..n {
            self.y[i] += self.work.z[last + i];
        }
        self.ydot.copy_from_slice(&self.work.k[last..last + n]);
        self.z_prev.copy_from_slice(&self.work.z);
        self.t = t_to;
        self.hist.h_prev = h;
        self.hist.eta = conv.eta;
        if conv.iterations > 1 {
            self.hist.theta = conv.theta;
        }
        self.hist.first = false;
        self.hist.last_rejected = false;
        self.hist.jac_current = false;
        self.hist.need_jac = self.hist.theta > self.opts.jacobian_reuse_theta;
        self.counters.steps += 1;
        self.system.accept(self.t, &mut self.y, &mut self.ydot);
    }

    // ----------------------------------------------------------------------------------------
    // Newton
    // ----------------------------------------------------------------------------------------

    /// Solve the stage equations for a step of size `h` from the current state into
    /// `work.z` (increments) and `work.k` (derivatives). Does not modify the accepted state.
    fn newton(&mut self, h: f64) -> Result<Converged, Failure> {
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
        if self.lin.as_ref().is_some_and(|l| l.second_order()) {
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
    fn refresh_at_iterate(&mut self, h: f64) -> Result<(), Failure> {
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
    fn starting_values(&mut self, h: f64) {
        let n = self.n;
        if self.opts.extrapolate && self.hist.h_prev > 0.0 {
            let w = self.tab.extrapolation_weights(h / self.hist.h_prev);
            combine(&mut self.work.z, &w, &self.z_prev, n, 1.0);
        } else {
            for (zi, ci) in self.work.z.chunks_exact_mut(n).zip(self.tab.c) {
                for (z, yd) in zi.iter_mut().zip(&self.ydot) {
                    *z = ci * h * yd;
                }
            }
        }
    }

    /// `K = (A⁻¹ ⊗ I) Z / h` into `work.k`.
    fn stage_derivatives(&mut self, h: f64) {
        combine(
            &mut self.work.k,
            &self.tab.a_inv,
            &self.work.z,
            self.n,
            1.0 / h,
        );
    }

    /// `Gᵢ = g(t₀ + cᵢ h, y₀ + Zᵢ, Kᵢ)` into `work.g`.
    fn stage_residuals(&mut self, h: f64) -> Result<(), Failure> {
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
    fn newton_increment(&mut self) -> Result<(), Failure> {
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
            lin.solve_real(RealSlot::Newton, &mut w.dz[..n])
                .map_err(hard)?;
        }
        let (re, im) = w.dz[fc * n..(fc + 2) * n].split_at_mut(n);
        self.counters.linear_solves += 1;
        lin.solve_complex(re, im).map_err(hard)?;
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
    fn evaluate_jacobian(&mut self) -> Result<(), Failure> {
        self.linearise(None)
            .map_err(|e| Failure::Hard(Error::System(e)))?;
        self.update_pattern()
    }

    /// Evaluate `J`, `M` at the current point (`None`) or at the last stage's Newton iterate
    /// `(t₀ + h, y₀ + Z_s, K_s)` (`Some(h)`, with `work.ys` and `work.k` up to date), and tell
    /// the system it is the linearisation point of the Newton matrices.
    fn linearise(&mut self, iterate: Option<f64>) -> Result<(), SystemError> {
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
    fn update_pattern(&mut self) -> Result<(), Failure> {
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
    fn factor(&mut self, h: f64) -> Result<(), Failure> {
        let clock = Instant::now();
        let r = self.factor_matrices(h);
        self.counters.time.factor += since(clock);
        r
    }

    /// [`factor`](Self::factor) without the clock.
    fn factor_matrices(&mut self, h: f64) -> Result<(), Failure> {
        self.factors_valid = false;
        let lin = self
            .lin
            .as_mut()
            .ok_or_else(|| Failure::Hard(Error::Linear("no matrices".into())))?;
        let tab = &self.tab;
        if let Some(g) = tab.gamma {
            self.counters.lu_real += 1;
            lin.factor_real(RealSlot::Newton, g / h, 1.0, &self.jy, &self.jyd)
                .map_err(lu_failure)?;
        } else if self.opts.mode == StepMode::Adaptive {
            self.counters.lu_real += 1;
            lin.factor_real(
                RealSlot::Estimator,
                tab.est_lambda / h,
                1.0,
                &self.jy,
                &self.jyd,
            )
            .map_err(lu_failure)?;
        }
        self.counters.lu_complex += 1;
        lin.factor_complex(c64::new(tab.alpha / h, tab.beta / h), &self.jy, &self.jyd)
            .map_err(lu_failure)?;
        self.hist.h_factor = h;
        self.factors_valid = true;
        Ok(())
    }

    /// Filtered error estimate (module documentation) of the converged step in `work`.
    fn estimate(&mut self, h: f64) -> Result<f64, String> {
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
        sp_mul(&self.jyd, &w.e1, &mut w.e2);
        sp_mul(&self.jyd, &self.ydot, &mut w.e3);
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

    /// Solve `g(t, y, ẏ) = 0` for `ẏ` by Newton with `M = ∂g/∂ẏ` (exact in one iteration for
    /// `g` affine in `ẏ`; a second one refines roundoff).
    fn consistent_ydot(&mut self) -> Result<(), Error> {
        let n = self.n;
        let as_error = |f: Failure| match f {
            Failure::Hard(e) => e,
            Failure::Soft { reason, .. } => Error::Linear(reason),
        };
        self.ydot.fill(0.0);
        self.counters.jacobians += 1;
        self.shared_jacobian = OnceCell::new();
        self.linearisation = None;
        self.system
            .jacobians(self.t, &self.y, &self.ydot, &mut self.jy, &mut self.jyd)?;
        self.update_pattern().map_err(as_error)?;
        let lin = self
            .lin
            .as_mut()
            .ok_or_else(|| Error::Linear("no matrices".into()))?;
        self.counters.lu_real += 1;
        lin.factor_real(RealSlot::Newton, 1.0, 0.0, &self.jy, &self.jyd)
            .map_err(|e| Error::Linear(format!("mass matrix: {}", e.0)))?;
        let mut g = vec![0.0; n];
        for _ in 0..2 {
            self.counters.residuals += 1;
            self.system.residual(self.t, &self.y, &self.ydot, &mut g)?;
            lin.solve_real(RealSlot::Newton, &mut g)
                .map_err(|e| Error::Linear(e.0))?;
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
fn solve_in_basis<S: ImplicitSystem>(
    lin: &mut NewtonMatrices,
    system: &S,
    basis: Option<usize>,
    slot: RealSlot,
    v: &mut [f64],
) -> Result<(), String> {
    if let Some(i) = basis {
        system.apply_stage_basis(i, v, true);
    }
    lin.solve_real(slot, v).map_err(|e| e.0)?;
    if let Some(i) = basis {
        system.apply_stage_basis(i, v, false);
    }
    Ok(())
}

fn soft(factor: f64, reason: impl Into<String>) -> Failure {
    Failure::Soft {
        factor,
        reason: reason.into(),
    }
}

fn hard(e: linsys::LinearError) -> Failure {
    Failure::Hard(Error::Linear(e.0))
}

/// A failed numeric factorisation depends on `h`: retry smaller.
fn lu_failure(e: linsys::LinearError) -> Failure {
    soft(0.5, e.0)
}

/// `a > b`, false for NaN (keeps the validation below NaN-proof and readable).
fn gt(a: f64, b: f64) -> bool {
    a > b
}

/// The calibrated tolerances `rtol'`, `atol'` and the Newton tolerance `κ` of `s` stages.
fn calibrated(opts: &Options, s: usize) -> (f64, f64, f64) {
    let rtol = 0.1 * opts.rtol.powf((s + 1) as f64 / (2 * s) as f64);
    let atol = rtol * opts.atol / opts.rtol;
    // Below 10ε/rtol' the increments are roundoff and θ is noise (RADAU5's floor).
    let floor = 10.0 * f64::EPSILON / rtol;
    let kappa = opts
        .newton_tol
        .unwrap_or_else(|| 0.03f64.min(rtol.sqrt()))
        .max(floor);
    (rtol, atol, kappa)
}

fn validate(o: &Options) -> Result<(), Error> {
    let bad = |m: &str| Err(Error::Invalid(m.into()));
    if !gt(o.rtol, 10.0 * f64::EPSILON) || !gt(o.atol, 0.0) {
        return bad("tolerances must be positive (rtol > 10ε)");
    }
    if let StepMode::Fixed { h } = o.mode {
        if !gt(h, 0.0) || !h.is_finite() {
            return bad("fixed step must be positive");
        }
    }
    if !gt(o.h_min, 0.0) || !gt(o.h_max, o.h_min) {
        return bad("need 0 < h_min < h_max");
    }
    let in_range = |x: f64, lo: f64, hi: f64| gt(x, lo) && x <= hi;
    if !in_range(o.safety, 0.0, 1.0)
        || !in_range(o.min_factor, 0.0, 1.0 - f64::EPSILON)
        || !gt(o.max_factor, 1.0)
    {
        return bad("controller factors out of range");
    }
    if o.max_newton_iter < 1 {
        return bad("max_newton_iter must be ≥ 1");
    }
    if o.newton_tol.is_some_and(|k| !gt(k, 0.0)) {
        return bad("newton_tol must be positive");
    }
    Ok(())
}
