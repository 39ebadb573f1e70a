//! The integrator's state besides its work space: the controller and Newton history, and the
//! [`Snapshot`] of [`Integrator::save`](super::Integrator::save) with its serialised form
//! (module documentation of [`crate::radau`], "Charts, save/restore").

use super::{Error, TimeGrid};
use faer::sparse::SparseColMat;
use std::sync::Arc;

/// Controller, Newton and Jacobian history: everything besides `(t, y, ẏ)` and the previous
/// stage increments that influences the next steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct History {
    /// Next step-size proposal (0 = not yet chosen).
    pub(super) h: f64,
    /// Gustafsson memory: last accepted step and its error.
    pub(super) h_acc: f64,
    pub(super) err_acc: f64,
    pub(super) have_acc: bool,
    /// Newton `η` and `θ` of the last accepted step.
    pub(super) eta: f64,
    pub(super) theta: f64,
    /// No step accepted since initialisation.
    pub(super) first: bool,
    /// The last attempt was rejected or failed.
    pub(super) last_rejected: bool,
    /// Evaluate the Jacobian at the start of the next attempt.
    pub(super) need_jac: bool,
    /// The cached Jacobian is fresh: evaluated at the current `(t, y, ẏ)` or at a Newton
    /// iterate of the attempt from it (re-evaluating it would not help a retry).
    pub(super) jac_current: bool,
    /// Step size of the stored stage increments (extrapolation), 0 = none.
    pub(super) h_prev: f64,
    /// Step size in the Newton matrices `λ/h M + J` of the cached Jacobian, 0 = none.
    pub(super) h_factor: f64,
}

impl History {
    pub(super) fn initial() -> Self {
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

    pub(super) const LEN: usize = 12;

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

/// Complete integrator state captured by [`Integrator::save`](super::Integrator::save).
#[derive(Clone, Debug)]
pub struct Snapshot {
    pub(super) stages: usize,
    pub(super) t: f64,
    pub(super) grid: TimeGrid,
    pub(super) y: Vec<f64>,
    pub(super) ydot: Vec<f64>,
    pub(super) z_prev: Vec<f64>,
    pub(super) hist: History,
    pub(super) chart: Vec<f64>,
    /// Where the cached Jacobian was evaluated, when the next step would reuse it.
    pub(super) linearisation: Option<Arc<Linearisation>>,
    /// The cached `(∂g/∂y, ∂g/∂ẏ)` themselves, shared with the integrator until it
    /// re-evaluates them (in memory only: a serialised snapshot re-evaluates them at the
    /// linearisation point).
    pub(super) jacobian: Option<Arc<Jacobians>>,
}

/// The Jacobians `∂g/∂y`, `∂g/∂ẏ` as a snapshot shares them.
pub(super) type Jacobians = (SparseColMat<usize, f64>, SparseColMat<usize, f64>);

/// The point `(t, y, ẏ)` where the cached Jacobian was evaluated and the system's chart
/// then ([`ImplicitSystem::save_chart`](super::ImplicitSystem::save_chart)): the system's
/// Jacobians are a function of these (deterministic, sequential), so
/// [`Integrator::restore`](super::Integrator::restore) evaluates the same matrices bit for
/// bit from them. `O(n)` numbers instead of the matrices' `O(nnz)`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Linearisation {
    pub(super) t: f64,
    pub(super) y: Vec<f64>,
    pub(super) ydot: Vec<f64>,
    pub(super) chart: Vec<f64>,
}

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
