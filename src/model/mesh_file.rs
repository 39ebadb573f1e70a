//! Section meshes read from Gmsh `.msh` files named by `mesh = "file.msh"`.

use crate::section::gmsh::read_msh;
use crate::section::Mesh;
use std::path::Path;

/// Reads the mesh at `path`; physical group names are material names, looked up in
/// `material_names` (element material indices point into it). The error names the file,
/// and its line when known.
pub(crate) fn read(path: &Path, material_names: &[&str]) -> Result<Mesh, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    read_msh(&text, material_names).map_err(|e| match e.line {
        Some(line) => format!("{}:{line}: {}", path.display(), e.message),
        None => format!("{}: {}", path.display(), e.message),
    })
}
