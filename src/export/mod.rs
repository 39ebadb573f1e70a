//! Writing FMUs: the modelDescription.xml from the variable table (`model_description`),
//! the documentation page (`documentation`) and the .fmu archive (`package`).

pub mod documentation;
pub mod model_description;
pub mod package;

pub use model_description::model_description;
pub use package::{export, ExportReport};

/// Formats a number for XML and HTML: the shortest text that reads back to the same f64.
pub fn number(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e16).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
