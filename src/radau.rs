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
//! `h` (`velocity_weights`), except under error control of the whole state, whose estimate
//! would measure the velocity errors that admits. When the contraction is too slow or
//! diverges, the iteration re-linearises once at its current iterate (the end of the step,
//! `refresh_in_step`) and goes on before it gives up; a system may carry the Newton matrices
//! to each stage by a local change of basis ([`ImplicitSystem::stage_basis`]: a beam rotates
//! each node's blocks with the node). `J` and `M` are reused across
//! iterations and across steps: after an accepted step a new Jacobian is evaluated only if the
//! last contraction rate `θ` exceeded [`Options::jacobian_reuse_theta`]; the factorisations are
//! redone only when `h` (beyond a relative `10⁻⁸`, so that `span/count` roundoff does not
//! count) or the Jacobian changes. The step size is kept when the controller proposes a ratio
//! within [`Options::keep_step_band`], and the interval to `t_end` is covered by equal steps, so
//! that landing on a communication point costs at most one refactorisation. Newton starting
//! values extrapolate the collocation polynomial of the last accepted step (first step:
//! `Zᵢ = cᵢ h ẏ₀`), in the coordinates of [`ImplicitSystem::flatten`] (a beam's rotation
//! increments as rotation vectors), then made increments from the last step's end in the
//! current chart by [`ImplicitSystem::rechart`] (a beam composes the rotations; only the
//! number of iterations depends on it).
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
//! the chart where it was evaluated (in memory also the matrices, shared). [`Snapshot::write`]
//! serialises all of it in `O(n)` numbers through the state codec, without the matrices: restoring a serialised
//! snapshot evaluates the Jacobian again at that point in that chart, and the LU factors are
//! recomputed on the first step after a restore, deterministically (the system's evaluation
//! and sequential faer; symbolic analysis from the pattern alone), so that replays after a
//! restore — in the same integrator or, from the serialised numbers, in another one — are
//! bit-identical to the uninterrupted run. With [`Options::refactor_on_advance`] every [`Integrator::advance_to`] /
//! [`Integrator::step`] starts with a fresh Jacobian instead (the snapshot then carries none).

mod band;
mod control;
mod grid;
mod kernels;
mod linsys;
mod newton;
mod options;
mod snapshot;
pub mod tableau;
#[cfg(test)]
mod tests;

use faer::c64;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
pub use grid::TimeGrid;
use linsys::{LinearError, MassMatrix, NewtonMatrices, RealSlot};
use options::{calibrated, gt, validate};
pub use options::{Counters, Error, Options, StepMode, Timings};
pub use snapshot::Snapshot;
use snapshot::{History, Jacobians, Linearisation};
use std::cell::OnceCell;
use std::fmt;
use std::ops::ControlFlow;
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

    /// `dg_dydot = ∂g/∂ẏ = M` alone at `(t, y, ẏ)`, as [`jacobians`](Self::jacobians) gives
    /// it: all that the consistent `ẏ₀` needs. Default: both Jacobians, `∂g/∂y` discarded;
    /// a system whose `∂g/∂y` is costly gives `M` by itself.
    fn mass_matrix(
        &mut self,
        t: f64,
        y: &[f64],
        ydot: &[f64],
        dg_dydot: &mut SparseColMat<usize, f64>,
    ) -> Result<(), SystemError> {
        let mut dg_dy = empty_matrix(self.dim());
        self.jacobians(t, y, ydot, &mut dg_dy, dg_dydot)
    }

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

    /// Rewrite `v`, an increment of the state from the start of a step, in coordinates in
    /// which smooth motions are smooth curves (e.g. a rotation at a constant rate is linear in
    /// its rotation vector, not in its rotation parameters): the integrator extrapolates the
    /// stage increments of the last step in them for the Newton starting values of the next.
    /// Default: nothing (the state is a vector).
    fn flatten(&self, _v: &mut [f64]) {}

    /// Rewrite each of the increments `stages` (one after another, `end.len()` each) of the
    /// state from the start of the last accepted step, in the coordinates of
    /// [`flatten`](Self::flatten), as the increment from the step's end `end` (the step's own
    /// increment, in the same coordinates) in the state's coordinates and the current chart:
    /// `v ← v ⊖ end`. Default: `v − end`. A system with incremental rotations composes them
    /// instead, since rotations do not add; a system that overrides `flatten` must override
    /// this too (the default does not undo `flatten`).
    fn rechart(&self, end: &[f64], stages: &mut [f64]) {
        for v in stages.chunks_exact_mut(end.len()) {
            for (x, e) in v.iter_mut().zip(end) {
                *x -= e;
            }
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

    /// The system's helper thread, which the factorisations and solves of long bands share
    /// between the system's own calls (it is idle then). Default: none.
    fn helper(&mut self) -> Option<&mut crate::worker::Helper> {
        None
    }
}

/// Seconds since `start`.
fn since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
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

/// What [`Integrator::advance_observed`] calls after each accepted step:
/// `(system, t, y, ẏ)`; [`ControlFlow::Break`] ends the call at that step.
pub type Observer<'a, S> = dyn FnMut(&mut S, f64, &[f64], &[f64]) -> ControlFlow<()> + 'a;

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
    /// Stage increments of the last accepted step, flattened (extrapolation).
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

/// The most halvings of a fixed step on Newton failures (`h/2¹²`) before the step is reported
/// failed ([`Error::StepFailed`]): a step that needs more is not a question of its size.
const MAX_STEP_CUTS: i32 = 12;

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
        let mut snap = Snapshot {
            stages: self.tab.s,
            t: self.t,
            grid: self.grid,
            y: Vec::new(),
            ydot: Vec::new(),
            z_prev: Vec::new(),
            hist: self.hist,
            chart: Vec::new(),
            linearisation: None,
            jacobian: None,
        };
        self.save_into(&mut snap);
        snap
    }

    /// [`save`](Self::save) into `snap`, reusing its vectors (no allocation once they have
    /// the sizes of this integrator, except the first share of a new Jacobian).
    pub fn save_into(&self, snap: &mut Snapshot) {
        let keep_jac = !self.opts.refactor_on_advance && !self.hist.need_jac && self.lin.is_some();
        snap.stages = self.tab.s;
        snap.t = self.t;
        snap.grid = self.grid;
        snap.y.clone_from(&self.y);
        snap.ydot.clone_from(&self.ydot);
        snap.z_prev.clone_from(&self.z_prev);
        snap.hist = self.hist;
        snap.chart.clear();
        self.system.save_chart(&mut snap.chart);
        snap.linearisation = self.linearisation.clone().filter(|_| keep_jac);
        snap.jacobian = keep_jac.then(|| {
            Arc::clone(
                self.shared_jacobian
                    .get_or_init(|| Arc::new((self.jy.clone(), self.jyd.clone()))),
            )
        });
    }

    /// The current time, state and derivative with the system, mutably: what outputs
    /// computed by the system from the integrator's state need, without copying the state.
    pub fn state_and_system(&mut self) -> (f64, &[f64], &[f64], &mut S) {
        (self.t, &self.y, &self.ydot, &mut self.system)
    }

    /// Return to a state captured by [`save`](Self::save) (or [`Snapshot::read`]).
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
        self.advance_observed(t_end, &mut |_, _, _, _| ControlFlow::Continue(()))
            .map(|_| ())
    }

    /// [`Integrator::advance_to`], calling `observe(system, t, y, ẏ)` after every accepted
    /// internal step (e.g. to follow a quantity along the path at the resolution of the
    /// steps, independent of where the caller samples). When it answers
    /// [`ControlFlow::Break`] the call ends at that step and returns `Break`: the state is
    /// that accepted step, from which later calls continue as from a communication point
    /// there (off the time grid: the grid is re-based at it). `Continue` when `t_end` was
    /// reached.
    pub fn advance_observed(
        &mut self,
        t_end: f64,
        observe: &mut Observer<'_, S>,
    ) -> Result<ControlFlow<()>, Error> {
        if !t_end.is_finite() || t_end < self.t {
            return Err(Error::Invalid(format!(
                "end time {t_end} before the current time {}",
                self.t
            )));
        }
        if t_end == self.t {
            return Ok(ControlFlow::Continue(()));
        }
        if self.opts.refactor_on_advance {
            self.invalidate_jacobian();
        }
        match self.opts.mode {
            StepMode::Fixed { h } => {
                self.rebase_off_grid(h);
                let result = match self.grid.point_near(t_end, h) {
                    Some(k) => self.grid_steps(h, k, observe),
                    None => self.equal_steps(h, t_end, observe),
                };
                self.rebase_off_grid(h);
                result
            }
            StepMode::Adaptive => match self.opts.communication_grid {
                Some(period) => {
                    self.rebase_off_grid(period);
                    let result = match self.grid.point_near(t_end, period) {
                        Some(k) => {
                            let flow = self.adaptive_to(self.grid.time(k, period), observe)?;
                            if flow.is_continue() {
                                self.grid.index = k;
                            }
                            Ok(flow)
                        }
                        None => self.adaptive_to(t_end, observe),
                    };
                    self.rebase_off_grid(period);
                    result
                }
                None => self.adaptive_to(t_end, observe),
            },
        }
    }

    /// Re-bases the time grid of step `period` at the current time if that is off the grid.
    fn rebase_off_grid(&mut self, period: f64) {
        if self.t != self.grid.time(self.grid.index, period) {
            self.grid = TimeGrid::at(self.t);
        }
    }

    /// `Err(TooManySteps)` when `steps` (planned steps or attempts of one call) exceed
    /// [`Options::max_steps`].
    fn within_step_limit(&self, steps: f64) -> Result<(), Error> {
        if steps > self.opts.max_steps as f64 {
            return Err(Error::TooManySteps {
                t: self.t,
                steps,
                limit: self.opts.max_steps,
            });
        }
        Ok(())
    }

    /// Steps of exactly `dt` from the current grid point to grid point `k`, each to
    /// `t₀ + (j + 1)·dt`.
    fn grid_steps(
        &mut self,
        dt: f64,
        k: u64,
        observe: &mut Observer<'_, S>,
    ) -> Result<ControlFlow<()>, Error> {
        let count = k - self.grid.index;
        self.within_step_limit(count as f64)?;
        while self.grid.index < k {
            let target = self.grid.time(self.grid.index + 1, dt);
            if self.fixed_step(dt, target, observe)?.is_break() {
                // on the next grid point only if the step reached it
                if self.t == target {
                    self.grid.index += 1;
                }
                return Ok(ControlFlow::Break(()));
            }
            self.grid.index += 1;
        }
        Ok(ControlFlow::Continue(()))
    }

    /// `n = ⌈(t_end − t)/dt − 10⁻⁹⌉` equal steps landing on `t_end` (off the grid), which
    /// is then the grid's new origin.
    fn equal_steps(
        &mut self,
        dt: f64,
        t_end: f64,
        observe: &mut Observer<'_, S>,
    ) -> Result<ControlFlow<()>, Error> {
        let t_start = self.t;
        let span = t_end - t_start;
        let count = ((span / dt) - 1e-9).ceil().max(1.0);
        self.within_step_limit(count)?;
        let hh = span / count;
        let count = count as usize;
        for i in 0..count {
            let target = if i + 1 == count {
                t_end
            } else {
                t_start + (i + 1) as f64 * hh
            };
            if self.fixed_step(hh, target, observe)?.is_break() {
                return Ok(ControlFlow::Break(()));
            }
        }
        self.grid = TimeGrid::at(t_end);
        Ok(ControlFlow::Continue(()))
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
        let result = self.fixed_step(h, target, &mut |_, _, _, _| ControlFlow::Continue(()));
        self.grid = TimeGrid::at(self.t);
        result.map(|_| ())
    }

    // ----------------------------------------------------------------------------------------
    // Step drivers
    // ----------------------------------------------------------------------------------------

    /// Cover `[t, target]` starting with one step of `h`; halve on Newton failure (after a
    /// fresh Jacobian did not help), at most [`MAX_STEP_CUTS`] times below `h`, and double
    /// again after each accepted sub-step, back to `h`: a hard spot costs a few sub-steps,
    /// not the rest of the interval.
    fn fixed_step(
        &mut self,
        h: f64,
        target: f64,
        observe: &mut Observer<'_, S>,
    ) -> Result<ControlFlow<()>, Error> {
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
            self.within_step_limit(attempts as f64)?;
            match self.newton(h_try) {
                Ok(conv) => {
                    self.accept_step(h_try, t_to, &conv);
                    if observe(&mut self.system, self.t, &self.y, &self.ydot).is_break() {
                        return Ok(ControlFlow::Break(()));
                    }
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
        Ok(ControlFlow::Continue(()))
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
        for zi in self.z_prev.chunks_exact_mut(n) {
            self.system.flatten(zi);
        }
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
}
