//! A PID controller with a filtered derivative, saturation and clamping anti-windup,
//! discretized exactly for inputs held over each step (zero-order hold, as an FMU's inputs
//! are over a communication step).
//!
//! The continuous law, with the error e = setpoint − measurement:
//!
//! ```text
//! v = kp·e + ki·I + D,     dI/dt = e,     D = kd·s/(1 + Tf·s) · e,     u = clamp(v, min, max)
//! ```
//!
//! The derivative filter is realized as D = kd·(e − x)/Tf with dx/dt = (e − x)/Tf. Over a
//! step of length h with e held, both states have closed-form updates:
//!
//! ```text
//! I(t + h) = I(t) + λ·e·h,     x(t + h) = e + (x(t) − e)·exp(−h/Tf)
//! ```
//!
//! so that splitting a step changes nothing (to rounding). λ = 1 unless the integral would
//! carry the unsaturated output v at the end of the step beyond the limit it moves towards
//! (clamping anti-windup, also called conditional integration): then the integral stops
//! where v reaches that limit (0 ≤ λ < 1), and it never moves further into saturation.
//! Without a filter (Tf = 0) D is the backward difference kd·(e − e_prev)/h_prev over the
//! last step (zero before the first step). The output u depends on the current e directly
//! (feedthrough, gain ∂u/∂e = kp + kd/Tf while unsaturated).

/// Gains, derivative filter and output limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidSettings {
    /// Proportional gain kp (actuation per unit error).
    pub kp: f64,
    /// Integral gain ki (actuation per unit error and second).
    pub ki: f64,
    /// Derivative gain kd (actuation per unit error rate).
    pub kd: f64,
    /// Time constant Tf ≥ 0 of the derivative filter (s); 0: backward difference.
    pub filter: f64,
    /// Lower output limit.
    pub min: f64,
    /// Upper output limit (> `min`).
    pub max: f64,
}

/// The controller's state: the integral, the filter state and the last step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pid {
    /// The settings.
    pub settings: PidSettings,
    /// Integral I of the error.
    pub integral: f64,
    /// Filter state x (Tf > 0).
    pub filtered: f64,
    /// Error held over the last step (Tf = 0).
    pub last_error: f64,
    /// Length of the last step, 0 before the first (Tf = 0).
    pub last_step: f64,
}

impl Pid {
    /// A controller at rest: zero integral and filter state, no step taken.
    pub fn new(settings: PidSettings) -> Self {
        Pid {
            settings,
            integral: 0.0,
            filtered: 0.0,
            last_error: 0.0,
            last_step: 0.0,
        }
    }

    /// The derivative term D at the current state for the error `e`.
    pub fn derivative(&self, e: f64) -> f64 {
        let s = &self.settings;
        if s.kd == 0.0 {
            0.0
        } else if s.filter > 0.0 {
            s.kd * (e - self.filtered) / s.filter
        } else if self.last_step > 0.0 {
            s.kd * (e - self.last_error) / self.last_step
        } else {
            0.0
        }
    }

    /// The unsaturated output v for the error `e`.
    pub fn unsaturated(&self, e: f64) -> f64 {
        self.settings.kp * e + self.settings.ki * self.integral + self.derivative(e)
    }

    /// The output u = clamp(v, min, max) for the error `e`.
    pub fn output(&self, e: f64) -> f64 {
        self.unsaturated(e)
            .clamp(self.settings.min, self.settings.max)
    }

    /// ∂u/∂e at the current state: the direct gain while unsaturated, 0 in saturation.
    pub fn gain(&self, e: f64) -> f64 {
        let v = self.unsaturated(e);
        if v < self.settings.min || v > self.settings.max {
            return 0.0;
        }
        let s = &self.settings;
        let direct = if s.kd == 0.0 {
            0.0
        } else if s.filter > 0.0 {
            s.kd / s.filter
        } else if self.last_step > 0.0 {
            s.kd / self.last_step
        } else {
            0.0
        };
        s.kp + direct
    }

    /// Advances by `h` > 0 with the error `e` held (the updates of the module
    /// documentation).
    pub fn step(&mut self, e: f64, h: f64) {
        let s = self.settings;
        if s.filter > 0.0 {
            self.filtered = e + (self.filtered - e) * (-h / s.filter).exp();
        }
        self.last_error = e;
        self.last_step = h;
        // the output at the end of the step without this step's integration
        let base = s.kp * e + s.ki * self.integral + self.derivative(e);
        let rise = s.ki * e * h;
        let fraction = if rise > 0.0 && base + rise > s.max {
            ((s.max - base) / rise).clamp(0.0, 1.0)
        } else if rise < 0.0 && base + rise < s.min {
            ((s.min - base) / rise).clamp(0.0, 1.0)
        } else {
            1.0
        };
        self.integral += fraction * e * h;
    }

    /// The state as numbers: integral, filter state, last error, last step.
    pub fn state(&self) -> [f64; 4] {
        [
            self.integral,
            self.filtered,
            self.last_error,
            self.last_step,
        ]
    }

    /// Restores [`Pid::state`].
    pub fn set_state(&mut self, s: [f64; 4]) {
        [
            self.integral,
            self.filtered,
            self.last_error,
            self.last_step,
        ] = s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> PidSettings {
        PidSettings {
            kp: 0.0,
            ki: 0.0,
            kd: 0.0,
            filter: 0.0,
            min: -1e9,
            max: 1e9,
        }
    }

    #[test]
    fn proportional_and_integral_with_held_errors() {
        // u = kp e + ki Σ e_k h_k: kp = 2, ki = 3, e = 1 for 0.25 s then e = -0.5 for 0.1 s
        let mut c = Pid::new(PidSettings {
            kp: 2.0,
            ki: 3.0,
            ..settings()
        });
        assert_eq!(c.output(1.0), 2.0);
        c.step(1.0, 0.25);
        assert!((c.output(1.0) - (2.0 + 0.75)).abs() < 1e-15);
        c.step(-0.5, 0.1);
        // I = 0.25 − 0.05 = 0.2; u = 2·(−0.5) + 3·0.2 = −0.4
        assert!((c.output(-0.5) + 0.4).abs() < 1e-15, "{}", c.output(-0.5));
        assert_eq!(c.gain(0.3), 2.0);
    }

    #[test]
    fn steps_split_exactly() {
        // the ZOH updates are exact: h = 0.3 in one step or as 0.1 + 0.2 agree to rounding
        let s = PidSettings {
            kp: 1.5,
            ki: 4.0,
            kd: 0.2,
            filter: 0.05,
            ..settings()
        };
        let (mut a, mut b) = (Pid::new(s), Pid::new(s));
        a.step(0.7, 0.3);
        b.step(0.7, 0.1);
        b.step(0.7, 0.2);
        assert!((a.integral - b.integral).abs() < 1e-15);
        assert!((a.filtered - b.filtered).abs() < 1e-15);
        assert!((a.output(0.7) - b.output(0.7)).abs() < 1e-14);
    }

    #[test]
    fn filtered_derivative_of_an_error_step() {
        // D(t) = kd/Tf · e · exp(−t/Tf) after an error step e at t = 0 (zero initial state)
        let (kd, tf, e) = (0.3, 0.02, 2.0);
        let mut c = Pid::new(PidSettings {
            kd,
            filter: tf,
            ..settings()
        });
        assert!((c.output(e) - kd / tf * e).abs() < 1e-12, "kick kd e / Tf");
        assert!((c.gain(e) - kd / tf).abs() < 1e-12);
        for _ in 0..6 {
            c.step(e, 0.01);
        }
        let exact = kd / tf * e * (-0.06f64 / tf).exp();
        assert!(
            (c.output(e) - exact).abs() < 1e-12,
            "{} {exact}",
            c.output(e)
        );
    }

    #[test]
    fn backward_difference_without_filter() {
        // Tf = 0: D = kd (e_k − e_{k−1}) / h_{k−1}; nothing before the first step
        let mut c = Pid::new(PidSettings {
            kd: 0.5,
            ..settings()
        });
        assert_eq!(c.output(1.0), 0.0);
        c.step(1.0, 0.1);
        // e goes from 1.0 (held over the last 0.1 s) to 1.4: D = 0.5 · 0.4 / 0.1 = 2
        assert!((c.output(1.4) - 2.0).abs() < 1e-12);
        assert!((c.gain(1.4) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn clamping_anti_windup_stops_the_integral_at_the_limit() {
        // ki = 2, |u| ≤ 1, e = 1: u = 2t up to t = 0.5, then held at 1 with I stuck at 0.5
        let s = PidSettings {
            ki: 2.0,
            min: -1.0,
            max: 1.0,
            ..settings()
        };
        let mut c = Pid::new(s);
        for _ in 0..3 {
            c.step(1.0, 0.1);
        }
        assert!((c.output(1.0) - 0.6).abs() < 1e-12);
        c.step(1.0, 0.3); // reaches the limit at t = 0.5, inside this step
        assert!((c.integral - 0.5).abs() < 1e-12, "I = {}", c.integral);
        for _ in 0..10 {
            c.step(1.0, 0.1);
        }
        assert!(
            (c.integral - 0.5).abs() < 1e-12,
            "no windup: I = {}",
            c.integral
        );
        assert_eq!(c.output(1.0), 1.0);
        assert_eq!(c.gain(1.0), 0.0, "saturated");
        // the error reverses: the output leaves the limit at once, 0.2 per 0.1 s
        c.step(-1.0, 0.1);
        assert!((c.output(-1.0) - 0.8).abs() < 1e-12, "{}", c.output(-1.0));
        // the same history without anti-windup (limits wide, clamped by hand): I = 1.5 after
        // the reversal's first step, and the output stays at the limit for a further 1 s
        let mut free = Pid::new(PidSettings {
            min: -1e9,
            max: 1e9,
            ..s
        });
        for h in [0.1, 0.1, 0.1, 0.3] {
            free.step(1.0, h);
        }
        for _ in 0..10 {
            free.step(1.0, 0.1);
        }
        free.step(-1.0, 0.1);
        assert!((free.output(-1.0).clamp(-1.0, 1.0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn proportional_saturation_does_not_unwind_the_integral() {
        // the P part alone saturates (kp e = 5 > 1): the integral, driving the same way,
        // stays where it is instead of being pulled back to the limit
        let mut c = Pid::new(PidSettings {
            kp: 5.0,
            ki: 1.0,
            min: -1.0,
            max: 1.0,
            ..settings()
        });
        c.integral = 0.1;
        c.step(1.0, 0.1);
        assert_eq!(c.integral, 0.1);
        assert_eq!(c.output(1.0), 1.0);
        // driving away from the limit the integral integrates fully
        c.step(-0.1, 0.1);
        assert!((c.integral - 0.09).abs() < 1e-15);
    }

    #[test]
    fn state_round_trips() {
        let mut c = Pid::new(PidSettings {
            kp: 1.0,
            ki: 1.0,
            kd: 0.1,
            filter: 0.01,
            ..settings()
        });
        c.step(0.4, 0.05);
        let mut d = Pid::new(c.settings);
        d.set_state(c.state());
        assert_eq!(c, d);
    }
}
