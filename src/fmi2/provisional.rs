//! A provisional [`CoSimModel`] for `analysis = "static"` model files, standing in for
//! `crate::simulation::Simulation` until that lands: each sub-step solves the equilibrium of
//! the assembled beam under the held inputs by Newton's method (dense LU), and
//! ∂outputs/∂inputs comes from central differences of re-solved equilibria. Dynamic model
//! files are refused with a clear reason.

use super::model::CoSimModel;
use crate::beam::assembly::{BeamModel, BeamState};
use crate::beam::build::{self, Place, StrainProbe};
use crate::beam::element::Quadrature;
use crate::beam::output::{pose, sensor_names, strain, strain_names};
use crate::model::{Analysis, Model};
use crate::rotation::{from_matrix, to_quaternion, unwrap_parameters};
use nalgebra::{DMatrix, DVector, Vector3};

/// Newton iterations allowed per solve.
const MAX_ITERATIONS: usize = 40;

/// Builds the simulation of `model`: the provisional static solver.
pub fn build(model: &Model) -> Result<Box<dyn CoSimModel>, String> {
    if model.solver.analysis == Analysis::Dynamic {
        return Err(format!(
            "model `{}`: analysis = \"dynamic\" is not available in this build yet (the time \
             integration of the FMU comes with src/simulation.rs); static models work",
            model.name
        ));
    }
    Ok(Box::new(StaticBeam::new(model)?))
}

/// A static beam stepping through equilibria.
#[derive(Clone)]
pub struct StaticBeam {
    model: BeamModel,
    sensors: Vec<(String, Place)>,
    probes: Vec<StrainProbe>,
    loads: Vec<usize>,
    input_names: Vec<String>,
    output_names: Vec<String>,
    inputs: Vec<f64>,
    outputs: Vec<f64>,
    thetas: Vec<Vector3<f64>>,
    tolerance: f64,
    dt: f64,
    length: f64,
}

impl StaticBeam {
    /// The beam of `model` at its reference configuration, inputs at the file's loads.
    pub fn new(model: &Model) -> Result<StaticBeam, String> {
        let beam = build::build(model, Quadrature::Reduced).map_err(|e| e.to_string())?;
        let mut input_names = Vec::new();
        let mut inputs = Vec::new();
        for l in &model.loads {
            for (q, values) in [("F", l.force), ("M", l.moment)] {
                for (k, v) in values.iter().enumerate() {
                    input_names.push(format!("{}.{q}[{}]", l.name, k + 1));
                    inputs.push(*v);
                }
            }
        }
        let mut output_names = Vec::new();
        for (s, _) in &beam.sensors {
            output_names.extend(sensor_names(s));
        }
        for p in &beam.strain_points {
            output_names.extend(strain_names(&p.name));
        }
        let length = beam.model.geometry().length;
        let mut me = StaticBeam {
            model: beam.model,
            thetas: vec![Vector3::zeros(); beam.sensors.len()],
            sensors: beam.sensors,
            probes: beam.strain_points,
            loads: beam.loads.iter().map(|(_, i)| *i).collect(),
            input_names,
            output_names,
            inputs,
            outputs: Vec::new(),
            tolerance: model.solver.tolerance,
            dt: model.solver.dt.unwrap_or(f64::INFINITY),
            length,
        };
        me.record();
        Ok(me)
    }

    /// Recomputes the outputs, advancing the rotation-vector unwrapping.
    fn record(&mut self) {
        let mut out = Vec::with_capacity(self.output_names.len());
        for ((_, place), theta) in self.sensors.iter().zip(&mut self.thetas) {
            let p = pose(&self.model, place);
            *theta = unwrap_parameters(theta, &from_matrix(&p.rotation));
            out.extend(p.u.iter());
            out.extend(theta.iter());
            out.extend(to_quaternion(&from_matrix(&p.frame)));
            out.extend(p.x.iter());
        }
        for probe in &self.probes {
            out.extend(strain(&self.model, probe));
        }
        self.outputs = out;
    }

    /// Newton's method for the equilibrium under the current inputs.
    fn solve(&mut self) -> Result<(), String> {
        for (k, &li) in self.loads.iter().enumerate() {
            let load = &mut self.model.loads_mut()[li];
            load.force = Vector3::from_column_slice(&self.inputs[6 * k..6 * k + 3]);
            load.moment = Vector3::from_column_slice(&self.inputs[6 * k + 3..6 * k + 6]);
        }
        let n = self.model.dofs();
        for it in 0..=MAX_ITERATIONS {
            let lin = self.model.linearize(1.0);
            let rn = lin.residual.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let scale = lin.load.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            if !rn.is_finite() {
                return Err("the residual is not finite".into());
            }
            if rn <= self.tolerance * scale {
                return Ok(());
            }
            if it == MAX_ITERATIONS {
                return Err(format!(
                    "no convergence in {MAX_ITERATIONS} Newton iterations (residual {rn:.3e})"
                ));
            }
            let mut k = DMatrix::zeros(n, n);
            let dense = lin.tangent.to_dense();
            for c in 0..n {
                for r in 0..n {
                    k[(r, c)] = dense[(r, c)];
                }
            }
            let rhs = -DVector::from_vec(lin.residual);
            let dx = k
                .lu()
                .solve(&rhs)
                .ok_or_else(|| "singular tangent stiffness".to_string())?;
            if !dx.iter().all(|v| v.is_finite()) {
                return Err("the Newton correction is not finite".into());
            }
            self.model.apply(dx.as_slice());
            let dn = dx.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if dn <= 1e-13 * self.length.max(1.0) {
                return Ok(());
            }
        }
        Ok(())
    }

    fn outputs_at(&self, inputs: &[f64]) -> Result<Vec<f64>, String> {
        let mut probe = self.clone();
        probe.inputs = inputs.to_vec();
        probe.solve()?;
        probe.record();
        Ok(probe.outputs)
    }
}

fn push_list(out: &mut Vec<u8>, values: impl ExactSizeIterator<Item = f64>) {
    out.extend((values.len() as u64).to_le_bytes());
    for v in values {
        out.extend(v.to_le_bytes());
    }
}

fn read_list(bytes: &[u8], at: &mut usize, expected: usize) -> Result<Vec<f64>, String> {
    let take = |at: &mut usize, n: usize| -> Result<&[u8], String> {
        let end = at
            .checked_add(n)
            .filter(|&e| e <= bytes.len())
            .ok_or("simulation state truncated")?;
        let s = &bytes[*at..end];
        *at = end;
        Ok(s)
    };
    let mut n = [0u8; 8];
    n.copy_from_slice(take(at, 8)?);
    if u64::from_le_bytes(n) != expected as u64 {
        return Err("simulation state has other dimensions".into());
    }
    let raw = take(at, 8 * expected)?;
    Ok(raw
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect())
}

impl CoSimModel for StaticBeam {
    fn input_names(&self) -> Vec<String> {
        self.input_names.clone()
    }
    fn output_names(&self) -> Vec<String> {
        self.output_names.clone()
    }
    fn feedthrough(&self) -> Vec<bool> {
        vec![true; self.output_names.len()]
    }
    fn is_static(&self) -> bool {
        true
    }
    fn inputs(&self) -> &[f64] {
        &self.inputs
    }
    fn set_input(&mut self, i: usize, v: f64) {
        if let Some(x) = self.inputs.get_mut(i) {
            *x = v;
        }
    }
    fn outputs(&self) -> &[f64] {
        &self.outputs
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn advance(&mut self, h: f64) -> Result<(), String> {
        let steps = if self.dt.is_finite() {
            (h / self.dt).ceil().max(1.0) as usize
        } else {
            1
        };
        let saved = (
            self.model.state().clone(),
            self.thetas.clone(),
            self.outputs.clone(),
        );
        for _ in 0..steps {
            if let Err(e) = self.solve() {
                self.model.set_state(saved.0);
                self.thetas = saved.1;
                self.outputs = saved.2;
                return Err(e);
            }
            self.record();
        }
        Ok(())
    }
    fn state_to_bytes(&self) -> Vec<u8> {
        let s = self.model.state();
        let mut out = Vec::new();
        push_list(&mut out, s.x.iter().flat_map(|v| [v.x, v.y, v.z]).collect::<Vec<_>>().into_iter());
        push_list(&mut out, s.c.iter().flat_map(|v| [v.x, v.y, v.z]).collect::<Vec<_>>().into_iter());
        push_list(&mut out, self.thetas.iter().flat_map(|v| [v.x, v.y, v.z]).collect::<Vec<_>>().into_iter());
        push_list(&mut out, self.inputs.iter().copied());
        push_list(&mut out, self.outputs.iter().copied());
        out
    }
    fn state_from_bytes(&mut self, bytes: &[u8]) -> Result<(), String> {
        let nodes = self.model.state().x.len();
        let mut at = 0;
        let x = read_list(bytes, &mut at, 3 * nodes)?;
        let c = read_list(bytes, &mut at, 3 * nodes)?;
        let t = read_list(bytes, &mut at, 3 * self.thetas.len())?;
        let inputs = read_list(bytes, &mut at, self.inputs.len())?;
        let outputs = read_list(bytes, &mut at, self.output_names.len())?;
        if at != bytes.len() {
            return Err("simulation state has trailing bytes".into());
        }
        let v3 = |v: &[f64]| -> Vec<Vector3<f64>> {
            v.chunks_exact(3).map(Vector3::from_column_slice).collect()
        };
        self.model.set_state(BeamState { x: v3(&x), c: v3(&c) });
        self.thetas = v3(&t);
        self.inputs = inputs;
        self.outputs = outputs;
        Ok(())
    }
    fn output_input_jacobian(&mut self) -> Result<DMatrix<f64>, String> {
        let ni = self.inputs.len();
        let scale = self.inputs.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let mut j = DMatrix::zeros(self.output_names.len(), ni);
        for c in 0..ni {
            let d = 1e-5 * scale;
            let mut up = self.inputs.clone();
            let mut down = self.inputs.clone();
            up[c] += d;
            down[c] -= d;
            let (yp, ym) = (self.outputs_at(&up)?, self.outputs_at(&down)?);
            for r in 0..yp.len() {
                j[(r, c)] = (yp[r] - ym[r]) / (2.0 * d);
            }
        }
        Ok(j)
    }
}
