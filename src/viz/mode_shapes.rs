//! Mode shapes as ParaView series: for each mode one [`VtkSeries`] `DIR/STEM_mode_K.pvd` of
//! one period, frame j at time j T / frames (T = 1/f; a non-oscillating mode: j / frames)
//! drawing the beam at the linearization state moved by Re(a φ e^{2πi j/frames}), a scaled so
//! that the largest nodal translation is a tenth of the beam's length (or the largest
//! rotation 0.2 rad, whichever is smaller).

use super::vtk::{SweepOptions, VtkSeries};
use super::VizError;
use crate::modes::analysis::Modes;
use crate::section::SectionAnalysis;
use faer::c64;
use std::path::{Path, PathBuf};

/// Frames per period.
pub const FRAMES: usize = 24;

/// Writes the first `count` modes of `modes` to `dir`; returns the `.pvd` paths.
pub fn write_mode_shapes(
    dir: &Path,
    stem: &str,
    modes: &Modes,
    count: usize,
    section: Option<&SectionAnalysis>,
) -> Result<Vec<PathBuf>, VizError> {
    let base = &modes.beam;
    let length = base.geometry().length.max(f64::MIN_POSITIVE);
    let mut out = Vec::new();
    for (k, m) in modes.modes.iter().take(count).enumerate() {
        let mut series = VtkSeries::new(
            dir,
            &format!("{stem}_mode_{}", k + 1),
            base,
            section,
            SweepOptions::default(),
        )?;
        let peak = |part: std::ops::Range<usize>| {
            let re: Vec<f64> = m.mode.shape.iter().map(|v| v.norm()).collect();
            base.nodal_increments(&re)
                .iter()
                .map(|d| {
                    (d[part.start].powi(2) + d[part.start + 1].powi(2) + d[part.start + 2].powi(2))
                        .sqrt()
                })
                .fold(0.0, f64::max)
        };
        let (translation, rotation) = (peak(0..3), peak(3..6));
        let scale = [0.1 * length / translation, 0.2 / rotation]
            .into_iter()
            .filter(|s| s.is_finite())
            .fold(f64::INFINITY, f64::min);
        let scale = if scale.is_finite() { scale } else { 0.0 };
        let f = m.mode.frequency();
        for j in 0..FRAMES {
            let phase = 2.0 * std::f64::consts::PI * j as f64 / FRAMES as f64;
            let turn = c64::new(phase.cos(), phase.sin());
            let dx: Vec<f64> = m.mode.shape.iter().map(|v| scale * (v * turn).re).collect();
            let mut frame = base.clone();
            frame.apply(&dx);
            let time = if f > 0.0 {
                j as f64 / (FRAMES as f64 * f)
            } else {
                j as f64 / FRAMES as f64
            };
            series.write(time, &frame)?;
        }
        out.push(series.pvd_path());
    }
    Ok(out)
}
