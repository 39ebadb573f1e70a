//! Dimensionless time laws s(t) that scale a model part's value: a load is its (input) value
//! times s(t), a driven revolute joint's speed is `speed` times s(t).
//!
//! A law is a shape inside an active window (from, until] and zero outside it:
//!   s(t) = shape(t)  for from < t ≤ until,   s(t) = 0 otherwise
//! (open at `from`, closed at `until`: Radau IIA's stages lie in (t_n, t_n + h], so a window
//! whose edges fall on step boundaries is integrated exactly),
//! with the shapes
//! - constant: 1;
//! - sine: offset + amplitude · sin(2π f t + φ) (t is the simulation time, not t − from);
//! - table: piecewise linear through (t_k, v_k), constant (v_first, v_last) beyond the table.
//!
//! Besides s(t) a law gives its rate ṡ(t) (the shape's derivative inside the window; the
//! jumps at the window's edges carry no impulse) and its integral ∫₀ᵗ s dτ, in closed form:
//! with S an antiderivative of the shape, ∫₀ᵗ s = S(clamp(t)) − S(clamp(0)), clamp(x) =
//! min(max(x, from), until) — a driven joint's angle is `speed` times this integral.

use std::f64::consts::TAU;

/// The shape of a law inside its window.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// s = 1.
    Constant,
    /// s = offset + amplitude sin(2π frequency t + phase).
    Sine {
        /// Amplitude (dimensionless).
        amplitude: f64,
        /// Frequency (Hz), ≥ 0.
        frequency: f64,
        /// Phase (rad).
        phase: f64,
        /// Offset (dimensionless).
        offset: f64,
    },
    /// Piecewise linear through the points (t strictly increasing, at least one point).
    Table {
        /// Times (s).
        t: Vec<f64>,
        /// Values at the times.
        v: Vec<f64>,
    },
}

/// A time law: a shape active in (from, until].
#[derive(Clone, Debug, PartialEq)]
pub struct TimeLaw {
    shape: Shape,
    from: f64,
    until: f64,
    /// Table shapes: ∫ from t_0 to t_k of the table, per point.
    areas: Vec<f64>,
}

impl TimeLaw {
    /// The law of `shape` active from `from` to `until` (`from ≤ until`; ±∞ for no bound).
    /// A table must have strictly increasing times and one value per time (the model layer
    /// checks this).
    pub fn new(shape: Shape, from: f64, until: f64) -> Self {
        let areas = match &shape {
            Shape::Table { t, v } => {
                let mut a = vec![0.0; t.len()];
                for k in 1..t.len() {
                    a[k] = a[k - 1] + 0.5 * (v[k] + v[k - 1]) * (t[k] - t[k - 1]);
                }
                a
            }
            _ => Vec::new(),
        };
        TimeLaw {
            shape,
            from,
            until,
            areas,
        }
    }

    /// Whether t lies in the active window.
    fn active(&self, t: f64) -> bool {
        t > self.from && t <= self.until
    }

    /// s(t).
    pub fn value(&self, t: f64) -> f64 {
        if !self.active(t) {
            return 0.0;
        }
        match &self.shape {
            Shape::Constant => 1.0,
            Shape::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => offset + amplitude * (TAU * frequency * t + phase).sin(),
            Shape::Table { t: ts, v } => {
                let k = segment(ts, t);
                if t <= ts[0] {
                    v[0]
                } else if k + 1 >= ts.len() {
                    v[ts.len() - 1]
                } else {
                    v[k] + (v[k + 1] - v[k]) * (t - ts[k]) / (ts[k + 1] - ts[k])
                }
            }
        }
    }

    /// ṡ(t) (zero outside the window and beyond a table).
    pub fn rate(&self, t: f64) -> f64 {
        if !self.active(t) {
            return 0.0;
        }
        match &self.shape {
            Shape::Constant => 0.0,
            Shape::Sine {
                amplitude,
                frequency,
                phase,
                ..
            } => amplitude * TAU * frequency * (TAU * frequency * t + phase).cos(),
            Shape::Table { t: ts, v } => {
                let k = segment(ts, t);
                if t < ts[0] || k + 1 >= ts.len() {
                    0.0
                } else {
                    (v[k + 1] - v[k]) / (ts[k + 1] - ts[k])
                }
            }
        }
    }

    /// ∫₀ᵗ s(τ) dτ.
    pub fn integral(&self, t: f64) -> f64 {
        let clamp = |x: f64| x.max(self.from).min(self.until);
        self.primitive(clamp(t)) - self.primitive(clamp(0.0))
    }

    /// An antiderivative S of the shape.
    fn primitive(&self, x: f64) -> f64 {
        match &self.shape {
            Shape::Constant => x,
            Shape::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => {
                if *frequency == 0.0 {
                    (offset + amplitude * phase.sin()) * x
                } else {
                    let w = TAU * frequency;
                    offset * x - amplitude / w * (w * x + phase).cos()
                }
            }
            Shape::Table { t: ts, v } => {
                let last = ts.len() - 1;
                if x <= ts[0] {
                    v[0] * (x - ts[0])
                } else if x >= ts[last] {
                    self.areas[last] + v[last] * (x - ts[last])
                } else {
                    let k = segment(ts, x);
                    let vx = v[k] + (v[k + 1] - v[k]) * (x - ts[k]) / (ts[k + 1] - ts[k]);
                    self.areas[k] + 0.5 * (v[k] + vx) * (x - ts[k])
                }
            }
        }
    }
}

/// The index k of the table segment [t_k, t_k+1) holding `x` (0 before the table, the last
/// index beyond it).
fn segment(ts: &[f64], x: f64) -> usize {
    ts.partition_point(|&tk| tk <= x).saturating_sub(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn laws() -> Vec<TimeLaw> {
        vec![
            TimeLaw::new(Shape::Constant, 0.1, 0.4),
            TimeLaw::new(
                Shape::Sine {
                    amplitude: 2.0,
                    frequency: 3.0,
                    phase: 0.4,
                    offset: -0.5,
                },
                f64::NEG_INFINITY,
                0.35,
            ),
            TimeLaw::new(
                Shape::Table {
                    t: vec![0.05, 0.2, 0.3],
                    v: vec![1.0, -2.0, 0.5],
                },
                f64::NEG_INFINITY,
                f64::INFINITY,
            ),
        ]
    }

    #[test]
    fn the_integral_and_the_rate_are_those_of_the_value() {
        // Simpson on a fine grid (the laws are smooth between their breaks, which lie on
        // the grid) and central differences away from the breaks
        for law in laws() {
            let n = 4000;
            let t_end = 0.5;
            let h = t_end / n as f64;
            let mut sum = 0.0;
            for k in 0..n {
                let (a, b) = (k as f64 * h, (k + 1) as f64 * h);
                sum += h / 6.0
                    * (law.value(a + 1e-12)
                        + 4.0 * law.value(0.5 * (a + b))
                        + law.value(b - 1e-12));
            }
            assert!((law.integral(t_end) - sum).abs() < 1e-9, "{law:?}");
            for t in [0.07, 0.13, 0.27, 0.33] {
                let d = 1e-6;
                let fd = (law.value(t + d) - law.value(t - d)) / (2.0 * d);
                assert!((law.rate(t) - fd).abs() < 1e-5, "{law:?} at {t}");
            }
        }
    }

    #[test]
    fn windows_and_table_ends() {
        let l = &laws();
        assert_eq!(l[0].value(0.05), 0.0);
        assert_eq!(l[0].value(0.2), 1.0);
        assert_eq!(l[0].value(0.45), 0.0);
        assert!((l[0].integral(1.0) - 0.3).abs() < 1e-15);
        assert_eq!(l[1].value(0.36), 0.0);
        assert_eq!(l[2].value(0.0), 1.0);
        assert_eq!(l[2].value(0.9), 0.5);
        assert!((l[2].value(0.25) + 0.75).abs() < 1e-15);
        assert_eq!(l[2].rate(0.9), 0.0);
    }
}
