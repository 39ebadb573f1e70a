//! `beamfmu static` and `beamfmu simulate`: the equilibrium path and the time simulation,
//! written as CSV (and optionally ParaView) output.

use crate::output::{csv_header, csv_row, write_out};
use crate::vtk::{VtkArgs, VtkOutput};
use beamfmu::model;
use std::path::Path;

/// `beamfmu static MODEL [--steps N] [--arc-length [--lambda-max Λ]] [--out FILE.csv]`: the
/// equilibrium path from the unloaded state to the model's loads (load factor 0 → 1, or
/// → Λ along the arc-length path), one CSV row per converged point, columns named as the FMU
/// outputs.
pub(super) fn static_command(
    path: &Path,
    steps: Option<usize>,
    arc_length: Option<f64>,
    out: Option<&Path>,
    stats: bool,
    vtk: &VtkArgs,
) -> Result<(), String> {
    use beamfmu::beam::{build, equilibrium, output::OutputTracker};
    let clock = std::time::Instant::now();
    let model = model::load(path).map_err(|e| e.to_string())?;
    let mut vtk = VtkOutput::new(&model, vtk)?;
    let mut beam = build::build(&model).map_err(|e| e.to_string())?;
    if let Some((name, _)) = beam.motions.first() {
        return Err(format!(
            "the motion-driven support `{name}` is driven by FMU inputs, which the load path \
             of `static` does not follow: package the model and step its FMU (or a \
             `beamfmu::simulation::Simulation`) instead"
        ));
    }
    let tracker = OutputTracker::new(beam.sensors.clone(), beam.strain_points.clone())
        .with_reactions(beam.reactions.clone(), beam.model.geometry())
        .with_energy(model.energy.clone());
    let mut problem = equilibrium::StaticBeam::new(&mut beam.model, tracker, 0.0);
    let tolerance = model.solver.tolerance;
    let points;
    let report = if let Some(lambda_max) = arc_length {
        if !(lambda_max.is_finite() && lambda_max > 0.0) {
            return Err(format!(
                "--lambda-max must be finite and > 0, got {lambda_max}"
            ));
        }
        let path_result = equilibrium::arc_length_path_to(
            &mut problem,
            steps.unwrap_or(100),
            tolerance,
            lambda_max,
        )
        .map_err(|e| e.to_string())?;
        points = path_result.points.clone();
        path_result
            .limit_points
            .iter()
            .map(|l| {
                format!(
                    "limit point ({:?}) at load factor {:.9}",
                    l.kind,
                    l.lambda()
                )
            })
            .collect::<Vec<_>>()
    } else {
        points = equilibrium::load_path(&mut problem, steps.unwrap_or(10), tolerance)
            .map_err(|e| e.to_string())?
            .points;
        Vec::new()
    };
    for line in &report {
        eprintln!("{line}");
    }
    if stats {
        let (evaluations, evaluation_time) = problem.evaluations;
        eprintln!("solver statistics:");
        eprintln!("load steps: {}", points.len());
        eprintln!(
            "step cuts: {}",
            points.iter().map(|p| p.cuts).sum::<usize>()
        );
        eprintln!(
            "newton iterations: {}",
            points.iter().map(|p| p.iterations).sum::<usize>()
        );
        eprintln!("residual and tangent evaluations: {evaluations}");
        eprintln!("time residual and tangent (s): {evaluation_time:.6}");
        eprintln!("time total (s): {:.6}", clock.elapsed().as_secs_f64());
    }
    let mut csv = csv_header("load_factor", &problem.names());
    for (lambda, row) in &problem.rows {
        csv_row(&mut csv, *lambda, row);
    }
    if let Some(v) = &mut vtk {
        for (k, ((lambda, _), state)) in problem.rows.iter().zip(&problem.states).enumerate() {
            v.row(k, *lambda, state)?;
        }
        v.done();
    }
    write_out(out, &csv)
}

/// `beamfmu simulate MODEL [--t-end T] [--dt H] [--interval I] [--out FILE.csv]`: a time
/// simulation from the model's `[initial]` conditions (default: at rest) with the loads at
/// the model's values from t = 0, one CSV row per interval (the FMU's communication step),
/// columns named as the FMU outputs.
pub(super) fn simulate_command(
    path: &Path,
    t_end: Option<f64>,
    dt: Option<f64>,
    interval: Option<f64>,
    out: Option<&Path>,
    stats: bool,
    vtk: &VtkArgs,
) -> Result<(), String> {
    use beamfmu::simulation::Simulation;
    let clock = std::time::Instant::now();
    let mut model = model::load(path).map_err(|e| e.to_string())?;
    let mut vtk = VtkOutput::new(&model, vtk)?;
    if let Some(h) = dt {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "--dt must be a positive number of seconds, got {h}"
            ));
        }
        model.solver.dt = Some(h);
    }
    if model.solver.analysis == model::Analysis::Static
        && model.solver.dt.is_none()
        && !model.solver.adaptive
    {
        return Err(format!(
            "{}: `simulate` integrates in time, and this static model (`[solver] analysis = \"static\"`) has no `dt`: give `--dt`, or follow its equilibrium path with `beamfmu static`",
            path.display()
        ));
    }
    model.solver.analysis = model::Analysis::Dynamic;
    let mut sim = Simulation::from_model(&model).map_err(|e| e.to_string())?;
    let t_end = t_end.unwrap_or(1.0);
    // adaptive steps without a dt: 1000 intervals
    let unit = if sim.dt().is_finite() {
        sim.dt()
    } else {
        t_end / 1000.0
    };
    let step = interval.unwrap_or_else(|| unit * (t_end / (1000.0 * unit)).ceil().max(1.0));
    if !(step.is_finite() && step > 0.0 && t_end.is_finite() && t_end >= 0.0) {
        return Err(format!(
            "--interval must be > 0 and --t-end ≥ 0 (got {step} and {t_end})"
        ));
    }
    let n = (t_end / step).round() as usize;
    let mut csv = csv_header("time", &sim.output_names());
    csv_row(&mut csv, 0.0, sim.outputs());
    if let Some(v) = &mut vtk {
        v.row(0, 0.0, sim.beam_state())?;
    }
    // on stderr when it is a terminal, throttled, cleared at the end
    let mut progress = beamfmu::progress::Progress::on_terminal(n);
    let run = (1..=n).try_for_each(|k| {
        sim.advance(step)
            .map_err(|e| format!("at t = {}: {e}", sim.time()))?;
        let t = k as f64 * step;
        csv_row(&mut csv, t, sim.outputs());
        if let Some(v) = &mut vtk {
            v.row(k, t, sim.beam_state())?;
        }
        if let Some(p) = &mut progress {
            p.update(k, t);
        }
        Ok::<(), String>(())
    });
    if let Some(p) = &mut progress {
        p.finish();
    }
    if stats {
        if let Some(s) = sim.statistics() {
            eprintln!("{s}");
        }
        eprintln!("time total (s): {:.6}", clock.elapsed().as_secs_f64());
    }
    // The rows up to a failure are results too: write them, then report the failure.
    if let Some(v) = &vtk {
        v.done();
    }
    write_out(out, &csv)?;
    run.map_err(|e| match out {
        Some(file) => format!(
            "{e}\n(the rows before the failure are in {})",
            file.display()
        ),
        None => e,
    })
}
