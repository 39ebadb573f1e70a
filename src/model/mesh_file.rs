//! Section meshes read from Gmsh `.msh` files named by `mesh = "file.msh"`.
//!
//! The reader itself is `crate::section::gmsh::read_msh`, being written on another branch;
//! until it is merged, [`parse_msh`] is the one place to wire it and reports that `.msh`
//! sections are not available yet.

use crate::section::Mesh;
use std::path::Path;

/// Reads the mesh at `path`; physical group names are material names, looked up in
/// `material_names` (element material indices point into it). The error names the file,
/// and its line when known.
pub(crate) fn read(path: &Path, material_names: &[&str]) -> Result<Mesh, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    parse_msh(&text, material_names).map_err(|(line, message)| match line {
        Some(line) => format!("{}:{line}: {message}", path.display()),
        None => format!("{}: {message}", path.display()),
    })
}

/// Parses a `.msh` text: `(line, message)` on failure.
fn parse_msh(_text: &str, _material_names: &[&str]) -> Result<Mesh, (Option<usize>, String)> {
    Err((
        None,
        "sections from Gmsh meshes are not available in this build yet (the .msh reader is \
         not merged)"
            .to_string(),
    ))
}
