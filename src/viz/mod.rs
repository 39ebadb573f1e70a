//! Pictures of the results: a ParaView time series of the deformed beam with its section
//! swept along the reference line ([`vtk`]), and drawings of a section's mesh, materials,
//! centres and recovered fields ([`section_plot`], rasterised by [`raster`]); mode shapes as
//! ParaView series ([`mode_shapes`]) and the Campbell diagram ([`campbell_plot`]). No command-line
//! concerns: the `beamfmu` binary only wires these to its flags.

pub mod campbell_plot;
pub mod field;
pub mod mode_shapes;
pub mod outline;
pub mod raster;
pub mod section_plot;
pub mod vtk;

use std::fmt;

/// Why a picture could not be made (bad choice of field or load, unwritable file, …).
#[derive(Clone, Debug, PartialEq)]
pub struct VizError(pub String);

impl fmt::Display for VizError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for VizError {}

/// Writes `bytes` to `path`, naming the file in the error.
pub(crate) fn write_file(path: &std::path::Path, bytes: &[u8]) -> Result<(), VizError> {
    std::fs::write(path, bytes)
        .map_err(|e| VizError(format!("{}: cannot write: {e}", path.display())))
}
