//! Shared helpers of the tests: a small stand-in simulation for the FMI machinery, the test
//! model's paths; model files with parameters (`models`), numeric comparisons (`numeric`),
//! simulations driven by variable names (`simulation`) and the command line (`cli`).
#![allow(dead_code)]

#[cfg(feature = "cli")]
pub mod cli;
pub mod models;
pub mod numeric;
pub mod simulation;

use beamfmu::fmi2::{CoSimModel, Instance, LogSink, Logger, ModelSource};
use beamfmu::model::Model;
use nalgebra::DMatrix;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// The static test model.
pub fn model_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/fmu_static.toml")
}

/// A first-order lag per input: y' = (g u − y)/τ by explicit Euler sub-steps of `dt`,
/// plus algebraic outputs a = g u (feedthrough). g grows with the first material's
/// stiffness, so that parameters matter. Fails (no convergence) for |u| > 1e6 and panics
/// for u = 13.13, to exercise the error paths.
pub struct Lag {
    names: Vec<String>,
    inputs: Vec<f64>,
    y: Vec<f64>,
    outputs: Vec<f64>,
    gain: f64,
    tau: f64,
    dt: f64,
}

impl Lag {
    fn refresh(&mut self) {
        self.outputs = self
            .y
            .iter()
            .copied()
            .chain(self.inputs.iter().map(|u| self.gain * u))
            .collect();
    }
}

/// The builder of [`Lag`].
pub fn lag_builder(model: &Model) -> Result<Box<dyn CoSimModel>, String> {
    let mut names = Vec::new();
    let mut inputs = Vec::new();
    for l in &model.loads {
        for (q, v) in [("F", l.force), ("M", l.moment)] {
            for (k, x) in v.iter().enumerate() {
                names.push(format!("{}.{q}[{}]", l.name, k + 1));
                inputs.push(*x);
            }
        }
    }
    let e = model.materials[0].stiffness[(0, 0)];
    let n = inputs.len();
    let mut lag = Lag {
        names,
        inputs,
        y: vec![0.0; n],
        outputs: Vec::new(),
        gain: e / 1e11,
        tau: 0.1,
        dt: model.solver.dt.unwrap_or(0.01),
    };
    lag.refresh();
    Ok(Box::new(lag))
}

impl CoSimModel for Lag {
    fn input_names(&self) -> Vec<String> {
        self.names.clone()
    }
    fn output_names(&self) -> Vec<String> {
        (1..=self.y.len())
            .map(|i| format!("lag.u[{i}]"))
            .chain((1..=self.y.len()).map(|i| format!("lag.a[{i}]")))
            .collect()
    }
    fn feedthrough(&self) -> Vec<bool> {
        (0..2 * self.y.len()).map(|i| i >= self.y.len()).collect()
    }
    fn is_static(&self) -> bool {
        false
    }
    fn inputs(&self) -> &[f64] {
        &self.inputs
    }
    fn set_input(&mut self, i: usize, v: f64) {
        self.inputs[i] = v;
        self.refresh();
    }
    fn outputs(&self) -> &[f64] {
        &self.outputs
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn advance(&mut self, h: f64) -> Result<(), String> {
        if self.inputs.contains(&13.13) {
            panic!("the test double was asked to panic");
        }
        if self.inputs.iter().any(|u| u.abs() > 1e6) {
            return Err("no convergence (test double)".into());
        }
        let n = (h / self.dt).ceil() as usize;
        let d = h / n as f64;
        for _ in 0..n {
            for (y, u) in self.y.iter_mut().zip(&self.inputs) {
                *y += d * (self.gain * u - *y) / self.tau;
            }
        }
        self.refresh();
        Ok(())
    }
    fn state_to_bytes(&self) -> Vec<u8> {
        self.y.iter().flat_map(|v| v.to_le_bytes()).collect()
    }
    fn state_from_bytes(&mut self, b: &[u8]) -> Result<(), String> {
        if b.len() != 8 * self.y.len() {
            return Err("wrong length".into());
        }
        self.y = b
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        self.refresh();
        Ok(())
    }
    fn output_input_jacobian(&mut self) -> Result<DMatrix<f64>, String> {
        let n = self.y.len();
        let mut j = DMatrix::zeros(2 * n, n);
        for i in 0..n {
            j[(n + i, i)] = self.gain;
        }
        Ok(j)
    }
}

/// Logged messages: (status, category, message).
pub type Messages = Rc<RefCell<Vec<(beamfmu::fmi2::ffi::Fmi2Status, String, String)>>>;

/// A logger that records into `messages`.
pub fn recording_logger(logging_on: bool) -> (Logger, Messages) {
    let messages: Messages = Rc::new(RefCell::new(Vec::new()));
    let m = messages.clone();
    let sink: LogSink = Box::new(move |s, c, t| m.borrow_mut().push((s, c.into(), t.into())));
    (Logger::new(Some(sink), logging_on), messages)
}

/// An instance of the test model on [`Lag`].
pub fn lag_instance(logging_on: bool) -> (Instance, Messages) {
    let (logger, messages) = recording_logger(logging_on);
    let source = ModelSource::from_file(&model_path()).unwrap();
    let i = Instance::new("lag", None, source, lag_builder, logger, logging_on).unwrap();
    (i, messages)
}
