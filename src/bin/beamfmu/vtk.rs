//! The ParaView output of `static` and `simulate`: its options and the series written
//! alongside the CSV rows.

use beamfmu::model::Model;
use clap::Args;
use std::path::PathBuf;

/// The ParaView output of `static` and `simulate`.
#[derive(Args)]
pub(super) struct VtkArgs {
    /// Also write a ParaView time series to this directory: DIR/NAME.pvd (NAME = [model].name)
    /// and one DIR/NAME_NNNNNN.vtu per output row (time or load factor), the deformed beam as
    /// its section outline swept along the reference line (quads) with the reference line
    /// (lines). A section given by its matrices has no outline: the reference line only.
    #[arg(long, value_name = "DIR")]
    vtk: Option<PathBuf>,
    /// The recovered field in the VTK files: eps11, eps22, eps33, gamma23, gamma13, gamma12,
    /// sigma11, sigma22, sigma33, sigma23, sigma13, sigma12 or von_mises (meshed sections).
    #[arg(long, value_name = "NAME", default_value = "eps11")]
    vtk_field: String,
    /// Write every K-th output row only (rows 0, K, 2K, …).
    #[arg(long, value_name = "K", default_value_t = 1)]
    vtk_every: usize,
    /// Stations drawn per beam element (the element is cut into N equal parts).
    #[arg(long, value_name = "N", default_value_t = 4)]
    vtk_subdivisions: usize,
}

/// A VTK series being written alongside the CSV rows.
pub(super) struct VtkOutput {
    series: beamfmu::viz::vtk::VtkSeries,
    /// A beam of the model, its state set to each written frame's.
    beam: beamfmu::beam::assembly::BeamModel,
    every: usize,
}

impl VtkOutput {
    /// The series of `args` for `model` (`None` without `--vtk`).
    pub(super) fn new(model: &Model, args: &VtkArgs) -> Result<Option<VtkOutput>, String> {
        use beamfmu::viz::{field::Field, vtk};
        let Some(dir) = &args.vtk else {
            return Ok(None);
        };
        let field = Field::parse(&args.vtk_field).map_err(|e| format!("--vtk-field: {e}"))?;
        if args.vtk_every == 0 || args.vtk_subdivisions == 0 {
            return Err("--vtk-every and --vtk-subdivisions must be ≥ 1".to_string());
        }
        let beam = beamfmu::beam::build::build(model).map_err(|e| e.to_string())?;
        let section = match &model.beam {
            Some(spec) => {
                beamfmu::beam::build::section_properties(model, spec.section)
                    .map_err(|e| e.to_string())?
                    .1
            }
            None => None,
        };
        let options = vtk::SweepOptions {
            field,
            subdivisions: args.vtk_subdivisions,
        };
        let series = vtk::VtkSeries::new(dir, &model.name, &beam.model, section.as_ref(), options)
            .map_err(|e| e.to_string())?;
        Ok(Some(VtkOutput {
            series,
            beam: beam.model,
            every: args.vtk_every,
        }))
    }

    /// Writes output row `k` (time or load factor `t`, beam `state`) if it is due.
    pub(super) fn row(
        &mut self,
        k: usize,
        t: f64,
        state: &beamfmu::beam::assembly::BeamState,
    ) -> Result<(), String> {
        if k.is_multiple_of(self.every) {
            self.beam.set_state(state.clone());
            self.series
                .write(t, &self.beam)
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// Reports where the index is.
    pub(super) fn done(&self) {
        eprintln!("wrote {}", self.series.pvd_path().display());
    }
}
