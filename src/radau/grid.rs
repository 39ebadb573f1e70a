//! The time grid of fixed steps: `tⱼ = t₀ + j·dt` with an origin `t₀` and an integer step
//! index `j`.
//!
//! Two co-simulation masters that ask for the same communication points rarely pass the same
//! doubles: fmpy sends `h = t_{n+1} − t_n` of `t_n = t_start + n·Δ`, libcosim counts integer
//! nanoseconds (`h = 1.0000000000000001e-5` for 10 µs). Steps of `h/n` accumulated as
//! `t += h` then differ in their last bits, and a chaotic or buckled response amplifies
//! that. On the grid, the time of every step is computed from the integer `j`, and a
//! request whose end lies on a grid point to rounding ([`TimeGrid::point_near`]) is met by
//! steps of exactly `dt` to that point: the step sizes (hence the reuse of the Newton
//! matrices) and the stage times are the same doubles whatever the master's round-off.

/// Grid origin and the index of the current grid point (`t = origin + index·dt`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeGrid {
    /// `t₀`: where the grid was last based (start, restart, or the end of a step off the
    /// grid).
    pub origin: f64,
    /// `j`: steps of `dt` taken since `origin`.
    pub index: u64,
}

/// A point within `10⁻⁹·dt` plus a few ulps of `tₖ` is `tₖ` (the counting tolerance of
/// `⌈span/dt − 10⁻⁹⌉`, and the rounding of `t + h` near `tₖ`).
const SNAP_REL: f64 = 1e-9;
/// The ulps of `tₖ` a requested end may differ by (`t_n + h` rounds twice).
const SNAP_ULPS: f64 = 4.0;
/// Largest grid index: integers in `f64` are exact below 2⁵³.
const MAX_INDEX: f64 = 9.007_199_254_740_992e15;

impl TimeGrid {
    /// A grid based at `origin` (index 0).
    pub fn at(origin: f64) -> Self {
        Self { origin, index: 0 }
    }

    /// `t_j = t₀ + j·dt`.
    pub fn time(&self, index: u64, dt: f64) -> f64 {
        self.origin + index as f64 * dt
    }

    /// The index `k > j` of the grid point that `t_end` lies on to rounding,
    /// `|t_end − tₖ| ≤ 10⁻⁹·dt + 4 ulp(tₖ)`; `None` if `t_end` lies off the grid or not
    /// beyond the current point.
    pub fn point_near(&self, t_end: f64, dt: f64) -> Option<u64> {
        let k = ((t_end - self.origin) / dt).round();
        if !(k > self.index as f64 && k < MAX_INDEX) {
            return None;
        }
        let k = k as u64;
        let tk = self.time(k, dt);
        let tol = SNAP_REL * dt + SNAP_ULPS * f64::EPSILON * tk.abs().max(t_end.abs());
        ((t_end - tk).abs() <= tol).then_some(k)
    }
}
