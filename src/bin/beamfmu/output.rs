//! Writing results: CSV header and rows, text to a file or stdout, pictures as SVG or PNG.

use std::path::Path;

/// Writes the SVG drawing `svg` to `file` as `.svg` or rasterised as `.png` (its folder
/// created).
pub(super) fn write_picture(file: &Path, svg: &str) -> Result<(), String> {
    let ext = file.extension().and_then(|e| e.to_str()).unwrap_or("");
    let bytes = match ext.to_ascii_lowercase().as_str() {
        "svg" => svg.as_bytes().to_vec(),
        "png" => beamfmu::viz::raster::svg_to_png(svg).map_err(|e| e.to_string())?,
        _ => {
            return Err(format!(
                "--plot {}: the file name must end in .svg or .png",
                file.display()
            ))
        }
    };
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    }
    std::fs::write(file, bytes).map_err(|e| format!("{}: cannot write: {e}", file.display()))
}

/// The CSV header: the first column, then the output names.
pub(super) fn csv_header(first: &str, names: &[String]) -> String {
    let mut csv = String::from(first);
    for name in names {
        csv.push(',');
        csv.push_str(name);
    }
    csv.push('\n');
    csv
}

/// One CSV row, every number in the shortest decimal form that reads back to the same
/// double (at most 17 significant digits; `{:e}` of the standard library).
pub(super) fn csv_row(csv: &mut String, first: f64, values: &[f64]) {
    use std::fmt::Write;
    // formatted in place (writing to a String cannot fail)
    let _ = write!(csv, "{first:e}");
    for v in values {
        let _ = write!(csv, ",{v:e}");
    }
    csv.push('\n');
}

/// Writes `text` to `out`, or to stdout without a file.
pub(super) fn write_out(out: Option<&Path>, text: &str) -> Result<(), String> {
    match out {
        Some(file) => {
            std::fs::write(file, text).map_err(|e| format!("{}: cannot write: {e}", file.display()))
        }
        None => {
            print!("{text}");
            Ok(())
        }
    }
}
